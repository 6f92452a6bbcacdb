//! Audio input: any common audio file decoded in blocks, mixed to mono, and
//! resampled to the analysis rate, so later stages see one mono `f32`
//! signal at a known rate. WAV (8/16/24/32-bit integer PCM and 32-bit float,
//! any channel count, 8 to 192 kHz) is read by `hound`, whose header checks
//! give the precise messages the robustness tests pin; WAV encodings hound
//! does not decode (A-law, µ-law, ADPCM, 64-bit float), FLAC, MP3, Ogg
//! Vorbis, M4A/AAC and ALAC, AIFF, CAF and Matroska audio are decoded by
//! `symphonia` (pure Rust). Both stream: memory stays flat on an hour of
//! audio. [`AudioStream::open`] picks the decoder from the file's first
//! bytes, not its name.
//!
//! Resampling is band-limited: a Hann-windowed sinc with 16 zero crossings
//! each side, its cut-off at the lower Nyquist frequency (a little below,
//! 0.95, so the transition band stays out of the pass band).

use std::io::{Read, Seek};
use std::path::Path;

/// Rates outside this range are refused as not plausible speech audio.
pub const MIN_RATE: u32 = 8_000;
pub const MAX_RATE: u32 = 192_000;

#[derive(Debug, thiserror::Error)]
pub enum AudioError {
    #[error("{name}: {message}")]
    Invalid { name: String, message: String },
    /// A well-formed file in an encoding this reader does not decode (WAV:
    /// A-law, µ-law, ADPCM, 64-bit float); another decoder may.
    #[error("{name}: {message}")]
    Unsupported { name: String, message: String },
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

/// A WAV file read in blocks, mixed to mono (mean of the channels, full
/// scale = ±1). Nothing is allocated from what the header claims, so a
/// header announcing hours of audio over a short file costs nothing.
pub struct WavStream<R: Read> {
    reader: hound::WavReader<R>,
    name: String,
    channels: usize,
    /// `None`: 32-bit float; `Some(scale)`: integers scaled to ±1.
    int_scale: Option<f32>,
    rate: u32,
    /// Samples (all channels) the header announces; frames read so far.
    announced: u64,
    read: u64,
}

impl WavStream<std::io::BufReader<std::fs::File>> {
    /// Opens a WAV file.
    pub fn open(path: &std::path::Path) -> Result<Self, AudioError> {
        let file = std::fs::File::open(path).map_err(|e| AudioError::Invalid {
            name: path.display().to_string(),
            message: format!("cannot open: {e}"),
        })?;
        WavStream::new(std::io::BufReader::new(file), &path.display().to_string())
    }
}

impl<R: Read> WavStream<R> {
    /// Reads and checks the header; `name` (usually the path) appears in
    /// errors.
    pub fn new(reader: R, name: &str) -> Result<Self, AudioError> {
        let invalid = |message: String| AudioError::Invalid {
            name: name.to_string(),
            message,
        };
        let wav = hound::WavReader::new(reader).map_err(|e| match e {
            hound::Error::Unsupported => AudioError::Unsupported {
                name: name.to_string(),
                message: "not a readable WAV file: the encoding is not supported (A-law, µ-law, ADPCM and other compressed formats are not; convert to PCM)".to_string(),
            },
            hound::Error::FormatError(m) if m.contains("fmt") => AudioError::Unsupported {
                name: name.to_string(),
                message: format!("not a readable WAV file: {m} (headmotion reads PCM, float, A-law and µ-law WAV, and ADPCM when its header is complete)"),
            },
            e => invalid(format!("not a readable WAV file: {e} (headmotion reads 8/16/24/32-bit integer PCM and 32-bit float)")),
        })?;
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
        let int_scale = match (spec.sample_format, spec.bits_per_sample) {
            (hound::SampleFormat::Float, 32) => None,
            (hound::SampleFormat::Int, bits @ (8 | 16 | 24 | 32)) => {
                Some(1.0 / (1u64 << (bits - 1)) as f32)
            }
            (format, bits) => {
                return Err(AudioError::Unsupported {
                    name: name.to_string(),
                    message: format!(
                        "unsupported sample format: {bits}-bit {} (expected 8/16/24/32-bit integer or 32-bit float)",
                        if format == hound::SampleFormat::Float { "float" } else { "integer" }
                    ),
                })
            }
        };
        let announced = wav.len() as u64;
        Ok(WavStream {
            reader: wav,
            name: name.to_string(),
            channels: spec.channels as usize,
            int_scale,
            rate: spec.sample_rate,
            announced,
            read: 0,
        })
    }

    pub fn rate(&self) -> u32 {
        self.rate
    }

    /// Up to `max_frames` mono samples; empty at the end.
    pub fn next_block(&mut self, max_frames: usize) -> Result<Vec<f32>, AudioError> {
        let want = max_frames * self.channels;
        let mut interleaved = Vec::with_capacity(want.min(1 << 20));
        let mut failure = None;
        match self.int_scale {
            None => {
                for v in self.reader.samples::<f32>().take(want) {
                    match v {
                        Ok(v) => interleaved.push(v),
                        Err(e) => {
                            failure = Some(e);
                            break;
                        }
                    }
                }
            }
            Some(scale) => {
                for v in self.reader.samples::<i32>().take(want) {
                    match v {
                        Ok(v) => interleaved.push(v as f32 * scale),
                        Err(e) => {
                            failure = Some(e);
                            break;
                        }
                    }
                }
            }
        }
        if let Some(e) = failure {
            let got = self.read + (interleaved.len() / self.channels) as u64;
            let announced = self.announced / self.channels as u64;
            return Err(AudioError::Invalid {
                name: self.name.clone(),
                message: match e {
                    hound::Error::IoError(_) => format!(
                        "the file ends early: the header announces {announced} samples per channel, the data holds {got} (truncated, or a wrong chunk size)"
                    ),
                    e => format!("cannot read samples: {e}"),
                },
            });
        }
        self.read += (interleaved.len() / self.channels) as u64;
        if interleaved.iter().any(|s| !s.is_finite()) {
            return Err(AudioError::Invalid {
                name: self.name.clone(),
                message: "samples contain NaN or infinity".into(),
            });
        }
        let channels = self.channels;
        Ok(interleaved
            .chunks_exact(channels)
            .map(|frame| frame.iter().sum::<f32>() / channels as f32)
            .collect())
    }
}

/// Any supported audio file read in blocks of mono samples.
pub enum AudioStream {
    Wav(WavStream<std::io::BufReader<std::fs::File>>),
    Decoded(DecodedStream),
}

impl AudioStream {
    /// Opens `path`: WAV (RIFF/RF64 and WAVE magic) through `hound`,
    /// everything else through `symphonia`.
    pub fn open(path: &Path) -> Result<AudioStream, AudioError> {
        let name = path.display().to_string();
        let mut magic = [0u8; 12];
        let n = std::fs::File::open(path)
            .and_then(|mut f| {
                let mut n = 0;
                while n < magic.len() {
                    let k = f.read(&mut magic[n..])?;
                    if k == 0 {
                        break;
                    }
                    n += k;
                }
                Ok(n)
            })
            .map_err(|e| AudioError::Invalid {
                name: name.clone(),
                message: format!("cannot open: {e}"),
            })?;
        let riff = n >= 4 && (&magic[..4] == b"RIFF" || &magic[..4] == b"RF64");
        let wav_name = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("wav") || e.eq_ignore_ascii_case("wave"));
        // A .wav that is not RIFF still goes to hound, for its message.
        if riff || wav_name {
            return match WavStream::open(path) {
                Ok(w) => Ok(AudioStream::Wav(w)),
                // Encodings hound does not decode (A-law, µ-law, ADPCM,
                // 64-bit float) go to symphonia; if it cannot either, hound's
                // message stands.
                Err(e @ AudioError::Unsupported { .. }) => DecodedStream::open(path)
                    .map(AudioStream::Decoded)
                    .map_err(|_| e),
                Err(e) => Err(e),
            };
        }
        DecodedStream::open(path).map(AudioStream::Decoded)
    }

    /// The sample rate, Hz.
    pub fn rate(&self) -> u32 {
        match self {
            AudioStream::Wav(w) => w.rate(),
            AudioStream::Decoded(d) => d.rate,
        }
    }

    /// Up to `max_frames` mono samples; empty at the end.
    pub fn next_block(&mut self, max_frames: usize) -> Result<Vec<f32>, AudioError> {
        match self {
            AudioStream::Wav(w) => w.next_block(max_frames),
            AudioStream::Decoded(d) => d.next_block(max_frames),
        }
    }

    /// Hands every block of the rest of the stream to `f`, in order;
    /// returns the number of samples.
    pub fn for_each_block(&mut self, mut f: impl FnMut(&[f32])) -> Result<u64, AudioError> {
        let mut samples = 0u64;
        loop {
            let block = self.next_block(1 << 16)?;
            if block.is_empty() {
                return Ok(samples);
            }
            samples += block.len() as u64;
            f(&block);
        }
    }
}

/// A compressed or non-WAV audio file decoded by `symphonia`, packet by
/// packet, mixed to mono.
pub struct DecodedStream {
    format: Box<dyn symphonia::core::formats::FormatReader>,
    decoder: Box<dyn symphonia::core::codecs::Decoder>,
    track: u32,
    rate: u32,
    name: String,
    /// Decoded mono samples not yet handed out.
    pending: std::collections::VecDeque<f32>,
    /// Leading samples still to drop (encoder delay).
    skip: usize,
    /// Samples still to hand out, where the container says how many the
    /// track holds (AAC in MP4: its sample table's count, less the delay).
    remaining: Option<u64>,
    done: bool,
}

impl DecodedStream {
    /// Probes the container, picks its first audio track and opens the
    /// decoder; unsupported containers and codecs are named in the error.
    pub fn open(path: &Path) -> Result<DecodedStream, AudioError> {
        use symphonia::core::codecs::{DecoderOptions, CODEC_TYPE_NULL};
        use symphonia::core::formats::FormatOptions;
        use symphonia::core::io::MediaSourceStream;
        use symphonia::core::meta::MetadataOptions;
        use symphonia::core::probe::Hint;
        let name = path.display().to_string();
        let invalid = |message: String| AudioError::Invalid {
            name: name.clone(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|e| invalid(format!("cannot open: {e}")))?;
        let mss = MediaSourceStream::new(Box::new(file), Default::default());
        let mut hint = Hint::new();
        if let Some(ext) = path.extension().and_then(|e| e.to_str()) {
            hint.with_extension(ext);
        }
        let probed = symphonia::default::get_probe()
            .format(
                &hint,
                mss,
                // Gapless: the encoder's priming and padding samples are
                // trimmed where the file says how many (LAME/Xing headers),
                // so compressed speech lines up with the original in time.
                &FormatOptions {
                    enable_gapless: true,
                    ..Default::default()
                },
                &MetadataOptions::default(),
            )
            .map_err(|_| {
                invalid(
                    "not a readable audio file (headmotion reads WAV, FLAC, MP3, Ogg Vorbis, M4A/AAC/ALAC, AIFF, CAF and Matroska audio)"
                        .into(),
                )
            })?;
        let format = probed.format;
        let track = format
            .tracks()
            .iter()
            .find(|t| {
                t.codec_params.codec != CODEC_TYPE_NULL && t.codec_params.sample_rate.is_some()
            })
            .ok_or_else(|| invalid("no audio track in the file".into()))?;
        let codec = track.codec_params.codec;
        let decoder = symphonia::default::get_codecs()
            .make(&track.codec_params, &DecoderOptions::default())
            .map_err(|_| {
                let what = symphonia::default::get_codecs()
                    .get_codec(codec)
                    .map(|d| d.short_name.to_string())
                    .unwrap_or_else(|| codec_name(codec));
                invalid(format!(
                    "the audio is {what}, which headmotion cannot decode (convert it to WAV, FLAC or MP3)"
                ))
            })?;
        let rate = track.codec_params.sample_rate.unwrap_or(0);
        // AAC carries one frame (1024 samples) of encoder delay that the MP4
        // reader neither reports nor trims; where a reader knows the delay
        // (MP3's LAME header, Ogg's granule positions) the decoder trims
        // the packets itself, and the track's frame count is then the
        // trimmed one. The MP4 sample table's count holds the real samples
        // and the delay, not the last frame's padding, so with the delay
        // taken off it ends the AAC track where the original ended.
        let delay = match track.codec_params.delay {
            None if codec == symphonia::core::codecs::CODEC_TYPE_AAC => 1024,
            _ => 0,
        };
        // (Other containers count otherwise: Matroska in milliseconds.)
        let mp4 = {
            let mut head = [0u8; 8];
            std::fs::File::open(path)
                .and_then(|mut f| f.read_exact(&mut head))
                .is_ok_and(|_| &head[4..8] == b"ftyp")
        };
        let mut remaining = track
            .codec_params
            .n_frames
            .filter(|_| mp4 && delay > 0)
            .map(|n| n.saturating_sub(delay as u64));
        // A compressed WAV (ADPCM) decodes whole blocks; its `fact` chunk
        // holds the true count of frames, which the reader replaces with
        // the data chunk's count of blocks times their frames.
        if remaining.is_none() {
            remaining = wav_fact_frames(path);
        }
        if !(MIN_RATE..=MAX_RATE).contains(&rate) {
            return Err(invalid(format!(
                "sample rate {rate} Hz is outside {MIN_RATE}..{MAX_RATE} Hz"
            )));
        }
        Ok(DecodedStream {
            track: track.id,
            format,
            decoder,
            rate,
            name,
            pending: Default::default(),
            skip: delay,
            remaining,
            done: false,
        })
    }

    /// Up to `max_frames` mono samples; empty at the end.
    pub fn next_block(&mut self, max_frames: usize) -> Result<Vec<f32>, AudioError> {
        use symphonia::core::audio::SampleBuffer;
        use symphonia::core::errors::Error;
        while self.pending.len() < max_frames && !self.done {
            let packet = match self.format.next_packet() {
                Ok(p) => p,
                Err(Error::IoError(e)) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                    self.done = true;
                    break;
                }
                Err(Error::ResetRequired) => {
                    self.done = true;
                    break;
                }
                Err(e) => {
                    return Err(AudioError::Invalid {
                        name: self.name.clone(),
                        message: format!("cannot read the audio: {e}"),
                    })
                }
            };
            if packet.track_id() != self.track {
                continue;
            }
            let decoded = match self.decoder.decode(&packet) {
                Ok(d) => d,
                // A damaged packet is skipped, as players do.
                Err(Error::DecodeError(_)) => continue,
                Err(e) => {
                    return Err(AudioError::Invalid {
                        name: self.name.clone(),
                        message: format!("cannot decode the audio: {e}"),
                    })
                }
            };
            let spec = *decoded.spec();
            let channels = spec.channels.count().max(1);
            let mut buffer = SampleBuffer::<f32>::new(decoded.capacity() as u64, spec);
            buffer.copy_interleaved_ref(decoded);
            // The decoder has applied the packet's gapless trimming (its
            // buffer holds only the frames kept); any delay left is dropped
            // here, and nothing past the track's length is handed out.
            let frames = buffer.samples().len() / channels;
            let drop = self.skip.min(frames);
            self.skip -= drop;
            let mut end = frames;
            if let Some(left) = self.remaining.as_mut() {
                end = end.min(drop + (*left).min(usize::MAX as u64) as usize);
                *left -= (end - drop) as u64;
            }
            let kept = &buffer.samples()[drop * channels..end * channels];
            for frame in kept.chunks_exact(channels) {
                let v = frame.iter().sum::<f32>() / channels as f32;
                self.pending.push_back(if v.is_finite() { v } else { 0.0 });
            }
        }
        let n = max_frames.min(self.pending.len());
        Ok(self.pending.drain(..n).collect())
    }
}

/// The frame count in a RIFF WAVE file's `fact` chunk, where the file has
/// one (compressed encodings must; PCM need not). Chunks are walked from
/// the start; a damaged header gives `None`, leaving the decoder's count.
fn wav_fact_frames(path: &Path) -> Option<u64> {
    use std::io::SeekFrom;
    let mut f = std::io::BufReader::new(std::fs::File::open(path).ok()?);
    let mut head = [0u8; 12];
    f.read_exact(&mut head).ok()?;
    if &head[0..4] != b"RIFF" || &head[8..12] != b"WAVE" {
        return None;
    }
    // A few dozen chunks at most precede the data in any real file.
    for _ in 0..64 {
        let mut chunk = [0u8; 8];
        f.read_exact(&mut chunk).ok()?;
        let len = u32::from_le_bytes([chunk[4], chunk[5], chunk[6], chunk[7]]);
        if &chunk[0..4] == b"fact" && len >= 4 {
            let mut n = [0u8; 4];
            f.read_exact(&mut n).ok()?;
            return Some(u32::from_le_bytes(n) as u64);
        }
        // Chunks are padded to an even length.
        f.seek(SeekFrom::Current(len as i64 + (len & 1) as i64))
            .ok()?;
    }
    None
}

/// Whether `path` is a raw AAC stream in ADTS frames (`.aac`): it holds no
/// count of samples, so its end is known only to within one AAC frame of
/// 1024 samples (the encoder's padding of the last frame stays in). The
/// 1024 samples of priming that encoders put first are trimmed.
pub fn length_is_approximate(path: &Path) -> bool {
    let mut head = [0u8; 2];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok_and(|_| head[0] == 0xFF && head[1] & 0xF6 == 0xF0)
}

/// A codec's name for messages when symphonia does not know it.
fn codec_name(codec: symphonia::core::codecs::CodecType) -> String {
    use symphonia::core::codecs::{
        CODEC_TYPE_DCA, CODEC_TYPE_EAC3, CODEC_TYPE_OPUS, CODEC_TYPE_SPEEX, CODEC_TYPE_WAVPACK,
    };
    let known = [
        (CODEC_TYPE_OPUS, "Opus"),
        (CODEC_TYPE_EAC3, "E-AC-3"),
        (CODEC_TYPE_DCA, "DTS"),
        (CODEC_TYPE_SPEEX, "Speex"),
        (CODEC_TYPE_WAVPACK, "WavPack"),
    ];
    known
        .iter()
        .find(|(c, _)| *c == codec)
        .map(|(_, n)| n.to_string())
        .unwrap_or_else(|| format!("an unsupported codec ({codec})"))
}

/// All the blocks `next_block` gives, as one signal; none is an error.
fn collect(
    rate: u32,
    name: &str,
    mut next_block: impl FnMut(usize) -> Result<Vec<f32>, AudioError>,
) -> Result<Audio, AudioError> {
    let mut samples = Vec::new();
    loop {
        let block = next_block(1 << 16)?;
        if block.is_empty() {
            break;
        }
        samples.extend_from_slice(&block);
    }
    if samples.is_empty() {
        return Err(AudioError::Invalid {
            name: name.to_string(),
            message: "no samples: nothing to animate".into(),
        });
    }
    Ok(Audio { rate, samples })
}

/// Reads a whole audio file of any supported format, mixed to mono.
pub fn read_audio_file(path: &Path) -> Result<Audio, AudioError> {
    let mut stream = AudioStream::open(path)?;
    let rate = stream.rate();
    collect(rate, &path.display().to_string(), |n| stream.next_block(n))
}

/// Decodes a WAV stream and mixes it to mono (mean of the channels, full
/// scale = ±1). `name` (usually the path) appears in errors.
pub fn read_wav(reader: impl Read + Seek, name: &str) -> Result<Audio, AudioError> {
    let mut stream = WavStream::new(reader, name)?;
    let rate = stream.rate;
    collect(rate, name, |n| stream.next_block(n))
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

/// Band-limited resampling to `rate` (the whole signal at once; the same
/// computation as [`Resampler`] fed in one block).
pub fn resample(audio: &Audio, rate: u32) -> Audio {
    if audio.rate == rate {
        return audio.clone();
    }
    let mut r = Resampler::new(audio.rate, rate);
    let mut samples = Vec::with_capacity((audio.samples.len() as f64 * r.ratio()) as usize + 1);
    r.push(&audio.samples, &mut samples);
    r.finish(&mut samples);
    Audio { rate, samples }
}

/// Streaming band-limited resampler: input in blocks of any size, output as
/// soon as each output sample's whole kernel support has arrived, identical
/// to resampling the whole signal at once.
///
/// When the two rates share a large common factor (every common pair: 48k to
/// 16k, 44.1k to 16k, 20k to 16k) the output falls on few distinct phases of
/// the input grid, so the kernel is tabulated once per phase and each output
/// sample is one dot product; otherwise it is evaluated per tap.
pub struct Resampler {
    l: u64,
    m: u64,
    reach: i64,
    taps: usize,
    cutoff: f64,
    half_width: f64,
    table: Option<Vec<f32>>,
    /// Input kept for outputs still to come; `buf[0]` is input `buf_start`.
    buf: Vec<f32>,
    buf_start: i64,
    total_in: i64,
    next_out: u64,
    identity: bool,
}

impl Resampler {
    pub fn new(in_rate: u32, out_rate: u32) -> Resampler {
        let ratio = out_rate as f64 / in_rate as f64;
        // Cut-off relative to the input rate's Nyquist frequency.
        let cutoff = ratio.min(1.0) * 0.95;
        let half_width = HALF_TAPS / cutoff; // in input samples
        let g = gcd(in_rate as u64, out_rate as u64);
        let (l, m) = (out_rate as u64 / g, in_rate as u64 / g);
        let reach = half_width.ceil() as i64;
        let taps = (2 * reach + 1) as usize;
        let mut r = Resampler {
            l,
            m,
            reach,
            taps,
            cutoff,
            half_width,
            table: None,
            buf: Vec::new(),
            buf_start: 0,
            total_in: 0,
            next_out: 0,
            identity: in_rate == out_rate,
        };
        if l <= 4096 && !r.identity {
            let mut t = Vec::with_capacity(l as usize * taps);
            for phase in 0..l {
                let frac = phase as f64 / l as f64;
                t.extend((-reach..=reach).map(|o| r.kernel(o as f64 - frac) as f32));
            }
            r.table = Some(t);
        }
        r
    }

    /// Output samples per input sample.
    pub fn ratio(&self) -> f64 {
        self.l as f64 / self.m as f64
    }

    fn kernel(&self, t: f64) -> f64 {
        if t.abs() > self.half_width {
            return 0.0;
        }
        let arg = std::f64::consts::PI * t * self.cutoff;
        let sinc = if arg.abs() < 1e-12 {
            1.0
        } else {
            arg.sin() / arg
        };
        let window = 0.5 + 0.5 * (std::f64::consts::PI * t / self.half_width).cos();
        sinc * window * self.cutoff
    }

    /// Output j, from input indices first..=last (global, within the
    /// buffer).
    fn output(&self, j: u64, last_available: i64) -> f32 {
        // Output j sits at input position j·M/L (M/L = in/out rate, reduced).
        let num = j * self.m;
        let base = (num / self.l) as i64;
        let phase = (num % self.l) as usize;
        let first = (base - self.reach).max(0);
        let last = (base + self.reach).min(last_available);
        if first > last {
            return 0.0;
        }
        let slice = &self.buf[(first - self.buf_start) as usize..=(last - self.buf_start) as usize];
        match &self.table {
            Some(t) => {
                let k = &t[phase * self.taps..(phase + 1) * self.taps];
                let k = &k[(first - (base - self.reach)) as usize..];
                crate::stats::dot(slice, &k[..slice.len()])
            }
            None => {
                let centre = num as f64 / self.l as f64;
                slice
                    .iter()
                    .enumerate()
                    .map(|(i, x)| *x as f64 * self.kernel((first + i as i64) as f64 - centre))
                    .sum::<f64>() as f32
            }
        }
    }

    /// Adds input; appends every output whose support is complete.
    pub fn push(&mut self, input: &[f32], out: &mut Vec<f32>) {
        if self.identity {
            out.extend_from_slice(input);
            self.total_in += input.len() as i64;
            return;
        }
        self.buf.extend_from_slice(input);
        self.total_in += input.len() as i64;
        loop {
            let base = (self.next_out * self.m / self.l) as i64;
            if base + self.reach > self.total_in - 1 {
                break;
            }
            out.push(self.output(self.next_out, self.total_in - 1));
            self.next_out += 1;
        }
        // Drop input no later output needs.
        let keep_from = ((self.next_out * self.m / self.l) as i64 - self.reach).max(0);
        let drop = (keep_from - self.buf_start).max(0) as usize;
        if drop > 0 && drop >= self.buf.len() / 2 {
            self.buf.drain(..drop.min(self.buf.len()));
            self.buf_start += drop as i64;
        }
    }

    /// Ends the input; appends the remaining outputs (the signal is zero
    /// past its end), round(length · ratio) outputs in all.
    pub fn finish(&mut self, out: &mut Vec<f32>) {
        if self.identity {
            return;
        }
        let out_len = (self.total_in as f64 * self.ratio()).round().max(1.0) as u64;
        while self.next_out < out_len {
            out.push(self.output(self.next_out, self.total_in - 1));
            self.next_out += 1;
        }
    }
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
    fn streaming_resampler_equals_the_whole_signal_at_once() {
        let input = Audio {
            rate: 44_100,
            samples: (0..20_000)
                .map(|i| ((i as f32) * 0.013).sin() * 0.4)
                .collect(),
        };
        for rate in [16_000, 8_000, 48_000] {
            let whole = resample(&input, rate);
            let mut r = Resampler::new(44_100, rate);
            let mut out = Vec::new();
            let mut at = 0;
            for (k, size) in [1usize, 7, 300, 4096, 3, 10_000].iter().cycle().enumerate() {
                if at >= input.samples.len() || k > 1000 {
                    break;
                }
                let end = (at + size).min(input.samples.len());
                r.push(&input.samples[at..end], &mut out);
                at = end;
            }
            r.finish(&mut out);
            assert_eq!(out, whole.samples, "{rate} Hz");
        }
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
