//! Rhubarb Lip Sync mouth cues for 2D tools: the nine mouth shapes A–H and X
//! over time, from the phones (each phone's [`Phone::rhubarb`] shape) or,
//! for recordings that are not speech, from the loudness mouth's jaw.

#[cfg(doc)]
use crate::phones::Phone;
use crate::phones::PhoneSegment;
use crate::prosody::Prosody;
use crate::shapes::Shape;

/// Rhubarb-style mouth cues: (start s, end s, shape) with neighbouring
/// equal shapes merged.
pub fn mouth_cues(phones: &[PhoneSegment]) -> Vec<(f64, f64, char)> {
    merge_equal(
        phones
            .iter()
            .map(|p| (p.start, p.end, p.phone.rhubarb()))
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
    for (j, m) in super::loudness::mouth(prosody, 1.0).iter().enumerate() {
        let jaw = m
            .iter()
            .find(|(s, _)| *s == Shape::JawDrop)
            .map_or(0.0, |(_, v)| *v);
        frames.push((j as f64 / fr, (j + 1) as f64 / fr, shape(jaw)));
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
    use crate::phones::Phone;

    #[test]
    fn rhubarb_cues_merge_equal_neighbours() {
        let phones = [
            PhoneSegment::new(Phone::Sil, 0.0, 0.1),
            PhoneSegment::new(Phone::P, 0.1, 0.15),
            PhoneSegment::new(Phone::B, 0.15, 0.2),
            PhoneSegment::new(Phone::Aa, 0.2, 0.3),
            PhoneSegment::new(Phone::F, 0.3, 0.4),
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
    }
}
