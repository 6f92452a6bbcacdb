//! Video output, the second frame sink beside PNG files: frames piped in
//! order to the system `ffmpeg`, the audio muxed in, both starting at t = 0,
//! in the container the file name asks for ([`Container`]); or written as
//! YUV4MPEG2 to standard output for any encoder. YUV4MPEG2 here is 4:4:4 (no
//! chroma subsampling, so any frame size works) with BT.709 limited-range
//! coefficients; transparent pixels are composited over black.
//!
//! The output is checked before a frame is rendered ([`Container::for_path`],
//! [`prepare_output`]); ffmpeg writes under a temporary name that is renamed
//! when it succeeds and removed on any failure, and its own error lines are
//! part of the message.

use super::{FrameSink, SinkError};
use crate::render::Frame;
use crate::track::FrameRate;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, ChildStdin, Command, Stdio};

/// Why a video could not be made.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[error("video output needs ffmpeg, which is not on PATH: install it (Debian: apt-get install ffmpeg), or write YUV4MPEG2 to standard output for another encoder")]
    NoFfmpeg,
    #[error("cannot start ffmpeg: {0}")]
    Spawn(std::io::Error),
    #[error("{}: {message}", path.display())]
    Encoder { path: PathBuf, message: String },
    #[error("{}: unsupported video container `{extension}` (supported: .mp4 and .mov H.264 + AAC, .mkv H.264 + AAC, .webm VP9 + Opus; .mov or .webm with a transparent background keep the alpha: ProRes 4444, VP9 with alpha)", path.display())]
    Unsupported { path: PathBuf, extension: String },
    #[error("{}: cannot write the video here: {source}", path.display())]
    Unwritable {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("standard output: {0}")]
    Stdout(std::io::Error),
}

/// The containers (and codecs) video files are written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Container {
    /// `.mp4`: H.264 (yuv420p, BT.709) + AAC, fast start.
    Mp4,
    /// `.mov`: H.264 + AAC; with alpha, ProRes 4444 (yuva444p10le) + PCM,
    /// the format compositing tools read.
    Mov,
    /// `.mkv`: H.264 + AAC.
    Mkv,
    /// `.webm`: VP9 + Opus; with alpha, VP9 yuva420p.
    Webm,
}

impl Container {
    /// The container `path`'s extension names.
    pub fn for_path(path: &Path) -> Result<Container, VideoError> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match extension.as_str() {
            "mp4" | "m4v" => Ok(Container::Mp4),
            "mov" => Ok(Container::Mov),
            "mkv" => Ok(Container::Mkv),
            "webm" => Ok(Container::Webm),
            _ => Err(VideoError::Unsupported {
                path: path.to_path_buf(),
                extension: if extension.is_empty() {
                    "(none)".into()
                } else {
                    format!(".{extension}")
                },
            }),
        }
    }

    /// The size of the video made from `width`×`height` frames: H.264 in
    /// 4:2:0 needs even sides, so an odd side gains one black row or column
    /// (at the bottom, at the right); ProRes and VP9 keep any size.
    pub fn encoded_size(&self, alpha: bool, width: u32, height: u32) -> (u32, u32) {
        match (self, alpha) {
            (Container::Mov, true) | (Container::Webm, _) => (width, height),
            _ => (width + width % 2, height + height % 2),
        }
    }

    /// ffmpeg's arguments for the video (and audio) streams; `alpha` keeps
    /// the transparency where the container can.
    fn codec_args(&self, alpha: bool, audio: bool) -> Vec<&'static str> {
        const H264: [&str; 14] = [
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
        ];
        let mut args: Vec<&str> = match (self, alpha) {
            (Container::Mov, true) => vec![
                "-c:v",
                "prores_ks",
                "-profile:v",
                "4444",
                "-pix_fmt",
                "yuva444p10le",
                "-alpha_bits",
                "16",
            ],
            (Container::Webm, _) => vec![
                "-c:v",
                "libvpx-vp9",
                "-pix_fmt",
                if alpha { "yuva420p" } else { "yuv420p" },
                "-crf",
                "24",
                "-b:v",
                "0",
                "-deadline",
                "realtime",
                "-cpu-used",
                "8",
                "-row-mt",
                "1",
            ],
            _ => H264.to_vec(),
        };
        if audio {
            args.extend(match (self, alpha) {
                (Container::Mov, true) => ["-c:a", "pcm_s16le"].as_slice(),
                (Container::Webm, _) => ["-c:a", "libopus", "-b:a", "160k"].as_slice(),
                _ => ["-c:a", "aac", "-b:a", "192k"].as_slice(),
            });
        }
        if matches!(self, Container::Mp4 | Container::Mov) {
            args.extend(["-movflags", "+faststart"]);
        }
        args
    }
}

/// The temporary name ffmpeg writes `out` under: `clip.partial.mp4` (ffmpeg
/// picks the container from the extension).
pub fn partial_video_path(out: &Path) -> PathBuf {
    out.with_extension(match out.extension() {
        Some(e) => format!("partial.{}", e.to_string_lossy()),
        None => "partial".into(),
    })
}

/// Checks a video output before anything is rendered: a known container,
/// the parent folders created, the folder writable (by creating and
/// removing the temporary file).
pub fn prepare_output(out: &Path) -> Result<Container, VideoError> {
    let container = Container::for_path(out)?;
    let unwritable = |source| VideoError::Unwritable {
        path: out.to_path_buf(),
        source,
    };
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(unwritable)?;
    }
    if out.is_dir() {
        return Err(unwritable(std::io::Error::other("it is a folder")));
    }
    let partial = partial_video_path(out);
    std::fs::File::create(&partial).map_err(unwritable)?;
    let _ = std::fs::remove_file(&partial);
    Ok(container)
}

/// Where the frames go.
pub enum VideoSink {
    Ffmpeg {
        child: Child,
        stdin: Option<ChildStdin>,
        stderr: Option<ChildStderr>,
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

/// The last few lines ffmpeg wrote to standard error, joined on one line.
fn last_lines(text: &str) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let tail = &lines[lines.len().saturating_sub(3)..];
    if tail.is_empty() {
        "no message".into()
    } else {
        tail.join(" | ")
    }
}

/// Settings of an ffmpeg video.
#[derive(Clone, Copy, Debug)]
pub struct VideoSettings<'a> {
    pub width: u32,
    pub height: u32,
    pub fps: FrameRate,
    /// Audio to mux in from t = 0.
    pub audio: Option<&'a Path>,
    /// Keep the alpha channel (a transparent background) where the
    /// container can.
    pub alpha: bool,
}

impl VideoSink {
    /// Starts `ffmpeg` writing `out` in the container its extension names
    /// (checked as [`prepare_output`] does), with the audio muxed in.
    pub fn ffmpeg(out: &Path, settings: &VideoSettings) -> Result<VideoSink, VideoError> {
        let container = prepare_output(out)?;
        if !ffmpeg_available() {
            return Err(VideoError::NoFfmpeg);
        }
        let partial = partial_video_path(out);
        let mut cmd = Command::new("ffmpeg");
        cmd.args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{}x{}", settings.width, settings.height)])
            .args(["-framerate", &settings.fps.to_string()])
            .args(["-i", "pipe:0"]);
        if let Some(a) = settings.audio {
            cmd.arg("-i").arg(a);
        }
        cmd.args(["-map", "0:v"]);
        if settings.audio.is_some() {
            cmd.args(["-map", "1:a"]);
        }
        cmd.args(container.codec_args(settings.alpha, settings.audio.is_some()))
            .arg(&partial)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().map_err(VideoError::Spawn)?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take();
        Ok(VideoSink::Ffmpeg {
            child,
            stdin,
            stderr,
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
            VideoSink::Ffmpeg {
                child,
                stdin,
                stderr,
                out,
                partial,
            } => {
                let encoder = |message: String| VideoError::Encoder {
                    path: out.clone(),
                    message,
                };
                let Some(pipe) = stdin.as_mut() else {
                    return Err(encoder("ffmpeg's input is closed".into()));
                };
                if let Err(e) = pipe.write_all(&frame.rgba) {
                    // ffmpeg stopped: its own words say why.
                    *stdin = None;
                    let mut text = String::new();
                    if let Some(mut err) = stderr.take() {
                        let _ = err.read_to_string(&mut text);
                    }
                    let _ = child.wait();
                    let _ = std::fs::remove_file(&*partial);
                    let why = if text.trim().is_empty() {
                        format!("stopped reading frames ({e})")
                    } else {
                        last_lines(&text)
                    };
                    return Err(encoder(format!("ffmpeg failed: {why}")));
                }
                Ok(())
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
                mut child,
                stdin,
                stderr,
                out,
                partial,
            } => {
                drop(stdin);
                let encoder = |message: String| VideoError::Encoder {
                    path: out.clone(),
                    message,
                };
                let mut text = String::new();
                if let Some(mut err) = stderr {
                    let _ = err.read_to_string(&mut text);
                }
                let status = match child.wait() {
                    Ok(s) => s,
                    Err(e) => {
                        let _ = std::fs::remove_file(&partial);
                        return Err(encoder(format!("ffmpeg: {e}")));
                    }
                };
                if !status.success() {
                    let _ = std::fs::remove_file(&partial);
                    return Err(encoder(format!(
                        "ffmpeg failed ({status}): {}",
                        last_lines(&text)
                    )));
                }
                std::fs::rename(&partial, &out).map_err(|e| {
                    let _ = std::fs::remove_file(&partial);
                    encoder(e.to_string())
                })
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
