//! The PNG frame sink: files named `frame_000000.png` (frame k at
//! t = k / fps), encoded and written on worker threads while the renderer
//! draws the next frames.
//!
//! PNGs use fast DEFLATE with the Up filter: measured here at about 0.7 ms
//! per 512×512 frame against 36 ms at the default level, for files about a
//! third larger. Each file is written under a temporary name and renamed,
//! so a file with the final name is complete whenever the program stops;
//! the folder is flushed to disk once, when the sequence is finished (see
//! [`write_renamed`]).

use super::atomic::{sync_folder, write_renamed};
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

/// Frame `k` is already in `dir` under its final name and whole: frames
/// are written under a temporary name and renamed, and the file starts
/// with the PNG signature and ends with the image-end chunk (which a file
/// cut short by a machine crash before the folder was flushed lacks).
pub fn frame_exists(dir: &Path, k: u64) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    const END: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xae, 0x42, 0x60, 0x82];
    let check = || -> std::io::Result<bool> {
        let mut f = std::fs::File::open(dir.join(frame_name(k)))?;
        let (mut head, mut tail) = ([0u8; 8], [0u8; 12]);
        f.read_exact(&mut head)?;
        f.seek(SeekFrom::End(-12))?;
        f.read_exact(&mut tail)?;
        Ok(head == SIGNATURE && tail == END)
    };
    check().unwrap_or(false)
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
    dir: std::path::PathBuf,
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
                        write_renamed(&dir.join(frame_name(k)), &png)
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
            dir: dir.to_path_buf(),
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

    /// Waits for every queued frame to be written, and flushes the folder
    /// to disk.
    pub fn finish(mut self) -> Result<SinkTimes, SinkError> {
        self.close()
    }

    fn close(&mut self) -> Result<SinkTimes, SinkError> {
        self.sender = None;
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
        let synced = sync_folder(&self.dir);
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        synced?;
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
    fn only_whole_frames_count_as_written() {
        let dir = std::env::temp_dir().join(format!("headmotion-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let frame = Frame {
            width: 4,
            height: 4,
            rgba: vec![128; 64],
        };
        let png = encode_png(&frame).unwrap();
        write_renamed(&dir.join(frame_name(0)), &png).unwrap();
        sync_folder(&dir).unwrap();
        assert!(frame_exists(&dir, 0));
        // What a machine crash before the flush can leave: an empty or cut
        // file under the final name.
        std::fs::write(dir.join(frame_name(1)), b"").unwrap();
        std::fs::write(dir.join(frame_name(2)), &png[..png.len() - 5]).unwrap();
        assert!(!frame_exists(&dir, 1) && !frame_exists(&dir, 2) && !frame_exists(&dir, 3));
        let _ = std::fs::remove_dir_all(&dir);
    }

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
