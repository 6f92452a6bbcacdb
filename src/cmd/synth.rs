//! `headmotion synth`: the performance of a speech recording as a track:
//! CSV (pose, 46 weights, gaze) or JSON, at any frame rate.

use super::args::{self, PerformArgs};
use super::batch;
use super::common::{create_parent, Performer};
use super::exit::{bad_input, Failure};
use clap::Args;
use headmotion::formats::track_csv::TrackCsvWriter;
use headmotion::sink::{write_output, write_output_with};
use headmotion::track::Track;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct SynthArgs {
    /// Speech: WAV, FLAC, MP3, Ogg Vorbis, M4A, AIFF or CAF. Several files
    /// make a batch; `-o` then names `{stem}`.
    #[arg(required_unless_present = "list")]
    pub audio: Vec<PathBuf>,
    /// A file listing more inputs, one path per line (blank lines and `#`
    /// comments skipped; relative paths from the list's folder).
    #[arg(long)]
    pub list: Option<PathBuf>,
    /// Track to write: `.csv` (pose, 46 weights, gaze) or `.json`; `-` for
    /// CSV on standard output; `{stem}` is replaced by each input's name.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Frames per second of the track.
    #[arg(long, default_value = "120", allow_hyphen_values = true, value_parser = args::fps)]
    pub fps: headmotion::track::FrameRate,
    /// Only the head pose columns.
    #[arg(long)]
    pub head_only: bool,
    #[command(flatten)]
    pub perform: PerformArgs,
}

pub fn run(a: SynthArgs) -> Result<(), Failure> {
    let inputs = batch::inputs(&a.audio, a.list.as_deref())?;
    let performer = Performer::new(&a.perform)?;
    performer.canonical_weights_only("synth")?;
    if inputs.len() == 1 {
        return synth(&a, &inputs[0], &a.output, &performer);
    }
    batch::check_outputs(&inputs, &a.output, "-o")?;
    batch::run_all(&inputs, false, |input| {
        synth(
            &a,
            input,
            &batch::expand(&a.output, &batch::stem(input)),
            &performer,
        )
    })
}

fn synth(a: &SynthArgs, audio: &Path, output: &Path, performer: &Performer) -> Result<(), Failure> {
    let full = performer.perform(Some(audio))?;
    create_parent(output)?;
    let with_face = !a.head_only && !full.weights.is_empty();
    let json = output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if json {
        let mut track = Track::default();
        for (t, f) in full.frames(a.fps) {
            track.times.push(t);
            track.poses.push(f.pose);
            if with_face {
                track.weights.push(f.weights);
                track.gaze.push(f.gaze);
            }
        }
        let text = track.to_json().map_err(bad_input)?;
        return Ok(write_output(output, text.as_bytes())?);
    }
    // CSV rows are written as they are sampled, so an hour of audio never
    // holds its text in memory.
    Ok(write_output_with(output, |w| {
        let mut csv = TrackCsvWriter::new(w, with_face, with_face)?;
        for (t, f) in full.frames(a.fps) {
            let (weights, gaze) = if with_face {
                (Some(&f.weights), Some(f.gaze))
            } else {
                (None, None)
            };
            csv.row(t, &f.pose, weights, gaze)?;
        }
        csv.finish().map(|_| ())
    })?)
}
