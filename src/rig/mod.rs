//! The rig: what is drawn and how it deforms. Meshes, morph targets, eyes,
//! neck pivot and camera, read from glTF/GLB or OBJ sets (`load`), the
//! bundled head's facts (`bundled`), base-colour textures (`texture`), the
//! GLB writer (`glb`), the map from the 46 canonical shapes to a rig's own
//! (`ShapeMap`) and blendshape deformation on the CPU.
//!
//! Every rig, whatever file it came from, becomes one [`Rig`]: parts in
//! rig space (world space at the neutral pose), each attached to nothing
//! (static), to the head (turned by the head pose about the neck pivot) or to
//! an eye (turned by the gaze about its centre, inside the head). Morphing is
//! a plain loop over the sparse targets with non-zero weight; measured at
//! well under a millisecond for the bundled head, it beats a compute pass on
//! lavapipe, so the GPU only draws.
//!
//! The rig knows nothing of the face animation (`face`), which makes the
//! weights the rig shows; `face` re-exports this module's items under their
//! older paths (`face::Rig`, `face::load`).

pub mod bundled;
pub mod glb;
pub mod load;
pub mod texture;

/// The 46 shape names (a foundation module; re-exported here, where rigs
/// map them to their own shapes).
pub use crate::shapes as names;
pub use crate::shapes::{Shape, SHAPE_COUNT, SHAPE_NAMES};
use glam::{Mat4, Quat, Vec3};

/// What moves a part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attach {
    /// Stays in place (e.g. the neck below the pivot).
    Static,
    /// Turned by the head pose about the rig's pivot.
    Head,
    /// Turned by the head pose, then by the gaze about `centre` (rig space).
    Eye { centre: Vec3 },
}

/// One sparse morph target of a part.
#[derive(Clone, Debug, Default)]
pub struct PartTarget {
    /// Index into [`Rig::shape_names`].
    pub shape: usize,
    pub indices: Vec<u32>,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
}

/// How a part's alpha (vertex colour alpha times texture alpha) is used,
/// as glTF's `alphaMode`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha ignored.
    #[default]
    Opaque,
    /// Pixels with alpha below the cutoff are not drawn (hair cards,
    /// lashes); the rest are opaque.
    Mask(f32),
    /// Blended over what is behind (drawn after the opaque parts, without
    /// writing depth).
    Blend,
}

/// A drawable piece of the rig.
#[derive(Clone, Debug)]
pub struct Part {
    pub name: String,
    pub attach: Attach,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Linear RGBA, 0..255.
    pub colors: Vec<[u8; 4]>,
    pub indices: Vec<u32>,
    pub targets: Vec<PartTarget>,
    /// Texture coordinates per vertex (empty: none), with the base-colour
    /// texture they read; the texture multiplies the vertex colours.
    pub uvs: Vec<[f32; 2]>,
    pub texture: Option<std::sync::Arc<texture::Texture>>,
    pub alpha: AlphaMode,
    /// Drawn from both sides (no back-face culling).
    pub double_sided: bool,
    /// Skinned parts bound partly to the head joint (a whole avatar's body
    /// mesh): per vertex, how much of it turns with the head (0..1, the
    /// skin weights of the head joint and the joints below it). Empty for
    /// rigid parts, which `attach` moves.
    pub head_weights: Vec<f32>,
    /// The bundled head's look data (its `_LOOK` and `_SKIN` attributes),
    /// drawn by the detail shading; `None` for other rigs.
    pub look: Option<Look>,
    /// The bundled head's mouth and teeth: their colours when the lips
    /// nearly meet (`_NARROW`), which the renderer blends `colors` toward
    /// as the lips close; `None` for other parts and rigs.
    pub narrow: Option<Narrow>,
    /// The bundled head's skin: its vertices along the lips' inner contour
    /// (the mesh's `lipsOpening` extras), through which alone the key
    /// light reaches the mouth and teeth; empty for other parts and rigs.
    pub opening: Vec<u32>,
}

/// A part's second set of colours, baked by `make-head` with the jaw
/// dropped and the lips nearly together (the light reaches the mouth
/// through a slit), and how the lips' gap follows the shapes (the mesh's
/// `lipGap` extras). `Part::colors` are those baked with the lips parted
/// wide.
#[derive(Clone, Debug, PartialEq)]
pub struct Narrow {
    /// Linear RGB, 0..255, one per vertex; alpha: how far the lips must
    /// part before the vertex takes `Part::colors`, as a share of the way
    /// from the narrow gap to the wide one (0..255 for 0..1).
    pub colors: Vec<[u8; 4]>,
    pub gap: LipGap,
}

/// The lips' vertical gap at the midline (metres): at rest plus, for each
/// named shape, its weight times what it adds at weight 1 (the shapes are
/// linear); the colours are `Narrow::colors` at a gap of `narrow` or less,
/// `Part::colors` at `wide` or more (sooner for vertices whose share is
/// under 1).
#[derive(Clone, Debug, PartialEq)]
pub struct LipGap {
    pub rest: f32,
    pub narrow: f32,
    pub wide: f32,
    pub shapes: Vec<(String, f32)>,
}

impl LipGap {
    /// How far toward the wide colours a gap of `gap` metres takes a
    /// vertex that reaches them at `share` of the way from the narrow gap
    /// to the wide one (0..1, smooth).
    pub fn openness(&self, gap: f32, share: f32) -> f32 {
        let span = (self.wide - self.narrow) * share;
        if span.is_nan() || span <= 0.0 {
            return if gap > self.narrow { 1.0 } else { 0.0 };
        }
        let t = ((gap - self.narrow) / span).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    }
}

/// Per-vertex look data of the bundled head (`make-head`): masks the
/// detail shading reads (`shaders/head.wgsl`, `VsInDetail`) and the
/// colours under the painted hair and brows.
#[derive(Clone, Debug, PartialEq)]
pub struct Look {
    /// Skin: hair share, brow share, gloss, wet line; lashes: the share of
    /// the lash's length from its root. 0..255 for 0..1.
    pub masks: Vec<[u8; 4]>,
    /// The colours as `colors` but without the painted hair and brows
    /// (linear RGBA, 0..255).
    pub base: Vec<[u8; 4]>,
}

/// A camera in rig space (looks down its local −Z, +Y up, as glTF).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub rotation: Quat,
    /// Vertical field of view, radians.
    pub yfov: f32,
    pub znear: f32,
    pub zfar: f32,
}

impl Camera {
    pub fn view(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.position).inverse()
    }

    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.yfov, aspect, self.znear, self.zfar)
    }

    /// The camera orbited about `target`: `yaw` degrees about the vertical
    /// (+ toward the subject's left, +X), then raised by `pitch` degrees,
    /// keeping its distance to the target and what it sees of it (the
    /// camera turns by the same rotation it moves by).
    pub fn orbited(self, target: Vec3, yaw: f32, pitch: f32) -> Camera {
        let turn =
            Quat::from_rotation_y(yaw.to_radians()) * Quat::from_rotation_x(-pitch.to_radians());
        Camera {
            position: target + turn * (self.position - target),
            rotation: turn * self.rotation,
            ..self
        }
    }

    /// The camera for a frame of `aspect` (width / height): unchanged for
    /// square and wide frames; a tall frame keeps the view across that a
    /// square one has (its vertical field widens, as Blender's automatic
    /// sensor fit does), so a portrait frame shows the whole bust with room
    /// above and below rather than a crop of its middle.
    pub fn fitted(self, aspect: f32) -> Camera {
        if !(aspect > 0.0 && aspect < 1.0) {
            return self;
        }
        Camera {
            yfov: 2.0 * ((self.yfov / 2.0).tan() / aspect).atan(),
            ..self
        }
    }
}

/// A loaded head rig.
#[derive(Clone, Debug)]
pub struct Rig {
    pub parts: Vec<Part>,
    /// Names of the rig's own morph targets.
    pub shape_names: Vec<String>,
    /// Neck pivot in rig space.
    pub pivot: Vec3,
    pub camera: Camera,
}

/// How canonical weights (the 46-shape set) drive a rig's own shapes:
/// for each rig shape, the canonical shapes whose mean weight it takes.
#[derive(Clone, Debug)]
pub struct ShapeMap {
    pub sources: Vec<Vec<Shape>>,
    /// Canonical shapes no rig shape responds to.
    pub missing: Vec<Shape>,
    /// The rig's eye-direction shapes (`eyeLook*`): (rig shape, direction,
    /// subject's left eye), for rigs whose eyes are not parts of their own.
    pub gaze: Vec<(usize, names::GazeShape, bool)>,
}

/// Gaze angle at which an eye-direction shape reaches weight 1, degrees.
pub const GAZE_SHAPE_FULL_DEG: f32 = 30.0;

impl ShapeMap {
    pub fn new(rig_shapes: &[String]) -> Self {
        let sources: Vec<Vec<Shape>> = rig_shapes
            .iter()
            .map(|name| {
                names::shape_targets(name)
                    .into_iter()
                    .map(|(shape, _)| shape)
                    .collect()
            })
            .collect();
        let missing = Shape::ALL
            .into_iter()
            .filter(|shape| !sources.iter().any(|s| s.contains(shape)))
            .collect();
        let gaze = rig_shapes
            .iter()
            .enumerate()
            .filter_map(|(i, n)| names::gaze_shape(n).map(|(d, left)| (i, d, left)))
            .collect();
        ShapeMap {
            sources,
            missing,
            gaze,
        }
    }

    /// Sets the eye-direction shapes' weights for `gaze` (yaw, pitch in
    /// degrees; +yaw toward the subject's left, +pitch up): looking left
    /// turns the left eye out and the right eye in.
    pub fn apply_gaze(&self, gaze: (f32, f32), out: &mut [f32]) {
        use names::GazeShape;
        let (yaw, pitch) = (gaze.0 / GAZE_SHAPE_FULL_DEG, gaze.1 / GAZE_SHAPE_FULL_DEG);
        for &(i, dir, left) in &self.gaze {
            // Toward the subject's left: out for the left eye, in for the right.
            let toward_left = match (dir, left) {
                (GazeShape::Out, true) | (GazeShape::In, false) => Some(yaw),
                (GazeShape::In, true) | (GazeShape::Out, false) => Some(-yaw),
                _ => None,
            };
            let w = match (dir, toward_left) {
                (_, Some(v)) => v,
                (GazeShape::Up, None) => pitch,
                (GazeShape::Down, None) => -pitch,
                _ => 0.0,
            };
            if let Some(o) = out.get_mut(i) {
                *o = w.clamp(0.0, 1.0);
            }
        }
    }

    /// Weights of the rig's shapes from canonical weights.
    pub fn apply(&self, canonical: &[f32; SHAPE_COUNT], out: &mut [f32]) {
        for (o, src) in out.iter_mut().zip(&self.sources) {
            *o = if src.is_empty() {
                0.0
            } else {
                src.iter().map(|s| canonical[*s]).sum::<f32>() / src.len() as f32
            };
        }
    }
}

/// What a framed camera shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Framing {
    /// Brows to chin.
    Face,
    /// The whole head.
    Head,
    /// Head and shoulders.
    Bust,
}

impl Rig {
    /// The index of the rig's own shape called `name`, matched after
    /// folding ([`names::same_name`]).
    pub fn shape_named(&self, name: &str) -> Option<usize> {
        self.shape_names
            .iter()
            .position(|n| names::same_name(n, name))
    }

    /// The box (min, max) that `framing` shows: from the parts that turn
    /// with the head (the whole rig when none does). The face is the middle
    /// of the head's height (from a sixth above its bottom to a fifth below
    /// its top) and four fifths of its width; the bust adds below the head
    /// 0.6 of its height, as far as the rig goes.
    pub fn framing_box(&self, framing: Framing) -> (Vec3, Vec3) {
        let head_points: Vec<&Vec3> = self
            .parts
            .iter()
            .flat_map(|p| {
                let rigid = !matches!(p.attach, Attach::Static);
                p.positions
                    .iter()
                    .enumerate()
                    .filter(move |(i, _)| rigid || p.head_weights.get(*i).is_some_and(|w| *w > 0.5))
                    .map(|(_, v)| v)
            })
            .collect();
        let (lo, hi) = if head_points.is_empty() {
            self.bounds()
        } else {
            point_bounds(head_points)
        };
        let size = hi - lo;
        match framing {
            Framing::Head => (lo, hi),
            Framing::Face => (
                Vec3::new(lo.x + 0.1 * size.x, lo.y + size.y / 6.0, lo.z),
                Vec3::new(hi.x - 0.1 * size.x, hi.y - 0.2 * size.y, hi.z),
            ),
            Framing::Bust => {
                let (all_lo, all_hi) = self.bounds();
                let bottom = (lo.y - 0.6 * size.y).max(all_lo.y);
                let below: Vec<&Vec3> = self
                    .parts
                    .iter()
                    .flat_map(|p| &p.positions)
                    .filter(|v| v.y >= bottom)
                    .collect();
                let (blo, bhi) = point_bounds(below);
                (
                    Vec3::new(blo.x, bottom, blo.z),
                    Vec3::new(bhi.x, hi.y.min(all_hi.y), bhi.z),
                )
            }
        }
    }

    /// A camera in front of the rig (looking along −Z) that fits the box of
    /// `framing` into a frame of `aspect` (width / height) with a 6 %
    /// margin, with vertical field of view `yfov` (radians).
    pub fn framed_camera(&self, framing: Framing, aspect: f32, yfov: f32) -> Camera {
        let (lo, hi) = self.framing_box(framing);
        let centre = (lo + hi) * 0.5;
        let half = (hi - lo) * 0.5 * 1.06;
        let t = (yfov * 0.5).tan();
        let distance = (half.y / t).max(half.x / (t * aspect.max(1e-3))) + half.z;
        let (all_lo, all_hi) = self.bounds();
        let depth = (all_hi - all_lo).length().max(1e-3);
        Camera {
            position: Vec3::new(centre.x, centre.y, centre.z + distance),
            rotation: Quat::IDENTITY,
            yfov,
            znear: (distance - depth).max(distance * 0.01),
            zfar: distance + depth * 2.0,
        }
    }

    /// Bounding box of all parts at the neutral pose.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        parts_bounds(&self.parts)
    }

    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(|p| p.indices.len() / 3).sum()
    }

    /// A camera that frames the whole rig from the front, for rigs that
    /// bring none.
    pub fn framing_camera(lo: Vec3, hi: Vec3) -> Camera {
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo) * 0.5).length().max(1e-3);
        let yfov = 0.42f32;
        let distance = radius / (yfov * 0.5).sin();
        Camera {
            position: centre + Vec3::Z * distance,
            rotation: Quat::IDENTITY,
            yfov,
            znear: (distance - radius * 1.5).max(distance * 0.01),
            zfar: distance + radius * 2.0,
        }
    }
}

/// Blendshape deformation of one part: `base + Σ wᵢ Δᵢ` for positions and
/// normals, over the targets whose weight is non-zero. Writes interleaved
/// position/normal floats (6 per vertex) into `out`.
pub fn morph_part(part: &Part, rig_weights: &[f32], out: &mut Vec<[f32; 6]>) {
    out.clear();
    out.extend(
        part.positions
            .iter()
            .zip(&part.normals)
            .map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z]),
    );
    for t in &part.targets {
        let w = rig_weights.get(t.shape).copied().unwrap_or(0.0);
        if w == 0.0 {
            continue;
        }
        for ((&i, dp), dn) in t.indices.iter().zip(&t.positions).zip(&t.normals) {
            let v = &mut out[i as usize];
            v[0] += w * dp.x;
            v[1] += w * dp.y;
            v[2] += w * dp.z;
            v[3] += w * dn.x;
            v[4] += w * dn.y;
            v[5] += w * dn.z;
        }
    }
}

/// The reference version of [`morph_part`]: dense, one vertex at a time.
pub fn morph_part_reference(part: &Part, rig_weights: &[f32]) -> Vec<[f32; 6]> {
    (0..part.positions.len())
        .map(|v| {
            let mut p = part.positions[v];
            let mut n = part.normals[v];
            for t in &part.targets {
                let w = rig_weights.get(t.shape).copied().unwrap_or(0.0);
                if let Some(k) = t.indices.iter().position(|&i| i as usize == v) {
                    p += t.positions[k] * w;
                    n += t.normals[k] * w;
                }
            }
            [p.x, p.y, p.z, n.x, n.y, n.z]
        })
        .collect()
}

/// Area-weighted vertex normals of a triangle mesh.
pub fn mesh_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    }
    normals
        .into_iter()
        .map(|n| n.normalize_or(Vec3::Y))
        .collect()
}

/// Linear light of an 8-bit sRGB channel (the sRGB transfer function).
pub fn srgb_to_linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Bounding box (min, max) of points; infinite and inverted when empty.
pub fn point_bounds<'a>(points: impl IntoIterator<Item = &'a Vec3>) -> (Vec3, Vec3) {
    points.into_iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// Bounding box of all parts' neutral positions.
pub fn parts_bounds(parts: &[Part]) -> (Vec3, Vec3) {
    point_bounds(parts.iter().flat_map(|p| &p.positions))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eye_direction_shapes_follow_the_gaze() {
        let names: Vec<String> = [
            "eyeLookOut_L",
            "eyeLookIn_R",
            "eyeLookUpLeft",
            "blendShape1.eyelookdown_r",
            "jawOpen",
            "eyeLookIn",
        ]
        .map(String::from)
        .to_vec();
        let map = ShapeMap::new(&names);
        assert_eq!(map.gaze.len(), 4, "{:?}", map.gaze);
        let mut w = vec![0.7; names.len()];
        // Half a full look to the subject's left, and fully down.
        map.apply_gaze((15.0, -30.0), &mut w);
        assert_eq!(w, vec![0.5, 0.5, 0.0, 1.0, 0.7, 0.7]);
        map.apply_gaze((-60.0, 10.0), &mut w);
        assert_eq!(w[..4], [0.0, 0.0, 1.0 / 3.0, 0.0]);
    }
}
