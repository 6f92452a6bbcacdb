//! The key light through the lips: inside the mouth the key reaches only
//! what sees it through the opening between the lips. The bundled head's
//! skin names its inner lip contour (`make-head`'s `lipsOpening` extras,
//! [`crate::face::Part::opening`]); each frame the renderer takes that
//! ring, as the current weights shape it, for the edge the lips cast on
//! what lies behind them, and works out per vertex of the mouth and teeth
//! how much of the key passes: all of it where the vertex's projection
//! along the key falls within the ring, none where it falls on the lips
//! around it, with a penumbra that widens with the vertex's depth behind
//! the lips. Vertices standing out in front of the lips (teeth past lips
//! drawn back or sucked in) keep the key; behind the lips with the key
//! behind the face, none reaches them. So the upper lip shades the top of
//! the front teeth, and the tongue and the back of the mouth fall dark
//! under a light from above, as a path tracer shows them. The share goes
//! to the shader in the colour's alpha (`PART_MOUTH` in
//! `shaders/head.wgsl` scales the key's diffuse and highlight by it).
//!
//! The work is in the head's rest frame (rig space, where the mouth faces
//! +Z): the key is turned into it, not the vertices out of it.

use glam::{BVec4A, Mat4, Vec3, Vec4};

/// Points of the ring (the contour is resampled to this many, the lips'
/// corners kept; the bundled head's has 74 vertices).
pub const RING_POINTS: usize = 24;

/// Metres behind the lips over which a vertex loses the key it has in
/// front of them.
pub const FRONT_SPAN: f32 = 0.002;
/// The penumbra's half-width at the lips (metres) and its growth per metre
/// behind them: the key of the Cycles reference is a sun 8° across, whose
/// penumbra widens by tan 8° ≈ 0.14 per metre, half of it to each side.
pub const PENUMBRA_MIN: f32 = 0.0005;
pub const PENUMBRA_GROWTH: f32 = 0.07;

/// The lips' ring seen along the key for one frame.
#[derive(Clone, Debug)]
pub struct KeyThroughLips {
    /// Two unit vectors across the key (rig space).
    u: Vec3,
    v: Vec3,
    /// The key is on the face's side of the lips (+Z).
    from_front: bool,
    /// The ring's edges, projected.
    edges: Vec<Edge>,
    /// The ring's bounds along `u` and `v` (min u, max u, min v, max v),
    /// and its least and greatest z.
    bounds: [f32; 4],
    z_range: (f32, f32),
}

/// One edge of the projected ring, from `a` by `e` (along `u`, `v`, z),
/// with what the walk needs of it worked out once a frame.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: [f32; 3],
    e: [f32; 3],
    /// `b`'s coordinate along `v` (`a[1] + e[1]`).
    b_v: f32,
    /// 1 / |e|² across the key (0 for an edge of no length).
    inv_len2: f32,
    /// Along `u` per unit along `v` (for the crossing test).
    slope: f32,
}

impl KeyThroughLips {
    /// The ring `ring` (rig space) under the head transform `head` (rig to
    /// world, rigid), the key toward `key` (world space); `None` for a ring
    /// of fewer than three points.
    pub fn new(ring: &[Vec3], head: Mat4, key: Vec3) -> Option<KeyThroughLips> {
        if ring.len() < 3 {
            return None;
        }
        let key = head.inverse().transform_vector3(key).normalize_or(Vec3::Z);
        let (u, v) = key.any_orthonormal_pair();
        let points: Vec<[f32; 3]> = ring.iter().map(|p| [p.dot(u), p.dot(v), p.z]).collect();
        let edges = points
            .iter()
            .zip(points.iter().cycle().skip(1))
            .map(|(&a, &b)| {
                let e = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let len2 = e[0] * e[0] + e[1] * e[1];
                Edge {
                    a,
                    e,
                    b_v: b[1],
                    inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 },
                    slope: if e[1] != 0.0 { e[0] / e[1] } else { 0.0 },
                }
            })
            .collect();
        let fold = |k: usize, f: fn(f32, f32) -> f32, start: f32| {
            points.iter().map(|p| p[k]).fold(start, f)
        };
        Some(KeyThroughLips {
            u,
            v,
            from_front: key.z > 0.0,
            bounds: [
                fold(0, f32::min, f32::INFINITY),
                fold(0, f32::max, f32::NEG_INFINITY),
                fold(1, f32::min, f32::INFINITY),
                fold(1, f32::max, f32::NEG_INFINITY),
            ],
            z_range: (
                fold(2, f32::min, f32::INFINITY),
                fold(2, f32::max, f32::NEG_INFINITY),
            ),
            edges,
        })
    }

    /// How much of the key reaches a point `p` (rig space), 0..1.
    pub fn key_at(&self, p: Vec3) -> f32 {
        self.keys_at(&[p])[0]
    }

    /// [`key_at`](Self::key_at) of each point.
    pub fn keys_at(&self, points: &[Vec3]) -> Vec<f32> {
        let mut out = vec![0.0; points.len()];
        let mut pending = Vec::new();
        for (k, &p) in points.iter().enumerate() {
            match self.shortcut(p) {
                Some(key) => out[k] = key,
                None => pending.push(k),
            }
        }
        self.walk(points, &pending, &mut out);
        out
    }

    /// The share at `p` where it is plain without walking the ring: in
    /// front of all of it, 1; behind all of it and further outside its
    /// bounds than any penumbra reaches (on the lips' far side), 0.
    fn shortcut(&self, p: Vec3) -> Option<f32> {
        if p.z >= self.z_range.1 {
            return Some(1.0);
        }
        let (qu, qv) = (p.dot(self.u), p.dot(self.v));
        let reach = PENUMBRA_MIN + PENUMBRA_GROWTH * (self.z_range.1 - p.z);
        let [u0, u1, v0, v1] = self.bounds;
        let outside = qu < u0 - reach || qu > u1 + reach || qv < v0 - reach || qv > v1 + reach;
        (p.z <= self.z_range.0 - FRONT_SPAN && outside).then_some(0.0)
    }

    /// The shares of `points[k]` for each `k` of `which`, into `out[k]`:
    /// whether each lies within the projected ring (crossings), its nearest
    /// edge point and that point's z, then the penumbra and the front. Four
    /// points at a time, one in each lane of a vector.
    fn walk(&self, points: &[Vec3], which: &[usize], out: &mut [f32]) {
        for chunk in which.chunks(4) {
            let lane = |f: &dyn Fn(Vec3) -> f32| {
                Vec4::from_array(std::array::from_fn(|l| {
                    chunk.get(l).map_or(0.0, |&k| f(points[k]))
                }))
            };
            let qu = lane(&|p| p.dot(self.u));
            let qv = lane(&|p| p.dot(self.v));
            let mut inside = BVec4A::splat(false);
            let mut best = Vec4::INFINITY;
            let mut best_z = Vec4::ZERO;
            for s in &self.edges {
                let (au, av, az) = (
                    Vec4::splat(s.a[0]),
                    Vec4::splat(s.a[1]),
                    Vec4::splat(s.a[2]),
                );
                let straddles = av.cmpgt(qv) ^ Vec4::splat(s.b_v).cmpgt(qv);
                let left = qu.cmplt(au + (qv - av) * s.slope);
                inside ^= straddles & left;
                let (pu, pv) = (qu - au, qv - av);
                let t = ((pu * s.e[0] + pv * s.e[1]) * s.inv_len2).clamp(Vec4::ZERO, Vec4::ONE);
                let (du, dv) = (pu - t * s.e[0], pv - t * s.e[1]);
                let d2 = du * du + dv * dv;
                let closer = d2.cmplt(best);
                best_z = Vec4::select(closer, az + t * s.e[2], best_z);
                best = best.min(d2);
            }
            let (inside, best, best_z) = (inside.bitmask(), best.to_array(), best_z.to_array());
            for (l, &k) in chunk.iter().enumerate() {
                let behind = best_z[l] - points[k].z;
                let front = 1.0 - smoothstep(0.0, FRONT_SPAN, behind);
                out[k] = if self.from_front {
                    let d = best[l].sqrt();
                    let w = PENUMBRA_MIN + PENUMBRA_GROWTH * behind.max(0.0);
                    let within = inside & (1 << l) != 0;
                    front.max(smoothstep(-w, w, if within { d } else { -d }))
                } else {
                    front
                };
            }
        }
    }
}

fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The ring's vertices: `opening` (a closed contour's vertex indices, at
/// rest `positions`) resampled to at most [`RING_POINTS`], evenly along
/// each lip between the corners (the points furthest left and right).
pub fn ring_vertices(opening: &[u32], positions: &[Vec3]) -> Vec<u32> {
    let at = |v: u32| positions.get(v as usize).copied();
    if opening.len() <= RING_POINTS || opening.iter().any(|&v| at(v).is_none()) {
        return opening.to_vec();
    }
    let x = |k: usize| at(opening[k]).map_or(0.0, |p| p.x);
    let n = opening.len();
    let left = (0..n).min_by(|&a, &b| x(a).total_cmp(&x(b))).unwrap_or(0);
    let right = (0..n).max_by(|&a, &b| x(a).total_cmp(&x(b))).unwrap_or(0);
    // Each lip from one corner to the other, the first without its end.
    let first = (right + n - left) % n;
    let half = RING_POINTS / 2;
    let mut out = Vec::with_capacity(RING_POINTS);
    for (start, len) in [(left, first), (right, n - first)] {
        for k in 0..half {
            out.push(opening[(start + k * len / half) % n]);
        }
    }
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mouth-like ring: an ellipse 5 cm wide and 1 cm tall in the plane
    /// z = 0.1 m, facing +Z.
    fn ring() -> Vec<Vec3> {
        (0..32)
            .map(|i| {
                let a = i as f32 / 32.0 * std::f32::consts::TAU;
                Vec3::new(0.025 * a.cos(), 0.005 * a.sin(), 0.1)
            })
            .collect()
    }

    fn lips(key: Vec3) -> KeyThroughLips {
        KeyThroughLips::new(&ring(), Mat4::IDENTITY, key).expect("a ring")
    }

    #[test]
    fn a_frontal_key_reaches_behind_the_opening_only() {
        let lips = lips(Vec3::Z);
        // Straight behind the opening's middle, and behind the lips above.
        assert!(lips.key_at(Vec3::new(0.0, 0.0, 0.09)) > 0.99);
        assert!(lips.key_at(Vec3::new(0.0, 0.012, 0.09)) < 0.01);
        // In front of the lips it stays lit wherever it lies.
        assert!(lips.key_at(Vec3::new(0.0, 0.012, 0.105)) > 0.99);
    }

    #[test]
    fn a_key_from_above_shades_the_top_of_what_lies_behind() {
        // 45° up: a point 4 mm behind the ring sees the light through a
        // spot 4 mm higher, so what lies under the upper lip's edge is
        // shaded and the bottom of the opening lit.
        let lips = lips(Vec3::new(0.0, 1.0, 1.0));
        assert!(lips.key_at(Vec3::new(0.0, 0.003, 0.096)) < 0.05);
        assert!(lips.key_at(Vec3::new(0.0, -0.007, 0.096)) > 0.95);
        // The same point under a frontal key is lit.
        assert!(self::lips(Vec3::Z).key_at(Vec3::new(0.0, 0.003, 0.096)) > 0.95);
    }

    #[test]
    fn a_key_behind_the_head_never_reaches_inside() {
        let lips = lips(-Vec3::Z);
        assert!(lips.key_at(Vec3::new(0.0, 0.0, 0.09)) < 0.01);
        assert!(lips.key_at(Vec3::new(0.0, 0.0, 0.11)) > 0.99);
    }

    #[test]
    fn the_key_turns_into_the_head() {
        // The head turned 90° to its left (about +Y): its mouth faces
        // world +X, so a key from +X is frontal to it and one from +Z is
        // from its side.
        let head = Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let inside = Vec3::new(0.0, 0.0, 0.09);
        let front = KeyThroughLips::new(&ring(), head, Vec3::X).expect("a ring");
        let side = KeyThroughLips::new(&ring(), head, Vec3::Z).expect("a ring");
        assert!(front.key_at(inside) > 0.99);
        assert!(side.key_at(inside) < 0.01);
    }

    #[test]
    fn the_shortcuts_change_nothing() {
        // Points over a box about the mouth, under keys from several sides:
        // the shares with the shortcuts, and with every point walked.
        let mut state = 12345u32;
        let mut next = || {
            state = state.wrapping_mul(1664525).wrapping_add(1013904223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        let points: Vec<Vec3> = (0..3000)
            .map(|_| {
                Vec3::new(
                    0.08 * next() - 0.04,
                    0.04 * next() - 0.02,
                    0.06 + 0.05 * next(),
                )
            })
            .collect();
        for key in [
            Vec3::Z,
            Vec3::new(-0.5, 0.5, 0.7),
            Vec3::new(-0.97, 0.22, 0.08),
            Vec3::new(0.3, 0.4, -0.8),
        ] {
            let lips = lips(key);
            let fast = lips.keys_at(&points);
            let mut walked = vec![0.0; points.len()];
            let all: Vec<usize> = (0..points.len()).collect();
            lips.walk(&points, &all, &mut walked);
            assert_eq!(fast, walked, "under {key}");
            // Some of each kind, so that the shortcuts were taken.
            let shortcuts = points
                .iter()
                .filter(|&&p| lips.shortcut(p).is_some())
                .count();
            assert!(
                shortcuts > 100 && shortcuts < 2900,
                "{shortcuts} shortcuts under {key}"
            );
            // One point at a time, the same.
            assert_eq!(lips.key_at(points[7]), fast[7]);
        }
    }

    #[test]
    fn no_ring_is_no_shade() {
        assert!(KeyThroughLips::new(&ring()[..2], Mat4::IDENTITY, Vec3::Z).is_none());
    }

    #[test]
    fn the_ring_is_resampled_along_each_lip_keeping_the_corners() {
        // 74 points round an ellipse, starting a little past the right
        // corner.
        let positions: Vec<Vec3> = (0..74)
            .map(|i| {
                let a = (i as f32 + 3.0) / 74.0 * std::f32::consts::TAU;
                Vec3::new(0.025 * a.cos(), 0.005 * a.sin(), 0.1)
            })
            .collect();
        let opening: Vec<u32> = (0..74).collect();
        let r = ring_vertices(&opening, &positions);
        assert_eq!(r.len(), RING_POINTS);
        let xs: Vec<f32> = r.iter().map(|&v| positions[v as usize].x).collect();
        let most = |f: fn(f32, f32) -> f32| xs.iter().copied().fold(xs[0], f);
        let all = |f: fn(f32, f32) -> f32| positions.iter().map(|p| p.x).fold(0.0, f);
        assert_eq!(most(f32::min), all(f32::min));
        assert_eq!(most(f32::max), all(f32::max));
        // In ring order (each step forward round the contour, by 2 to 4).
        let steps: Vec<u32> = r
            .iter()
            .zip(r.iter().cycle().skip(1))
            .map(|(&a, &b)| (b + 74 - a) % 74)
            .collect();
        assert!(steps.iter().all(|&s| (2..=4).contains(&s)), "{steps:?}");
        assert_eq!(ring_vertices(&opening[..10], &positions), &opening[..10]);
    }
}
