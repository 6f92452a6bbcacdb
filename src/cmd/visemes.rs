//! `headmotion visemes`: the mouth cues of a speech recording in the
//! layout of Rhubarb Lip Sync (shapes A–H and X with start times, TSV or
//! JSON), so the Blender, Godot, Spine and After Effects tools that read
//! Rhubarb's files can read ours; `--phones` adds the phones.

use super::common::{create_parent, recognise};
use super::exit::{bad_input, Failure};
use clap::{Args, ValueEnum};
use headmotion::face::mouth::cues::{loudness_cues, mouth_cues};
use headmotion::phones::PhoneSegment;
use headmotion::sink::write_output;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Output layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CueFormat {
    /// One `START<TAB>SHAPE` line per cue (Rhubarb's tsv).
    Tsv,
    /// `{"metadata": …, "mouthCues": [{"start", "end", "value"}]}` (Rhubarb's json).
    Json,
}

#[derive(Args, Debug)]
pub struct VisemesArgs {
    /// Speech: WAV, FLAC, MP3, Ogg Vorbis, M4A, AIFF or CAF.
    pub audio: PathBuf,
    /// Transcript of the speech (plain UTF-8 text): its words are aligned
    /// to the audio instead of recognising phones freely.
    #[arg(long)]
    pub text: Option<PathBuf>,
    /// Output layout (default: from the extension of `-o`, else tsv).
    #[arg(short = 'f', long, value_enum)]
    pub format: Option<CueFormat>,
    /// Output file, `-` for standard output.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Add the phones: a `phones` list in JSON; in TSV a third column with
    /// the phones of each cue.
    #[arg(long)]
    pub phones: bool,
}

pub fn run(a: VisemesArgs) -> Result<(), Failure> {
    let format = a.format.unwrap_or_else(|| {
        if a.output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            CueFormat::Json
        } else {
            CueFormat::Tsv
        }
    });
    let pitch = headmotion::pitch::PitchParams::default();
    let prosody = headmotion::prosody::analyse_speech_file(&a.audio, &pitch).map_err(bad_input)?;
    let duration = prosody.len().saturating_sub(1) as f64 / prosody.frame_rate;
    let (phones, cues) = match recognise(&prosody, &a.audio, a.text.as_deref())? {
        Some(recognition) => {
            let cues = mouth_cues(&recognition.segments);
            (recognition.segments, cues)
        }
        None => (Vec::new(), loudness_cues(&prosody)),
    };
    let text = match format {
        CueFormat::Tsv => tsv(&cues, &phones, duration, a.phones),
        CueFormat::Json => json(&cues, &phones, duration, a.phones, &a.audio),
    };
    create_parent(&a.output)?;
    Ok(write_output(&a.output, text.as_bytes())?)
}

/// The phones overlapping [start, end).
fn phones_in(phones: &[PhoneSegment], start: f64, end: f64) -> Vec<&str> {
    phones
        .iter()
        .filter(|p| p.start < end - 1e-9 && p.end > start + 1e-9)
        .map(|p| p.phone.name())
        .collect()
}

fn tsv(cues: &[(f64, f64, char)], phones: &[PhoneSegment], duration: f64, with: bool) -> String {
    let mut out = String::new();
    for (start, end, shape) in cues {
        let _ = write!(out, "{start:.2}\t{shape}");
        if with {
            let _ = write!(out, "\t{}", phones_in(phones, *start, *end).join(" "));
        }
        out.push('\n');
    }
    // Rhubarb ends with the rest shape at the end of the sound.
    if cues.last().is_none_or(|c| c.2 != 'X') {
        let end = cues.last().map_or(duration, |c| c.1);
        let _ = writeln!(out, "{end:.2}\tX");
    }
    out
}

fn json(
    cues: &[(f64, f64, char)],
    phones: &[PhoneSegment],
    duration: f64,
    with: bool,
    audio: &std::path::Path,
) -> String {
    let round = |v: f64| (v * 100.0).round() / 100.0;
    let cue_list: Vec<serde_json::Value> = cues
        .iter()
        .map(|(s, e, v)| serde_json::json!({"start": round(*s), "end": round(*e), "value": v.to_string()}))
        .collect();
    let mut doc = serde_json::json!({
        "metadata": {"soundFile": audio.display().to_string(), "duration": round(duration)},
        "mouthCues": cue_list,
    });
    if with {
        doc["phones"] = phones
            .iter()
            .map(|p| serde_json::json!({"start": round(p.start), "end": round(p.end), "value": p.phone.name()}))
            .collect();
    }
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}
