//! `headmotion encode`: a folder of rendered frames (frame_000000.png, …,
//! as chunked renders leave them) and the speech, encoded into a video
//! through the same ffmpeg sink as `render --video`: the same codecs, the
//! same BT.709 colour tags, the exact frame rate (23.976 is 24000/1001), the
//! same size rule and a file that appears only when whole. The farm
//! template's Encode step runs it.

use super::args;
use super::exit::{bad, Failure};
use super::report;
use clap::Args;
use headmotion::render::Frame;
use headmotion::sink::video::{prepare_output, VideoSettings};
use headmotion::sink::{frame_name, VideoSink};
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct EncodeArgs {
    /// The folder of frame_NNNNNN.png, numbered from 0 without gaps.
    pub frames: PathBuf,
    /// The video to write (.mp4, .mov, .mkv, .webm).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The speech to mux in from t = 0.
    #[arg(long)]
    pub audio: Option<PathBuf>,
    /// Frames per second the frames were rendered at.
    #[arg(long, default_value = "120", value_parser = args::fps)]
    pub fps: headmotion::track::FrameRate,
    /// Keep the frames' alpha where the container can (.mov, .webm).
    #[arg(long)]
    pub alpha: bool,
    /// No summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The number of frames in `dir`: frame_000000.png onwards, every one
/// present (a gap is an error naming the first missing frame).
fn count_frames(dir: &Path) -> Result<u64, Failure> {
    let listing = std::fs::read_dir(dir)
        .map_err(|e| bad(format!("{}: cannot list the frames: {e}", dir.display())))?;
    let mut numbers: Vec<u64> = listing
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_prefix("frame_")?
                .strip_suffix(".png")?
                .parse::<u64>()
                .ok()
        })
        .collect();
    numbers.sort_unstable();
    if numbers.is_empty() {
        return Err(bad(format!(
            "{}: no frame_NNNNNN.png to encode",
            dir.display()
        )));
    }
    if let Some(k) = (0..).zip(&numbers).find(|(k, n)| k != *n).map(|(k, _)| k) {
        return Err(bad(format!(
            "{}: {} is missing ({} frames present, up to {}); render the missing frames (render --resume) first",
            dir.display(),
            frame_name(k),
            numbers.len(),
            frame_name(*numbers.last().unwrap_or(&0))
        )));
    }
    Ok(numbers.len() as u64)
}

fn read_frame(path: &Path) -> Result<Frame, Failure> {
    let img = image::open(path)
        .map_err(|e| bad(format!("{}: cannot read the frame: {e}", path.display())))?
        .to_rgba8();
    Ok(Frame {
        width: img.width(),
        height: img.height(),
        rgba: img.into_raw(),
    })
}

pub fn run(a: EncodeArgs) -> Result<(), Failure> {
    report::set_quiet(a.quiet);
    prepare_output(&a.output)?;
    if let Some(audio) = &a.audio {
        if !audio.is_file() {
            return Err(bad(format!("{}: no such audio file", audio.display())));
        }
    }
    let count = count_frames(&a.frames)?;
    let first = read_frame(&a.frames.join(frame_name(0)))?;
    let (width, height) = (first.width, first.height);
    super::render::note_padding(&a.output, width, height, a.alpha);
    let mut sink = VideoSink::ffmpeg(
        &a.output,
        &VideoSettings {
            width,
            height,
            fps: a.fps,
            audio: a.audio.as_deref(),
            alpha: a.alpha,
        },
    )?;
    let mut frame = Some(first);
    // A signal stops the encode between frames; the cut video is removed.
    let stop = super::interrupt::cooperate();
    let mut feed = || -> Result<(), Failure> {
        for k in 0..count {
            let f = match frame.take() {
                Some(f) => f,
                None => read_frame(&a.frames.join(frame_name(k)))?,
            };
            if (f.width, f.height) != (width, height) {
                return Err(bad(format!(
                    "{}: {}x{}, but the first frame is {width}x{height}",
                    a.frames.join(frame_name(k)).display(),
                    f.width,
                    f.height
                )));
            }
            if stop.load(std::sync::atomic::Ordering::SeqCst) {
                return Err(Failure::Interrupted(format!(
                    "interrupted: {} not written",
                    a.output.display()
                )));
            }
            sink.push(&f)?;
        }
        Ok(())
    };
    if let Err(e) = feed() {
        // Nothing half-written stays behind.
        sink.abandon();
        return Err(e);
    }
    sink.finish()?;
    if !a.quiet {
        eprintln!(
            "headmotion: encoded {count} frames at {} fps to {}",
            a.fps,
            a.output.display()
        );
    }
    Ok(())
}
