//! Failures and exit codes: 0 success; 1 `compare` found images over its
//! limits; 2 bad input (arguments, unreadable or malformed files, outputs
//! that cannot be written); 3 the renderer could not run (no Vulkan device,
//! GPU failure, no ffmpeg); 130 stopped by SIGINT or SIGTERM. Library errors
//! are classified here, in one place; range errors get the flag's name.

use headmotion::params::{Param, RangeError};
use headmotion::render::RenderError;
use headmotion::sink::{LoopError, SinkError, VideoError, WriteError};

/// A failure, classified for the exit code.
#[derive(Debug)]
pub enum Failure {
    /// Exit 2.
    BadInput(String),
    /// Exit 3.
    Runtime(String),
    /// Exit 1: compare limits exceeded (already reported).
    CompareFailed,
    /// Exit 130: stopped by SIGINT or SIGTERM after finishing what was in
    /// flight.
    Interrupted(String),
}

impl Failure {
    pub fn exit_code(&self) -> i32 {
        match self {
            Failure::BadInput(_) => 2,
            Failure::Runtime(_) => 3,
            Failure::CompareFailed => 1,
            Failure::Interrupted(_) => 130,
        }
    }
}

/// Bad input, exit 2.
pub fn bad(message: impl Into<String>) -> Failure {
    Failure::BadInput(message.into())
}

/// Bad input from any library error.
pub fn bad_input(e: impl std::fmt::Display) -> Failure {
    Failure::BadInput(e.to_string())
}

/// The flag that sets a library parameter: every parameter has one (a new
/// [`Param`] fails to compile until it is named here).
fn flag_of(param: Param) -> String {
    match param {
        Param::Clusters => "--clusters".into(),
        Param::States => "--states".into(),
        Param::Mixtures => "--mixtures".into(),
        Param::Iterations => "--iterations".into(),
        Param::KeyframeRate => "--keyframe-rate".into(),
        Param::Noise => "--noise".into(),
        Param::GrammarWeight => "--grammar-weight".into(),
        Param::InsertionPenalty => "--insertion-penalty".into(),
        Param::MotionScale => "--motion-scale".into(),
        Param::BlinksPerMinute => "--blinks-per-minute".into(),
        Param::GazeSpread => "--gaze-spread".into(),
        Param::MouthGain => "--mouth-gain".into(),
        Param::KeyTime | Param::KeyPose => "--key".into(),
        Param::FrameRate => "--fps".into(),
        Param::Pitch(field) => format!("--pitch {field}"),
    }
}

impl From<RangeError> for Failure {
    fn from(e: RangeError) -> Self {
        bad(format!(
            "{} {}: expected {}",
            flag_of(e.param),
            e.value,
            e.expected
        ))
    }
}

impl From<RenderError> for Failure {
    fn from(e: RenderError) -> Self {
        match e {
            RenderError::Size { .. } => Failure::BadInput(e.to_string()),
            _ => Failure::Runtime(e.to_string()),
        }
    }
}

impl From<WriteError> for Failure {
    fn from(e: WriteError) -> Self {
        Failure::BadInput(e.to_string())
    }
}

impl From<VideoError> for Failure {
    fn from(e: VideoError) -> Self {
        match e {
            VideoError::Unsupported { .. } | VideoError::Unwritable { .. } => {
                Failure::BadInput(e.to_string())
            }
            _ => Failure::Runtime(e.to_string()),
        }
    }
}

impl From<SinkError> for Failure {
    fn from(e: SinkError) -> Self {
        match e {
            SinkError::Video(v) => v.into(),
            other => Failure::BadInput(other.to_string()),
        }
    }
}

impl From<LoopError> for Failure {
    fn from(e: LoopError) -> Self {
        match e {
            LoopError::Render(r) => r.into(),
            LoopError::Sink(s) => s.into(),
        }
    }
}
