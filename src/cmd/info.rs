//! `headmotion info`: what a rig holds (parts, triangles, shapes) and which
//! of the 46 canonical shapes it lacks; with `--model`, what a head-motion
//! model holds (structure, synthesis defaults, training takes, styles,
//! the terms of its data); given an AUDIO file, how long the clip is and how
//! many frames `render` makes of it at `--fps` (for farm submitters that
//! split a clip into frame ranges).

use super::common::{load_head, load_model};
use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::face::Attach;
use headmotion::track::FrameRate;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// A speech recording: print its duration and the clip's frame count.
    pub audio: Option<PathBuf>,
    /// Frames per second the frame count is for (with AUDIO).
    #[arg(long, default_value = "120", value_parser = super::args::fps)]
    pub fps: headmotion::track::FrameRate,
    /// With AUDIO: one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Rig to describe (default: the bundled head).
    #[arg(long)]
    pub head: Option<PathBuf>,
    /// Describe a head-motion model instead (no FILE: the bundled model).
    #[arg(long, num_args = 0..=1, value_name = "FILE")]
    pub model: Option<Option<PathBuf>>,
}

fn describe_model(path: Option<&std::path::Path>) -> Result<(), Failure> {
    let model = load_model(path)?;
    let d = &model.synthesis;
    println!(
        "model: {}",
        path.map_or("the bundled model (assets/model.json)".to_string(), |p| p
            .display()
            .to_string())
    );
    println!("structure: {}", model.config.label());
    if path.is_none() {
        println!("{BUNDLED_TERMS}");
    }
    println!(
        "synthesis: method {}; for the paper's method key poses {}/s, noise ±{}°; grammar weight {}, insertion penalty {}",
        d.method.name(),
        d.keyframe_rate,
        d.noise_deg,
        d.grammar_weight,
        d.insertion_penalty
    );
    let t = &model.training;
    println!(
        "trained on: {} takes, {} utterances, {} frames ({:.1} s)",
        t.takes.len(),
        t.utterances,
        t.frames,
        t.frames as f64 / headmotion::prosody::FRAME_RATE
    );
    let take_name = |i: usize| {
        t.takes
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("take {i}"))
    };
    match &model.library {
        None => println!("motion library: none (only --method paper)"),
        Some(lib) => {
            let frames: usize = lib
                .units
                .iter()
                .map(|u| u.frames.len().saturating_sub(1))
                .sum();
            let s = lib.spread(None);
            println!(
                "motion library: {} utterances, {:.1} s at {} frames/s; spread pitch {:.1}°, yaw {:.1}°, roll {:.1}°",
                lib.units.len(),
                frames as f64 / lib.rate,
                lib.rate,
                s[0],
                s[1],
                s[2]
            );
            match (lib.median_spread(), lib.target_spread(None)) {
                (Some(m), Some(t)) => println!(
                    "poses clustered on each take's range: codebook in the median take's spread, pitch {:.2}°, yaw {:.2}°, roll {:.2}°; target spread (mean over takes) pitch {:.2}°, yaw {:.2}°, roll {:.2}°",
                    m[0], m[1], m[2], t[0], t[1], t[2]
                ),
                _ => println!("poses clustered as recorded; target as decoded (no take spreads)"),
            }
            if lib.styles.is_empty() {
                println!("styles: none");
            }
            for (i, style) in lib.styles.iter().enumerate() {
                let s = lib.spread(Some(i));
                let target = lib.target_spread(Some(i)).map_or(String::new(), |g| {
                    format!("; target spread {:.2}° / {:.2}° / {:.2}°", g[0], g[1], g[2])
                });
                let names: Vec<String> = style.takes.iter().map(|&k| take_name(k)).collect();
                println!(
                    "style {}: spread pitch {:.1}°, yaw {:.1}°, roll {:.1}°{target}; takes {}",
                    style.name,
                    s[0],
                    s[1],
                    s[2],
                    names.join(", ")
                );
            }
            for c in &lib.calibration {
                println!(
                    "capture {}: {:.1} s, spread pitch {:.1}°, yaw {:.1}°, roll {:.1}° as recorded; gains {:.2} / {:.2} / {:.2}; low-pass {}; above 3 Hz {:.3}° -> {:.3}°",
                    c.capture.name(),
                    c.seconds,
                    c.spread_deg[0],
                    c.spread_deg[1],
                    c.spread_deg[2],
                    c.gains[0],
                    c.gains[1],
                    c.gains[2],
                    c.low_pass_hz.map_or("none".to_string(), |f| format!("{f} Hz")),
                    c.high_pass_rms_deg,
                    c.high_pass_rms_filtered_deg
                );
            }
        }
    }
    match &model.nods {
        None => println!("nods: none"),
        Some(n) => {
            for (c, m) in &n.measured {
                println!(
                    "nods found in {} capture: {} in {:.1} s ({:.1}/min), median {:.1}°, {:.2} s",
                    c.name(),
                    m.count,
                    m.seconds,
                    m.rate_per_minute,
                    m.amplitude_deg,
                    m.duration_s
                );
            }
            let p = n.params;
            println!(
                "nods added: {:.1}/min, {:.1}°, {:.2} s ({})",
                p.rate_per_minute, p.amplitude_deg, p.duration_s, n.source
            );
            let styles = model.library.as_ref().map_or(&[][..], |l| &l.styles[..]);
            for (style, p) in styles.iter().zip(&n.styles) {
                println!(
                    "nods added, style {}: {:.1}/min, {:.1}°",
                    style.name, p.rate_per_minute, p.amplitude_deg
                );
            }
        }
    }
    Ok(())
}

fn mm(v: glam::Vec3) -> String {
    format!("({:.1}, {:.1}, {:.1}) mm", v.x * 1e3, v.y * 1e3, v.z * 1e3)
}

/// The data terms of the bundled model (its motion library holds the
/// recordings' head rotations themselves).
const BUNDLED_TERMS: &str = "data terms: non-commercial use only; trained on BEAT2 motion capture (CC BY-NC 4.0, PantoMatrix), StyleTalk sample clips (footage of third parties) and a NeuroSync Live Link Face take (MIT under USD 1M revenue); train your own model (headmotion train) for other uses";

/// The clip `render` makes of `audio`: its duration and frame count at
/// `fps`, from the same analysis `render` runs.
fn describe_audio(audio: &Path, fps: FrameRate, json: bool) -> Result<(), Failure> {
    let pitch = headmotion::pitch::PitchParams::default();
    super::common::warn_approximate_length(audio);
    let prosody = headmotion::prosody::analyse_wav_file(audio, &pitch).map_err(bad_input)?;
    let seconds = (prosody.len().max(1) - 1) as f64 / prosody.frame_rate;
    let frames = headmotion::track::frame_count(seconds, fps);
    if json {
        println!(
            "{}",
            serde_json::json!({
                "audio": audio.display().to_string(),
                "duration": seconds,
                "fps": fps.to_string(),
                "frames": frames,
                "last_frame": frames - 1,
            })
        );
    } else {
        println!("audio: {}", audio.display());
        println!("duration: {seconds:.6} s (the last feature frame)");
        println!(
            "frames at {fps} fps: {frames} (0..{}; the farm template's Frames=0-{})",
            frames - 1,
            frames - 1
        );
    }
    Ok(())
}

pub fn run(a: InfoArgs) -> Result<(), Failure> {
    if let Some(audio) = &a.audio {
        if a.model.is_some() || a.head.is_some() {
            return Err(bad(
                "info describes one thing: an AUDIO file, a --head or a --model",
            ));
        }
        return describe_audio(audio, a.fps, a.json);
    }
    if a.json {
        return Err(bad("--json is for info AUDIO"));
    }
    if let Some(model) = &a.model {
        return describe_model(model.as_deref());
    }
    let rig = load_head(a.head.as_deref())?;
    let (lo, hi) = rig.bounds();
    println!(
        "rig: {}",
        a.head
            .as_deref()
            .map_or("the bundled head (assets/head.glb)".to_string(), |p| p
                .display()
                .to_string())
    );
    println!("parts: {}", rig.parts.len());
    for p in &rig.parts {
        let carried = p.head_weights.iter().filter(|w| **w > 0.0).count();
        let moves = match p.attach {
            Attach::Static if carried > 0 => format!(
                "skinned: {carried} of its {} vertices turn with the head joint, as far as their weights say",
                p.positions.len()
            ),
            Attach::Static => "stays still".to_string(),
            Attach::Head => "turns with the head".to_string(),
            Attach::Eye { centre } => format!("an eye, turns with the gaze about {}", mm(centre)),
        };
        println!(
            "  {}: {} vertices, {} triangles, {} morph targets; {moves}",
            if p.name.is_empty() {
                "(unnamed)"
            } else {
                &p.name
            },
            p.positions.len(),
            p.indices.len() / 3,
            p.targets.len()
        );
    }
    println!("triangles: {}", rig.triangle_count());
    println!(
        "size: {:.0} x {:.0} x {:.0} mm (from {} to {})",
        (hi.x - lo.x) * 1e3,
        (hi.y - lo.y) * 1e3,
        (hi.z - lo.z) * 1e3,
        mm(lo),
        mm(hi)
    );
    println!("neck pivot: {}", mm(rig.pivot));
    println!(
        "camera: at {}, vertical field of view {:.1} degrees",
        mm(rig.camera.position),
        rig.camera.yfov.to_degrees()
    );
    let map = headmotion::face::ShapeMap::new(&rig.shape_names);
    println!(
        "shapes ({}), each with the canonical shapes it shows:",
        rig.shape_names.len()
    );
    let has_eyes = rig
        .parts
        .iter()
        .any(|p| matches!(p.attach, Attach::Eye { .. }));
    let mut unmapped = Vec::new();
    for (i, (name, sources)) in rig.shape_names.iter().zip(&map.sources).enumerate() {
        if let Some((_, dir, left)) = map.gaze.iter().find(|g| g.0 == i) {
            let eye = if *left { "left" } else { "right" };
            if has_eyes {
                println!("  {name} -> none (eye direction; the rig's eyeballs turn instead)");
            } else {
                let way = match dir {
                    headmotion::face::names::GazeShape::In => "in, toward the nose",
                    headmotion::face::names::GazeShape::Out => "out, away from the nose",
                    headmotion::face::names::GazeShape::Up => "up",
                    headmotion::face::names::GazeShape::Down => "down",
                };
                println!("  {name} -> the gaze (the {eye} eye looks {way})");
            }
            continue;
        }
        if sources.is_empty() {
            unmapped.push(name.as_str());
            continue;
        }
        let canonical: Vec<&str> = sources.iter().map(|s| s.name()).collect();
        if canonical.len() == 1 && canonical[0] == name {
            println!("  {name}");
        } else {
            println!("  {name} -> {}", canonical.join(", "));
        }
    }
    if unmapped.is_empty() {
        println!("every shape of the rig maps to the canonical set");
    } else {
        println!(
            "shapes that match no canonical name ({}), never driven: {}",
            unmapped.len(),
            unmapped.join(", ")
        );
    }
    let missing: Vec<&str> = map.missing.iter().map(|s| s.name()).collect();
    if missing.is_empty() {
        println!("all 46 canonical shapes are present");
    } else {
        println!(
            "canonical shapes the rig lacks ({} of 46), ignored when rendering: {}",
            missing.len(),
            missing.join(", ")
        );
    }
    Ok(())
}
