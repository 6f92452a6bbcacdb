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
    let pitch: Vec<f32> = poses.iter().map(|p| p.pitch).collect();
    let nods = detect(&pitch, rate);
    let minutes = poses.len() as f64 / rate / 60.0;
    let near = (ON_ACCENT_S * rate).round() as usize;
    let on = nods
        .iter()
        .filter(|n| {
            let f = (n.peak_s * rate).round() as usize;
            accents.iter().any(|a| a.abs_diff(f) <= near)
        })
        .count();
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
            nods.len() as f64 / minutes
        } else {
            0.0
        },
        nods_on_accent: (!nods.is_empty()).then(|| on as f64 / nods.len() as f64),
        pause_speed_ratio: (pn > 0 && sn > 0 && ss > 0.0)
            .then(|| (ps / pn as f64) / (ss / sn as f64)),
        high_pass_rms_deg: high_pass_rms(std::iter::once(angles.as_slice()), rate, None),
        spread: axis_spread(poses),
    }
}

/// Share of the frames of speech (not pause) within [`ON_ACCENT_S`] of an
/// accent: how often a nod placed at random in speech would count as on
/// one.
pub fn chance_on_accent(f0_hz: &[f32], accents: &[usize], rate: f64) -> f64 {
    let near = (ON_ACCENT_S * rate).round() as usize;
    let pauses = pause_frames(f0_hz, rate);
    let mut close = vec![false; f0_hz.len()];
    for &a in accents {
        for c in close
            .iter_mut()
            .take((a + near + 1).min(f0_hz.len()))
            .skip(a.saturating_sub(near))
        {
            *c = true;
        }
    }
    let speech = pauses.iter().filter(|p| !**p).count();
    let hit = close
        .iter()
        .zip(&pauses)
        .filter(|(c, p)| **c && !**p)
        .count();
    hit as f64 / speech.max(1) as f64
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
    let rows: Vec<(Capture, Gestures, Gestures, f64)> = takes
        .iter()
        .map(|t| {
            (
                t.capture,
                gestures(&t.real, &t.f0_hz, &t.accents, rate),
                gestures(&t.synthesized, &t.f0_hz, &t.accents, rate),
                chance_on_accent(&t.f0_hz, &t.accents, rate),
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
        let poses: Vec<Pose> = (0..480)
            .map(|j| {
                let t = j as f32 / 120.0;
                let mut yaw = 0.0;
                for k in 0..j {
                    yaw += if (180..300).contains(&k) { 0.05 } else { 0.1 };
                }
                let mut pitch = 0.0;
                for c in [0.5f32, 3.5] {
                    let x = (t - c) / 0.3 + 0.5;
                    if (0.0..=1.0).contains(&x) {
                        pitch += 1.5 * (1.0 - (2.0 * std::f32::consts::PI * x).cos());
                    }
                }
                Pose::new(pitch, yaw, 0.0)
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
}
