//! From prosody to a head track: the input is cut into utterances at pauses
//! (as the training takes were), each utterance's features normalised on
//! their own, decoded through the model, and the poses smoothed over the
//! whole input so utterance joins do not jump.

use crate::corpus::{split_utterances, CorpusOptions};
use crate::model::hmm::Obs;
use crate::model::{Model, SynthParams};
use crate::motion::{slerp, Pose};
use crate::prosody::Prosody;
use crate::track::Track;
use std::ops::Range;

/// Normalised observations of each range.
pub fn observations(prosody: &Prosody, ranges: &[Range<usize>]) -> Vec<Vec<Obs>> {
    ranges
        .iter()
        .map(|r| prosody.observations(r.clone()))
        .collect()
}

/// Head poses at the prosody's frame rate, one per feature frame.
pub fn synthesize(
    model: &Model,
    prosody: &Prosody,
    params: &SynthParams,
    split: &CorpusOptions,
) -> Vec<Pose> {
    let ranges = split_utterances(prosody, split);
    let units = observations(prosody, &ranges);
    let refs: Vec<&[Obs]> = units.iter().map(|u| u.as_slice()).collect();
    model.synthesize(&refs, params)
}

/// A track of `poses` (at `rate`) resampled to `fps` by slerp, covering the
/// same duration.
pub fn to_track(poses: &[Pose], rate: f64, fps: f64) -> Track {
    if poses.is_empty() {
        return Track::default();
    }
    let duration = (poses.len() - 1) as f64 / rate;
    let frames = (duration * fps + 1e-9).floor() as usize + 1;
    let mut track = Track::default();
    for k in 0..frames {
        let t = k as f64 / fps;
        let x = t * rate;
        let i = (x.floor() as usize).min(poses.len() - 1);
        let f = (x - i as f64) as f32;
        let pose = if f <= 1e-6 || i + 1 >= poses.len() {
            poses[i]
        } else {
            Pose::from_quat(slerp(poses[i].to_quat(), poses[i + 1].to_quat(), f))
        };
        track.times.push(t);
        track.poses.push(pose);
    }
    track
}
