//! Prosodic features at 120 frames/s: the pitch tracker's F0 and RMS energy,
//! F0 carried across unvoiced gaps by a cubic spline (the paper's choice),
//! first and second derivatives of both, and per-utterance normalisation,
//! giving the 6-D observation vector the HMMs are trained on.
//!
//! The hop is 1/120 s so that feature frame j lines up with video frame j
//! at the default 120 fps (frame j is centred at t = j / 120 s).
//!
//! Takes mono audio (or a WAV file, streamed); gives [`Prosody`], and cuts
//! it into utterances at pauses ([`split_utterances`]) for training and
//! decoding.

use crate::audio::Audio;
use crate::pitch::{track_pitch, PitchParams};
use std::io::Write;
use std::ops::Range;

/// Feature frames per second: one per video frame at the default 120 fps
/// (defined beside the pitch tracker, whose frames these are).
pub use crate::pitch::params::FRAME_RATE;

/// Dimension of the observation vector: F0, energy, ΔF0, Δenergy, ΔΔF0,
/// ΔΔenergy.
pub const DIM: usize = 6;

/// Frames each side used by the regression derivative (±2 frames = ±17 ms).
const DELTA_REACH: usize = 2;

/// Energy below the loudest frame by more than this is clamped (dB), so
/// digital silence does not dominate the normalisation.
const ENERGY_RANGE_DB: f32 = 60.0;

/// Peak 25 ms loudness under which a recording counts as silent, dBFS.
pub const SILENT_DB: f32 = -60.0;
/// Recordings shorter than this are not judged beyond silence, seconds.
pub const MIN_CHECKED_S: f64 = 1.5;
/// Speech has at least this share of low-energy frames (31 speech
/// recordings here: 0.23 sung, 0.29 to 0.54 spoken; steady music and
/// noise 0.00 to 0.15).
pub const MIN_LOW_ENERGY: f64 = 0.2;
/// Speech's median voiced stretch is shorter than this, seconds (spoken
/// 0.10 to 0.43, sung 0.94; held notes and tones 2.6 and more).
pub const MAX_MEDIAN_VOICED_S: f64 = 1.5;

/// Why a recording does not sound like speech.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NotSpeech {
    /// Nothing louder than [`SILENT_DB`].
    Silent { peak_db: f32 },
    /// Too few low-energy frames: a level held without syllable dips.
    Steady { low_energy: f64 },
    /// Voiced stretches far longer than syllables: held notes or a tone.
    Sustained { median_voiced_s: f64 },
}

impl std::fmt::Display for NotSpeech {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            NotSpeech::Silent { peak_db } => {
                write!(f, "silent (loudest {:.0} dBFS)", peak_db.max(-200.0))
            }
            NotSpeech::Steady { low_energy } => write!(
                f,
                "a steady sound, not speech (music or noise?): {:.0} % low-energy frames, speech has {:.0} % or more",
                100.0 * low_energy,
                100.0 * MIN_LOW_ENERGY
            ),
            NotSpeech::Sustained { median_voiced_s } => write!(
                f,
                "held tones, not speech (music?): voiced stretches of {median_voiced_s:.1} s, speech's are under {MAX_MEDIAN_VOICED_S:.1} s"
            ),
        }
    }
}

/// Raw and derived prosody of one signal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prosody {
    pub frame_rate: f64,
    /// Tracker output, Hz, 0 where unvoiced.
    pub f0_hz: Vec<f32>,
    /// Peak normalised correlation per frame.
    pub strength: Vec<f32>,
    /// 25 ms RMS energy, dB re full scale (clamped 60 dB below the loudest).
    pub energy_db: Vec<f32>,
    /// F0 with unvoiced gaps filled, Hz.
    pub f0_filled: Vec<f32>,
    /// Derivatives per second.
    pub d_f0: Vec<f32>,
    pub dd_f0: Vec<f32>,
    pub d_energy: Vec<f32>,
    pub dd_energy: Vec<f32>,
    /// 25 ms power of the band-pass bands of `pitch::BANDS` (F1 region, F2
    /// region, frication), linear; used by the face animation.
    pub bands: Vec<[f32; 3]>,
    /// Mel cepstra for the phone recogniser, at its own 100 frames/s.
    pub cepstra: Vec<[f32; crate::phones::frontend::CEPSTRA]>,
    /// The phones heard (or aligned from a transcript), for lip sync;
    /// empty until [`crate::phones::Recogniser::recognise`] has run, and
    /// the mouth then follows loudness alone.
    pub phones: Vec<crate::phones::PhoneSegment>,
}

impl Prosody {
    pub fn len(&self) -> usize {
        self.f0_hz.len()
    }

    pub fn is_empty(&self) -> bool {
        self.f0_hz.is_empty()
    }

    /// Share of frames voiced.
    pub fn voiced_fraction(&self) -> f64 {
        self.f0_hz.iter().filter(|f| **f > 0.0).count() as f64 / self.len().max(1) as f64
    }

    /// Whether the recording sounds like speech, for lip sync: speech
    /// dips in loudness between syllables and keeps its voiced stretches
    /// short, where music, noise and hum hold their level or their notes.
    /// Measured on 31 speech recordings here (conversational, read,
    /// synthetic, sung) against 7 music clips (see the README): no speech
    /// was rejected, 5 of the 7 clips were.
    pub fn speech_check(&self) -> Result<(), NotSpeech> {
        let peak_db = self.energy_db.iter().copied().fold(f32::MIN, f32::max);
        if self.is_empty() || peak_db < SILENT_DB {
            return Err(NotSpeech::Silent { peak_db });
        }
        if (self.len() as f64) < MIN_CHECKED_S * self.frame_rate {
            return Ok(());
        }
        let low_energy = self.low_energy_fraction();
        if low_energy < MIN_LOW_ENERGY {
            return Err(NotSpeech::Steady { low_energy });
        }
        let median_voiced_s = self.median_voiced_run_s();
        if median_voiced_s > MAX_MEDIAN_VOICED_S {
            return Err(NotSpeech::Sustained { median_voiced_s });
        }
        Ok(())
    }

    /// Share of frames whose RMS is under half the mean RMS of the second
    /// around them (Scheirer & Slaney 1997's low-energy frames, on a
    /// moving window).
    pub fn low_energy_fraction(&self) -> f64 {
        let rms: Vec<f64> = self
            .energy_db
            .iter()
            .map(|d| 10f64.powf(*d as f64 / 20.0))
            .collect();
        let mut sum = vec![0.0; rms.len() + 1];
        for (i, v) in rms.iter().enumerate() {
            sum[i + 1] = sum[i] + v;
        }
        let half = (self.frame_rate / 2.0) as usize;
        let low = (0..rms.len())
            .filter(|&i| {
                let (a, b) = (i.saturating_sub(half), (i + half).min(rms.len()));
                rms[i] < 0.5 * (sum[b] - sum[a]) / (b - a) as f64
            })
            .count();
        low as f64 / rms.len().max(1) as f64
    }

    /// Median length of the voiced stretches, seconds (0 with none).
    pub fn median_voiced_run_s(&self) -> f64 {
        let mut runs = Vec::new();
        let mut run = 0usize;
        for f in self.f0_hz.iter().chain([&0.0]) {
            if *f > 0.0 {
                run += 1;
            } else if run > 0 {
                runs.push(run);
                run = 0;
            }
        }
        runs.sort_unstable();
        runs.get(runs.len() / 2)
            .map_or(0.0, |r| *r as f64 / self.frame_rate)
    }

    /// Raw (unnormalised) observation vectors.
    pub fn raw_vectors(&self) -> Vec<[f32; DIM]> {
        (0..self.len())
            .map(|j| {
                [
                    self.f0_filled[j],
                    self.energy_db[j],
                    self.d_f0[j],
                    self.d_energy[j],
                    self.dd_f0[j],
                    self.dd_energy[j],
                ]
            })
            .collect()
    }

    /// Observation vectors normalised over the frames `range` (an utterance):
    /// zero mean and unit variance per dimension.
    pub fn observations(&self, range: std::ops::Range<usize>) -> Vec<[f32; DIM]> {
        let raw = self.raw_vectors();
        normalise(&raw[range])
    }

    /// Writes the features CSV: `time_s,f0_hz,energy_db` (the tracker's raw
    /// F0, 0 on unvoiced frames), then `voicing,f0_filled_hz,d_f0,dd_f0,
    /// d_energy_db,dd_energy_db` (derivatives per second).
    pub fn write_csv(&self, w: impl Write) -> std::io::Result<()> {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "time_s",
            "f0_hz",
            "energy_db",
            "voicing",
            "f0_filled_hz",
            "d_f0",
            "dd_f0",
            "d_energy_db",
            "dd_energy_db",
        ])?;
        for j in 0..self.len() {
            let two = |v: f32| format!("{v:.2}");
            csv.write_record([
                format!("{:.5}", j as f64 / self.frame_rate),
                two(self.f0_hz[j]),
                two(self.energy_db[j]),
                format!("{:.3}", self.strength[j]),
                two(self.f0_filled[j]),
                two(self.d_f0[j]),
                two(self.dd_f0[j]),
                two(self.d_energy[j]),
                two(self.dd_energy[j]),
            ])?;
        }
        csv.flush()
    }
}

/// How speech is cut into utterances at pauses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentParams {
    /// Unvoiced, quiet stretches at least this long end an utterance, s
    /// (0.35 s is a clear pause between phrases).
    pub min_pause_s: f64,
    /// Utterances shorter than this are merged into the one before, s.
    pub min_utterance_s: f64,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            min_pause_s: 0.35,
            min_utterance_s: 1.0,
        }
    }
}

/// Cuts a take into utterances at pauses: stretches of at least
/// `min_pause_s` that are unvoiced and 20 dB below the typical voiced
/// energy. Each cut falls at the middle of its pause, so the ranges cover
/// every frame; pieces shorter than `min_utterance_s` join the one before.
pub fn split_utterances(prosody: &Prosody, options: &SegmentParams) -> Vec<Range<usize>> {
    let n = prosody.len();
    let mut voiced_energy: Vec<f32> = prosody
        .f0_hz
        .iter()
        .zip(&prosody.energy_db)
        .filter(|(f, _)| **f > 0.0)
        .map(|(_, e)| *e)
        .collect();
    if voiced_energy.is_empty() || n == 0 {
        return std::iter::once(0..n).collect();
    }
    voiced_energy.sort_by(f32::total_cmp);
    let threshold = voiced_energy[voiced_energy.len() / 2] - 20.0;
    let silent: Vec<bool> = (0..n)
        .map(|j| prosody.f0_hz[j] == 0.0 && prosody.energy_db[j] < threshold)
        .collect();
    let min_pause = (options.min_pause_s * prosody.frame_rate).round() as usize;
    let min_len = (options.min_utterance_s * prosody.frame_rate).round() as usize;
    let mut cuts = Vec::new();
    let mut j = 0;
    while j < n {
        if silent[j] {
            let start = j;
            while j < n && silent[j] {
                j += 1;
            }
            if j - start >= min_pause.max(1) && start > 0 && j < n {
                cuts.push((start + j) / 2);
            }
        } else {
            j += 1;
        }
    }
    let mut ranges: Vec<Range<usize>> = Vec::new();
    let mut start = 0;
    for c in cuts.into_iter().chain(std::iter::once(n)) {
        if c - start >= min_len || ranges.is_empty() {
            if c > start {
                ranges.push(start..c);
            }
        } else if let Some(last) = ranges.last_mut() {
            last.end = c;
        }
        start = c;
    }
    // A short first piece joins the next.
    if ranges.len() > 1 && ranges[0].len() < min_len {
        let first = ranges.remove(0);
        ranges[0].start = first.start;
    }
    ranges
}

/// Zero mean, unit variance per dimension (a dimension with no spread
/// becomes 0).
pub fn normalise(raw: &[[f32; DIM]]) -> Vec<[f32; DIM]> {
    let n = raw.len().max(1) as f64;
    let mut mean = [0f64; DIM];
    let mut var = [0f64; DIM];
    for v in raw {
        for d in 0..DIM {
            mean[d] += v[d] as f64 / n;
        }
    }
    for v in raw {
        for d in 0..DIM {
            var[d] += (v[d] as f64 - mean[d]).powi(2) / n;
        }
    }
    let inv: Vec<f64> = var
        .iter()
        .map(|v| if *v > 1e-12 { 1.0 / v.sqrt() } else { 0.0 })
        .collect();
    raw.iter()
        .map(|v| std::array::from_fn(|d| ((v[d] as f64 - mean[d]) * inv[d]) as f32))
        .collect()
}

/// Full analysis of a signal.
pub fn analyse(audio: &Audio, params: &PitchParams) -> Prosody {
    from_pitch(track_pitch(audio, params), params)
}

/// Full analysis of a signal with the phone recogniser's cepstra (for lip
/// sync).
pub fn analyse_speech(audio: &Audio, params: &PitchParams) -> Prosody {
    let mut a = crate::pitch::Analyzer::new(audio.rate, params).with_cepstra();
    a.push(&audio.samples);
    from_pitch(a.finish(), params)
}

/// Full analysis of an audio file (any format [`crate::audio::AudioStream`]
/// reads), streamed: the file is read in blocks and only a few seconds of
/// signal are held at a time, so memory grows with the number of frames
/// alone.
pub fn analyse_wav_file(
    path: &std::path::Path,
    params: &PitchParams,
) -> Result<Prosody, crate::audio::AudioError> {
    analyse_file(path, params, false)
}

/// [`analyse_wav_file`] with the phone recogniser's cepstra (for lip sync).
pub fn analyse_speech_file(
    path: &std::path::Path,
    params: &PitchParams,
) -> Result<Prosody, crate::audio::AudioError> {
    analyse_file(path, params, true)
}

fn analyse_file(
    path: &std::path::Path,
    params: &PitchParams,
    cepstra: bool,
) -> Result<Prosody, crate::audio::AudioError> {
    let mut stream = crate::audio::AudioStream::open(path)?;
    let mut analyzer = crate::pitch::Analyzer::new(stream.rate(), params);
    if cepstra {
        analyzer = analyzer.with_cepstra();
    }
    let samples = stream.for_each_block(|block| analyzer.push(block))?;
    if samples == 0 {
        return Err(crate::audio::AudioError::Invalid {
            name: path.display().to_string(),
            message: "no samples: nothing to animate".into(),
        });
    }
    Ok(from_pitch(analyzer.finish(), params))
}

/// Prosody from the tracker's output.
pub fn from_pitch(pitch: crate::pitch::PitchTrack, params: &PitchParams) -> Prosody {
    let loudest = pitch
        .energy_db
        .iter()
        .cloned()
        .fold(f32::NEG_INFINITY, f32::max);
    let energy: Vec<f32> = pitch
        .energy_db
        .iter()
        .map(|e| e.max(loudest - ENERGY_RANGE_DB))
        .collect();
    let f0_filled = fill_gaps(&pitch.f0_hz);
    let fr = params.frame_rate as f32;
    let d_f0: Vec<f32> = delta(&f0_filled).iter().map(|v| v * fr).collect();
    let dd_f0: Vec<f32> = delta(&d_f0).iter().map(|v| v * fr).collect();
    let d_energy: Vec<f32> = delta(&energy).iter().map(|v| v * fr).collect();
    let dd_energy: Vec<f32> = delta(&d_energy).iter().map(|v| v * fr).collect();
    Prosody {
        frame_rate: params.frame_rate,
        f0_hz: pitch.f0_hz,
        strength: pitch.strength,
        energy_db: energy,
        f0_filled,
        d_f0,
        dd_f0,
        d_energy,
        dd_energy,
        bands: pitch.bands,
        cepstra: pitch.cepstra,
        phones: Vec::new(),
    }
}

/// Regression derivative over ±2 frames, per frame (edges repeat).
pub fn delta(x: &[f32]) -> Vec<f32> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let at = |i: isize| x[i.clamp(0, n as isize - 1) as usize];
    let norm: f32 = 2.0 * (1..=DELTA_REACH).map(|k| (k * k) as f32).sum::<f32>();
    (0..n as isize)
        .map(|t| {
            (1..=DELTA_REACH as isize)
                .map(|k| k as f32 * (at(t + k) - at(t - k)))
                .sum::<f32>()
                / norm
        })
        .collect()
}

/// Fills unvoiced frames (value 0) with a natural cubic spline through the
/// voiced frames, clamped to the voiced range; before the first and after
/// the last voiced frame the nearest value is held. No voiced frame at all
/// gives all zeros.
pub fn fill_gaps(f0: &[f32]) -> Vec<f32> {
    let knots: Vec<(f64, f64)> = f0
        .iter()
        .enumerate()
        .filter(|(_, f)| **f > 0.0)
        .map(|(i, f)| (i as f64, *f as f64))
        .collect();
    if knots.is_empty() {
        return vec![0.0; f0.len()];
    }
    if knots.len() == 1 {
        return vec![knots[0].1 as f32; f0.len()];
    }
    let lo = knots.iter().map(|k| k.1).fold(f64::INFINITY, f64::min);
    let hi = knots.iter().map(|k| k.1).fold(f64::NEG_INFINITY, f64::max);
    let m = natural_spline_second_derivatives(&knots);
    let mut out = f0.to_vec();
    let (first, last) = (knots[0], knots[knots.len() - 1]);
    for (i, v) in out.iter_mut().enumerate() {
        if *v > 0.0 {
            continue;
        }
        let x = i as f64;
        *v = if x < first.0 {
            first.1 as f32
        } else if x > last.0 {
            last.1 as f32
        } else {
            // The knot interval holding x.
            let k = knots.partition_point(|p| p.0 <= x) - 1;
            let (x0, y0) = knots[k];
            let (x1, y1) = knots[k + 1];
            let h = x1 - x0;
            let a = (x1 - x) / h;
            let b = (x - x0) / h;
            let y = a * y0
                + b * y1
                + ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * h * h / 6.0;
            y.clamp(lo, hi) as f32
        };
    }
    out
}

/// Second derivatives of the natural cubic spline through `knots`
/// (tridiagonal solve).
fn natural_spline_second_derivatives(knots: &[(f64, f64)]) -> Vec<f64> {
    let n = knots.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Thomas algorithm on the interior equations.
    let mut c_prime = vec![0.0; n];
    let mut d_prime = vec![0.0; n];
    for i in 1..n - 1 {
        let h0 = knots[i].0 - knots[i - 1].0;
        let h1 = knots[i + 1].0 - knots[i].0;
        let a = h0 / 6.0;
        let b = (h0 + h1) / 3.0;
        let c = h1 / 6.0;
        let d = (knots[i + 1].1 - knots[i].1) / h1 - (knots[i].1 - knots[i - 1].1) / h0;
        let denom = b - a * c_prime[i - 1];
        c_prime[i] = c / denom;
        d_prime[i] = (d - a * d_prime[i - 1]) / denom;
    }
    for i in (1..n - 1).rev() {
        m[i] = d_prime[i] - c_prime[i] * m[i + 1];
    }
    m
}

/// Quiet stretches shorter than this (s) do not split a phrase.
pub const MIN_PAUSE_S: f64 = 0.25;

/// Phrases of speech, (onset, end) in seconds: runs of voiced or loud
/// frames, quiet gaps under [`MIN_PAUSE_S`] bridged.
pub fn phrases(prosody: &Prosody) -> Vec<(f64, f64)> {
    let rate = prosody.frame_rate;
    let top = crate::stats::percentile(&prosody.energy_db, 95.0);
    let speaking: Vec<bool> = (0..prosody.len())
        .map(|j| prosody.f0_hz[j] > 0.0 || prosody.energy_db[j] >= top - 25.0)
        .collect();
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut j = 0;
    while j < speaking.len() {
        if !speaking[j] {
            j += 1;
            continue;
        }
        let a = j;
        while j < speaking.len() && speaking[j] {
            j += 1;
        }
        let (onset, end) = (a as f64 / rate, j as f64 / rate);
        match out.last_mut() {
            Some(last) if onset - last.1 < MIN_PAUSE_S => last.1 = end,
            _ => out.push((onset, end)),
        }
    }
    // A blip (a click, a breath) is not a phrase.
    out.retain(|(a, b)| b - a >= 0.1);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 130 Hz buzz shaped by `envelope(t)`.
    fn buzz(seconds: f64, envelope: impl Fn(f64) -> f64) -> Audio {
        let rate = 16_000;
        let samples = (0..(seconds * rate as f64) as usize)
            .map(|i| {
                let t = i as f64 / rate as f64;
                let phase = std::f64::consts::TAU * 130.0 * t;
                let v: f64 = (1..=10).map(|h| (h as f64 * phase).sin() / h as f64).sum();
                (0.3 * envelope(t) * v) as f32
            })
            .collect();
        Audio { rate, samples }
    }

    fn check(audio: &Audio) -> Result<(), NotSpeech> {
        analyse(audio, &PitchParams::default()).speech_check()
    }

    #[test]
    fn syllables_pass_the_speech_check_and_tones_silence_and_notes_do_not() {
        // Five syllables a second, with a pause each 1.5 s.
        let syllables = buzz(4.0, |t| {
            let on = (t % 2.0) < 1.5;
            if on {
                ((t * 5.0).fract() * std::f64::consts::PI).sin()
            } else {
                0.0
            }
        });
        assert_eq!(check(&syllables), Ok(()));
        let steady = buzz(4.0, |_| 1.0);
        assert!(
            matches!(check(&steady), Err(NotSpeech::Steady { low_energy }) if low_energy < 0.05),
            "{:?}",
            check(&steady)
        );
        // Two-second notes with 0.8 s rests: dips, but held far too long.
        let notes = buzz(8.4, |t| if (t % 2.8) < 2.0 { 1.0 } else { 0.0 });
        assert!(
            matches!(check(&notes), Err(NotSpeech::Sustained { median_voiced_s }) if (1.8..2.2).contains(&median_voiced_s)),
            "{:?}",
            check(&notes)
        );
        let silence = Audio {
            rate: 16_000,
            samples: vec![0.0; 32_000],
        };
        assert!(matches!(check(&silence), Err(NotSpeech::Silent { .. })));
        // Too short to judge beyond silence.
        assert_eq!(check(&buzz(1.0, |_| 1.0)), Ok(()));
    }

    #[test]
    fn spline_fill_follows_a_smooth_curve_and_keeps_voiced_frames() {
        let truth: Vec<f32> = (0..200)
            .map(|i| 150.0 + 30.0 * (i as f32 * 0.03).sin())
            .collect();
        let mut f0 = truth.clone();
        for v in f0.iter_mut().take(120).skip(80) {
            *v = 0.0;
        }
        let filled = fill_gaps(&f0);
        for i in 0..200 {
            if f0[i] > 0.0 {
                assert_eq!(filled[i], f0[i]);
            } else {
                assert!(
                    (filled[i] - truth[i]).abs() < 3.0,
                    "{i}: {} vs {}",
                    filled[i],
                    truth[i]
                );
            }
        }
        // Edges hold; no voicing gives zeros.
        let edge = fill_gaps(&[0.0, 0.0, 120.0, 130.0, 0.0]);
        assert_eq!(edge, vec![120.0, 120.0, 120.0, 130.0, 130.0]);
        assert_eq!(fill_gaps(&[0.0; 4]), vec![0.0; 4]);
    }

    #[test]
    fn delta_of_a_ramp_is_its_slope() {
        let x: Vec<f32> = (0..20).map(|i| 3.0 * i as f32).collect();
        let d = delta(&x);
        for v in &d[2..18] {
            assert!((v - 3.0).abs() < 1e-5);
        }
    }

    #[test]
    fn normalised_observations_have_zero_mean_unit_variance() {
        let raw: Vec<[f32; DIM]> = (0..50)
            .map(|i| std::array::from_fn(|d| (i * (d + 1)) as f32 + 7.0))
            .collect();
        let z = normalise(&raw);
        for d in 0..DIM {
            let mean: f32 = z.iter().map(|v| v[d]).sum::<f32>() / 50.0;
            let var: f32 = z.iter().map(|v| (v[d] - mean).powi(2)).sum::<f32>() / 50.0;
            assert!(
                mean.abs() < 1e-4 && (var - 1.0).abs() < 1e-3,
                "dim {d}: {mean} {var}"
            );
        }
    }

    #[test]
    fn utterances_split_at_pauses_and_cover_the_take() {
        // 1.5 s voiced, 0.5 s silent, 2 s voiced, 0.1 s silent, 1 s voiced.
        let mut f0 = Vec::new();
        let mut energy = Vec::new();
        for (secs, voiced) in [
            (1.5, true),
            (0.5, false),
            (2.0, true),
            (0.1, false),
            (1.0, true),
        ] {
            for _ in 0..(secs * 120.0) as usize {
                f0.push(if voiced { 150.0 } else { 0.0 });
                energy.push(if voiced { -20.0 } else { -70.0 });
            }
        }
        let p = Prosody {
            frame_rate: 120.0,
            f0_hz: f0,
            energy_db: energy,
            ..Default::default()
        };
        let u = split_utterances(&p, &SegmentParams::default());
        assert_eq!(u.len(), 2, "{u:?}");
        assert_eq!(u[0], 0..210);
        assert_eq!(u[1].end, p.len());
    }
}
