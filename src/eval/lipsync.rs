//! Lip-sync scores: whether the lips close where speech has p, b or m and
//! stay open in vowels, and the phone recogniser's error rate.
//!
//! Lips count as shut in a frame when both `AU25_LipsPart` and
//! `AU26_JawDrop` are at most [`SHUT`] (the bundled head then shows the
//! lips meeting).

use crate::phones::PhoneSegment;
use crate::shapes::{shape_index, SHAPE_COUNT};

/// Lips-part and jaw-drop weight at or below which the lips are shut.
pub const SHUT: f32 = 0.05;

/// Whether the lips are shut in each frame.
pub fn lips_shut(weights: &[[f32; SHAPE_COUNT]]) -> Vec<bool> {
    let part = shape_index("AU25_LipsPart").unwrap_or(0);
    let jaw = shape_index("AU26_JawDrop").unwrap_or(0);
    weights
        .iter()
        .map(|w| w[part] <= SHUT && w[jaw] <= SHUT)
        .collect()
}

fn is_bilabial(p: &str) -> bool {
    matches!(p, "P" | "B" | "M")
}

/// Counts over the reference phones.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClosureCounts {
    pub bilabials: usize,
    /// Bilabials with the lips shut in at least one frame inside them.
    pub bilabials_closed: usize,
    pub vowels: usize,
    /// Vowels with the lips shut at their midpoint.
    pub vowels_shut: usize,
}

impl ClosureCounts {
    pub fn add(&mut self, o: &ClosureCounts) {
        self.bilabials += o.bilabials;
        self.bilabials_closed += o.bilabials_closed;
        self.vowels += o.vowels;
        self.vowels_shut += o.vowels_shut;
    }

    pub fn bilabial_pct(&self) -> f64 {
        100.0 * self.bilabials_closed as f64 / self.bilabials.max(1) as f64
    }

    pub fn vowel_shut_pct(&self) -> f64 {
        100.0 * self.vowels_shut as f64 / self.vowels.max(1) as f64
    }
}

/// Closure of `shut` (frames at `rate`) over the `reference` phones.
pub fn closure_counts(reference: &[PhoneSegment], shut: &[bool], rate: f64) -> ClosureCounts {
    let frame = |t: f64| ((t * rate).round().max(0.0) as usize).min(shut.len().saturating_sub(1));
    let mut c = ClosureCounts::default();
    if shut.is_empty() {
        return c;
    }
    for p in reference {
        if is_bilabial(&p.phone) {
            c.bilabials += 1;
            let (a, b) = (frame(p.start), frame(p.end));
            if (a..=b.max(a)).any(|j| shut[j]) {
                c.bilabials_closed += 1;
            }
        } else if crate::phones::is_vowel(&p.phone) {
            c.vowels += 1;
            if shut[frame(0.5 * (p.start + p.end))] {
                c.vowels_shut += 1;
            }
        }
    }
    c
}

/// Phone error rate, %: edit distance (substitutions, insertions,
/// deletions) between the phone sequences, silences left out, over the
/// reference length.
pub fn phone_error_rate(hypothesis: &[PhoneSegment], reference: &[PhoneSegment]) -> f64 {
    let strip = |s: &[PhoneSegment]| -> Vec<String> {
        s.iter()
            .filter(|p| p.phone != "SIL")
            .map(|p| p.phone.clone())
            .collect()
    };
    let (h, r) = (strip(hypothesis), strip(reference));
    100.0 * edit_distance(&h, &r) as f64 / r.len().max(1) as f64
}

fn edit_distance(a: &[String], b: &[String]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, x) in a.iter().enumerate() {
        let mut row = vec![i + 1; b.len() + 1];
        for (j, y) in b.iter().enumerate() {
            row[j + 1] = (prev[j] + (x != y) as usize)
                .min(prev[j + 1] + 1)
                .min(row[j] + 1);
        }
        prev = row;
    }
    prev[b.len()]
}

/// A word of test speech with a known onset.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedWord {
    pub word: String,
    pub start: f64,
    pub end: f64,
}

/// Onset scores on word-timed speech.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OnsetCounts {
    /// Words starting with p, b or m.
    pub onsets: usize,
    /// Those with the lips shut within −60..+30 ms of the onset.
    pub onsets_closed: usize,
    /// Frames inside words without p, b or m, and those with lips shut.
    pub open_frames: usize,
    pub open_frames_shut: usize,
}

impl OnsetCounts {
    pub fn add(&mut self, o: &OnsetCounts) {
        self.onsets += o.onsets;
        self.onsets_closed += o.onsets_closed;
        self.open_frames += o.open_frames;
        self.open_frames_shut += o.open_frames_shut;
    }

    pub fn onset_pct(&self) -> f64 {
        100.0 * self.onsets_closed as f64 / self.onsets.max(1) as f64
    }

    pub fn shut_pct(&self) -> f64 {
        100.0 * self.open_frames_shut as f64 / self.open_frames.max(1) as f64
    }
}

/// Scores `shut` on words whose phones (`pronounce`) and times are known.
pub fn onset_counts(
    words: &[TimedWord],
    pronounce: impl Fn(&str) -> Vec<String>,
    shut: &[bool],
    rate: f64,
) -> OnsetCounts {
    let mut c = OnsetCounts::default();
    let frame = |t: f64| ((t * rate).round().max(0.0) as usize).min(shut.len().saturating_sub(1));
    if shut.is_empty() {
        return c;
    }
    for w in words {
        let phones = pronounce(&w.word);
        if phones.first().is_some_and(|p| is_bilabial(p)) {
            c.onsets += 1;
            if (frame(w.start - 0.06)..=frame(w.start + 0.03)).any(|j| shut[j]) {
                c.onsets_closed += 1;
            }
        }
        if !phones.iter().any(|p| is_bilabial(p)) {
            for j in frame(w.start)..frame(w.end) {
                c.open_frames += 1;
                c.open_frames_shut += shut[j] as usize;
            }
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_count_what_they_say() {
        let reference = [
            PhoneSegment::new("M", 0.0, 0.1),
            PhoneSegment::new("AA", 0.1, 0.3),
            PhoneSegment::new("B", 0.3, 0.4),
            PhoneSegment::new("IY", 0.4, 0.6),
        ];
        // Shut for the first 0.1 s and from 0.45 s on (10 frames/s).
        let shut: Vec<bool> = (0..7).map(|j| !(1..5).contains(&j)).collect();
        let c = closure_counts(&reference, &shut, 10.0);
        assert_eq!(
            (c.bilabials, c.bilabials_closed, c.vowels, c.vowels_shut),
            (2, 1, 2, 1)
        );
        let h = [
            PhoneSegment::new("M", 0.0, 0.1),
            PhoneSegment::new("SIL", 0.1, 0.2),
            PhoneSegment::new("AH", 0.2, 0.3),
            PhoneSegment::new("B", 0.3, 0.4),
        ];
        // AA→AH substituted, IY deleted: 2 errors in 4.
        assert_eq!(phone_error_rate(&h, &reference), 50.0);
    }
}
