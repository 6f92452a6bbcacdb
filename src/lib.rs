//! headmotion: talking-head animation from speech.
//!
//! The library is a chain of stages in data-flow order, each passing plain
//! data to the next and importing only stages before it
//! (docs/DESIGN.md, Module layout):
//!
//! - foundations: `random` (counter-based seeded randomness), `stats`
//!   (means, percentiles, correlation, CCA, smoothing), `parallel` (fan-out
//!   over threads that re-raises a worker's panic), `params` (the range
//!   error every stage returns, keyed by `Param`), `shapes` (the 46
//!   blendshapes as the `Shape` enum, and the name map), `text` (line
//!   numbers for CSV records), `viterbi` (search through a loop of small
//!   HMMs);
//! - `audio` (WAV decoding, mono mix, resampling) → `phones` (cepstra and
//!   the phone recogniser) → `pitch` (F0 tracker, and the cepstra in the
//!   same pass) → `prosody` (features at 120 frames/s, utterances);
//! - `motion` (pose convention, quaternions, squad) → `model` (codebook,
//!   cluster HMMs, bigram, decoding, training);
//! - `track` (poses, weights and gaze over time) → `formats` (BVH, TRC, Live
//!   Link Face, track CSV) → `corpus` (takes for training);
//! - `rig` (glTF and OBJ rigs, the bundled head's facts, the shape map,
//!   morphing) and `face` (face animation from prosody and phones: the
//!   mouth with its loudness and phone drivers, brows, blinks, gaze; it
//!   re-exports the rig's items under their older paths) → `perform`
//!   (audio or a track → a performance);
//! - `render` (wgpu, the only GPU code) → `sink` (PNG, video, the render
//!   loop, atomic files) → `export` (glTF, BVH) → `eval` (protocols, plots)
//!   and `compare` (FLIP);
//! - `headkit` (the converter of ICT-FaceKit into the bundled head) and
//!   `fuzzing` (fuzz entry points).
//!
//! The command line (`src/cmd/`, in the binary) turns flags into the checked
//! parameter types these stages take; no stage sees a flag.

#![deny(unsafe_code)]
// Numeric code (HMMs, matrices) indexes several arrays by the same loop
// variable; iterator chains there would hide the maths.
#![allow(clippy::needless_range_loop)]

pub mod audio;
pub mod compare;
pub mod corpus;
pub mod eval;
pub mod export;
pub mod face;
pub mod flip;
pub mod formats;
pub mod fuzzing;
pub mod headkit;
pub mod logistic;
pub mod model;
pub mod motion;
pub mod parallel;
pub mod params;
pub mod perform;
pub mod phones;
pub mod pitch;
pub mod prosody;
pub mod random;
pub mod render;
pub mod rig;
pub mod shapes;
pub mod sink;
pub mod stats;
pub mod text;
pub mod track;
pub mod viterbi;
