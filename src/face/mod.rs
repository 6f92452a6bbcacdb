//! The face stage: the face's animation from the voice. The mouth from the
//! phones or the loudness (`mouth`), brows, blinks and gaze (`animate`),
//! expressions and weight offsets on cue (`expression`), and the gaze held
//! in the world while the head turns (`gaze`): 46 canonical weights and a
//! gaze per feature frame, for any rig.
//!
//! The animation needs no rig: it imports only the foundations and the
//! stages before it. The rig (loading, the bundled head, morphing) is
//! [`crate::rig`]; its items are re-exported here so the paths other code
//! and tests use (`face::Rig`, `face::load::load_rig`, `face::bundled`)
//! keep working.

pub mod animate;
pub mod brows;
pub mod expression;
pub mod gaze;
pub mod mouth;

pub use crate::rig::{bundled, glb, load, names, texture};
pub use crate::rig::{
    mesh_normals, morph_part, morph_part_reference, parts_bounds, point_bounds, srgb_to_linear,
    AlphaMode, Attach, Camera, Framing, Look, Part, PartTarget, Rig, ShapeMap, GAZE_SHAPE_FULL_DEG,
};
pub use crate::shapes::{Shape, SHAPE_COUNT, SHAPE_NAMES};
