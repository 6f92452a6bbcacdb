//! Gesture-level scores of a leave-one-take-out run, real beside
//! synthesized: nods (rate per minute, and the share whose peak lies within
//! ±150 ms of a prosodic accent, with the share of speech time that is that
//! near an accent as the chance level), how much the head slows in pauses
//! (mean angular speed in pauses over that in speech), the motion above
//! 3 Hz (RMS of the high-passed angles), and the per-axis spread per
//! capture type. The pause test here uses the pitch tracker's voicing
//! (unvoiced for at least [`PAUSE_S`]), not the energy rule synthesis
//! settles on, so the two are not the same measurement.

use super::metrics::angular_speed;
use super::naturalness::{axis_spread, median};
use super::protocol::TakeScores;
use crate::model::capture::{high_pass_rms, Capture};
use crate::model::nods::detect;
use crate::motion::Pose;

/// An unvoiced stretch at least this long is a pause, seconds.
pub const PAUSE_S: f64 = 0.3;
/// A nod peak this close to an accent is on it, seconds.
pub const ON_ACCENT_S: f64 = 0.15;

/// The gesture scores of one motion of one take.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gestures {
    pub nods_per_minute: f64,
    /// Share of nods on an accent (`None` without nods).
    pub nods_on_accent: Option<f64>,
    /// Mean speed in pauses / in speech (`None` without both).
    pub pause_speed_ratio: Option<f64>,
    /// RMS of the angles high-passed at 3 Hz, degrees.
    pub high_pass_rms_deg: f64,
    pub spread: [f64; 3],
}

/// Pause frames of `f0_hz`: inside unvoiced runs of at least [`PAUSE_S`].
pub fn pause_frames(f0_hz: &[f32], rate: f64) -> Vec<bool> {
    let min = (PAUSE_S * rate).round() as usize;
    let mut out = vec![false; f0_hz.len()];
    let mut j = 0;
    while j < f0_hz.len() {
        if f0_hz[j] > 0.0 {
            j += 1;
            continue;
        }
        let start = j;
        while j < f0_hz.len() && f0_hz[j] <= 0.0 {
            j += 1;
        }
        if j - start >= min {
            out[start..j].iter_mut().for_each(|p| *p = true);
        }
    }
    out
}

/// The scores of `poses` (at `rate`) against the take's audio: its F0 and
/// accent frames.
pub fn gestures(poses: &[Pose], f0_hz: &[f32], accents: &[usize], rate: f64) -> Gestures {
    let (on, nods) = nods_near(poses, accents, rate);
    let minutes = poses.len() as f64 / rate / 60.0;
    let speed = angular_speed(poses, rate);
    let pauses = pause_frames(f0_hz, rate);
    let (mut ps, mut pn, mut ss, mut sn) = (0f64, 0usize, 0f64, 0usize);
    for (v, p) in speed.iter().zip(&pauses) {
        if *p {
            (ps, pn) = (ps + v, pn + 1);
        } else {
            (ss, sn) = (ss + v, sn + 1);
        }
    }
    let angles: Vec<[f32; 3]> = poses.iter().map(|p| [p.pitch, p.yaw, p.roll]).collect();
    Gestures {
        nods_per_minute: if minutes > 0.0 {
            nods as f64 / minutes
        } else {
            0.0
        },
        nods_on_accent: (nods > 0).then(|| on as f64 / nods as f64),
        pause_speed_ratio: (pn > 0 && sn > 0 && ss > 0.0)
            .then(|| (ps / pn as f64) / (ss / sn as f64)),
        high_pass_rms_deg: high_pass_rms(std::iter::once(angles.as_slice()), rate, None),
        spread: axis_spread(poses),
    }
}

/// The nods of `poses`' pitch whose peak lies within [`ON_ACCENT_S`] of one
/// of `frames` (accents, or stressed vowels' centres), and all its nods.
pub fn nods_near(poses: &[Pose], frames: &[usize], rate: f64) -> (usize, usize) {
    let pitch: Vec<f32> = poses.iter().map(|p| p.pitch).collect();
    let nods = detect(&pitch, rate);
    let near = (ON_ACCENT_S * rate).round() as usize;
    let on = nods
        .iter()
        .filter(|n| {
            let f = (n.peak_s * rate).round() as usize;
            frames.iter().any(|a| a.abs_diff(f) <= near)
        })
        .count();
    (on, nods.len())
}

/// Share of the frames of speech (not pause) within [`ON_ACCENT_S`] of an
/// accent: how often a nod placed at random in speech would count as on
/// one.
pub fn chance_on_accent(f0_hz: &[f32], accents: &[usize], rate: f64) -> f64 {
    let (hit, speech) = speech_near(f0_hz, accents, rate);
    hit as f64 / speech.max(1) as f64
}

/// The frames of speech (not pause) within [`ON_ACCENT_S`] of one of
/// `frames`, and all frames of speech.
pub fn speech_near(f0_hz: &[f32], accents: &[usize], rate: f64) -> (usize, usize) {
    let pauses = pause_frames(f0_hz, rate);
    let close = close_frames(f0_hz.len(), accents, rate);
    let speech = pauses.iter().filter(|p| !**p).count();
    let hit = close
        .iter()
        .zip(&pauses)
        .filter(|(c, p)| **c && !**p)
        .count();
    (hit, speech)
}

/// Which of `len` frames lie within [`ON_ACCENT_S`] of one of `frames`.
fn close_frames(len: usize, frames: &[usize], rate: f64) -> Vec<bool> {
    let near = (ON_ACCENT_S * rate).round() as usize;
    let mut close = vec![false; len];
    for &a in frames {
        for c in close
            .iter_mut()
            .take((a + near + 1).min(len))
            .skip(a.saturating_sub(near))
        {
            *c = true;
        }
    }
    close
}

/// How many of `len` frames, pauses included, lie within [`ON_ACCENT_S`]
/// of one of `frames`: the chance level of a nod placed anywhere.
pub fn frames_near(len: usize, frames: &[usize], rate: f64) -> usize {
    close_frames(len, frames, rate)
        .iter()
        .filter(|c| **c)
        .count()
}

/// Medians over takes of one capture type (or all: `None`), real and
/// synthesized.
#[derive(Clone, Debug, Default)]
pub struct GestureSummary {
    pub capture: Option<Capture>,
    pub takes: usize,
    pub real: Gestures,
    pub synthesized: Gestures,
    pub chance_on_accent: f64,
    /// Nods on the primary-stressed vowels of the takes with an aligned
    /// transcript (`None` without any).
    pub stress: Option<StressSummary>,
}

/// Nods whose peak lies near a stressed vowel, and all nods, summed over
/// takes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NodsNear {
    pub on: usize,
    pub nods: usize,
}

impl NodsNear {
    fn add(self, (on, nods): (usize, usize)) -> NodsNear {
        NodsNear {
            on: self.on + on,
            nods: self.nods + nods,
        }
    }

    /// The share on stress (`None` without nods).
    pub fn share(&self) -> Option<f64> {
        (self.nods > 0).then(|| self.on as f64 / self.nods as f64)
    }

    /// One-sided binomial p of at least this many nods on stress if each
    /// fell there with probability `chance` (nods taken as independent).
    pub fn p_above(&self, chance: f64) -> f64 {
        binomial_at_least(self.on, self.nods, chance)
    }
}

/// Nods on primary-stressed vowels over the takes with an aligned
/// transcript, pooled: the real motion, the synthesized one (from audio
/// alone, as in the other columns), the one synthesized with the
/// transcript's stress, and the mismatched-audio baseline, all against the
/// take's own stressed vowels; and the chance level, the pooled share of
/// speech frames within [`ON_ACCENT_S`] of one (and of all frames, pauses
/// included, where nods also fall).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StressSummary {
    pub takes: usize,
    pub real: NodsNear,
    pub synthesized: NodsNear,
    pub with_transcript: NodsNear,
    pub mismatched: NodsNear,
    pub speech_near: usize,
    pub speech: usize,
    pub frames_near: usize,
    pub frames: usize,
}

impl StressSummary {
    pub fn chance(&self) -> f64 {
        self.speech_near as f64 / self.speech.max(1) as f64
    }

    /// The chance level over all frames, pauses included.
    pub fn chance_all_frames(&self) -> f64 {
        self.frames_near as f64 / self.frames.max(1) as f64
    }
}

/// P(X ≥ k) for X binomial with `n` trials of probability `p`.
pub fn binomial_at_least(k: usize, n: usize, p: f64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if k > n || p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return 1.0;
    }
    // log pmf(j) by the ratio pmf(j + 1) / pmf(j) = (n − j) / (j + 1) · p / (1 − p).
    let ratio = (p / (1.0 - p)).ln();
    let mut log_pmf = n as f64 * (1.0 - p).ln();
    let mut terms = Vec::with_capacity(n + 1 - k);
    for j in 0..=n {
        if j >= k {
            terms.push(log_pmf);
        }
        log_pmf += ((n - j) as f64 / (j + 1) as f64).ln() + ratio;
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (top + terms.iter().map(|t| (t - top).exp()).sum::<f64>().ln())
        .exp()
        .min(1.0)
}

/// The stress summary of takes (those with an aligned transcript count).
fn stress_of(takes: &[&TakeScores], rate: f64) -> Option<StressSummary> {
    let mut out = StressSummary::default();
    for t in takes {
        let Some(with_transcript) = &t.with_transcript else {
            continue;
        };
        out.takes += 1;
        out.real = out.real.add(nods_near(&t.real, &t.stressed, rate));
        out.synthesized = out
            .synthesized
            .add(nods_near(&t.synthesized, &t.stressed, rate));
        out.with_transcript =
            out.with_transcript
                .add(nods_near(with_transcript, &t.stressed, rate));
        out.mismatched = out
            .mismatched
            .add(nods_near(&t.mismatched, &t.stressed, rate));
        let (near, speech) = speech_near(&t.f0_hz, &t.stressed, rate);
        out.speech_near += near;
        out.speech += speech;
        out.frames_near += frames_near(t.f0_hz.len(), &t.stressed, rate);
        out.frames += t.f0_hz.len();
    }
    (out.takes > 0).then_some(out)
}

fn median_of(rows: &[Gestures]) -> Gestures {
    let opt = |f: fn(&Gestures) -> Option<f64>| {
        let v: Vec<f64> = rows.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| median(&v))
    };
    let all = |f: fn(&Gestures) -> f64| median(&rows.iter().map(f).collect::<Vec<_>>());
    Gestures {
        nods_per_minute: all(|g| g.nods_per_minute),
        nods_on_accent: opt(|g| g.nods_on_accent),
        pause_speed_ratio: opt(|g| g.pause_speed_ratio),
        high_pass_rms_deg: all(|g| g.high_pass_rms_deg),
        spread: [
            all(|g| g.spread[0]),
            all(|g| g.spread[1]),
            all(|g| g.spread[2]),
        ],
    }
}

/// Summaries of a leave-one-take-out run: all takes, then each capture
/// type present.
pub fn summarise(takes: &[TakeScores], rate: f64) -> Vec<GestureSummary> {
    let rows: Vec<(Capture, Gestures, Gestures, f64, &TakeScores)> = takes
        .iter()
        .map(|t| {
            (
                t.capture,
                gestures(&t.real, &t.f0_hz, &t.accents, rate),
                gestures(&t.synthesized, &t.f0_hz, &t.accents, rate),
                chance_on_accent(&t.f0_hz, &t.accents, rate),
                t,
            )
        })
        .collect();
    let group = |keep: &dyn Fn(Capture) -> bool, capture| {
        let sel: Vec<_> = rows.iter().filter(|r| keep(r.0)).collect();
        (!sel.is_empty()).then(|| GestureSummary {
            capture,
            takes: sel.len(),
            real: median_of(&sel.iter().map(|r| r.1).collect::<Vec<_>>()),
            synthesized: median_of(&sel.iter().map(|r| r.2).collect::<Vec<_>>()),
            chance_on_accent: median(&sel.iter().map(|r| r.3).collect::<Vec<_>>()),
            stress: stress_of(&sel.iter().map(|r| r.4).collect::<Vec<_>>(), rate),
        })
    };
    let mut out: Vec<GestureSummary> = group(&|_| true, None).into_iter().collect();
    for c in Capture::ALL {
        out.extend(group(&|x| x == c, Some(c)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pauses_slow_speech_and_nods_count_on_accents() {
        let rate = 120.0;
        // 4 s: voiced but for a 1 s pause in the middle.
        let f0: Vec<f32> = (0..480)
            .map(|j| if (180..300).contains(&j) { 0.0 } else { 120.0 })
            .collect();
        let pauses = pause_frames(&f0, rate);
        assert_eq!(pauses.iter().filter(|p| **p).count(), 120);
        // Motion twice as fast in speech as in the pause, nods at 0.5 and
        // 3.5 s; accents at 0.55 s (near the first) and 2.0 s.
        let poses: Vec<Pose> = nodding(&[0.5, 3.5])
            .into_iter()
            .enumerate()
            .map(|(j, mut p)| {
                for k in 0..j {
                    p.yaw += if (180..300).contains(&k) { 0.05 } else { 0.1 };
                }
                p
            })
            .collect();
        let accents = [66usize, 240];
        let g = gestures(&poses, &f0, &accents, rate);
        assert!((g.nods_per_minute - 30.0).abs() < 1e-9, "{g:?}");
        assert_eq!(g.nods_on_accent, Some(0.5));
        let r = g.pause_speed_ratio.unwrap();
        assert!(r > 0.4 && r < 0.6, "{r}");
        let chance = chance_on_accent(&f0, &accents, rate);
        // 37 frames near the first accent, in speech, of 360 speech frames
        // (the second accent lies in the pause).
        assert!((chance - 37.0 / 360.0).abs() < 1e-9, "{chance}");
    }

    /// 4 s at 120 frames/s, still but for 3° nods centred at `centres`
    /// seconds.
    fn nodding(centres: &[f32]) -> Vec<Pose> {
        (0..480)
            .map(|j| {
                let t = j as f32 / 120.0;
                let mut pitch = 0.0;
                for c in centres {
                    let x = (t - c) / 0.3 + 0.5;
                    if (0.0..=1.0).contains(&x) {
                        pitch += 1.5 * (1.0 - (2.0 * std::f32::consts::PI * x).cos());
                    }
                }
                Pose::new(pitch, 0.0, 0.0)
            })
            .collect()
    }

    #[test]
    fn nods_on_stressed_vowels_are_pooled_per_capture_against_chance() {
        let rate = 120.0;
        let f0: Vec<f32> = (0..480)
            .map(|j| if (180..300).contains(&j) { 0.0 } else { 120.0 })
            .collect();
        // Stressed vowels centred at 0.55 s and 3.0 s (both in speech).
        let stressed = vec![66usize, 360];
        let take = |capture, with_transcript: Option<Vec<Pose>>| TakeScores {
            // Nods at 0.5 s (on the first vowel) and 3.5 s (0.5 s past the
            // second: off).
            real: nodding(&[0.5, 3.5]),
            synthesized: nodding(&[]),
            mismatched: nodding(&[1.2]),
            f0_hz: f0.clone(),
            accents: vec![],
            stressed: stressed.clone(),
            with_transcript,
            capture,
            ..Default::default()
        };
        let takes = [
            take(Capture::Video, Some(nodding(&[0.55, 3.0]))),
            take(Capture::Video, Some(nodding(&[3.1]))),
            // No transcript: left out of the stress score.
            take(Capture::Optical, None),
        ];
        let summaries = summarise(&takes, rate);
        let all = summaries[0].stress.expect("stress over all takes");
        assert_eq!(all.takes, 2);
        assert_eq!(all.real, NodsNear { on: 2, nods: 4 });
        assert_eq!(all.synthesized, NodsNear { on: 0, nods: 0 });
        assert_eq!(all.synthesized.share(), None);
        assert_eq!(all.with_transcript, NodsNear { on: 3, nods: 3 });
        assert_eq!(all.mismatched, NodsNear { on: 0, nods: 2 });
        // 37 frames near each vowel, of 360 speech frames, in each take.
        assert_eq!((all.speech_near, all.speech), (148, 720));
        assert_eq!((all.frames_near, all.frames), (148, 960));
        let video = summaries
            .iter()
            .find(|g| g.capture == Some(Capture::Video))
            .unwrap();
        assert_eq!(video.stress, Some(all));
        let optical = summaries
            .iter()
            .find(|g| g.capture == Some(Capture::Optical))
            .unwrap();
        assert_eq!(optical.takes, 1);
        assert_eq!(optical.stress, None);
    }

    #[test]
    fn binomial_tail_matches_the_sum_of_its_terms() {
        assert!((binomial_at_least(2, 3, 0.5) - 0.5).abs() < 1e-12);
        assert!((binomial_at_least(3, 3, 0.5) - 0.125).abs() < 1e-12);
        assert_eq!(binomial_at_least(0, 5, 0.3), 1.0);
        assert_eq!(binomial_at_least(6, 5, 0.3), 0.0);
        // Against the terms summed directly, C(n, j) by products.
        let (n, p) = (40usize, 0.76f64);
        for k in [20usize, 30, 35, 40] {
            let mut sum = 0.0;
            for j in k..=n {
                let mut c = 1.0f64;
                for i in 0..j {
                    c *= (n - i) as f64 / (i + 1) as f64;
                }
                sum += c * p.powi(j as i32) * (1.0 - p).powi((n - j) as i32);
            }
            let got = binomial_at_least(k, n, p);
            assert!(
                (got - sum).abs() < 1e-9 * sum.max(1e-300),
                "{k}: {got} vs {sum}"
            );
        }
        // Large counts do not underflow: 138 of 193 at 0.76 is below
        // chance, so not significant.
        let p = binomial_at_least(138, 193, 0.76);
        assert!(p > 0.8 && p < 1.0, "{p}");
    }
}
