//! Vector quantisation of head poses by Linde–Buzo–Gray: the codebook grows
//! by splitting every codeword in two and refining with Lloyd iterations
//! until it has K entries. Deterministic: no random start, so the same data
//! give the same codebook.

use serde::{Deserialize, Serialize};

/// One cluster of the pose codebook (Euler angles, degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cluster {
    /// Mean (pitch, yaw, roll).
    pub mean: [f64; 3],
    /// 3×3 covariance, row-major.
    pub covariance: [[f64; 3]; 3],
    /// Training frames assigned to it.
    pub frames: usize,
}

fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|d| (a[d] - b[d]).powi(2)).sum()
}

/// Index of the nearest codeword.
pub fn nearest(codebook: &[[f64; 3]], x: &[f64; 3]) -> usize {
    let mut best = (0, f64::INFINITY);
    for (i, c) in codebook.iter().enumerate() {
        let d = dist2(c, x);
        if d < best.1 {
            best = (i, d);
        }
    }
    best.0
}

/// Lloyd iterations from `codebook`; returns the final mean distortion.
fn lloyd(points: &[[f64; 3]], codebook: &mut [[f64; 3]]) -> f64 {
    let mut previous = f64::INFINITY;
    let mut labels = vec![0usize; points.len()];
    for _ in 0..100 {
        let mut sums = vec![[0f64; 3]; codebook.len()];
        let mut counts = vec![0usize; codebook.len()];
        let mut distortion = 0.0;
        for (p, l) in points.iter().zip(labels.iter_mut()) {
            *l = nearest(codebook, p);
            distortion += dist2(&codebook[*l], p);
            counts[*l] += 1;
            for d in 0..3 {
                sums[*l][d] += p[d];
            }
        }
        distortion /= points.len().max(1) as f64;
        for (i, c) in codebook.iter_mut().enumerate() {
            if counts[i] > 0 {
                *c = std::array::from_fn(|d| sums[i][d] / counts[i] as f64);
            }
        }
        // An empty cell takes the point farthest from its own codeword.
        for i in 0..codebook.len() {
            if counts[i] == 0 {
                if let Some((far, _)) = points
                    .iter()
                    .zip(&labels)
                    .map(|(p, l)| (p, dist2(p, &codebook[*l])))
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                {
                    codebook[i] = *far;
                }
            }
        }
        if previous.is_finite() && (previous - distortion) <= 1e-6 * previous.max(1e-12) {
            return distortion;
        }
        previous = distortion;
    }
    previous
}

/// LBG codebook of `k` clusters for `points` (needs at least k distinct
/// points; the caller checks).
pub fn lbg(points: &[[f64; 3]], k: usize) -> Vec<Cluster> {
    let n = points.len().max(1) as f64;
    let mean: [f64; 3] = std::array::from_fn(|d| points.iter().map(|p| p[d]).sum::<f64>() / n);
    let std: [f64; 3] = std::array::from_fn(|d| {
        (points.iter().map(|p| (p[d] - mean[d]).powi(2)).sum::<f64>() / n)
            .sqrt()
            .max(1e-6)
    });
    let mut codebook = vec![mean];
    while codebook.len() < k {
        // Split the cells with the largest distortion first, at most
        // doubling, so any K (not only powers of two) is reached.
        let mut cell_distortion = vec![0f64; codebook.len()];
        for p in points {
            let l = nearest(&codebook, p);
            cell_distortion[l] += dist2(&codebook[l], p);
        }
        let mut order: Vec<usize> = (0..codebook.len()).collect();
        order.sort_by(|a, b| cell_distortion[*b].total_cmp(&cell_distortion[*a]));
        let splits = (k - codebook.len()).min(codebook.len());
        for &i in order.iter().take(splits) {
            let c = codebook[i];
            let delta: [f64; 3] = std::array::from_fn(|d| 0.05 * std[d]);
            codebook[i] = std::array::from_fn(|d| c[d] + delta[d]);
            codebook.push(std::array::from_fn(|d| c[d] - delta[d]));
        }
        lloyd(points, &mut codebook);
    }
    // Covariances of the final cells.
    let mut clusters: Vec<Cluster> = codebook
        .iter()
        .map(|m| Cluster {
            mean: *m,
            covariance: [[0.0; 3]; 3],
            frames: 0,
        })
        .collect();
    for p in points {
        let c = &mut clusters[nearest(&codebook, p)];
        c.frames += 1;
        for a in 0..3 {
            for b in 0..3 {
                c.covariance[a][b] += (p[a] - c.mean[a]) * (p[b] - c.mean[b]);
            }
        }
    }
    for c in &mut clusters {
        let n = c.frames.max(1) as f64;
        for a in 0..3 {
            for b in 0..3 {
                c.covariance[a][b] /= n;
            }
            // A small floor keeps single-point cells positive definite.
            c.covariance[a][a] += 1e-3;
        }
    }
    clusters
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lbg_finds_four_obvious_clusters() {
        let centres = [
            [10.0, 0.0, 0.0],
            [-10.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            [0.0, -10.0, 5.0],
        ];
        let mut points = Vec::new();
        for (i, c) in centres.iter().enumerate() {
            for j in 0..50 {
                let o = (j as f64 * 0.37 + i as f64).sin();
                points.push([c[0] + o, c[1] - 0.5 * o, c[2] + 0.2 * o]);
            }
        }
        let book = lbg(&points, 4);
        assert_eq!(book.len(), 4);
        for c in &centres {
            let found = book.iter().any(|b| dist2(&b.mean, c) < 1.0);
            assert!(found, "no codeword near {c:?}: {book:?}");
        }
        for b in &book {
            assert_eq!(b.frames, 50);
        }
        // Three clusters (not a power of two) also work.
        assert_eq!(lbg(&points, 3).len(), 3);
    }
}
