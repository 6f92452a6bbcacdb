//! Marker capture (TRC, the common text format of 3-D marker trajectories)
//! turned into head rotations by the paper's method: markers centred on a
//! reference marker (the nose by default), then per frame the rotation that
//! best maps the neutral frame's markers onto the frame's, from the SVD of
//! their cross-covariance, with the reflection case handled.
//!
//! Axes are taken as written: Y up, the subject facing +Z (docs/DESIGN.md,
//! Conventions).

use super::{read_text, FormatError, Motion};
use glam::{DMat3, DVec3, Quat};

/// Rotation R minimising Σ |yᵢ − R xᵢ|² over centred point pairs (Kabsch):
/// with H = Σ xᵢ yᵢᵀ = U S Vᵀ, R = V Uᵀ, and the last column of V negated
/// when det(V Uᵀ) < 0 (a reflection is never a head rotation).
pub fn fit_rotation(x: &[DVec3], y: &[DVec3]) -> DMat3 {
    let mut h = DMat3::ZERO;
    for (a, b) in x.iter().zip(y) {
        // Outer product a bᵀ: column j is a * b[j].
        h += DMat3::from_cols(*a * b.x, *a * b.y, *a * b.z);
    }
    let (u, _s, v) = svd3(h);
    let mut r = v * u.transpose();
    if r.determinant() < 0.0 {
        let v2 = DMat3::from_cols(v.x_axis, v.y_axis, -v.z_axis);
        r = v2 * u.transpose();
    }
    r
}

/// SVD of a 3×3 matrix by one-sided Jacobi: returns (U, singular values, V)
/// with A = U diag(s) Vᵀ, s in decreasing order.
pub fn svd3(a: DMat3) -> (DMat3, DVec3, DMat3) {
    // Columns of W start as A's and are rotated until orthogonal; V holds
    // the accumulated rotations. Then s_j = |w_j| and u_j = w_j / s_j.
    let mut w = [a.x_axis, a.y_axis, a.z_axis];
    let mut v = [DVec3::X, DVec3::Y, DVec3::Z];
    for _sweep in 0..30 {
        let mut off = 0.0f64;
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let alpha = w[p].length_squared();
            let beta = w[q].length_squared();
            let gamma = w[p].dot(w[q]);
            off = off.max(gamma.abs() / (alpha * beta).sqrt().max(1e-300));
            if gamma.abs() < 1e-300 {
                continue;
            }
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
            let t = if zeta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = c * t;
            let (wp, wq) = (w[p], w[q]);
            w[p] = wp * c - wq * s;
            w[q] = wp * s + wq * c;
            let (vp, vq) = (v[p], v[q]);
            v[p] = vp * c - vq * s;
            v[q] = vp * s + vq * c;
        }
        if off < 1e-15 {
            break;
        }
    }
    let mut order = [0usize, 1, 2];
    let norms = [w[0].length(), w[1].length(), w[2].length()];
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let s = DVec3::new(norms[order[0]], norms[order[1]], norms[order[2]]);
    let mut u_cols = [DVec3::ZERO; 3];
    for (k, &i) in order.iter().enumerate() {
        u_cols[k] = if norms[i] > 1e-12 {
            w[i] / norms[i]
        } else {
            DVec3::ZERO
        };
    }
    // Complete U for rank-deficient inputs.
    if u_cols[2] == DVec3::ZERO {
        if u_cols[1] == DVec3::ZERO {
            u_cols[1] = u_cols[0].any_orthonormal_vector();
        }
        u_cols[2] = u_cols[0].cross(u_cols[1]);
    }
    let vm = DMat3::from_cols(v[order[0]], v[order[1]], v[order[2]]);
    (DMat3::from_cols(u_cols[0], u_cols[1], u_cols[2]), s, vm)
}

/// Reads a TRC file: rotations of the marker set relative to the first
/// frame where every marker is present, markers centred on `reference`
/// (case-insensitive marker name).
pub fn read_trc(
    reader: impl std::io::Read,
    name: &str,
    reference: &str,
) -> Result<Motion, FormatError> {
    let text = read_text(reader, name)?;
    let err = |message: String| FormatError::new(name, message);
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 6 || !lines[0].starts_with("PathFileType") {
        return Err(err(
            "not a TRC file (expected a `PathFileType` first line and a 5-line header)".into(),
        ));
    }
    // Line 2 names the fields of line 3 (DataRate, NumMarkers, ...).
    let keys: Vec<&str> = lines[1].split('\t').map(str::trim).collect();
    let vals: Vec<&str> = lines[2].split('\t').map(str::trim).collect();
    let field = |k: &str| -> Option<&str> {
        keys.iter()
            .position(|x| x.eq_ignore_ascii_case(k))
            .and_then(|i| vals.get(i).copied())
    };
    let rate: f64 = field("DataRate")
        .and_then(|v| v.parse().ok())
        .filter(|v: &f64| v.is_finite() && *v > 0.0)
        .ok_or_else(|| err("header: DataRate missing or not positive".into()))?;
    let markers: Vec<String> = lines[3]
        .split('\t')
        .skip(2)
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect();
    if markers.len() < 3 {
        return Err(err(format!(
            "{} markers: at least 3 are needed for a rotation",
            markers.len()
        )));
    }
    let ref_idx = markers
        .iter()
        .position(|m| m.eq_ignore_ascii_case(reference))
        .ok_or_else(|| {
            err(format!(
                "no marker named `{reference}` (markers: {})",
                markers.join(", ")
            ))
        })?;
    let mut frames: Vec<Vec<Option<DVec3>>> = Vec::new();
    let mut times = Vec::new();
    for (i, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split('\t').collect();
        let number = |c: Option<&&str>| -> Result<Option<f64>, FormatError> {
            match c.map(|s| s.trim()) {
                None | Some("") => Ok(None),
                Some(s) => s
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .map(Some)
                    .ok_or_else(|| err(format!("line {}: `{s}` is not a finite number", i + 1))),
            }
        };
        let t = number(cells.get(1))?.unwrap_or(frames.len() as f64 / rate);
        if times.last().is_some_and(|&p: &f64| t <= p) {
            return Err(err(format!("line {}: time {t} does not increase", i + 1)));
        }
        let mut row = Vec::with_capacity(markers.len());
        for m in 0..markers.len() {
            let c = 2 + 3 * m;
            let (x, y, z) = (
                number(cells.get(c))?,
                number(cells.get(c + 1))?,
                number(cells.get(c + 2))?,
            );
            row.push(match (x, y, z) {
                (Some(x), Some(y), Some(z)) => Some(DVec3::new(x, y, z)),
                _ => None,
            });
        }
        times.push(t);
        frames.push(row);
    }
    let centred = |row: &[Option<DVec3>]| -> Option<Vec<Option<DVec3>>> {
        let origin = row[ref_idx]?;
        Some(row.iter().map(|p| p.map(|p| p - origin)).collect())
    };
    let neutral = frames
        .iter()
        .find(|r| r.iter().all(Option::is_some))
        .and_then(|r| centred(r))
        .ok_or_else(|| err("no frame has every marker: no neutral reference".into()))?;
    let mut rotations = Vec::with_capacity(frames.len());
    let mut last = Quat::IDENTITY;
    for row in &frames {
        // Frames missing the reference or leaving under 3 markers hold the
        // previous rotation.
        if let Some(c) = centred(row) {
            let (x, y): (Vec<DVec3>, Vec<DVec3>) = c
                .iter()
                .zip(&neutral)
                .enumerate()
                .filter(|(m, _)| *m != ref_idx)
                .filter_map(|(_, (p, n))| Some(((*n)?, (*p)?)))
                .unzip();
            if x.len() >= 2 {
                let r = fit_rotation(&x, &y);
                last = Quat::from_mat3(&r.as_mat3()).normalize();
            }
        }
        rotations.push(last);
    }
    Ok(Motion {
        times,
        rotations,
        jaw: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Pose;

    #[test]
    fn svd_reconstructs_its_input() {
        let a = DMat3::from_cols_array(&[2.0, -1.0, 0.5, 0.3, 4.0, 1.0, -2.0, 0.1, 1.5]);
        let (u, s, v) = svd3(a);
        let back = u * DMat3::from_diagonal(s) * v.transpose();
        for (p, q) in back.to_cols_array().iter().zip(a.to_cols_array()) {
            assert!((p - q).abs() < 1e-9);
        }
        assert!(s.x >= s.y && s.y >= s.z);
        assert!((u.transpose() * u - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-9));
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    #[test]
    fn trc_markers_moved_by_known_rotations_give_them_back() {
        let names = ["Nose", "LEar", "REar", "Forehead", "Chin"];
        let rest = [
            DVec3::new(0.0, 0.0, 0.10),
            DVec3::new(0.07, 0.02, 0.0),
            DVec3::new(-0.07, 0.02, 0.0),
            DVec3::new(0.0, 0.08, 0.08),
            DVec3::new(0.0, -0.07, 0.08),
        ];
        let poses = [
            Pose::new(0.0, 0.0, 0.0),
            Pose::new(10.0, 0.0, 0.0),
            Pose::new(0.0, -25.0, 0.0),
            Pose::new(5.0, 12.0, -8.0),
            Pose::new(-20.0, 30.0, 15.0),
        ];
        let mut text = String::from(
            "PathFileType\t4\t(X/Y/Z)\tsynthetic.trc\n\
             DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t5\t5\tm\n",
        );
        text += "Frame#\tTime";
        for n in names {
            text += &format!("\t{n}\t\t");
        }
        text += "\n\t\tX1\tY1\tZ1\n";
        let mut seed = 7u64;
        for (f, p) in poses.iter().enumerate() {
            let r = p.to_quat().as_dquat();
            let offset = DVec3::new(0.3, 1.6, -0.2); // the head moves too
            text += &format!("{}\t{}", f + 1, f as f64 * 0.01);
            for m in rest {
                // 0.3 mm of noise per coordinate.
                let noise = DVec3::new(lcg(&mut seed), lcg(&mut seed), lcg(&mut seed)) * 6e-4;
                let q = r * m + offset + noise;
                text += &format!("\t{}\t{}\t{}", q.x, q.y, q.z);
            }
            text += "\n";
        }
        let motion = read_trc(text.as_bytes(), "synthetic.trc", "nose").unwrap();
        for (p, q) in poses.iter().zip(&motion.rotations) {
            let err = p.to_quat().angle_between(*q).to_degrees();
            assert!(err < 0.5, "{p:?}: {err}° off");
        }
        // A mirrored marker set (reflection) must still give a rotation.
        let x: Vec<DVec3> = rest.iter().map(|m| *m - rest[0]).collect();
        let y: Vec<DVec3> = x.iter().map(|m| DVec3::new(-m.x, m.y, m.z)).collect();
        assert!((fit_rotation(&x, &y).determinant() - 1.0).abs() < 1e-9);
    }
}
