//! Phone recognition for lip sync: which speech sound is heard when.
//!
//! The acoustic model is the CMU Sphinx US-English model's base phones
//! ([`model`]), the features its own front end ([`frontend`]); decoding
//! reuses the project's loop Viterbi ([`crate::viterbi`]) over a loop of
//! phone HMMs joined by a phone bigram (free decoding), or aligns the
//! phones of a known transcript ([`align`], words to phones by the CMU
//! pronouncing dictionary, [`dict`]). The result is a list of timed phones.
//!
//! The converted model and the dictionary ship in `assets/phones/` (from
//! the BSD-licensed `pocketsphinx-en-us` files; `src/bin/make-phones.rs`
//! rebuilds them) and are compiled into the program.

pub mod adapt;
pub mod align;
pub mod dict;
pub mod frontend;
pub mod model;
pub mod phone;
pub mod score;

pub use phone::{Phone, Viseme};

use crate::viterbi::{switch_scores, LoopNetwork};
use frontend::{features, frame_time, CEPSTRA};
use model::{PhoneModel, STATES};
use std::io::Read;
use std::sync::OnceLock;

/// What can go wrong reading a phone model or a transcript.
#[derive(Debug, thiserror::Error)]
pub enum PhoneError {
    #[error("{name}: {message}")]
    Model { name: String, message: String },
    #[error("{name}: {message}")]
    Transcript { name: String, message: String },
}

/// One recognised phone.
#[derive(Clone, Debug, PartialEq)]
pub struct PhoneSegment {
    /// The phone (fillers and noise read as [`Phone::Sil`]).
    pub phone: Phone,
    /// Seconds from the start of the audio.
    pub start: f64,
    pub end: f64,
    /// A vowel's lexical stress from the dictionary, when the phones are a
    /// transcript aligned to the audio (CMU digits: 0 none, 1 primary, 2
    /// secondary); `None` for consonants, silence and phones heard without
    /// a transcript.
    pub stress: Option<u8>,
}

impl PhoneSegment {
    /// A segment without stress.
    pub fn new(phone: Phone, start: f64, end: f64) -> PhoneSegment {
        PhoneSegment {
            phone,
            start,
            end,
            stress: None,
        }
    }
}

/// Phones of a recording, and how they were found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recognition {
    pub segments: Vec<PhoneSegment>,
    /// True when the phones are a transcript aligned to the audio.
    pub aligned: bool,
    /// Things a user should hear about (unknown words, a transcript that
    /// does not fit the audio).
    pub warnings: Vec<String>,
}

/// Decoder settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecodeParams {
    /// Exponent on the phone bigram in free decoding.
    pub grammar_weight: f64,
    /// Log-score added at every phone change in free decoding.
    pub insertion_penalty: f64,
    /// Log-score added on entering p, b or m in free decoding: missing a
    /// lip closure shows more than an extra one, so the decoder leans
    /// towards hearing them.
    pub bilabial_bonus: f64,
    /// A transcript whose alignment scores worse than free decoding by
    /// more than this per frame (log-likelihood) is taken not to match.
    pub mismatch_per_frame: f64,
    /// Rounds of adapting the features to the model on the phones of a
    /// decoding pass before the final one ([`adapt`]); 0 scores the
    /// features as they are. Each round costs one more scoring.
    pub adaptation_passes: usize,
}

impl Default for DecodeParams {
    fn default() -> Self {
        DecodeParams {
            grammar_weight: 1.0,
            insertion_penalty: -4.0,
            // 8 before the adaptation; 12 with it keeps Keele's closures
            // at ≥ 90 % (docs/figures.md, "Lips without a transcript").
            bilabial_bonus: 12.0,
            mismatch_per_frame: 3.0,
            adaptation_passes: 1,
        }
    }
}

const BUNDLED_MODEL: &[u8] = include_bytes!("../../assets/phones/en-us.bin");
const BUNDLED_DICT: &[u8] = include_bytes!("../../assets/phones/cmudict.txt.gz");
const BUNDLED_STRESS: &[u8] = include_bytes!("../../assets/phones/stress.txt.gz");

/// The acoustic model prepared for decoding, and its dictionary.
pub struct Recogniser {
    pub model: PhoneModel,
    scorer: score::Scorer,
    dict: OnceLock<dict::Dictionary>,
    dict_source: &'static [u8],
    /// The gzipped stress table (`word digits` lines; empty: none).
    stress_source: &'static [u8],
}

impl Recogniser {
    /// The bundled US-English recogniser (built once per process).
    pub fn bundled() -> Result<&'static Recogniser, PhoneError> {
        static CELL: OnceLock<Result<Recogniser, String>> = OnceLock::new();
        CELL.get_or_init(|| {
            PhoneModel::from_bytes(BUNDLED_MODEL, "bundled phone model")
                .map(|m| Recogniser::new(m, BUNDLED_DICT, BUNDLED_STRESS))
                .map_err(|e| e.to_string())
        })
        .as_ref()
        .map_err(|e| PhoneError::Model {
            name: "assets/phones/en-us.bin".into(),
            message: e.clone(),
        })
    }

    /// A recogniser for `model`; `dict_gz` is the gzipped dictionary text,
    /// `stress_gz` its gzipped stress table (empty: no stress).
    pub fn new(model: PhoneModel, dict_gz: &'static [u8], stress_gz: &'static [u8]) -> Recogniser {
        let scorer = score::Scorer::new(&model);
        Recogniser {
            model,
            scorer,
            dict: OnceLock::new(),
            dict_source: dict_gz,
            stress_source: stress_gz,
        }
    }

    /// The pronouncing dictionary (decompressed on first use).
    pub fn dictionary(&self) -> &dict::Dictionary {
        self.dict.get_or_init(|| {
            let mut text = String::new();
            let ok = flate2::read::GzDecoder::new(self.dict_source)
                .read_to_string(&mut text)
                .is_ok();
            // The bundled dictionary is checked by the tests; a broken
            // copy leaves every word to the letter-to-sound rules.
            let parsed = ok.then(|| dict::Dictionary::parse(&text).ok()).flatten();
            let mut dictionary = parsed.unwrap_or_default();
            // Likewise a broken stress table leaves words without stress
            // (nods then follow the prosody alone).
            let mut table = String::new();
            if !self.stress_source.is_empty()
                && flate2::read::GzDecoder::new(self.stress_source)
                    .read_to_string(&mut table)
                    .is_ok()
            {
                let _ = dictionary.add_stress(&table);
            }
            dictionary
        })
    }

    /// Log-likelihoods of every phone state in every frame, `[t][p·3 + s]`,
    /// after `params.adaptation_passes` rounds of adapting the features.
    pub fn emissions(&self, cepstra: &[[f32; CEPSTRA]], params: &DecodeParams) -> Vec<Vec<f32>> {
        let original = features(cepstra);
        let mut emissions = self.scorer.score_all(&original);
        let mut current = original.clone();
        for _ in 0..params.adaptation_passes {
            let (phones, _) = self.decode(&emissions, params);
            let Some(t) = adapt::estimate(&self.scorer, &original, &current, &phones, &emissions)
            else {
                break;
            };
            current = t.apply(&original);
            emissions = self.scorer.score_all(&current);
        }
        emissions
    }

    /// Free phone decoding of prepared emissions.
    pub fn decode(&self, emissions: &[Vec<f32>], params: &DecodeParams) -> (Vec<usize>, f64) {
        // The network is small (42 phones, 3 states): built per call.
        let d = loop_network(&self.model, params).decode(
            emissions.len(),
            |t, out| {
                for (o, e) in out.iter_mut().zip(&emissions[t]) {
                    *o = *e as f64;
                }
            },
            None,
        );
        (d.clusters, d.log_score)
    }

    /// The phones of a recording from its cepstra (100 frames/s, see
    /// [`frontend`]); with a transcript, its words aligned to the audio
    /// (falling back to free decoding, with a warning, when it does not
    /// fit).
    pub fn recognise(
        &self,
        cepstra: &[[f32; CEPSTRA]],
        transcript: Option<&Transcript>,
        params: &DecodeParams,
    ) -> Recognition {
        self.recognise_emissions(&self.emissions(cepstra, params), transcript, params)
    }

    /// [`Recogniser::recognise`] from emissions already computed (to
    /// decode one recording several ways without scoring it again).
    pub fn recognise_emissions(
        &self,
        emissions: &[Vec<f32>],
        transcript: Option<&Transcript>,
        params: &DecodeParams,
    ) -> Recognition {
        let (free, free_score) = self.decode(emissions, params);
        let mut warnings = Vec::new();
        if let Some(text) = transcript {
            let (units, unknown) = align::units(self, &text.words);
            if !unknown.is_empty() {
                warnings.push(format!(
                    "{}: {} word(s) not in the dictionary, pronounced by spelling rules: {}",
                    text.name,
                    unknown.len(),
                    unknown.join(", ")
                ));
            }
            match align::align(&self.model, &units, emissions) {
                Some((frames, score))
                    if (free_score - score) / emissions.len().max(1) as f64
                        <= params.mismatch_per_frame =>
                {
                    return Recognition {
                        segments: segments(&self.model, &frames, |u| (units[u].phone, units[u].stress)),
                        aligned: true,
                        warnings,
                    };
                }
                _ => warnings.push(format!(
                    "{}: the transcript does not fit the audio; lip sync from the phones heard instead",
                    text.name
                )),
            }
        }
        Recognition {
            segments: segments(&self.model, &free, |p| (p, None)),
            aligned: false,
            warnings,
        }
    }
}

/// The bundled files' bytes (phone model, gzipped dictionary) built from
/// the Sphinx model folder `src` (holding `en-us/` and
/// `cmudict-en-us.dict`); the same input gives the same bytes.
pub fn build_bundled(src: &std::path::Path) -> Result<(Vec<u8>, Vec<u8>), PhoneError> {
    let dict_path = src.join("cmudict-en-us.dict");
    let text = std::fs::read_to_string(&dict_path).map_err(|e| PhoneError::Model {
        name: dict_path.display().to_string(),
        message: e.to_string(),
    })?;
    let dict = dict::Dictionary::parse(&text).map_err(|message| PhoneError::Model {
        name: dict_path.display().to_string(),
        message,
    })?;
    let model = PhoneModel::from_sphinx(&src.join("en-us"), &dict)?;
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    std::io::Write::write_all(&mut gz, dict.to_text().as_bytes())
        .and_then(|_| gz.finish())
        .map(|d| (model.to_bytes(), d))
        .map_err(|e| PhoneError::Model {
            name: dict_path.display().to_string(),
            message: e.to_string(),
        })
}

/// The bundled stress table's bytes (gzipped `word digits` lines, see
/// [`dict::Dictionary::stress_table`]) for the dictionary of the Sphinx
/// model folder `src`, from `stressed`, a CMU dictionary that keeps the
/// stress digits (`cmudict.dict` of the cmudict project); the same input
/// gives the same bytes.
pub fn build_stress(
    src: &std::path::Path,
    stressed: &std::path::Path,
) -> Result<Vec<u8>, PhoneError> {
    let read = |path: &std::path::Path| {
        std::fs::read_to_string(path).map_err(|e| PhoneError::Model {
            name: path.display().to_string(),
            message: e.to_string(),
        })
    };
    let dict_path = src.join("cmudict-en-us.dict");
    let dict =
        dict::Dictionary::parse(&read(&dict_path)?).map_err(|message| PhoneError::Model {
            name: dict_path.display().to_string(),
            message,
        })?;
    let table = dict.stress_table(&read(stressed)?);
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    std::io::Write::write_all(&mut gz, table.as_bytes())
        .and_then(|_| gz.finish())
        .map_err(|e| PhoneError::Model {
            name: stressed.display().to_string(),
            message: e.to_string(),
        })
}

/// A transcript: its words, and a name for messages.
#[derive(Clone, Debug, PartialEq)]
pub struct Transcript {
    pub name: String,
    pub words: Vec<String>,
}

impl Transcript {
    /// Reads a plain-text transcript; empty or non-UTF-8 files are errors.
    pub fn read(path: &std::path::Path) -> Result<Transcript, PhoneError> {
        let name = path.display().to_string();
        let bad = |message: String| PhoneError::Transcript {
            name: name.clone(),
            message,
        };
        let bytes = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            bad(format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Transcript::parse(&text, &name)
    }

    pub fn parse(text: &str, name: &str) -> Result<Transcript, PhoneError> {
        let words = dict::words(text);
        if words.is_empty() {
            return Err(PhoneError::Transcript {
                name: name.to_string(),
                message: "no words in the transcript".into(),
            });
        }
        Ok(Transcript {
            name: name.to_string(),
            words,
        })
    }
}

/// The phone loop: each phone's own transitions, entry at its first state,
/// the bigram between phones.
fn loop_network(model: &PhoneModel, p: &DecodeParams) -> LoopNetwork {
    let k = model.phones.len();
    let s = STATES;
    let sil = model.silence;
    let bonus: Vec<f64> = model
        .phones
        .iter()
        .map(|h| {
            if matches!(h.name.as_str(), "P" | "B" | "M") {
                p.bilabial_bonus
            } else {
                0.0
            }
        })
        .collect();
    let enter: Vec<f64> = (0..s)
        .map(|j| if j == 0 { 0.0 } else { f64::NEG_INFINITY })
        .collect();
    LoopNetwork {
        k,
        s,
        log_start: (0..k * s)
            .map(|i| {
                let (ph, st) = (i / s, i % s);
                if st != 0 {
                    f64::NEG_INFINITY
                } else if ph == sil {
                    0.0
                } else {
                    p.grammar_weight * model.log_bigram[sil][ph] as f64
                }
            })
            .collect(),
        log_enter: vec![enter; k],
        log_stay: model
            .phones
            .iter()
            .map(|h| {
                (0..s)
                    .map(|i| (0..s).map(|j| h.log_trans[i][j] as f64).collect())
                    .collect()
            })
            .collect(),
        log_exit: model
            .phones
            .iter()
            .map(|h| (0..s).map(|i| h.log_trans[i][s] as f64).collect())
            .collect(),
        log_switch: switch_scores(k, |a, b| {
            p.grammar_weight * model.log_bigram[a][b] as f64 + p.insertion_penalty + bonus[b]
        }),
    }
}

/// Runs of one label per frame (a phone, or a unit of an aligned chain,
/// `phone_of` naming its phone and stress), as timed segments; fillers read
/// as silence, and neighbouring silences merge.
pub fn segments(
    model: &PhoneModel,
    labels: &[usize],
    phone_of: impl Fn(usize) -> (usize, Option<u8>),
) -> Vec<PhoneSegment> {
    let mut out: Vec<PhoneSegment> = Vec::new();
    let half = 0.5 / frontend::FRAME_RATE;
    for (t, &label) in labels.iter().enumerate() {
        let (index, stress) = phone_of(label);
        let phone = model.phones[index].phone;
        let (start, end) = (frame_time(t) - half, frame_time(t) + half);
        let same = t > 0 && (labels[t - 1] == label || phone == Phone::Sil);
        match out.last_mut() {
            Some(last) if same && last.phone == phone => last.end = end,
            _ => out.push(PhoneSegment {
                phone,
                start: if out.is_empty() { 0.0 } else { start },
                end,
                stress: stress.filter(|_| phone.is_vowel()),
            }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_model_reads_and_writes_back_the_same_bytes() {
        let model = PhoneModel::from_bytes(BUNDLED_MODEL, "bundled").unwrap();
        assert_eq!(model.phones.len(), 42);
        assert_eq!(model.phones[model.silence].name, "SIL");
        assert!(model.index("M").is_some() && model.index("AA").is_some());
        assert_eq!(model.to_bytes(), BUNDLED_MODEL);
        // Every row of transitions and of the bigram is a distribution.
        for p in &model.phones {
            for (i, row) in p.log_trans.iter().enumerate() {
                let sum: f64 = row.iter().map(|v| (*v as f64).exp()).sum();
                assert!((sum - 1.0).abs() < 1e-3, "{} row {i}: {sum}", p.name);
            }
        }
        for row in &model.log_bigram {
            let sum: f64 = row.iter().map(|v| (*v as f64).exp()).sum();
            assert!((sum - 1.0).abs() < 1e-3, "{sum}");
        }
    }

    #[test]
    fn damaged_models_are_errors_not_panics() {
        for cut in [
            0,
            7,
            20,
            1000,
            BUNDLED_MODEL.len() / 2,
            BUNDLED_MODEL.len() - 1,
        ] {
            let e = PhoneModel::from_bytes(&BUNDLED_MODEL[..cut], "m.bin").unwrap_err();
            assert!(e.to_string().starts_with("m.bin: "), "{e}");
        }
        let mut bad = BUNDLED_MODEL.to_vec();
        bad[0] = b'X';
        assert!(PhoneModel::from_bytes(&bad, "m").is_err());
        let mut longer = BUNDLED_MODEL.to_vec();
        longer.push(0);
        assert!(PhoneModel::from_bytes(&longer, "m").is_err());
    }

    #[test]
    fn the_dictionary_decompresses_with_common_words() {
        let rec = Recogniser::bundled().unwrap();
        let d = rec.dictionary();
        assert!(d.len() > 100_000, "{}", d.len());
        assert_eq!(
            d.phones("mama").0,
            [Phone::M, Phone::Aa, Phone::M, Phone::Ah]
        );
        assert_eq!(d.phones("the").0, [Phone::Dh, Phone::Ah]);
    }

    #[test]
    fn silence_decodes_as_silence_and_transcripts_need_words() {
        let rec = Recogniser::bundled().unwrap();
        let quiet: Vec<f32> = (0..16_000)
            .map(|i| 1e-4 * ((i as f32) * 0.37).sin())
            .collect();
        let r = rec.recognise(&frontend::cepstra(&quiet), None, &DecodeParams::default());
        assert!(!r.segments.is_empty());
        let speechy = r
            .segments
            .iter()
            .filter(|s| s.phone != Phone::Sil)
            .map(|s| s.end - s.start);
        assert!(speechy.sum::<f64>() < 0.3, "{:?}", r.segments);
        assert!(Transcript::parse(" ,.; ", "t.txt").is_err());
        // A transcript far longer than the audio cannot be aligned: a
        // warning, and the phones heard.
        let long = Transcript::parse(&"hello world ".repeat(40), "t.txt").unwrap();
        let r = rec.recognise(
            &frontend::cepstra(&quiet),
            Some(&long),
            &DecodeParams::default(),
        );
        assert!(!r.aligned);
        assert!(
            r.warnings.iter().any(|w| w.contains("does not fit")),
            "{:?}",
            r.warnings
        );
    }

    #[test]
    fn cepstral_frames_follow_the_sphinx_geometry() {
        // 410-sample frames every 160 samples.
        assert_eq!(frontend::cepstra(&[0.0; 409]).len(), 0);
        assert_eq!(frontend::cepstra(&[0.0; 410]).len(), 1);
        assert_eq!(frontend::cepstra(&vec![0.0; 16_000]).len(), 98);
        // Streaming in odd blocks gives the same frames as one push.
        let x: Vec<f32> = (0..8000).map(|i| ((i as f32) * 0.05).sin() * 0.3).collect();
        let mut f = frontend::Frontend::new();
        for block in x.chunks(333) {
            f.push(block);
        }
        assert_eq!(f.cepstra, frontend::cepstra(&x));
        // A louder signal raises c0 (log energy), not the spectral shape
        // (exactly so without the noise floor: this 127 Hz tone leaves the
        // upper bands near the floor, where a gain does move them).
        let loud: Vec<f32> = x.iter().map(|v| v * 2.0).collect();
        let bare = |x: &[f32]| {
            let mut f = frontend::Frontend::new().without_noise_floor();
            f.push(x);
            f.cepstra
        };
        let (a, b) = (bare(&x), bare(&loud));
        let gain = (b[10][0] - a[10][0]) / (25f32.sqrt());
        assert!((gain - 2f32.powi(2).ln()).abs() < 0.05, "{gain}");
        assert!((b[10][3] - a[10][3]).abs() < 1e-2);
    }

    #[test]
    fn digital_silence_reads_as_the_noise_floor_and_speech_levels_do_not_move() {
        let raw = |x: &[f32]| {
            let mut f = frontend::Frontend::new().without_noise_floor();
            f.push(x);
            f.cepstra
        };
        // Zeros: every band empty without the floor (−10 each, c0 = −10·√25
        // lifted by 1); with it, the level of ±1-step noise, far above.
        let zeros = vec![0f32; 4000];
        let (floored, bare) = (frontend::cepstra(&zeros), raw(&zeros));
        assert!((bare[5][0] + 50.0).abs() < 1e-3, "{}", bare[5][0]);
        assert!(floored[5][0] > bare[5][0] + 20.0, "{}", floored[5][0]);
        // ±1-step white noise itself (splitmix64, seeded) reads close to
        // the floor (a little under it: the log of a band's energy averages
        // below the log of its mean).
        let noise: Vec<f32> = (0..4000u64)
            .map(|i| {
                let mut z = (i + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                z ^= z >> 31;
                ((z >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) / 32768.0
            })
            .collect();
        let noisy = raw(&noise);
        let c0 = noisy.iter().map(|c| c[0]).sum::<f32>() / noisy.len() as f32;
        assert!(
            (c0 - floored[5][0]).abs() < 3.0,
            "{c0} vs {}",
            floored[5][0]
        );
        // A voiced sound at speech level (a 120 Hz sawtooth at −20 dB, its
        // harmonics across the bands): the floor changes its cepstra by less
        // than 0.01.
        let x: Vec<f32> = (0..8000)
            .map(|i| 0.1 * (2.0 * (i as f32 * 120.0 / 16_000.0).fract() - 1.0))
            .collect();
        for (a, b) in frontend::cepstra(&x).iter().zip(raw(&x)) {
            for (u, v) in a.iter().zip(b) {
                assert!((u - v).abs() < 1e-2, "{u} vs {v}");
            }
        }
    }
}
