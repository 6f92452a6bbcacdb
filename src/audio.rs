//! Audio input: WAV decoding (8/16/24/32-bit integer PCM and 32-bit float,
//! any channel count, 8 to 192 kHz), mixing to mono, and resampling to the
//! analysis rate, so later stages see one mono `f32` signal at a known rate.
//!
//! Resampling is band-limited: a Hann-windowed sinc with 16 zero crossings
//! each side, its cut-off at the lower Nyquist frequency (a little below,
//! 0.95, so the transition band stays out of the pass band).

use std::io::{Read, Seek};

/// Rates outside this range are refused as not plausible speech audio.
pub const MIN_RATE: u32 = 8_000;
pub const MAX_RATE: u32 = 192_000;

#[derive(Debug, thiserror::Error)]
pub enum AudioError {
    #[error("{name}: {message}")]
    Invalid { name: String, message: String },
}

/// Mono audio.
#[derive(Clone, Debug, PartialEq)]
pub struct Audio {
    pub rate: u32,
    pub samples: Vec<f32>,
}

impl Audio {
    pub fn duration(&self) -> f64 {
        self.samples.len() as f64 / self.rate as f64
    }
}

/// Decodes a WAV stream and mixes it to mono (mean of the channels, full
/// scale = ±1). `name` (usually the path) appears in errors.
pub fn read_wav(reader: impl Read + Seek, name: &str) -> Result<Audio, AudioError> {
    let invalid = |message: String| AudioError::Invalid {
        name: name.to_string(),
        message,
    };
    let wav = hound::WavReader::new(reader)
        .map_err(|e| invalid(format!("not a readable WAV file: {e}")))?;
    let spec = wav.spec();
    if spec.channels == 0 {
        return Err(invalid("WAV header declares 0 channels".into()));
    }
    if !(MIN_RATE..=MAX_RATE).contains(&spec.sample_rate) {
        return Err(invalid(format!(
            "sample rate {} Hz is outside {MIN_RATE}..{MAX_RATE} Hz",
            spec.sample_rate
        )));
    }
    let channels = spec.channels as usize;
    let interleaved: Vec<f32> = match (spec.sample_format, spec.bits_per_sample) {
        (hound::SampleFormat::Float, 32) => wav
            .into_samples::<f32>()
            .collect::<Result<_, _>>()
            .map_err(|e| invalid(format!("cannot read samples: {e}")))?,
        (hound::SampleFormat::Int, bits @ (8 | 16 | 24 | 32)) => {
            let scale = 1.0 / (1u64 << (bits - 1)) as f32;
            wav.into_samples::<i32>()
                .map(|s| s.map(|v| v as f32 * scale))
                .collect::<Result<_, _>>()
                .map_err(|e| invalid(format!("cannot read samples: {e}")))?
        }
        (format, bits) => {
            return Err(invalid(format!(
                "unsupported sample format: {bits}-bit {} (expected 8/16/24/32-bit integer or 32-bit float)",
                if format == hound::SampleFormat::Float { "float" } else { "integer" }
            )))
        }
    };
    if interleaved.iter().any(|s| !s.is_finite()) {
        return Err(invalid("samples contain NaN or infinity".into()));
    }
    let samples: Vec<f32> = interleaved
        .chunks_exact(channels)
        .map(|frame| frame.iter().sum::<f32>() / channels as f32)
        .collect();
    if samples.is_empty() {
        return Err(invalid("no samples: nothing to animate".into()));
    }
    Ok(Audio {
        rate: spec.sample_rate,
        samples,
    })
}

/// Reads a WAV file.
pub fn read_wav_file(path: &std::path::Path) -> Result<Audio, AudioError> {
    let file = std::fs::File::open(path).map_err(|e| AudioError::Invalid {
        name: path.display().to_string(),
        message: format!("cannot open: {e}"),
    })?;
    read_wav(std::io::BufReader::new(file), &path.display().to_string())
}

/// Zero crossings of the windowed sinc on each side.
const HALF_TAPS: f64 = 16.0;

/// Band-limited resampling to `rate`.
///
/// When the two rates share a large common factor (every common pair: 48k to
/// 16k, 44.1k to 16k, 20k to 16k) the output falls on few distinct phases of
/// the input grid, so the kernel is tabulated once per phase and each output
/// sample is one dot product; otherwise it is evaluated per tap.
pub fn resample(audio: &Audio, rate: u32) -> Audio {
    if audio.rate == rate {
        return audio.clone();
    }
    let ratio = rate as f64 / audio.rate as f64;
    // Cut-off relative to the input rate's Nyquist frequency.
    let cutoff = ratio.min(1.0) * 0.95;
    let half_width = HALF_TAPS / cutoff; // in input samples
    let out_len = (audio.samples.len() as f64 * ratio).round().max(1.0) as usize;
    let input = &audio.samples;
    let kernel = |t: f64| -> f64 {
        if t.abs() > half_width {
            return 0.0;
        }
        let arg = std::f64::consts::PI * t * cutoff;
        let sinc = if arg.abs() < 1e-12 {
            1.0
        } else {
            arg.sin() / arg
        };
        let window = 0.5 + 0.5 * (std::f64::consts::PI * t / half_width).cos();
        sinc * window * cutoff
    };
    // Output j sits at input position j·M/L (M/L = in/out rate, reduced).
    let g = gcd(audio.rate as u64, rate as u64);
    let (l, m) = (rate as u64 / g, audio.rate as u64 / g);
    let reach = half_width.ceil() as i64;
    let taps = (2 * reach + 1) as usize;
    let table: Option<Vec<f32>> = (l <= 4096).then(|| {
        let mut t = Vec::with_capacity(l as usize * taps);
        for phase in 0..l {
            let frac = phase as f64 / l as f64;
            t.extend((-reach..=reach).map(|o| kernel(o as f64 - frac) as f32));
        }
        t
    });
    let samples = (0..out_len)
        .map(|j| {
            let num = j as u64 * m;
            let base = (num / l) as i64;
            let phase = (num % l) as usize;
            let first = (base - reach).max(0);
            let last = (base + reach).min(input.len() as i64 - 1);
            if first > last {
                return 0.0;
            }
            match &table {
                Some(t) => {
                    let k = &t[phase * taps..(phase + 1) * taps];
                    let k = &k[(first - (base - reach)) as usize..];
                    input[first as usize..=last as usize]
                        .iter()
                        .zip(k)
                        .map(|(x, w)| x * w)
                        .sum::<f32>()
                }
                None => {
                    let centre = num as f64 / l as f64;
                    (first..=last)
                        .map(|i| input[i as usize] as f64 * kernel(i as f64 - centre))
                        .sum::<f64>() as f32
                }
            }
        })
        .collect();
    Audio { rate, samples }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn wav_bytes(spec: hound::WavSpec, frames: usize, f: impl Fn(usize, usize) -> f64) -> Vec<u8> {
        let mut cursor = Cursor::new(Vec::new());
        {
            let mut w = hound::WavWriter::new(&mut cursor, spec).unwrap();
            for i in 0..frames {
                for c in 0..spec.channels as usize {
                    let v = f(i, c);
                    match spec.sample_format {
                        hound::SampleFormat::Float => w.write_sample(v as f32).unwrap(),
                        hound::SampleFormat::Int => {
                            let max = ((1i64 << (spec.bits_per_sample - 1)) - 1) as f64;
                            w.write_sample((v * max).round() as i32).unwrap()
                        }
                    }
                }
            }
            w.finalize().unwrap();
        }
        cursor.into_inner()
    }

    fn spec(channels: u16, rate: u32, bits: u16, float: bool) -> hound::WavSpec {
        hound::WavSpec {
            channels,
            sample_rate: rate,
            bits_per_sample: bits,
            sample_format: if float {
                hound::SampleFormat::Float
            } else {
                hound::SampleFormat::Int
            },
        }
    }

    #[test]
    fn every_supported_format_decodes_to_the_same_signal() {
        let sine = |i: usize, _c: usize| 0.5 * (i as f64 * 0.05).sin();
        for (bits, float) in [
            (8, false),
            (16, false),
            (24, false),
            (32, false),
            (32, true),
        ] {
            let bytes = wav_bytes(spec(1, 16_000, bits, float), 800, sine);
            let a = read_wav(Cursor::new(bytes), "t.wav").unwrap();
            assert_eq!(a.samples.len(), 800);
            let tol = if bits == 8 { 0.01 } else { 1e-4 };
            for (i, s) in a.samples.iter().enumerate() {
                assert!(
                    (*s as f64 - sine(i, 0)).abs() < tol,
                    "{bits}-bit sample {i}: {s}"
                );
            }
        }
    }

    #[test]
    fn channels_are_mixed_to_mono() {
        let bytes = wav_bytes(spec(3, 8_000, 16, false), 10, |_, c| [0.6, -0.2, 0.2][c]);
        let a = read_wav(Cursor::new(bytes), "t.wav").unwrap();
        for s in &a.samples {
            assert!((s - 0.2).abs() < 1e-3, "{s}");
        }
    }

    #[test]
    fn bad_wavs_name_the_file() {
        let e = read_wav(Cursor::new(b"RIFF....nope".to_vec()), "junk.wav").unwrap_err();
        assert!(
            e.to_string().starts_with("junk.wav: not a readable WAV"),
            "{e}"
        );
        let empty = wav_bytes(spec(1, 16_000, 16, false), 0, |_, _| 0.0);
        let e = read_wav(Cursor::new(empty), "empty.wav").unwrap_err();
        assert!(e.to_string().contains("nothing to animate"), "{e}");
        let slow = wav_bytes(spec(1, 4_000, 16, false), 10, |_, _| 0.0);
        let e = read_wav(Cursor::new(slow), "slow.wav").unwrap_err();
        assert!(e.to_string().contains("4000 Hz"), "{e}");
        let nan = wav_bytes(spec(1, 16_000, 32, true), 4, |i, _| {
            if i == 2 {
                f64::NAN
            } else {
                0.0
            }
        });
        let e = read_wav(Cursor::new(nan), "nan.wav").unwrap_err();
        assert!(e.to_string().contains("NaN"), "{e}");
    }

    /// Amplitude of a sine of frequency `hz` in `a` (least squares).
    fn tone_amplitude(a: &Audio, hz: f64) -> f64 {
        let (mut s, mut c) = (0.0, 0.0);
        let n = a.samples.len();
        let skip = n / 10; // away from the edges
        for (i, x) in a.samples.iter().enumerate().take(n - skip).skip(skip) {
            let ph = std::f64::consts::TAU * hz * i as f64 / a.rate as f64;
            s += *x as f64 * ph.sin();
            c += *x as f64 * ph.cos();
        }
        2.0 * (s * s + c * c).sqrt() / (n - 2 * skip) as f64
    }

    #[test]
    fn resampling_keeps_tones_and_removes_aliases() {
        let rate = 48_000;
        let n = rate as usize / 2;
        let tone = |hz: f64, amp: f64| {
            move |i: usize| amp * (std::f64::consts::TAU * hz * i as f64 / rate as f64).sin()
        };
        let (low, high) = (tone(440.0, 0.5), tone(11_000.0, 0.3));
        let input = Audio {
            rate,
            samples: (0..n).map(|i| (low(i) + high(i)) as f32).collect(),
        };
        let out = resample(&input, 16_000);
        assert_eq!(out.samples.len(), n / 3);
        // 440 Hz passes at its amplitude.
        assert!((tone_amplitude(&out, 440.0) - 0.5).abs() < 0.01);
        // 11 kHz is above the new Nyquist (8 kHz): it must not alias to 5 kHz.
        assert!(
            tone_amplitude(&out, 5_000.0) < 0.005,
            "{}",
            tone_amplitude(&out, 5_000.0)
        );
        // Upsampling keeps the tone too.
        let up = resample(
            &Audio {
                rate: 8_000,
                samples: (0..4_000)
                    .map(|i| {
                        (0.5 * (std::f64::consts::TAU * 300.0 * i as f64 / 8_000.0).sin()) as f32
                    })
                    .collect(),
            },
            44_100,
        );
        assert!((tone_amplitude(&up, 300.0) - 0.5).abs() < 0.01);
    }
}
