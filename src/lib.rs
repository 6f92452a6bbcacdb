//! headmotion: talking-head animation from speech.
//!
//! Stages, each passing plain data to the next (see DESIGN.md): `audio`
//! (WAV decoding, mono mix, resampling),
//! `motion` (pose conventions, slerp), `track` (head tracks in and out),
//! `face` (rigs, blendshapes), `render` (wgpu, the only GPU code), `sink`
//! (PNG frames), `compare` (FLIP image comparison), `headgen` (the bundled
//! head's generator) and `cli` (argument parsing into checked
//! configurations).

#![deny(unsafe_code)]
// Numeric code (HMMs, matrices) indexes several arrays by the same loop
// variable; iterator chains there would hide the maths.
#![allow(clippy::needless_range_loop)]

pub mod audio;
pub mod bench;
pub mod bench_model;
pub mod cli;
pub mod compare;
pub mod corpus;
pub mod eval;
pub mod export;
pub mod face;
pub mod fuzzing;
pub mod headgen;
pub mod interrupt;
pub mod model;
pub mod motion;
pub mod pipeline;
pub mod pitch;
pub mod prosody;
pub mod random;
pub mod render;
pub mod sink;
pub mod track;
pub mod video;
