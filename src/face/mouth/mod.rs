//! The mouth: jaw and lip weights per feature frame from one of two drivers,
//! chosen by the caller. [`MouthDriver::Phones`] blends visemes of the
//! phones heard in (or aligned to) the audio ([`phones`]);
//! [`MouthDriver::Loudness`] follows the loudness and spectral shape alone
//! ([`loudness`]), for recordings that are not speech or when no phones were
//! found. Both open the jaw by the same [`loudness`](loudness()) measure and
//! keep the mouth shut away from voiced sound ([`near_voice`]). The Rhubarb
//! Lip Sync cues for 2D tools come from the same phones ([`cues`]).

pub mod cues;
pub mod loudness;
pub mod phones;

use crate::prosody::Prosody;
use crate::shapes::Shape;
use crate::stats::percentile;

/// What drives the mouth.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MouthDriver {
    /// The loudness and spectral shape of the signal.
    #[default]
    Loudness,
    /// The phones in [`Prosody::phones`] (lip sync): the caller has run the
    /// recogniser or aligned a transcript. No phones keep the mouth shut.
    Phones,
}

/// The mouth weights of one frame: the shapes the driver sets, each 0..1
/// before the gain.
pub type MouthFrame = Vec<(Shape, f32)>;

/// The mouth per feature frame, scaled by `gain`.
pub fn mouth(prosody: &Prosody, driver: MouthDriver, gain: f32) -> Vec<MouthFrame> {
    match driver {
        MouthDriver::Loudness => loudness::mouth(prosody, gain)
            .into_iter()
            .map(|m| m.to_vec())
            .collect(),
        MouthDriver::Phones => {
            let gate = near_voice(prosody);
            phones::mouth(prosody, &prosody.phones, gain)
                .into_iter()
                .zip(gate)
                .map(|(m, g)| m.iter().map(|(s, v)| (*s, v * g)).collect())
                .collect()
        }
    }
}

/// Level below the input's 95th-percentile energy at which the mouth is
/// shut, dB.
const LOUDNESS_FLOOR_DB: f32 = 35.0;
/// Level range over which the loudness goes from 0 to 1, dB.
const LOUDNESS_RANGE_DB: f32 = 30.0;

/// Loudness per frame, 0..1: the energy above a floor 35 dB under the
/// input's 95th-percentile level, over 30 dB. Both drivers open the jaw by
/// it, so a quiet take and a loud one move the mouth alike.
pub fn loudness(prosody: &Prosody) -> Vec<f32> {
    let floor = percentile(&prosody.energy_db, 95.0) - LOUDNESS_FLOOR_DB;
    prosody
        .energy_db
        .iter()
        .map(|e| ((e - floor) / LOUDNESS_RANGE_DB).clamp(0.0, 1.0))
        .collect()
}

/// 1 within 0.25 s of a voiced frame, else 0: the mouth moves only near
/// voiced speech (noise, breath and silence alone keep it shut).
pub fn near_voice(prosody: &Prosody) -> Vec<f32> {
    let frames = prosody.len();
    let reach = (0.25 * prosody.frame_rate) as usize;
    let mut near_voice = vec![0f32; frames];
    let mut last_voiced: Option<usize> = None;
    for j in 0..frames {
        if prosody.f0_hz[j] > 0.0 {
            last_voiced = Some(j);
        }
        if last_voiced.is_some_and(|v| j - v <= reach) {
            near_voice[j] = 1.0;
        }
    }
    let mut next_voiced: Option<usize> = None;
    for j in (0..frames).rev() {
        if prosody.f0_hz[j] > 0.0 {
            next_voiced = Some(j);
        }
        if next_voiced.is_some_and(|v| v - j <= reach) {
            near_voice[j] = 1.0;
        }
    }
    near_voice
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loudness_runs_from_the_floor_to_thirty_db_above_it() {
        let prosody = Prosody {
            frame_rate: 120.0,
            f0_hz: vec![0.0; 5],
            energy_db: vec![-100.0, -50.0, -35.0, -20.0, 0.0],
            ..Default::default()
        };
        // 95th percentile 0 dB: floor −35 dB.
        assert_eq!(loudness(&prosody), [0.0, 0.0, 0.0, 0.5, 1.0]);
    }

    #[test]
    fn the_voice_gate_reaches_a_quarter_second_either_side() {
        let mut f0 = vec![0.0; 240];
        f0[120] = 120.0;
        let prosody = Prosody {
            frame_rate: 120.0,
            energy_db: vec![-20.0; 240],
            f0_hz: f0,
            ..Default::default()
        };
        let gate = near_voice(&prosody);
        assert_eq!(gate[90], 1.0);
        assert_eq!(gate[150], 1.0);
        assert_eq!(gate[89], 0.0);
        assert_eq!(gate[151], 0.0);
    }
}
