//! Rig loading: glTF 2.0 / GLB files, and OBJ blendshape sets, into one
//! [`Rig`].
//!
//! glTF: every triangle primitive of the default scene becomes a part in
//! rig space. Morph-target names come from `mesh.extras.targetNames` (the
//! convention of Blender and three.js), else from the mesh name plus an
//! index. The neck pivot is the node named `HeadPivot`, `neck` or `head`
//! (any case) above the morphed mesh; parts below it turn with the head,
//! nodes named `*eye*` turn with the gaze, the rest stay. The first camera
//! node is the default view.
//!
//! OBJ set: a folder with `neutral.obj` and one `<ShapeName>.obj` per shape,
//! every file with the same vertices in the same order (vertex colours as
//! `v x y z r g b`, linear, are read when present; else the `.mtl` diffuse
//! colour of each `usemtl`). Objects or materials named as eyes become eyes.
//!
//! Every accessor range is checked before it is read, so a broken file gives
//! an error naming the file and the problem, never a panic.

mod checks;
mod gltf;
pub use gltf::pick_head_joint;
mod obj;

pub use self::gltf::load_gltf_bytes;
pub use obj::load_obj_files;

use super::{point_bounds, PartTarget, Rig};
use glam::Vec3;
use obj::load_obj_set;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum RigError {
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

pub(super) fn invalid(path: &Path, message: impl Into<String>) -> RigError {
    RigError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Loads a rig from a `.glb`/`.gltf` file, an OBJ set folder, or one `.obj`.
pub fn load_rig(path: &Path) -> Result<Rig, RigError> {
    if path.is_dir() {
        return load_obj_set(path);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "obj" => load_obj_files(path, &[]),
        "glb" | "gltf" => {
            let bytes =
                std::fs::read(path).map_err(|e| invalid(path, format!("cannot read: {e}")))?;
            load_gltf_bytes(&bytes, path)
        }
        _ => Err(invalid(
            path,
            "unknown rig format (expected .glb, .gltf, .obj or a folder with neutral.obj)",
        )),
    }
}

pub(super) fn sparse_target(shape: usize, dpos: &[Vec3], dnrm: &[Vec3]) -> PartTarget {
    let mut t = PartTarget {
        shape,
        ..Default::default()
    };
    for (i, (p, n)) in dpos.iter().zip(dnrm).enumerate() {
        if *p != Vec3::ZERO || *n != Vec3::ZERO {
            t.indices.push(i as u32);
            t.positions.push(*p);
            t.normals.push(*n);
        }
    }
    t
}

/// Whether a node, mesh, object or material name names an eyeball (or a
/// piece of one: sclera, iris, pupil, cornea): `Eye_L`, `LeftEye`,
/// `EyeLeft`, `eyeball`, `M_IrisLeft`; lashes, lids, brows, sockets and the
/// overlay shells some kits put over the eyes (`EyeBlend`, `EyeOcclusion`)
/// are not.
pub(super) fn is_eye_name(names: &[&str]) -> bool {
    let eye = |n: &str| {
        let n = n.to_ascii_lowercase();
        let piece = ["eye", "iris", "sclera", "pupil", "cornea"]
            .iter()
            .any(|k| n.contains(k));
        let not = [
            "lash",
            "lid",
            "brow",
            "socket",
            "blend",
            "occlusion",
            "lacrimal",
            "shadow",
        ]
        .iter()
        .any(|k| n.contains(k));
        piece && !not
    };
    names.iter().any(|n| eye(n))
}

/// Gives the eye parts of each side (of the rig's mid-line) one
/// centre, the middle of all of that side's eye geometry, so an eye made of
/// several pieces (sclera, iris, cornea) turns as one ball.
pub(super) fn unify_eyes(parts: &mut [super::Part]) {
    use super::Attach;
    let (all_lo, all_hi) = super::parts_bounds(parts);
    let mid = 0.5 * (all_lo.x + all_hi.x);
    for left in [true, false] {
        let side: Vec<usize> = parts
            .iter()
            .enumerate()
            .filter(
                |(_, p)| matches!(p.attach, Attach::Eye { centre } if (centre.x >= mid) == left),
            )
            .map(|(i, _)| i)
            .collect();
        if side.len() < 2 {
            continue;
        }
        let (lo, hi) = point_bounds(side.iter().flat_map(|&i| &parts[i].positions));
        let centre = (lo + hi) * 0.5;
        for i in side {
            parts[i].attach = Attach::Eye { centre };
        }
    }
}

pub(super) fn bbox_centre(points: &[Vec3]) -> Vec3 {
    let (lo, hi) = point_bounds(points);
    (lo + hi) * 0.5
}

/// Where a neck pivot usually is, for rigs that do not say: on the
/// mid-line, a fifth of the way up and a little behind the centre.
pub(super) fn default_pivot(lo: Vec3, hi: Vec3) -> Vec3 {
    let c = (lo + hi) * 0.5;
    Vec3::new(c.x, lo.y + 0.2 * (hi.y - lo.y), c.z - 0.1 * (hi.z - lo.z))
}
