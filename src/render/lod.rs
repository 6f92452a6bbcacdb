//! Level of detail by output size: before upload, each large part's
//! triangles are simplified by edge collapse (meshoptimizer) as far as the
//! surface stays within a fraction of a pixel of the full mesh at the
//! output resolution. A 512×512 frame has about 4 pixels per triangle of
//! the bundled head, and lavapipe's cost follows the triangle count; at
//! 1080p the same error bound keeps more triangles.
//!
//! The error counts the deformations too: the displacements of the part's
//! largest morph targets, its normals and its share of the head joint's
//! skinning are attributes of the collapse, so the lids, lips and neck keep
//! the vertices their shapes need. Open borders (lid rims, the lip line,
//! part edges) are kept whole. Blended parts and small parts are left as
//! they are. The bundled head's mouth and teeth, seen only between the
//! lips, are held to looser attribute tolerances than the rest
//! ([`INSIDE_GAIN`]). The result depends only on the rig, the camera and
//! the output height, so frames stay a pure function of the configuration.

use crate::face::{AlphaMode, Camera, Part};

/// Parts with fewer triangles are not simplified.
const MIN_TRIANGLES: usize = 1000;
/// Morph targets whose displacements guide the collapse (3 attributes
/// each; meshoptimizer takes at most 32 attributes in all).
const SHAPE_ATTRIBUTES: usize = 8;
/// A normal off by this many radians counts as much as a surface off by
/// the whole error bound.
const NORMAL_TOLERANCE: f32 = 0.1;
/// A vertex colour off by this much (on a 0..1 scale close to sRGB: the
/// square root of linear) counts as much as the whole error bound.
const COLOR_TOLERANCE: f32 = 0.03;
/// How much more the attributes count than their nominal tolerances:
/// meshoptimizer weighs attribute error against position error in its own
/// way, and at gain 1 the brows' vertex colours and the shading were lost
/// at half a pixel. Set by comparing renders with the full mesh (`still
/// --lod 0` against `--lod 0.5`, six poses): gain 30 gives FLIP mean 0.011
/// at 512×512 and 0.003 at 1080p, with no visible change in the brows,
/// lids or lips.
const ATTRIBUTE_GAIN: f32 = 30.0;
/// The gain for the bundled head's mouth and teeth (the parts with
/// `narrow` colours): their normals, colours and shapes are held to the
/// nominal tolerances. They show only between the lips, darkened with
/// depth, and at gain 30 their normals kept 7,078 of their 7,322
/// triangles at 512×512; at gain 1 they keep 4,480 (2,126 + 2,354), with
/// no difference to the eye in crops of the open, parted and dropped jaw
/// at 512×512 and 1080p (about 100 more pixels of the open mouth's crop
/// at 512×512 differ by over 8 codes from the full mesh's).
const INSIDE_GAIN: f32 = 1.0;
/// Metres a vertex moves per unit of head-joint skin weight, roughly (a
/// 20° turn, 15 cm from the pivot), for weighing the skinning attribute.
const SKIN_WEIGHT_SPAN: f32 = 0.05;

/// The world-space error allowed for `pixels` of error at the output
/// height: the size of a pixel at the depth of the rig's nearest vertex.
pub fn error_bound(parts: &[Part], camera: &Camera, height: u32, pixels: f32) -> f32 {
    pixels.max(0.0) * nearest_pixel(parts, camera, height)
}

/// The size of a pixel (metres) at the depth of the rig's nearest vertex
/// at rest, at the output height: the smallest a pixel's footprint on the
/// rig gets (0 when nothing lies in front of the camera).
pub fn nearest_pixel(parts: &[Part], camera: &Camera, height: u32) -> f32 {
    let view = camera.view();
    let nearest = parts
        .iter()
        .flat_map(|p| &p.positions)
        .map(|&v| -view.transform_point3(v).z)
        .filter(|&d| d > camera.znear)
        .fold(f32::INFINITY, f32::min);
    if !nearest.is_finite() || height == 0 {
        return 0.0;
    }
    2.0 * nearest * (camera.yfov / 2.0).tan() / height as f32
}

/// The part's triangles, simplified to within `error` metres (the part's
/// own indices when it is not simplified).
pub fn simplified_indices(part: &Part, error: f32) -> Vec<u32> {
    let triangles = part.indices.len() / 3;
    if error <= 0.0 || triangles < MIN_TRIANGLES || part.alpha == AlphaMode::Blend {
        return part.indices.clone();
    }
    let n = part.positions.len();
    // The largest targets by summed squared displacement.
    let mut order: Vec<(f32, usize)> = part
        .targets
        .iter()
        .enumerate()
        .map(|(i, t)| (t.positions.iter().map(|d| d.length_squared()).sum(), i))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let shapes: Vec<usize> = order
        .iter()
        .take(SHAPE_ATTRIBUTES)
        .map(|&(_, i)| i)
        .collect();
    let skinned = part.head_weights.len() == n;
    let stride = 3 * shapes.len() + 6 + usize::from(skinned);
    let mut attributes = vec![0.0f32; n * stride];
    for (slot, &s) in shapes.iter().enumerate() {
        let target = &part.targets[s];
        for (&i, d) in target.indices.iter().zip(&target.positions) {
            let a = i as usize * stride + 3 * slot;
            if let Some(out) = attributes.get_mut(a..a + 3) {
                out.copy_from_slice(&d.to_array());
            }
        }
    }
    let normal_at = 3 * shapes.len();
    for (i, normal) in part.normals.iter().enumerate().take(n) {
        attributes[i * stride + normal_at..i * stride + normal_at + 3]
            .copy_from_slice(&normal.to_array());
    }
    let color_at = normal_at + 3;
    for (i, c) in part.colors.iter().enumerate().take(n) {
        for k in 0..3 {
            attributes[i * stride + color_at + k] = (c[k] as f32 / 255.0).sqrt();
        }
    }
    if skinned {
        for (i, &w) in part.head_weights.iter().enumerate() {
            attributes[i * stride + stride - 1] = w;
        }
    }
    // meshoptimizer measures positions in units of the part's extent and
    // attributes times their weights: these weights turn metres of
    // displacement, and the tolerances above, into those units, times the
    // gain.
    let positions: Vec<[f32; 3]> = part.positions.iter().map(|v| v.to_array()).collect();
    let gain = if part.narrow.is_some() {
        INSIDE_GAIN
    } else {
        ATTRIBUTE_GAIN
    };
    let per_metre = gain / meshopt::simplify_scale_decoder(&positions).max(f32::EPSILON);
    let mut weights = vec![per_metre; 3 * shapes.len()];
    weights.extend([per_metre * error / NORMAL_TOLERANCE; 3]);
    weights.extend([per_metre * error / COLOR_TOLERANCE; 3]);
    if skinned {
        weights.push(per_metre * SKIN_WEIGHT_SPAN);
    }
    let locks = vec![false; n];
    let simplified = meshopt::simplify_with_attributes_and_locks_decoder(
        &part.indices,
        &positions,
        &attributes,
        &weights,
        stride * std::mem::size_of::<f32>(),
        &locks,
        0,
        error,
        meshopt::SimplifyOptions::LockBorder | meshopt::SimplifyOptions::ErrorAbsolute,
        None,
    );
    if simplified.is_empty() {
        part.indices.clone()
    } else {
        simplified
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::{Attach, PartTarget};
    use glam::Vec3;

    /// A flat 10 cm square of `n`×`n` quads facing +Z at z = 0, optionally
    /// with a target that raises a 2 cm bump in its middle.
    fn sheet(n: u32, bump: bool) -> Part {
        let mut positions = Vec::new();
        for y in 0..=n {
            for x in 0..=n {
                let s = 0.1 / n as f32;
                positions.push(Vec3::new(x as f32 * s - 0.05, y as f32 * s - 0.05, 0.0));
            }
        }
        let mut indices = Vec::new();
        for y in 0..n {
            for x in 0..n {
                let a = y * (n + 1) + x;
                indices.extend([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1]);
            }
        }
        let mut targets = Vec::new();
        if bump {
            let mut t = PartTarget::default();
            for (i, p) in positions.iter().enumerate() {
                let r = (p.x * p.x + p.y * p.y).sqrt();
                if r < 0.02 {
                    t.indices.push(i as u32);
                    t.positions
                        .push(Vec3::Z * 0.01 * (1.0 + (r / 0.02 * std::f32::consts::PI).cos()));
                    t.normals.push(Vec3::ZERO);
                }
            }
            targets.push(t);
        }
        let count = positions.len();
        Part {
            name: "sheet".into(),
            attach: Attach::Head,
            positions,
            normals: vec![Vec3::Z; count],
            colors: vec![[200, 150, 120, 255]; count],
            indices,
            targets,
            uvs: Vec::new(),
            texture: None,
            alpha: AlphaMode::Opaque,
            double_sided: false,
            head_weights: Vec::new(),
            look: None,
            opening: Vec::new(),
            narrow: None,
        }
    }

    fn used(indices: &[u32], p: &Part, inside: impl Fn(Vec3) -> bool) -> usize {
        let mut seen: Vec<u32> = indices
            .iter()
            .copied()
            .filter(|&i| inside(p.positions[i as usize]))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        seen.len()
    }

    #[test]
    fn a_flat_sheet_collapses_and_its_border_stays() {
        let p = sheet(40, false);
        let lod = simplified_indices(&p, 0.0002);
        assert!(
            lod.len() * 10 < p.indices.len(),
            "{} of {}",
            lod.len(),
            p.indices.len()
        );
        // Every border vertex is still used (the outline is kept whole).
        let on_border = |v: Vec3| v.x.abs() > 0.0499 || v.y.abs() > 0.0499;
        assert_eq!(used(&lod, &p, on_border), used(&p.indices, &p, on_border));
        // No error bound: the part's own triangles.
        assert_eq!(simplified_indices(&p, 0.0), p.indices);
    }

    #[test]
    fn a_shape_keeps_the_vertices_it_moves() {
        let flat = sheet(40, false);
        let bumped = sheet(40, true);
        let near_bump = |v: Vec3| (v.x * v.x + v.y * v.y).sqrt() < 0.018;
        let flat_kept = used(&simplified_indices(&flat, 0.0002), &flat, near_bump);
        let bump_kept = used(&simplified_indices(&bumped, 0.0002), &bumped, near_bump);
        let all = used(&bumped.indices, &bumped, near_bump);
        assert!(
            flat_kept * 4 < all,
            "flat sheet kept {flat_kept} of {all} there"
        );
        assert!(
            bump_kept * 2 > all,
            "a 2 cm bump kept only {bump_kept} of {all}"
        );
    }

    #[test]
    fn small_and_blended_parts_are_left_whole_and_eyes_are_not() {
        let small = sheet(20, false);
        assert!(small.indices.len() / 3 < MIN_TRIANGLES);
        assert_eq!(simplified_indices(&small, 0.001), small.indices);
        let mut blended = sheet(40, false);
        blended.alpha = AlphaMode::Blend;
        assert_eq!(simplified_indices(&blended, 0.001), blended.indices);
        // An eye turns rigidly about its centre: its surface is simplified
        // like any other part's.
        let mut eye = sheet(40, false);
        eye.attach = Attach::Eye { centre: Vec3::ZERO };
        assert!(simplified_indices(&eye, 0.001).len() * 4 < eye.indices.len());
    }

    #[test]
    fn the_bundled_mouth_and_teeth_are_held_to_the_nominal_tolerances() {
        // At gain 30 their normals kept nearly all of their triangles.
        let rig = crate::rig::bundled::bundled_head().expect("the bundled head loads");
        let error = error_bound(&rig.parts, &rig.camera, 512, 0.5);
        let (mut kept, mut all) = (0, 0);
        for p in rig.parts.iter().filter(|p| p.narrow.is_some()) {
            kept += simplified_indices(p, error).len() / 3;
            all += p.indices.len() / 3;
        }
        assert!(
            all > 5000,
            "the bundled mouth and teeth have {all} triangles"
        );
        assert!(
            kept * 10 < all * 7,
            "kept {kept} of {all} triangles at 512x512"
        );
    }

    #[test]
    fn the_bound_is_a_pixel_at_the_nearest_depth() {
        let p = sheet(4, false);
        let camera = Camera {
            position: Vec3::new(0.0, 0.0, 1.0),
            rotation: glam::Quat::IDENTITY,
            yfov: 0.5,
            znear: 0.01,
            zfar: 10.0,
        };
        let e512 = error_bound(std::slice::from_ref(&p), &camera, 512, 1.0);
        let expected = 2.0 * (0.25f32).tan() / 512.0;
        assert!((e512 - expected).abs() < 1e-7, "{e512} vs {expected}");
        let e1024 = error_bound(std::slice::from_ref(&p), &camera, 1024, 0.5);
        assert!((e1024 - expected / 4.0).abs() < 1e-7);
        assert_eq!(
            error_bound(std::slice::from_ref(&p), &camera, 512, 0.0),
            0.0
        );
    }
}
