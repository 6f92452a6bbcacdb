//! Where rendered frames go, and the loop that renders them. Takes one
//! [`Renderer`] or more, a [`Track`] and the frame numbers to draw; gives frames to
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

/// Why a helper renderer stopped early: its own error, or the loop took
/// no more frames.
enum HelperStop {
    Render(RenderError),
    Closed,
}

impl From<RenderError> for HelperStop {
    fn from(e: RenderError) -> Self {
        HelperStop::Render(e)
    }
}

/// Renders `frames` of `track` at `fps` (frame k at t = k · den / num) into every
/// sink, in order; `on_frame` is called after each frame with its number.
/// Two or more renderers draw alternate frames, each on a thread of its own
/// (the first on this one): lavapipe bins a frame's triangles on one
/// thread, so another device's rasterising fills the cores meanwhile. When
/// `stop` is raised (the binary raises it on SIGINT or SIGTERM) the frames
/// in flight are completed and the sinks finished (PNG) or abandoned (a
/// video cut short is removed); on an error every sink is abandoned.
pub fn render_frames(
    renderers: &mut [Renderer],
    track: &Track,
    fps: FrameRate,
    frames: &[u64],
    mut sinks: Vec<Box<dyn FrameSink>>,
    stop: &AtomicBool,
    on_frame: &mut dyn FnMut(u64),
) -> Result<LoopOutcome, LoopError> {
    let stopped = || stop.load(Ordering::SeqCst);
    let mut written = 0u64;
    let mut deliver = |k: u64, frame: Frame| -> Result<(), LoopError> {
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
    };
    let inputs = |skip: usize, step: usize| {
        frames
            .iter()
            .skip(skip)
            .step_by(step)
            .take_while(|_| !stopped())
            .map(|&k| (k, track.sample(fps.time_of(k))))
    };
    let result = match renderers {
        [] => Ok(()),
        [renderer] => renderer.render_sequence(inputs(0, 1), &mut deliver),
        [first, helpers @ ..] => {
            let n = helpers.len() + 1;
            std::thread::scope(|scope| {
                // Helper j draws the frames at positions j + 1, j + 1 + n, ….
                let receivers: Vec<_> = helpers
                    .iter_mut()
                    .enumerate()
                    .map(|(j, helper)| {
                        let (send, receive) = std::sync::mpsc::sync_channel(2);
                        let inputs = inputs(j + 1, n);
                        scope.spawn(move || {
                            let sent = helper.render_sequence(inputs, |k, frame| {
                                send.send(Ok((k, frame))).map_err(|_| HelperStop::Closed)
                            });
                            if let Err(HelperStop::Render(e)) = sent {
                                let _ = send.send(Err(e));
                            }
                        });
                        receive
                    })
                    .collect();
                // The first draws positions 0, n, 2n, … and hands on each of
                // its frames, then the helpers' that follow it. A helper
                // with no frame left ends the sequence (the clip's end, or a
                // stop), so the sinks never see a frame out of order.
                let mut ended = false;
                let result = first.render_sequence(inputs(0, n), |k, frame| {
                    if ended {
                        return Ok(());
                    }
                    deliver(k, frame)?;
                    for receive in &receivers {
                        match receive.recv() {
                            Ok(Ok((k, frame))) => deliver(k, frame)?,
                            Ok(Err(e)) => return Err(LoopError::Render(e)),
                            Err(_) => {
                                ended = true;
                                break;
                            }
                        }
                    }
                    Ok(())
                });
                // Helpers still drawing stop at their next frame.
                drop(receivers);
                result
            })
        }
    };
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
