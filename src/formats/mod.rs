//! Motion file formats, one reader each, all over `io::Read` and all with
//! the same error: BVH (`bvh`), TRC markers (`trc`), Live Link Face CSV
//! (`livelink`) and the project's own track CSV (`track_csv`, which also
//! writes). One dispatcher picks the reader by extension and, for CSV, by the
//! header, for both uses:
//!
//! - corpora ([`read_motion`]): global head orientation per sample, for
//!   training and evaluation;
//! - rendering ([`read_track`]): a [`Track`] to play, the track CSV as it
//!   is, the others relative to the take's mean orientation.
//!
//! Readers size what they allocate from the data they have read, never from
//! a count a header claims.

pub mod bvh;
pub mod livelink;
pub mod track_csv;
pub mod trc;

use crate::motion::{mean_quat, Pose};
use crate::track::{Track, MAX_DURATION_S};
use glam::Quat;
use std::io::Read;
use std::path::Path;

/// A problem with one motion file (or corpus folder): its name and what is
/// wrong, in one line.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The content is not what the format needs.
    #[error("{name}: {message}")]
    Invalid { name: String, message: String },
    /// The file or folder could not be read; `action` says what failed
    /// ("cannot read"), and the system's error is kept as the source.
    #[error("{name}: {action}: {source}")]
    Io {
        name: String,
        action: &'static str,
        source: std::io::Error,
    },
}

impl FormatError {
    /// Bad content in `name`.
    pub fn new(name: &str, message: String) -> Self {
        FormatError::Invalid {
            name: name.to_string(),
            message,
        }
    }

    /// `action` on `name` failed with `source`.
    pub fn io(name: &str, action: &'static str, source: std::io::Error) -> Self {
        FormatError::Io {
            name: name.to_string(),
            action,
            source,
        }
    }

    /// `action` failed reading CSV: an I/O failure keeps its `io::Error`
    /// (csv words it the same way), anything else is bad content.
    pub fn csv(name: &str, action: &'static str, error: csv::Error) -> Self {
        let message = format!("{action}: {error}");
        match error.into_kind() {
            csv::ErrorKind::Io(source) => FormatError::io(name, action, source),
            _ => FormatError::new(name, message),
        }
    }

    /// The file or folder the error is about.
    pub fn name(&self) -> &str {
        match self {
            FormatError::Invalid { name, .. } | FormatError::Io { name, .. } => name,
        }
    }
}

/// Head motion as read from a file, before resampling.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Motion {
    /// Seconds from the start of the WAV, increasing.
    pub times: Vec<f64>,
    /// Global head orientation per sample, in the axes of docs/DESIGN.md.
    pub rotations: Vec<Quat>,
    /// Jaw opening per sample where the source has it: degrees of jaw-joint
    /// rotation (BVH) or ARKit `JawOpen` 0..1 (Live Link Face).
    pub jaw: Option<Vec<f32>>,
}

/// Choices the readers need from the user.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadOptions {
    /// BVH joint whose global orientation is the head (case-insensitive).
    pub head_joint: String,
    /// TRC marker the others are centred on (case-insensitive).
    pub reference_marker: String,
    /// What BVH head orientations are taken relative to.
    pub torso: Torso,
}

/// The frame a BVH head orientation is expressed in.
#[derive(Clone, Debug, PartialEq)]
pub enum Torso {
    /// The world: the head's global orientation, torso sway included.
    Global,
    /// The head's nearest ancestor whose name has no `neck` in it (for a
    /// `spine3 > neck > head` chain, `spine3`): the head relative to the
    /// chest, as a training corpus wants it.
    Auto,
    /// The named joint (case-insensitive), an ancestor of the head.
    Joint(String),
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            head_joint: "head".into(),
            reference_marker: "nose".into(),
            torso: Torso::Global,
        }
    }
}

/// The formats the dispatcher knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Bvh,
    Trc,
    LiveLink,
    TrackCsv,
}

/// Reads all of `reader` as UTF-8 text.
pub(crate) fn read_text(mut reader: impl Read, name: &str) -> Result<String, FormatError> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| FormatError::io(name, "cannot read", e))?;
    String::from_utf8(bytes).map_err(|e| FormatError::new(name, format!("not UTF-8 text ({e})")))
}

/// The format of a file from its extension and, for CSV, its first line.
pub fn detect(name: &str, extension: &str, first_line: &str) -> Result<Format, FormatError> {
    match extension.to_ascii_lowercase().as_str() {
        "bvh" => Ok(Format::Bvh),
        "trc" => Ok(Format::Trc),
        "csv" if first_line.contains("HeadYaw") => Ok(Format::LiveLink),
        "csv" if first_line.contains("time_s") => Ok(Format::TrackCsv),
        "csv" => Err(FormatError::new(
            name,
            "CSV is neither a track (time_s,pitch_deg,...) nor Live Link Face (HeadYaw,...)".into(),
        )),
        _ => Err(FormatError::new(
            name,
            "unknown motion format (expected .bvh, .csv or .trc)".into(),
        )),
    }
}

/// A file's bytes, its name for messages and its format.
fn open(path: &Path) -> Result<(Vec<u8>, String, Format), FormatError> {
    let name = path.display().to_string();
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Unknown extensions are refused before the file is read.
    if !matches!(
        extension.to_ascii_lowercase().as_str(),
        "bvh" | "trc" | "csv"
    ) {
        detect(&name, &extension, "")?;
    }
    let bytes = std::fs::read(path).map_err(|e| FormatError::io(&name, "cannot read", e))?;
    // The header: the first line that is neither blank nor a `#` comment.
    let first_line = String::from_utf8_lossy(&bytes[..bytes.len().min(64 * 1024)])
        .lines()
        .map(|l| l.trim_start_matches('\u{feff}').trim())
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("")
        .to_string();
    let format = detect(&name, &extension, &first_line)?;
    Ok((bytes, name, format))
}

/// Reads any supported motion file for a corpus: the global head
/// orientation per sample (and the jaw where the format has it).
pub fn read_motion(path: &Path, options: &ReadOptions) -> Result<Motion, FormatError> {
    read_motion_and_format(path, options).map(|(m, _)| m)
}

/// [`read_motion`], and the format the file was read as.
pub fn read_motion_and_format(
    path: &Path,
    options: &ReadOptions,
) -> Result<(Motion, Format), FormatError> {
    let (bytes, name, format) = open(path)?;
    let data = bytes.as_slice();
    let motion = match format {
        Format::Bvh => bvh::read_bvh(data, &name, &options.head_joint, &options.torso),
        Format::Trc => trc::read_trc(data, &name, &options.reference_marker),
        Format::LiveLink => livelink::read_livelink(data, &name).map(|take| take.motion),
        Format::TrackCsv => {
            let track = track_csv::read_track_csv(data, &name)?;
            Ok(Motion {
                rotations: track.poses.iter().map(|p| p.to_quat()).collect(),
                times: track.times,
                jaw: None,
            })
        }
    }?;
    Ok((motion, format))
}

/// A track relative to its mean orientation (how takes are played back:
/// speakers hold their heads differently, the motion about it is what
/// matters).
fn relative(motion: Motion) -> Track {
    let mean_inv = mean_quat(&motion.rotations).inverse();
    Track {
        poses: motion
            .rotations
            .iter()
            .map(|q| Pose::from_quat(mean_inv * *q))
            .collect(),
        times: motion.times,
        ..Default::default()
    }
}

/// Reads a head track to render: the track CSV as it is (with its weight
/// and gaze columns); BVH, TRC and Live Link Face relative to their mean
/// pose, Live Link Face with its ARKit curves as weights. At most 24 hours.
pub fn read_track(path: &Path, options: &ReadOptions) -> Result<Track, FormatError> {
    let (bytes, name, format) = open(path)?;
    let data = bytes.as_slice();
    let track = match format {
        Format::TrackCsv => track_csv::read_track_csv(data, &name)?,
        Format::LiveLink => {
            let take = livelink::read_livelink(data, &name)?;
            let mut track = relative(take.motion);
            track.weights = take.weights;
            track
        }
        Format::Bvh => relative(bvh::read_bvh(
            data,
            &name,
            &options.head_joint,
            &options.torso,
        )?),
        Format::Trc => relative(trc::read_trc(data, &name, &options.reference_marker)?),
    };
    if track.duration() > MAX_DURATION_S {
        return Err(FormatError::new(
            &name,
            format!(
                "the track lasts {:.0} s, past the 24-hour limit",
                track.duration()
            ),
        ));
    }
    Ok(track)
}

/// Checks that sample times increase strictly.
pub(crate) fn check_increasing(times: &[f64], name: &str) -> Result<(), FormatError> {
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(FormatError::new(
            name,
            format!(
                "sample {}: time {:.4} s does not increase (previous {:.4} s)",
                i + 1,
                times[i + 1],
                times[i]
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error;

    /// A reader that fails the way a broken disk or a closed pipe does.
    struct Failing;

    impl Read for Failing {
        fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
            Err(std::io::Error::new(
                std::io::ErrorKind::BrokenPipe,
                "pipe closed",
            ))
        }
    }

    fn io_source(e: &FormatError) -> &std::io::Error {
        e.source()
            .and_then(|s| s.downcast_ref::<std::io::Error>())
            .unwrap_or_else(|| panic!("no io::Error source in {e:?}"))
    }

    #[test]
    fn read_failures_keep_the_io_error_as_their_source() {
        let missing = Path::new("/nonexistent/headmotion-test/take.bvh");
        let e = read_motion(missing, &ReadOptions::default()).unwrap_err();
        assert_eq!(io_source(&e).kind(), std::io::ErrorKind::NotFound);
        assert!(e
            .to_string()
            .starts_with("/nonexistent/headmotion-test/take.bvh: cannot read: "));
        assert_eq!(e.name(), missing.display().to_string());

        let e = bvh::read_bvh(Failing, "pipe.bvh", "head", &Torso::Global).unwrap_err();
        assert_eq!(io_source(&e).kind(), std::io::ErrorKind::BrokenPipe);
        assert_eq!(e.to_string(), "pipe.bvh: cannot read: pipe closed");

        // Through the CSV readers too, worded as before.
        let e = track_csv::read_track_csv(Failing, "pipe.csv").unwrap_err();
        assert_eq!(io_source(&e).kind(), std::io::ErrorKind::BrokenPipe);
        assert_eq!(e.to_string(), "pipe.csv: cannot read: pipe closed");
        let e = livelink::read_livelink(Failing, "pipe.csv").unwrap_err();
        assert_eq!(io_source(&e).kind(), std::io::ErrorKind::BrokenPipe);
        assert_eq!(
            e.to_string(),
            "pipe.csv: cannot read the header: pipe closed"
        );

        // Bad content has no source.
        let e = bvh::read_bvh("MOTION".as_bytes(), "x.bvh", "head", &Torso::Global).unwrap_err();
        assert!(e.source().is_none(), "{e:?}");
    }
}
