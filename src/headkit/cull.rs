//! Which triangles of the bundled head can ever be seen: a small software
//! rasteriser renders the head from many views (head poses to ±90° yaw,
//! ±45° pitch and ±30° roll, gaze to ±30°, expressions that open the mouth,
//! show the tongue, close or widen the eyes, four cameras from a distant
//! view of the whole bust to a wide-angle close-up, each also orbited to
//! ±90° about the head and ±30° above and below it) and keeps every front-facing
//! triangle that wins a pixel, or whose centre or a corner lies on the
//! visible surface, in any of them. The rest — the inside of the mouth and
//! throat behind the teeth, the molars' hidden faces, the inside of the
//! eye sockets, the back of the neck facing away — is left out of the
//! file, which the renderer would otherwise transform and set up every
//! frame.

use crate::motion::{gaze_quat, Pose};
use crate::shapes::Shape;
use glam::{Quat, Vec3};

/// How a part moves with the head pose.
#[derive(Clone, Copy)]
pub enum Kind {
    /// Blended between body and head by the neck weight of each vertex.
    Skin,
    /// Turned with the head.
    Head,
    /// Turned with the head and, about `centre`, with the gaze.
    Eye { centre: Vec3 },
}

/// One part as the culling sees it: world positions at rest, the world
/// positions of each canonical shape at weight 1 (empty for parts without
/// shapes), triangles.
pub struct CullPart<'a> {
    pub positions: &'a [Vec3],
    pub shapes: &'a [Vec<Vec3>],
    pub indices: &'a [u32],
    pub kind: Kind,
}

/// A projected point: pixel x, pixel y (down), view depth.
type Screen = (f32, f32, f32);

/// A camera on the +Z side looking along −Z.
struct View {
    camera: Vec3,
    tan_half_fov: f32,
    pose: Quat,
    gaze: Quat,
    weights: &'static [(Shape, f32)],
    /// The camera orbited about [`ORBIT_TARGET`] (`--camera-yaw`,
    /// `--camera-pitch`), as the inverse turn of the whole rig.
    world: Quat,
}

/// The point the orbiting cameras turn about: near the middle of the head.
const ORBIT_TARGET: Vec3 = Vec3::new(0.0, 0.02, 0.02);

const SIZE: usize = 512;
/// A point counts as on the visible surface within this depth (metres).
const DEPTH_EPS: f32 = 4e-4;

const EXPRESSIONS: [&[(Shape, f32)]; 13] = [
    &[],
    &[(Shape::MouthStretch, 1.0), (Shape::LipsPart, 1.0)],
    // The jaw dropped without the lips parted (ARKit's `jawOpen` alone),
    // part way and fully: the teeth and gums it uncovers differ from those
    // the parted lips show.
    &[(Shape::JawDrop, 0.4)],
    &[(Shape::JawDrop, 1.0)],
    &[(Shape::TongueShow, 1.0), (Shape::LipsPart, 0.5)],
    &[
        (Shape::LipCornerPullerL, 1.0),
        (Shape::LipCornerPullerR, 1.0),
        (Shape::LipsPart, 1.0),
        (Shape::JawDrop, 0.5),
    ],
    &[(Shape::BlinkL, 1.0), (Shape::BlinkR, 1.0)],
    &[
        (Shape::UpperLidRaiserL, 1.0),
        (Shape::UpperLidRaiserR, 1.0),
        (Shape::InnerBrowRaiserL, 1.0),
        (Shape::InnerBrowRaiserR, 1.0),
        (Shape::OuterBrowRaiserL, 1.0),
        (Shape::OuterBrowRaiserR, 1.0),
    ],
    &[
        (Shape::LipPucker, 1.0),
        (Shape::LipFunneler, 1.0),
        (Shape::JawDrop, 0.3),
    ],
    &[
        (Shape::JawSidewaysL, 1.0),
        (Shape::JawDrop, 0.6),
        (Shape::LipsPart, 0.6),
    ],
    &[
        (Shape::JawSidewaysR, 1.0),
        (Shape::JawDrop, 0.6),
        (Shape::LipsPart, 0.6),
    ],
    &[
        (Shape::LipStretcherL, 1.0),
        (Shape::LipStretcherR, 1.0),
        (Shape::LowerLipDepressorL, 1.0),
        (Shape::LowerLipDepressorR, 1.0),
        (Shape::JawDrop, 0.5),
        (Shape::LipsPart, 1.0),
    ],
    &[
        (Shape::UpperLipRaiserL, 1.0),
        (Shape::UpperLipRaiserR, 1.0),
        (Shape::NoseWrinklerL, 1.0),
        (Shape::NoseWrinklerR, 1.0),
        (Shape::LipsPart, 0.5),
    ],
];

const GAZES: [(f32, f32); 5] = [
    (0.0, 0.0),
    (30.0, 0.0),
    (-30.0, 0.0),
    (0.0, 25.0),
    (0.0, -25.0),
];

fn views() -> Vec<View> {
    // The default bust camera, a distant one that sees the whole bust down
    // to its lower edge (as `--framing bust` does at tall aspect ratios), a
    // face close-up, a wide-angle close-up.
    let cameras = [
        (super::CAMERA_POSITION, super::CAMERA_YFOV),
        (Vec3::new(0.0, -0.12, 1.6), 0.5),
        (Vec3::new(0.0, 0.02, 0.42), 0.42),
        (Vec3::new(0.0, 0.0, 0.30), 1.2),
    ];
    let mut out = Vec::new();
    let mut k = 0usize;
    for &(camera, fov) in &cameras {
        let tan_half_fov = (fov / 2.0).tan();
        // Every pose, at rest and with the mouth wide open.
        for yaw in [
            -90.0, -75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0,
        ] {
            for pitch in [-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0] {
                for roll in [-30.0, 0.0, 30.0] {
                    for weights in &EXPRESSIONS[..2] {
                        let g = GAZES[k % GAZES.len()];
                        k += 1;
                        out.push(View {
                            camera,
                            tan_half_fov,
                            pose: Pose::new(pitch, yaw, roll).to_quat(),
                            gaze: gaze_quat(g.0, g.1),
                            weights,
                            world: Quat::IDENTITY,
                        });
                    }
                }
            }
        }
        // Every expression and gaze, at the corners of the pose range.
        for yaw in [-45.0, 0.0, 45.0] {
            for pitch in [-30.0, 0.0, 30.0] {
                for weights in &EXPRESSIONS {
                    for g in GAZES {
                        out.push(View {
                            camera,
                            tan_half_fov,
                            pose: Pose::new(pitch, yaw, 0.0).to_quat(),
                            gaze: gaze_quat(g.0, g.1),
                            weights,
                            world: Quat::IDENTITY,
                        });
                    }
                }
            }
        }
        // The camera orbited round the still head, to the sides, above
        // and below: the body below the neck, which the head pose does not
        // turn, seen from there.
        for yaw in [-90.0f32, -67.5, -45.0, -22.5, 22.5, 45.0, 67.5, 90.0] {
            for pitch in [-30.0f32, 0.0, 30.0] {
                for weights in &EXPRESSIONS[..2] {
                    let orbit = Quat::from_rotation_y(yaw.to_radians())
                        * Quat::from_rotation_x(-pitch.to_radians());
                    out.push(View {
                        camera,
                        tan_half_fov,
                        pose: Quat::IDENTITY,
                        gaze: Quat::IDENTITY,
                        weights,
                        world: orbit.inverse(),
                    });
                }
            }
        }
    }
    out
}

/// Screen position (pixels, y down) and view depth of a world point.
fn project(view: &View, p: Vec3) -> Option<Screen> {
    let d = view.camera.z - p.z;
    if d <= 0.01 {
        return None;
    }
    let s = SIZE as f32 / 2.0;
    let x = (p.x - view.camera.x) / (d * view.tan_half_fov);
    let y = (p.y - view.camera.y) / (d * view.tan_half_fov);
    Some((s + x * s, s - y * s, d))
}

/// The parts posed for one view.
fn posed(parts: &[CullPart], view: &View) -> Vec<Vec<Vec3>> {
    let pivot = super::PIVOT;
    let turn = |p: Vec3| view.pose * (p - pivot) + pivot;
    parts
        .iter()
        .map(|part| {
            let weights: Vec<(usize, f32)> = view
                .weights
                .iter()
                .map(|(s, w)| (s.index(), *w))
                .filter(|(i, _)| *i < part.shapes.len())
                .collect();
            part.positions
                .iter()
                .enumerate()
                .map(|(v, &rest)| {
                    let mut p = rest;
                    for &(i, w) in &weights {
                        p += (part.shapes[i][v] - rest) * w;
                    }
                    let posed = match part.kind {
                        Kind::Skin => p + (turn(p) - p) * super::neck_weight(rest.y),
                        Kind::Head => turn(p),
                        Kind::Eye { centre } => turn(view.gaze * (p - centre) + centre),
                    };
                    view.world * (posed - ORBIT_TARGET) + ORBIT_TARGET
                })
                .collect()
        })
        .collect()
}

/// Marks in `seen` the triangles visible in `view`.
fn mark_view(parts: &[CullPart], view: &View, seen: &mut [Vec<bool>]) {
    let posed = posed(parts, view);
    let mut depth = vec![f32::INFINITY; SIZE * SIZE];
    let mut id = vec![u32::MAX; SIZE * SIZE];
    // Screen triangles, front-facing only (the renderer culls back faces).
    let mut screen: Vec<Vec<Option<[Screen; 3]>>> = Vec::new();
    for (pi, (part, points)) in parts.iter().zip(&posed).enumerate() {
        let proj: Vec<Option<Screen>> = points.iter().map(|p| project(view, *p)).collect();
        let mut tris = Vec::with_capacity(part.indices.len() / 3);
        for (ti, t) in part.indices.chunks_exact(3).enumerate() {
            let corners = [
                proj[t[0] as usize],
                proj[t[1] as usize],
                proj[t[2] as usize],
            ];
            let [Some(a), Some(b), Some(c)] = corners else {
                tris.push(None);
                continue;
            };
            // Counter-clockwise with y up is front-facing; y is down here.
            let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
            if area >= 0.0 {
                tris.push(None);
                continue;
            }
            tris.push(Some([a, b, c]));
            rasterise(
                [a, b, c],
                ((pi as u32) << 24) | ti as u32,
                &mut depth,
                &mut id,
            );
        }
        screen.push(tris);
    }
    for &i in &id {
        if i != u32::MAX {
            seen[(i >> 24) as usize][(i & 0xFF_FFFF) as usize] = true;
        }
    }
    // Triangles too small to win a pixel: their centre or a corner on the
    // visible surface.
    for (pi, tris) in screen.iter().enumerate() {
        for (ti, tri) in tris.iter().enumerate() {
            let Some([a, b, c]) = tri else { continue };
            if seen[pi][ti] {
                continue;
            }
            let centre = (
                (a.0 + b.0 + c.0) / 3.0,
                (a.1 + b.1 + c.1) / 3.0,
                3.0 / (1.0 / a.2 + 1.0 / b.2 + 1.0 / c.2),
            );
            let on_surface = [centre, *a, *b, *c].iter().any(|&(x, y, d)| {
                let (px, py) = (x.floor(), y.floor());
                if px < 0.0 || py < 0.0 || px >= SIZE as f32 || py >= SIZE as f32 {
                    return false;
                }
                d <= depth[py as usize * SIZE + px as usize] + DEPTH_EPS
            });
            if on_surface {
                seen[pi][ti] = true;
            }
        }
    }
}

/// Depth-tests a screen triangle into the buffers at pixel centres.
fn rasterise(t: [Screen; 3], tri_id: u32, depth: &mut [f32], id: &mut [u32]) {
    let [a, b, c] = t;
    let x0 = a.0.min(b.0).min(c.0).floor().max(0.0) as usize;
    let y0 = a.1.min(b.1).min(c.1).floor().max(0.0) as usize;
    let x1 = (a.0.max(b.0).max(c.0).ceil() as usize).min(SIZE);
    let y1 = (a.1.max(b.1).max(c.1).ceil() as usize).min(SIZE);
    let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    if area == 0.0 {
        return;
    }
    let edge =
        |p: (f32, f32), q: Screen, r: Screen| (r.0 - q.0) * (p.1 - q.1) - (r.1 - q.1) * (p.0 - q.0);
    for y in y0..y1 {
        for x in x0..x1 {
            let p = (x as f32 + 0.5, y as f32 + 0.5);
            let (w0, w1, w2) = (
                edge(p, b, c) / area,
                edge(p, c, a) / area,
                edge(p, a, b) / area,
            );
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            // Perspective-correct depth: 1/d is linear on the screen.
            let d = 1.0 / (w0 / a.2 + w1 / b.2 + w2 / c.2);
            let k = y * SIZE + x;
            if d < depth[k] {
                depth[k] = d;
                id[k] = tri_id;
            }
        }
    }
}

/// Per part, per triangle: whether any view sees it.
pub fn visible_triangles(parts: &[CullPart]) -> Vec<Vec<bool>> {
    let views = views();
    let threads = crate::parallel::workers(views.len(), 8);
    let empty = || -> Vec<Vec<bool>> {
        parts
            .iter()
            .map(|p| vec![false; p.indices.len() / 3])
            .collect()
    };
    // Each thread marks its share of the views; the union does not depend
    // on how they are shared.
    let marks = crate::parallel::fan_out(threads, |k| {
        let mut seen = empty();
        for view in views.iter().skip(k).step_by(threads) {
            mark_view(parts, view, &mut seen);
        }
        seen
    });
    let mut seen = empty();
    for m in marks {
        for (s, m) in seen.iter_mut().zip(m) {
            for (a, b) in s.iter_mut().zip(m) {
                *a |= b;
            }
        }
    }
    seen
}
