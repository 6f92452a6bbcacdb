//! Animation exports for other tools, from a performance's track: glTF
//! (`gltf`, the rig with one animation), BVH (`bvh`, head and jaw), Live
//! Link Face CSV (`livelink`, ARKit curves and head angles for Unreal), USD
//! (`usd`, UsdSkel: the rig with its animation, or the animation alone;
//! `usdz` packs a layer) and a JSON take (`take`, keys under a rig's own
//! shape names, for the Blender add-on).
//! Takes a [`Track`](crate::track::Track) and a key rate; gives the file's
//! bytes (the command writes them atomically).

pub mod bvh;
pub mod gltf;
pub mod livelink;
pub mod take;
pub mod usd;
pub mod usdz;

pub use self::bvh::{bvh, jaw_degrees};
pub use self::gltf::{animated_glb, split_glb};
pub use self::livelink::livelink_csv;
pub use self::take::{ShapeNaming, Take};
pub use self::usd::{usd_animation, usd_stage};
pub use self::usdz::usdz;

/// A rig that cannot carry the exported animation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name}: {message}")]
pub struct ExportError {
    pub name: String,
    pub message: String,
}

impl ExportError {
    pub fn new(name: &str, message: &str) -> Self {
        ExportError {
            name: name.to_string(),
            message: message.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::bundled::{BUNDLED_HEAD, JAW_DROP_DEG};
    use crate::motion::{gaze_quat, Pose};
    use crate::shapes::Shape;
    use crate::track::{FrameRate, Track};
    use glam::Quat;
    use std::path::Path;

    fn test_track() -> Track {
        let mut t = Track::default();
        for k in 0..=60 {
            let s = k as f32 / 60.0;
            t.times.push(k as f64 / 60.0);
            t.poses.push(Pose::new(10.0 * s, -25.0 * s, 5.0 - 10.0 * s));
            let mut w = [0f32; crate::face::SHAPE_COUNT];
            w[Shape::JawDrop] = s;
            t.weights.push(w);
            t.gaze.push((3.0 * s, -2.0 * s));
        }
        t
    }

    #[test]
    fn bvh_export_reads_back_as_the_same_head_rotation() {
        let track = test_track();
        let text = bvh(&track, FrameRate::whole(30).unwrap());
        let motion = crate::formats::bvh::read_bvh(
            text.as_bytes(),
            "export.bvh",
            "head",
            &crate::formats::Torso::Global,
        )
        .unwrap();
        assert_eq!(motion.rotations.len(), 31);
        for (i, q) in motion.rotations.iter().enumerate() {
            let want = track.sample(i as f64 / 30.0).pose.to_quat();
            // Angle of q⁻¹·want from its vector part: precise for small angles
            // (an acos of the dot product is not, in f32).
            let d = q.inverse() * want;
            let err = 2.0 * glam::Vec3::new(d.x, d.y, d.z).length().asin().to_degrees();
            assert!(err < 0.01, "frame {i}: {err}° off");
        }
        let jaw = motion.jaw.unwrap();
        assert!((jaw[30] - JAW_DROP_DEG).abs() < 0.01, "{}", jaw[30]);
    }

    #[test]
    fn glb_export_carries_pose_gaze_and_weights() {
        let track = test_track();
        let bytes = animated_glb(
            BUNDLED_HEAD,
            "head.glb",
            &track,
            FrameRate::whole(30).unwrap(),
        )
        .unwrap();
        let (doc, buffers, _) = ::gltf::import_slice(&bytes).unwrap();
        let anim = doc.animations().next().unwrap();
        let mut seen = (false, false, false);
        for ch in anim.channels() {
            let reader = ch.reader(|b| Some(&buffers[b.index()]));
            let times: Vec<f32> = reader.read_inputs().unwrap().collect();
            assert_eq!(times.len(), 31);
            let node = ch.target().node().name().unwrap_or("").to_string();
            match reader.read_outputs().unwrap() {
                ::gltf::animation::util::ReadOutputs::Rotations(r) => {
                    let r: Vec<[f32; 4]> = r.into_f32().collect();
                    if node == "HeadPivot" {
                        seen.0 = true;
                        let q = Quat::from_array(r[30]);
                        assert!(q.angle_between(Pose::new(10.0, -25.0, -5.0).to_quat()) < 1e-3);
                    } else {
                        seen.1 = true;
                        let q = Quat::from_array(r[30]);
                        assert!(q.angle_between(gaze_quat(3.0, -2.0)) < 1e-3);
                    }
                }
                ::gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => {
                    let w: Vec<f32> = w.into_f32().collect();
                    // Each morphed part keys its own targets (the skin has
                    // all 46, the teeth, mouth and lashes those that move
                    // them).
                    let mesh = ch.target().node().mesh().unwrap();
                    let targets = mesh.primitives().next().unwrap().morph_targets().count();
                    assert_eq!(w.len(), 31 * targets, "{node}");
                    if node == "Skin" {
                        seen.2 = true;
                        assert_eq!(targets, 46);
                        let jaw = Shape::JawDrop;
                        assert!((w[30 * 46 + jaw.index()] - 1.0).abs() < 1e-6);
                    }
                }
                _ => panic!("unexpected channel"),
            }
        }
        assert_eq!(seen, (true, true, true));
        // It is still the head: it loads as a rig.
        crate::face::load::load_gltf_bytes(&bytes, Path::new("export.glb")).unwrap();
    }
}
