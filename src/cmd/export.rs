//! `headmotion export`: the animation for other tools, as glTF (the rig with
//! one animation) or BVH (head and jaw).

use super::args::{self, PerformArgs};
use super::batch;
use super::common::{create_parent, load_head, Performer};
use super::exit::{bad_input, Failure};
use clap::Args;
use headmotion::export::{animated_glb, bvh, livelink_csv};
use headmotion::face::bundled::{BUNDLED_HEAD, BUNDLED_HEAD_NAME};
use headmotion::sink::write_atomic;
use headmotion::track::FrameRate;
use std::path::{Path, PathBuf};

/// Keys per second in (0, 1000], as [`args::fps`] reads rates.
fn key_rate(s: &str) -> Result<FrameRate, String> {
    args::fps(s)
        .ok()
        .filter(|r| r.as_f64() <= 1000.0)
        .ok_or_else(|| "expected (0, 1000] keys per second (24, 29.97, 24000/1001)".into())
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Speech to animate: WAV, FLAC, MP3, Ogg, M4A, AIFF or CAF (or give
    /// --track). Several files make a batch; `-o` then names `{stem}`.
    pub audio: Vec<PathBuf>,
    /// A file listing more inputs, one path per line (blank lines and `#`
    /// comments skipped; relative paths from the list's folder).
    #[arg(long)]
    pub list: Option<PathBuf>,
    /// `.glb` (the head with its 46 morph targets, camera and one
    /// animation), `.bvh` (neck, head and jaw) or `.csv` (a Live Link Face
    /// take: 52 ARKit curves, head and eye angles, for Unreal).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Animation keys per second.
    #[arg(long, default_value = "120", allow_hyphen_values = true, value_parser = key_rate)]
    pub fps: FrameRate,
    /// Rig to export with the animation (.glb; default: the bundled head).
    #[arg(long)]
    pub head: Option<PathBuf>,
    #[command(flatten)]
    pub perform: PerformArgs,
}

pub fn run(a: ExportArgs) -> Result<(), Failure> {
    let inputs = batch::inputs(&a.audio, a.list.as_deref())?;
    let performer = Performer::new(&a.perform)?;
    performer.canonical_weights_only("export")?;
    if inputs.len() <= 1 {
        return export(
            &a,
            inputs.first().map(PathBuf::as_path),
            &a.output,
            &performer,
        );
    }
    if a.perform.track.is_some() {
        return Err(Failure::BadInput(
            "--track exports one given track: give one AUDIO file with it".into(),
        ));
    }
    batch::check_outputs(&inputs, &a.output, "-o")?;
    batch::run_all(&inputs, false, |input| {
        let output = batch::expand(&a.output, &batch::stem(input));
        export(&a, Some(input), &output, &performer)
    })
}

fn export(
    a: &ExportArgs,
    audio: Option<&Path>,
    output: &Path,
    performer: &Performer,
) -> Result<(), Failure> {
    let ext = output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if !matches!(ext.as_str(), "glb" | "bvh" | "csv") {
        return Err(Failure::BadInput(format!(
            "{}: expected a .glb, .bvh or .csv (Live Link Face) output",
            output.display()
        )));
    }
    if a.head.is_some() && ext != "glb" {
        return Err(Failure::BadInput(format!(
            "--head applies to .glb exports; .{ext} has its own skeleton or none"
        )));
    }
    let track = performer.perform(audio)?;
    if !track.extra.is_empty() {
        let names: Vec<&str> = track.extra.iter().map(|(n, _)| n.as_str()).collect();
        eprintln!(
            "headmotion: warning: the export carries the 46 canonical shapes; ignoring track columns that name none: {}",
            names.join(", ")
        );
    }
    create_parent(output)?;
    let bytes = if ext == "glb" {
        let (rig, name) = match &a.head {
            Some(p) => {
                // Check it loads as a rig first, for a clear error.
                load_head(Some(p))?;
                (
                    std::fs::read(p).map_err(|e| {
                        Failure::BadInput(format!("{}: cannot read: {e}", p.display()))
                    })?,
                    p.display().to_string(),
                )
            }
            None => (BUNDLED_HEAD.to_vec(), BUNDLED_HEAD_NAME.to_string()),
        };
        animated_glb(&rig, &name, &track, a.fps).map_err(bad_input)?
    } else if ext == "csv" {
        livelink_csv(&track, a.fps)
            .map_err(|e| Failure::BadInput(format!("{}: {e}", output.display())))?
    } else {
        bvh(&track, a.fps).into_bytes()
    };
    write_atomic(output, &bytes)?;
    Ok(())
}
