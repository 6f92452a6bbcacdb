//! The mouth from the loudness and spectral shape, for recordings without
//! phones. Three band energies (F1 region 250–900 Hz, F2 region 900–2500 Hz,
//! frication 2.5–8 kHz) over 25 ms windows: the loudness opens the jaw and
//! parts the lips; F2-region energy (front vowels) stretches the lips;
//! energy concentrated low (rounded back vowels) puckers them; frication
//! raises the upper lip a little. (Letting the F1 share open the jaw further
//! lowered the correlation with captured jaws, so the jaw follows loudness
//! alone.) Everything is gated shut away from voiced sound and smoothed
//! with zero phase, so the lips move slightly ahead of the sound.

use crate::prosody::Prosody;
use crate::shapes::Shape;
use crate::stats::smooth_zero_phase;

/// Smoothing time constant of every control, seconds.
const SMOOTHING_S: f64 = 0.03;

/// The shapes this driver sets, per frame, scaled by `gain`.
pub fn mouth(prosody: &Prosody, gain: f32) -> Vec<[(Shape, f32); 10]> {
    let frames = prosody.len();
    let fr = prosody.frame_rate;
    let band = |k: usize| -> Vec<f64> { prosody.bands.iter().map(|b| b[k] as f64).collect() };
    let (low, mid, high) = (band(0), band(1), band(2));
    let loudness = super::loudness(prosody);
    let mut jaw = Vec::with_capacity(frames);
    let mut part = Vec::with_capacity(frames);
    let mut wide = Vec::with_capacity(frames);
    let mut round = Vec::with_capacity(frames);
    let mut upper = Vec::with_capacity(frames);
    for j in 0..frames {
        let loud = loudness[j];
        let total = (low[j] + mid[j] + high[j]).max(1e-20);
        let (ls, ms, hs) = (
            (low[j] / total) as f32,
            (mid[j] / total) as f32,
            (high[j] / total) as f32,
        );
        let voiced = prosody.f0_hz[j] > 0.0;
        let voicing = if voiced { 1.0 } else { 0.45 };
        jaw.push(0.8 * loud.powf(1.5) * if voiced { 1.0 } else { 0.8 });
        part.push((1.3 * loud.powf(1.2)).min(1.0) * if voiced { 1.0 } else { 0.7 });
        wide.push(loud * ((ms - 0.25) * 2.5).clamp(0.0, 1.0));
        round.push(loud * ((ls - 0.7) * 3.5).clamp(0.0, 1.0) * voicing);
        upper.push(loud * (hs * 1.5).min(1.0) * 0.4);
    }
    let gate = super::near_voice(prosody);
    let [jaw, part, wide, round, upper] = [jaw, part, wide, round, upper].map(|mut v| {
        for (x, g) in v.iter_mut().zip(&gate) {
            *x *= g;
        }
        smooth_zero_phase(&v, SMOOTHING_S, fr)
    });
    (0..frames)
        .map(|j| {
            let g = gain;
            [
                (Shape::JawDrop, g * jaw[j]),
                (Shape::LipsPart, g * part[j]),
                (Shape::LipStretcherL, g * 0.6 * wide[j]),
                (Shape::LipStretcherR, g * 0.6 * wide[j]),
                (Shape::LipPucker, g * 0.7 * round[j]),
                (Shape::LipFunneler, g * 0.5 * round[j]),
                (Shape::UpperLipRaiserL, g * upper[j]),
                (Shape::UpperLipRaiserR, g * upper[j]),
                // Both sides alike, as every other paired shape here (the
                // first version set the left one only).
                (Shape::LowerLipDepressorL, g * 0.3 * jaw[j]),
                (Shape::LowerLipDepressorR, g * 0.3 * jaw[j]),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mouth_is_symmetric_left_and_right() {
        // A loud voiced second after a quiet one, energy in every band.
        let frames = 240;
        let prosody = Prosody {
            frame_rate: 120.0,
            f0_hz: (0..frames)
                .map(|j| if j < 120 { 0.0 } else { 120.0 })
                .collect(),
            energy_db: (0..frames)
                .map(|j| if j < 120 { -80.0 } else { -10.0 })
                .collect(),
            bands: vec![[1.0, 1.0, 0.5]; frames],
            ..Default::default()
        };
        let weights = mouth(&prosody, 1.0);
        let of = |frame: &[(Shape, f32)], shape: Shape| {
            frame.iter().find(|(s, _)| *s == shape).map(|(_, v)| *v)
        };
        let frame = &weights[180];
        let pairs = [
            (Shape::LipStretcherL, Shape::LipStretcherR),
            (Shape::UpperLipRaiserL, Shape::UpperLipRaiserR),
            (Shape::LowerLipDepressorL, Shape::LowerLipDepressorR),
        ];
        for (left, right) in pairs {
            assert_eq!(of(frame, left), of(frame, right), "{left:?} and {right:?}");
            assert!(
                of(frame, left).is_some_and(|v| v > 0.0),
                "{left:?} is not driven"
            );
        }
    }
}
