//! Logistic regression on standardised features, for the two small
//! classifiers in the project: the evaluation's real-vs-synthesized motion
//! windows (gradient descent, classes weighted equally) and the pitch
//! tracker's voicing cue (Newton's method with an L2 penalty, exact to the
//! last digit so a refit reproduces the bundled weights).

use crate::stats::{mean_std, solve_spd};

/// A fitted model: log-odds = b + Σ w·(x − mean)/scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Logistic<const N: usize> {
    mean: [f64; N],
    scale: [f64; N],
    w: [f64; N],
    b: f64,
}

/// Column means and standard deviations (1 where a column is constant), and
/// the rows standardised by them.
fn standardise<const N: usize>(x: &[[f64; N]]) -> ([f64; N], [f64; N], Vec<[f64; N]>) {
    let mut mean = [0f64; N];
    let mut scale = [1f64; N];
    for d in 0..N {
        let col: Vec<f64> = x.iter().map(|r| r[d]).collect();
        let (m, s) = mean_std(&col);
        mean[d] = m;
        scale[d] = if s > 1e-9 { s } else { 1.0 };
    }
    let z = x
        .iter()
        .map(|r| std::array::from_fn(|d| (r[d] - mean[d]) / scale[d]))
        .collect();
    (mean, scale, z)
}

fn sigmoid(s: f64) -> f64 {
    1.0 / (1.0 + (-s).exp())
}

impl<const N: usize> Logistic<N> {
    /// Gradient descent (400 steps of 0.5, L2 1e-3), the two classes
    /// weighted equally whatever their counts.
    pub fn fit_balanced(x: &[[f64; N]], y: &[bool]) -> Logistic<N> {
        let n = x.len().max(1) as f64;
        let (mean, scale, z) = standardise(x);
        let positives = y.iter().filter(|v| **v).count().max(1) as f64;
        let negatives = (y.len() as f64 - positives).max(1.0);
        let weight = |v: bool| {
            if v {
                n / (2.0 * positives)
            } else {
                n / (2.0 * negatives)
            }
        };
        let (mut w, mut b) = ([0f64; N], 0f64);
        let (rate, l2) = (0.5, 1e-3);
        for _ in 0..400 {
            let mut gw = [0f64; N];
            let mut gb = 0.0;
            for (r, &t) in z.iter().zip(y) {
                let s: f64 = b + (0..N).map(|d| w[d] * r[d]).sum::<f64>();
                let g = weight(t) * (sigmoid(s) - if t { 1.0 } else { 0.0 });
                for d in 0..N {
                    gw[d] += g * r[d];
                }
                gb += g;
            }
            for d in 0..N {
                w[d] -= rate * (gw[d] / n + l2 * w[d]);
            }
            b -= rate * gb / n;
        }
        Logistic { mean, scale, w, b }
    }

    /// Maximum likelihood with the penalty `l2 · rows · |w|²/2` on the
    /// standardised weights (not the intercept), by Newton's method until
    /// the step is below 1e-10 (at most 50 steps).
    pub fn fit_newton(x: &[[f64; N]], y: &[bool], l2: f64) -> Logistic<N> {
        let (mean, scale, z) = standardise(x);
        let n = x.len() as f64;
        // Parameters: N weights, then the intercept.
        let mut theta = vec![0f64; N + 1];
        for _ in 0..50 {
            let mut grad = vec![0f64; N + 1];
            let mut hess = vec![vec![0f64; N + 1]; N + 1];
            for (r, &t) in z.iter().zip(y) {
                let s = theta[N] + (0..N).map(|d| theta[d] * r[d]).sum::<f64>();
                let p = sigmoid(s);
                let g = p - if t { 1.0 } else { 0.0 };
                let h = p * (1.0 - p);
                let row = |d: usize| if d < N { r[d] } else { 1.0 };
                for i in 0..=N {
                    grad[i] += g * row(i);
                    let hi = h * row(i);
                    for (j, cell) in hess[i].iter_mut().enumerate().take(i + 1) {
                        *cell += hi * row(j);
                    }
                }
            }
            for i in 0..=N {
                for j in 0..i {
                    hess[j][i] = hess[i][j];
                }
            }
            for d in 0..N {
                grad[d] += l2 * n * theta[d];
                hess[d][d] += l2 * n;
            }
            let step = solve_spd(&hess, &grad);
            let mut largest = 0f64;
            for (t, s) in theta.iter_mut().zip(&step) {
                *t -= s;
                largest = largest.max(s.abs());
            }
            if largest < 1e-10 {
                break;
            }
        }
        Logistic {
            mean,
            scale,
            w: std::array::from_fn(|d| theta[d]),
            b: theta[N],
        }
    }

    /// Log-odds of the positive class.
    pub fn log_odds(&self, r: &[f64; N]) -> f64 {
        self.b
            + (0..N)
                .map(|d| self.w[d] * (r[d] - self.mean[d]) / self.scale[d])
                .sum::<f64>()
    }

    pub fn predict(&self, r: &[f64; N]) -> bool {
        self.log_odds(r) > 0.0
    }

    /// The same model on raw features: log-odds = b + Σ w·x.
    pub fn folded(&self) -> ([f64; N], f64) {
        let w: [f64; N] = std::array::from_fn(|d| self.w[d] / self.scale[d]);
        let b = self.b - (0..N).map(|d| w[d] * self.mean[d]).sum::<f64>();
        (w, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a line, labelled by a threshold with some overlap.
    fn line() -> (Vec<[f64; 2]>, Vec<bool>) {
        let x: Vec<[f64; 2]> = (0..200)
            .map(|i| [i as f64 / 20.0, ((i * 7919) % 13) as f64])
            .collect();
        let y = x
            .iter()
            .enumerate()
            .map(|(i, r)| r[0] > 5.0 || (i % 17 == 0))
            .collect();
        (x, y)
    }

    #[test]
    fn newton_separates_on_the_informative_feature_and_folds_exactly() {
        let (x, y) = line();
        let m = Logistic::fit_newton(&x, &y, 1e-3);
        assert!(m.predict(&[9.0, 3.0]) && !m.predict(&[1.0, 3.0]));
        let (w, b) = m.folded();
        // The noise column carries (almost) no weight.
        assert!(w[0] > 0.5 && w[1].abs() < 0.1 * w[0], "{w:?}");
        for r in &x {
            let raw = b + w[0] * r[0] + w[1] * r[1];
            assert!((raw - m.log_odds(r)).abs() < 1e-9);
        }
        // The boundary sits near the threshold.
        let edge = -(b + w[1] * 6.0) / w[0];
        assert!((4.0..6.0).contains(&edge), "boundary at {edge}");
    }

    #[test]
    fn a_stronger_penalty_shrinks_the_weights() {
        let (x, y) = line();
        let loose = Logistic::fit_newton(&x, &y, 1e-4).folded().0[0];
        let tight = Logistic::fit_newton(&x, &y, 1e-1).folded().0[0];
        assert!(tight < loose * 0.8, "{tight} vs {loose}");
    }
}
