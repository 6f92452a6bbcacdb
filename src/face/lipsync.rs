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
//!
//! The visemes also give the nine mouth shapes of Rhubarb Lip Sync (A–H and
//! X), for the animation tools that read its files.

use crate::phones::PhoneSegment;
use crate::prosody::Prosody;
use crate::stats::percentile;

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

/// The viseme classes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Viseme {
    Rest,
    /// p b m
    Bilabial,
    /// f v
    Labiodental,
    /// th dh
    Dental,
    /// w uw ow uh r er
    Rounded,
    /// aa ae ah ao aw ay oy
    Open,
    /// iy ih eh ey y
    Spread,
    /// s z sh zh ch jh
    Sibilant,
    /// t d n l k g ng hh
    Other,
}

/// A phone's viseme, targets and dominance.
struct Target {
    viseme: Viseme,
    /// `[control]`: target value 0..1.
    values: [f32; CONTROLS],
    /// Dominance of the jaw and lip-opening controls, and of the lip shape
    /// controls (rounding, spreading).
    opening_strength: f32,
    shape_strength: f32,
}

fn target(phone: &str) -> Target {
    use Viseme::*;
    // (viseme, jaw, part, pucker, funnel, stretch, press, suck, upper,
    // tongue, lower, corners, opening strength, shape strength)
    let (viseme, v, so, ss): (Viseme, [f32; CONTROLS], f32, f32) = match phone {
        "P" | "B" | "M" => (
            Bilabial,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0],
            3.0,
            0.3,
        ),
        "F" | "V" => (
            Labiodental,
            [0.08, 0.25, 0.0, 0.0, 0.0, 0.0, 0.45, 0.25, 0.0, 0.0, 0.0],
            2.0,
            1.0,
        ),
        "TH" | "DH" => (
            Dental,
            [0.15, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0],
            1.0,
            0.5,
        ),
        "W" => (
            Rounded,
            [0.1, 0.3, 0.8, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.2,
            2.0,
        ),
        "UW" => (
            Rounded,
            [0.15, 0.35, 0.7, 0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.0,
            2.0,
        ),
        "OW" => (
            Rounded,
            [0.35, 0.6, 0.45, 0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.0,
            1.5,
        ),
        "UH" => (
            Rounded,
            [0.25, 0.5, 0.35, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.0,
            1.2,
        ),
        "R" => (
            Rounded,
            [0.15, 0.4, 0.35, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.7,
            1.0,
        ),
        "ER" => (
            Rounded,
            [0.2, 0.45, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.8,
            1.0,
        ),
        "AO" => (
            Open,
            [0.5, 0.75, 0.15, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
            1.0,
            1.0,
        ),
        "OY" => (
            Open,
            [0.4, 0.65, 0.2, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
            1.0,
            1.0,
        ),
        "AA" => (
            Open,
            [0.65, 0.85, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0],
            1.0,
            0.8,
        ),
        "AE" => (
            Open,
            [0.5, 0.8, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0],
            1.0,
            0.8,
        ),
        "AH" => (
            Open,
            [0.45, 0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
            0.9,
            0.6,
        ),
        "AW" => (
            Open,
            [0.55, 0.8, 0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.15, 0.0],
            1.0,
            0.8,
        ),
        "AY" => (
            Open,
            [0.55, 0.8, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0, 0.0, 0.15, 0.0],
            1.0,
            0.8,
        ),
        "EH" => (
            Spread,
            [0.35, 0.7, 0.0, 0.0, 0.35, 0.0, 0.0, 0.0, 0.0, 0.1, 0.175],
            1.0,
            1.0,
        ),
        "EY" => (
            Spread,
            [0.3, 0.65, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.05, 0.2],
            1.0,
            1.0,
        ),
        "IH" => (
            Spread,
            [0.25, 0.6, 0.0, 0.0, 0.35, 0.0, 0.0, 0.0, 0.0, 0.0, 0.175],
            0.9,
            1.0,
        ),
        "IY" => (
            Spread,
            [0.15, 0.55, 0.0, 0.0, 0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 0.275],
            1.0,
            1.2,
        ),
        "Y" => (
            Spread,
            [0.12, 0.5, 0.0, 0.0, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.225],
            0.8,
            1.0,
        ),
        "S" | "Z" => (
            Sibilant,
            [0.05, 0.45, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.5,
            0.6,
        ),
        "SH" | "ZH" | "CH" | "JH" => (
            Sibilant,
            [0.08, 0.45, 0.2, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            1.5,
            1.2,
        ),
        "T" | "D" | "N" => (
            Other,
            [0.15, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0],
            0.5,
            0.2,
        ),
        "L" => (
            Other,
            [0.2, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.15, 0.0, 0.0],
            0.5,
            0.2,
        ),
        "K" | "G" | "NG" => (
            Other,
            [0.2, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.4,
            0.2,
        ),
        "HH" => (
            Other,
            [0.3, 0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            0.2,
            0.1,
        ),
        _ => (Rest, [0.0; CONTROLS], 0.6, 0.6),
    };
    Target {
        viseme,
        values: v,
        opening_strength: so,
        shape_strength: ss,
    }
}

/// The viseme of a Sphinx phone name.
pub fn viseme(phone: &str) -> Viseme {
    target(phone).viseme
}

/// Rhubarb Lip Sync's mouth shape for a phone: A closed (p b m), B
/// slightly open with teeth together (most consonants, ee), C open (eh,
/// ae, ah), D wide open (aa), E slightly rounded (ao, er), F puckered (uw,
/// ow, w), G teeth on the lower lip (f v), H tongue raised (l), X rest.
pub fn rhubarb_shape(phone: &str) -> char {
    match phone {
        "P" | "B" | "M" => 'A',
        "AA" | "AY" | "AW" => 'D',
        "EH" | "AE" | "AH" | "EY" | "HH" => 'C',
        "AO" | "ER" | "OY" | "UH" | "R" => 'E',
        "UW" | "OW" | "W" => 'F',
        "F" | "V" => 'G',
        "L" => 'H',
        "SIL" | "" => 'X',
        _ => 'B',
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

/// Mouth weights (name, value) per frame from the phones and the loudness.
pub fn mouth_from_phones(
    prosody: &Prosody,
    phones: &[PhoneSegment],
    gain: f32,
) -> Vec<[(&'static str, f32); 15]> {
    let frames = prosody.len();
    let fr = prosody.frame_rate;
    let top = percentile(&prosody.energy_db, 95.0);
    let floor = top - 35.0;
    let targets: Vec<Target> = phones.iter().map(|p| target(&p.phone)).collect();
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
            if tg.viseme == Viseme::Bilabial {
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
            super::animate::smooth(&x, 0.012, fr)
        })
        .collect();
    for j in 0..frames {
        let loud = ((prosody.energy_db[j] - floor) / 30.0).clamp(0.0, 1.0);
        let v = |c: Control| smoothed[c as usize][j];
        let open = 1.0 - closure[j];
        // The jaw follows the loudness within the viseme.
        let jaw = v(Control::Jaw) * (0.45 + 1.0 * loud) * open;
        let part = v(Control::Part) * (0.75 + 0.4 * loud) * open;
        let g = gain;
        out.push([
            ("AU26_JawDrop", g * jaw),
            ("AU25_LipsPart", g * part),
            ("AU18_LipPucker", g * v(Control::Pucker)),
            ("AU22_LipFunneler", g * v(Control::Funnel)),
            ("AU20_LipStretcher_L", g * v(Control::Stretch)),
            ("AU20_LipStretcher_R", g * v(Control::Stretch)),
            (
                "AU24_LipPressor",
                g * v(Control::Press).max(0.35 * closure[j]),
            ),
            ("AU28_LipSuck", g * v(Control::Suck)),
            ("AU10_UpperLipRaiser_L", g * v(Control::UpperRaise)),
            ("AU10_UpperLipRaiser_R", g * v(Control::UpperRaise)),
            ("AU19_TongueShow", g * v(Control::Tongue) * open),
            ("AU16_LowerLipDepressor_L", g * v(Control::LowerDown) * open),
            ("AU16_LowerLipDepressor_R", g * v(Control::LowerDown) * open),
            ("AU12_LipCornerPuller_L", g * v(Control::Corners)),
            ("AU12_LipCornerPuller_R", g * v(Control::Corners)),
        ]);
    }
    out
}

/// Rhubarb-style mouth cues: (start s, end s, shape) with neighbouring
/// equal shapes merged.
pub fn mouth_cues(phones: &[PhoneSegment]) -> Vec<(f64, f64, char)> {
    merge_equal(
        phones
            .iter()
            .map(|p| (p.start, p.end, rhubarb_shape(&p.phone)))
            .collect(),
    )
}

/// Rhubarb-style mouth cues from loudness alone, for recordings that are
/// not speech: the loudness mouth's jaw opening in four steps (X, B, C,
/// D), no shape held under 50 ms.
pub fn loudness_cues(prosody: &Prosody) -> Vec<(f64, f64, char)> {
    let fr = prosody.frame_rate;
    let shape = |jaw: f32| match jaw {
        j if j < 0.03 => 'X',
        j if j < 0.15 => 'B',
        j if j < 0.4 => 'C',
        _ => 'D',
    };
    let mut frames: Vec<(f64, f64, char)> = Vec::new();
    for (j, m) in super::animate::mouth_from_loudness(prosody, 1.0)
        .iter()
        .enumerate()
    {
        frames.push((j as f64 / fr, (j + 1) as f64 / fr, shape(m[0].1)));
    }
    let mut out: Vec<(f64, f64, char)> = Vec::new();
    for cue in merge_equal(frames) {
        match out.last_mut() {
            Some(last) if cue.1 - cue.0 < 0.05 => last.1 = cue.1,
            _ => out.push(cue),
        }
    }
    merge_equal(out)
}

fn merge_equal(cues: Vec<(f64, f64, char)>) -> Vec<(f64, f64, char)> {
    let mut out: Vec<(f64, f64, char)> = Vec::new();
    for cue in cues {
        match out.last_mut() {
            Some(last) if last.2 == cue.2 => last.1 = cue.1,
            _ => out.push(cue),
        }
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

    fn value(m: &[(&'static str, f32)], name: &str) -> f32 {
        m.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, v)| *v)
    }

    #[test]
    fn bilabials_close_the_lips_and_vowels_open_them() {
        // "ma ma": M AA M AA, with short 40 ms bilabials.
        let phones = [
            PhoneSegment::new("SIL", 0.0, 0.2),
            PhoneSegment::new("M", 0.2, 0.24),
            PhoneSegment::new("AA", 0.24, 0.44),
            PhoneSegment::new("M", 0.44, 0.48),
            PhoneSegment::new("AA", 0.48, 0.7),
            PhoneSegment::new("SIL", 0.7, 1.0),
        ];
        let m = mouth_from_phones(&prosody(1.0), &phones, 1.0);
        let at = |t: f64| &m[(t * 120.0).round() as usize];
        for t in [0.22, 0.46] {
            assert_eq!(value(at(t), "AU25_LipsPart"), 0.0, "lips at {t}");
            assert!(value(at(t), "AU26_JawDrop") < 0.01);
            assert!(value(at(t), "AU24_LipPressor") > 0.3);
        }
        for t in [0.34, 0.6] {
            assert!(value(at(t), "AU25_LipsPart") > 0.5, "vowel at {t}");
            assert!(value(at(t), "AU26_JawDrop") > 0.4);
        }
        assert!(value(at(0.9), "AU26_JawDrop") < 0.05);
    }

    #[test]
    fn rounding_is_anticipated_and_hidden_consonants_take_their_neighbours() {
        // "s k uw": the lips round during the k before the rounded vowel.
        let phones = [
            PhoneSegment::new("SIL", 0.0, 0.2),
            PhoneSegment::new("S", 0.2, 0.3),
            PhoneSegment::new("K", 0.3, 0.36),
            PhoneSegment::new("UW", 0.36, 0.6),
            PhoneSegment::new("SIL", 0.6, 1.0),
        ];
        let m = mouth_from_phones(&prosody(1.0), &phones, 1.0);
        let pucker = |t: f64| value(&m[(t * 120.0).round() as usize], "AU18_LipPucker");
        assert!(pucker(0.33) > 0.3, "{}", pucker(0.33));
        assert!(pucker(0.33) > 2.0 * pucker(0.22));
        assert!(pucker(0.5) > 0.6);
    }

    #[test]
    fn rhubarb_cues_merge_equal_neighbours() {
        let phones = [
            PhoneSegment::new("SIL", 0.0, 0.1),
            PhoneSegment::new("P", 0.1, 0.15),
            PhoneSegment::new("B", 0.15, 0.2),
            PhoneSegment::new("AA", 0.2, 0.3),
            PhoneSegment::new("F", 0.3, 0.4),
        ];
        assert_eq!(
            mouth_cues(&phones),
            [
                (0.0, 0.1, 'X'),
                (0.1, 0.2, 'A'),
                (0.2, 0.3, 'D'),
                (0.3, 0.4, 'G')
            ]
        );
        assert_eq!(viseme("UW"), Viseme::Rounded);
    }
}
