//! `headmotion features`: the prosodic features of speech at 120 frames/s
//! as CSV (F0, energy, voicing, filled F0, derivatives).

use super::args;
use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::pitch::PitchParams;
use headmotion::sink::write_output;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct FeaturesArgs {
    /// Speech: WAV, FLAC, MP3, Ogg Vorbis, M4A, AIFF or CAF.
    pub audio: PathBuf,
    /// Output CSV (`-` for standard output).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Pitch tracker overrides, NAME=VALUE,... (see `pitch-eval --help`).
    #[arg(long, default_value = "", value_parser = args::pitch_params)]
    pub pitch: PitchParams,
}

pub fn run(a: FeaturesArgs) -> Result<(), Failure> {
    // Streamed, like synth and render: long audio is never held whole.
    let prosody = headmotion::prosody::analyse_wav_file(&a.audio, &a.pitch).map_err(bad_input)?;
    let mut buf = Vec::new();
    prosody
        .write_csv(&mut buf)
        .map_err(|e| bad(format!("{}: {e}", a.output.display())))?;
    Ok(write_output(&a.output, &buf)?)
}
