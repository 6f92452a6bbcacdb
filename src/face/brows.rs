//! Brows and upper face from the voice. The brows go with the phrase, not
//! the syllable: a phrase whose pitch peaks run high for the speaker holds
//! the brows raised (AU1 inner, AU2 outer) while it lasts, a flat, low
//! phrase holds them lowered (AU4), never both at once ([`upper_face`]) (Cavé et al. 1996 found brow raises
//! aligned with F0 rises; Granström and House 2005 with focal accents; the
//! one capture we have holds its raise over a whole high phrase and drops
//! it at the pause). The upper lids widen (AU5) on the strongest accents,
//! frame by frame. Nothing here is random: the upper face is a function of
//! the prosody alone.
//!
//! The features are per-speaker normalised: pitch in semitones about the
//! clip's median, as a z-score over voiced frames; the loudness (0 at 30 dB
//! below the clip's 95th percentile, 1 at it); the phrases of
//! [`crate::prosody::phrases`], each with its register, the 90th percentile
//! of its voiced frames' pitch z. The raise drive over a phrase is
//! `max(0, register − threshold)`, the lowering drive `max(0,
//! LOWER_REGISTER_Z − register)`, both zero in pauses, smoothed zero-phase
//! with `tau_s` and moved `lead_s` earlier (negative: later; the fit put
//! the brows 0.25 s after the voice). The smoothing and the delay in
//! [`BrowParams::default`] were fitted by [`fit`] on the one Live Link Face
//! take in `../shared/data/headmotion/livelinkface/` (its `BrowInnerUp`
//! curve against its own audio; amplitudes by matching the 5–95 percentile
//! range of the ARKit curves, scaled by [`ARKIT_TO_FACS`]); the threshold
//! and [`LOWER_REGISTER_Z`] are choices, not fits. `tests/brows.rs` scores
//! the fit held out (leave half out, and four blocks of 5 s) beside a
//! loudness baseline; docs/FACE.md has the figures.

use crate::prosody::{phrases, Prosody, SILENT_DB};
use crate::stats::{pearson, percentile, smooth_zero_phase};
use std::ops::Range;

/// ARKit's brow and lid curves run high against FACS intensities (a
/// relaxed face already reads 0.2–0.4 of `BrowInnerUp`): fitted ARKit
/// ranges are scaled by this to become canonical weights. A choice, not a
/// fit (the rig's shapes are full FACS actions at 1).
pub const ARKIT_TO_FACS: f32 = 0.7;

/// Loudness range, dB below the clip's 95th percentile of frame energy,
/// over which the loudness feature goes from 0 to 1 (never below the
/// analysis' silence floor).
const LOUDNESS_RANGE_DB: f32 = 30.0;

/// The register (pitch z) above which a phrase raises the brows: 0, the
/// speaker's median, so that every phrase whose peaks go above it raises
/// them a little and the high ones more. A choice, not a fit: on the Live
/// Link take the fitted threshold was 1.0, which left the brows of the
/// bundled sample (two phrases of ordinary register) almost still
/// (docs/FACE.md).
pub const RAISE_THRESHOLD_Z: f32 = 0.0;

/// The register below which a phrase lowers the brows: 1.28, the 90th
/// percentile of a normal distribution, so a phrase whose peaks stay under
/// an ordinary speaker's 90th percentile (a flat, low phrase) lowers them.
/// A choice, not a fit.
pub const LOWER_REGISTER_Z: f32 = 1.28;

/// Pitch z above which a loud frame widens the upper lids (AU5).
const WIDE_Z: f32 = 1.5;

/// A phrase needs this many voiced frames (about 80 ms at 120 frames/s) to
/// have a register.
const MIN_PHRASE_VOICED: usize = 10;

/// The upper-face settings (see the module header for the drives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrowParams {
    /// Phrase register (pitch z) above which the brows rise.
    pub threshold: f32,
    /// Zero-phase smoothing of the drives, seconds.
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
    /// phrase's register 0.25 s after the voice (inside the grid searched,
    /// 0.8 s later to 0.3 s earlier), smoothed over 0.2 s.
    fn default() -> Self {
        BrowParams {
            threshold: RAISE_THRESHOLD_Z,
            tau_s: 0.2,
            lead_s: -0.25,
            gain_inner: 0.28831846,
            gain_outer: 0.22513029,
            gain_lower: 1.4638162,
            gain_wide: 5.375415,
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
    /// Loudness 0..1.
    pub loudness: Vec<f32>,
    /// The phrases, as frame ranges, each with its register (the 90th
    /// percentile of its voiced frames' pitch z; `None` with fewer than
    /// [`MIN_PHRASE_VOICED`] voiced frames).
    pub phrases: Vec<(Range<usize>, Option<f32>)>,
}

/// Features of `prosody` (pitch z all zero and no registers when it has
/// under ten voiced frames).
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
    let frames = |(a, b): (f64, f64)| {
        let a = ((a * rate).round() as usize).min(n);
        a..((b * rate).round() as usize).clamp(a, n)
    };
    let spans: Vec<Range<usize>> = phrases(prosody).into_iter().map(frames).collect();
    let mut hz: Vec<f32> = prosody.f0_hz.iter().copied().filter(|f| *f > 0.0).collect();
    if hz.len() < 10 {
        return Features {
            frame_rate: rate,
            voiced,
            pitch_z: vec![0.0; n],
            loudness,
            phrases: spans.into_iter().map(|s| (s, None)).collect(),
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
    let phrases = spans
        .into_iter()
        .map(|s| {
            let z: Vec<f32> = s
                .clone()
                .filter(|j| voiced[*j])
                .map(|j| pitch_z[j])
                .collect();
            let register = (z.len() >= MIN_PHRASE_VOICED).then(|| percentile(&z, 90.0));
            (s, register)
        })
        .collect();
    Features {
        frame_rate: rate,
        voiced,
        pitch_z,
        loudness,
        phrases,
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

/// Lead in frames of `lead_s` seconds.
fn lead_frames(lead_s: f64, rate: f64) -> i64 {
    (lead_s * rate).round() as i64
}

/// `raw` smoothed by `p.tau_s` and moved `p.lead_s` earlier.
fn shaped(raw: &[f32], f: &Features, p: &BrowParams) -> Vec<f32> {
    shift(
        &smooth_zero_phase(raw, p.tau_s, f.frame_rate),
        lead_frames(p.lead_s, f.frame_rate),
    )
}

/// A value per phrase held over its frames, zero in the pauses.
fn held(f: &Features, value: impl Fn(f32) -> f32) -> Vec<f32> {
    let mut raw = vec![0.0; f.voiced.len()];
    for (span, register) in &f.phrases {
        if let Some(r) = register {
            raw[span.clone()].fill(value(*r));
        }
    }
    raw
}

/// The raise drive (before its gains) under `p`, unshaped.
fn raise_raw(f: &Features, p: &BrowParams) -> Vec<f32> {
    held(f, |r| raise(r, p))
}

/// The raise drive of a phrase of register `r` under `p`.
fn raise(r: f32, p: &BrowParams) -> f32 {
    (r - p.threshold).max(0.0)
}

/// The raise drive (before its gains) under `p`: each phrase's register
/// above the threshold, held over the phrase.
pub fn raise_drive(f: &Features, p: &BrowParams) -> Vec<f32> {
    shaped(&raise_raw(f, p), f, p)
}

/// The lowering drive: each phrase's register below
/// [`LOWER_REGISTER_Z`], held over the phrase.
pub fn lower_drive(f: &Features, p: &BrowParams) -> Vec<f32> {
    shaped(&held(f, lower), f, p)
}

/// The lowering drive of a phrase of register `r`.
fn lower(r: f32) -> f32 {
    (LOWER_REGISTER_Z - r).max(0.0)
}

/// The emphasis drive: loud frames with pitch well above the median.
pub fn wide_drive(f: &Features, p: &BrowParams) -> Vec<f32> {
    let raw: Vec<f32> = (0..f.voiced.len())
        .map(|j| {
            if f.voiced[j] {
                (f.pitch_z[j] - WIDE_Z).max(0.0) * f.loudness[j]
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

/// The upper face for `prosody` under `p`. A phrase either raises the
/// brows or lowers them, whichever of its inner-brow raise (AU1) and its
/// lowering (AU4) weighs more, never both: the two drives overlap in
/// register (an ordinary phrase has some of each), and raised inner brows
/// over lowered ones read as worry, not speech (on the Live Link take the
/// captured `BrowInnerUp` and `BrowDownLeft` correlate at −0.33). Only the
/// smoothing blends them, at the change from one phrase to the next.
pub fn upper_face(prosody: &Prosody, p: &BrowParams) -> UpperFace {
    let f = features(prosody);
    let raises = |r: f32| p.gain_inner * raise(r, p) >= p.gain_lower * lower(r);
    let raised = shaped(
        &held(&f, |r| if raises(r) { raise(r, p) } else { 0.0 }),
        &f,
        p,
    );
    let lowered = shaped(&held(&f, |r| if raises(r) { 0.0 } else { lower(r) }), &f, p);
    let scale = |v: &[f32], g: f32| v.iter().map(|x| (g * x).clamp(0.0, 1.0)).collect();
    UpperFace {
        inner: scale(&raised, p.gain_inner),
        outer: scale(&raised, p.gain_outer),
        lower: scale(&lowered, p.gain_lower),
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

/// The frames of `v` in `parts`, in order (out-of-range frames dropped).
pub fn select(v: &[f32], parts: &[Range<usize>]) -> Vec<f32> {
    parts
        .iter()
        .flat_map(|r| v[r.start.min(v.len())..r.end.min(v.len())].iter().copied())
        .collect()
}

/// The smoothings (s) and leads (s: 25 ms steps from 0.8 s later to 0.3 s
/// earlier than the voice) [`fit`] searches.
pub const FIT_TAUS_S: [f64; 5] = [0.05, 0.1, 0.2, 0.4, 0.8];
pub const FIT_LEAD_STEPS: Range<i64> = -32..13;
pub const FIT_LEAD_STEP_S: f64 = 0.025;

/// Fits the drives' smoothing and lead to `targets.inner_up` (the highest
/// Pearson r over the grid of [`FIT_TAUS_S`] and the leads) and the four
/// gains by matching ranges, on the frames in `train` only (to fit on part
/// of a take and score on the rest). The threshold is
/// [`RAISE_THRESHOLD_Z`], not fitted.
pub fn fit(prosody: &Prosody, targets: &BrowTargets, train: &[Range<usize>]) -> BrowParams {
    let f = features(prosody);
    let target = select(targets.inner_up, train);
    let base = BrowParams {
        threshold: RAISE_THRESHOLD_Z,
        ..BrowParams::default()
    };
    let raw = raise_raw(&f, &base);
    let mut best = (f64::NEG_INFINITY, base);
    for tau_s in FIT_TAUS_S {
        let smooth = smooth_zero_phase(&raw, tau_s, f.frame_rate);
        for k in FIT_LEAD_STEPS {
            let lead_s = k as f64 * FIT_LEAD_STEP_S;
            let drive = shift(&smooth, lead_frames(lead_s, f.frame_rate));
            let r = lagged_r(&select(&drive, train), &target, 0);
            if r > best.0 {
                best = (
                    r,
                    BrowParams {
                        tau_s,
                        lead_s,
                        ..base
                    },
                );
            }
        }
    }
    let mut p = best.1;
    let part = |v: &[f32]| select(v, train);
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

    /// A prosody at 120 frames/s from `f0` (0: unvoiced), loud where
    /// voiced and silent elsewhere.
    fn prosody(f0: Vec<f32>) -> Prosody {
        Prosody {
            frame_rate: 120.0,
            energy_db: f0
                .iter()
                .map(|f| if *f > 0.0 { -20.0 } else { -80.0 })
                .collect(),
            f0_filled: f0
                .iter()
                .map(|f| if *f > 0.0 { *f } else { 120.0 })
                .collect(),
            f0_hz: f0,
            ..Default::default()
        }
    }

    #[test]
    fn a_prosody_made_by_hand_without_the_filled_contour_works() {
        // Three phrases of 80 frames with pauses of 40 (0.33 s).
        let f0: Vec<f32> = (0..360)
            .map(|j| {
                if j % 120 < 80 {
                    110.0 + j as f32 * 0.3
                } else {
                    0.0
                }
            })
            .collect();
        let mut p = prosody(f0);
        let with_filled = features(&p);
        p.f0_filled.clear();
        let f = features(&p);
        assert_eq!(f, with_filled);
        assert_eq!(f.phrases.len(), 3);
        assert!(f.phrases.iter().all(|(_, r)| r.is_some()));
        let face = upper_face(&p, &BrowParams::default());
        assert_eq!(face.inner.len(), 360);
        assert!(face.inner.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn a_high_phrase_raises_the_brows_and_a_flat_low_one_lowers_them() {
        // Three phrases of 1 s at 120 frames/s, 0.5 s of silence between:
        // an ordinary one (120 Hz with a little movement), a high one
        // (peaks at 180 Hz over a third of it) and a flat one at 115 Hz.
        let phrase = |j: usize| j % 180 < 120;
        let f0: Vec<f32> = (0..540)
            .map(|j| match (phrase(j), j / 180) {
                (false, _) => 0.0,
                (true, 0) => 120.0 + (j % 7) as f32 * 2.0,
                (true, 1) if j % 180 < 40 => 180.0,
                (true, 1) => 120.0 + (j % 5) as f32 * 2.0,
                (true, _) => 115.0,
            })
            .collect();
        // Settings with no delay, so the frames line up with the voice.
        let params = BrowParams {
            lead_s: 0.0,
            tau_s: 0.05,
            gain_inner: 0.3,
            gain_outer: 0.25,
            gain_lower: 0.3,
            gain_wide: 0.3,
            ..BrowParams::default()
        };
        let p = prosody(f0);
        let f = features(&p);
        assert_eq!(f.phrases.len(), 3);
        let face = upper_face(&p, &params);
        let mean = |v: &[f32], a: usize| v[a + 20..a + 100].iter().sum::<f32>() / 80.0;
        let (ordinary, high, flat) = (0, 180, 360);
        assert!(mean(&face.inner, high) > mean(&face.inner, ordinary) + 0.1);
        assert!(mean(&face.inner, high) > mean(&face.outer, high) * 0.99);
        // Held over the phrase, not only on the accent.
        assert!(face.inner[high + 90] > 0.5 * face.inner[high + 20]);
        assert!(mean(&face.lower, flat) > mean(&face.lower, high) + 0.05);
        assert!(mean(&face.lower, flat) > mean(&face.lower, ordinary));
        assert!(face.wide[high + 20] > face.wide[flat + 20]);
        // Near rest in the middle of the pauses.
        assert!(face.inner[high - 30] < 0.05 && face.lower[flat - 30] < 0.05);
        // Each phrase raises or lowers, not both: inside every phrase one
        // of the two is at rest.
        for a in [ordinary, high, flat] {
            for j in a + 20..a + 100 {
                assert!(
                    face.inner[j].min(face.lower[j]) < 1e-3,
                    "frame {j}: AU1 {} with AU4 {}",
                    face.inner[j],
                    face.lower[j]
                );
            }
        }
        assert!(face
            .inner
            .iter()
            .chain(&face.lower)
            .all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn silence_leaves_the_brows_at_rest_and_lags_are_found() {
        let face = upper_face(&prosody(vec![0.0; 200]), &Default::default());
        assert!(face.inner.iter().chain(&face.lower).all(|v| *v == 0.0));
        let a: Vec<f32> = (0..300).map(|j| ((j as f32) * 0.1).sin()).collect();
        let b = shift(&a, -6);
        let (r, lag) = best_lag_r(&a, &b, 12);
        assert_eq!(lag, 6);
        assert!(r > 0.99);
        assert_eq!(
            select(&a[..10], &[0..2, 8..20]),
            vec![a[0], a[1], a[8], a[9]]
        );
    }
}
