//! `headmotion export`: the animation for other tools, as glTF (the rig with
//! one animation), BVH (head and jaw), Live Link Face CSV, USD (`.usda`
//! text or a `.usdz` package: the rig with its UsdSkel animation, or the
//! animation alone) or a JSON take (keys under a rig's own shape names).

use super::args::{self, PerformArgs};
use super::batch;
use super::common::{create_parent, load_head, Performer};
use super::exit::{bad_input, Failure};
use clap::Args;
use headmotion::export::{
    animated_glb, bvh, livelink_csv, usd_animation, usd_stage, usdz, ShapeNaming, Take,
};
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
    /// animation), `.bvh` (neck, head and jaw), `.csv` (a Live Link Face
    /// take: 52 ARKit curves, head and eye angles, for Unreal), `.usda` or
    /// `.usdz` (UsdSkel: the head, skeleton, blend shapes, materials and
    /// animation; see --animation-only) or `.json` (a take: head angles,
    /// gaze and weights under --shape-names, for scripts such as the
    /// Blender add-on).
    #[arg(short, long)]
    pub output: PathBuf,
    /// USD: write the SkelAnimation alone (joints Root, Root/Head and the
    /// eyes; blend shapes named by --shape-names), to compose onto your own
    /// asset, instead of the whole stage with the rig.
    #[arg(long)]
    pub animation_only: bool,
    /// Names of the weights in an animation-only USD layer or a JSON take:
    /// `canonical` (the 46), `arkit` (ARKit's 52, gaze curves included) or
    /// a text file with a rig's own names, one per line, matched as
    /// `render` matches a rig's shapes. Default: the rig's own (the
    /// bundled head's are the canonical 46).
    #[arg(long)]
    pub shape_names: Option<String>,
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
    if matches!(ext.as_str(), "usdc" | "usd") {
        return Err(Failure::BadInput(format!(
            "{}: binary USD (.usdc, .usd) is not written; use .usda (text) or .usdz",
            output.display()
        )));
    }
    if !matches!(
        ext.as_str(),
        "glb" | "bvh" | "csv" | "usda" | "usdz" | "json"
    ) {
        return Err(Failure::BadInput(format!(
            "{}: expected a .glb, .bvh, .csv (Live Link Face), .usda, .usdz or .json (take) output",
            output.display()
        )));
    }
    let usd = matches!(ext.as_str(), "usda" | "usdz");
    if a.head.is_some() && !matches!(ext.as_str(), "glb" | "usda" | "usdz") {
        return Err(Failure::BadInput(format!(
            "--head applies to .glb and USD exports; .{ext} has its own skeleton or none"
        )));
    }
    if a.animation_only && !usd {
        return Err(Failure::BadInput(
            "--animation-only applies to .usda and .usdz exports".into(),
        ));
    }
    if a.shape_names.is_some() && !(ext == "json" || (usd && a.animation_only)) {
        return Err(Failure::BadInput(
            "--shape-names applies to .json takes and --animation-only USD layers (a whole stage keys the rig's own shapes)".into(),
        ));
    }
    let naming = shape_naming(a.shape_names.as_deref())?;
    let track = performer.perform(audio)?;
    let keys_rig_names = matches!(naming, Some(ShapeNaming::Rig(_))) || (usd && !a.animation_only);
    if !track.extra.is_empty() && !keys_rig_names {
        let names: Vec<String> = track.extra.iter().map(|(n, _)| n.clone()).collect();
        super::report::warn(
            None,
            &format!(
                "the export carries the 46 canonical shapes; ignoring track columns that name none: {}",
                super::report::first_of(&names, 8)
            ),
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
    } else if usd {
        let (rig, name) = match &a.head {
            Some(p) => (load_head(Some(p))?, p.display().to_string()),
            None => (load_head(None)?, BUNDLED_HEAD_NAME.to_string()),
        };
        let text = if a.animation_only {
            let naming = naming.unwrap_or_else(|| ShapeNaming::Rig(rig.shape_names.clone()));
            usd_animation(&rig, &track, a.fps, &naming)
        } else {
            usd_stage(&rig, &name, &track, a.fps).map_err(bad_input)?
        };
        if ext == "usdz" {
            let layer = output
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "take".into());
            let layer: String = layer
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            if text.len() > headmotion::export::usdz::MAX_USDZ_BYTES {
                return Err(Failure::BadInput(format!(
                    "{}: the stage is {} MB, beyond what a .usdz (32-bit zip) holds; write .usda",
                    output.display(),
                    text.len() >> 20
                )));
            }
            usdz(&[(&format!("{layer}.usda"), text.as_bytes())])
        } else {
            text.into_bytes()
        }
    } else if ext == "json" {
        let naming = naming.unwrap_or(ShapeNaming::Canonical);
        Take::new(&track, a.fps, &naming, true)
            .to_json()
            .into_bytes()
    } else if ext == "csv" {
        livelink_csv(&track, a.fps)
            .map_err(|e| Failure::BadInput(format!("{}: {e}", output.display())))?
    } else {
        bvh(&track, a.fps).into_bytes()
    };
    write_atomic(output, &bytes)?;
    Ok(())
}

/// `--shape-names`: `canonical`, `arkit` or a file of names.
fn shape_naming(value: Option<&str>) -> Result<Option<ShapeNaming>, Failure> {
    let Some(value) = value else {
        return Ok(None);
    };
    if value.eq_ignore_ascii_case("canonical") {
        return Ok(Some(ShapeNaming::Canonical));
    }
    if value.eq_ignore_ascii_case("arkit") {
        return Ok(Some(ShapeNaming::Arkit));
    }
    let text = std::fs::read_to_string(value).map_err(|e| {
        Failure::BadInput(format!(
            "{value}: cannot read the shape names (--shape-names takes canonical, arkit or a file of names, one per line): {e}"
        ))
    })?;
    let names: Vec<String> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(String::from)
        .collect();
    if names.is_empty() {
        return Err(Failure::BadInput(format!(
            "{value}: no shape names in it (one per line)"
        )));
    }
    Ok(Some(ShapeNaming::Rig(names)))
}
