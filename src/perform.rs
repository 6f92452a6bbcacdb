//! Audio or a track to a performance: the head track synthesized from the
//! prosody (or read from a file), the face animated from the same audio, the
//! user's controls applied (motion intensity, key poses), all at 120
//! frames/s. Takes prosody and/or a [`Track`], a model and checked
//! [`PerformanceParams`]; gives a [`Performance`] (a track with 46 weights
//! and gaze, plus warnings as data) that `render`, `synth` and `export`
//! sample at their own frame rate, so a frame depends only on the inputs,
//! the seed and its index.
//!
//! Key poses are honoured in two steps: the decoding is constrained so the
//! frames around the key time take the cluster whose mean is nearest the key
//! (the motion heads there by itself), and what remains is closed by a
//! smooth correction (a raised-cosine blend, 0.5 s each side) that makes the
//! head pass through the key exactly at its time.

use crate::face::animate::{animate, FaceParams};
use crate::face::expression::FaceLayers;
use crate::face::gaze::{hold_in_world, lids_follow_gaze};
use crate::model::hmm::Obs;
use crate::model::{Model, SynthParams};
use crate::motion::{quat_exp, quat_log, Pose};
use crate::params::{check_range, Param, RangeError};
use crate::prosody::{split_utterances, Prosody, SegmentParams};
use crate::track::Track;
use glam::Quat;

/// Why a performance cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PerformError {
    #[error(transparent)]
    Range(#[from] RangeError),
    #[error("key pose at {time:.3} s is after the end of the audio ({duration:.3} s)")]
    KeyAfterEnd { time: f64, duration: f64 },
    #[error("key poses shape synthesized motion; they cannot be used with a given track")]
    KeysWithTrack,
}

/// A pose the head must pass through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub time: f64,
    pub pose: Pose,
}

/// Half-width of the key-pose correction, seconds.
pub const KEY_BLEND_S: f64 = 0.5;

impl Key {
    /// A key pose; the time must be finite and >= 0 s and the angles finite.
    pub fn new(time: f64, pose: Pose) -> Result<Key, RangeError> {
        if !(time.is_finite() && time >= 0.0) {
            return Err(RangeError::new(Param::KeyTime, time, "a time >= 0 s"));
        }
        if !pose.is_finite() {
            return Err(RangeError::new(
                Param::KeyPose,
                format!("{},{},{}", pose.pitch, pose.yaw, pose.roll),
                "finite angles in degrees",
            ));
        }
        Ok(Key { time, pose })
    }
}

/// Everything that shapes a performance besides the audio.
#[derive(Clone, Debug)]
pub struct PerformanceParams {
    pub synth: SynthParams,
    pub face: FaceParams,
    /// Scales the synthesized head rotation about the neutral pose (0 keeps
    /// the head still; 1 as synthesized).
    pub motion_scale: f32,
    pub keys: Vec<Key>,
    /// How the audio is cut into utterances before decoding.
    pub segment: SegmentParams,
    /// Weight offsets and expression cues layered on the face.
    pub layers: FaceLayers,
}

impl PerformanceParams {
    /// Checks the controls: motion scale 0..=5, blinks 0..=120 per minute,
    /// gaze spread 0..=20 degrees, mouth gain 0..=3.
    pub fn check(&self) -> Result<(), RangeError> {
        check_range(Param::MotionScale, self.motion_scale as f64, 0.0..=5.0, "")?;
        check_range(
            Param::BlinksPerMinute,
            self.face.blinks_per_minute,
            0.0..=120.0,
            "",
        )?;
        check_range(
            Param::GazeSpread,
            self.face.gaze_spread_deg,
            0.0..=20.0,
            " degrees",
        )?;
        check_range(Param::MouthGain, self.face.mouth_gain as f64, 0.0..=3.0, "")?;
        Ok(())
    }
}

/// A performance at the prosody frame rate: one pose, 46 weights and a gaze
/// per frame, frame j at t = j / 120 s.
#[derive(Clone, Debug)]
pub struct Performance {
    pub prosody: Prosody,
    pub track: Track,
    /// Things the user should know (one line each), e.g. no speech found.
    pub warnings: Vec<String>,
}

/// Below this share of voiced frames the input is taken as having no
/// speech: the head stays still.
pub const MIN_VOICED_FRACTION: f64 = 0.01;

/// Scales a rotation about the identity: exp(s · log q).
pub fn scale_rotation(q: Quat, s: f32) -> Quat {
    quat_exp(quat_log(q) * s).normalize()
}

/// Head poses synthesized from `prosody` with `params`' scale and keys.
pub fn head_motion(
    model: &Model,
    prosody: &Prosody,
    params: &PerformanceParams,
) -> Result<Vec<Pose>, PerformError> {
    let rate = prosody.frame_rate;
    let duration = prosody.len().saturating_sub(1) as f64 / rate;
    for k in &params.keys {
        if k.time > duration + 1e-9 {
            return Err(PerformError::KeyAfterEnd {
                time: k.time,
                duration,
            });
        }
    }
    let ranges = split_utterances(prosody, &params.segment);
    let units: Vec<Vec<Obs>> = ranges
        .iter()
        .map(|r| prosody.observations(r.clone()))
        .collect();
    let refs: Vec<&[Obs]> = units.iter().map(|u| u.as_slice()).collect();
    // Frames near each key must take the cluster nearest the key.
    let half = (0.5 / params.synth.keyframe_rate.max(1.0) * rate).round() as i64;
    let constraints: Vec<(i64, usize)> = params
        .keys
        .iter()
        .map(|k| {
            let target = [k.pose.pitch as f64, k.pose.yaw as f64, k.pose.roll as f64];
            let means: Vec<[f64; 3]> = model.codebook.iter().map(|c| c.mean).collect();
            (
                (k.time * rate).round() as i64,
                crate::model::vq::nearest(&means, &target),
            )
        })
        .collect();
    let bias = |t: usize, c: usize| -> f64 {
        for &(centre, cluster) in &constraints {
            if (t as i64 - centre).abs() <= half && c != cluster {
                return f64::NEG_INFINITY;
            }
        }
        0.0
    };
    let path = model.decode_units(&refs, &params.synth.network, Some(&bias));
    let energy: Vec<f32> = units.iter().flat_map(|u| u.iter().map(|o| o[1])).collect();
    // Nods on the vowels heard (or aligned from a transcript), else on
    // the prosody alone; with a transcript's stress, on stressed vowels.
    let start = ranges.first().map_or(0.0, |r| r.start as f64 / rate);
    let vowels: Vec<crate::model::nods::Vowel> = prosody
        .phones
        .iter()
        .filter(|p| p.phone.is_vowel())
        .map(|p| crate::model::nods::Vowel {
            start: p.start - start,
            end: p.end - start,
            stress: p.stress,
        })
        .collect();
    let accents = crate::model::nods::accents(&refs, rate, &vowels);
    let mut quats: Vec<Quat> = model
        .poses_from_path(&path, &energy, &accents, &params.synth)
        .iter()
        .map(|p| scale_rotation(p.to_quat(), params.motion_scale))
        .collect();
    // Close the remaining gap at each key with a smooth blend.
    let reach = (KEY_BLEND_S * rate).round() as i64;
    for k in &params.keys {
        let centre = ((k.time * rate).round() as i64).clamp(0, quats.len() as i64 - 1);
        let correction = quats[centre as usize].inverse() * k.pose.to_quat();
        for j in (centre - reach).max(0)..=(centre + reach).min(quats.len() as i64 - 1) {
            let x = (j - centre) as f64 / reach as f64;
            let w = (0.5 + 0.5 * (std::f64::consts::PI * x).cos()) as f32;
            let q = &mut quats[j as usize];
            *q = (*q * Quat::IDENTITY.slerp(correction, w)).normalize();
        }
    }
    Ok(quats.into_iter().map(Pose::from_quat).collect())
}

/// The full performance from the audio's prosody.
pub fn perform(
    model: &Model,
    prosody: Prosody,
    params: &PerformanceParams,
) -> Result<Performance, PerformError> {
    let mut warnings = Vec::new();
    let poses = if prosody.voiced_fraction() < MIN_VOICED_FRACTION && params.keys.is_empty() {
        warnings.push(format!(
            "no voiced speech found ({:.1} % of frames voiced): the head stays still and the mouth closed",
            100.0 * prosody.voiced_fraction()
        ));
        vec![Pose::NEUTRAL; prosody.len()]
    } else {
        head_motion(model, &prosody, params)?
    };
    let face = animate(&prosody, &params.face);
    let rate = prosody.frame_rate;
    // Fixations hold their world direction while the head turns.
    let gaze = hold_in_world(&face.gaze, &poses);
    let mut weights = face.weights;
    // The upper lids follow the eyes' pitch in the head.
    lids_follow_gaze(&mut weights, &gaze);
    let mut track = Track {
        times: (0..prosody.len()).map(|j| j as f64 / rate).collect(),
        poses,
        weights,
        gaze,
        unknown_columns: Vec::new(),
        extra: Vec::new(),
    };
    params.layers.apply(&track.times, &mut track.weights);
    Ok(Performance {
        prosody,
        track,
        warnings,
    })
}

/// Adds face animation from the audio's prosody to a given head track that
/// lacks it.
pub fn with_face(track: Track, prosody: &Prosody, params: &PerformanceParams) -> Track {
    if !track.weights.is_empty() {
        return track;
    }
    let face = animate(prosody, &params.face);
    let rate = prosody.frame_rate;
    // The face at the track's own times (nearest feature frame).
    let at = |t: f64| ((t * rate).round() as usize).min(prosody.len().saturating_sub(1));
    let mut weights: Vec<_> = track.times.iter().map(|t| face.weights[at(*t)]).collect();
    let gaze = if track.gaze.is_empty() {
        let world: Vec<(f32, f32)> = track.times.iter().map(|t| face.gaze[at(*t)]).collect();
        hold_in_world(&world, &track.poses)
    } else {
        track.gaze.clone()
    };
    lids_follow_gaze(&mut weights, &gaze);
    Track {
        weights,
        gaze,
        ..track
    }
}

/// What a performance is made from: the audio's prosody, a given track,
/// or both (a track without weights then gets the face from the audio).
pub enum Source {
    Audio(Prosody),
    Track(Track),
    TrackWithAudio(Track, Prosody),
}

/// The performance of `source`: synthesized from the audio by `model`, or
/// the given track scaled by the motion intensity (and given a face from the
/// audio when it has none).
pub fn perform_source(
    model: &Model,
    source: Source,
    params: &PerformanceParams,
) -> Result<Performance, PerformError> {
    params.check()?;
    let (track, prosody) = match source {
        Source::Audio(prosody) => return perform(model, prosody, params),
        Source::Track(track) => (track, None),
        Source::TrackWithAudio(track, prosody) => (track, Some(prosody)),
    };
    if !params.keys.is_empty() {
        return Err(PerformError::KeysWithTrack);
    }
    let mut warnings = Vec::new();
    if !track.unknown_columns.is_empty() {
        warnings.push(format!(
            "ignoring columns that hold no numbers: {}",
            track.unknown_columns.join(", ")
        ));
    }
    let mut track = track;
    for pose in &mut track.poses {
        *pose = Pose::from_quat(scale_rotation(pose.to_quat(), params.motion_scale));
    }
    let (mut track, prosody) = match prosody {
        Some(p) => (with_face(track, &p, params), p),
        None => (track, Prosody::default()),
    };
    params.layers.apply(&track.times, &mut track.weights);
    Ok(Performance {
        prosody,
        track,
        warnings,
    })
}
