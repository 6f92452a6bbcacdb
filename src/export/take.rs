//! A take: a track sampled at the output rate with its weights already
//! renamed for the rig that will play it — the canonical 46, Apple ARKit's
//! 52, or a rig's own shape names matched the way `render` matches them
//! ([`ShapeMap`]: folded names, ARKit aliases, Maya prefixes). The USD
//! exports and the JSON that the Blender add-on reads are both written from
//! one, so the two routes key the same numbers.

use super::livelink::{curve_sources, curves, LIVELINK_CURVES};
use crate::face::names::same_name;
use crate::face::{ShapeMap, SHAPE_NAMES};
use crate::motion::{gaze_quat, Pose};
use crate::track::{FrameRate, Track};
use glam::Quat;

/// Which names the take's weights go by.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeNaming {
    /// The 46 canonical shapes, as they are.
    Canonical,
    /// ARKit's 52 (`jawOpen`, `eyeBlinkLeft`, …), as the Live Link export
    /// computes them, gaze curves included.
    Arkit,
    /// A rig's own names, each driven by the canonical shapes it matches
    /// (the renderer's rule); names that match nothing stay at 0.
    Rig(Vec<String>),
}

/// Frames `0..n` at `fps` with one weight per name per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Take {
    pub fps: FrameRate,
    pub times: Vec<f64>,
    pub poses: Vec<Pose>,
    /// Gaze (yaw, pitch) in degrees per frame (DESIGN.md convention).
    pub gaze: Vec<(f32, f32)>,
    pub names: Vec<String>,
    /// Per name: whether the gaze drives it (an `eyeLook*` shape), so a
    /// player with eye joints can leave it alone.
    pub gaze_shapes: Vec<bool>,
    /// Per frame, one weight per name.
    pub weights: Vec<Vec<f32>>,
}

impl Take {
    /// Samples `track` at every frame of `fps` (as `synth` does, so row k
    /// of its CSV is frame k here). With `gaze_by_shapes`, a rig's
    /// eye-direction shapes follow the gaze (for rigs whose eyes are not
    /// joints); ARKit naming always carries its gaze curves.
    pub fn new(track: &Track, fps: FrameRate, naming: &ShapeNaming, gaze_by_shapes: bool) -> Take {
        let names: Vec<String> = match naming {
            ShapeNaming::Canonical => SHAPE_NAMES.iter().map(|n| n.to_string()).collect(),
            ShapeNaming::Arkit => LIVELINK_CURVES.iter().map(|n| lower_first(n)).collect(),
            ShapeNaming::Rig(names) => names.clone(),
        };
        let map = ShapeMap::new(&names);
        let gaze_shapes: Vec<bool> = (0..names.len())
            .map(|i| match naming {
                ShapeNaming::Canonical => false,
                ShapeNaming::Arkit => names[i].starts_with("eyeLook"),
                ShapeNaming::Rig(_) => map.gaze.iter().any(|g| g.0 == i),
            })
            .collect();
        // A track's own columns for rig shapes set those shapes directly.
        let extra_slots: Vec<Option<usize>> = match naming {
            ShapeNaming::Rig(names) => track
                .extra
                .iter()
                .map(|(n, _)| names.iter().position(|r| same_name(r, n)))
                .collect(),
            _ => Vec::new(),
        };
        let arkit_sources = curve_sources();
        let mut take = Take {
            fps,
            times: Vec::new(),
            poses: Vec::new(),
            gaze: Vec::new(),
            names,
            gaze_shapes,
            weights: Vec::new(),
        };
        for (t, f) in track.frames(fps) {
            let row = match naming {
                ShapeNaming::Canonical => f.weights.to_vec(),
                ShapeNaming::Arkit => curves(&f, &arkit_sources).to_vec(),
                ShapeNaming::Rig(_) => {
                    let mut row = vec![0f32; take.names.len()];
                    map.apply(&f.weights, &mut row);
                    if gaze_by_shapes {
                        map.apply_gaze(f.gaze, &mut row);
                    }
                    for (slot, &w) in extra_slots.iter().zip(&f.extra) {
                        if let Some(i) = slot {
                            row[*i] = w;
                        }
                    }
                    row
                }
            };
            take.times.push(t);
            take.poses.push(f.pose);
            take.gaze.push(f.gaze);
            take.weights.push(row);
        }
        take
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The head rotation per frame, each quaternion in the hemisphere of the
    /// one before, so players that interpolate components or slerp between
    /// keys never take the long way round.
    pub fn head_rotations(&self) -> Vec<Quat> {
        continuous(self.poses.iter().map(|p| p.to_quat()))
    }

    /// The eyes' rotation in the head per frame ([`gaze_quat`]).
    pub fn eye_rotations(&self) -> Vec<Quat> {
        continuous(self.gaze.iter().map(|g| gaze_quat(g.0, g.1)))
    }

    /// The take as JSON for scripts in other tools (the Blender add-on):
    /// `format` `headmotion-take`, the exact rate as `fps_num`/`fps_den`,
    /// `time_s`, the head's `pitch_deg`, `yaw_deg`, `roll_deg`, the
    /// `gaze_yaw_deg`/`gaze_pitch_deg`, and `shapes`: a list of
    /// `{name, gaze, weights}`, one weight per frame.
    pub fn to_json(&self) -> String {
        let col = |f: &dyn Fn(usize) -> f32| -> Vec<f32> { (0..self.len()).map(f).collect() };
        let shapes: Vec<serde_json::Value> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                serde_json::json!({
                    "name": name,
                    "gaze": self.gaze_shapes[i],
                    "weights": col(&|k| self.weights[k][i]),
                })
            })
            .collect();
        serde_json::json!({
            "format": "headmotion-take",
            "version": 1,
            "convention": "R = Ry(yaw) Rx(pitch) Rz(roll), degrees, about the neck pivot; +pitch face down, +yaw toward the subject's left, +roll toward the subject's right shoulder; +Y up, face along +Z, metres. Gaze: +yaw toward the subject's left, +pitch up. Frame k is at time_s[k] = k / fps.",
            "fps_num": self.fps.num(),
            "fps_den": self.fps.den(),
            "frames": self.len(),
            "time_s": self.times,
            "pitch_deg": col(&|k| self.poses[k].pitch),
            "yaw_deg": col(&|k| self.poses[k].yaw),
            "roll_deg": col(&|k| self.poses[k].roll),
            "gaze_yaw_deg": col(&|k| self.gaze[k].0),
            "gaze_pitch_deg": col(&|k| self.gaze[k].1),
            "shapes": shapes,
        })
        .to_string()
    }
}

fn continuous(rotations: impl Iterator<Item = Quat>) -> Vec<Quat> {
    let mut prev = Quat::IDENTITY;
    rotations
        .map(|q| {
            let q = if q.dot(prev) < 0.0 { -q } else { q };
            prev = q;
            q
        })
        .collect()
}

/// `EyeBlinkLeft` → `eyeBlinkLeft` (ARKit's own spelling; Live Link Face
/// capitalises its columns).
fn lower_first(name: &str) -> String {
    let mut chars = name.chars();
    match chars.next() {
        Some(c) => c.to_ascii_lowercase().to_string() + chars.as_str(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::Shape;

    fn track() -> Track {
        let mut t = Track::default();
        for k in 0..=24 {
            let s = k as f32 / 24.0;
            t.times.push(k as f64 / 24.0);
            // Yaw from 170° through 180° to -170° (as angles wrap).
            let yaw = 170.0 + 20.0 * s;
            let yaw = if yaw > 180.0 { yaw - 360.0 } else { yaw };
            t.poses.push(Pose::new(5.0 * s, yaw, 2.0));
            let mut w = [0f32; crate::face::SHAPE_COUNT];
            w[Shape::JawDrop] = s;
            w[Shape::InnerBrowRaiserL] = 1.0;
            t.weights.push(w);
            t.gaze.push((15.0 * s, 0.0));
        }
        t
    }

    #[test]
    fn rig_names_are_matched_as_render_matches_them() {
        let names = ["Face.JawOpen", "browInnerUp", "eyeLookOut_L", "nothing"]
            .map(String::from)
            .to_vec();
        let fps = FrameRate::new(24000, 1001).unwrap();
        let take = Take::new(&track(), fps, &ShapeNaming::Rig(names), true);
        assert_eq!(take.gaze_shapes, [false, false, true, false]);
        let last = take.len() - 1;
        let t = take.times[last];
        assert!((t - last as f64 * 1001.0 / 24000.0).abs() < 1e-12);
        let w = &take.weights[last];
        // The jaw opens linearly over the 1 s track: weight t at time t.
        assert!((w[0] - t as f32).abs() < 1e-5, "{w:?}");
        // browInnerUp is the mean of both inner brows (one of them at 1).
        assert!((w[1] - 0.5).abs() < 1e-6, "{w:?}");
        assert!(w[2] > 0.4 && w[2] < 0.5, "{w:?}");
        assert_eq!(w[3], 0.0);
    }

    #[test]
    fn arkit_names_start_lower_case_and_carry_the_gaze() {
        let fps = FrameRate::whole(24).unwrap();
        let take = Take::new(&track(), fps, &ShapeNaming::Arkit, false);
        assert_eq!(take.names.len(), 52);
        let jaw = take.names.iter().position(|n| n == "jawOpen").unwrap();
        let out = take
            .names
            .iter()
            .position(|n| n == "eyeLookOutLeft")
            .unwrap();
        assert!(take.gaze_shapes[out] && !take.gaze_shapes[jaw]);
        assert!((take.weights[24][jaw] - 1.0).abs() < 1e-6);
        assert!((take.weights[24][out] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn head_rotations_stay_in_one_hemisphere() {
        let take = Take::new(
            &track(),
            FrameRate::whole(24).unwrap(),
            &ShapeNaming::Canonical,
            false,
        );
        let q = take.head_rotations();
        for (k, pair) in q.windows(2).enumerate() {
            assert!(pair[0].dot(pair[1]) > 0.0, "frame {k}");
        }
        // The same rotations (q and -q are one rotation).
        for (k, r) in q.iter().enumerate() {
            let d = r.dot(take.poses[k].to_quat()).abs();
            assert!(d > 1.0 - 1e-6, "frame {k}: {d}");
        }
        // The yaw passes 180°, where a rotation's quaternion changes sign:
        // the flip must have happened.
        assert!(q.last().unwrap().dot(take.poses[24].to_quat()) < 0.0);
    }
}
