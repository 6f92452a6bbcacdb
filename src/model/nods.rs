//! Nods: a layer the paper's structure lacks, added on top of the motion
//! units (prosody → cluster HMMs + bigram → decoded path → motion units,
//! then nods). Motion-capture studies find nods the commonest head gesture
//! of speech, landing on the stressed syllables of focal words with their
//! peak near the stressed vowel (Alexanderson, House and Beskow, AVSP 2013)
//! and at the last syllable of phrases and strong boundaries (Ishi,
//! Ishiguro and Hagita, AVSP 2008); Hadar et al. (Human Movement Science 2,
//! 1983) tie the fast head movements to stress.
//!
//! Three parts:
//! - [`detect`] finds nods in real pitch angles: a down-up swing (pitch
//!   rises, the face goes down, then back) between two turning points of
//!   the pitch velocity, 0.1–0.8 s long, whose smaller side is at least
//!   [`MIN_NOD_DEG`]. Training measures them per capture type; their rate,
//!   amplitude and length set the layer ([`NodLayer::learn`]).
//! - [`accents`] times candidate nods from the prosody: energy peaks that
//!   carry a pitch accent (F0 above the utterance's mean or rising into
//!   the peak), with a bonus at phrase ends (the last peak before a pause
//!   or the utterance's end, more so with falling F0). With phones, each
//!   candidate moves to the centre of its vowel and candidates off any
//!   vowel are dropped; with a transcript's lexical stress, accents move
//!   to the primary-stressed vowel of their word instead, phrase ends
//!   keep their last syllable.
//! - [`nod_track`] turns the strongest candidates, as many as the learned
//!   rate asks for, into raised-cosine down-up pulses of pitch.

use super::capture::{filtfilt, Biquad, Capture};
use super::hmm::Obs;
use crate::random::{uniform, Stream};
use serde::{Deserialize, Serialize};

/// The smaller side of a swing must reach this to count as a nod, degrees.
pub const MIN_NOD_DEG: f64 = 1.0;
/// Nod length limits (first turning point to last), seconds.
const MIN_NOD_S: f64 = 0.1;
const MAX_NOD_S: f64 = 0.8;
/// Pitch is smoothed over this long before turning points are sought
/// (tracker jitter is not a nod), seconds.
const DETECT_SMOOTH_S: f64 = 0.05;
/// Drift slower than this is taken out before turning points are sought,
/// Hz.
const DRIFT_HZ: f64 = 0.5;

/// A nod found in real motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nod {
    /// Time of the lowest face position (largest pitch), seconds.
    pub peak_s: f64,
    /// Peak above the mean of the two ends, degrees.
    pub amplitude_deg: f64,
    pub duration_s: f64,
}

/// Nods in `pitch` (degrees at `rate` frames/s).
pub fn detect(pitch: &[f32], rate: f64) -> Vec<Nod> {
    let n = pitch.len();
    if n < 3 {
        return Vec::new();
    }
    let reach = ((DETECT_SMOOTH_S * rate / 2.0).round() as usize).max(1);
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(reach), (i + reach + 1).min(n));
            pitch[a..b].iter().map(|v| *v as f64).sum::<f64>() / (b - a) as f64
        })
        .collect();
    // Turning points are sought without the slow drift, so a nod made
    // while the head sinks or rises still has a start and an end.
    let x_raw = x;
    let x = filtfilt(&x_raw, Biquad::high_pass(rate, DRIFT_HZ));
    // Turning points with hysteresis: an extreme is confirmed once the
    // angle has moved back from it by a tenth of the nod threshold.
    let hysteresis = 0.1 * MIN_NOD_DEG;
    let mut turns: Vec<(usize, bool)> = Vec::new(); // (frame, is maximum)
    let (mut hi, mut lo) = (0usize, 0usize);
    let mut rising: Option<bool> = None;
    for i in 1..n {
        if x[i] > x[hi] {
            hi = i;
        }
        if x[i] < x[lo] {
            lo = i;
        }
        match rising {
            None => {
                if x[hi] - x[i] > hysteresis && hi > lo {
                    turns.push((lo, false));
                    turns.push((hi, true));
                    rising = Some(false);
                    lo = i;
                } else if x[i] - x[lo] > hysteresis && lo > hi {
                    turns.push((hi, true));
                    turns.push((lo, false));
                    rising = Some(true);
                    hi = i;
                }
            }
            Some(true) => {
                if x[hi] - x[i] > hysteresis {
                    turns.push((hi, true));
                    rising = Some(false);
                    lo = i;
                }
            }
            Some(false) => {
                if x[i] - x[lo] > hysteresis {
                    turns.push((lo, false));
                    rising = Some(true);
                    hi = i;
                }
            }
        }
    }
    turns
        .windows(3)
        .filter(|w| !w[0].1 && w[1].1 && !w[2].1)
        .filter_map(|w| {
            let (a0, p, b0) = (w[0].0, w[1].0, w[2].0);
            // Where a long flat stretch holds the minimum, the nod starts
            // at its end and stops at the next one's start.
            let a = (a0..p)
                .rev()
                .find(|&i| x[i] <= x[a0] + hysteresis)
                .unwrap_or(a0);
            let b = (p..=b0).find(|&i| x[i] <= x[b0] + hysteresis).unwrap_or(b0);
            let down = x[p] - x[a];
            let up = x[p] - x[b];
            let duration = (b - a) as f64 / rate;
            (down.min(up) >= MIN_NOD_DEG && (MIN_NOD_S..=MAX_NOD_S).contains(&duration)).then(
                || Nod {
                    peak_s: p as f64 / rate,
                    amplitude_deg: x_raw[p] - 0.5 * (x_raw[a] + x_raw[b]),
                    duration_s: duration,
                },
            )
        })
        .collect()
}

/// What [`detect`] found in some motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NodStats {
    pub seconds: f64,
    pub count: usize,
    pub rate_per_minute: f64,
    /// Medians over the nods (0 without nods).
    pub amplitude_deg: f64,
    pub duration_s: f64,
}

impl NodStats {
    /// The statistics of nods found in `pieces` (each a pitch series at
    /// `rate`).
    pub fn measure<'a>(pieces: impl Iterator<Item = &'a [f32]>, rate: f64) -> NodStats {
        let mut nods = Vec::new();
        let mut frames = 0usize;
        for p in pieces {
            nods.extend(detect(p, rate));
            frames += p.len();
        }
        let seconds = frames as f64 / rate;
        let median = |mut v: Vec<f64>| {
            if v.is_empty() {
                return 0.0;
            }
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        NodStats {
            seconds,
            count: nods.len(),
            rate_per_minute: if seconds > 0.0 {
                nods.len() as f64 * 60.0 / seconds
            } else {
                0.0
            },
            amplitude_deg: median(nods.iter().map(|n| n.amplitude_deg).collect()),
            duration_s: median(nods.iter().map(|n| n.duration_s).collect()),
        }
    }
}

/// How many nods the layer adds, how large and how long.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodParams {
    /// Added nods per minute of audio.
    pub rate_per_minute: f64,
    /// Peak pitch of a typical nod, degrees (face down).
    pub amplitude_deg: f64,
    /// Length of the down-up swing, seconds (150–400 ms).
    pub duration_s: f64,
}

/// Used where the training data has no optical capture to measure: a rate
/// in the range motion-capture studies of conversation report (a nod every
/// few seconds of speech), and the amplitude and length of the nods the
/// BEAT2 capture shows; an assumption, named as such in `info --model`.
pub const ASSUMED: NodParams = NodParams {
    rate_per_minute: 12.0,
    amplitude_deg: 2.0,
    duration_s: 0.3,
};

/// The nod layer of a model: what was measured and what is added.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodLayer {
    /// Nods found per capture type in the training motion as recorded.
    pub measured: Vec<(Capture, NodStats)>,
    /// Nods found in the motion library as the units draw it (calibrated).
    pub library: NodStats,
    /// Where `params` come from, in words.
    pub source: String,
    pub params: NodParams,
    /// Per style of the library, in its order.
    pub styles: Vec<NodParams>,
}

impl NodLayer {
    /// The layer learned from `measured` (per capture type) and the nods
    /// the calibrated library already has: the optical capture's nods less
    /// the library's rate (the layer adds the nods the library lacks), its
    /// median amplitude and length; [`ASSUMED`] without optical capture.
    /// Each style scales rate and amplitude by how its takes' nods compare
    /// with the whole library's (`style_stats`).
    pub fn learn(
        measured: Vec<(Capture, NodStats)>,
        library: NodStats,
        style_stats: &[NodStats],
    ) -> NodLayer {
        let optical = measured
            .iter()
            .find(|(c, s)| *c == Capture::Optical && s.count > 0)
            .map(|(_, s)| *s);
        let (params, source) = match optical {
            Some(o) => (
                NodParams {
                    rate_per_minute: (o.rate_per_minute - library.rate_per_minute).max(0.0),
                    amplitude_deg: o.amplitude_deg,
                    duration_s: o.duration_s.clamp(0.15, 0.4),
                },
                format!(
                    "optical capture: {:.1} nods/min, {:.1}°, {:.2} s; less the library's {:.1}/min",
                    o.rate_per_minute, o.amplitude_deg, o.duration_s, library.rate_per_minute
                ),
            ),
            None => (
                ASSUMED,
                "assumed (no optical capture in the training data)".to_string(),
            ),
        };
        let ratio = |a: f64, b: f64| {
            if b > 0.0 {
                (a / b).clamp(0.25, 4.0)
            } else {
                1.0
            }
        };
        let styles = style_stats
            .iter()
            .map(|s| NodParams {
                rate_per_minute: params.rate_per_minute
                    * ratio(s.rate_per_minute, library.rate_per_minute),
                amplitude_deg: params.amplitude_deg * ratio(s.amplitude_deg, library.amplitude_deg),
                duration_s: params.duration_s,
            })
            .collect();
        NodLayer {
            measured,
            library,
            source,
            params,
            styles,
        }
    }

    /// The parameters of `style` (the whole layer's for `None`).
    pub fn for_style(&self, style: Option<usize>) -> NodParams {
        style
            .and_then(|s| self.styles.get(s))
            .copied()
            .unwrap_or(self.params)
    }
}

/// A candidate nod time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accent {
    /// Frame of the nod's peak.
    pub frame: usize,
    /// Larger for stronger accents.
    pub strength: f64,
    pub phrase_end: bool,
}

/// A vowel of the phones: its span, seconds from the start of the audio,
/// and its lexical stress where a transcript gave it (CMU digits: 0 none, 1
/// primary, 2 secondary; `None` for phones recognised without one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vowel {
    pub start: f64,
    pub end: f64,
    pub stress: Option<u8>,
}

impl Vowel {
    pub fn centre(&self) -> f64 {
        0.5 * (self.start + self.end)
    }
}

/// With lexical stress, an accent moves to a primary-stressed vowel at most
/// this far from it (about a syllable either side: the stressed syllable of
/// the word whose energy peak it is), seconds.
pub const STRESS_REACH_S: f64 = 0.25;

/// Candidate nods in consecutive utterances (normalised observations at
/// `rate`; frames counted from the first utterance's start), moved onto
/// `vowels` when given (empty: prosody alone). Where the vowels carry
/// lexical stress (a transcript), an accent moves onto the nearest
/// primary-stressed vowel within [`STRESS_REACH_S`] (dropped without one),
/// and a phrase end onto its own vowel (the phrase's last syllable,
/// stressed or not); without stress, every candidate moves onto its own
/// vowel and candidates off any vowel are dropped.
pub fn accents(units: &[&[Obs]], rate: f64, vowels: &[Vowel]) -> Vec<Accent> {
    let reach = (0.125 * rate).round() as usize;
    let rise_span = (0.15 * rate).round() as usize;
    let smooth = ((0.02 * rate).round() as usize).max(1);
    let pause_len = (0.2 * rate).round() as usize;
    let mut out = Vec::new();
    let mut offset = 0;
    for u in units {
        let n = u.len();
        let e: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(smooth), (i + smooth + 1).min(n));
                u[a..b].iter().map(|o| o[1] as f64).sum::<f64>() / (b - a) as f64
            })
            .collect();
        let mut mine: Vec<Accent> = Vec::new();
        for t in 0..n {
            let (a, b) = (t.saturating_sub(reach), (t + reach + 1).min(n));
            if e[t] <= 0.0 || e[a..b].iter().any(|v| *v > e[t]) {
                continue;
            }
            let f0 = u[t][0] as f64;
            let low = u[t.saturating_sub(rise_span)..=t]
                .iter()
                .map(|o| o[0] as f64)
                .fold(f64::INFINITY, f64::min);
            let rise = f0 - low;
            if f0 <= 0.0 && rise < 0.3 {
                continue;
            }
            // A pause follows: the energy stays low for a while soon after.
            let after = &e[t..(t + 3 * pause_len).min(n)];
            let quiet = after
                .windows(pause_len.min(after.len()).max(1))
                .any(|w| w.len() == pause_len && w.iter().all(|v| *v < -0.8));
            let strength = e[t] + f0.max(0.0) + 2.0 * rise.max(0.0);
            mine.push(Accent {
                frame: offset + t,
                strength,
                phrase_end: quiet,
            });
        }
        // The utterance's last accent ends a phrase.
        if let Some(last) = mine.last_mut() {
            last.phrase_end = true;
        }
        for a in &mut mine {
            if a.phrase_end {
                let t = a.frame - offset;
                let falling = u.get(t + rise_span).is_some_and(|o| o[0] < u[t][0]);
                a.strength += if falling { 1.5 } else { 0.75 };
            }
        }
        out.extend(mine);
        offset += n;
    }
    if vowels.is_empty() {
        return out;
    }
    let slack = 0.06;
    let stress_known = vowels.iter().any(|v| v.stress.is_some());
    out.into_iter()
        .filter_map(|a| {
            let t = a.frame as f64 / rate;
            let nearest = |keep: &dyn Fn(&Vowel) -> bool| {
                vowels
                    .iter()
                    .filter(|v| keep(v))
                    .min_by(|x, y| (x.centre() - t).abs().total_cmp(&(y.centre() - t).abs()))
            };
            let own = |v: &Vowel| t >= v.start - slack && t <= v.end + slack;
            let target = if stress_known && !a.phrase_end {
                nearest(&|v: &Vowel| {
                    v.stress == Some(1) && (v.centre() - t).abs() <= STRESS_REACH_S
                })
            } else {
                nearest(&own)
            };
            target.map(|v| Accent {
                frame: (v.centre() * rate).round() as usize,
                ..a
            })
        })
        .collect()
}

/// Nods shorter apart than this many nod lengths are not both kept.
const MIN_GAP_NODS: f64 = 2.0;

/// Pitch offsets (degrees, one per frame of `frames` at `rate`) of the nods
/// `params` asks for, placed on the strongest `accents` and varied by
/// `seed`.
pub fn nod_track(
    accents: &[Accent],
    frames: usize,
    rate: f64,
    params: &NodParams,
    seed: u64,
) -> Vec<f32> {
    let mut out = vec![0f32; frames];
    let wanted = (params.rate_per_minute * frames as f64 / rate / 60.0).round() as usize;
    if wanted == 0 || accents.is_empty() || params.amplitude_deg <= 0.0 {
        return out;
    }
    let mut order: Vec<&Accent> = accents.iter().collect();
    order.sort_by(|a, b| {
        b.strength
            .total_cmp(&a.strength)
            .then(a.frame.cmp(&b.frame))
    });
    let gap = (MIN_GAP_NODS * params.duration_s * rate).round() as usize;
    let mut chosen: Vec<&Accent> = Vec::new();
    for a in order {
        if chosen.len() >= wanted {
            break;
        }
        if chosen.iter().all(|c| c.frame.abs_diff(a.frame) >= gap) {
            chosen.push(a);
        }
    }
    let mut strengths: Vec<f64> = chosen.iter().map(|a| a.strength).collect();
    strengths.sort_by(f64::total_cmp);
    let typical = strengths[strengths.len() / 2].max(1e-6);
    for a in chosen {
        let k = a.frame as u64;
        let jitter = |i: u64, spread: f64| {
            1.0 + spread * (2.0 * uniform(seed, Stream::Nods, 2 * k + i) - 1.0)
        };
        let amp = params.amplitude_deg * (a.strength / typical).clamp(0.6, 1.5) * jitter(0, 0.2);
        let length = (params.duration_s * jitter(1, 0.15)).clamp(0.15, 0.4) * rate;
        let start = a.frame as f64 - 0.5 * length;
        let (first, last) = (
            start.ceil().max(0.0) as usize,
            (start + length).floor() as usize,
        );
        for (j, o) in out
            .iter_mut()
            .enumerate()
            .take(last.min(frames.saturating_sub(1)) + 1)
            .skip(first)
        {
            let x = (j as f64 - start) / length;
            *o += (amp * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * x).cos())) as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pitch with down-up nods of `amp` degrees and `len` seconds at the
    /// given times, on a slow sway.
    fn nodding(times: &[f64], amp: f64, len: f64, rate: f64, seconds: f64) -> Vec<f32> {
        (0..(seconds * rate) as usize)
            .map(|j| {
                let t = j as f64 / rate;
                let mut p = 2.0 * (0.3 * t).sin();
                for &c in times {
                    let x = (t - c) / len + 0.5;
                    if (0.0..=1.0).contains(&x) {
                        p += amp * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * x).cos());
                    }
                }
                p as f32
            })
            .collect()
    }

    #[test]
    fn nods_are_found_where_they_are_with_their_size() {
        let rate = 120.0;
        let times = [1.0, 2.5, 4.0, 6.2];
        let pitch = nodding(&times, 3.0, 0.3, rate, 8.0);
        let nods = detect(&pitch, rate);
        assert_eq!(nods.len(), 4, "{nods:?}");
        for (n, t) in nods.iter().zip(times) {
            assert!((n.peak_s - t).abs() < 0.03, "{n:?}");
            assert!((n.amplitude_deg - 3.0).abs() < 0.6, "{n:?}");
            assert!((0.2..=0.45).contains(&n.duration_s), "{n:?}");
        }
        // Too small to count, and too slow to be a nod.
        assert!(detect(&nodding(&times, 0.5, 0.3, rate, 8.0), rate).is_empty());
        let slow: Vec<f32> = (0..960)
            .map(|j| (4.0 * (j as f64 / 120.0).sin()) as f32)
            .collect();
        assert!(detect(&slow, rate).is_empty());
        let stats = NodStats::measure([pitch.as_slice()].into_iter(), rate);
        assert_eq!(stats.count, 4);
        assert!((stats.rate_per_minute - 30.0).abs() < 1e-9);
    }

    /// An utterance with energy bursts (syllables) at `peaks` (seconds),
    /// F0 high on the `accented` ones.
    fn utterance(peaks: &[f64], accented: &[bool], rate: f64, seconds: f64) -> Vec<Obs> {
        (0..(seconds * rate) as usize)
            .map(|j| {
                let t = j as f64 / rate;
                let mut e = -1.2f64;
                let mut f = -0.5f64;
                for (&c, &acc) in peaks.iter().zip(accented) {
                    let g = (-((t - c) / 0.06).powi(2)).exp();
                    e += 2.5 * g;
                    if acc {
                        f += 1.5 * (-((t - c) / 0.12).powi(2)).exp();
                    }
                }
                let mut o = [0f32; crate::prosody::DIM];
                o[0] = f as f32;
                o[1] = e as f32;
                o
            })
            .collect()
    }

    #[test]
    fn nods_land_on_accented_syllables_and_phrase_ends() {
        let rate = 120.0;
        let peaks = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
        let accented = [false, true, false, false, true, false];
        let u = utterance(&peaks, &accented, rate, 3.5);
        let found = accents(&[&u], rate, &[]);
        let at = |s: f64| {
            found
                .iter()
                .find(|a| (a.frame as f64 / rate - s).abs() < 0.03)
        };
        assert!(at(1.0).is_some() && at(2.5).is_some(), "{found:?}");
        assert!(at(0.5).is_none(), "unaccented syllable: {found:?}");
        // The last syllable ends the phrase (an accent there even with a
        // low F0 would need a rise; this one has neither, so the last
        // accent is the phrase end).
        assert!(found.last().unwrap().phrase_end);
        // Two nods wanted in 3.5 s: the two accents.
        let params = NodParams {
            rate_per_minute: 60.0 * 2.0 / 3.5,
            amplitude_deg: 2.0,
            duration_s: 0.3,
        };
        let track = nod_track(&found, u.len(), rate, &params, 1);
        let peak_near = |s: f64| {
            let c = (s * rate) as usize;
            track[c - 6..c + 6].iter().copied().fold(0.0f32, f32::max)
        };
        assert!(peak_near(1.0) > 1.0 && peak_near(2.5) > 1.0);
        assert!(track.iter().all(|v| *v >= 0.0 && *v < 3.5));
        assert_eq!(track, nod_track(&found, u.len(), rate, &params, 1));
        // With phones: the nod moves onto the vowel's centre; candidates
        // off every vowel are dropped.
        let vowel = |start: f64, end: f64, stress: Option<u8>| Vowel { start, end, stress };
        let vowels = [vowel(0.9, 1.14, None)];
        let on_vowel = accents(&[&u], rate, &vowels);
        assert_eq!(on_vowel.len(), 1, "{on_vowel:?}");
        assert_eq!(on_vowel[0].frame, (1.02 * rate).round() as usize);
        // With lexical stress, in running speech (no pause between the
        // syllables, so only the last accent ends a phrase): the accent at
        // 1.0 s lies in an unstressed vowel and moves to the word's
        // primary-stressed vowel 0.2 s later; the phrase end at 2.5 s keeps
        // its own, unstressed vowel.
        let running: Vec<Obs> = u
            .iter()
            .map(|o| {
                let mut o = *o;
                o[1] += 1.0;
                o
            })
            .collect();
        let stressed = [
            vowel(0.92, 1.08, Some(0)),
            vowel(1.13, 1.27, Some(1)),
            vowel(2.42, 2.58, Some(0)),
        ];
        let on_stress = accents(&[&running], rate, &stressed);
        let times: Vec<f64> = on_stress.iter().map(|a| a.frame as f64 / rate).collect();
        assert_eq!(times.len(), 2, "{on_stress:?}");
        assert!((times[0] - 1.2).abs() < 0.01, "{times:?}");
        assert!(!on_stress[0].phrase_end && on_stress[1].phrase_end);
        assert!((times[1] - 2.5).abs() < 0.01, "{times:?}");
        // No primary-stressed vowel within reach: the accent is dropped.
        let far = [vowel(1.55, 1.65, Some(1)), vowel(2.42, 2.58, Some(0))];
        let dropped = accents(&[&running], rate, &far);
        assert_eq!(dropped.len(), 1, "{dropped:?}");
        assert!(dropped[0].phrase_end);
        assert!(nod_track(
            &found,
            u.len(),
            rate,
            &NodParams {
                rate_per_minute: 0.0,
                ..params
            },
            1
        )
        .iter()
        .all(|v| *v == 0.0));
    }

    #[test]
    fn the_layer_adds_what_the_library_lacks_and_styles_scale_it() {
        let stats = |rate_per_minute, amplitude_deg| NodStats {
            seconds: 60.0,
            count: 10,
            rate_per_minute,
            amplitude_deg,
            duration_s: 0.3,
        };
        let layer = NodLayer::learn(
            vec![
                (Capture::Optical, stats(20.0, 3.0)),
                (Capture::Video, stats(5.0, 1.5)),
            ],
            stats(8.0, 2.0),
            &[stats(4.0, 1.0), stats(16.0, 4.0)],
        );
        assert_eq!(layer.params.rate_per_minute, 12.0);
        assert_eq!(layer.params.amplitude_deg, 3.0);
        let (calm, lively) = (layer.for_style(Some(0)), layer.for_style(Some(1)));
        assert!(calm.rate_per_minute < layer.params.rate_per_minute);
        assert!(lively.amplitude_deg > layer.params.amplitude_deg);
        let assumed = NodLayer::learn(
            vec![(Capture::Video, stats(5.0, 1.5))],
            stats(5.0, 1.5),
            &[],
        );
        assert_eq!(assumed.params, ASSUMED);
        assert!(assumed.source.contains("assumed"));
    }
}
