//! Ambient occlusion baked into the bundled head's vertex colours by
//! `make-head`: how much of the sky above each vertex the rest of the head
//! hides. It darkens what a real head keeps in shade and our few lights
//! cannot: nostrils, the lip line, the corners of the eyes and the sockets,
//! the folds of the ears, the depth of the mouth behind the lips, the gaps
//! between the teeth, the eyeball under the upper lid.
//!
//! Shaped as shadow maps rather than ray casts: the whole head is drawn
//! from each of [`DIRECTIONS`] directions spread evenly over the sphere
//! into an orthographic depth map, and a vertex sees the sky in a direction
//! when nothing in that map lies in front of it there. Its occlusion is the
//! cosine-weighted share of the directions above its normal that it sees.
//! The directions are fixed and each map is independent, so the result is
//! the same on every machine and thread count (the bundled head is checked
//! byte for byte).

use glam::Vec3;

/// Directions over the sphere (a Fibonacci lattice): enough that a vertex's
/// hemisphere holds about 60, so its value moves in steps under 2 %.
pub const DIRECTIONS: usize = 128;
/// Side of each depth map in pixels; over the bust's 0.45 m that is
/// about 1.2 mm a pixel, finer than a nostril.
const SIZE: usize = 384;
/// A vertex is lifted this far along its normal before the test (metres),
/// so it does not shade itself.
const LIFT: f32 = 6e-4;
/// What lies within this of the vertex along the direction does not
/// count as in front of it (metres).
const BIAS: f32 = 8e-4;
/// The most that the slope of a surface adds to [`BIAS`] (metres).
const MAX_SLOPE_BIAS: f32 = 4e-3;

/// Occluders and receivers: one mesh's world positions, normals and
/// triangles.
pub struct Mesh<'a> {
    pub positions: &'a [Vec3],
    pub normals: &'a [Vec3],
    pub indices: &'a [u32],
}

/// The `k`-th of `n` directions of a Fibonacci lattice on the sphere.
fn direction(k: usize, n: usize) -> Vec3 {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let y = 1.0 - 2.0 * (k as f32 + 0.5) / n as f32;
    let r = (1.0 - y * y).max(0.0).sqrt();
    let phi = golden * k as f32;
    Vec3::new(r * phi.cos(), y, r * phi.sin())
}

/// An orthographic depth map looking along `-dir` (toward the head from
/// the direction `dir`): pixel coordinates from two axes across it, depth
/// as the distance along `dir` (larger is nearer the sky).
struct DepthMap {
    u: Vec3,
    v: Vec3,
    dir: Vec3,
    centre: Vec3,
    scale: f32,
    height: Vec<f32>,
}

impl DepthMap {
    fn new(dir: Vec3, centre: Vec3, radius: f32) -> Self {
        let helper = if dir.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
        let u = dir.cross(helper).normalize();
        let v = dir.cross(u);
        DepthMap {
            u,
            v,
            dir,
            centre,
            scale: SIZE as f32 / (2.0 * radius),
            height: vec![f32::NEG_INFINITY; SIZE * SIZE],
        }
    }

    /// Pixel position (x, y) and height along the direction.
    fn project(&self, p: Vec3) -> (f32, f32, f32) {
        let d = p - self.centre;
        (
            d.dot(self.u) * self.scale + SIZE as f32 / 2.0,
            d.dot(self.v) * self.scale + SIZE as f32 / 2.0,
            d.dot(self.dir),
        )
    }

    /// Keeps, at each pixel centre a triangle covers, its highest point
    /// (either facing: every surface casts).
    fn draw(&mut self, t: [(f32, f32, f32); 3]) {
        let [a, b, c] = t;
        let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
        if area == 0.0 {
            return;
        }
        let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as usize;
        let y0 = a.1.min(b.1).min(c.1).floor().max(0.0) as usize;
        let x1 = (a.0.max(b.0).max(c.0).ceil().max(0.0) as usize).min(SIZE);
        let y1 = (a.1.max(b.1).max(c.1).ceil().max(0.0) as usize).min(SIZE);
        let edge = |p: (f32, f32), q: (f32, f32, f32), r: (f32, f32, f32)| {
            (r.0 - q.0) * (p.1 - q.1) - (r.1 - q.1) * (p.0 - q.0)
        };
        for y in y0..y1 {
            for x in x0..x1 {
                let p = (x as f32 + 0.5, y as f32 + 0.5);
                let w0 = edge(p, b, c) / area;
                let w1 = edge(p, c, a) / area;
                let w2 = edge(p, a, b) / area;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let h = w0 * a.2 + w1 * b.2 + w2 * c.2;
                let k = y * SIZE + x;
                if h > self.height[k] {
                    self.height[k] = h;
                }
            }
        }
    }

    /// Whether `p`, on a surface whose normal makes cosine `cos` with the
    /// direction, sees the sky along it: nothing drawn above it at its
    /// pixel (or its pixel lies outside the map). The surface itself rises
    /// across a pixel by up to a pixel's width times the slope's tangent,
    /// which the tolerance allows for (to at most [`MAX_SLOPE_BIAS`]).
    fn open(&self, p: Vec3, cos: f32) -> bool {
        let (x, y, h) = self.project(p);
        if x < 0.0 || y < 0.0 || x >= SIZE as f32 || y >= SIZE as f32 {
            return true;
        }
        let tan = (1.0 - cos * cos).max(0.0).sqrt() / cos.max(1e-3);
        let slope = (tan / self.scale).min(MAX_SLOPE_BIAS);
        self.height[y as usize * SIZE + x as usize] <= h + BIAS + slope
    }
}

/// Per mesh, per vertex: the share of the sky (cosine-weighted, 0..1)
/// that the vertex sees past all the meshes.
pub fn ambient_occlusion(meshes: &[Mesh]) -> Vec<Vec<f32>> {
    let (lo, hi) = crate::face::point_bounds(meshes.iter().flat_map(|m| m.positions));
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo) * 0.5).length().max(1e-3) * 1.02;
    let threads = crate::parallel::workers(DIRECTIONS, 8);
    // Each thread sums its share of the directions; the per-direction
    // terms are exact 0-or-cosine values added in a fixed order below.
    let per_thread = crate::parallel::fan_out(threads, |k| {
        (k..DIRECTIONS)
            .step_by(threads)
            .map(|d| one_direction(meshes, direction(d, DIRECTIONS), centre, radius))
            .collect::<Vec<_>>()
    });
    // Back into direction order, so the sums do not depend on the threads.
    let mut by_direction: Vec<Option<&Vec<(f32, f32)>>> = vec![None; DIRECTIONS];
    for (k, results) in per_thread.iter().enumerate() {
        for (i, r) in results.iter().enumerate() {
            by_direction[k + i * threads] = Some(r);
        }
    }
    let counts: Vec<usize> = meshes.iter().map(|m| m.positions.len()).collect();
    let total: usize = counts.iter().sum();
    let mut seen = vec![0f32; total];
    let mut all = vec![0f32; total];
    for r in by_direction.into_iter().flatten() {
        for (i, &(s, a)) in r.iter().enumerate() {
            seen[i] += s;
            all[i] += a;
        }
    }
    let mut out = Vec::new();
    let mut start = 0;
    for n in counts {
        out.push(
            (start..start + n)
                .map(|i| if all[i] > 0.0 { seen[i] / all[i] } else { 1.0 })
                .collect(),
        );
        start += n;
    }
    out
}

/// For every vertex of every mesh (in order): (cosine if it sees the sky
/// along `dir`, else 0; cosine), the cosine being 0 below its horizon.
fn one_direction(meshes: &[Mesh], dir: Vec3, centre: Vec3, radius: f32) -> Vec<(f32, f32)> {
    let mut map = DepthMap::new(dir, centre, radius);
    for m in meshes {
        let screen: Vec<(f32, f32, f32)> = m.positions.iter().map(|p| map.project(*p)).collect();
        for t in m.indices.chunks_exact(3) {
            map.draw([
                screen[t[0] as usize],
                screen[t[1] as usize],
                screen[t[2] as usize],
            ]);
        }
    }
    meshes
        .iter()
        .flat_map(|m| m.positions.iter().zip(m.normals))
        .map(|(p, n)| {
            let cos = n.dot(dir);
            if cos <= 0.0 {
                (0.0, 0.0)
            } else if map.open(*p + *n * LIFT, cos) {
                (cos, cos)
            } else {
                (0.0, cos)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat square (two triangles) of side `s` at height `y`, facing up.
    fn square(y: f32, s: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
        let h = s / 2.0;
        let p = vec![
            Vec3::new(-h, y, -h),
            Vec3::new(h, y, -h),
            Vec3::new(h, y, h),
            Vec3::new(-h, y, h),
        ];
        (p, vec![Vec3::Y; 4], vec![0, 2, 1, 0, 3, 2])
    }

    #[test]
    fn an_open_floor_sees_the_sky_and_a_roofed_one_does_not() {
        let (fp, fnm, fi) = square(0.0, 0.1);
        let (rp, rn, ri) = square(0.005, 0.2);
        let floor = Mesh {
            positions: &fp,
            normals: &fnm,
            indices: &fi,
        };
        let open = ambient_occlusion(&[floor]);
        // Open: all but the most grazing directions, which a depth map's
        // pixel footprint may shade.
        assert!(open[0].iter().all(|&a| a > 0.95), "{:?}", open[0]);
        let floor = Mesh {
            positions: &fp,
            normals: &fnm,
            indices: &fi,
        };
        let roof = Mesh {
            positions: &rp,
            normals: &rn,
            indices: &ri,
        };
        let roofed = ambient_occlusion(&[floor, roof]);
        // A roof reaching ten times its height past the floor's corners
        // hides all but the sky within 6° of the horizon (about 1 % of the
        // cosine weight).
        assert!(roofed[0].iter().all(|&a| a < 0.1), "{:?}", roofed[0]);
        // The roof itself is open.
        assert!(roofed[1].iter().all(|&a| a > 0.95), "{:?}", roofed[1]);
    }
}
