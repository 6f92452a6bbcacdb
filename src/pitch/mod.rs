//! Pitch (F0) tracking: normalised cross-correlation candidates chosen by
//! dynamic programming, in the manner of Talkin's RAPT (1995), with the
//! voicing decision made inside the same search.
//!
//! Where it sits: `audio` gives mono samples at any rate; this stage
//! resamples to 16 kHz, scores every 1/120 s and hands `prosody` one F0 value
//! per feature frame (0 = unvoiced). Two passes keep it fast: a coarse
//! correlation over all lags on the signal decimated to 8 kHz, then a fine
//! one at 16 kHz around the few best peaks only. Every parameter is in
//! physical terms (Hz, ms, dB) so it does not depend on one corpus's rates.

pub mod condition;
pub mod params;
pub mod score;
pub mod voicing;

use crate::audio::Audio;
pub use condition::Condition;
pub use params::{apply_overrides, PitchParams};
pub use score::{read_reference, read_reference_file, score, PitchScores, ReferenceError};
pub use voicing::VoicingModel;

/// Analysis rate of the fine pass; the coarse pass runs at half of it.
pub const ANALYSIS_RATE: u32 = 16_000;

/// Per-frame output of the tracker.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PitchTrack {
    /// F0 in Hz, 0 where unvoiced; frame j is centred at j / frame_rate s.
    pub f0_hz: Vec<f32>,
    /// Peak normalised correlation of the frame (0..1), a voicing strength.
    pub strength: Vec<f32>,
    /// RMS energy over 25 ms, dB re full scale.
    pub energy_db: Vec<f32>,
    /// Mean power of the three [`BANDS`] over 25 ms (linear).
    pub bands: Vec<[f32; 3]>,
    /// Mel cepstra for the phone recogniser, at its own 100 frames/s
    /// ([`crate::phones::frontend`]), from the same 16 kHz signal; empty
    /// unless the analyzer was made [`Analyzer::with_cepstra`].
    pub cepstra: Vec<[f32; crate::phones::frontend::CEPSTRA]>,
    /// The recording condition the input was judged to be in, and so which
    /// rules the tracker switched on ([`condition`]).
    pub condition: Condition,
}

/// Number of feature frames for a signal of `seconds` at `frame_rate`: one
/// per frame centre from t = 0 to the last sample.
pub fn frame_count(seconds: f64, frame_rate: f64) -> usize {
    (seconds * frame_rate).floor() as usize + 1
}

/// Energy window, ms (the paper's 25 ms).
pub const ENERGY_WINDOW_MS: f64 = 25.0;

/// A voiced hypothesis for one frame.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    f0: f64,
    /// Local cost (lower is better).
    cost: f64,
    /// Correlation at the refined peak.
    r: f64,
    /// Correlation at the peak's (whole-sample) lag measured `edge_shift_ms`
    /// before, at and after the frame centre; `r` is about their maximum.
    sides: [f64; 3],
}

/// Normalised cross-correlation between the two segments of length `n`
/// centred on sample `c` and `lag` apart, from a zero-padded signal and its
/// prefix sums of squares.
struct Correlator<'a> {
    x: &'a [f32],
    sq: Vec<f64>,
    n: usize,
}

impl<'a> Correlator<'a> {
    fn new(x: &'a [f32], n: usize) -> Self {
        let mut sq = Vec::with_capacity(x.len() + 1);
        sq.push(0.0);
        let mut acc = 0.0f64;
        for v in x {
            acc += (*v as f64) * (*v as f64);
            sq.push(acc);
        }
        Correlator { x, sq, n }
    }

    /// `c` indexes `x`, which holds enough samples either side of it.
    fn nccf(&self, c: i64, lag: usize) -> f64 {
        let start = (c - ((self.n + lag) / 2) as i64).max(0) as usize;
        let a = &self.x[start..start + self.n];
        let b = &self.x[start + lag..start + lag + self.n];
        let dot = crate::stats::dot(a, b);
        let e0 = self.sq[start + self.n] - self.sq[start];
        let e1 = self.sq[start + lag + self.n] - self.sq[start + lag];
        let denom = (e0 * e1).sqrt();
        if denom <= 1e-20 {
            0.0
        } else {
            dot as f64 / denom
        }
    }
}

/// Parabolic peak offset in (−0.5, 0.5) from three neighbouring values.
fn parabolic(left: f64, mid: f64, right: f64) -> f64 {
    let d = left - 2.0 * mid + right;
    if d >= 0.0 {
        0.0
    } else {
        (0.5 * (left - right) / d).clamp(-0.5, 0.5)
    }
}

/// Tracks F0 through `audio` (any rate; resampled to 16 kHz): the
/// streaming [`Analyzer`] fed the whole signal.
pub fn track_pitch(audio: &Audio, params: &PitchParams) -> PitchTrack {
    let mut a = Analyzer::new(audio.rate, params);
    a.push(&audio.samples);
    a.finish()
}

/// Band-pass filters whose 25 ms powers describe the spectral shape for the
/// face animation: (centre Hz, Q) for the F1 region (about 250–900 Hz), the
/// F2 region (900–2500 Hz) and frication (2.5–8 kHz).
pub const BANDS: [(f64, f64); 3] = [(500.0, 0.8), (1500.0, 1.0), (4500.0, 0.8)];

/// RBJ biquad (band-pass with 0 dB peak gain, or low-pass), run sample
/// by sample.
#[derive(Clone, Copy, Debug)]
struct Biquad {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    x1: f64,
    x2: f64,
    y1: f64,
    y2: f64,
}

impl Biquad {
    /// A section with coefficients `b` and `a` (a0 = 1), at rest.
    fn new([b0, b1, b2]: [f64; 3], [a1, a2]: [f64; 2]) -> Biquad {
        Biquad {
            b0,
            b1,
            b2,
            a1,
            a2,
            x1: 0.0,
            x2: 0.0,
            y1: 0.0,
            y2: 0.0,
        }
    }

    fn band_pass(rate: f64, centre: f64, q: f64) -> Biquad {
        let w0 = std::f64::consts::TAU * centre / rate;
        let alpha = w0.sin() / (2.0 * q);
        let a0 = 1.0 + alpha;
        Biquad::new(
            [alpha / a0, 0.0, -alpha / a0],
            [-2.0 * w0.cos() / a0, (1.0 - alpha) / a0],
        )
    }

    fn low_pass(rate: f64, cutoff: f64, q: f64) -> Biquad {
        let w0 = std::f64::consts::TAU * cutoff / rate;
        let alpha = w0.sin() / (2.0 * q);
        let a0 = 1.0 + alpha;
        let b1 = (1.0 - w0.cos()) / a0;
        Biquad::new(
            [b1 / 2.0, b1, b1 / 2.0],
            [-2.0 * w0.cos() / a0, (1.0 - alpha) / a0],
        )
    }

    fn run(&mut self, x: f64) -> f64 {
        let y = self.b0 * x + self.b1 * self.x1 + self.b2 * self.x2
            - self.a1 * self.y1
            - self.a2 * self.y2;
        self.x2 = self.x1;
        self.x1 = x;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }
}

/// Frames analysed per block: 10 s, so the buffers stay a few hundred
/// kilobytes however long the input.
const BLOCK_FRAMES: usize = 1200;

/// Streaming analysis: samples in at any rate, in blocks of any size;
/// per-frame energy, band powers and F0 candidates computed as soon as a
/// frame's windows are complete, keeping only a few seconds of signal; the
/// voicing decision and the path through the candidates (which need the
/// whole input) at [`Analyzer::finish`]. Memory grows with the number of
/// frames only.
pub struct Analyzer {
    params: PitchParams,
    in_rate: u32,
    to_fine: crate::audio::Resampler,
    to_coarse: crate::audio::Resampler,
    /// 16 kHz signal from sample `fine_start`, 8 kHz from `coarse_start`.
    fine: Vec<f32>,
    fine_start: i64,
    coarse: Vec<f32>,
    coarse_start: i64,
    /// Squared outputs of the [`BANDS`] and of the low band
    /// ([`condition::LOW_BAND_HZ`]), aligned with `fine`.
    band_sq: [Vec<f32>; 4],
    filters: [Biquad; 3],
    /// The low band: two low-pass sections, a fourth-order Butterworth.
    low_pass: [Biquad; 2],
    /// The phone recogniser's front end, when asked for.
    cepstra: Option<crate::phones::frontend::Frontend>,
    /// The voicing cue's weights; the bundled ones when `None`.
    voicing: Option<VoicingModel>,
    input_samples: u64,
    next_frame: usize,
    geometry: Geometry,
    out: Frames,
}

/// Lag ranges and window sizes, fixed by the parameters.
#[derive(Clone, Copy, Debug)]
struct Geometry {
    c_lo: usize,
    c_hi: usize,
    f_lo: usize,
    f_hi: usize,
    c_n: usize,
    f_n: usize,
    /// Samples each side of a frame centre that its analysis reads.
    c_reach: i64,
    f_reach: i64,
    shift: i64,
    energy_half: i64,
}

/// Per-frame results before the voicing decision.
#[derive(Default)]
struct Frames {
    energy: Vec<f32>,
    bands: Vec<[f32; 3]>,
    /// Low-band power (linear), for the condition.
    low: Vec<f32>,
    strength: Vec<f32>,
    candidates: Vec<Vec<Candidate>>,
}

impl Analyzer {
    pub fn new(in_rate: u32, params: &PitchParams) -> Analyzer {
        let fine_rate = ANALYSIS_RATE as f64;
        let coarse_rate = fine_rate / 2.0;
        let lag_range = |rate: f64| {
            let lo = (rate / params.max_f0_hz).floor().max(2.0) as usize;
            let hi = (rate / params.min_f0_hz).ceil() as usize;
            (lo, hi.max(lo + 2))
        };
        let (c_lo, c_hi) = lag_range(coarse_rate);
        let (f_lo, f_hi) = lag_range(fine_rate);
        let c_n = (params.correlation_window_ms * 1e-3 * coarse_rate)
            .round()
            .max(4.0) as usize;
        let f_n = c_n * 2;
        let shift = (params.edge_shift_ms.max(0.0) * 1e-3 * fine_rate).round() as i64;
        let energy_half = (ENERGY_WINDOW_MS * 1e-3 * fine_rate / 2.0).round() as i64;
        let geometry = Geometry {
            c_lo,
            c_hi,
            f_lo,
            f_hi,
            c_n,
            f_n,
            c_reach: ((c_n + c_hi + 2) / 2 + 4) as i64,
            f_reach: (((f_n + f_hi + 2) / 2 + 8) as i64 + shift).max(energy_half + 1),
            shift,
            energy_half,
        };
        let filters = BANDS.map(|(c, q)| Biquad::band_pass(fine_rate, c, q));
        // Butterworth's fourth order: sections of Q 1/(2 cos(π/8)) and
        // 1/(2 cos(3π/8)).
        let low_pass = [0.541_196_1, 1.306_563]
            .map(|q| Biquad::low_pass(fine_rate, condition::LOW_BAND_HZ, q));
        Analyzer {
            params: params.clone(),
            in_rate,
            to_fine: crate::audio::Resampler::new(in_rate, ANALYSIS_RATE),
            to_coarse: crate::audio::Resampler::new(ANALYSIS_RATE, ANALYSIS_RATE / 2),
            fine: Vec::new(),
            fine_start: 0,
            coarse: Vec::new(),
            coarse_start: 0,
            band_sq: [Vec::new(), Vec::new(), Vec::new(), Vec::new()],
            filters,
            low_pass,
            cepstra: None,
            voicing: None,
            input_samples: 0,
            next_frame: 0,
            geometry,
            out: Frames::default(),
        }
    }

    /// The same analyzer computing the phone recogniser's cepstra too
    /// (for lip sync; the tracker alone does not need them).
    pub fn with_cepstra(mut self) -> Analyzer {
        self.cepstra = Some(crate::phones::frontend::Frontend::new());
        self
    }

    /// The same analyzer with other voicing-cue weights (for
    /// cross-validation; the bundled ones otherwise).
    pub fn with_voicing(mut self, model: VoicingModel) -> Analyzer {
        self.voicing = Some(model);
        self
    }

    fn fine_len(&self) -> i64 {
        self.fine_start + self.fine.len() as i64
    }

    fn coarse_len(&self) -> i64 {
        self.coarse_start + self.coarse.len() as i64
    }

    fn add_fine(&mut self, samples: &[f32]) {
        for &x in samples {
            for (b, f) in self.band_sq.iter_mut().zip(self.filters.iter_mut()) {
                let y = f.run(x as f64);
                b.push((y * y) as f32);
            }
            let [a, b] = &mut self.low_pass;
            let y = b.run(a.run(x as f64));
            self.band_sq[3].push((y * y) as f32);
        }
        self.fine.extend_from_slice(samples);
        if let Some(c) = self.cepstra.as_mut() {
            c.push(samples);
        }
        let mut coarse = Vec::with_capacity(samples.len() / 2 + 1);
        self.to_coarse.push(samples, &mut coarse);
        self.coarse.extend_from_slice(&coarse);
    }

    /// Adds mono samples at the input rate.
    pub fn push(&mut self, samples: &[f32]) {
        self.input_samples += samples.len() as u64;
        let mut fine = Vec::with_capacity(samples.len() + 64);
        self.to_fine.push(samples, &mut fine);
        self.add_fine(&fine);
        // Analyse every frame whose windows are complete, a block at a time.
        loop {
            let ready = self.frames_ready();
            if ready < self.next_frame + BLOCK_FRAMES {
                break;
            }
            self.analyse_frames(self.next_frame + BLOCK_FRAMES, None);
        }
    }

    /// Frames whose 16 and 8 kHz windows lie inside what has arrived.
    fn frames_ready(&self) -> usize {
        let g = &self.geometry;
        let fr = self.params.frame_rate;
        let by_fine = (self.fine_len() - 1 - g.f_reach) as f64 / ANALYSIS_RATE as f64 * fr;
        let by_coarse =
            (self.coarse_len() - 1 - g.c_reach) as f64 / (ANALYSIS_RATE / 2) as f64 * fr;
        let last = by_fine.min(by_coarse).floor();
        if last < 0.0 {
            0
        } else {
            last as usize + 1
        }
    }

    /// Analyses frames next_frame..end; `total` bounds the real signal at
    /// the end of the input (zeros beyond it).
    fn analyse_frames(&mut self, end: usize, total: Option<(i64, i64)>) {
        let first = self.next_frame;
        if end <= first {
            return;
        }
        let g = self.geometry;
        let fr = self.params.frame_rate;
        let block = self.block_signal(first, end, total);
        let fine = Correlator::new(&block.fine, g.f_n);
        let coarse = Correlator::new(&block.coarse, g.c_n);
        let mut r = vec![0.0f64; g.c_hi + 2];
        for j in first..end {
            let fc = frame_centre(j, fr, FINE_RATE) - block.fine_from;
            let cc = frame_centre(j, fr, COARSE_RATE) - block.coarse_from;
            let (energy, [b0, b1, b2, low]) = block.power(fc, g.energy_half);
            self.out.energy.push(energy);
            self.out.bands.push([b0, b1, b2]);
            self.out.low.push(low);
            let peaks = coarse_peaks(&coarse, cc, &g, &self.params, &mut r);
            let (candidates, best_r) = refine_peaks(&fine, fc, peaks, &g, &self.params);
            self.out.strength.push(best_r.max(0.0) as f32);
            self.out.candidates.push(candidates);
        }
        self.next_frame = end;
        self.drop_read_signal(end);
    }

    /// The signal frames first..end read, copied out of the buffers.
    fn block_signal(&self, first: usize, end: usize, total: Option<(i64, i64)>) -> BlockSignal {
        let g = &self.geometry;
        let fr = self.params.frame_rate;
        let fine_from = frame_centre(first, fr, FINE_RATE) - g.f_reach;
        let fine_to = frame_centre(end - 1, fr, FINE_RATE) + g.f_reach;
        let coarse_from = frame_centre(first, fr, COARSE_RATE) - g.c_reach;
        let coarse_to = frame_centre(end - 1, fr, COARSE_RATE) + g.c_reach;
        let fine_len = total.map(|t| t.0);
        let coarse_len = total.map(|t| t.1);
        let fine_span =
            |buf: &[f32]| padded_span(buf, self.fine_start, fine_from, fine_to, fine_len);
        BlockSignal {
            fine: fine_span(&self.fine),
            fine_from,
            coarse: padded_span(
                &self.coarse,
                self.coarse_start,
                coarse_from,
                coarse_to,
                coarse_len,
            ),
            coarse_from,
            bands: self.band_sq.iter().map(|b| fine_span(b)).collect(),
        }
    }

    /// Drops the signal no frame from `end` on reads.
    fn drop_read_signal(&mut self, end: usize) {
        let g = self.geometry;
        let fr = self.params.frame_rate;
        let keep16 = frame_centre(end, fr, FINE_RATE) - g.f_reach - 1;
        let keep8 = frame_centre(end, fr, COARSE_RATE) - g.c_reach - 1;
        let drop16 = (keep16 - self.fine_start).clamp(0, self.fine.len() as i64) as usize;
        if drop16 > 0 {
            self.fine.drain(..drop16);
            for b in &mut self.band_sq {
                b.drain(..drop16);
            }
            self.fine_start += drop16 as i64;
        }
        let drop8 = (keep8 - self.coarse_start).clamp(0, self.coarse.len() as i64) as usize;
        if drop8 > 0 {
            self.coarse.drain(..drop8);
            self.coarse_start += drop8 as i64;
        }
    }

    /// Ends the input: analyses the last frames and chooses the path.
    pub fn finish(mut self) -> PitchTrack {
        self.analyse_rest();
        let model = self.voicing.take();
        let model = model.as_ref().unwrap_or_else(|| VoicingModel::bundled());
        let mut track = decide(std::mem::take(&mut self.out), &self.params, model);
        if let Some(c) = self.cepstra.take() {
            track.cepstra = c.cepstra;
        }
        track
    }

    /// Ends the input and returns each frame's voicing evidence instead of a
    /// track (for fitting the voicing cue).
    pub fn finish_cues(mut self) -> Vec<voicing::Cues> {
        self.analyse_rest();
        first_pass(self.out, &self.params).cues()
    }

    /// Flushes the resamplers and analyses the frames still waiting.
    fn analyse_rest(&mut self) {
        let mut fine = Vec::new();
        self.to_fine.finish(&mut fine);
        self.add_fine(&fine);
        let mut coarse = Vec::new();
        self.to_coarse.finish(&mut coarse);
        self.coarse.extend_from_slice(&coarse);
        let seconds = self.input_samples as f64 / self.in_rate as f64;
        let frames = frame_count(seconds, self.params.frame_rate);
        let total = (self.fine_len(), self.coarse_len());
        while self.next_frame < frames {
            let end = (self.next_frame + BLOCK_FRAMES).min(frames);
            self.analyse_frames(end, Some(total));
        }
    }
}

/// The fine pass's rate, and the coarse pass's (half of it), Hz.
const FINE_RATE: f64 = ANALYSIS_RATE as f64;
const COARSE_RATE: f64 = FINE_RATE / 2.0;

/// The sample at `rate` nearest the centre of frame `j`.
fn frame_centre(j: usize, frame_rate: f64, rate: f64) -> i64 {
    (j as f64 / frame_rate * rate).round() as i64
}

/// A contiguous copy of samples `from..=to` of a buffer that holds the
/// signal from sample `start`: zeros before sample 0, from sample `len` on
/// (the end of the input, when known) and wherever the buffer has nothing.
fn padded_span(buf: &[f32], start: i64, from: i64, to: i64, len: Option<i64>) -> Vec<f32> {
    (from..=to)
        .map(|i| {
            let inside = i >= 0 && len.is_none_or(|n| i < n);
            if inside && i >= start && ((i - start) as usize) < buf.len() {
                buf[(i - start) as usize]
            } else {
                0.0
            }
        })
        .collect()
}

/// What one block of frames reads: the 16 kHz signal and its squared band
/// outputs from sample `fine_from`, the 8 kHz signal from `coarse_from`.
struct BlockSignal {
    fine: Vec<f32>,
    fine_from: i64,
    coarse: Vec<f32>,
    coarse_from: i64,
    bands: Vec<Vec<f32>>,
}

impl BlockSignal {
    /// Energy (dB) and mean band powers (the [`BANDS`], then the low band)
    /// over the window of `energy_half` samples either side of `fc` (an
    /// index into `fine`).
    fn power(&self, fc: i64, energy_half: i64) -> (f32, [f32; 4]) {
        let (a, b) = ((fc - energy_half) as usize, (fc + energy_half) as usize);
        let width = (2 * energy_half) as f64;
        let power: f64 = self.fine[a..b]
            .iter()
            .map(|v| (*v as f64) * (*v as f64))
            .sum::<f64>()
            / width;
        let energy = (10.0 * (power + 1e-12).log10()) as f32;
        let bands = std::array::from_fn(|k| {
            (self.bands[k][a..b].iter().map(|v| *v as f64).sum::<f64>() / width) as f32
        });
        (energy, bands)
    }
}

/// The coarse pass of one frame (centre `cc`): the correlation peaks over
/// the whole lag range at or above the candidate threshold, best first, at
/// most `max_candidates`. `r` is scratch space of `c_hi + 2` values.
fn coarse_peaks(
    coarse: &Correlator,
    cc: i64,
    g: &Geometry,
    p: &PitchParams,
    r: &mut [f64],
) -> Vec<(usize, f64)> {
    for (lag, slot) in r.iter_mut().enumerate().take(g.c_hi + 2).skip(g.c_lo - 1) {
        *slot = coarse.nccf(cc, lag);
    }
    let mut peaks: Vec<(usize, f64)> = (g.c_lo..=g.c_hi)
        .filter(|&k| r[k] >= p.candidate_threshold && r[k] >= r[k - 1] && r[k] > r[k + 1])
        .map(|k| (k, r[k]))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(p.max_candidates);
    peaks
}

/// The fine pass of one frame (centre `fc`): each coarse peak refined at
/// 16 kHz, also measured `shift` either side of the centre (before, at,
/// after), to a sub-sample lag; peaks that refine onto one F0 count once.
/// Returns the candidates and the best correlation among them.
fn refine_peaks(
    fine: &Correlator,
    fc: i64,
    peaks: Vec<(usize, f64)>,
    g: &Geometry,
    p: &PitchParams,
) -> (Vec<Candidate>, f64) {
    let sides_at = |lag: usize| -> [f64; 3] {
        let centred = fine.nccf(fc, lag);
        if g.shift == 0 {
            return [centred; 3];
        }
        [
            fine.nccf(fc - g.shift, lag),
            centred,
            fine.nccf(fc + g.shift, lag),
        ]
    };
    let best_of = |[before, at, after]: [f64; 3]| at.max(before).max(after);
    let r_at = |lag: usize| best_of(sides_at(lag));
    let mut frame_candidates: Vec<Candidate> = Vec::with_capacity(peaks.len());
    let mut best_r = 0.0f64;
    for (k, _) in peaks {
        let centre = 2 * k;
        let lo = centre.saturating_sub(2).max(g.f_lo);
        let hi = (centre + 2).min(g.f_hi);
        let mut best = (lo, f64::NEG_INFINITY, [0.0; 3]);
        for lag in lo..=hi {
            let sides = sides_at(lag);
            let v = best_of(sides);
            if v > best.1 {
                best = (lag, v, sides);
            }
        }
        let (lag, v, sides) = best;
        let offset = if lag > g.f_lo && lag < g.f_hi {
            parabolic(r_at(lag - 1), v, r_at(lag + 1))
        } else {
            0.0
        };
        let lag_f = lag as f64 + offset;
        let f0 = FINE_RATE / lag_f;
        if frame_candidates
            .iter()
            .any(|c| (c.f0 / f0).ln().abs() < 0.02)
        {
            continue; // two coarse peaks refined onto one
        }
        best_r = best_r.max(v);
        let cost = 1.0 - v * (1.0 - p.lag_weight * lag_f / g.f_hi as f64);
        frame_candidates.push(Candidate {
            f0,
            cost,
            r: v,
            sides,
        });
    }
    (frame_candidates, best_r)
}

/// The search state after the first pass: candidates with their quiet
/// penalty, the first pass's path and the speaker's F0 range from it, and
/// the parameters as the recording's condition adjusted them.
struct FirstPass {
    frames: Frames,
    params: PitchParams,
    condition: Condition,
    f0: Vec<f32>,
    /// Second-pass F0 range, when the first pass found enough voicing.
    range: Option<(f64, f64)>,
}

/// The first pass: every candidate, voicing from the correlation alone,
/// with the parameters the recording's condition calls for.
fn first_pass(mut frames: Frames, params: &PitchParams) -> FirstPass {
    let condition = Condition::assess(&frames.energy, &frames.bands, &frames.low, params);
    let params = &condition.adjust(params);
    // The levels quiet frames are measured against: the reference
    // (100th percentile: the loudest frame) and the noise floor.
    let loudest = crate::stats::percentile(&frames.energy, params.reference_percentile) as f64;
    let floor = crate::stats::percentile(&frames.energy, params.noise_floor_percentile) as f64;
    if params.noise_subtraction > 0.0 {
        subtract_noise_floor(&mut frames, floor, params);
    }
    let gate = (loudest - params.silence_db).min(floor + params.silence_floor_db);
    for (frame, e) in frames.candidates.iter_mut().zip(&frames.energy) {
        // Quiet frames: voicing made expensive in proportion to how far
        // below the silence threshold they fall.
        let below = (gate - *e as f64).max(0.0);
        let quiet = (below / 10.0).min(1.0);
        for c in frame.iter_mut() {
            c.cost += quiet;
        }
    }
    let unvoiced_cost: Vec<f64> = frames
        .strength
        .iter()
        .map(|s| params.voicing_bias + *s as f64)
        .collect();
    let f0 = choose_path(&frames.candidates, &unvoiced_cost, &frames.energy, params);
    let mut voiced: Vec<f32> = f0.iter().copied().filter(|v| *v > 0.0).collect();
    let range = (params.speaker_range_octaves > 0.0 && voiced.len() >= 50).then(|| {
        voiced.sort_by(f32::total_cmp);
        let median = voiced[voiced.len() / 2] as f64;
        let factor = 2f64.powf(params.speaker_range_octaves);
        (median / factor, median * factor)
    });
    FirstPass {
        frames,
        params: params.clone(),
        condition,
        f0,
        range,
    }
}

/// Raises each frame's correlations (and its strength) as if the noise
/// floor's power, a share `noise_subtraction` of it, were not in the frame:
/// white noise adds its power to both windows' energies but, on average,
/// nothing to their product at a lag, so a periodic frame at power P over
/// a floor F correlates about (P − F)/P as well as it would alone. The
/// gain is capped at `max_noise_gain`, and no correlation passes 1.
fn subtract_noise_floor(frames: &mut Frames, floor_db: f64, params: &PitchParams) {
    let cap = 1.0 / params.max_noise_gain;
    let frames_iter = frames
        .candidates
        .iter_mut()
        .zip(frames.strength.iter_mut())
        .zip(&frames.energy);
    for ((frame, strength), e) in frames_iter {
        let share = params.noise_subtraction * 10f64.powf((floor_db - *e as f64) / 10.0);
        let gain = 1.0 / (1.0 - share).max(cap);
        let lift = |r: f64| (r * gain).min(1.0);
        for c in frame.iter_mut() {
            // cost = 1 − r·(lag factor): keep the lag factor.
            let lag_factor = if c.r > 0.0 { (1.0 - c.cost) / c.r } else { 0.0 };
            c.r = lift(c.r);
            c.sides = c.sides.map(lift);
            c.cost = 1.0 - c.r * lag_factor;
        }
        *strength = lift(*strength as f64) as f32;
    }
}

impl FirstPass {
    fn in_range(&self, f0: f64) -> bool {
        self.range.is_none_or(|(lo, hi)| (lo..=hi).contains(&f0))
    }

    /// Each frame's evidence for the voicing cue ([`voicing::CUE_NAMES`]).
    fn cues(&self) -> Vec<voicing::Cues> {
        let Frames {
            energy,
            bands,
            candidates,
            ..
        } = &self.frames;
        // The upper median of a per-frame value over the first pass's
        // voiced frames (None when none is voiced).
        let voiced_median = |value: &dyn Fn(usize) -> f64| {
            let mut v: Vec<f64> = (0..energy.len())
                .filter(|&j| self.f0[j] > 0.0)
                .map(value)
                .collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied()
        };
        // Levels are taken relative to the median voiced level (the
        // loudest frame's where none is voiced).
        let reference = voiced_median(&|j| energy[j] as f64)
            .unwrap_or_else(|| energy.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64);
        // Spectral tilt: band powers against the 4.5 kHz band's, taken
        // relative to their median over the same voiced frames, so a
        // microphone's or channel's own tilt does not shift the cue.
        let ln = |p: f32| (p as f64 + 1e-12).ln();
        let tilt = |j: usize, k: usize| (ln(bands[j][k]) - ln(bands[j][2])) / 5.0;
        let tilt_reference = [0, 1].map(|k| voiced_median(&|j| tilt(j, k)).unwrap_or(0.0));
        (0..energy.len())
            .map(|j| {
                let frame = &candidates[j];
                let best = frame.iter().max_by(|a, b| a.r.total_cmp(&b.r));
                let (r, [before, at, after]) = best.map_or((0.0, [0.0; 3]), |c| (c.r, c.sides));
                let in_range = frame
                    .iter()
                    .filter(|c| self.in_range(c.f0))
                    .map(|c| c.r)
                    .fold(0.0, f64::max);
                let step = if j == 0 {
                    0.0
                } else {
                    energy[j] - energy[j - 1]
                };
                [
                    r,
                    before,
                    at,
                    after,
                    in_range,
                    ((energy[j] as f64 - reference) / 10.0).max(-6.0),
                    tilt(j, 0) - tilt_reference[0],
                    tilt(j, 1) - tilt_reference[1],
                    frame.len().min(6) as f64 / 6.0,
                    step as f64 / 10.0,
                ]
            })
            .collect()
    }

    /// The second pass: candidates within the speaker's range only, voicing
    /// from the best of them plus the weighted voicing cue.
    fn second_pass(mut self, log_odds: Option<&[f64]>) -> PitchTrack {
        let params = &self.params;
        if self.range.is_some() || log_odds.is_some() {
            let mut candidates = std::mem::take(&mut self.frames.candidates);
            let unvoiced_cost: Vec<f64> = candidates
                .iter_mut()
                .enumerate()
                .map(|(j, frame)| {
                    frame.retain(|c| self.in_range(c.f0));
                    let best = frame.iter().map(|c| c.r).fold(0.0, f64::max);
                    let cue = log_odds.map_or(0.0, |z| params.voicing_cue_weight * z[j]);
                    params.voicing_bias + best + cue
                })
                .collect();
            self.f0 = choose_path(&candidates, &unvoiced_cost, &self.frames.energy, params);
        }
        let Frames {
            energy,
            bands,
            strength,
            ..
        } = self.frames;
        PitchTrack {
            f0_hz: self.f0,
            strength,
            energy_db: energy,
            bands,
            cepstra: Vec::new(),
            condition: self.condition,
        }
    }
}

/// The voicing decision and the F0 path, from the per-frame analysis: a
/// first pass over every candidate finds the speaker's range; a second
/// within it (candidates more than `speaker_range_octaves` from the first
/// pass's median voiced F0 are formant ringing or sub-harmonics), its
/// voicing cost from the best remaining correlation and the voicing cue.
fn decide(out: Frames, params: &PitchParams, model: &VoicingModel) -> PitchTrack {
    let first = first_pass(out, params);
    if params.voicing_cue_weight == 0.0 {
        return first.second_pass(None);
    }
    let log_odds = model.log_odds(&first.cues());
    first.second_pass(Some(&log_odds))
}

/// Viterbi over each frame's candidates plus an unvoiced state.
fn choose_path(
    candidates: &[Vec<Candidate>],
    unvoiced_cost: &[f64],
    energy: &[f32],
    params: &PitchParams,
) -> Vec<f32> {
    let frames = candidates.len();
    if frames == 0 {
        return Vec::new();
    }
    let ln2 = std::f64::consts::LN_2;
    let pitch_cost = |a: f64, b: f64| {
        let d = (b / a).ln().abs();
        (params.frequency_weight * d)
            .min(params.octave_jump_cost + params.frequency_weight * (d - ln2).abs())
    };
    // Amplitude ratio across frame j (after / before), from 25 ms RMS.
    let rise = |j: usize| -> f64 {
        let before = energy[j.saturating_sub(2)] as f64;
        let after = energy[(j + 1).min(frames - 1)] as f64;
        10f64.powf(((after - before) / 20.0).clamp(-3.0, 3.0))
    };
    // State 0 is unvoiced; state i + 1 is candidate i.
    let mut cost: Vec<f64> = std::iter::once(unvoiced_cost[0])
        .chain(candidates[0].iter().map(|c| c.cost))
        .collect();
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(frames);
    back.push(vec![0; cost.len()]);
    for j in 1..frames {
        let prev = &candidates[j - 1];
        let cur = &candidates[j];
        let rr = rise(j);
        let onset = params.voicing_switch_cost + params.voicing_switch_energy / rr;
        let offset = params.voicing_switch_cost + params.voicing_switch_energy * rr;
        let mut next = Vec::with_capacity(cur.len() + 1);
        let mut ptr = Vec::with_capacity(cur.len() + 1);
        // To unvoiced.
        let mut best = (0, cost[0]);
        for (i, _) in prev.iter().enumerate() {
            let v = cost[i + 1] + offset;
            if v < best.1 {
                best = (i + 1, v);
            }
        }
        next.push(best.1 + unvoiced_cost[j]);
        ptr.push(best.0);
        // To each voiced candidate.
        for c in cur {
            let mut best = (0, cost[0] + onset);
            for (i, p) in prev.iter().enumerate() {
                let v = cost[i + 1] + pitch_cost(p.f0, c.f0);
                if v < best.1 {
                    best = (i + 1, v);
                }
            }
            next.push(best.1 + c.cost);
            ptr.push(best.0);
        }
        cost = next;
        back.push(ptr);
    }
    let mut state = cost
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let mut f0 = vec![0.0f32; frames];
    for j in (0..frames).rev() {
        if state > 0 {
            f0[j] = candidates[j][state - 1].f0 as f32;
        }
        state = back[j][state];
    }
    f0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn voice(rate: u32, seconds: f64, f0: impl Fn(f64) -> f64) -> Audio {
        let n = (rate as f64 * seconds) as usize;
        let mut phase = 0.0f64;
        let samples = (0..n)
            .map(|i| {
                let t = i as f64 / rate as f64;
                phase += std::f64::consts::TAU * f0(t) / rate as f64;
                // A few harmonics with falling amplitude, like a glottal source.
                let v: f64 = (1..=8).map(|h| (h as f64 * phase).sin() / h as f64).sum();
                (0.2 * v) as f32
            })
            .collect();
        Audio { rate, samples }
    }

    #[test]
    fn steady_and_gliding_tones_are_tracked() {
        for (rate, hz) in [(16_000, 100.0), (44_100, 220.0), (8_000, 330.0)] {
            let a = voice(rate, 0.6, |_| hz);
            let p = track_pitch(&a, &PitchParams::default());
            let mid = &p.f0_hz[10..p.f0_hz.len() - 10];
            for f in mid {
                assert!(
                    (*f as f64 - hz).abs() < hz * 0.01,
                    "{rate} Hz rate, {hz} Hz: {f}"
                );
            }
        }
        let glide = voice(16_000, 1.0, |t| 120.0 + 100.0 * t);
        let p = track_pitch(&glide, &PitchParams::default());
        for (j, f) in p.f0_hz.iter().enumerate().skip(10).take(100) {
            let expect = 120.0 + 100.0 * j as f64 / 120.0;
            assert!(
                (*f as f64 - expect).abs() < expect * 0.02,
                "frame {j}: {f} vs {expect}"
            );
        }
    }

    #[test]
    fn silence_and_noise_are_unvoiced() {
        let silence = Audio {
            rate: 16_000,
            samples: vec![0.0; 16_000],
        };
        let p = track_pitch(&silence, &PitchParams::default());
        assert!(p.f0_hz.iter().all(|f| *f == 0.0));
        // White noise from a fixed LCG.
        let mut s = 12345u32;
        let noise = Audio {
            rate: 16_000,
            samples: (0..16_000)
                .map(|_| {
                    s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    (s >> 8) as f32 / (1u32 << 24) as f32 - 0.5
                })
                .collect(),
        };
        let p = track_pitch(&noise, &PitchParams::default());
        let voiced = p.f0_hz.iter().filter(|f| **f > 0.0).count();
        assert!(
            voiced * 10 < p.f0_hz.len(),
            "{voiced} of {} voiced",
            p.f0_hz.len()
        );
    }

    #[test]
    fn frames_are_centred_on_multiples_of_the_frame_period() {
        // Tone from 0.5 s on: the first voiced frame is near 0.5 * 120 = 60.
        let a = voice(16_000, 1.0, |_| 150.0);
        let mut samples = a.samples.clone();
        for s in samples.iter_mut().take(8_000) {
            *s = 0.0;
        }
        let p = track_pitch(
            &Audio {
                rate: 16_000,
                samples,
            },
            &PitchParams::default(),
        );
        let first = p.f0_hz.iter().position(|f| *f > 0.0).unwrap();
        assert!((57..=62).contains(&first), "first voiced frame {first}");
        assert_eq!(p.f0_hz.len(), 121);
    }
}
