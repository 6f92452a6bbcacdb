//! The recogniser's front end: mel-frequency cepstra exactly as the Sphinx
//! model's `feat.params` asks (the settings it was trained with), then
//! cepstral mean normalisation and the `1s_c_d_dd` feature: cepstra, their
//! ±2-frame differences and the differences of ±1-frame differences.
//!
//! Per 10 ms frame (160 samples at 16 kHz) of 410 samples (25.625 ms):
//! pre-emphasis 0.97, a Hamming window, a 512-point power spectrum, 25
//! triangular mel filters from 130 to 6800 Hz (edges rounded to FFT bins,
//! each of unit area, the Sphinx construction), natural log (−10 for an
//! empty band), a DCT-II with orthonormal scaling, and a sine lifter of 22;
//! 13 coefficients. Samples are scaled to 16-bit range first, as Sphinx
//! reads them.
//!
//! Each band's energy has the expected energy of one-LSB white noise added
//! (what dithering by ±1 of 16 bits would add on average, without the
//! randomness): digital silence, which synthetic speech such as espeak-ng
//! writes in its pauses and stop closures, then reads as a very quiet room
//! rather than as the −10 floor of an empty band, far outside anything the
//! model was trained on. Recordings are never that quiet, so their cepstra
//! barely change (a voiced sound at −20 dB by less than 0.01).

use realfft::RealFftPlanner;
use std::sync::Arc;

/// Sample rate the front end reads.
pub const RATE: u32 = 16_000;
/// Cepstral frames per second.
pub const FRAME_RATE: f64 = 100.0;
/// Cepstral coefficients per frame.
pub const CEPSTRA: usize = 13;
/// Feature dimension (cepstra, deltas, double deltas).
pub const FEATURE_DIM: usize = 3 * CEPSTRA;

const FRAME_SHIFT: usize = 160;
const FRAME_SIZE: usize = 410;
const FFT_SIZE: usize = 512;
const FILTERS: usize = 25;
const LOWER_HZ: f64 = 130.0;
const UPPER_HZ: f64 = 6800.0;
const PRE_EMPHASIS: f32 = 0.97;
const LIFTER: f64 = 22.0;
/// Variance of the noise floor, in squared 16-bit steps: uniform noise of
/// ±1 step (1/3).
const NOISE_FLOOR_VARIANCE: f64 = 1.0 / 3.0;
/// Cepstral mean normalisation window, seconds each side of a frame.
const CMN_REACH_S: f64 = 1.5;

/// Time of the centre of cepstral frame `i`, seconds.
pub fn frame_time(i: usize) -> f64 {
    (i * FRAME_SHIFT) as f64 / RATE as f64 + FRAME_SIZE as f64 / 2.0 / RATE as f64
}

struct MelFilter {
    start: usize,
    coeffs: Vec<f32>,
    /// The band's expected energy from the noise floor.
    floor: f64,
}

fn mel(hz: f64) -> f64 {
    2595.0 * (1.0 + hz / 700.0).log10()
}

fn mel_inverse(m: f64) -> f64 {
    700.0 * (10f64.powf(m / 2595.0) - 1.0)
}

fn mel_filters() -> Vec<MelFilter> {
    let (lo, hi) = (mel(LOWER_HZ), mel(UPPER_HZ));
    let width = (hi - lo) / (FILTERS + 1) as f64;
    let bin_hz = RATE as f64 / FFT_SIZE as f64;
    (0..FILTERS)
        .map(|i| {
            let edge = |j: usize| {
                let f = mel_inverse(lo + (i + j) as f64 * width);
                (f / bin_hz + 0.5).floor() * bin_hz
            };
            let (left, centre, right) = (edge(0), edge(1), edge(2));
            let mut start = None;
            let mut coeffs = Vec::new();
            for k in 0..=FFT_SIZE / 2 {
                let hz = k as f64 * bin_hz;
                if hz < left {
                    continue;
                }
                if hz > right || k == FFT_SIZE / 2 {
                    break;
                }
                start.get_or_insert(k);
                let up = (hz - left) / (centre - left) * 2.0 / (right - left);
                let down = (right - hz) / (right - centre) * 2.0 / (right - left);
                coeffs.push(up.min(down) as f32);
            }
            let start = start.unwrap_or(0);
            let floor = coeffs
                .iter()
                .enumerate()
                .map(|(j, c)| *c as f64 * noise_power(start + j))
                .sum();
            MelFilter {
                start,
                coeffs,
                floor,
            }
        })
        .collect()
}

/// Expected power in FFT bin `k` of white noise of [`NOISE_FLOOR_VARIANCE`]
/// after the pre-emphasis and the Hamming window.
fn noise_power(k: usize) -> f64 {
    let w = std::f64::consts::TAU * k as f64 / FFT_SIZE as f64;
    let a = PRE_EMPHASIS as f64;
    let emphasis = 1.0 + a * a - 2.0 * a * w.cos();
    let window: f64 = hamming().iter().map(|v| (*v as f64).powi(2)).sum();
    NOISE_FLOOR_VARIANCE * emphasis * window
}

/// The analysis window.
fn hamming() -> Vec<f32> {
    (0..FRAME_SIZE)
        .map(|i| {
            let i = i.min(FRAME_SIZE - 1 - i);
            (0.54 - 0.46 * (std::f64::consts::TAU * i as f64 / (FRAME_SIZE - 1) as f64).cos())
                as f32
        })
        .collect()
}

/// Streaming cepstra: push 16 kHz samples, take the frames.
pub struct Frontend {
    window: Vec<f32>,
    filters: Vec<MelFilter>,
    /// `[i][j]`: DCT basis with its scaling and the lifter folded in.
    dct: Vec<[f32; FILTERS]>,
    fft: Arc<dyn realfft::RealToComplex<f32>>,
    buffer: Vec<f32>,
    /// The pre-emphasised signal not yet framed (the next frame starts at
    /// its first sample).
    pending: Vec<f32>,
    last: f32,
    noise_floor: bool,
    scratch_in: Vec<f32>,
    scratch_out: Vec<realfft::num_complex::Complex<f32>>,
    pub cepstra: Vec<[f32; CEPSTRA]>,
}

impl Default for Frontend {
    fn default() -> Self {
        Frontend::new()
    }
}

impl Frontend {
    pub fn new() -> Frontend {
        let window = hamming();
        let n = FILTERS as f64;
        let dct = (0..CEPSTRA)
            .map(|i| {
                let scale = if i == 0 {
                    (1.0 / n).sqrt()
                } else {
                    (2.0 / n).sqrt()
                };
                let lifter = 1.0 + LIFTER / 2.0 * (i as f64 * std::f64::consts::PI / LIFTER).sin();
                std::array::from_fn(|j| {
                    ((std::f64::consts::PI / n * i as f64 * (j as f64 + 0.5)).cos()
                        * scale
                        * lifter) as f32
                })
            })
            .collect();
        let fft = RealFftPlanner::<f32>::new().plan_fft_forward(FFT_SIZE);
        let scratch_in = fft.make_input_vec();
        let scratch_out = fft.make_output_vec();
        Frontend {
            window,
            filters: mel_filters(),
            dct,
            fft,
            buffer: Vec::new(),
            pending: Vec::new(),
            last: 0.0,
            noise_floor: true,
            scratch_in,
            scratch_out,
            cepstra: Vec::new(),
        }
    }

    /// Without the noise floor (the front end before it, kept to measure
    /// what the floor changes): empty bands read −10.
    pub fn without_noise_floor(mut self) -> Frontend {
        self.noise_floor = false;
        self
    }

    /// Adds samples at 16 kHz (full scale ±1).
    pub fn push(&mut self, samples: &[f32]) {
        for &x in samples {
            let x = x * 32768.0;
            self.pending.push(x - PRE_EMPHASIS * self.last);
            self.last = x;
        }
        let mut at = 0;
        while self.pending.len() - at >= FRAME_SIZE {
            self.frame(at);
            at += FRAME_SHIFT;
        }
        self.pending.drain(..at);
    }

    fn frame(&mut self, at: usize) {
        let frame = &self.pending[at..at + FRAME_SIZE];
        self.scratch_in.fill(0.0);
        for ((o, x), w) in self.scratch_in.iter_mut().zip(frame).zip(&self.window) {
            *o = x * w;
        }
        // The plan's sizes are fixed at construction, so this cannot fail.
        let _ = self
            .fft
            .process(&mut self.scratch_in, &mut self.scratch_out);
        self.buffer.clear();
        self.buffer
            .extend(self.scratch_out.iter().map(|c| c.re * c.re + c.im * c.im));
        let mut log_mel = [0f32; FILTERS];
        for (slot, f) in log_mel.iter_mut().zip(&self.filters) {
            let e: f64 = f
                .coeffs
                .iter()
                .zip(&self.buffer[f.start..])
                .map(|(c, p)| (*c as f64) * (*p as f64))
                .sum();
            let e = if self.noise_floor { e + f.floor } else { e };
            *slot = if e > 0.0 { e.ln() as f32 } else { -10.0 };
        }
        self.cepstra.push(std::array::from_fn(|i| {
            self.dct[i].iter().zip(&log_mel).map(|(a, b)| a * b).sum()
        }));
    }
}

/// Cepstra of a whole 16 kHz signal.
pub fn cepstra(samples: &[f32]) -> Vec<[f32; CEPSTRA]> {
    let mut f = Frontend::new();
    f.push(samples);
    f.cepstra
}

/// Recogniser features from cepstra: each coefficient less its mean over
/// ±1.5 s (Sphinx subtracts the utterance mean; a moving window serves long
/// recordings the same way), then the `1s_c_d_dd` streams (edges repeat the
/// first and last frames).
pub fn features(cepstra: &[[f32; CEPSTRA]]) -> Vec<[f32; FEATURE_DIM]> {
    let n = cepstra.len();
    if n == 0 {
        return Vec::new();
    }
    let reach = (CMN_REACH_S * FRAME_RATE) as usize;
    let mut prefix = vec![[0f64; CEPSTRA]; n + 1];
    for i in 0..n {
        for d in 0..CEPSTRA {
            prefix[i + 1][d] = prefix[i][d] + cepstra[i][d] as f64;
        }
    }
    let normed: Vec<[f32; CEPSTRA]> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(reach), (i + reach + 1).min(n));
            std::array::from_fn(|d| {
                cepstra[i][d] - ((prefix[b][d] - prefix[a][d]) / (b - a) as f64) as f32
            })
        })
        .collect();
    let at = |i: isize| normed[i.clamp(0, n as isize - 1) as usize];
    (0..n as isize)
        .map(|i| {
            let mut f = [0f32; FEATURE_DIM];
            let (c, p2, m2) = (at(i), at(i + 2), at(i - 2));
            let (p3, m1, p1, m3) = (at(i + 3), at(i - 1), at(i + 1), at(i - 3));
            for d in 0..CEPSTRA {
                f[d] = c[d];
                f[CEPSTRA + d] = p2[d] - m2[d];
                f[2 * CEPSTRA + d] = (p3[d] - m1[d]) - (p1[d] - m3[d]);
            }
            f
        })
        .collect()
}
