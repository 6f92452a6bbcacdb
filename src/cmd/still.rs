//! `headmotion still`: one posed frame to a PNG.

use super::args::{self, ViewArgs};
use super::common::{load_head, warn_unused_weights};
use super::exit::Failure;
use clap::Args;
use headmotion::face::expression::{Expression, FaceLayers};
use headmotion::face::gaze::{hold_in_world, lids_follow_gaze, LookAt};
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
    /// short forms like JawDrop or AU45_L, ARKit names, or the rig's own
    /// shape names).
    #[arg(long, default_value = "", value_parser = args::weights)]
    pub weights: args::Weights,
    /// An expression added to the weights, NAME[:INTENSITY] (smile, frown,
    /// surprise, concern; intensity 0..1, default 1); repeatable.
    #[arg(long = "expression", value_parser = args::expression)]
    pub expressions: Vec<Expression>,
    /// Gaze YAW,PITCH in degrees (+yaw to the subject's left, +pitch up).
    #[arg(long, default_value = "0,0", allow_hyphen_values = true, value_parser = args::gaze)]
    pub gaze: (f32, f32),
    /// Where the eyes address instead of `--gaze`: `camera`, or a point
    /// X,Y,Z in metres about the point between the eyes (+X the subject's
    /// left, +Y up, +Z toward the default camera); the eyes counter-rotate
    /// against the pose to look at it.
    #[arg(long, allow_hyphen_values = true, value_parser = args::look_at, conflicts_with = "gaze")]
    pub look_at: Option<LookAt>,
    #[command(flatten)]
    pub view: ViewArgs,
}

pub fn run(a: StillArgs) -> Result<(), Failure> {
    let mut rig = load_head(a.view.head.as_deref())?;
    rig.camera = a.view.camera(&rig);
    // Names that are not canonical: the rig's own shapes, set directly.
    if let Some((name, _)) = a
        .weights
        .rig
        .iter()
        .find(|(n, _)| rig.shape_named(n).is_none())
    {
        return Err(Failure::BadInput(format!(
            "--weights: unknown shape `{name}`: not a canonical or ARKit name, nor a shape of {} (run `headmotion info{}` for the names)",
            a.view
                .head
                .as_deref()
                .map_or("the bundled head".to_string(), |p| p.display().to_string()),
            a.view
                .head
                .as_deref()
                .map_or(String::new(), |p| format!(" --head {}", p.display()))
        )));
    }
    if a.expressions.iter().any(|e| e.span.is_some()) {
        return Err(Failure::BadInput(
            "--expression: a still has no time; give NAME[:INTENSITY] without @START-END".into(),
        ));
    }
    let mut weights = a.weights.canonical;
    if !a.expressions.is_empty() {
        let layer = FaceLayers {
            offsets: None,
            expressions: a.expressions.clone(),
        }
        .at(0.0);
        for (w, add) in weights.iter_mut().zip(layer) {
            *w = (*w + add).clamp(0.0, 1.0);
        }
    }
    let (names, extra): (Vec<String>, Vec<f32>) = a.weights.rig.iter().cloned().unzip();
    let pose = Pose::new(a.pitch, a.yaw, a.roll);
    let gaze = match a.look_at {
        Some(target) => {
            let gaze = hold_in_world(&[target.direction()], &[pose])[0];
            let mut w = [weights];
            lids_follow_gaze(&mut w, &[gaze]);
            weights = w[0];
            gaze
        }
        None => a.gaze,
    };
    let input = FrameInput {
        pose,
        weights,
        gaze,
        extra,
    };
    let mut renderer = Renderer::new(rig, a.view.render_config())?;
    renderer.set_extra_names(&names);
    warn_unused_weights(&renderer, &a.weights.canonical);
    let frame = renderer.render_frame(&input)?;
    let png = encode_png(&frame)?;
    write_atomic(&a.output, &png)?;
    Ok(())
}
