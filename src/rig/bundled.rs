//! The bundled head: the GLB that `headkit` converts from ICT-FaceKit
//! (`assets/head.glb`) and the facts about it that other stages need — the
//! neck pivot, the eyes, the default camera, the jaw joint and how far the
//! jaw shapes turn it (the BVH export's jaw). They live here, with the
//! head, so the exporter and the converter read the same numbers and
//! neither borrows from the other. Metres, the project's axes
//! (docs/DESIGN.md, Conventions).

use super::load::{load_gltf_bytes, load_rig, RigError};
use super::Rig;
use glam::Vec3;
use std::path::Path;

/// The bundled head, converted by `cargo run --release --bin make-head`.
pub const BUNDLED_HEAD: &[u8] = include_bytes!("../../assets/head.glb");
/// The name the bundled head goes by in messages.
pub const BUNDLED_HEAD_NAME: &str = "assets/head.glb";

/// Neck pivot: the head joint's origin, about which the head pose turns
/// (the upper cervical spine, behind the jaw, 8.6 cm below the eyes).
pub const PIVOT: Vec3 = Vec3::new(0.0, -0.05, 0.0);
/// Eye centres (the centres of the eyeballs' bounds), subject's left (+X)
/// first.
pub const EYE_CENTRES: [Vec3; 2] = [
    Vec3::new(0.031_562_45, 0.036_130_75, 0.080_493_4),
    Vec3::new(-0.031_562_45, 0.036_130_75, 0.080_493_4),
];
/// Camera: position and vertical field of view (radians): head, neck and
/// the top of the chest, the cut of the bust just below the frame.
pub const CAMERA_POSITION: Vec3 = Vec3::new(0.0, -0.003, 0.81);
pub const CAMERA_YFOV: f32 = 0.42;

/// Jaw rotation of `AU26_JawDrop` and `AU27_MouthStretch` at weight 1,
/// degrees (also used by the BVH export's jaw joint).
pub const JAW_DROP_DEG: f32 = 13.0;
pub const MOUTH_STRETCH_DEG: f32 = 19.0;

/// The jaw's hinge, fitted to the kit's lower teeth under `jawOpen`.
pub const JAW_JOINT: Vec3 = Vec3::new(0.0, -0.0055, 0.0182);

/// The bundled head as a rig.
pub fn bundled_head() -> Result<Rig, RigError> {
    load_gltf_bytes(BUNDLED_HEAD, Path::new(BUNDLED_HEAD_NAME))
}

/// The rig at `path`, or the bundled head when there is none.
pub fn load_head(path: Option<&Path>) -> Result<Rig, RigError> {
    match path {
        Some(p) => load_rig(p),
        None => bundled_head(),
    }
}
