//! Does synthesized motion pass for real? A classifier is trained to tell
//! real from synthesized 2 s windows of head motion and tested on takes it
//! never saw (leave one take out); its balanced accuracy is the score: 50 %
//! means the windows cannot be told apart, 100 % that they always can.
//! Logistic regression on window features is enough to expose what smooth
//! synthesis lacks: per-axis spread and range, speed statistics,
//! acceleration relative to speed, the share of motion below 1 Hz, and how
//! speed follows speech energy inside the window.
//!
//! Also the per-axis spread ratios (synthesized over real, per take) the
//! classifier's features summarise.

use super::metrics::angular_speed;
use crate::logistic::Logistic;
use crate::motion::Pose;
use crate::stats::{mean_std, moving_average, pearson, percentile};

/// Window length and hop, seconds.
pub const WINDOW_S: f64 = 2.0;
pub const HOP_S: f64 = 1.0;
/// Number of features per window.
pub const FEATURES: usize = 12;

/// The features of one window.
pub type Window = [f64; FEATURES];

/// The features of one window of poses (with the speech energy, dB, over
/// the same frames).
pub fn window_features(poses: &[Pose], energy_db: &[f32], rate: f64) -> [f64; FEATURES] {
    let axes: [Vec<f64>; 3] = [
        poses.iter().map(|p| p.pitch as f64).collect(),
        poses.iter().map(|p| p.yaw as f64).collect(),
        poses.iter().map(|p| p.roll as f64).collect(),
    ];
    let log = |v: f64| (v + 1e-3).ln();
    let mut f = [0f64; FEATURES];
    for (a, x) in axes.iter().enumerate() {
        f[a] = log(mean_std(x).1);
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(*v), h.max(*v))
            });
        f[3 + a] = log(hi - lo);
    }
    let speed = angular_speed(poses, rate);
    let (speed_mean, speed_std) = mean_std(&speed);
    let speed32: Vec<f32> = speed.iter().map(|v| *v as f32).collect();
    f[6] = log(speed_mean);
    f[7] = log(speed_std);
    f[8] = log(percentile(&speed32, 90.0) as f64);
    let accel: Vec<f64> = speed
        .windows(2)
        .map(|w| (w[1] - w[0]).abs() * rate)
        .collect();
    f[9] = log(mean_std(&accel).0 / (speed_mean + 1e-3));
    // Share of the variance below about 1 Hz: what a 0.5 s moving average
    // keeps.
    let half_second = (0.5 * rate).round() as usize;
    let low: f64 = axes
        .iter()
        .map(|x| {
            let total = mean_std(x).1.powi(2);
            let smooth = moving_average(x, half_second);
            let rest: Vec<f64> = x.iter().zip(&smooth).map(|(a, b)| a - b).collect();
            if total < 1e-12 {
                1.0
            } else {
                (1.0 - mean_std(&rest).1.powi(2) / total).clamp(0.0, 1.0)
            }
        })
        .sum::<f64>()
        / 3.0;
    f[10] = low;
    let w = (0.2 * rate).round() as usize;
    let e: Vec<f64> = energy_db.iter().map(|v| *v as f64).collect();
    f[11] = pearson(&moving_average(&e, w), &moving_average(&speed, w));
    f
}

/// The windows of a take: features of every 2 s window, 1 s apart.
pub fn windows(poses: &[Pose], energy_db: &[f32], rate: f64) -> Vec<[f64; FEATURES]> {
    let len = (WINDOW_S * rate).round() as usize;
    let hop = (HOP_S * rate).round() as usize;
    let n = poses.len().min(energy_db.len());
    let mut out = Vec::new();
    let mut start = 0;
    while start + len <= n {
        out.push(window_features(
            &poses[start..start + len],
            &energy_db[start..start + len],
            rate,
        ));
        start += hop;
    }
    out
}

/// One take's real and candidate motion, with its speech energy.
pub struct TakeMotion<'a> {
    pub real: &'a [Pose],
    pub candidate: &'a [Pose],
    pub energy_db: &'a [f32],
}

/// Balanced accuracy (0..1) of telling real from candidate windows, each
/// take's windows classified by a model trained on the other takes'.
pub fn leave_one_take_out(takes: &[TakeMotion], rate: f64) -> f64 {
    let feats: Vec<(Vec<Window>, Vec<Window>)> = takes
        .iter()
        .map(|t| {
            (
                windows(t.real, t.energy_db, rate),
                windows(t.candidate, t.energy_db, rate),
            )
        })
        .collect();
    let (mut real_right, mut real_total, mut cand_right, mut cand_total) = (0, 0, 0, 0);
    for held in 0..takes.len() {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for (i, (r, c)) in feats.iter().enumerate() {
            if i == held {
                continue;
            }
            x.extend_from_slice(r);
            y.extend(std::iter::repeat_n(false, r.len()));
            x.extend_from_slice(c);
            y.extend(std::iter::repeat_n(true, c.len()));
        }
        if x.is_empty() || !y.contains(&true) || !y.contains(&false) {
            continue;
        }
        let model = Logistic::fit_balanced(&x, &y);
        let (r, c) = &feats[held];
        real_total += r.len();
        real_right += r.iter().filter(|w| !model.predict(w)).count();
        cand_total += c.len();
        cand_right += c.iter().filter(|w| model.predict(w)).count();
    }
    if real_total == 0 || cand_total == 0 {
        return f64::NAN;
    }
    0.5 * (real_right as f64 / real_total as f64 + cand_right as f64 / cand_total as f64)
}

/// Per-axis standard deviations (pitch, yaw, roll), degrees.
pub fn axis_spread(p: &[Pose]) -> [f64; 3] {
    let axis = |f: fn(&Pose) -> f32| mean_std(&p.iter().map(|x| f(x) as f64).collect::<Vec<_>>()).1;
    [axis(|x| x.pitch), axis(|x| x.yaw), axis(|x| x.roll)]
}

/// The median of `v` (NaN when empty).
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::{uniform, Stream};

    fn wobble(seed: u64, frames: usize, jitter: f32) -> Vec<Pose> {
        (0..frames)
            .map(|i| {
                let t = i as f32 / 120.0;
                let n =
                    |k: u64| (uniform(seed, Stream::Gaze, 3 * i as u64 + k) as f32 - 0.5) * jitter;
                Pose::new(
                    4.0 * (1.3 * t).sin() + n(0),
                    6.0 * (0.7 * t + seed as f32).sin() + n(1),
                    2.0 * (0.9 * t).cos() + n(2),
                )
            })
            .collect()
    }

    #[test]
    fn the_classifier_separates_what_differs_and_not_what_does_not() {
        let energy = vec![-30.0f32; 1200];
        let real: Vec<Vec<Pose>> = (0..6).map(|s| wobble(s, 1200, 1.5)).collect();
        let same: Vec<Vec<Pose>> = (10..16).map(|s| wobble(s, 1200, 1.5)).collect();
        let smooth: Vec<Vec<Pose>> = (20..26).map(|s| wobble(s, 1200, 0.0)).collect();
        let takes = |cand: &[Vec<Pose>]| -> f64 {
            let t: Vec<TakeMotion> = real
                .iter()
                .zip(cand)
                .map(|(r, c)| TakeMotion {
                    real: r,
                    candidate: c,
                    energy_db: &energy,
                })
                .collect();
            leave_one_take_out(&t, 120.0)
        };
        let alike = takes(&same);
        let unlike = takes(&smooth);
        assert!(unlike > 0.95, "jitter-free motion is told apart: {unlike}");
        assert!(alike < 0.75, "motion of the same kind is not: {alike}");
    }
}
