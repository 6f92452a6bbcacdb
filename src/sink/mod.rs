//! Where rendered frames go, and the loop that renders them. Takes a
//! [`Renderer`], a [`Track`] and the frame numbers to draw; gives frames to
//! any number of [`FrameSink`]s (PNG files, a video encoder) in order, and
//! reports progress as events. The loop is the one place that handles
//! interruption: on SIGINT or SIGTERM it stops between frames, lets the
//! frames in flight be written whole, and says so, so a resumed render only
//! ever sees complete files.
//!
//! Every file is written through [`atomic`] (a temporary name, then a
//! rename).

pub mod atomic;
pub mod png;
pub mod video;

pub use atomic::{
    sync_folder, write_atomic, write_atomic_with, write_output, write_output_with, write_renamed,
    WriteError,
};
pub use png::{encode_png, frame_name, PngSink};
pub use video::{VideoError, VideoSink};

use crate::render::{Frame, RenderError, Renderer};
use crate::track::{FrameRate, Track};
use std::sync::atomic::{AtomicBool, Ordering};

/// A frame that could not be stored.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error(transparent)]
    Write(#[from] WriteError),
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    #[error(transparent)]
    Video(#[from] VideoError),
}

/// A destination for rendered frames, which arrive in rendering order.
pub trait FrameSink {
    /// Takes frame number `k`.
    fn push(&mut self, k: u64, frame: Frame) -> Result<(), SinkError>;
    /// Completes the output (waits for writers, closes the encoder).
    fn finish(self: Box<Self>) -> Result<(), SinkError>;
    /// Gives up: nothing unfinished may remain under a final name.
    fn abandon(self: Box<Self>);
}

/// A render loop failure.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    Sink(#[from] SinkError),
}

/// How a render loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoopOutcome {
    /// Frames handed to every sink.
    pub written: u64,
    /// Stopped early by SIGINT or SIGTERM (what was written is whole).
    pub interrupted: bool,
}

/// Renders `frames` of `track` at `fps` (frame k at t = k · den / num) into every
/// sink; `on_frame` is called after each frame with its number. When `stop`
/// is raised (the binary raises it on SIGINT or SIGTERM) the frames in
/// flight are completed and the sinks finished (PNG) or abandoned (a video
/// cut short is removed); on an error every sink is abandoned.
pub fn render_frames(
    renderer: &mut Renderer,
    track: &Track,
    fps: FrameRate,
    frames: &[u64],
    mut sinks: Vec<Box<dyn FrameSink>>,
    stop: &AtomicBool,
    on_frame: &mut dyn FnMut(u64),
) -> Result<LoopOutcome, LoopError> {
    let stopped = || stop.load(Ordering::SeqCst);
    let inputs = frames
        .iter()
        .take_while(|_| !stopped())
        .map(|&k| (k, track.sample(fps.time_of(k))));
    let mut written = 0u64;
    let result = renderer.render_sequence(inputs, |k, frame| -> Result<(), LoopError> {
        // Every sink but the last gets a copy.
        let last = sinks.len().saturating_sub(1);
        for (i, sink) in sinks.iter_mut().enumerate() {
            if i == last {
                sink.push(k, frame)?;
                break;
            }
            sink.push(k, frame.clone())?;
        }
        written += 1;
        on_frame(k);
        Ok(())
    });
    let interrupted = stopped() && written < frames.len() as u64;
    match result {
        Err(e) => {
            for s in sinks {
                s.abandon();
            }
            Err(e)
        }
        Ok(()) if interrupted => {
            // PNGs already queued are written whole; a cut video is removed.
            for s in sinks {
                s.abandon();
            }
            Ok(LoopOutcome {
                written,
                interrupted,
            })
        }
        Ok(()) => {
            let mut first_error = None;
            for s in sinks {
                if first_error.is_some() {
                    s.abandon();
                } else if let Err(e) = s.finish() {
                    first_error = Some(e);
                }
            }
            match first_error {
                Some(e) => Err(e.into()),
                None => Ok(LoopOutcome {
                    written,
                    interrupted,
                }),
            }
        }
    }
}
