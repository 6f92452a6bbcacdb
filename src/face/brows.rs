//! Brows and upper face from the voice. Brow raises (AU1 inner, AU2 outer)
//! come with pitch accents and rises, questions and emphasis (Cavé et al.
//! 1996 found brow raises aligned with F0 rises; Granström and House 2005
//! with focal accents); the brows lower (AU4) on loud, low-pitched,
//! effortful stretches; the upper lids widen (AU5) on the strongest
//! accents. Nothing here is random: the upper face is a function of the
//! prosody alone.
//!
//! The drive is built from three per-speaker normalised features: pitch in
//! semitones about the clip's median, as a z-score over voiced frames; the
//! pitch rise (semitones per second, positive part, as a z-score); and the
//! loudness (0 at 30 dB below the clip's 95th percentile, 1 at it). The
//! raise drive is `voiced · max(0, z + w_rise · rise − threshold) + w_loud ·
//! loudness`, smoothed zero-phase with `tau_s` and moved `lead_s` earlier
//! (negative: later; the fit put the brows 0.3 s after the voice). The settings in
//! [`BrowParams::default`] were fitted by [`fit`] on the one Live Link Face
//! take in `../shared/data/headmotion/livelinkface/` (its `BrowInnerUp`
//! curve against its own audio; amplitudes by matching the 5–95 percentile
//! range of the ARKit curves, scaled by [`ARKIT_TO_FACS`]): fitted and
//! evaluated on that same take, with a leave-half-out check in
//! `tests/brows.rs` (docs/FACE.md has the figures).

use crate::prosody::{Prosody, SILENT_DB};
use crate::stats::{pearson, percentile, smooth_zero_phase};

/// ARKit's brow and lid curves run high against FACS intensities (a
/// relaxed face already reads 0.2–0.4 of `BrowInnerUp`): fitted ARKit
/// ranges are scaled by this to become canonical weights. A choice, not a
/// fit (the rig's shapes are full FACS actions at 1).
pub const ARKIT_TO_FACS: f32 = 0.7;

/// Loudness range, dB below the clip's 95th percentile of frame energy,
/// over which the loudness feature goes from 0 to 1 (never below the
/// analysis' silence floor).
const LOUDNESS_RANGE_DB: f32 = 30.0;

/// Smoothing of the pitch before its slope is taken, seconds.
const RISE_SMOOTH_S: f64 = 0.04;

/// The upper-face settings (see the module header for the drive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrowParams {
    /// Pitch z-score above which an accent raises the brows.
    pub threshold: f32,
    /// Weight of the pitch rise (z-score) in the raise drive.
    pub rise_weight: f32,
    /// Weight of the loudness in the raise drive.
    pub loudness_weight: f32,
    /// Zero-phase smoothing of the drive, seconds.
    pub tau_s: f64,
    /// How much earlier than the voice the brows move, seconds (negative:
    /// later).
    pub lead_s: f64,
    /// Weight per unit of raise drive: inner (AU1) and outer (AU2) brows.
    pub gain_inner: f32,
    pub gain_outer: f32,
    /// Weight per unit of the lowering drive (AU4).
    pub gain_lower: f32,
    /// Weight per unit of the emphasis drive (AU5).
    pub gain_wide: f32,
}

impl Default for BrowParams {
    /// Fitted on the Live Link Face take (see the module header and
    /// docs/FACE.md): the result of `fit` over the whole take, which
    /// `tests/brows.rs` recomputes and compares. The brows follow the
    /// pitch level (the rise and loudness terms were not chosen), 0.3 s
    /// after the voice (the grid's edge), smoothed over 0.4 s.
    fn default() -> Self {
        BrowParams {
            threshold: 0.5,
            rise_weight: 0.0,
            loudness_weight: 0.0,
            tau_s: 0.4,
            lead_s: -0.3,
            gain_inner: 2.0282683,
            gain_outer: 1.583751,
            gain_lower: 3.7757056,
            gain_wide: 7.0781517,
        }
    }
}

/// Per-frame features of the voice for the upper face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Features {
    pub frame_rate: f64,
    pub voiced: Vec<bool>,
    /// Pitch z-score (semitones about the median, over voiced frames).
    pub pitch_z: Vec<f32>,
    /// Rise z-score: positive part of the pitch slope over its voiced sd.
    pub rise_z: Vec<f32>,
    /// Loudness 0..1.
    pub loudness: Vec<f32>,
}

/// Features of `prosody` (all zero when it has under ten voiced frames).
pub fn features(prosody: &Prosody) -> Features {
    let n = prosody.len();
    let rate = prosody.frame_rate;
    let voiced: Vec<bool> = prosody.f0_hz.iter().map(|f| *f > 0.0).collect();
    // Nothing at or below the analysis' silence floor counts as loud.
    let floor = (percentile(&prosody.energy_db, 95.0) - LOUDNESS_RANGE_DB).max(SILENT_DB);
    let loudness: Vec<f32> = prosody
        .energy_db
        .iter()
        .map(|e| ((e - floor) / LOUDNESS_RANGE_DB).clamp(0.0, 1.0))
        .collect();
    let mut hz: Vec<f32> = prosody.f0_hz.iter().copied().filter(|f| *f > 0.0).collect();
    if hz.len() < 10 {
        return Features {
            frame_rate: rate,
            voiced,
            pitch_z: vec![0.0; n],
            rise_z: vec![0.0; n],
            loudness,
        };
    }
    hz.sort_by(f32::total_cmp);
    let median = hz[hz.len() / 2];
    let st = |f: f32| 12.0 * (f.max(1.0) / median).log2();
    let voiced_st: Vec<f32> = hz.iter().map(|f| st(*f)).collect();
    let pitch_sd = sd(&voiced_st).max(0.5);
    let pitch_z: Vec<f32> = (0..n)
        .map(|j| {
            if voiced[j] {
                st(prosody.f0_hz[j]) / pitch_sd
            } else {
                0.0
            }
        })
        .collect();
    // The slope of the filled, lightly smoothed pitch contour.
    // (A prosody made by hand may lack the filled contour: hold the last
    // voiced pitch instead.)
    let filled: Vec<f32> = if prosody.f0_filled.len() == n {
        prosody.f0_filled.iter().map(|f| st(*f)).collect()
    } else {
        let mut last = median;
        prosody
            .f0_hz
            .iter()
            .map(|&f| {
                if f > 0.0 {
                    last = f;
                }
                st(last)
            })
            .collect()
    };
    let smooth = smooth_zero_phase(&filled, RISE_SMOOTH_S, rate);
    let slope: Vec<f32> = (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
            if b > a {
                (smooth[b] - smooth[a]) * rate as f32 / (b - a) as f32
            } else {
                0.0
            }
        })
        .collect();
    let voiced_slope: Vec<f32> = (0..n).filter(|j| voiced[*j]).map(|j| slope[j]).collect();
    let slope_sd = sd(&voiced_slope).max(1e-3);
    let rise_z = (0..n)
        .map(|j| {
            if voiced[j] {
                (slope[j] / slope_sd).max(0.0)
            } else {
                0.0
            }
        })
        .collect();
    Features {
        frame_rate: rate,
        voiced,
        pitch_z,
        rise_z,
        loudness,
    }
}

fn sd(v: &[f32]) -> f32 {
    if v.is_empty() {
        return 0.0;
    }
    let m = v.iter().sum::<f32>() / v.len() as f32;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f32>() / v.len() as f32).sqrt()
}

/// Moves `x` earlier by `lead` frames (later when negative), holding the
/// ends.
fn shift(x: &[f32], lead: i64) -> Vec<f32> {
    let n = x.len() as i64;
    (0..n)
        .map(|j| x[(j + lead).clamp(0, n - 1) as usize])
        .collect()
}

/// `raw` smoothed by `p.tau_s` and moved `p.lead_s` earlier.
fn shaped(raw: &[f32], f: &Features, p: &BrowParams) -> Vec<f32> {
    let lead = (p.lead_s * f.frame_rate).round() as i64;
    shift(&smooth_zero_phase(raw, p.tau_s, f.frame_rate), lead)
}

/// The raise drive (before its gains) under `p`.
pub fn raise_drive(f: &Features, p: &BrowParams) -> Vec<f32> {
    let raw: Vec<f32> = (0..f.voiced.len())
        .map(|j| {
            let accent = if f.voiced[j] {
                (f.pitch_z[j] + p.rise_weight * f.rise_z[j] - p.threshold).max(0.0)
            } else {
                0.0
            };
            accent + p.loudness_weight * f.loudness[j]
        })
        .collect();
    shaped(&raw, f, p)
}

/// The lowering drive: loud, low-pitched stretches (pitch below the
/// speaker's median, weighted by loudness).
pub fn lower_drive(f: &Features, p: &BrowParams) -> Vec<f32> {
    let raw: Vec<f32> = (0..f.voiced.len())
        .map(|j| {
            if f.voiced[j] {
                (-f.pitch_z[j] - 0.5).max(0.0) * f.loudness[j]
            } else {
                0.0
            }
        })
        .collect();
    shaped(&raw, f, p)
}

/// The emphasis drive: accents well above the raise threshold, loud.
pub fn wide_drive(f: &Features, p: &BrowParams) -> Vec<f32> {
    let raw: Vec<f32> = (0..f.voiced.len())
        .map(|j| {
            if f.voiced[j] {
                (f.pitch_z[j] + p.rise_weight * f.rise_z[j] - p.threshold - 1.0).max(0.0)
                    * f.loudness[j]
            } else {
                0.0
            }
        })
        .collect();
    shaped(&raw, f, p)
}

/// The loudness alone, shaped (smoothed and moved) as `p` shapes the raise
/// drive: the baseline the brows are compared with.
pub fn loudness_baseline(f: &Features, p: &BrowParams) -> Vec<f32> {
    shaped(&f.loudness, f, p)
}

/// Upper-face weights per frame: (AU1, AU2, AU4, AU5), each 0..1.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UpperFace {
    pub inner: Vec<f32>,
    pub outer: Vec<f32>,
    pub lower: Vec<f32>,
    pub wide: Vec<f32>,
}

/// The upper face for `prosody` under `p`.
pub fn upper_face(prosody: &Prosody, p: &BrowParams) -> UpperFace {
    let f = features(prosody);
    let raise = raise_drive(&f, p);
    let scale = |v: &[f32], g: f32| v.iter().map(|x| (g * x).clamp(0.0, 1.0)).collect();
    UpperFace {
        inner: scale(&raise, p.gain_inner),
        outer: scale(&raise, p.gain_outer),
        lower: scale(&lower_drive(&f, p), p.gain_lower),
        wide: scale(&wide_drive(&f, p), p.gain_wide),
    }
}

/// Pearson r of `model[j]` with `target[j + lag]` over the frames both
/// cover.
pub fn lagged_r(model: &[f32], target: &[f32], lag: i64) -> f64 {
    let n = model.len().min(target.len()) as i64;
    let (a, b): (Vec<f64>, Vec<f64>) = (0..n)
        .filter(|j| (0..n).contains(&(j + lag)))
        .map(|j| (model[j as usize] as f64, target[(j + lag) as usize] as f64))
        .unzip();
    pearson(&a, &b)
}

/// The best r of `model` with `target` over lags within ±`max_lag`
/// frames, and that lag (frames; positive: the target comes later).
pub fn best_lag_r(model: &[f32], target: &[f32], max_lag: i64) -> (f64, i64) {
    (-max_lag..=max_lag)
        .map(|l| (lagged_r(model, target, l), l))
        .fold(
            (f64::NEG_INFINITY, 0),
            |best, x| if x.0 > best.0 { x } else { best },
        )
}

/// Gain that maps the 5–95 percentile range of `drive` onto that of
/// `target` times [`ARKIT_TO_FACS`].
pub fn range_gain(drive: &[f32], target: &[f32]) -> f32 {
    let range = |v: &[f32]| percentile(v, 95.0) - percentile(v, 5.0);
    let d = range(drive);
    if d <= 1e-6 {
        return 0.0;
    }
    ARKIT_TO_FACS * range(target) / d
}

/// ARKit-scale capture curves aligned with the prosody frames, for [`fit`].
pub struct BrowTargets<'a> {
    pub inner_up: &'a [f32],
    pub outer_up: &'a [f32],
    pub down: &'a [f32],
    pub wide: &'a [f32],
}

/// Fits the raise drive's threshold, weights, smoothing and lead to
/// `targets.inner_up` (the highest Pearson r over a grid) and the four
/// gains by matching ranges; the frames used are `range` (to fit on part
/// of a take).
pub fn fit(prosody: &Prosody, targets: &BrowTargets, range: std::ops::Range<usize>) -> BrowParams {
    let f = features(prosody);
    let part = |v: &[f32]| v[range.clone()].to_vec();
    let target = part(targets.inner_up);
    let mut best = (f64::NEG_INFINITY, BrowParams::default());
    for threshold in [-0.5, 0.0, 0.5, 1.0, 1.5] {
        for rise_weight in [0.0, 0.5, 1.0, 2.0] {
            for loudness_weight in [0.0, 0.5, 1.0, 2.0] {
                for tau_s in [0.05, 0.1, 0.2, 0.4] {
                    let p = BrowParams {
                        threshold,
                        rise_weight,
                        loudness_weight,
                        tau_s,
                        lead_s: 0.0,
                        ..BrowParams::default()
                    };
                    let drive = part(&raise_drive(&f, &p));
                    // Lead in 25 ms steps up to 0.3 s either way.
                    let step = (0.025 * f.frame_rate).round().max(1.0) as i64;
                    for k in -12..=12i64 {
                        let r = lagged_r(&drive, &target, -k * step);
                        if r > best.0 {
                            let lead_s = (k * step) as f64 / f.frame_rate;
                            best = (r, BrowParams { lead_s, ..p });
                        }
                    }
                }
            }
        }
    }
    let mut p = best.1;
    let raise = part(&raise_drive(&f, &p));
    p.gain_inner = range_gain(&raise, &target);
    p.gain_outer = range_gain(&raise, &part(targets.outer_up));
    p.gain_lower = range_gain(&part(&lower_drive(&f, &p)), &part(targets.down));
    p.gain_wide = range_gain(&part(&wide_drive(&f, &p)), &part(targets.wide));
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prosody(f0: Vec<f32>, energy: Vec<f32>) -> Prosody {
        Prosody {
            frame_rate: 120.0,
            f0_filled: f0
                .iter()
                .map(|f| if *f > 0.0 { *f } else { 120.0 })
                .collect(),
            f0_hz: f0,
            energy_db: energy,
            ..Default::default()
        }
    }

    #[test]
    fn a_prosody_without_the_filled_contour_holds_the_last_pitch() {
        // Made by hand, with no `f0_filled`: the rise follows the held pitch.
        let f0: Vec<f32> = (0..240)
            .map(|j| {
                if j % 40 < 30 {
                    110.0 + j as f32 * 0.3
                } else {
                    0.0
                }
            })
            .collect();
        let p = Prosody {
            frame_rate: 120.0,
            energy_db: vec![-20.0; f0.len()],
            f0_hz: f0,
            ..Default::default()
        };
        let with_filled = prosody(p.f0_hz.clone(), p.energy_db.clone());
        let f = features(&p);
        assert_eq!(f.rise_z.len(), 240);
        assert!(f.rise_z.iter().all(|r| r.is_finite()));
        assert_eq!(f.pitch_z, features(&with_filled).pitch_z);
    }

    #[test]
    fn a_pitch_accent_raises_the_brows_and_a_low_loud_stretch_lowers_them() {
        // 3 s at 120 Hz with an accent to 180 Hz at 1.0–1.3 s and a low
        // stretch at 90 Hz at 2.0–2.5 s, all equally loud.
        let n = 360;
        let f0: Vec<f32> = (0..n)
            .map(|j| match j {
                120..=156 => 180.0,
                240..=300 => 90.0,
                _ => 120.0 + (j % 7) as f32,
            })
            .collect();
        // Settings with no delay, so the frames line up with the voice.
        let params = BrowParams {
            lead_s: 0.0,
            tau_s: 0.1,
            gain_inner: 0.3,
            gain_outer: 0.25,
            gain_lower: 0.3,
            gain_wide: 0.3,
            ..BrowParams::default()
        };
        let face = upper_face(&prosody(f0, vec![-20.0; n]), &params);
        let mean = |v: &[f32], a: usize, b: usize| v[a..b].iter().sum::<f32>() / (b - a) as f32;
        assert!(mean(&face.inner, 125, 150) > mean(&face.inner, 40, 80) + 0.1);
        assert!(mean(&face.inner, 125, 150) > mean(&face.outer, 125, 150) * 0.99);
        assert!(mean(&face.lower, 250, 290) > mean(&face.lower, 40, 80) + 0.05);
        assert!(mean(&face.wide, 125, 150) > mean(&face.wide, 250, 290));
        assert!(face
            .inner
            .iter()
            .chain(&face.lower)
            .all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn silence_leaves_the_brows_at_rest_and_lags_are_found() {
        let face = upper_face(
            &prosody(vec![0.0; 200], vec![-60.0; 200]),
            &Default::default(),
        );
        assert!(face.inner.iter().all(|v| *v == 0.0));
        let a: Vec<f32> = (0..300).map(|j| ((j as f32) * 0.1).sin()).collect();
        let b = shift(&a, -6);
        let (r, lag) = best_lag_r(&a, &b, 12);
        assert_eq!(lag, 6);
        assert!(r > 0.99);
    }
}
