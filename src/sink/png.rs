//! The PNG frame sink: files named `frame_000000.png` (frame k at
//! t = k / fps), encoded and written on worker threads while the renderer
//! draws the next frames.
//!
//! PNGs use fast DEFLATE with the Up filter: measured here at about 0.7 ms
//! per 512×512 frame against 36 ms at the default level, for files about a
//! third larger. Each file is written under a temporary name and renamed,
//! so a file with the final name is always complete.

use super::atomic::write_atomic;
use super::{FrameSink, SinkError};
use crate::render::Frame;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};
use std::path::Path;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// File name of frame `k`.
pub fn frame_name(k: u64) -> String {
    format!("frame_{k:06}.png")
}

/// Encodes a frame as RGBA PNG (fast compression, Up filter).
pub fn encode_png(frame: &Frame) -> Result<Vec<u8>, SinkError> {
    let mut out = Vec::with_capacity(frame.rgba.len() / 2);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Up)
        .write_image(
            &frame.rgba,
            frame.width,
            frame.height,
            ExtendedColorType::Rgba8,
        )
        .map_err(|e| SinkError::Encode(e.to_string()))?;
    Ok(out)
}

/// Frame `k` is already in `dir` under its final name (complete, since
/// frames are written under a temporary name and renamed).
pub fn frame_exists(dir: &Path, k: u64) -> bool {
    dir.join(frame_name(k)).is_file()
}

/// Removes `frame_*.png.partial` left by a render that was killed outright.
pub fn remove_stale_partials(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("frame_") && name.ends_with(".png.partial") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// Time spent by the workers (summed over threads).
#[derive(Clone, Copy, Debug, Default)]
pub struct SinkTimes {
    pub encode: Duration,
    pub write: Duration,
    pub bytes: u64,
    pub frames: u64,
}

struct Shared {
    times: SinkTimes,
    error: Option<SinkError>,
}

/// Writes frames as PNG files into a folder on worker threads.
pub struct PngSink {
    sender: Option<mpsc::SyncSender<(u64, Frame)>>,
    workers: Vec<JoinHandle<()>>,
    shared: Arc<Mutex<Shared>>,
}

impl PngSink {
    /// `workers` threads; the queue holds a few frames so memory stays flat.
    pub fn new(dir: &Path, workers: usize) -> PngSink {
        let workers = workers.max(1);
        let (sender, receiver) = mpsc::sync_channel::<(u64, Frame)>(workers * 2);
        let receiver = Arc::new(Mutex::new(receiver));
        let shared = Arc::new(Mutex::new(Shared {
            times: SinkTimes::default(),
            error: None,
        }));
        let handles = (0..workers)
            .map(|_| {
                let receiver = Arc::clone(&receiver);
                let shared = Arc::clone(&shared);
                let dir = dir.to_path_buf();
                std::thread::spawn(move || loop {
                    let job = match receiver.lock() {
                        Ok(r) => r.recv(),
                        Err(_) => return,
                    };
                    let Ok((k, frame)) = job else { return };
                    let t0 = Instant::now();
                    let result = encode_png(&frame).and_then(|png| {
                        let t1 = Instant::now();
                        write_atomic(&dir.join(frame_name(k)), &png)
                            .map_err(SinkError::from)
                            .map(|_| (t1 - t0, t1.elapsed(), png.len()))
                    });
                    let Ok(mut s) = shared.lock() else { return };
                    match result {
                        Ok((enc, write, bytes)) => {
                            s.times.encode += enc;
                            s.times.write += write;
                            s.times.bytes += bytes as u64;
                            s.times.frames += 1;
                        }
                        Err(e) => {
                            if s.error.is_none() {
                                s.error = Some(e);
                            }
                        }
                    }
                })
            })
            .collect();
        PngSink {
            sender: Some(sender),
            workers: handles,
            shared,
        }
    }

    fn take_error(&self) -> Option<SinkError> {
        self.shared.lock().ok().and_then(|mut s| s.error.take())
    }

    /// Queues frame `k`; returns the first error any worker met so far.
    pub fn push(&self, k: u64, frame: Frame) -> Result<(), SinkError> {
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        if let Some(s) = &self.sender {
            // A send fails only when every worker has gone, after an error.
            if s.send((k, frame)).is_err() {
                return Err(self
                    .take_error()
                    .unwrap_or_else(|| SinkError::Encode("PNG workers stopped".into())));
            }
        }
        Ok(())
    }

    /// Waits for every queued frame to be written.
    pub fn finish(mut self) -> Result<SinkTimes, SinkError> {
        self.close()
    }

    fn close(&mut self) -> Result<SinkTimes, SinkError> {
        self.sender = None;
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        Ok(self.shared.lock().map(|s| s.times).unwrap_or_default())
    }
}

impl FrameSink for PngSink {
    fn push(&mut self, k: u64, frame: Frame) -> Result<(), SinkError> {
        PngSink::push(self, k, frame)
    }

    /// Every frame queued so far is written whole.
    fn finish(mut self: Box<Self>) -> Result<(), SinkError> {
        self.close().map(|_| ())
    }

    /// Frames already queued are still written whole (never half a file
    /// under a final name); errors are dropped.
    fn abandon(mut self: Box<Self>) {
        let _ = self.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip() {
        let frame = Frame {
            width: 3,
            height: 2,
            rgba: (0..24).map(|i| (i * 10) as u8).collect(),
        };
        let png = encode_png(&frame).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgba8();
        assert_eq!(img.as_raw(), &frame.rgba);
    }

    #[test]
    fn names_have_six_digits() {
        assert_eq!(frame_name(0), "frame_000000.png");
        assert_eq!(frame_name(1234567), "frame_1234567.png");
    }
}
