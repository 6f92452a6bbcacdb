//! `headmotion pitch-eval`: the pitch tracker scored on a folder of
//! X.wav + X.f0.csv references (e.g. the Keele database): GPE, VDE, FFE per
//! file, for the tuning and held-out speakers, and the speed.

use super::args;
use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::pitch::{read_reference, score, track_pitch, PitchParams, PitchScores};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct PitchEvalArgs {
    /// Folder of X.wav with X.f0.csv (time_s,f0_hz; 0 unvoiced, -1 uncertain).
    pub folder: PathBuf,
    /// File-name prefixes held out from tuning, reported separately
    /// (e.g. f4,f5,m4,m5).
    #[arg(long, value_delimiter = ',', default_value = "f4,f5,m4,m5")]
    pub holdout: Vec<String>,
    /// Tracker overrides, NAME=VALUE,...: min_f0_hz, max_f0_hz,
    /// correlation_window_ms, candidate_threshold, max_candidates,
    /// lag_weight, frequency_weight, octave_jump_cost, voicing_switch_cost,
    /// voicing_switch_energy, voicing_bias, silence_db.
    #[arg(long, default_value = "", value_parser = args::pitch_params)]
    pub pitch: PitchParams,
}

/// The reference rows of `path`.
fn read_f0_reference(path: &Path) -> Result<Vec<(f64, f64)>, Failure> {
    let file = std::fs::File::open(path)
        .map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
    read_reference(std::io::BufReader::new(file), &path.display().to_string()).map_err(bad_input)
}

/// One table row: label, frames, GPE, VDE (missed + false), FFE.
fn row(label: &str, s: &PitchScores) {
    println!(
        "| {label} | {} | {:.2} | {:.2} ({:.2} + {:.2}) | {:.2} |",
        s.frames,
        s.gpe(),
        s.vde(),
        s.missed_pct(),
        s.vde() - s.missed_pct(),
        s.ffe()
    );
}

pub fn run(a: PitchEvalArgs) -> Result<(), Failure> {
    let params = &a.pitch;
    let mut wavs: Vec<PathBuf> = std::fs::read_dir(&a.folder)
        .map_err(|e| bad(format!("{}: cannot list: {e}", a.folder.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("wav")))
        .collect();
    wavs.sort();
    if wavs.is_empty() {
        return Err(bad(format!("{}: no .wav files", a.folder.display())));
    }
    let (mut tuning, mut held, mut all) = (
        PitchScores::default(),
        PitchScores::default(),
        PitchScores::default(),
    );
    let (mut seconds, mut busy) = (0.0, 0.0);
    println!("| file | frames | GPE % | VDE % (missed + false) | FFE % |");
    println!("|---|---|---|---|---|");
    for wav in &wavs {
        let stem = wav
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let reference = read_f0_reference(&wav.with_file_name(format!("{stem}.f0.csv")))?;
        let audio = headmotion::audio::read_audio_file(wav).map_err(bad_input)?;
        let start = Instant::now();
        let track = track_pitch(&audio, params);
        busy += start.elapsed().as_secs_f64();
        seconds += audio.duration();
        let s = score(&track.f0_hz, params.frame_rate, &reference);
        let is_held = a
            .holdout
            .iter()
            .any(|h| !h.is_empty() && stem.starts_with(h));
        if is_held {
            held.add(&s);
        } else {
            tuning.add(&s);
        }
        all.add(&s);
        row(
            &format!("{stem}{}", if is_held { " (held out)" } else { "" }),
            &s,
        );
    }
    for (name, s) in [("tuning", tuning), ("held out", held), ("all", all)] {
        if s.frames > 0 {
            row(&format!("**{name}**"), &s);
        }
    }
    println!(
        "speed: {seconds:.1} s of audio tracked in {busy:.3} s on one thread ({:.0}x real time)",
        seconds / busy.max(1e-9)
    );
    Ok(())
}
