//! The Live Link Face CSV export, laid out as the iPhone app writes its
//! takes (so Unreal's Live Link Face importer and tools that read those
//! takes can use it): `Timecode` (`HH:MM:SS:FF.fff`, the frame and its
//! fraction at the nominal rate), `BlendshapeCount` (61), the 52 ARKit
//! curves in the app's order, then `HeadYaw,HeadPitch,HeadRoll` and the two
//! eyes' yaw, pitch and roll, angles in radians.
//!
//! The curves come from the 46 canonical weights through the ARKit name map
//! run backwards: each curve is the mean of the canonical shapes it drives,
//! each divided by the total gain driving that shape (so `mouthPressLeft`
//! and `mouthPressRight`, which share `AU24_LipPressor`, both read its
//! weight). Curves for gaze (`eyeLook*`) come from the gaze, full at 30°.
//! Head angles follow the reader's assumption (ARKit's face-anchor axes are
//! ours: docs/DESIGN.md, Conventions), so an exported take reads back as the
//! same track.

use crate::shapes::{Shape, ARKIT_MAP, SHAPE_COUNT};
use crate::track::{FrameInput, FrameRate, Track};

/// The 52 ARKit curves in the order Live Link Face writes them.
pub const LIVELINK_CURVES: [&str; 52] = [
    "EyeBlinkLeft",
    "EyeLookDownLeft",
    "EyeLookInLeft",
    "EyeLookOutLeft",
    "EyeLookUpLeft",
    "EyeSquintLeft",
    "EyeWideLeft",
    "EyeBlinkRight",
    "EyeLookDownRight",
    "EyeLookInRight",
    "EyeLookOutRight",
    "EyeLookUpRight",
    "EyeSquintRight",
    "EyeWideRight",
    "JawForward",
    "JawRight",
    "JawLeft",
    "JawOpen",
    "MouthClose",
    "MouthFunnel",
    "MouthPucker",
    "MouthRight",
    "MouthLeft",
    "MouthSmileLeft",
    "MouthSmileRight",
    "MouthFrownLeft",
    "MouthFrownRight",
    "MouthDimpleLeft",
    "MouthDimpleRight",
    "MouthStretchLeft",
    "MouthStretchRight",
    "MouthRollLower",
    "MouthRollUpper",
    "MouthShrugLower",
    "MouthShrugUpper",
    "MouthPressLeft",
    "MouthPressRight",
    "MouthLowerDownLeft",
    "MouthLowerDownRight",
    "MouthUpperUpLeft",
    "MouthUpperUpRight",
    "BrowDownLeft",
    "BrowDownRight",
    "BrowInnerUp",
    "BrowOuterUpLeft",
    "BrowOuterUpRight",
    "CheekPuff",
    "CheekSquintLeft",
    "CheekSquintRight",
    "NoseSneerLeft",
    "NoseSneerRight",
    "TongueOut",
];

/// Gaze angle at which an `eyeLook*` curve is full, degrees.
pub const EYE_LOOK_FULL_DEG: f32 = 30.0;

/// How each curve is read from the canonical weights: (shape, factor) pairs
/// whose mean is the curve.
pub(crate) fn curve_sources() -> Vec<Vec<(Shape, f32)>> {
    let mut total_gain = [0f32; SHAPE_COUNT];
    for (_, shape, gain) in ARKIT_MAP {
        total_gain[*shape] += gain;
    }
    LIVELINK_CURVES
        .iter()
        .map(|curve| {
            ARKIT_MAP
                .iter()
                .filter(|(arkit, _, _)| arkit.eq_ignore_ascii_case(curve))
                .map(|(_, shape, _)| (*shape, 1.0 / total_gain[*shape].max(1e-6)))
                .collect()
        })
        .collect()
}

/// The 52 curves of one frame.
pub(crate) fn curves(frame: &FrameInput, sources: &[Vec<(Shape, f32)>]) -> [f32; 52] {
    let mut out = [0f32; 52];
    for (c, src) in sources.iter().enumerate() {
        if !src.is_empty() {
            let sum: f32 = src.iter().map(|(s, f)| frame.weights[*s] * f).sum();
            out[c] = (sum / src.len() as f32).clamp(0.0, 1.0);
        }
    }
    // Gaze: +yaw toward the subject's left (the left eye looks out, the
    // right eye in), +pitch up.
    let (yaw, pitch) = frame.gaze;
    let look = |v: f32| (v / EYE_LOOK_FULL_DEG).clamp(0.0, 1.0);
    let set = |out: &mut [f32; 52], name: &str, v: f32| {
        if let Some(c) = LIVELINK_CURVES.iter().position(|n| *n == name) {
            out[c] = v;
        }
    };
    set(&mut out, "EyeLookOutLeft", look(yaw));
    set(&mut out, "EyeLookInRight", look(yaw));
    set(&mut out, "EyeLookInLeft", look(-yaw));
    set(&mut out, "EyeLookOutRight", look(-yaw));
    set(&mut out, "EyeLookUpLeft", look(pitch));
    set(&mut out, "EyeLookUpRight", look(pitch));
    set(&mut out, "EyeLookDownLeft", look(-pitch));
    set(&mut out, "EyeLookDownRight", look(-pitch));
    out
}

/// `HH:MM:SS:FF.fff` of time `t` at the nominal whole rate `nominal`.
fn timecode(t: f64, nominal: f64) -> String {
    let whole = t.floor();
    let frames = (t - whole) * nominal;
    let s = whole as u64;
    format!(
        "{:02}:{:02}:{:02}:{:06.3}",
        s / 3600,
        (s / 60) % 60,
        s % 60,
        frames
    )
}

/// The Live Link Face CSV of `track` at `fps`.
pub fn livelink_csv(track: &Track, fps: FrameRate) -> std::io::Result<Vec<u8>> {
    let sources = curve_sources();
    let nominal = fps.as_f64().round().max(1.0);
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["Timecode", "BlendshapeCount"];
    header.extend(LIVELINK_CURVES);
    header.extend([
        "HeadYaw",
        "HeadPitch",
        "HeadRoll",
        "LeftEyeYaw",
        "LeftEyePitch",
        "LeftEyeRoll",
        "RightEyeYaw",
        "RightEyePitch",
        "RightEyeRoll",
    ]);
    csv.write_record(&header)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for (t, f) in track.frames(fps) {
        row.clear();
        row.push(timecode(t, nominal));
        row.push("61".into());
        row.extend(curves(&f, &sources).iter().map(|v| format!("{v:.10}")));
        let rad = |deg: f32| format!("{:.10}", deg.to_radians());
        row.extend([rad(f.pose.yaw), rad(f.pose.pitch), rad(f.pose.roll)]);
        // Eye pitch in the head's sense (+ turns down), so gaze up is < 0.
        for _ in 0..2 {
            row.extend([rad(f.gaze.0), rad(-f.gaze.1), rad(0.0)]);
        }
        csv.write_record(&row)?;
    }
    csv.into_inner()
        .map_err(|e| std::io::Error::other(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Pose;

    #[test]
    fn timecodes_count_frames_within_the_second() {
        assert_eq!(timecode(0.0, 60.0), "00:00:00:00.000");
        assert_eq!(timecode(3661.5, 60.0), "01:01:01:30.000");
        assert_eq!(timecode(1.0 + 1001.0 / 24000.0, 24.0), "00:00:01:01.001");
    }

    #[test]
    fn an_exported_take_reads_back_as_the_track() {
        let mut track = Track::default();
        let jaw = Shape::JawDrop;
        let blink = Shape::BlinkL;
        let press = Shape::LipPressor;
        for k in 0..=60 {
            let s = k as f32 / 60.0;
            track.times.push(k as f64 / 60.0);
            track
                .poses
                .push(Pose::new(8.0 * s, -20.0 * s, 4.0 - 8.0 * s));
            let mut w = [0f32; SHAPE_COUNT];
            w[jaw] = s;
            w[blink] = 1.0 - s;
            w[press] = 0.5 * s;
            track.weights.push(w);
            track.gaze.push((12.0 * s, -6.0 * s));
        }
        let fps = FrameRate::whole(60).unwrap();
        let bytes = livelink_csv(&track, fps).unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        let header = text.lines().next().unwrap();
        assert_eq!(header.split(',').count(), 2 + 52 + 9);
        let take = crate::formats::livelink::read_livelink(bytes.as_slice(), "take.csv").unwrap();
        assert_eq!(take.motion.times.len(), 61);
        for (k, q) in take.motion.rotations.iter().enumerate() {
            let want = track.poses[k].to_quat();
            // The angle of q⁻¹·want from its vector part (acos of a dot
            // product is not precise enough in f32).
            let d = q.inverse() * want;
            let err = 2.0 * glam::Vec3::new(d.x, d.y, d.z).length().asin().to_degrees();
            assert!(err < 0.01, "frame {k}: {err}°");
            assert!(
                (take.motion.times[k] - k as f64 / 60.0).abs() < 1e-6,
                "frame {k}: {} s",
                take.motion.times[k]
            );
            for s in [jaw, blink, press] {
                assert!(
                    (take.weights[k][s] - track.weights[k][s]).abs() < 1e-6,
                    "frame {k} shape {s}"
                );
            }
        }
        // Gaze to the subject's left: the left eye looks out.
        let last = text.lines().last().unwrap();
        let cells: Vec<&str> = last.split(',').collect();
        let col = |n: &str| 2 + LIVELINK_CURVES.iter().position(|c| *c == n).unwrap();
        let value = |n: &str| cells[col(n)].parse::<f32>().unwrap();
        assert!((value("EyeLookOutLeft") - 0.4).abs() < 1e-6);
        assert!((value("EyeLookInRight") - 0.4).abs() < 1e-6);
        assert_eq!(value("EyeLookInLeft"), 0.0);
        assert!((value("EyeLookDownLeft") - 0.2).abs() < 1e-6);
        assert_eq!(value("EyeLookUpLeft"), 0.0);
    }
}
