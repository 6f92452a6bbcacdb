//! Gaze that addresses its target and looks away with the timing of
//! speech, held in the world while the head moves.
//!
//! The plan ([`plan`]): the eyes rest on the target (the camera, or the
//! point of `--look-at`) and look away in the patterns of conversation
//! (Kendon 1967; Argyle and Cook 1976): a speaker looks away around the
//! start of an utterance, from a little before the voice begins (or from
//! early in a long pause, "thinking"), and is back on the listener well
//! before the phrase ends; long phrases now and then take one short
//! aversion in the middle. Aversions go sideways and mostly down. The
//! shifts are saccades on the main sequence: duration 2.2 ms per degree
//! plus 21 ms (Carpenter 1988) with a minimum-jerk profile, so the peak
//! velocity, 1.875 × amplitude / duration, saturates toward 850 °/s.
//! Saccades of [`EVOKED_BLINK_DEG`] or more bring a blink with them
//! (gaze-evoked blinks, Evinger et al. 1994).
//!
//! The fixations are directions in the world (the camera at (0, 0)), and
//! the eyes counter-rotate against the head to keep them, as the
//! vestibulo-ocular reflex does ([`hold_in_world`], applied in
//! [`crate::perform`], which alone knows the head). The upper lids then
//! follow the eyes' pitch in the head ([`lids_follow_gaze`]).
//!
//! Convention (DESIGN.md, Gaze): for small angles the eyes' world yaw is
//! head yaw + gaze yaw, and their world pitch (+up) is gaze pitch − head
//! pitch (+pitch turns the face down). So holding a world direction
//! (yaw w, pitch v) takes gaze = (w − head yaw, v + head pitch), limited to
//! the eyes' comfortable range [`EYE_RANGE_DEG`].

use super::animate::FaceParams;
use crate::motion::Pose;
/// The phrases of speech, shared with the brows (`crate::prosody`).
pub use crate::prosody::phrases;
use crate::prosody::Prosody;
use crate::random::{uniform, Stream};
use crate::shapes::{Shape, SHAPE_COUNT};

/// How far the eyes turn in the head, degrees, before they stop following
/// (people turn the head rather than hold the eyes further).
pub const EYE_RANGE_DEG: f32 = 30.0;

/// Main sequence (Carpenter 1988): saccade duration, seconds per degree of
/// amplitude and the intercept in seconds.
pub const SACCADE_S_PER_DEG: f64 = 0.0022;
pub const SACCADE_BASE_S: f64 = 0.021;

/// Saccades at least this large (degrees) bring a blink.
pub const EVOKED_BLINK_DEG: f64 = 15.0;

/// Chance that an utterance starts with an aversion (Kendon 1967 saw
/// speakers look away at the start of most long utterances).
const AVERT_AT_START: f64 = 0.7;
/// A pause at least this long (s) before speech is "thinking": the
/// aversion starts early in it rather than just before the voice.
const THINKING_PAUSE_S: f64 = 0.8;
/// The eyes are back on the target at least this long (s) before the
/// phrase ends.
const BACK_BEFORE_END_S: f64 = 0.3;
/// Phrases longer than this (s) may take one aversion in the middle, with
/// this chance.
const LONG_PHRASE_S: f64 = 2.5;
const AVERT_MID_PHRASE: f64 = 0.3;

/// Upper-lid coupling to the eyes' pitch in the head (Becker and Fuchs
/// 1988: the lid follows the eye): blink weight per degree down and upper
/// lid raiser (AU5) per degree up.
const LID_DOWN_PER_DEG: f32 = 0.4 / 30.0;
const LID_UP_PER_DEG: f32 = 0.6 / 30.0;

/// Where the eyes address: the camera (straight ahead, (0, 0) in the
/// world), or a point in metres in the world's axes (docs/DESIGN.md: +X the
/// subject's left, +Y up, +Z toward the default camera) about the point
/// between the eyes at the neutral pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LookAt {
    #[default]
    Camera,
    Point([f32; 3]),
}

impl LookAt {
    /// `camera` or `X,Y,Z` (metres).
    pub fn parse(s: &str) -> Result<LookAt, String> {
        let s = s.trim();
        if s.eq_ignore_ascii_case("camera") {
            return Ok(LookAt::Camera);
        }
        let err = || {
            format!("expected `camera` or X,Y,Z in metres about the eyes (e.g. 0.5,0,2), not `{s}`")
        };
        let v: Vec<f32> = s
            .split(',')
            .map(|p| p.trim().parse::<f32>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .ok_or_else(err)?;
        let [x, y, z] = v[..] else {
            return Err(err());
        };
        if x.hypot(y).hypot(z) < 0.01 {
            return Err(format!(
                "the point {s} is at the eyes: give one at least 1 cm away"
            ));
        }
        Ok(LookAt::Point([x, y, z]))
    }

    /// The world direction (yaw, pitch) in degrees, +yaw toward the
    /// subject's left, +pitch up.
    pub fn direction(&self) -> (f32, f32) {
        match *self {
            LookAt::Camera => (0.0, 0.0),
            LookAt::Point([x, y, z]) => (x.atan2(z).to_degrees(), y.atan2(x.hypot(z)).to_degrees()),
        }
    }
}

/// One saccade of the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saccade {
    pub start_s: f64,
    pub duration_s: f64,
    /// Degrees (the angle between the two directions, small-angle).
    pub amplitude_deg: f64,
}

/// The gaze plan: world direction (yaw, pitch) per frame, whether each
/// frame is in an aversion (including the saccades out and back), and the
/// saccades.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GazePlan {
    pub world: Vec<(f32, f32)>,
    pub averted: Vec<bool>,
    pub saccades: Vec<Saccade>,
}

/// Main-sequence duration of a saccade of `amplitude_deg`, seconds.
pub fn saccade_duration(amplitude_deg: f64) -> f64 {
    SACCADE_S_PER_DEG * amplitude_deg + SACCADE_BASE_S
}

/// Minimum-jerk position 0..1 at fraction `x` of the movement.
fn min_jerk(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)
}

/// Where an aversion looks, relative to the target: `spread` × 1.5..4
/// degrees away (at most 25°), either side, 50–85° below (three times in
/// four) or above the horizontal: thinking and speakers' aversions run
/// mostly down and sideways (Argyle and Cook 1976). Steeper than sideways,
/// so that with a head that turns a typical speaker's few degrees the
/// eyes' direction in the world still varies under half as much as the
/// head's yaw.
fn aversion_offset(seed: u64, event: u64, spread: f64) -> (f64, f64) {
    let u = |i| uniform(seed, Stream::GazeTarget, 4 * event + i);
    let amplitude = (spread * (1.5 + 2.5 * u(0))).min(25.0);
    let angle = (50.0 + 35.0 * u(1)).to_radians();
    let side = if u(2) < 0.5 { -1.0 } else { 1.0 };
    let up = if u(3) < 0.25 { 1.0 } else { -1.0 };
    (side * amplitude * angle.cos(), up * amplitude * angle.sin())
}

/// Aversion intervals (start, end) in seconds, sorted and apart; the eyes
/// are back on the target at the end.
fn aversions(phrases: &[(f64, f64)], seed: u64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let push = |a: f64, b: f64, out: &mut Vec<(f64, f64)>| {
        let a = a.max(out.last().map_or(0.0, |l| l.1 + 0.15));
        if b - a >= 0.2 {
            out.push((a, b));
        }
    };
    for (i, &(onset, end)) in phrases.iter().enumerate() {
        let u = |k: u64| uniform(seed, Stream::Gaze, 4 * i as u64 + k);
        let pause_start = if i == 0 { 0.0 } else { phrases[i - 1].1 };
        let back_by = end - BACK_BEFORE_END_S;
        if uniform(seed, Stream::GazeReturn, 2 * i as u64) < AVERT_AT_START {
            let start = if onset - pause_start >= THINKING_PAUSE_S {
                pause_start + 0.15 + 0.3 * u(0)
            } else {
                (onset - 0.2 - 0.25 * u(0)).max(pause_start + 0.05)
            };
            push(
                start.max(0.0),
                (onset + 0.15 + 0.35 * u(1)).min(back_by),
                &mut out,
            );
        }
        if end - onset > LONG_PHRASE_S
            && uniform(seed, Stream::GazeReturn, 2 * i as u64 + 1) < AVERT_MID_PHRASE
        {
            let start = onset + (0.4 + 0.2 * u(2)) * (end - onset);
            push(start, (start + 0.3 + 0.4 * u(3)).min(back_by), &mut out);
        }
    }
    out
}

/// The gaze plan for `prosody` under `params` (`gaze_spread_deg` 0: always
/// on the target).
pub fn plan(prosody: &Prosody, params: &FaceParams) -> GazePlan {
    let frames = prosody.len();
    let rate = prosody.frame_rate;
    let target = params.look_at.direction();
    let target = (target.0 as f64, target.1 as f64);
    let mut world = vec![(target.0 as f32, target.1 as f32); frames];
    let mut averted = vec![false; frames];
    let mut saccades = Vec::new();
    if params.gaze_spread_deg <= 0.0 || frames == 0 {
        return GazePlan {
            world,
            averted,
            saccades,
        };
    }
    let duration = frames as f64 / rate;
    for (k, (a, b)) in aversions(&phrases(prosody), params.seed)
        .into_iter()
        .enumerate()
    {
        if a >= duration {
            break;
        }
        let off = aversion_offset(params.seed, k as u64, params.gaze_spread_deg);
        let to = (target.0 + off.0, target.1 + off.1);
        let amplitude = off.0.hypot(off.1);
        let d = saccade_duration(amplitude);
        // The return lands at `b`.
        let b = (b - d).max(a + d);
        for (start, from, to) in [(a, target, to), (b, to, target)] {
            saccades.push(Saccade {
                start_s: start,
                duration_s: d,
                amplitude_deg: amplitude,
            });
            let j0 = (start * rate).ceil().max(0.0) as usize;
            let j1 = (((start + d) * rate).ceil() as usize).min(frames);
            for j in j0..j1 {
                let x = min_jerk((j as f64 / rate - start) / d);
                world[j] = (
                    (from.0 + (to.0 - from.0) * x) as f32,
                    (from.1 + (to.1 - from.1) * x) as f32,
                );
                averted[j] = true;
            }
        }
        // Held between the two saccades.
        let j0 = (((a + d) * rate).ceil().max(0.0) as usize).min(frames);
        let j1 = ((b * rate).ceil() as usize).min(frames);
        for j in j0..j1 {
            world[j] = (to.0 as f32, to.1 as f32);
            averted[j] = true;
        }
    }
    GazePlan {
        world,
        averted,
        saccades,
    }
}

/// Turns world-fixed fixations `world` (yaw, pitch per frame) into eye
/// rotations in the head posed by `poses` (same frames).
pub fn hold_in_world(world: &[(f32, f32)], poses: &[Pose]) -> Vec<(f32, f32)> {
    world
        .iter()
        .zip(poses)
        .map(|((yaw, pitch), pose)| {
            (
                (yaw - pose.yaw).clamp(-EYE_RANGE_DEG, EYE_RANGE_DEG),
                (pitch + pose.pitch).clamp(-EYE_RANGE_DEG, EYE_RANGE_DEG),
            )
        })
        .collect()
}

/// The upper lids follow the eyes' pitch in the head `gaze`: looking down
/// lowers them (part of a blink, combined with any blink as 1 − (1 − a)(1 −
/// b)), looking up raises them (AU5 added).
pub fn lids_follow_gaze(weights: &mut [[f32; SHAPE_COUNT]], gaze: &[(f32, f32)]) {
    for (w, (_, pitch)) in weights.iter_mut().zip(gaze) {
        let down = (LID_DOWN_PER_DEG * -pitch).clamp(0.0, 1.0);
        let up = (LID_UP_PER_DEG * pitch).clamp(0.0, 1.0);
        for s in [Shape::BlinkL, Shape::BlinkR] {
            w[s] = 1.0 - (1.0 - w[s]) * (1.0 - down);
        }
        for s in [Shape::UpperLidRaiserL, Shape::UpperLidRaiserR] {
            w[s] = (w[s] + up).min(1.0);
        }
    }
}

/// Pearson correlation of frame-to-frame changes of `a` and `b`.
pub fn velocity_correlation(a: &[f32], b: &[f32]) -> f64 {
    let da: Vec<f64> = a.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
    let db: Vec<f64> = b.windows(2).map(|w| (w[1] - w[0]) as f64).collect();
    crate::stats::pearson(&da, &db)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eyes_counter_rotate_so_the_world_gaze_holds() {
        let n = 1200;
        let poses: Vec<Pose> = (0..n)
            .map(|j| {
                let t = j as f32 / 120.0;
                Pose::new(4.0 * (1.3 * t).sin(), 10.0 * (0.7 * t).sin(), 0.0)
            })
            .collect();
        // On the camera for the first half, averted 6 degrees after.
        let world: Vec<(f32, f32)> = (0..n)
            .map(|j| if j < n / 2 { (0.0, 0.0) } else { (6.0, -2.0) })
            .collect();
        let eyes = hold_in_world(&world, &poses);
        let head_yaw: Vec<f32> = poses.iter().map(|p| p.yaw).collect();
        let eye_yaw: Vec<f32> = eyes.iter().map(|g| g.0).collect();
        let r = velocity_correlation(&head_yaw[..n / 2], &eye_yaw[..n / 2]);
        assert!(r < -0.99, "{r}");
        // The world direction is the target again.
        for j in 0..n {
            let w = (eyes[j].0 + poses[j].yaw, eyes[j].1 - poses[j].pitch);
            assert!((w.0 - world[j].0).abs() < 1e-4 && (w.1 - world[j].1).abs() < 1e-4);
        }
        // Beyond the eyes' range they stop.
        let far = hold_in_world(&[(0.0, 0.0)], &[Pose::new(0.0, 50.0, 0.0)]);
        assert_eq!(far[0].0, -EYE_RANGE_DEG);
    }

    /// 8 s at 120 frames/s: speech (voiced, loud) in 1.0–3.5 s and 4.5–7.5 s.
    fn two_phrases() -> Prosody {
        let n = 960;
        let speaking = |j: usize| (120..420).contains(&j) || (540..900).contains(&j);
        Prosody {
            frame_rate: 120.0,
            f0_hz: (0..n)
                .map(|j| if speaking(j) { 120.0 } else { 0.0 })
                .collect(),
            energy_db: (0..n)
                .map(|j| if speaking(j) { -20.0 } else { -60.0 })
                .collect(),
            ..Default::default()
        }
    }

    #[test]
    fn saccades_follow_the_main_sequence() {
        assert!((saccade_duration(10.0) - 0.043).abs() < 1e-9);
        // Peak velocity 1.875 A / D rises with amplitude but saturates.
        let peak = |a: f64| 1.875 * a / saccade_duration(a);
        assert!(peak(5.0) < peak(10.0) && peak(10.0) < peak(20.0));
        assert!(peak(20.0) - peak(10.0) < peak(10.0) - peak(5.0));
        assert!(peak(1000.0) < 1.875 / SACCADE_S_PER_DEG);
        assert_eq!(min_jerk(0.0), 0.0);
        assert!((min_jerk(0.5) - 0.5).abs() < 1e-12 && (min_jerk(1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn aversions_come_around_utterance_starts_and_end_before_the_phrase_ends() {
        let prosody = two_phrases();
        assert_eq!(phrases(&prosody), vec![(1.0, 3.5), (4.5, 7.5)]);
        let mut starts = 0;
        for seed in 1..=20 {
            let params = FaceParams {
                seed,
                ..FaceParams::default()
            };
            let g = plan(&prosody, &params);
            for (i, s) in g.saccades.chunks(2).enumerate() {
                let (out, back) = (s[0], s[1]);
                assert!(
                    back.start_s + back.duration_s <= 7.5 - BACK_BEFORE_END_S + 1e-9,
                    "{i}"
                );
                assert!(back.start_s > out.start_s);
                let near_onset = [1.0, 4.5]
                    .iter()
                    .any(|o| (o - 1.0..o + 0.01).contains(&out.start_s));
                starts += near_onset as usize;
            }
            // Not averted at all in the last 0.3 s of each phrase.
            for end in [3.5, 7.5] {
                let j = ((end - 0.25) * 120.0) as usize;
                assert!(!g.averted[j] && g.world[j] == (0.0, 0.0), "seed {seed}");
            }
        }
        // Most utterance starts (2 per seed) began with an aversion.
        assert!(starts >= 20, "{starts} of 40");
        let none = plan(
            &prosody,
            &FaceParams {
                gaze_spread_deg: 0.0,
                ..Default::default()
            },
        );
        assert!(none.world.iter().all(|g| *g == (0.0, 0.0)) && none.saccades.is_empty());
    }

    #[test]
    fn look_at_points_give_directions_with_the_design_signs() {
        assert_eq!(LookAt::parse("camera"), Ok(LookAt::Camera));
        assert_eq!(LookAt::Camera.direction(), (0.0, 0.0));
        // To the subject's left (+X) is +yaw; above (+Y) is +pitch.
        let (yaw, pitch) = LookAt::parse("1,0,1").unwrap().direction();
        assert!((yaw - 45.0).abs() < 1e-4 && pitch.abs() < 1e-6);
        let (yaw, pitch) = LookAt::parse(" 0, -1 ,1").unwrap().direction();
        assert!(yaw.abs() < 1e-6 && (pitch + 45.0).abs() < 1e-4);
        for bad in ["", "1,2", "1,2,3,4", "a,b,c", "0,0,0", "1,NaN,1", "inf,0,1"] {
            assert!(LookAt::parse(bad).is_err(), "{bad}");
        }
        // The plan rests on the target.
        let params = FaceParams {
            look_at: LookAt::Point([1.0, 0.0, 1.0]),
            ..FaceParams::default()
        };
        let g = plan(&two_phrases(), &params);
        assert_eq!(g.world[0], LookAt::Point([1.0, 0.0, 1.0]).direction());
    }

    #[test]
    fn the_upper_lids_follow_the_eyes_pitch() {
        let mut w = [[0f32; SHAPE_COUNT]; 3];
        w[2][Shape::BlinkL] = 0.5;
        lids_follow_gaze(&mut w, &[(0.0, -30.0), (0.0, 30.0), (0.0, -30.0)]);
        assert!((w[0][Shape::BlinkL] - 0.4).abs() < 1e-6 && w[0][Shape::UpperLidRaiserL] == 0.0);
        assert!(w[1][Shape::BlinkR] == 0.0 && (w[1][Shape::UpperLidRaiserR] - 0.6).abs() < 1e-6);
        assert!((w[2][Shape::BlinkL] - 0.7).abs() < 1e-6);
    }
}
