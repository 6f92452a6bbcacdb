//! Animation exports for other tools.
//!
//! - glTF (`.glb`): the rig itself (the bundled head, or a user's GLB) with
//!   one animation added: the pivot node's rotation (the head pose, in the
//!   DESIGN.md convention, which is glTF's own axes), the eye nodes'
//!   rotation (gaze) and the morph weights of every morphed mesh, keyed at
//!   the output rate with LINEAR interpolation. Blender, three.js and other
//!   glTF tools play it as it is.
//! - BVH (`.bvh`): a `head` root at the neck pivot (positions in cm) and a
//!   `jaw` joint, channels `Zrotation Xrotation Yrotation` (R = Rz·Rx·Ry, as
//!   BVH composes them); the jaw opens about +X by the angles the bundled
//!   head's jaw shapes use.

use crate::cli::{build_track, load_head, ExportArgs, Failure, BUNDLED_HEAD};
use crate::face::glb::GlbBuilder;
use crate::face::{shape_index, ShapeMap};
use crate::headgen::{JAW_DROP_DEG, JAW_JOINT, MOUTH_STRETCH_DEG, PIVOT};
use crate::motion::gaze_quat;
use crate::track::Track;
use glam::{EulerRot, Quat};
use serde_json::{json, Value};

/// Splits GLB bytes into the JSON document and the binary chunk.
pub fn split_glb(bytes: &[u8], name: &str) -> Result<(Value, Vec<u8>), String> {
    let err = |m: &str| format!("{name}: {m}");
    if !bytes.starts_with(b"glTF") {
        return Err(err("not a GLB file (export needs a binary .glb rig)"));
    }
    let chunks = crate::face::glb::read_chunks(bytes).map_err(|m| err(&m))?;
    let doc: Value =
        serde_json::from_slice(chunks.json).map_err(|e| err(&format!("bad JSON chunk: {e}")))?;
    if doc["buffers"]
        .as_array()
        .is_some_and(|b| b.iter().any(|x| x.get("uri").is_some()))
    {
        return Err(err(
            "the rig refers to external buffers; export needs a self-contained .glb",
        ));
    }
    Ok((doc, chunks.bin.unwrap_or_default().to_vec()))
}

fn node_rotation(node: &Value) -> Quat {
    match node["rotation"].as_array() {
        Some(r) if r.len() == 4 => {
            let f = |i: usize| r[i].as_f64().unwrap_or(0.0) as f32;
            Quat::from_xyzw(f(0), f(1), f(2), f(3)).normalize()
        }
        _ => Quat::IDENTITY,
    }
}

/// The rig `rig_glb` with the animation of `track` at `fps` added.
pub fn animated_glb(
    rig_glb: &[u8],
    rig_name: &str,
    track: &Track,
    fps: f64,
) -> Result<Vec<u8>, String> {
    let (mut doc, bin) = split_glb(rig_glb, rig_name)?;
    let mut b = GlbBuilder {
        bin,
        buffer_views: doc["bufferViews"].as_array().cloned().unwrap_or_default(),
        accessors: doc["accessors"].as_array().cloned().unwrap_or_default(),
    };
    let samples: Vec<_> = track.frames(fps).collect();
    let times: Vec<f32> = samples.iter().map(|(t, _)| *t as f32).collect();
    let nodes = doc["nodes"].as_array().cloned().unwrap_or_default();
    let name_of = |n: &Value| n["name"].as_str().unwrap_or("").to_ascii_lowercase();
    let pivot = ["headpivot", "neck", "head"]
        .iter()
        .find_map(|want| nodes.iter().position(|n| name_of(n) == *want))
        .ok_or_else(|| {
            format!("{rig_name}: no node named HeadPivot, neck or head to carry the head rotation")
        })?;
    let time_acc = b.scalars(&times);
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let mut add = |node: usize, path: &str, output: usize| {
        samplers.push(json!({ "input": time_acc, "output": output, "interpolation": "LINEAR" }));
        channels.push(
            json!({ "sampler": samplers.len() - 1, "target": { "node": node, "path": path } }),
        );
    };
    // Head pose on the pivot (composed with its rest rotation).
    let rest = node_rotation(&nodes[pivot]);
    let mut prev = Quat::IDENTITY;
    let rotations: Vec<[f32; 4]> = samples
        .iter()
        .map(|(_, f)| {
            let mut q = (f.pose.to_quat() * rest).normalize();
            if q.dot(prev) < 0.0 {
                q = -q; // keep consecutive keys in one hemisphere for LINEAR
            }
            prev = q;
            q.to_array()
        })
        .collect();
    let out = b.vec4(&rotations);
    add(pivot, "rotation", out);
    // Gaze on the eye nodes.
    for (i, n) in nodes.iter().enumerate() {
        if name_of(n).contains("eye") && n.get("mesh").is_some() {
            let rest = node_rotation(n);
            let r: Vec<[f32; 4]> = samples
                .iter()
                .map(|(_, f)| {
                    (gaze_quat(f.gaze.0, f.gaze.1) * rest)
                        .normalize()
                        .to_array()
                })
                .collect();
            let out = b.vec4(&r);
            add(i, "rotation", out);
        }
    }
    // Morph weights on every node whose mesh has named targets.
    let meshes = doc["meshes"].as_array().cloned().unwrap_or_default();
    for (i, n) in nodes.iter().enumerate() {
        let Some(m) = n["mesh"].as_u64().and_then(|m| meshes.get(m as usize)) else {
            continue;
        };
        let Some(names) = m["extras"]["targetNames"].as_array() else {
            continue;
        };
        let names: Vec<String> = names
            .iter()
            .map(|v| v.as_str().unwrap_or("").to_string())
            .collect();
        if names.is_empty() {
            continue;
        }
        let map = ShapeMap::new(&names);
        let mut flat = Vec::with_capacity(samples.len() * names.len());
        let mut row = vec![0f32; names.len()];
        for (_, f) in &samples {
            map.apply(&f.weights, &mut row);
            flat.extend_from_slice(&row);
        }
        let out = b.scalars(&flat);
        add(i, "weights", out);
    }
    let animations = doc["animations"].as_array().cloned().unwrap_or_default();
    let mut animations = animations;
    animations.push(json!({ "name": "headmotion", "channels": channels, "samplers": samplers }));
    doc["animations"] = Value::Array(animations);
    doc["asset"]["generator"] = json!("headmotion export");
    Ok(b.finish(doc))
}

/// Jaw angle of the canonical weights, degrees (+X opens).
pub fn jaw_degrees(weights: &[f32; crate::face::SHAPE_COUNT]) -> f32 {
    let w = |n: &str| shape_index(n).map_or(0.0, |i| weights[i]);
    JAW_DROP_DEG * w("AU26_JawDrop") + MOUTH_STRETCH_DEG * w("AU27_MouthStretch")
}

/// The BVH text of `track` at `fps`.
pub fn bvh(track: &Track, fps: f64) -> String {
    let samples: Vec<_> = track.frames(fps).collect();
    let cm = |v: f32| v * 100.0;
    let jaw = JAW_JOINT - PIVOT;
    let mut s = String::new();
    s += "HIERARCHY\nROOT head\n{\n";
    s += &format!(
        "\tOFFSET {:.4} {:.4} {:.4}\n",
        cm(PIVOT.x),
        cm(PIVOT.y),
        cm(PIVOT.z)
    );
    s += "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    s += "\tJOINT jaw\n\t{\n";
    s += &format!(
        "\t\tOFFSET {:.4} {:.4} {:.4}\n",
        cm(jaw.x),
        cm(jaw.y),
        cm(jaw.z)
    );
    s += "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n";
    s += "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0.0000 -3.0000 8.0000\n\t\t}\n\t}\n}\n";
    s += &format!(
        "MOTION\nFrames: {}\nFrame Time: {:.8}\n",
        samples.len(),
        1.0 / fps
    );
    for (_, f) in &samples {
        // R = Rz(a)·Rx(b)·Ry(c): glam's intrinsic ZXY.
        let (z, x, y) = f.pose.to_quat().to_euler(EulerRot::ZXY);
        s += &format!(
            "{:.4} {:.4} {:.4} {:.4} {:.4} {:.4} 0.0000 {:.4} 0.0000\n",
            cm(PIVOT.x),
            cm(PIVOT.y),
            cm(PIVOT.z),
            z.to_degrees(),
            x.to_degrees(),
            y.to_degrees(),
            jaw_degrees(&f.weights)
        );
    }
    s
}

pub fn run(a: ExportArgs) -> Result<(), Failure> {
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
        return Err(Failure::BadInput(format!(
            "--fps {}: expected (0, 1000] keys per second",
            a.fps
        )));
    }
    let ext = a
        .output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext != "glb" && ext != "bvh" {
        return Err(Failure::BadInput(format!(
            "{}: expected a .glb or .bvh output",
            a.output.display()
        )));
    }
    let track = build_track(a.audio.as_deref(), &a.perform)?;
    let bytes = if ext == "glb" {
        let (rig, name) = match &a.head {
            Some(p) => {
                // Check it loads as a rig first, for a clear error.
                load_head(Some(p))?;
                (
                    std::fs::read(p).map_err(|e| {
                        Failure::BadInput(format!("{}: cannot read: {e}", p.display()))
                    })?,
                    p.display().to_string(),
                )
            }
            None => (BUNDLED_HEAD.to_vec(), "assets/head.glb".to_string()),
        };
        animated_glb(&rig, &name, &track, a.fps).map_err(Failure::BadInput)?
    } else {
        if a.head.is_some() {
            return Err(Failure::BadInput(
                "--head applies to .glb exports; BVH has its own skeleton".into(),
            ));
        }
        bvh(&track, a.fps).into_bytes()
    };
    crate::sink::write_atomic(&a.output, &bytes)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Pose;
    use std::path::Path;

    fn test_track() -> Track {
        let mut t = Track::default();
        for k in 0..=60 {
            let s = k as f32 / 60.0;
            t.times.push(k as f64 / 60.0);
            t.poses.push(Pose::new(10.0 * s, -25.0 * s, 5.0 - 10.0 * s));
            let mut w = [0f32; crate::face::SHAPE_COUNT];
            w[shape_index("AU26_JawDrop").unwrap()] = s;
            t.weights.push(w);
            t.gaze.push((3.0 * s, -2.0 * s));
        }
        t
    }

    #[test]
    fn bvh_export_reads_back_as_the_same_head_rotation() {
        let track = test_track();
        let text = bvh(&track, 30.0);
        let motion = crate::corpus::bvh::read_bvh(&text, "export.bvh", "head").unwrap();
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
        let bytes = animated_glb(BUNDLED_HEAD, "head.glb", &track, 30.0).unwrap();
        let (doc, buffers, _) = gltf::import_slice(&bytes).unwrap();
        let anim = doc.animations().next().unwrap();
        let mut seen = (false, false, false);
        for ch in anim.channels() {
            let reader = ch.reader(|b| Some(&buffers[b.index()]));
            let times: Vec<f32> = reader.read_inputs().unwrap().collect();
            assert_eq!(times.len(), 31);
            let node = ch.target().node().name().unwrap_or("").to_string();
            match reader.read_outputs().unwrap() {
                gltf::animation::util::ReadOutputs::Rotations(r) => {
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
                gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => {
                    seen.2 = true;
                    let w: Vec<f32> = w.into_f32().collect();
                    assert_eq!(w.len(), 31 * 46);
                    let jaw = shape_index("AU26_JawDrop").unwrap();
                    assert!((w[30 * 46 + jaw] - 1.0).abs() < 1e-6);
                }
                _ => panic!("unexpected channel"),
            }
        }
        assert_eq!(seen, (true, true, true));
        // It is still the head: it loads as a rig.
        crate::face::load::load_gltf_bytes(&bytes, Path::new("export.glb")).unwrap();
    }
}
