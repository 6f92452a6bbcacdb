//! Video output, the second frame sink beside PNG files: frames piped in
//! order to the system `ffmpeg` (H.264 in MP4, the WAV muxed in, both
//! starting at t = 0), or written as YUV4MPEG2 to standard output for any
//! encoder. YUV4MPEG2 here is 4:4:4 (no chroma subsampling, so any frame
//! size works) with BT.709 limited-range coefficients; transparent pixels
//! are composited over black.

use super::{FrameSink, SinkError};
use crate::render::Frame;
use crate::track::FrameRate;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// Why a video could not be made.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[error("video output needs ffmpeg, which is not on PATH: install it (Debian: apt-get install ffmpeg), or write YUV4MPEG2 to standard output for another encoder")]
    NoFfmpeg,
    #[error("cannot start ffmpeg: {0}")]
    Spawn(std::io::Error),
    #[error("{}: {message}", path.display())]
    Encoder { path: PathBuf, message: String },
    #[error("standard output: {0}")]
    Stdout(std::io::Error),
}

/// Where the frames go.
pub enum VideoSink {
    Ffmpeg {
        child: Child,
        stdin: Option<ChildStdin>,
        /// The final name, and the temporary one ffmpeg writes (renamed on
        /// success, so a file under the final name is always complete).
        out: PathBuf,
        partial: PathBuf,
    },
    Y4m {
        out: Box<dyn Write>,
        header_written: bool,
        width: u32,
        height: u32,
        fps: FrameRate,
    },
}

/// Whether `ffmpeg` can be run.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

impl VideoSink {
    /// Starts `ffmpeg` writing `out` (format from its extension, H.264 for
    /// .mp4/.mov/.mkv), with `audio` muxed in when given.
    pub fn ffmpeg(
        out: &Path,
        width: u32,
        height: u32,
        fps: FrameRate,
        audio: Option<&Path>,
    ) -> Result<VideoSink, VideoError> {
        if !ffmpeg_available() {
            return Err(VideoError::NoFfmpeg);
        }
        // `clip.mp4` is written as `clip.partial.mp4` (ffmpeg picks the
        // container from the extension) and renamed when complete.
        let partial = out.with_extension(match out.extension() {
            Some(e) => format!("partial.{}", e.to_string_lossy()),
            None => "partial".into(),
        });
        let mut cmd = Command::new("ffmpeg");
        cmd.args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{width}x{height}")])
            .args(["-framerate", &fps.to_string()])
            .args(["-i", "pipe:0"]);
        if let Some(a) = audio {
            cmd.arg("-i").arg(a);
        }
        cmd.args(["-map", "0:v"]);
        if audio.is_some() {
            cmd.args(["-map", "1:a", "-c:a", "aac", "-b:a", "192k"]);
        }
        cmd.args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2,scale=out_color_matrix=bt709:out_range=tv,format=yuv420p",
            "-c:v",
            "libx264",
            "-preset",
            "veryfast",
            "-crf",
            "18",
            "-colorspace",
            "bt709",
            "-color_primaries",
            "bt709",
            "-color_trc",
            "bt709",
            "-movflags",
            "+faststart",
        ])
        .arg(&partial)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(VideoError::Spawn)?;
        let stdin = child.stdin.take();
        Ok(VideoSink::Ffmpeg {
            child,
            stdin,
            out: out.to_path_buf(),
            partial,
        })
    }

    /// YUV4MPEG2 on standard output.
    pub fn y4m_stdout(width: u32, height: u32, fps: FrameRate) -> VideoSink {
        VideoSink::Y4m {
            out: Box::new(std::io::BufWriter::new(std::io::stdout())),
            header_written: false,
            width,
            height,
            fps,
        }
    }

    /// Sends one frame (frames must come in order).
    pub fn push(&mut self, frame: &Frame) -> Result<(), VideoError> {
        match self {
            VideoSink::Ffmpeg { stdin, out, .. } => {
                let encoder = |message: String| VideoError::Encoder {
                    path: out.clone(),
                    message,
                };
                stdin
                    .as_mut()
                    .ok_or_else(|| encoder("ffmpeg's input is closed".into()))?
                    .write_all(&frame.rgba)
                    .map_err(|e| encoder(format!("ffmpeg stopped reading frames ({e})")))
            }
            VideoSink::Y4m {
                out,
                header_written,
                width,
                height,
                fps,
            } => {
                let io = VideoError::Stdout;
                if !*header_written {
                    writeln!(
                        out,
                        "YUV4MPEG2 W{width} H{height} F{}:{} Ip A1:1 C444 XCOLORRANGE=LIMITED",
                        fps.num(),
                        fps.den()
                    )
                    .map_err(io)?;
                    *header_written = true;
                }
                out.write_all(b"FRAME\n").map_err(io)?;
                out.write_all(&y4m_planes(frame)).map_err(io)
            }
        }
    }

    /// Closes the stream, waits for the encoder and gives the file its
    /// final name.
    pub fn finish(self) -> Result<(), VideoError> {
        match self {
            VideoSink::Ffmpeg {
                child,
                stdin,
                out,
                partial,
            } => {
                drop(stdin);
                let encoder = |message: String| VideoError::Encoder {
                    path: out.clone(),
                    message,
                };
                let output = child
                    .wait_with_output()
                    .map_err(|e| encoder(format!("ffmpeg: {e}")))?;
                if !output.status.success() {
                    let _ = std::fs::remove_file(&partial);
                    let msg = String::from_utf8_lossy(&output.stderr);
                    let first = msg.lines().next().unwrap_or("no message");
                    return Err(encoder(format!(
                        "ffmpeg failed ({}): {first}",
                        output.status
                    )));
                }
                std::fs::rename(&partial, &out).map_err(|e| encoder(e.to_string()))
            }
            VideoSink::Y4m { mut out, .. } => out.flush().map_err(VideoError::Stdout),
        }
    }

    /// Stops the encoder and removes its unfinished file.
    pub fn abandon(self) {
        if let VideoSink::Ffmpeg {
            mut child,
            stdin,
            partial,
            ..
        } = self
        {
            drop(stdin);
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(partial);
        }
    }
}

impl FrameSink for VideoSink {
    fn push(&mut self, _k: u64, frame: Frame) -> Result<(), SinkError> {
        VideoSink::push(self, &frame).map_err(SinkError::from)
    }

    fn finish(self: Box<Self>) -> Result<(), SinkError> {
        VideoSink::finish(*self).map_err(SinkError::from)
    }

    fn abandon(self: Box<Self>) {
        VideoSink::abandon(*self)
    }
}

/// Planar Y, Cb, Cr (4:4:4, BT.709, limited range) of a frame composited
/// over black.
pub fn y4m_planes(frame: &Frame) -> Vec<u8> {
    let n = (frame.width * frame.height) as usize;
    let mut out = vec![0u8; 3 * n];
    for (i, px) in frame.rgba.chunks_exact(4).enumerate() {
        let a = px[3] as f32 / 255.0;
        let (r, g, b) = (px[0] as f32 * a, px[1] as f32 * a, px[2] as f32 * a);
        let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let cb = (b - y) / 1.8556;
        let cr = (r - y) / 1.5748;
        out[i] = (16.0 + y * 219.0 / 255.0).round().clamp(0.0, 255.0) as u8;
        out[n + i] = (128.0 + cb * 224.0 / 255.0).round().clamp(0.0, 255.0) as u8;
        out[2 * n + i] = (128.0 + cr * 224.0 / 255.0).round().clamp(0.0, 255.0) as u8;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn y4m_colours_follow_bt709_limited_range() {
        let frame = Frame {
            width: 3,
            height: 1,
            rgba: vec![255, 255, 255, 255, 0, 0, 0, 255, 255, 0, 0, 0],
        };
        let p = y4m_planes(&frame);
        assert_eq!(&p[0..3], &[235, 16, 16]); // white, black, transparent
        assert_eq!(&p[3..6], &[128, 128, 128]);
        assert_eq!(&p[6..9], &[128, 128, 128]);
        let red = y4m_planes(&Frame {
            width: 1,
            height: 1,
            rgba: vec![255, 0, 0, 255],
        });
        assert_eq!(red, vec![63, 102, 240]);
    }
}
