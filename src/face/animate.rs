//! Face animation from speech: the mouth and jaw (from the phones or the
//! loudness, as the caller chooses), the brows and upper face from the
//! voice ([`super::brows`]), blinks with the timing statistics of real
//! blinking, and gaze timed to speech ([`super::gaze::plan`]). One set of 46 weights
//! and a gaze direction per feature frame (120 per second), so the face
//! lines up with the head track frame for frame.
//!
//! Mouth: [`super::mouth`], by the driver the caller chose in
//! [`FaceParams::mouth`].
//!
//! Blinks: about 20 a minute (Bentivoglio et al. 1997 measured 17/min at
//! rest and 26/min in conversation), intervals gamma-distributed with at
//! least 0.6 s between blinks, a blink moved to the start of a pause when one
//! comes up (speakers blink at phrase boundaries), each a fast close
//! (~75 ms), a short hold and a slower opening (~160 ms); large gaze
//! shifts bring a blink of their own (see [`super::gaze`]).
//!
//! Every random draw comes from `random` keyed by (seed, stream, event), so
//! the whole animation is a pure function of the audio and the seed.

use super::brows::{upper_face, BrowParams};
use super::gaze::{plan, LookAt, EVOKED_BLINK_DEG};
use super::mouth::{mouth, MouthDriver};
use crate::prosody::Prosody;
use crate::random::{uniform, Stream};
use crate::shapes::Shape;
use crate::shapes::SHAPE_COUNT;
use crate::stats::percentile;

/// Face animation settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceParams {
    pub seed: u64,
    /// Mean blinks per minute.
    pub blinks_per_minute: f64,
    /// Scales all mouth shapes (0 keeps the mouth closed).
    pub mouth_gain: f32,
    /// Gaze spread, degrees (standard deviation of fixation targets in yaw;
    /// half of it in pitch). 0 keeps the eyes on the camera.
    pub gaze_spread_deg: f64,
    /// What drives the mouth.
    pub mouth: MouthDriver,
    /// Where the eyes address (the camera unless `--look-at` says).
    pub look_at: LookAt,
}

impl Default for FaceParams {
    fn default() -> Self {
        FaceParams {
            seed: 1,
            blinks_per_minute: 20.0,
            mouth_gain: 1.0,
            gaze_spread_deg: 3.0,
            mouth: MouthDriver::Loudness,
            look_at: LookAt::Camera,
        }
    }
}

/// Per-frame face animation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceTrack {
    pub weights: Vec<[f32; SHAPE_COUNT]>,
    /// Fixation directions in the world (yaw, pitch), before the eyes
    /// counter-rotate against the head.
    pub gaze: Vec<(f32, f32)>,
    /// Whether the eyes are averted from the target in each frame.
    pub averted: Vec<bool>,
}

impl FaceTrack {
    /// The jaw-drop weight per frame (the mouth opening), for evaluation.
    pub fn jaw_open(&self) -> Vec<f32> {
        self.weights.iter().map(|w| w[Shape::JawDrop]).collect()
    }
}

/// Frames where a pause begins: speech (voiced, or loud) followed by at
/// least 0.25 s of quiet, unvoiced frames.
fn pause_starts(prosody: &Prosody) -> Vec<usize> {
    let top = percentile(&prosody.energy_db, 95.0);
    let quiet: Vec<bool> = (0..prosody.len())
        .map(|j| prosody.f0_hz[j] == 0.0 && prosody.energy_db[j] < top - 25.0)
        .collect();
    let min = (0.25 * prosody.frame_rate) as usize;
    let mut out = Vec::new();
    let mut j = 1;
    while j < quiet.len() {
        if quiet[j] && !quiet[j - 1] {
            let start = j;
            while j < quiet.len() && quiet[j] {
                j += 1;
            }
            if j - start >= min {
                out.push(start);
            }
        } else {
            j += 1;
        }
    }
    out
}

/// Gamma(shape k = 3) variate with mean `mean`, from three uniforms.
fn gamma3(seed: u64, stream: Stream, index: u64, mean: f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..3 {
        sum -= uniform(seed, stream, 3 * index + i).max(1e-12).ln();
    }
    sum * mean / 3.0
}

/// One blink's lid closure (0 open, 1 closed) drawn into `out` from
/// `start` seconds, its phases scaled by `scale`.
fn draw_blink(out: &mut [f32], start: f64, scale: f64, fr: f64) {
    let (close, hold, open) = (0.075 * scale, 0.025 * scale, 0.16 * scale);
    let a = (start * fr).floor().max(0.0) as usize;
    let b = (((start + close + hold + open) * fr).ceil() as usize).min(out.len());
    for (j, slot) in out.iter_mut().enumerate().take(b).skip(a) {
        let x = j as f64 / fr - start;
        let v = if x < 0.0 {
            0.0
        } else if x < close {
            let u = x / close;
            u * u * (3.0 - 2.0 * u)
        } else if x < close + hold {
            1.0
        } else {
            let u = ((x - close - hold) / open).min(1.0);
            1.0 - u * u * (3.0 - 2.0 * u)
        };
        *slot = slot.max(v as f32);
    }
}

/// A gaze-evoked blink is left out when another blink starts within this
/// many seconds of it (that blink is already closing with the saccade).
const EVOKED_BLINK_GAP_S: f64 = 0.05;

/// Blink amount (0 open, 1 closed) per frame; `evoked` are the start
/// times (s) of saccades that bring a blink of their own.
pub fn blinks(prosody: &Prosody, params: &FaceParams, evoked: &[f64]) -> Vec<f32> {
    let frames = prosody.len();
    let fr = prosody.frame_rate;
    let mut out = vec![0.0f32; frames];
    if params.blinks_per_minute <= 0.0 || frames == 0 {
        return out;
    }
    let mean = 60.0 / params.blinks_per_minute;
    let pauses: Vec<f64> = pause_starts(prosody)
        .iter()
        .map(|j| *j as f64 / fr)
        .collect();
    let duration = frames as f64 / fr;
    let mut t = 0.3 + uniform(params.seed, Stream::Blinks, 0) * mean;
    let mut event = 1u64;
    let mut last = f64::NEG_INFINITY;
    let mut starts = Vec::new();
    while t < duration {
        // A pause starting before the planned blink (and long enough after
        // the last one) takes the blink, most of the time.
        if let Some(&p) = pauses.iter().find(|&&p| p > last + 0.6 && p < t) {
            if uniform(params.seed, Stream::BlinkAtPause, event) < 0.7 {
                t = p + 0.05;
            }
        }
        let scale = 0.8 + 0.5 * uniform(params.seed, Stream::BlinkSpeed, event);
        let start = t;
        draw_blink(&mut out, start, scale, fr);
        starts.push(start);
        last = start;
        t = start
            + 0.26 * scale
            + 0.6f64.max(gamma3(params.seed, Stream::Blinks, event, mean) - 0.3);
        event += 1;
    }
    // Large gaze shifts blink on their own (at their start, normal speed).
    for &s in evoked {
        if starts.iter().all(|b| (b - s).abs() > EVOKED_BLINK_GAP_S) {
            draw_blink(&mut out, s, 1.0, fr);
            starts.push(s);
        }
    }
    out
}

/// How many frames the right lid trails the left in a blink.
const BLINK_LAG_FRAMES: usize = 1;

/// The whole face animation for `prosody`, the mouth by `params.mouth`.
pub fn animate(prosody: &Prosody, params: &FaceParams) -> FaceTrack {
    let m = mouth(prosody, params.mouth, params.mouth_gain);
    let g = plan(prosody, params);
    let evoked: Vec<f64> = g
        .saccades
        .iter()
        .filter(|s| s.amplitude_deg >= EVOKED_BLINK_DEG)
        .map(|s| s.start_s)
        .collect();
    let b = blinks(prosody, params, &evoked);
    let upper = upper_face(prosody, &BrowParams::default());
    let weights = (0..prosody.len())
        .map(|j| {
            let mut w = [0f32; SHAPE_COUNT];
            for (shape, v) in &m[j] {
                w[*shape] = v.clamp(0.0, 1.0);
            }
            w[Shape::BlinkL] = b[j].clamp(0.0, 1.0);
            // The right lid trails the left by a frame (about 8 ms): the
            // two lids of a real blink are close but not identical.
            w[Shape::BlinkR] = b[j.saturating_sub(BLINK_LAG_FRAMES)].clamp(0.0, 1.0);
            for (pair, v) in [
                (
                    [Shape::InnerBrowRaiserL, Shape::InnerBrowRaiserR],
                    upper.inner[j],
                ),
                (
                    [Shape::OuterBrowRaiserL, Shape::OuterBrowRaiserR],
                    upper.outer[j],
                ),
                ([Shape::BrowLowererL, Shape::BrowLowererR], upper.lower[j]),
                (
                    [Shape::UpperLidRaiserL, Shape::UpperLidRaiserR],
                    upper.wide[j],
                ),
            ] {
                for s in pair {
                    w[s] = v;
                }
            }
            w
        })
        .collect();
    FaceTrack {
        weights,
        gaze: g.world,
        averted: g.averted,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::audio::Audio;
    use crate::pitch::PitchParams;

    fn speech_like(seconds: f64) -> Audio {
        let rate = 16_000;
        let mut phase = 0.0f64;
        let samples = (0..(seconds * rate as f64) as usize)
            .map(|i| {
                let t = i as f64 / rate as f64;
                phase += std::f64::consts::TAU * 130.0 / rate as f64;
                // 1.5 s of "speech", then 1 s of silence, repeated.
                let on = (t % 2.5) < 1.5;
                let syllable = ((t * 5.0).fract() * std::f64::consts::PI).sin();
                let v: f64 = (1..=10).map(|h| (h as f64 * phase).sin() / h as f64).sum();
                if on {
                    (0.3 * syllable * v) as f32
                } else {
                    0.0
                }
            })
            .collect();
        Audio { rate, samples }
    }

    #[test]
    fn mouth_opens_with_speech_and_closes_in_silence() {
        let audio = speech_like(5.0);
        let prosody = crate::prosody::analyse(&audio, &PitchParams::default());
        let face = animate(&prosody, &FaceParams::default());
        let jaw = face.jaw_open();
        let mean = |a: f64, b: f64| {
            let (i, k) = ((a * 120.0) as usize, (b * 120.0) as usize);
            jaw[i..k].iter().sum::<f32>() / (k - i) as f32
        };
        assert!(mean(0.2, 1.3) > 0.15, "speaking: {}", mean(0.2, 1.3));
        assert!(mean(1.8, 2.3) < 0.01, "silent: {}", mean(1.8, 2.3));
        // The opening follows the syllables (5 a second): it varies.
        let sp = &jaw[24..156];
        let max = sp.iter().cloned().fold(0.0, f32::max);
        let min = sp.iter().cloned().fold(1.0, f32::min);
        assert!(max - min > 0.1, "{min}..{max}");
        assert!(face
            .weights
            .iter()
            .flatten()
            .all(|w| (0.0..=1.0).contains(w)));
    }

    #[test]
    fn blinks_have_realistic_rate_and_shape_and_depend_only_on_the_seed() {
        let audio = speech_like(120.0);
        let prosody = crate::prosody::analyse(&audio, &PitchParams::default());
        let params = FaceParams::default();
        let b = blinks(&prosody, &params, &[]);
        // Count closures.
        let mut count = 0;
        let mut closed_frames = 0;
        for j in 1..b.len() {
            if b[j] >= 0.99 && b[j - 1] < 0.99 {
                count += 1;
            }
            if b[j] > 0.5 {
                closed_frames += 1;
            }
        }
        // The rate is a property of the process, not of one seed: its mean
        // over ten seeds (this signal pauses every 2.5 s, and pauses pull
        // blinks forward, so it sits above the 20/min of steady speech).
        let closures = |b: &[f32]| {
            (1..b.len())
                .filter(|&j| b[j] >= 0.99 && b[j - 1] < 0.99)
                .count()
        };
        let per_minute = (1..=10)
            .map(|seed| {
                closures(&blinks(&prosody, &FaceParams { seed, ..params }, &[])) as f64 / 2.0
            })
            .sum::<f64>()
            / 10.0;
        assert!(
            (12.0..=30.0).contains(&per_minute),
            "{per_minute} blinks/min"
        );
        // Each blink is more than half closed for roughly 100–200 ms.
        let mean_closed_ms = closed_frames as f64 / count as f64 / 120.0 * 1000.0;
        assert!(
            (80.0..=220.0).contains(&mean_closed_ms),
            "{mean_closed_ms} ms"
        );
        assert_eq!(b, blinks(&prosody, &params, &[]));
        assert_ne!(b, blinks(&prosody, &FaceParams { seed: 9, ..params }, &[]));
        // Blinks gather at pause starts (every 2.5 s, at 1.5 s).
        let at_pauses = (1..b.len())
            .filter(|&j| b[j] >= 0.99 && b[j - 1] < 0.99)
            .filter(|&j| {
                let t = j as f64 / 120.0 % 2.5;
                (1.5..1.8).contains(&t)
            })
            .count();
        assert!(at_pauses * 3 > count, "{at_pauses} of {count} at pauses");
    }

    #[test]
    fn the_right_lid_trails_the_left() {
        let audio = speech_like(20.0);
        let prosody = crate::prosody::analyse(&audio, &PitchParams::default());
        let w = animate(&prosody, &FaceParams::default()).weights;
        let left: Vec<f32> = w.iter().map(|w| w[Shape::BlinkL]).collect();
        let right: Vec<f32> = w.iter().map(|w| w[Shape::BlinkR]).collect();
        assert_ne!(left, right);
        assert!(left.iter().any(|v| *v > 0.99));
        assert_eq!(
            &right[BLINK_LAG_FRAMES..],
            &left[..left.len() - BLINK_LAG_FRAMES]
        );
    }
}
