//! Capture types and their calibration: the training takes come from
//! optical motion capture (BVH, TRC), from 3D face trackers fitted to video
//! (track CSV) and from phone depth capture (Live Link Face), and these do
//! not measure the same head the same way. Video fits nod little and tilt
//! much (pitch is the angle a monocular fit sees worst) and carry the
//! tracker's frame-to-frame noise; optical capture is the reference.
//!
//! At training, each capture type gets a gain on the axis it is known to
//! mis-measure (for video fits, pitch) that gives it the optical capture's
//! balance against the axis every tracker measures well (roll, a rotation
//! in the image plane); the other axes stay as recorded, since how much a
//! speaker turns or tilts is the speaker's and one optical take cannot tell
//! a speaker's habit from a tracker's error. Each type also gets a
//! zero-phase low-pass whose cutoff makes its
//! share of motion above [`HIGH_PASS_HZ`] no larger than the optical
//! capture's. The motion library stays as recorded; the calibration is
//! stored beside it and applied when windows are drawn (`units`), so it can
//! be shown (`info --model`) and measured (`eval`).

use serde::{Deserialize, Serialize};

/// How a take's head motion was measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Capture {
    /// Markers and cameras (BVH, TRC): the reference.
    Optical,
    /// A 3D face model fitted to video frames (track CSV).
    Video,
    /// A phone's depth camera (Live Link Face).
    Phone,
    /// Not recorded (models written before capture types existed).
    #[default]
    Unknown,
}

impl Capture {
    pub const ALL: [Capture; 4] = [
        Capture::Optical,
        Capture::Video,
        Capture::Phone,
        Capture::Unknown,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Capture::Optical => "optical",
            Capture::Video => "video",
            Capture::Phone => "phone",
            Capture::Unknown => "unknown",
        }
    }
}

/// Motion above this frequency is what trackers add and joins must not.
pub const HIGH_PASS_HZ: f64 = 3.0;

/// Low-pass cutoffs tried for a capture type, Hz, from the gentlest.
const CUTOFFS_HZ: [f64; 6] = [6.0, 4.5, 3.5, 3.0, 2.5, 2.0];

/// Gains are kept within this range, so one odd take cannot blow an axis
/// up or flatten it.
const GAIN_RANGE: (f64, f64) = (0.5, 2.0);

/// Roll, the axis the balance is measured against: a rotation in the image
/// plane, which a fit to monocular video sees directly.
const REFERENCE_AXIS: usize = 2;

/// The axes (pitch, yaw, roll) a capture type is known to mis-measure, and
/// so gets a gain for. A face model fitted to monocular video sees pitch
/// worst (a nod foreshortens the face along the camera's axis, and the fit
/// trades that against face shape and expression; head-pose benchmarks
/// such as BIWI show pitch errors above roll's), while yaw shows in the
/// face's left-right asymmetry and roll in the image plane. A phone's depth
/// camera measures the face in 3D, and optical capture is the reference:
/// no gains.
fn mismeasured_axes(capture: Capture) -> [bool; 3] {
    match capture {
        Capture::Video => [true, false, false],
        _ => [false; 3],
    }
}

/// The calibration of one capture type, measured on the training takes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaptureCalibration {
    pub capture: Capture,
    /// Seconds of training motion of this type.
    pub seconds: f64,
    /// Per-axis spread (pitch, yaw, roll; standard deviation about each
    /// utterance's mean, degrees) as recorded.
    pub spread_deg: [f64; 3],
    /// Root mean square of the angles high-passed at [`HIGH_PASS_HZ`], as
    /// recorded and after the low-pass, degrees.
    pub high_pass_rms_deg: f64,
    pub high_pass_rms_filtered_deg: f64,
    /// Per-axis gains applied to the motion about each utterance's mean (1
    /// on the axes the type measures well).
    pub gains: [f64; 3],
    /// Cutoff of the zero-phase low-pass, Hz (`None`: not filtered).
    pub low_pass_hz: Option<f64>,
}

/// One utterance's angles at `rate` frames/s, as (capture, pitch/yaw/roll
/// rows) for [`calibrate`].
pub struct CaptureMotion<'a> {
    pub capture: Capture,
    pub angles: &'a [[f32; 3]],
}

/// Per-axis spread about the mean, pooled over utterances: sqrt of the mean
/// squared deviation from each one's own mean.
fn pooled_spread<'a>(units: impl Iterator<Item = &'a [[f32; 3]]>) -> ([f64; 3], usize) {
    let mut sum = [0f64; 3];
    let mut n = 0usize;
    for u in units {
        if u.is_empty() {
            continue;
        }
        for (a, s) in sum.iter_mut().enumerate() {
            let m = u.iter().map(|f| f[a] as f64).sum::<f64>() / u.len() as f64;
            *s += u.iter().map(|f| (f[a] as f64 - m).powi(2)).sum::<f64>();
        }
        n += u.len();
    }
    (sum.map(|s| (s / n.max(1) as f64).sqrt()), n)
}

/// RMS of every axis of `units` high-passed at [`HIGH_PASS_HZ`], degrees,
/// each utterance low-passed at `low_pass` first when given.
pub fn high_pass_rms<'a>(
    units: impl Iterator<Item = &'a [[f32; 3]]>,
    rate: f64,
    low_pass: Option<f64>,
) -> f64 {
    let (mut sum, mut n) = (0f64, 0usize);
    for u in units {
        for a in 0..3 {
            let mut x: Vec<f64> = u.iter().map(|f| f[a] as f64).collect();
            if let Some(c) = low_pass {
                x = filtfilt(&x, Biquad::low_pass(rate, c));
            }
            let h = filtfilt(&x, Biquad::high_pass(rate, HIGH_PASS_HZ));
            sum += h.iter().map(|v| v * v).sum::<f64>();
            n += h.len();
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

/// The calibration of every capture type present in `units` (angles at
/// `rate`): on each axis the type mis-measures, the gain that gives it the
/// optical capture's balance against roll, and the gentlest low-pass that
/// brings its high-passed RMS, relative to its spread, down to the optical
/// capture's. Without optical takes, every type keeps gains of 1 and is not
/// filtered.
pub fn calibrate(units: &[CaptureMotion], rate: f64) -> Vec<CaptureCalibration> {
    let of = |c: Capture| {
        units
            .iter()
            .filter(move |u| u.capture == c)
            .map(|u| u.angles)
    };
    let rms3 = |s: &[f64; 3]| ((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / 3.0).sqrt();
    let (optical, optical_frames) = pooled_spread(of(Capture::Optical));
    let reference = (optical_frames > 0).then(|| {
        let hf = high_pass_rms(of(Capture::Optical), rate, None);
        (optical, hf / rms3(&optical).max(1e-9))
    });
    let mut out = Vec::new();
    for capture in Capture::ALL {
        let (spread, frames) = pooled_spread(of(capture));
        if frames == 0 {
            continue;
        }
        let hf = high_pass_rms(of(capture), rate, None);
        let (gains, low_pass) = match reference {
            Some((balance, hf_share)) if capture != Capture::Optical => {
                let total = rms3(&spread);
                let r = REFERENCE_AXIS;
                let mismeasured = mismeasured_axes(capture);
                let gains = std::array::from_fn(|a| {
                    if !mismeasured[a] {
                        return 1.0;
                    }
                    let want = balance[a] / balance[r].max(1e-9) * spread[r];
                    (want / spread[a].max(1e-9)).clamp(GAIN_RANGE.0, GAIN_RANGE.1)
                });
                let limit = hf_share * total;
                let low_pass = if hf <= limit {
                    None
                } else {
                    CUTOFFS_HZ
                        .iter()
                        .copied()
                        .find(|&c| high_pass_rms(of(capture), rate, Some(c)) <= limit)
                        .or(CUTOFFS_HZ.last().copied())
                };
                (gains, low_pass)
            }
            _ => ([1.0; 3], None),
        };
        out.push(CaptureCalibration {
            capture,
            seconds: frames as f64 / rate,
            spread_deg: spread,
            high_pass_rms_deg: hf,
            high_pass_rms_filtered_deg: match low_pass {
                Some(c) => high_pass_rms(of(capture), rate, Some(c)),
                None => hf,
            },
            gains,
            low_pass_hz: low_pass,
        });
    }
    out
}

/// A second-order Butterworth section (RBJ cookbook, Q = 1/√2).
#[derive(Clone, Copy, Debug)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn new(rate: f64, cutoff: f64, high: bool) -> Biquad {
        let w = 2.0 * std::f64::consts::PI * (cutoff / rate).min(0.49);
        let alpha = w.sin() / std::f64::consts::SQRT_2;
        let cos = w.cos();
        let a0 = 1.0 + alpha;
        let b = if high {
            [(1.0 + cos) / 2.0, -(1.0 + cos), (1.0 + cos) / 2.0]
        } else {
            [(1.0 - cos) / 2.0, 1.0 - cos, (1.0 - cos) / 2.0]
        };
        Biquad {
            b: b.map(|v| v / a0),
            a: [-2.0 * cos / a0, (1.0 - alpha) / a0],
        }
    }

    pub fn low_pass(rate: f64, cutoff: f64) -> Biquad {
        Biquad::new(rate, cutoff, false)
    }

    pub fn high_pass(rate: f64, cutoff: f64) -> Biquad {
        Biquad::new(rate, cutoff, true)
    }

    /// One pass, started at rest on the first value (so a constant passes
    /// through a low-pass unchanged and a high-pass gives zeros).
    fn run(&self, x: &[f64]) -> Vec<f64> {
        let Some(&first) = x.first() else {
            return Vec::new();
        };
        let dc = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
        let (mut x1, mut x2, mut y1, mut y2) = (first, first, first * dc, first * dc);
        x.iter()
            .map(|&v| {
                let y = self.b[0] * v + self.b[1] * x1 + self.b[2] * x2
                    - self.a[0] * y1
                    - self.a[1] * y2;
                (x2, x1, y2, y1) = (x1, v, y1, y);
                y
            })
            .collect()
    }
}

/// Zero-phase filtering: forward, then backward (the magnitude response
/// squared, no delay).
pub fn filtfilt(x: &[f64], f: Biquad) -> Vec<f64> {
    let mut y = f.run(x);
    y.reverse();
    let mut z = f.run(&y);
    z.reverse();
    z
}

/// `angles` (one utterance's frames at `rate`) with the calibration of its
/// capture applied: low-passed, then scaled per axis about the utterance's
/// mean.
pub fn apply(angles: &mut [[f32; 3]], rate: f64, cal: &CaptureCalibration) {
    if angles.is_empty() {
        return;
    }
    for a in 0..3 {
        let mut x: Vec<f64> = angles.iter().map(|f| f[a] as f64).collect();
        if let Some(c) = cal.low_pass_hz {
            x = filtfilt(&x, Biquad::low_pass(rate, c));
        }
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        for (f, v) in angles.iter_mut().zip(x) {
            f[a] = (mean + (v - mean) * cal.gains[a]) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(rate: f64, hz: f64, amp: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| amp * (2.0 * std::f64::consts::PI * hz * i as f64 / rate).sin())
            .collect()
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    #[test]
    fn butterworth_passes_below_and_stops_above_the_cutoff_without_delay() {
        let rate = 30.0;
        let slow = sine(rate, 0.5, 1.0, 600);
        let fast = sine(rate, 8.0, 1.0, 600);
        let lp = Biquad::low_pass(rate, 3.0);
        let kept = filtfilt(&slow, lp);
        // Interior only: the edges settle.
        assert!((rms(&kept[60..540]) / rms(&slow[60..540]) - 1.0).abs() < 0.02);
        // Zero phase: the peak stays where it was.
        // One period of the 0.5 Hz sine.
        let peak = |x: &[f64]| (240..300).max_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap();
        assert_eq!(peak(&kept), peak(&slow));
        assert!(rms(&filtfilt(&fast, lp)[60..540]) < 0.1);
        let hp = Biquad::high_pass(rate, 3.0);
        assert!(rms(&filtfilt(&slow, hp)[60..540]) < 0.02);
        assert!(rms(&filtfilt(&fast, hp)[60..540]) > 0.9 * rms(&fast[60..540]));
        // A constant passes a low-pass unchanged.
        let flat = filtfilt(&[2.5; 50], lp);
        assert!(flat.iter().all(|v| (v - 2.5).abs() < 1e-9));
    }

    #[test]
    fn video_fits_get_the_optical_balance_and_lose_their_jitter() {
        let rate = 30.0;
        let frames = |pitch: f64, roll: f64, jitter: f64| -> Vec<[f32; 3]> {
            let (p, y, r) = (
                sine(rate, 0.7, pitch, 900),
                sine(rate, 0.3, 4.0, 900),
                sine(rate, 0.5, roll, 900),
            );
            let j = sine(rate, 9.0, jitter, 900);
            (0..900)
                .map(|i| [(p[i] + j[i]) as f32, y[i] as f32, (r[i] - j[i]) as f32])
                .collect()
        };
        // Optical nods as much as it tilts; the video fit tilts twice as
        // much as it nods, with 9 Hz tracker noise.
        let optical = frames(3.0, 3.0, 0.0);
        let video = frames(1.5, 3.0, 0.5);
        let cal = calibrate(
            &[
                CaptureMotion {
                    capture: Capture::Optical,
                    angles: &optical,
                },
                CaptureMotion {
                    capture: Capture::Video,
                    angles: &video,
                },
            ],
            rate,
        );
        assert_eq!(cal.len(), 2);
        assert_eq!(cal[0].gains, [1.0; 3]);
        assert_eq!(cal[0].low_pass_hz, None);
        let v = &cal[1];
        assert_eq!(v.capture, Capture::Video);
        // Pitch is raised to the optical pitch/roll balance; yaw and roll,
        // which a video fit measures well, stay as recorded.
        assert!((v.gains[0] - 2.0).abs() < 0.1, "{:?}", v.gains);
        assert_eq!((v.gains[1], v.gains[2]), (1.0, 1.0));
        assert!(v.low_pass_hz.is_some());
        assert!(
            v.high_pass_rms_filtered_deg < 0.3 * v.high_pass_rms_deg,
            "{v:?}"
        );
        let mut applied = video.clone();
        apply(&mut applied, rate, v);
        let (after, _) = pooled_spread(std::iter::once(applied.as_slice()));
        assert!((after[0] / after[2] - 1.0).abs() < 0.15, "{after:?}");
        // A phone's depth camera keeps its balance (its jitter still goes).
        let phone = calibrate(
            &[
                CaptureMotion {
                    capture: Capture::Optical,
                    angles: &optical,
                },
                CaptureMotion {
                    capture: Capture::Phone,
                    angles: &video,
                },
            ],
            rate,
        );
        assert_eq!(phone[1].gains, [1.0; 3]);
        assert!(phone[1].low_pass_hz.is_some());
        // Without an optical reference nothing changes.
        let alone = calibrate(
            &[CaptureMotion {
                capture: Capture::Video,
                angles: &video,
            }],
            rate,
        );
        assert_eq!(alone[0].gains, [1.0; 3]);
        assert_eq!(alone[0].low_pass_hz, None);
    }
}
