//! Motion units: where this model goes beyond the paper. The paper turns
//! the decoded cluster path into motion through the cluster means, key
//! poses, squad and white noise, which keeps the slow course of the head and
//! loses its quick small corrections. Here the decoded path's cluster means,
//! smoothed through key poses ([`TARGET_KEY_RATE`]), are only a target; the
//! motion itself is built of [`WINDOW_S`] windows of real training motion,
//! each the library window that best follows the target, matches the speech
//! energy, has its speed rise and fall with the energy, and starts near the
//! pose so far (the real continuation of the previous window is preferred),
//! chosen by the seed among the best few, and joined to what came before by
//! a fading offset (the rotation that continues the last step, faded out
//! over 0.2 s). Prosody → cluster HMMs + bigram → decoded path stays the
//! paper's; only the last step draws on the data. Windows come from the
//! library as its capture calibration makes them (`capture`), and
//! [`settle`] slows the result in pauses.
//!
//! The library is stored in the model at 30 frames/s (the rate most of the
//! training captures have), every frame pitch, yaw, roll in degrees and the
//! utterance-normalised speech energy. Styles are named subsets of the
//! training takes: a style draws its windows from its own takes only.

use super::capture::{self, Capture, CaptureCalibration};
use super::Utterance;
use crate::motion::{squad_resample, Pose};
use crate::random::{uniform, Stream};
use glam::Quat;
use serde::{Deserialize, Serialize};

/// Frames per second of the stored snippets.
pub const LIBRARY_RATE: f64 = 30.0;
/// Seconds over which the offset closing a join fades out.
const BLEND_S: f64 = 0.2;
/// Key poses per second of the target the windows follow (the decoded
/// path through the cluster means, smoothed as the paper does).
pub const TARGET_KEY_RATE: f64 = 3.0;
/// Seconds of real motion per window.
pub const WINDOW_S: f64 = 0.5;
/// A window is drawn among this many best candidates.
const CHOICES: usize = 3;
/// Cost of a candidate window: its RMS distance from the target (per this
/// many degrees), its mean energy difference (per unit of normalised
/// energy, times the weight), its gap to the pose so far (per this many
/// degrees), less a bonus for the real continuation of the last window.
const TRACK_DEGREES: f64 = 3.0;
const ENERGY_WEIGHT: f64 = 0.5;
const GAP_DEGREES: f64 = 5.0;
const CONTINUE_BONUS: f64 = 0.5;
/// Bonus per unit of correlation between the window's angular speed and
/// the target's speech energy.
const FOLLOW_WEIGHT: f64 = 0.25;

/// Real motion to realise decoded paths with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Library {
    /// Frames per second of `units`.
    pub rate: f64,
    pub units: Vec<LibraryUnit>,
    #[serde(default)]
    pub styles: Vec<Style>,
    /// Per capture type: the gains and low-pass applied to its units when
    /// windows are drawn (empty in older model files: none).
    #[serde(default)]
    pub calibration: Vec<CaptureCalibration>,
    /// Per training take (by index): its spread, the standard deviation of
    /// pitch, yaw and roll over its utterances, degrees (0 for a take
    /// without motion). Training clustered each take's poses scaled to
    /// the median take's spread, so the codebook is in the degrees of a
    /// typical speaker; synthesis scales the decoded target to the mean
    /// spread of the style's takes, or of all ([`Library::target_spread`]).
    /// Empty in older model files: no scaling.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub take_spread: Vec<[f64; 3]>,
}

/// One training utterance's motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LibraryUnit {
    /// Index of its take in the model's training takes.
    pub take: usize,
    /// How the motion was measured.
    #[serde(default)]
    pub capture: Capture,
    /// Per frame: pitch, yaw, roll (degrees) and normalised speech energy,
    /// written as one string of numbers (four per frame).
    #[serde(with = "frames_text")]
    pub frames: Vec<[f32; 4]>,
}

/// A motion style: a name and the training takes it draws from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Style {
    pub name: String,
    pub takes: Vec<usize>,
}

mod frames_text {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(frames: &[[f32; 4]], s: S) -> Result<S::Ok, S::Error> {
        let mut text = String::with_capacity(frames.len() * 24);
        for (i, f) in frames.iter().enumerate() {
            for (k, v) in f.iter().enumerate() {
                if i + k > 0 {
                    text.push(' ');
                }
                // Hundredths of a degree; "-0.00" written as "0.00".
                let v = if v.abs() < 0.005 { 0.0 } else { *v };
                text.push_str(&format!("{v:.2}"));
            }
        }
        s.serialize_str(&text)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f32; 4]>, D::Error> {
        let text = String::deserialize(d)?;
        let values: Vec<f32> = text
            .split_whitespace()
            .map(|t| {
                t.parse::<f32>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        serde::de::Error::custom(format!("`{t}` is not a finite number"))
                    })
            })
            .collect::<Result<_, _>>()?;
        if !values.len().is_multiple_of(4) {
            return Err(serde::de::Error::custom(format!(
                "{} numbers: frames take four each (pitch, yaw, roll, energy)",
                values.len()
            )));
        }
        Ok(values.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect())
    }
}

impl Library {
    /// The library of `units` (poses and observations at `frame_rate`),
    /// kept at [`LIBRARY_RATE`], with `styles`.
    pub fn build(units: &[Utterance], frame_rate: f64, styles: Vec<Style>) -> Library {
        let step = frame_rate / LIBRARY_RATE;
        let units = units
            .iter()
            .map(|u| {
                let n = u.poses.len().min(u.obs.len());
                let frames = if n == 0 {
                    0
                } else {
                    ((n - 1) as f64 / step).floor() as usize + 1
                };
                LibraryUnit {
                    take: u.take,
                    capture: u.capture,
                    frames: (0..frames)
                        .map(|j| {
                            let i = ((j as f64 * step).round() as usize).min(n - 1);
                            let p = u.poses[i];
                            [p.pitch, p.yaw, p.roll, u.obs[i][1]]
                        })
                        .collect(),
                }
            })
            .collect();
        Library {
            rate: LIBRARY_RATE,
            units,
            styles,
            calibration: Vec::new(),
            take_spread: Vec::new(),
        }
    }

    /// Per axis, the median of the recorded spreads ([`Library::take_spread`])
    /// of every take: the range the codebook is in; `None` without spreads.
    pub fn median_spread(&self) -> Option<[f64; 3]> {
        let chosen = self.spreads_of(None);
        (!chosen.is_empty())
            .then(|| std::array::from_fn(|a| median(chosen.iter().map(|s| s[a]).collect())))
    }

    /// Per axis, the mean of the recorded spreads of a style's takes, or
    /// of every take: how far a speaker drawn from them moves, the spread
    /// synthesis gives the decoded target ([`super::scale_to_spread`]);
    /// `None` without spreads.
    pub fn target_spread(&self, style: Option<usize>) -> Option<[f64; 3]> {
        let chosen = self.spreads_of(style);
        let n = chosen.len() as f64;
        (!chosen.is_empty())
            .then(|| std::array::from_fn(|a| chosen.iter().map(|s| s[a]).sum::<f64>() / n))
    }

    /// The spreads of a style's takes (or every take's) that move.
    fn spreads_of(&self, style: Option<usize>) -> Vec<&[f64; 3]> {
        let takes = style.and_then(|s| self.styles.get(s)).map(|s| &s.takes);
        self.take_spread
            .iter()
            .enumerate()
            .filter(|(i, s)| takes.is_none_or(|t| t.contains(i)) && s.iter().all(|v| *v > 0.0))
            .map(|(_, s)| s)
            .collect()
    }

    /// A unit's angles with its capture's calibration applied.
    pub fn calibrated(&self, unit: &LibraryUnit) -> Vec<[f32; 3]> {
        let mut angles: Vec<[f32; 3]> = unit.frames.iter().map(|f| [f[0], f[1], f[2]]).collect();
        if let Some(cal) = self.calibration.iter().find(|c| c.capture == unit.capture) {
            capture::apply(&mut angles, self.rate, cal);
        }
        angles
    }

    /// Checks the rate and the styles (each named once, with takes that
    /// the library has).
    pub fn validate(&self) -> Result<(), String> {
        if !(self.rate.is_finite() && (1.0..=1000.0).contains(&self.rate)) {
            return Err(format!("library rate {}: expected 1..=1000", self.rate));
        }
        for (i, s) in self.styles.iter().enumerate() {
            if s.name.trim().is_empty() {
                return Err(format!("style {i} has no name"));
            }
            if self.styles[..i].iter().any(|t| t.name == s.name) {
                return Err(format!("style `{}` is defined twice", s.name));
            }
            if !s
                .takes
                .iter()
                .any(|t| self.units.iter().any(|u| u.take == *t))
            {
                return Err(format!("style `{}` has no motion in the library", s.name));
            }
        }
        self.validate_calibration()
    }

    /// Checks the calibration: finite gains in 0.1..=10 and cutoffs below
    /// the library's Nyquist rate.
    fn validate_calibration(&self) -> Result<(), String> {
        for c in &self.calibration {
            if c.gains
                .iter()
                .any(|g| !(g.is_finite() && (0.1..=10.0).contains(g)))
            {
                return Err(format!(
                    "calibration of {} capture: gains {:?}, expected 0.1..=10",
                    c.capture.name(),
                    c.gains
                ));
            }
            if let Some(f) = c.low_pass_hz {
                if !(f.is_finite() && f > 0.0 && f < self.rate / 2.0) {
                    return Err(format!(
                        "calibration of {} capture: low-pass {f} Hz, expected between 0 and {} Hz",
                        c.capture.name(),
                        self.rate / 2.0
                    ));
                }
            }
        }
        Ok(())
    }

    /// The index of the style named `name`.
    pub fn style_index(&self, name: &str) -> Option<usize> {
        self.styles.iter().position(|s| s.name == name)
    }

    /// Per-axis spread (standard deviation, degrees) of a style's motion,
    /// or of the whole library, as the units draw it (calibrated).
    pub fn spread(&self, style: Option<usize>) -> [f64; 3] {
        let frames: Vec<[f32; 3]> = self
            .units
            .iter()
            .filter(|u| style.is_none_or(|s| self.styles[s].takes.contains(&u.take)))
            .flat_map(|u| self.calibrated(u))
            .collect();
        let n = frames.len().max(1) as f64;
        std::array::from_fn(|a| {
            let mean = frames.iter().map(|f| f[a] as f64).sum::<f64>() / n;
            (frames
                .iter()
                .map(|f| (f[a] as f64 - mean).powi(2))
                .sum::<f64>()
                / n)
                .sqrt()
        })
    }
}

/// The median of `v` (not empty): the middle value, or the mean of the
/// two middle ones.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// The library at the synthesis rate, all units end to end.
struct Index {
    poses: Vec<Quat>,
    energy: Vec<f32>,
    /// Angle to the next frame of the unit, degrees.
    speed: Vec<f32>,
    /// Where each frame's unit ends (exclusive).
    unit_end: Vec<usize>,
    /// Window starts to choose from (every [`START_STEP`]-th frame of the
    /// style's takes, or of every take when the style has none).
    starts: Vec<usize>,
}

/// Candidate windows start every this many frames.
const START_STEP: usize = 4;
/// Frames compared inside a window: every this many.
const COMPARE_STEP: usize = 6;

impl Index {
    fn new(lib: &Library, frame_rate: f64, style: Option<usize>) -> Index {
        let takes = style.and_then(|s| lib.styles.get(s)).map(|s| &s.takes);
        let mut index = Index {
            poses: Vec::new(),
            energy: Vec::new(),
            speed: Vec::new(),
            unit_end: Vec::new(),
            starts: Vec::new(),
        };
        let mut other_starts = Vec::new();
        for u in &lib.units {
            if u.frames.is_empty() {
                continue;
            }
            let keys: Vec<Quat> = lib
                .calibrated(u)
                .iter()
                .map(|f| Pose::new(f[0], f[1], f[2]).to_quat())
                .collect();
            let frames = ((u.frames.len() - 1) as f64 * frame_rate / lib.rate).round() as usize + 1;
            let first = index.poses.len();
            index
                .poses
                .extend(squad_resample(&keys, lib.rate, frame_rate, frames));
            index.energy.extend((0..frames).map(|j| {
                let x = j as f64 * lib.rate / frame_rate;
                let i = (x.floor() as usize).min(u.frames.len() - 1);
                let k = (i + 1).min(u.frames.len() - 1);
                let f = (x - i as f64) as f32;
                u.frames[i][3] * (1.0 - f) + u.frames[k][3] * f
            }));
            index
                .unit_end
                .extend(std::iter::repeat_n(first + frames, frames));
            let unit = &index.poses[first..];
            index.speed.extend((0..frames).map(|i| {
                let (a, b) = if i + 1 < frames {
                    (i, i + 1)
                } else {
                    (i.saturating_sub(1), i)
                };
                unit[a].angle_between(unit[b]).to_degrees()
            }));
            let starts = (first..first + frames).step_by(START_STEP);
            if takes.is_none_or(|t| t.contains(&u.take)) {
                index.starts.extend(starts);
            } else {
                other_starts.extend(starts);
            }
        }
        if index.starts.is_empty() {
            index.starts = other_starts;
        }
        index
    }
}

/// Realises `target` (the decoded path's slow course, one rotation per
/// frame at `frame_rate`) with library motion, window by window: each
/// [`WINDOW_S`] window is the library window that best follows the target,
/// matches the speech energy (`energy`, normalised, per frame; missing
/// frames count as average speech) and continues the pose so far (the real
/// continuation of the last window is preferred), drawn with `seed` among
/// the best few, and joined by a fading offset. An empty library gives the
/// target back.
pub fn realise(
    lib: &Library,
    target: &[Quat],
    energy: &[f32],
    frame_rate: f64,
    style: Option<usize>,
    seed: u64,
) -> Vec<Quat> {
    let index = Index::new(lib, frame_rate, style);
    if index.starts.is_empty() {
        return target.to_vec();
    }
    let window = ((WINDOW_S * frame_rate).round() as usize).max(1);
    let blend = (BLEND_S * frame_rate).max(1.0);
    let n = target.len();
    let mut out: Vec<Quat> = Vec::with_capacity(n);
    let mut next_natural: Option<usize> = None;
    let mut k = 0u64;
    while out.len() < n {
        let t0 = out.len();
        let w = window.min(n - t0);
        let last = out.last().copied();
        let mut scored: Vec<(f64, usize)> = index
            .starts
            .iter()
            .filter(|&&s| s + w <= index.unit_end[s])
            .map(|&s| {
                let (mut track, mut e, mut m) = (0.0f64, 0.0f64, 0usize);
                let (mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0f64, 0f64, 0f64, 0f64, 0f64);
                for j in (0..w).step_by(COMPARE_STEP) {
                    let d = target[t0 + j].dot(index.poses[s + j]).abs().min(1.0);
                    track += 8.0 * (1.0 - d as f64);
                    let want = *energy.get(t0 + j).unwrap_or(&0.0) as f64;
                    e += (want - index.energy[s + j] as f64).abs();
                    let v = index.speed[s + j] as f64;
                    (sx, sy) = (sx + want, sy + v);
                    (sxx, syy, sxy) = (sxx + want * want, syy + v * v, sxy + want * v);
                    m += 1;
                }
                // Speed following the speech energy, as in real motion.
                let mf = m as f64;
                let cov = sxy - sx * sy / mf;
                let var = (sxx - sx * sx / mf) * (syy - sy * sy / mf);
                let follow = if var > 1e-12 { cov / var.sqrt() } else { 0.0 };
                let track_deg = (track / m as f64).sqrt().to_degrees();
                let gap = last.map_or(0.0, |q| {
                    let d = q.dot(index.poses[s]).abs().min(1.0);
                    (8.0 * (1.0 - d as f64)).sqrt().to_degrees()
                });
                let mut cost =
                    track_deg / TRACK_DEGREES + ENERGY_WEIGHT * e / m as f64 + gap / GAP_DEGREES
                        - FOLLOW_WEIGHT * follow;
                if Some(s) == next_natural {
                    cost -= CONTINUE_BONUS;
                }
                (cost, s)
            })
            .collect();
        let snippet_start = if scored.is_empty() {
            // Every unit shorter than this window: hold the target.
            None
        } else {
            let choices = scored.len().min(CHOICES);
            scored.select_nth_unstable_by(choices - 1, |x, y| x.0.total_cmp(&y.0));
            scored[..choices].sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            let pick = (uniform(seed, Stream::MotionUnits, k) * choices as f64) as usize;
            Some(scored[pick.min(choices - 1)].1)
        };
        let snippet: Vec<Quat> = match snippet_start {
            Some(s) => index.poses[s..s + w].to_vec(),
            None => target[t0..t0 + w].to_vec(),
        };
        next_natural = snippet_start.map(|s| s + w);
        // The offset that makes the snippet continue the motion so far
        // (one more step at the last speed), faded out over BLEND_S.
        let offset = match out.as_slice() {
            [] => Quat::IDENTITY,
            [p] => *p * snippet[0].inverse(),
            [.., p0, p1] => (*p1 * (p0.inverse() * *p1)) * snippet[0].inverse(),
        };
        for (i, s) in snippet.iter().enumerate() {
            let x = (i as f64 / blend).min(1.0);
            let fade = 1.0 - x * x * (3.0 - 2.0 * x);
            out.push((Quat::IDENTITY.slerp(offset, fade as f32) * *s).normalize());
        }
        k += 1;
    }
    out
}

/// Time constant of the head in a pause, seconds: motion faster than
/// about 1 / (2π · 0.35 s) ≈ 0.45 Hz is damped there, the slow drift kept.
const PAUSE_TAU_S: f64 = 0.35;
/// Normalised energy (per utterance, z-score) below which a frame is
/// pause, and above which it is speech; in between the two blend.
const PAUSE_ENERGY: (f32, f32) = (-1.2, -0.4);
/// Seconds over which the energy is averaged and the settling fades in and
/// out, so a pause's start and end do not jerk the head.
const SETTLE_RAMP_S: f64 = 0.25;

/// Heads settle in pauses: where the normalised speech `energy` (one value
/// per frame at `rate`; empty: no settling) stays low, `poses` follow
/// their own course through a one-pole lag of [`PAUSE_TAU_S`], which
/// slows the motion there and keeps its slow drift; in speech they are
/// untouched.
pub fn settle(poses: &mut [Quat], energy: &[f32], rate: f64) {
    if energy.len() < poses.len() || poses.is_empty() {
        return;
    }
    let n = poses.len();
    let reach = ((SETTLE_RAMP_S * rate / 2.0).round() as usize).max(1);
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0f64);
    for e in &energy[..n] {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + *e as f64);
    }
    let pause_alpha = 1.0 - (-1.0 / (PAUSE_TAU_S * rate)).exp();
    let mut out = poses[0];
    for (t, q) in poses.iter_mut().enumerate() {
        let (a, b) = (t.saturating_sub(reach), (t + reach + 1).min(n));
        let e = ((prefix[b] - prefix[a]) / (b - a) as f64) as f32;
        let x = ((e - PAUSE_ENERGY.0) / (PAUSE_ENERGY.1 - PAUSE_ENERGY.0)).clamp(0.0, 1.0);
        let speech = (x * x * (3.0 - 2.0 * x)) as f64;
        let alpha = pause_alpha + (1.0 - pause_alpha) * speech;
        out = out.slerp(*q, alpha as f32).normalize();
        *q = out;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A library of two takes: take 0 nods (pitch), take 1 shakes (yaw).
    fn two_takes() -> Library {
        let unit = |take: usize, phase: f32| LibraryUnit {
            take,
            capture: Capture::Video,
            frames: (0..300)
                .map(|j| {
                    let a = 6.0 * (j as f32 * 0.2 + phase).sin();
                    let e = (j as f32 * 0.05).sin();
                    if take == 0 {
                        [a, 0.0, 0.0, e]
                    } else {
                        [0.0, a, 0.0, e]
                    }
                })
                .collect(),
        };
        Library {
            rate: LIBRARY_RATE,
            calibration: Vec::new(),
            take_spread: Vec::new(),
            units: vec![unit(0, 0.0), unit(1, 0.5), unit(0, 1.0), unit(1, 1.5)],
            styles: vec![
                Style {
                    name: "nod".into(),
                    takes: vec![0],
                },
                Style {
                    name: "shake".into(),
                    takes: vec![1],
                },
            ],
        }
    }

    fn spread(q: &[Quat]) -> [f64; 3] {
        let p: Vec<Pose> = q.iter().map(|q| Pose::from_quat(*q)).collect();
        let n = p.len() as f64;
        std::array::from_fn(|a| {
            let v: Vec<f64> = p
                .iter()
                .map(|p| [p.pitch, p.yaw, p.roll][a] as f64)
                .collect();
            let m = v.iter().sum::<f64>() / n;
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt()
        })
    }

    #[test]
    fn windows_are_real_motion_joined_without_jumps_and_styles_draw_on_their_takes() {
        let lib = two_takes();
        let target = vec![Quat::IDENTITY; 1200];
        let energy = vec![0.0f32; 1200];
        let all = realise(&lib, &target, &energy, 120.0, None, 1);
        assert_eq!(all.len(), 1200);
        // Joins are continuous: no step larger than the library's own
        // steepest (6° amplitude at 0.2 rad per 1/30 s: 1.2° per 30 Hz
        // frame, 0.3° per 120 Hz frame) plus the fading offset.
        let steepest = all
            .windows(2)
            .map(|w| w[0].angle_between(w[1]).to_degrees())
            .fold(0.0f32, f32::max);
        assert!(steepest < 0.6, "largest step {steepest}°");
        let nod = spread(&realise(&lib, &target, &energy, 120.0, Some(0), 1));
        let shake = spread(&realise(&lib, &target, &energy, 120.0, Some(1), 1));
        assert!(nod[0] > 2.0 && nod[1] < 0.3, "nod style {nod:?}");
        assert!(shake[1] > 2.0 && shake[0] < 0.3, "shake style {shake:?}");
        // Seeded: the same seed repeats, another seed chooses otherwise.
        assert_eq!(all, realise(&lib, &target, &energy, 120.0, None, 1));
        assert_ne!(all, realise(&lib, &target, &energy, 120.0, None, 2));
    }

    #[test]
    fn heads_settle_in_pauses_and_keep_their_drift() {
        let rate = 120.0;
        let sway = |j: usize| {
            let t = j as f32 / 120.0;
            let tau = std::f32::consts::TAU;
            Pose::new(
                0.0,
                3.0 * (tau * 2.0 * t).sin() + 5.0 * (tau * 0.1 * t).sin(),
                0.0,
            )
            .to_quat()
        };
        let original: Vec<Quat> = (0..720).map(sway).collect();
        // Speech, a 2 s pause from 2 s to 4 s, speech.
        let energy: Vec<f32> = (0..720)
            .map(|j| if (240..480).contains(&j) { -2.0 } else { 1.0 })
            .collect();
        let mut settled = original.clone();
        settle(&mut settled, &energy, rate);
        let speed = |q: &[Quat], r: std::ops::Range<usize>| {
            r.map(|j| q[j].angle_between(q[j + 1])).sum::<f32>()
        };
        let ratio = speed(&settled, 300..420) / speed(&original, 300..420);
        assert!(ratio < 0.4, "pause speed kept at {ratio}");
        // Speech before the pause is untouched.
        assert!(original[..200]
            .iter()
            .zip(&settled)
            .all(|(a, b)| a.angle_between(*b) < 1e-4));
        // The slow drift stays: mean yaw in the pause within 1.5°.
        let mean_yaw = |q: &[Quat]| {
            q[300..420]
                .iter()
                .map(|q| Pose::from_quat(*q).yaw)
                .sum::<f32>()
                / 120.0
        };
        assert!((mean_yaw(&settled) - mean_yaw(&original)).abs() < 1.5);
        // No energy: nothing changes.
        let mut same = original.clone();
        settle(&mut same, &[], rate);
        assert_eq!(same, original);
    }

    #[test]
    fn windows_follow_the_target() {
        let lib = two_takes();
        // Head turned 5° to the side: the shaking take's windows near +5°
        // yaw fit best; the output stays near the target on average.
        let target = vec![Pose::new(0.0, 5.0, 0.0).to_quat(); 1200];
        let out = realise(&lib, &target, &[], 120.0, None, 3);
        let mean_yaw = out
            .iter()
            .map(|q| Pose::from_quat(*q).yaw as f64)
            .sum::<f64>()
            / out.len() as f64;
        assert!(mean_yaw > 2.5, "mean yaw {mean_yaw}°");
        // An empty library gives the target back.
        let empty = Library {
            units: Vec::new(),
            ..lib
        };
        assert_eq!(realise(&empty, &target, &[], 120.0, None, 3), target);
    }

    #[test]
    fn frames_are_stored_as_text_and_bad_text_is_refused() {
        let lib = two_takes();
        let json = serde_json::to_string(&lib).unwrap();
        assert!(
            json.contains("\"frames\":\"0.00 0.00 0.00 0.00 1.19"),
            "{}",
            &json[..200]
        );
        let back: Library = serde_json::from_str(&json).unwrap();
        for (a, b) in lib.units.iter().zip(&back.units) {
            for (x, y) in a.frames.iter().zip(&b.frames) {
                for k in 0..4 {
                    assert!((x[k] - y[k]).abs() <= 0.005 + 1e-6);
                }
            }
        }
        let e = serde_json::from_str::<LibraryUnit>(r#"{"take":0,"frames":"1 2 3"}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("3 numbers"), "{e}");
        let e = serde_json::from_str::<LibraryUnit>(r#"{"take":0,"frames":"1 2 nan 4"}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`nan` is not a finite number"), "{e}");
        let mut twice = two_takes();
        twice.styles[1].name = "nod".into();
        assert!(twice.validate().unwrap_err().contains("defined twice"));
        let mut empty = two_takes();
        empty.styles[0].takes = vec![7];
        assert!(empty.validate().unwrap_err().contains("no motion"));
    }
}
