//! Statistics shared by the stages: mean and standard deviation, nearest-rank
//! percentiles, Pearson correlation, moving averages, zero-phase smoothing,
//! the first canonical correlation (CCA), symmetric positive definite solves
//! and a vectorisable dot product. Plain numbers in, plain numbers out; it imports nothing
//! from the crate, so the pitch tracker, the face animation and the
//! evaluation can all use it without an import circle.

/// Dot product with eight independent partial sums, so the compiler can
/// keep them in one SIMD register (a single running sum cannot be
/// reordered and stays scalar).
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(p, q)| p * q)
        .sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// Mean and (population) standard deviation; (0, 0) when empty.
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt();
    (m, s)
}

/// Covariance of the columns of `x` (rows are observations).
fn covariance(x: &[Vec<f64>], y: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = x.len().max(1) as f64;
    let (p, q) = (x[0].len(), y[0].len());
    let mx: Vec<f64> = (0..p)
        .map(|i| x.iter().map(|r| r[i]).sum::<f64>() / n)
        .collect();
    let my: Vec<f64> = (0..q)
        .map(|j| y.iter().map(|r| r[j]).sum::<f64>() / n)
        .collect();
    (0..p)
        .map(|i| {
            (0..q)
                .map(|j| {
                    x.iter()
                        .zip(y)
                        .map(|(a, b)| (a[i] - mx[i]) * (b[j] - my[j]))
                        .sum::<f64>()
                        / n
                })
                .collect()
        })
        .collect()
}

/// Lower Cholesky factor of a symmetric matrix, regularised by a small
/// multiple of its trace so constant columns do not break it.
fn cholesky(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    let trace: f64 = (0..n).map(|i| a[i][i]).sum();
    let eps = 1e-9 * trace.max(1e-12);
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[i][j] + if i == j { eps } else { 0.0 };
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = if i == j {
                s.max(eps).sqrt()
            } else {
                s / l[j][j]
            };
        }
    }
    l
}

/// Solves L z = b (forward substitution).
fn forward(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut z = vec![0.0; n];
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i][k] * z[k]).sum();
        z[i] = (b[i] - s) / l[i][i];
    }
    z
}

/// Solves A x = b for a symmetric positive definite A (Cholesky).
pub fn solve_spd(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let l = cholesky(a);
    let z = forward(&l, b);
    // Back substitution with Lᵀ.
    let n = z.len();
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k][i] * x[k]).sum();
        x[i] = (z[i] - s) / l[i][i];
    }
    x
}

/// First canonical correlation between the rows of `x` and `y`: the largest
/// singular value of Lx⁻¹ Cxy Ly⁻ᵀ (Cholesky whitening). 0 when either side
/// does not vary.
pub fn cca(x: &[Vec<f64>], y: &[Vec<f64>]) -> f64 {
    if x.len() < 3 || x.len() != y.len() {
        return 0.0;
    }
    let cxx = covariance(x, x);
    let cyy = covariance(y, y);
    let tx: f64 = (0..cxx.len()).map(|i| cxx[i][i]).sum();
    let ty: f64 = (0..cyy.len()).map(|i| cyy[i][i]).sum();
    if tx < 1e-12 || ty < 1e-12 {
        return 0.0;
    }
    let cxy = covariance(x, y);
    let (p, q) = (cxx.len(), cyy.len());
    let lx = cholesky(&cxx);
    let ly = cholesky(&cyy);
    // W = Lx⁻¹ Cxy, column by column; then M = W Ly⁻ᵀ, i.e. rows of M solve
    // Ly m = w_row.
    let mut w = vec![vec![0.0; q]; p];
    for j in 0..q {
        let col: Vec<f64> = (0..p).map(|i| cxy[i][j]).collect();
        let z = forward(&lx, &col);
        for i in 0..p {
            w[i][j] = z[i];
        }
    }
    let m: Vec<Vec<f64>> = w.iter().map(|row| forward(&ly, row)).collect();
    // Largest eigenvalue of MᵀM by power iteration.
    let mut v = vec![1.0; q];
    let mut sigma2 = 0.0;
    for _ in 0..200 {
        let mv: Vec<f64> = (0..p)
            .map(|i| (0..q).map(|j| m[i][j] * v[j]).sum())
            .collect();
        let mtmv: Vec<f64> = (0..q)
            .map(|j| (0..p).map(|i| m[i][j] * mv[i]).sum())
            .collect();
        let norm = mtmv.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm < 1e-300 {
            return 0.0;
        }
        let next: Vec<f64> = mtmv.iter().map(|x| x / norm).collect();
        let change: f64 = next.iter().zip(&v).map(|(a, b)| (a - b).abs()).sum();
        v = next;
        sigma2 = norm;
        if change < 1e-12 {
            break;
        }
    }
    sigma2.sqrt().min(1.0)
}

/// The `p`-th percentile (0..100) of `v`, the nearest rank (0 when empty).
pub fn percentile(v: &[f32], p: f64) -> f32 {
    if v.is_empty() {
        return 0.0;
    }
    let mut sorted = v.to_vec();
    sorted.sort_by(f32::total_cmp);
    let i = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Zero-phase smoothing: a one-pole low-pass with time constant `tau_s`
/// seconds run forward then backward over samples at `rate` per second, so
/// nothing is delayed (an edge starts a little before it comes, as
/// coarticulation does). `tau_s <= 0` returns the input.
pub fn smooth_zero_phase(x: &[f32], tau_s: f64, rate: f64) -> Vec<f32> {
    if x.is_empty() || tau_s <= 0.0 {
        return x.to_vec();
    }
    let a = (-1.0 / (tau_s * rate)).exp() as f32;
    let mut y = x.to_vec();
    let mut s = y[0];
    for v in y.iter_mut() {
        s = a * s + (1.0 - a) * *v;
        *v = s;
    }
    let mut s = *y.last().unwrap_or(&0.0);
    for v in y.iter_mut().rev() {
        s = a * s + (1.0 - a) * *v;
        *v = s;
    }
    y
}

/// Centred moving average over `window` frames.
pub fn moving_average(x: &[f64], window: usize) -> Vec<f64> {
    let half = window / 2;
    let mut prefix = vec![0.0; x.len() + 1];
    for (i, v) in x.iter().enumerate() {
        prefix[i + 1] = prefix[i] + v;
    }
    (0..x.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(x.len());
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n < 3 {
        return 0.0;
    }
    let (ma, _) = mean_std(&a[..n]);
    let (mb, _) = mean_std(&b[..n]);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for i in 0..n {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma).powi(2);
        sbb += (b[i] - mb).powi(2);
    }
    if saa < 1e-12 || sbb < 1e-12 {
        return 0.0;
    }
    sab / (saa * sbb).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cca_of_a_linear_map_is_one_and_of_noise_is_small() {
        let x: Vec<Vec<f64>> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.1;
                vec![t.sin(), (0.3 * t).cos(), (1.7 * t).sin()]
            })
            .collect();
        let y: Vec<Vec<f64>> = x
            .iter()
            .map(|r| vec![2.0 * r[0] - r[2], r[1] + 0.5 * r[0]])
            .collect();
        assert!((cca(&x, &y) - 1.0).abs() < 1e-6);
        let z: Vec<Vec<f64>> = (0..500)
            .map(|i| vec![crate::random::uniform(3, crate::random::Stream::Gaze, i) - 0.5])
            .collect();
        assert!(cca(&x, &z) < 0.2);
        let constant = vec![vec![1.0]; 500];
        assert_eq!(cca(&x, &constant), 0.0);
    }
}
