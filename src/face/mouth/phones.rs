//! Lip sync from phones: each phone's viseme sets targets for the mouth's
//! controls, blended over time by dominance functions (Cohen and Massaro
//! 1993): a phone pulls each control towards its target with a strength
//! (its dominance) that is highest inside the phone and falls off
//! exponentially before it (anticipation, slower) and after it (carry-over,
//! faster). A phone whose shape is hidden (k, g, h, t) has low dominance
//! and takes its neighbours' shapes; lip rounding spreads further than
//! jaw opening, as it does in real speech. The jaw keeps following the
//! loudness within a viseme, and the bilabials (p, b, m) always close the
//! lips: the blended lip opening is multiplied down to zero over each
//! bilabial phone, with 25 ms cosine ramps either side.

use crate::phones::{Phone, PhoneSegment, Viseme};
use crate::prosody::Prosody;
use crate::shapes::Shape;
use crate::stats::smooth_zero_phase;

/// The mouth controls a viseme sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Control {
    Jaw,
    Part,
    Pucker,
    Funnel,
    Stretch,
    Press,
    Suck,
    UpperRaise,
    Tongue,
    LowerDown,
    /// Lip corners pulled back, a little, on spread vowels.
    Corners,
}

const CONTROLS: usize = 11;

/// A phone's targets and dominance.
struct Target {
    /// `[control]`: target value 0..1.
    values: [f32; CONTROLS],
    /// Dominance of the jaw and lip-opening controls, and of the lip shape
    /// controls (rounding, spreading).
    opening_strength: f32,
    shape_strength: f32,
}

fn target(phone: Phone) -> Target {
    use Phone::*;
    // The vowels are set to read apart on the bundled head
    // (tests/vowels.rs measures the rendered opening): open AA (the most
    // jaw, the lower lip down), mid AH and EH (EH spread), a narrow, wide
    // IY, and a small rounded UW.
    // (jaw, part, pucker, funnel, stretch, press, suck, upper,
    // tongue, lower, corners, opening strength, shape strength)
    let (v, so, ss): ([f32; CONTROLS], f32, f32) = match phone {
        // The closure itself comes from the multiplier over the phone (see
        // the module notes), so the bilabials' pull on the opening stays
        // moderate: a strong one held the vowel of "Mom" half shut.
        P | B | M => (
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.2,
            0.3,
        ),
        F | V => (
            [0.08, 0.25, 0.0, 0.0, 0.0, 0.0, 0.45, 0.25, 0.0, 0.0, 0.0],
            2.0,
            1.0,
        ),
        Th | Dh => (
            [0.15, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0],
            1.0,
            0.5,
        ),
        W => (
            [0.1, 0.3, 0.8, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.2,
            2.0,
        ),
        Uw => (
            [0.1, 0.3, 0.85, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.0,
            2.0,
        ),
        Ow => (
            [0.35, 0.6, 0.45, 0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.0,
            1.5,
        ),
        Uh => (
            [0.25, 0.5, 0.35, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.0,
            1.2,
        ),
        R => (
            [0.15, 0.4, 0.35, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.7,
            1.0,
        ),
        Er => (
            [0.2, 0.45, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.8,
            1.0,
        ),
        Ao => (
            [0.5, 0.75, 0.15, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
            1.0,
            1.0,
        ),
        Oy => (
            [0.4, 0.65, 0.2, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
            1.0,
            1.0,
        ),
        Aa => (
            [0.65, 0.85, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0],
            1.0,
            0.8,
        ),
        Ae => (
            [0.5, 0.8, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0],
            1.0,
            0.8,
        ),
        Ah => (
            [0.32, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
            0.9,
            0.6,
        ),
        Aw => (
            [0.55, 0.8, 0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.15, 0.0],
            1.0,
            0.8,
        ),
        Ay => (
            [0.55, 0.8, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0, 0.0, 0.15, 0.0],
            1.0,
            0.8,
        ),
        Eh => (
            [0.3, 0.65, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.1, 0.2],
            1.0,
            1.0,
        ),
        Ey => (
            [0.3, 0.65, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.05, 0.2],
            1.0,
            1.0,
        ),
        Ih => (
            [0.2, 0.55, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2],
            0.9,
            1.0,
        ),
        Iy => (
            [0.08, 0.45, 0.0, 0.0, 0.65, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3],
            1.0,
            1.2,
        ),
        Y => (
            [0.12, 0.5, 0.0, 0.0, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.225],
            0.8,
            1.0,
        ),
        S | Z => (
            [0.05, 0.45, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.5,
            0.6,
        ),
        Sh | Zh | Ch | Jh => (
            [0.08, 0.45, 0.2, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.5,
            1.2,
        ),
        T | D | N => (
            [0.15, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0],
            0.5,
            0.2,
        ),
        L => (
            [0.2, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.15, 0.0, 0.0],
            0.5,
            0.2,
        ),
        K | G | Ng => (
            [0.2, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.4,
            0.2,
        ),
        Hh => (
            [0.3, 0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.2,
            0.1,
        ),
        Sil => ([0.0; CONTROLS], 0.6, 0.6),
    };
    Target {
        values: v,
        opening_strength: so,
        shape_strength: ss,
    }
}

/// Lip-shape controls (rounding, spreading) spread further in time than
/// the opening controls.
fn control_is_shape(c: usize) -> bool {
    [
        Control::Pucker,
        Control::Funnel,
        Control::Stretch,
        Control::Corners,
    ]
    .iter()
    .any(|k| *k as usize == c)
}

/// Dominance fall-off, seconds: before a phone (anticipation) and after it
/// (carry-over); lip shape spreads further than the opening.
const ANTICIPATION_S: [f64; 2] = [0.045, 0.09];
const CARRY_OVER_S: [f64; 2] = [0.03, 0.06];
/// Reach of a phone's influence, seconds (beyond it the dominance is < 1 %).
const REACH_S: f64 = 0.45;
/// Ramp of the bilabial closure either side of the phone, seconds.
const CLOSURE_RAMP_S: f64 = 0.025;

/// Mouth weights per frame from the phones and the loudness, scaled by
/// `gain`.
pub fn mouth(prosody: &Prosody, phones: &[PhoneSegment], gain: f32) -> Vec<[(Shape, f32); 15]> {
    let frames = prosody.len();
    let fr = prosody.frame_rate;
    let loudness = super::loudness(prosody);
    let targets: Vec<Target> = phones.iter().map(|p| target(p.phone)).collect();
    let mut first = 0usize;
    let mut out = Vec::with_capacity(frames);
    let mut values = vec![[0f32; CONTROLS]; frames];
    let mut closure = vec![0f32; frames];
    for (j, slot) in values.iter_mut().enumerate() {
        let t = j as f64 / fr;
        while first < phones.len() && phones[first].end + REACH_S < t {
            first += 1;
        }
        let mut num = [0f64; CONTROLS];
        let mut den = [0f64; CONTROLS];
        for (seg, tg) in phones[first..].iter().zip(&targets[first..]) {
            if seg.start - REACH_S > t {
                break;
            }
            let before = (seg.start - t).max(0.0);
            let after = (t - seg.end).max(0.0);
            for c in 0..CONTROLS {
                let kind = control_is_shape(c) as usize;
                let strength = if kind == 1 {
                    tg.shape_strength
                } else {
                    tg.opening_strength
                } as f64;
                let d =
                    strength * (-before / ANTICIPATION_S[kind] - after / CARRY_OVER_S[kind]).exp();
                num[c] += d * tg.values[c] as f64;
                den[c] += d;
            }
            if seg.phone.viseme() == Viseme::Bilabial {
                let gap = before.max(after);
                let c = if gap <= 0.0 {
                    1.0
                } else if gap < CLOSURE_RAMP_S {
                    0.5 * (1.0 + (std::f64::consts::PI * gap / CLOSURE_RAMP_S).cos())
                } else {
                    0.0
                };
                closure[j] = closure[j].max(c as f32);
            }
        }
        for c in 0..CONTROLS {
            slot[c] = if den[c] > 0.0 {
                (num[c] / den[c]) as f32
            } else {
                0.0
            };
        }
    }
    // Light zero-phase smoothing for continuity between frames.
    let smoothed: Vec<Vec<f32>> = (0..CONTROLS)
        .map(|c| {
            let x: Vec<f32> = values.iter().map(|v| v[c]).collect();
            smooth_zero_phase(&x, 0.012, fr)
        })
        .collect();
    for j in 0..frames {
        let loud = loudness[j];
        let v = |c: Control| smoothed[c as usize][j];
        let open = 1.0 - closure[j];
        // The jaw follows the loudness within the viseme.
        let jaw = v(Control::Jaw) * (0.45 + 1.0 * loud) * open;
        let part = v(Control::Part) * (0.75 + 0.4 * loud) * open;
        let g = gain;
        out.push([
            (Shape::JawDrop, g * jaw),
            (Shape::LipsPart, g * part),
            (Shape::LipPucker, g * v(Control::Pucker)),
            (Shape::LipFunneler, g * v(Control::Funnel)),
            (Shape::LipStretcherL, g * v(Control::Stretch)),
            (Shape::LipStretcherR, g * v(Control::Stretch)),
            (
                Shape::LipPressor,
                g * v(Control::Press).max(0.35 * closure[j]),
            ),
            (Shape::LipSuck, g * v(Control::Suck)),
            (Shape::UpperLipRaiserL, g * v(Control::UpperRaise)),
            (Shape::UpperLipRaiserR, g * v(Control::UpperRaise)),
            (Shape::TongueShow, g * v(Control::Tongue) * open),
            (Shape::LowerLipDepressorL, g * v(Control::LowerDown) * open),
            (Shape::LowerLipDepressorR, g * v(Control::LowerDown) * open),
            (Shape::LipCornerPullerL, g * v(Control::Corners)),
            (Shape::LipCornerPullerR, g * v(Control::Corners)),
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prosody(seconds: f64) -> Prosody {
        let n = (seconds * 120.0) as usize;
        Prosody {
            frame_rate: 120.0,
            f0_hz: vec![120.0; n],
            energy_db: vec![-20.0; n],
            ..Default::default()
        }
    }

    fn value(m: &[(Shape, f32)], shape: Shape) -> f32 {
        m.iter().find(|(s, _)| *s == shape).map_or(0.0, |(_, v)| *v)
    }

    #[test]
    fn bilabials_close_the_lips_and_vowels_open_them() {
        // "ma ma": M AA M AA, with short 40 ms bilabials.
        let phones = [
            PhoneSegment::new(Phone::Sil, 0.0, 0.2),
            PhoneSegment::new(Phone::M, 0.2, 0.24),
            PhoneSegment::new(Phone::Aa, 0.24, 0.44),
            PhoneSegment::new(Phone::M, 0.44, 0.48),
            PhoneSegment::new(Phone::Aa, 0.48, 0.7),
            PhoneSegment::new(Phone::Sil, 0.7, 1.0),
        ];
        let m = mouth(&prosody(1.0), &phones, 1.0);
        let at = |t: f64| &m[(t * 120.0).round() as usize];
        for t in [0.22, 0.46] {
            assert_eq!(value(at(t), Shape::LipsPart), 0.0, "lips at {t}");
            assert!(value(at(t), Shape::JawDrop) < 0.01);
            assert!(value(at(t), Shape::LipPressor) > 0.3);
        }
        for t in [0.34, 0.6] {
            assert!(value(at(t), Shape::LipsPart) > 0.5, "vowel at {t}");
            assert!(value(at(t), Shape::JawDrop) > 0.4);
        }
        assert!(value(at(0.9), Shape::JawDrop) < 0.05);
    }

    #[test]
    fn rounding_is_anticipated_and_hidden_consonants_take_their_neighbours() {
        // "s k uw": the lips round during the k before the rounded vowel.
        let phones = [
            PhoneSegment::new(Phone::Sil, 0.0, 0.2),
            PhoneSegment::new(Phone::S, 0.2, 0.3),
            PhoneSegment::new(Phone::K, 0.3, 0.36),
            PhoneSegment::new(Phone::Uw, 0.36, 0.6),
            PhoneSegment::new(Phone::Sil, 0.6, 1.0),
        ];
        let m = mouth(&prosody(1.0), &phones, 1.0);
        let pucker = |t: f64| value(&m[(t * 120.0).round() as usize], Shape::LipPucker);
        assert!(pucker(0.33) > 0.3, "{}", pucker(0.33));
        assert!(pucker(0.33) > 2.0 * pucker(0.22));
        assert!(pucker(0.5) > 0.6);
    }
}
