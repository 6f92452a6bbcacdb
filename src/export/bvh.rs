//! The BVH export: a `head` root at the neck pivot (positions in cm) and a
//! `jaw` joint, channels `Zrotation Xrotation Yrotation` (R = Rz·Rx·Ry, as
//! BVH composes them); the jaw opens about +X by the angles the bundled
//! head's jaw shapes use.

use crate::face::bundled::{JAW_DROP_DEG, JAW_JOINT, MOUTH_STRETCH_DEG, PIVOT};
use crate::shapes::Shape;
use crate::track::{FrameRate, Track};
use glam::EulerRot;

/// Jaw angle of the canonical weights, degrees (+X opens).
pub fn jaw_degrees(weights: &[f32; crate::face::SHAPE_COUNT]) -> f32 {
    JAW_DROP_DEG * weights[Shape::JawDrop] + MOUTH_STRETCH_DEG * weights[Shape::MouthStretch]
}

/// The BVH text of `track` at `fps`.
pub fn bvh(track: &Track, fps: FrameRate) -> String {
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
        fps.frame_time()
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
