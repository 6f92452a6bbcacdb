//! Surface nets: a signed distance field polygonised on a regular grid, one
//! vertex per cell that the surface crosses, placed at the mean of the edge
//! crossings; normals from the field's gradient.

use super::gradient;
use glam::Vec3;

// ---------------------------------------------------------------------------
// Surface nets.

/// A triangle mesh with per-vertex normals.
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub indices: Vec<u32>,
}

pub(super) fn surface_nets(sdf: impl Fn(Vec3) -> f32, lo: Vec3, hi: Vec3, cell: f32) -> Mesh {
    let n = ((hi - lo) / cell).ceil();
    let (nx, ny, nz) = (n.x as usize + 1, n.y as usize + 1, n.z as usize + 1);
    let at = |i: usize, j: usize, k: usize| lo + Vec3::new(i as f32, j as f32, k as f32) * cell;
    let idx = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let mut field = vec![0f32; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                field[idx(i, j, k)] = sdf(at(i, j, k));
            }
        }
    }
    const CORNERS: [(usize, usize, usize); 8] = [
        (0, 0, 0),
        (1, 0, 0),
        (0, 1, 0),
        (1, 1, 0),
        (0, 0, 1),
        (1, 0, 1),
        (0, 1, 1),
        (1, 1, 1),
    ];
    const EDGES: [(usize, usize); 12] = [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];
    let cell_idx = |i: usize, j: usize, k: usize| (k * (ny - 1) + j) * (nx - 1) + i;
    let mut cell_vertex = vec![u32::MAX; (nx - 1) * (ny - 1) * (nz - 1)];
    let mut positions = Vec::new();
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let v: [f32; 8] = CORNERS.map(|(a, b, c)| field[idx(i + a, j + b, k + c)]);
                let inside = v.iter().filter(|x| **x < 0.0).count();
                if inside == 0 || inside == 8 {
                    continue;
                }
                let mut sum = Vec3::ZERO;
                let mut count = 0.0;
                for (a, b) in EDGES {
                    if (v[a] < 0.0) != (v[b] < 0.0) {
                        let t = v[a] / (v[a] - v[b]);
                        let pa = at(i + CORNERS[a].0, j + CORNERS[a].1, k + CORNERS[a].2);
                        let pb = at(i + CORNERS[b].0, j + CORNERS[b].1, k + CORNERS[b].2);
                        sum += pa + (pb - pa) * t;
                        count += 1.0;
                    }
                }
                let mut p = sum / count;
                // Pull onto the surface, staying near the cell.
                let centre = at(i, j, k) + Vec3::splat(cell * 0.5);
                for _ in 0..3 {
                    let g = gradient(p);
                    let g2 = g.length_squared();
                    if g2 < 1e-8 {
                        break;
                    }
                    p -= g * (sdf(p) / g2);
                    p = p.clamp(centre - Vec3::splat(cell), centre + Vec3::splat(cell));
                }
                cell_vertex[cell_idx(i, j, k)] = positions.len() as u32;
                positions.push(p);
            }
        }
    }
    let mut indices = Vec::new();
    // The vertex of cell (i, j, k), where that cell exists and has one.
    let cv = |i: usize, j: usize, k: usize| -> u32 {
        if i + 1 < nx && j + 1 < ny && k + 1 < nz {
            cell_vertex[cell_idx(i, j, k)]
        } else {
            u32::MAX
        }
    };
    let mut quad = |q: [u32; 4], flip: bool| {
        if q.contains(&u32::MAX) {
            return;
        }
        let [a, b, c, d] = if flip { [q[0], q[3], q[2], q[1]] } else { q };
        let (pa, pb, pc, pd) = (
            positions[a as usize],
            positions[b as usize],
            positions[c as usize],
            positions[d as usize],
        );
        // Split along the shorter diagonal.
        if (pa - pc).length_squared() <= (pb - pd).length_squared() {
            indices.extend_from_slice(&[a, b, c, a, c, d]);
        } else {
            indices.extend_from_slice(&[a, b, d, b, c, d]);
        }
    };
    for k in 1..nz {
        for j in 1..ny {
            for i in 1..nx {
                let f0 = field[idx(i, j, k)] < 0.0;
                if i + 1 < nx && f0 != (field[idx(i + 1, j, k)] < 0.0) {
                    let q = [
                        cv(i, j - 1, k - 1),
                        cv(i, j, k - 1),
                        cv(i, j, k),
                        cv(i, j - 1, k),
                    ];
                    quad(q, !f0);
                }
                if j + 1 < ny && f0 != (field[idx(i, j + 1, k)] < 0.0) {
                    let q = [
                        cv(i - 1, j, k - 1),
                        cv(i - 1, j, k),
                        cv(i, j, k),
                        cv(i, j, k - 1),
                    ];
                    quad(q, !f0);
                }
                if k + 1 < nz && f0 != (field[idx(i, j, k + 1)] < 0.0) {
                    let q = [
                        cv(i - 1, j - 1, k),
                        cv(i, j - 1, k),
                        cv(i, j, k),
                        cv(i - 1, j, k),
                    ];
                    quad(q, !f0);
                }
            }
        }
    }
    // Orient every triangle outward (toward increasing distance).
    for t in indices.chunks_exact_mut(3) {
        let (a, b, c) = (
            positions[t[0] as usize],
            positions[t[1] as usize],
            positions[t[2] as usize],
        );
        let n = (b - a).cross(c - a);
        if n.dot(gradient((a + b + c) / 3.0)) < 0.0 {
            t.swap(1, 2);
        }
    }
    let normals = positions
        .iter()
        .map(|p| gradient(*p).normalize_or(Vec3::Y))
        .collect();
    Mesh {
        positions,
        normals,
        indices,
    }
}
