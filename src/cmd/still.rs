//! `headmotion still`: one posed frame to a PNG.

use super::args::{self, ViewArgs};
use super::common::{load_head, warn_missing};
use super::exit::Failure;
use clap::Args;
use headmotion::face::SHAPE_COUNT;
use headmotion::motion::Pose;
use headmotion::render::{FrameInput, Renderer};
use headmotion::sink::{encode_png, write_atomic};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct StillArgs {
    #[arg(short, long)]
    pub output: PathBuf,
    /// Degrees; + turns the face down.
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = args::degrees)]
    pub pitch: f32,
    /// Degrees; + turns the face toward the subject's left (viewer's right).
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = args::degrees)]
    pub yaw: f32,
    /// Degrees; + tilts the head toward the subject's right shoulder.
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = args::degrees)]
    pub roll: f32,
    /// Blendshape weights, NAME=VALUE,... (names from the 46-shape set,
    /// short forms like JawDrop or AU45_L, or ARKit names).
    #[arg(long, default_value = "", value_parser = args::weights)]
    pub weights: [f32; SHAPE_COUNT],
    /// Gaze YAW,PITCH in degrees (+yaw to the subject's left, +pitch up).
    #[arg(long, default_value = "0,0", allow_hyphen_values = true, value_parser = args::gaze)]
    pub gaze: (f32, f32),
    #[command(flatten)]
    pub view: ViewArgs,
}

pub fn run(a: StillArgs) -> Result<(), Failure> {
    let input = FrameInput {
        pose: Pose::new(a.pitch, a.yaw, a.roll),
        weights: a.weights,
        gaze: a.gaze,
    };
    let mut rig = load_head(a.view.head.as_deref())?;
    rig.camera = a.view.camera(&rig);
    let mut renderer = Renderer::new(rig, a.view.render_config())?;
    warn_missing(&renderer);
    let frame = renderer.render_frame(&input)?;
    let png = encode_png(&frame)?;
    write_atomic(&a.output, &png)?;
    Ok(())
}
