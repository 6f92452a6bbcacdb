//! Audio to a performance: the head track synthesized from the prosody (or
//! read from a file), the face animated from the same audio, the user's
//! controls applied (motion intensity, key poses), all at 120 frames/s. The
//! result is plain data that `render`, `synth` and `export` sample at their
//! own frame rate, so a frame depends only on the inputs, the seed and its
//! index.
//!
//! Key poses are honoured in two steps: the decoding is constrained so the
//! frames around the key time take the cluster whose mean is nearest the key
//! (the motion heads there by itself), and what remains is closed by a
//! smooth correction (a raised-cosine blend, 0.5 s each side) that makes the
//! head pass through the key exactly at its time.

use crate::corpus::{split_utterances, CorpusOptions};
use crate::face::animate::{animate, FaceParams};
use crate::model::hmm::Obs;
use crate::model::{Model, SynthParams};
use crate::motion::{quat_exp, quat_log, Pose};
use crate::prosody::Prosody;
use crate::track::Track;
use glam::Quat;

/// A pose the head must pass through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub time: f64,
    pub pose: Pose,
}

/// Half-width of the key-pose correction, seconds.
pub const KEY_BLEND_S: f64 = 0.5;

impl Key {
    /// Parses `TIME:PITCH,YAW,ROLL` (seconds, degrees).
    pub fn parse(s: &str) -> Result<Key, String> {
        let err = || format!("--key {s}: expected TIME:PITCH,YAW,ROLL, e.g. 2.5:10,-20,0");
        let (t, angles) = s.split_once(':').ok_or_else(err)?;
        let time: f64 = t.trim().parse().map_err(|_| err())?;
        let v: Vec<f32> = angles
            .split(',')
            .map(|a| a.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| err())?;
        if v.len() != 3 || !time.is_finite() || time < 0.0 || v.iter().any(|a| !a.is_finite()) {
            return Err(err());
        }
        Ok(Key {
            time,
            pose: Pose::new(v[0], v[1], v[2]),
        })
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
    pub split: CorpusOptions,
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
) -> Result<Vec<Pose>, String> {
    let rate = prosody.frame_rate;
    let duration = prosody.len().saturating_sub(1) as f64 / rate;
    for k in &params.keys {
        if k.time > duration + 1e-9 {
            return Err(format!(
                "--key at {:.3} s is after the end of the audio ({duration:.3} s)",
                k.time
            ));
        }
    }
    let ranges = split_utterances(prosody, &params.split);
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
    let mut quats: Vec<Quat> = model
        .poses_from_path(&path, &params.synth)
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
) -> Result<Performance, String> {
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
    let track = Track {
        times: (0..prosody.len()).map(|j| j as f64 / rate).collect(),
        poses,
        weights: face.weights,
        gaze: face.gaze,
        unknown_columns: Vec::new(),
    };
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
    let weights = track.times.iter().map(|t| face.weights[at(*t)]).collect();
    let gaze = if track.gaze.is_empty() {
        track.times.iter().map(|t| face.gaze[at(*t)]).collect()
    } else {
        track.gaze.clone()
    };
    Track {
        weights,
        gaze,
        ..track
    }
}

/// Reads a head track for rendering: the track CSV as it is; BVH and Live
/// Link Face (with its ARKit blendshape curves) relative to their mean pose.
pub fn read_track_file(path: &std::path::Path, options: &CorpusOptions) -> Result<Track, String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let header = text.lines().next().unwrap_or("");
    let track = read_track_inner(&text, &name, &ext, header, options)?;
    if track.duration() > crate::track::MAX_DURATION_S {
        return Err(format!(
            "{name}: the track lasts {:.0} s, past the 24-hour limit",
            track.duration()
        ));
    }
    Ok(track)
}

fn read_track_inner(
    text: &str,
    name: &str,
    ext: &str,
    header: &str,
    options: &CorpusOptions,
) -> Result<Track, String> {
    let relative = |motion: crate::corpus::Motion| -> Track {
        let mean_inv = crate::motion::mean_quat(&motion.rotations).inverse();
        Track {
            poses: motion
                .rotations
                .iter()
                .map(|q| Pose::from_quat(mean_inv * *q))
                .collect(),
            times: motion.times,
            ..Default::default()
        }
    };
    if ext == "csv" && header.contains("HeadYaw") {
        let motion = crate::corpus::read_livelink(text, name).map_err(|e| e.to_string())?;
        let mut track = relative(motion);
        track.weights = crate::corpus::livelink_weights(text, name).map_err(|e| e.to_string())?;
        Ok(track)
    } else if ext == "csv" {
        Track::read(text.as_bytes(), name).map_err(|e| e.to_string())
    } else if ext == "bvh" {
        let motion = crate::corpus::bvh::read_bvh(text, name, &options.head_joint)
            .map_err(|e| e.to_string())?;
        Ok(relative(motion))
    } else {
        Err(format!(
            "{name}: unknown track format (expected .csv or .bvh)"
        ))
    }
}
