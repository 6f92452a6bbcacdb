//! The recording condition, judged from the input itself: whether its low
//! band is missing (a telephone's 300 Hz high-pass) and whether broadband
//! noise sits close under the speech. The tracker's defaults were tuned on
//! clean, full-band speech; on such input neither test fires and the
//! tracker is exactly the one before. When one fires,
//! [`Condition::adjust`] switches on the rule that helps in that condition
//! (the silence floor and a readier voicing for band-limited input, the
//! noise subtraction for noisy input), which a user would not know to ask
//! for.
//!
//! Both tests read only what the analysis keeps per frame (the level, the
//! band powers and a low band's power) over the whole input, so they run
//! once, before the first pass, and cost no pass over the signal.

use super::PitchParams;

/// Percentile of the frame levels taken as the speech level (the loud
/// part of the speech; robust to a few bursts).
pub const SPEECH_PERCENTILE: f64 = 90.0;
/// Frames within this many dB of the speech level are the loud frames the
/// speech's low band is measured over.
pub const LOUD_FRAMES_DB: f64 = 10.0;
/// Frames within this many dB of the noise floor are the pauses the
/// floor's spectrum is measured over.
pub const PAUSE_FRAMES_DB: f64 = 3.0;
/// Cut-off of the low band, Hz: a fourth-order Butterworth low-pass. A
/// 300 Hz high-pass of two poles takes 19 dB or more off it; a 100 Hz one
/// only its lower half.
pub const LOW_BAND_HZ: f64 = 100.0;

/// What the input says about its recording, and what was switched on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Condition {
    /// Power below [`LOW_BAND_HZ`] over the loud frames, dB re the F1
    /// band's ([`super::BANDS`]' first, about 250–900 Hz) over the same
    /// frames.
    pub low_band_db: f64,
    /// The same over the pauses (the frames near the noise floor).
    pub pause_low_band_db: f64,
    /// Power of the frication band (2.5–8 kHz) over the pauses, dB re
    /// their whole power: near 0 for broadband noise, far below for hum,
    /// rumble or a quiet room.
    pub pause_high_band_db: f64,
    /// Speech level ([`SPEECH_PERCENTILE`] of the frame levels) above the
    /// noise floor (`noise_floor_percentile`), dB.
    pub snr_db: f64,
    /// Both the speech's and the pauses' low band are missing
    /// (`low_band_db` under −`band_limit_db`, `pause_low_band_db` under
    /// −`pause_band_limit_db`): the band-limited rules apply.
    pub band_limited: bool,
    /// The floor is broadband (`pause_high_band_db` over
    /// −`noisy_high_band_db`) and close under the speech (`snr_db` under
    /// `noisy_snr_db`): the noise subtraction applies.
    pub noisy: bool,
}

/// 10·log10(a / b), finite for zero powers.
fn db(a: f64, b: f64) -> f64 {
    10.0 * ((a + 1e-20) / (b + 1e-20)).log10()
}

impl Condition {
    /// Measures the condition from per-frame levels (dB), band powers
    /// ([`super::BANDS`], linear) and low-band powers (linear), and decides
    /// with `params`' thresholds.
    pub fn assess(
        energy_db: &[f32],
        bands: &[[f32; 3]],
        low_band: &[f32],
        p: &PitchParams,
    ) -> Self {
        let floor = crate::stats::percentile(energy_db, p.noise_floor_percentile) as f64;
        let speech = crate::stats::percentile(energy_db, SPEECH_PERCENTILE) as f64;
        // Sums of [low band, F1 band, frication band, whole power].
        let (mut loud, mut pause) = ([0.0f64; 4], [0.0f64; 4]);
        for ((e, b), l) in energy_db.iter().zip(bands).zip(low_band) {
            let e = *e as f64;
            let powers = [*l as f64, b[0] as f64, b[2] as f64, 10f64.powf(e / 10.0)];
            for (sums, inside) in [
                (&mut loud, e >= speech - LOUD_FRAMES_DB),
                (&mut pause, e <= floor + PAUSE_FRAMES_DB),
            ] {
                if inside {
                    sums.iter_mut().zip(powers).for_each(|(s, v)| *s += v);
                }
            }
        }
        let low_band_db = db(loud[0], loud[1]);
        let pause_low_band_db = db(pause[0], pause[1]);
        let pause_high_band_db = db(pause[2], pause[3]);
        let snr_db = speech - floor;
        let some = loud[1] > 0.0 && pause[3] > 0.0;
        Condition {
            low_band_db,
            pause_low_band_db,
            pause_high_band_db,
            snr_db,
            band_limited: some
                && p.band_limit_db > 0.0
                && low_band_db < -p.band_limit_db
                && pause_low_band_db < -p.pause_band_limit_db,
            noisy: some && snr_db < p.noisy_snr_db && pause_high_band_db > -p.noisy_high_band_db,
        }
    }

    /// The parameters for this condition: `params` with the band-limited
    /// silence floor and voicing bias and the noisy noise subtraction where
    /// they apply (`params` itself where neither does).
    pub fn adjust(&self, params: &PitchParams) -> PitchParams {
        let mut p = params.clone();
        if self.band_limited {
            p.silence_floor_db = p.silence_floor_db.min(p.band_limited_floor_db);
            p.voicing_bias += p.band_limited_bias;
        }
        if self.noisy {
            p.noise_subtraction = p.noise_subtraction.max(p.noisy_subtraction);
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::super::{track_pitch, PitchParams, PitchTrack};
    use crate::audio::Audio;

    const RATE: u32 = 16_000;

    /// Uniform white noise in (−1, 1) from a fixed LCG.
    fn white(n: usize, seed: u32) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                2.0 * ((s >> 8) as f64 / (1u32 << 24) as f64) - 1.0
            })
            .collect()
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    /// A male voice (F0 100–130 Hz, a 1/h source through resonances at 500
    /// and 1500 Hz) in syllables with pauses, over a room's low rumble 50
    /// dB under it.
    fn speech(seconds: f64) -> Vec<f64> {
        let n = (RATE as f64 * seconds) as usize;
        let mut phase = 0.0f64;
        let resonance =
            |f: f64, centre: f64, width: f64| 1.0 / (1.0 + ((f - centre) / width).powi(2));
        let mut voice: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / RATE as f64;
                let f0 = 115.0 + 15.0 * (t * 1.3).sin();
                phase += std::f64::consts::TAU * f0 / RATE as f64;
                let syllable = (t * 4.0).fract();
                let word = (t / 2.0).fract() < 0.8;
                if !word || syllable >= 0.7 {
                    return 0.0;
                }
                let amp = (syllable / 0.7 * std::f64::consts::PI).sin();
                let v: f64 = (1..=40)
                    .map(|h| h as f64)
                    .filter(|h| h * f0 < 6000.0)
                    .map(|h| {
                        let f = h * f0;
                        let gain = 0.3
                            + 4.0 * resonance(f, 500.0, 120.0)
                            + 2.0 * resonance(f, 1500.0, 200.0);
                        gain * (h * phase).sin() / h
                    })
                    .sum();
                amp * v
            })
            .collect();
        let scale = 0.1 / rms(&voice);
        // The rumble: white noise through a one-pole low-pass at 80 Hz.
        let a = (-std::f64::consts::TAU * 80.0 / RATE as f64).exp();
        let mut y = 0.0;
        let rumble: Vec<f64> = white(n, 7)
            .into_iter()
            .map(|w| {
                y = a * y + (1.0 - a) * w;
                y
            })
            .collect();
        let rumble_scale = 0.1 * 10f64.powf(-50.0 / 20.0) / rms(&rumble);
        for (v, r) in voice.iter_mut().zip(&rumble) {
            *v = *v * scale + r * rumble_scale;
        }
        voice
    }

    /// A two-pole (RBJ, Q 0.707) high-pass at `cutoff` Hz.
    fn high_pass(x: &[f64], cutoff: f64) -> Vec<f64> {
        let w0 = std::f64::consts::TAU * cutoff / RATE as f64;
        let alpha = w0.sin() / (2.0 * std::f64::consts::FRAC_1_SQRT_2);
        let a0 = 1.0 + alpha;
        let (b0, b1) = ((1.0 + w0.cos()) / 2.0 / a0, -(1.0 + w0.cos()) / a0);
        let (a1, a2) = (-2.0 * w0.cos() / a0, (1.0 - alpha) / a0);
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        x.iter()
            .map(|&v| {
                let y = b0 * v + b1 * x1 + b0 * x2 - a1 * y1 - a2 * y2;
                (x2, x1, y2, y1) = (x1, v, y1, y);
                y
            })
            .collect()
    }

    fn track(x: &[f64], params: &PitchParams) -> PitchTrack {
        let audio = Audio {
            rate: RATE,
            samples: x.iter().map(|v| *v as f32).collect(),
        };
        track_pitch(&audio, params)
    }

    #[test]
    fn clean_speech_is_neither_band_limited_nor_noisy_and_tracked_as_before() {
        let x = speech(6.0);
        let p = track(&x, &PitchParams::default());
        let c = p.condition;
        assert!(!c.band_limited && !c.noisy, "{c:?}");
        assert!(c.snr_db > 40.0, "{c:?}");
        // With both tests off the track is the same, bit for bit.
        let off = PitchParams {
            band_limit_db: 0.0,
            noisy_snr_db: 0.0,
            ..PitchParams::default()
        };
        let q = track(&x, &off);
        assert_eq!((&p.f0_hz, &p.strength), (&q.f0_hz, &q.strength));
        assert!(p.f0_hz.iter().filter(|f| **f > 0.0).count() > 200);
        // A 100 Hz high-pass (a rumble filter) is not a telephone band.
        let c = track(&high_pass(&x, 100.0), &PitchParams::default()).condition;
        assert!(!c.band_limited && !c.noisy, "{c:?}");
    }

    #[test]
    fn a_telephone_band_is_band_limited() {
        // 300 Hz, four poles: the low edge of a telephone channel.
        let x = high_pass(&high_pass(&speech(6.0), 300.0), 300.0);
        let p = track(&x, &PitchParams::default());
        let c = p.condition;
        assert!(c.band_limited && !c.noisy, "{c:?}");
        let adjusted = c.adjust(&PitchParams::default());
        assert_eq!(adjusted.silence_floor_db, 25.0);
        assert!(adjusted.voicing_bias > PitchParams::default().voicing_bias);
        // Turned off, the test measures the same and does not fire.
        let off = PitchParams {
            band_limit_db: 0.0,
            ..PitchParams::default()
        };
        assert!(
            track(&x, &off).condition
                == super::Condition {
                    band_limited: false,
                    ..c
                }
        );
    }

    #[test]
    fn white_noise_under_the_speech_is_noisy() {
        let clean = speech(6.0);
        let noise = white(clean.len(), 99);
        let scale = rms(&clean) * 10f64.powf(-15.0 / 20.0) / rms(&noise);
        let x: Vec<f64> = clean
            .iter()
            .zip(&noise)
            .map(|(c, n)| c + n * scale)
            .collect();
        let c = track(&x, &PitchParams::default()).condition;
        assert!(c.noisy && !c.band_limited, "{c:?}");
        assert!(c.snr_db < 25.0 && c.pause_high_band_db > -6.0, "{c:?}");
        assert!(c.adjust(&PitchParams::default()).noise_subtraction == 0.5);
        // A hum as loud is not broadband: no noise subtraction.
        let hum: Vec<f64> = (0..clean.len())
            .map(|i| (std::f64::consts::TAU * 60.0 * i as f64 / RATE as f64).sin())
            .collect();
        let scale = rms(&clean) * 10f64.powf(-15.0 / 20.0) / rms(&hum);
        let x: Vec<f64> = clean.iter().zip(&hum).map(|(c, n)| c + n * scale).collect();
        let c = track(&x, &PitchParams::default()).condition;
        assert!(!c.noisy && c.snr_db < 25.0, "{c:?}");
    }
}
