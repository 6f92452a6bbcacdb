//! Tracks: head poses, and optionally the 46 weights and the gaze, at given
//! times — what a performance is once synthesized or read from a file
//! (`formats`). Sampled at any video rate: poses by slerp, weights and gaze
//! linearly, frame k at t = k / fps. Also written as column-wise JSON.

use crate::motion::{slerp, Pose};
use crate::params::{Param, RangeError};
use crate::shapes::{SHAPE_COUNT, SHAPE_NAMES};

/// A frame rate as an exact fraction, frames per second = `num / den`:
/// film and NTSC rates (24000/1001 and friends) are not decimals, and a
/// frame's time must be exactly k · den / num for video, exports and audio
/// to agree.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameRate {
    num: u64,
    den: u64,
}

impl FrameRate {
    /// The highest rate accepted, frames per second.
    pub const MAX: f64 = 10_000.0;

    /// `num / den` frames per second, reduced; both at least 1 and the rate
    /// at most [`FrameRate::MAX`].
    pub fn new(num: u64, den: u64) -> Result<FrameRate, RangeError> {
        let rate = num as f64 / den.max(1) as f64;
        if num == 0 || den == 0 || rate > Self::MAX || den > 1_000_000 {
            return Err(RangeError::new(
                Param::FrameRate,
                format!("{num}/{den}"),
                "a rate in (0, 10000] frames per second",
            ));
        }
        let g = gcd(num, den);
        Ok(FrameRate {
            num: num / g,
            den: den / g,
        })
    }

    /// A whole number of frames per second.
    pub fn whole(fps: u32) -> Result<FrameRate, RangeError> {
        FrameRate::new(fps as u64, 1)
    }

    pub fn num(&self) -> u64 {
        self.num
    }

    pub fn den(&self) -> u64 {
        self.den
    }

    /// Frames per second as a number.
    pub fn as_f64(&self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// The time of frame `k`, seconds: k · den / num.
    pub fn time_of(&self, k: u64) -> f64 {
        (k as f64 * self.den as f64) / self.num as f64
    }

    /// The length of one frame, seconds.
    pub fn frame_time(&self) -> f64 {
        self.den as f64 / self.num as f64
    }
}

impl std::fmt::Display for FrameRate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

/// Everything that varies per video frame: the head pose, the 46 weights
/// and the gaze. What a track gives at one time and the renderer draws.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameInput {
    pub pose: Pose,
    /// Canonical blendshape weights (see [`crate::face::SHAPE_NAMES`]).
    pub weights: [f32; SHAPE_COUNT],
    /// Gaze (yaw, pitch) in degrees; +yaw toward the subject's left, +pitch up.
    pub gaze: (f32, f32),
    /// Weights of the track's [`Track::extra`] shapes (a rig's own), in
    /// their order.
    pub extra: Vec<f32>,
}

impl Default for FrameInput {
    fn default() -> Self {
        FrameInput {
            pose: Pose::NEUTRAL,
            weights: [0.0; SHAPE_COUNT],
            gaze: (0.0, 0.0),
            extra: Vec::new(),
        }
    }
}

/// Longest track accepted, seconds (24 hours).
pub const MAX_DURATION_S: f64 = 86_400.0;

/// A head track: poses (and optionally weights and gaze) at given times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track {
    /// Seconds from the start of the audio, strictly increasing.
    pub times: Vec<f64>,
    pub poses: Vec<Pose>,
    /// Canonical weights per sample (empty when the track has none).
    pub weights: Vec<[f32; SHAPE_COUNT]>,
    /// Gaze (yaw, pitch) per sample (empty when the track has none).
    pub gaze: Vec<(f32, f32)>,
    /// Columns that hold no numbers, so name no shape.
    pub unknown_columns: Vec<String>,
    /// Number columns that name no canonical shape, by name with a value
    /// per sample: a rig's own shapes (the renderer looks them up by name).
    pub extra: Vec<(String, Vec<f32>)>,
}

/// Number of video frames at `fps` covering `seconds` (the time of the
/// last sample): frames 0 to floor(seconds · fps) inclusive.
pub fn frame_count(seconds: f64, fps: FrameRate) -> u64 {
    let frames = seconds * fps.num as f64 / fps.den as f64;
    ((frames + 1e-9).floor() as u64).saturating_add(1)
}

impl Track {
    /// Duration in seconds (time of the last sample).
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Number of video frames at `fps` covering the track: frames 0 to
    /// floor(duration · fps) inclusive.
    pub fn frame_count(&self, fps: FrameRate) -> u64 {
        frame_count(self.duration(), fps)
    }

    /// Every video frame at `fps`: (t = k / fps, its frame input), for
    /// k in 0..frame_count(fps).
    pub fn frames(&self, fps: FrameRate) -> impl Iterator<Item = (f64, FrameInput)> + '_ {
        (0..self.frame_count(fps)).map(move |k| {
            let t = fps.time_of(k);
            (t, self.sample(t))
        })
    }

    /// The frame input at time `t`: poses by slerp between the neighbouring
    /// samples, weights and gaze linearly; held before the first and after
    /// the last sample.
    pub fn sample(&self, t: f64) -> FrameInput {
        let n = self.times.len();
        let (i, f) = if t <= self.times[0] {
            (0, 0.0)
        } else if t >= self.times[n - 1] {
            (n - 1, 0.0)
        } else {
            // Largest i with times[i] <= t.
            let i = self.times.partition_point(|&x| x <= t) - 1;
            let f = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
            (i, f as f32)
        };
        let j = (i + 1).min(n - 1);
        let pose = if f == 0.0 {
            self.poses[i]
        } else {
            Pose::from_quat(slerp(self.poses[i].to_quat(), self.poses[j].to_quat(), f))
        };
        let mut input = FrameInput {
            pose,
            ..Default::default()
        };
        if !self.weights.is_empty() {
            for s in 0..SHAPE_COUNT {
                input.weights[s] =
                    self.weights[i][s] + (self.weights[j][s] - self.weights[i][s]) * f;
            }
        }
        if !self.gaze.is_empty() {
            let (a, b) = (self.gaze[i], self.gaze[j]);
            input.gaze = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
        }
        input.extra = self
            .extra
            .iter()
            .map(|(_, v)| v[i] + (v[j] - v[i]) * f)
            .collect();
        input
    }

    /// The track as JSON, column-wise: `format`, `version`, the convention
    /// in words, `time_s`, `pitch_deg`, `yaw_deg`, `roll_deg`, and when
    /// present `weights` (an object of one array per shape) and
    /// `gaze_yaw_deg`, `gaze_pitch_deg`. An error, never an empty text, when it cannot be written.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let round = |v: f64, d: i32| {
            let f = 10f64.powi(d);
            (v * f).round() / f
        };
        let col = |f: &dyn Fn(&Pose) -> f32| -> Vec<f64> {
            self.poses.iter().map(|p| round(f(p) as f64, 4)).collect()
        };
        let mut doc = serde_json::json!({
            "format": "headmotion-track",
            "version": 1,
            "convention": "R = Ry(yaw) Rx(pitch) Rz(roll), degrees; +pitch face down, +yaw toward the subject's left, +roll toward the subject's right shoulder; +Y up, face along +Z",
            "time_s": self.times.iter().map(|t| round(*t, 5)).collect::<Vec<_>>(),
            "pitch_deg": col(&|p| p.pitch),
            "yaw_deg": col(&|p| p.yaw),
            "roll_deg": col(&|p| p.roll),
        });
        if !self.weights.is_empty() {
            let weights: serde_json::Map<String, serde_json::Value> = SHAPE_NAMES
                .iter()
                .enumerate()
                .map(|(s, n)| {
                    let v: Vec<f64> = self.weights.iter().map(|w| round(w[s] as f64, 4)).collect();
                    (n.to_string(), serde_json::json!(v))
                })
                .collect();
            doc["weights"] = serde_json::Value::Object(weights);
        }
        if !self.gaze.is_empty() {
            doc["gaze_yaw_deg"] = serde_json::json!(self
                .gaze
                .iter()
                .map(|g| round(g.0 as f64, 3))
                .collect::<Vec<_>>());
            doc["gaze_pitch_deg"] = serde_json::json!(self
                .gaze
                .iter()
                .map(|g| round(g.1 as f64, 3))
                .collect::<Vec<_>>());
        }
        serde_json::to_string(&doc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_rates_are_exact_fractions() {
        let ntsc = FrameRate::new(48000, 2002).unwrap();
        assert_eq!((ntsc.num(), ntsc.den()), (24000, 1001));
        assert_eq!(ntsc.to_string(), "24000/1001");
        assert_eq!(ntsc.time_of(24000), 1001.0);
        // 10 s at 24000/1001: frames 0..=239 (frame 240 is at 10.01 s).
        let t = Track {
            times: vec![0.0, 10.0],
            poses: vec![Pose::NEUTRAL; 2],
            ..Default::default()
        };
        assert_eq!(t.frame_count(ntsc), 240);
        assert_eq!(t.frame_count(FrameRate::whole(24).unwrap()), 241);
        assert!(FrameRate::new(0, 1).is_err() && FrameRate::new(20_001, 2).is_err());
    }

    #[test]
    fn resampling_slerps_and_holds() {
        let t = Track {
            times: vec![0.0, 1.0],
            poses: vec![Pose::NEUTRAL, Pose::new(0.0, 20.0, 0.0)],
            ..Default::default()
        };
        assert_eq!(t.frame_count(FrameRate::whole(120).unwrap()), 121);
        let mid = t.sample(0.5).pose;
        assert!((mid.yaw - 10.0).abs() < 1e-3, "{mid:?}");
        assert_eq!(t.sample(-1.0).pose, Pose::NEUTRAL);
        assert_eq!(t.sample(5.0).pose.yaw, 20.0);
    }
}
