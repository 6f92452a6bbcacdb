//! Adaptation of the features to the model, per recording: a diagonal
//! feature-space transform (each of the 39 feature dimensions scaled and
//! shifted, `x' = a·x + b`) of the highest likelihood for the phones of a
//! first decoding pass, the single-class, diagonal case of constrained
//! MLLR (Gales 1998, "Maximum likelihood linear transformations for
//! HMM-based speech recognition", Computer Speech and Language 12).
//!
//! Why: the Sphinx model was trained on natural voices, and a voice far
//! from them (espeak-ng's formant synthesis above all) puts its features
//! where the model has little mass even after cepstral mean normalisation;
//! the first pass's phones, even when half wrong, say where the frames
//! should lie on the whole, and moving the features there lets the second
//! pass hear the phones the first pass missed. A voice the model already
//! fits gets a transform near the identity.
//!
//! Each frame stands for the Gaussian nearest it in the best state of its
//! decoded phone ([`Scorer::dominant`]); per dimension, with weights
//! `w = 1/σ²`, the log-likelihood `Σ log a − w (a x + b − μ)² / 2` has its
//! maximum at `a = (B + √(B² + 4AT)) / 2A` (`A`, `B` the weighted
//! covariances of the features with themselves and with the means, `T` the
//! frame count) and `b` from the weighted means.

use super::frontend::FEATURE_DIM;
use super::model::STATES;
use super::score::Scorer;

/// Fewest frames (seconds × 100) worth adapting to: 1 s.
const MIN_FRAMES: usize = 100;
/// The scale of a dimension is kept within this range (a short or odd
/// recording cannot stretch a dimension without bound).
const SCALE_RANGE: (f64, f64) = (0.5, 2.0);

/// A per-dimension affine map of the features.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureTransform {
    pub scale: [f32; FEATURE_DIM],
    pub shift: [f32; FEATURE_DIM],
}

impl FeatureTransform {
    pub fn apply(&self, frames: &[[f32; FEATURE_DIM]]) -> Vec<[f32; FEATURE_DIM]> {
        frames
            .iter()
            .map(|x| std::array::from_fn(|d| self.scale[d] * x[d] + self.shift[d]))
            .collect()
    }
}

/// The transform of `original` features given a decoding of them: `phones`
/// the phone index per frame, `emissions` the state scores behind it and
/// `current` the features they were scored on (which pick each frame's
/// Gaussian). `None` for recordings under [`MIN_FRAMES`].
pub fn estimate(
    scorer: &Scorer,
    original: &[[f32; FEATURE_DIM]],
    current: &[[f32; FEATURE_DIM]],
    phones: &[usize],
    emissions: &[Vec<f32>],
) -> Option<FeatureTransform> {
    let n = original.len().min(phones.len()).min(emissions.len());
    if n < MIN_FRAMES {
        return None;
    }
    // Per dimension: Σw, Σw·x, Σw·μ, Σw·x², Σw·x·μ.
    let mut sums = [[0f64; 5]; FEATURE_DIM];
    for t in 0..n {
        let p = phones[t];
        let row = &emissions[t][p * STATES..(p + 1) * STATES];
        let state = (0..STATES)
            .max_by(|a, b| row[*a].total_cmp(&row[*b]))
            .unwrap_or(0);
        for (d, (mean, var)) in scorer
            .dominant(&current[t], p, state)
            .into_iter()
            .enumerate()
        {
            let (x, mu, w) = (original[t][d] as f64, mean as f64, 1.0 / var as f64);
            let s = &mut sums[d];
            s[0] += w;
            s[1] += w * x;
            s[2] += w * mu;
            s[3] += w * x * x;
            s[4] += w * x * mu;
        }
    }
    let mut out = FeatureTransform {
        scale: [1.0; FEATURE_DIM],
        shift: [0.0; FEATURE_DIM],
    };
    for (d, s) in sums.iter().enumerate() {
        let a_term = s[3] - s[1] * s[1] / s[0];
        let b_term = s[4] - s[1] * s[2] / s[0];
        if a_term.is_nan() || a_term <= 0.0 {
            continue;
        }
        let root = (b_term + (b_term * b_term + 4.0 * a_term * n as f64).sqrt()) / (2.0 * a_term);
        let a = root.clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        out.scale[d] = a as f32;
        out.shift[d] = ((s[2] - a * s[1]) / s[0]) as f32;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phones::frontend::{cepstra, features};
    use crate::phones::{DecodeParams, Recogniser};

    /// Speech-like test signal: a buzz with a moving formant-ish tone
    /// and pauses.
    fn signal() -> Vec<f32> {
        (0..48_000)
            .map(|i| {
                let t = i as f32 / 16_000.0;
                let on = ((t * 3.0).fract() < 0.7) as i32 as f32;
                let f = 300.0 + 900.0 * (t * 1.7).sin().abs();
                on * 0.2
                    * ((t * 120.0 * std::f32::consts::TAU).sin().signum() * 0.3
                        + (t * f * std::f32::consts::TAU).sin())
            })
            .collect()
    }

    #[test]
    fn the_transform_raises_the_likelihood_of_the_first_pass_phones() {
        let rec = Recogniser::bundled().unwrap();
        let original = features(&cepstra(&signal()));
        let emissions = rec.scorer.score_all(&original);
        let (phones, _) = rec.decode(&emissions, &DecodeParams::default());
        let t = estimate(&rec.scorer, &original, &original, &phones, &emissions).unwrap();
        assert!(t.scale.iter().all(|a| (0.5..=2.0).contains(a)));
        assert!(
            t.scale.iter().any(|a| (a - 1.0).abs() > 1e-3)
                || t.shift.iter().any(|b| b.abs() > 1e-3)
        );
        // The same phone path scores higher on the adapted features (with
        // the transform's Jacobian, Σ log a per frame, counted).
        let adapted = rec.scorer.score_all(&t.apply(&original));
        let path = |e: &[Vec<f32>]| -> f64 {
            phones
                .iter()
                .zip(e)
                .map(|(p, row)| {
                    (0..STATES)
                        .map(|s| row[p * STATES + s] as f64)
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .sum()
        };
        let jacobian: f64 =
            t.scale.iter().map(|a| (*a as f64).ln()).sum::<f64>() * phones.len() as f64;
        assert!(
            path(&adapted) + jacobian > path(&emissions),
            "{} + {jacobian} vs {}",
            path(&adapted),
            path(&emissions)
        );
        // Too short to adapt to.
        assert!(estimate(
            &rec.scorer,
            &original[..50],
            &original[..50],
            &phones,
            &emissions
        )
        .is_none());
    }
}
