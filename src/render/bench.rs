//! A moving head for benchmarks: slow turns, speech-like jaw, blinks and
//! gaze, a pure function of time.

use crate::motion::Pose;
use crate::shapes::Shape;
use crate::track::FrameInput;

/// A moving head at time `t`: slow turns, speech-like jaw, blinks.
pub fn moving_frame(t: f64) -> FrameInput {
    let tau = std::f64::consts::TAU;
    let s = |f: f64, phase: f64| (tau * f * t + phase).sin() as f32;
    let mut input = FrameInput {
        pose: Pose::new(8.0 * s(0.41, 0.5), 18.0 * s(0.23, 0.0), 5.0 * s(0.31, 1.3)),
        gaze: (6.0 * s(0.17, 0.2), 3.0 * s(0.13, 0.9)),
        ..Default::default()
    };
    let set = |input: &mut FrameInput, shape: Shape, v: f32| {
        input.weights[shape] = v.clamp(0.0, 1.0);
    };
    set(&mut input, Shape::JawDrop, 0.5 + 0.5 * s(3.1, 0.0));
    set(&mut input, Shape::LipsPart, 0.5 + 0.5 * s(2.3, 0.4));
    set(&mut input, Shape::LipCornerPullerL, 0.3 + 0.3 * s(0.2, 0.0));
    set(&mut input, Shape::LipCornerPullerR, 0.3 + 0.3 * s(0.2, 0.0));
    // A 150 ms blink every 2.7 s.
    let phase = (t % 2.7) / 0.15;
    let blink = if phase < 1.0 {
        (phase * std::f64::consts::PI).sin() as f32
    } else {
        0.0
    };
    set(&mut input, Shape::BlinkL, blink);
    set(&mut input, Shape::BlinkR, blink);
    input
}
