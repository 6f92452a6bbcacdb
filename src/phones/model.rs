//! The acoustic model: context-independent phone HMMs of the CMU Sphinx
//! US-English model (`pocketsphinx-en-us`, a phonetically tied mixture
//! model), converted to a compact file of our own.
//!
//! In the Sphinx model every base phone owns a codebook of 128 diagonal
//! Gaussians per feature stream (three streams of 13: cepstra, deltas,
//! double deltas); each of the phone's three emitting states (senones)
//! weights that codebook with its own mixture weights. We keep the base
//! phones' own senones (the first `n_ci_sen` of the model), their
//! codebooks and their transition matrices; the triphone senones are left
//! out (they would grow the file from 1.7 MB to 4 MB and the decoder's
//! search with them).
//!
//! File layout (little-endian): `HMPHONES`, u32 version 1, u32 phone
//! count, u32 index of the silence phone; per phone: u8 name length, the
//! name, u8 filler flag, 3×4 f32 transition log-probabilities (from state
//! i to j, column 3 = leaving the phone), 3 states × 3 streams × 128 f32
//! mixture log-weights, then 3 streams × 128 × 13 f32 means and as many
//! variances; after the phones, the phone bigram (count × count f32
//! log-probabilities, row = previous phone).
//!
//! The phone bigram is ours: the Sphinx phone language model is trained on
//! running text, which we cannot read here, so the bigram is counted over
//! the dictionary's pronunciations (within words, and across a word
//! boundary into the distribution of word-initial phones, with a pause at
//! one boundary in five), add-one smoothed.

use super::dict::Dictionary;
use super::{Phone, PhoneError};

/// The phone a model phone is: silence for the fillers, else its name in
/// the CMU set (`None`: a phone the lip sync would not know).
fn phone_of(name: &str, filler: bool) -> Option<Phone> {
    if filler {
        Some(Phone::Sil)
    } else {
        Phone::parse(name)
    }
}

/// Emitting states per phone.
pub const STATES: usize = 3;
/// Feature streams (cepstra, deltas, double deltas).
pub const STREAMS: usize = 3;
/// Coefficients per stream.
pub const STREAM_DIM: usize = 13;
/// Gaussians per codebook and stream.
pub const GAUSSIANS: usize = 128;

const MAGIC: &[u8; 8] = b"HMPHONES";
const VERSION: u32 = 1;

/// One base phone's HMM.
#[derive(Clone, Debug, PartialEq)]
pub struct PhoneHmm {
    pub name: String,
    /// The phone it is: [`Phone::Sil`] for silence and the fillers.
    pub phone: Phone,
    /// Noise and filler phones (`+NSN+`, `+SPN+`), never in a word.
    pub filler: bool,
    /// `[i][j]`: log-probability from state i to state j; j = 3 leaves.
    pub log_trans: [[f32; STATES + 1]; STATES],
    /// `[state][stream][gaussian]`: mixture log-weights.
    pub log_weights: Vec<[[f32; GAUSSIANS]; STREAMS]>,
    /// `[stream][gaussian][dim]`.
    pub means: Vec<[[f32; STREAM_DIM]; GAUSSIANS]>,
    pub variances: Vec<[[f32; STREAM_DIM]; GAUSSIANS]>,
}

/// The base phones.
#[derive(Clone, Debug, PartialEq)]
pub struct PhoneModel {
    pub phones: Vec<PhoneHmm>,
    pub silence: usize,
    /// `[k][l]`: log P(phone l follows phone k).
    pub log_bigram: Vec<Vec<f32>>,
}

impl PhoneModel {
    /// The index of a phone by its name (`AA`, `SIL`, …).
    pub fn index(&self, name: &str) -> Option<usize> {
        self.phones.iter().position(|p| p.name == name)
    }

    /// The compact file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        for v in [VERSION, self.phones.len() as u32, self.silence as u32] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        let f32s = |out: &mut Vec<u8>, v: &[f32]| {
            for x in v {
                out.extend_from_slice(&x.to_le_bytes());
            }
        };
        for p in &self.phones {
            out.push(p.name.len() as u8);
            out.extend_from_slice(p.name.as_bytes());
            out.push(p.filler as u8);
            for row in &p.log_trans {
                f32s(&mut out, row);
            }
            for state in &p.log_weights {
                for stream in state {
                    f32s(&mut out, stream);
                }
            }
            for table in [&p.means, &p.variances] {
                for stream in table {
                    for g in stream {
                        f32s(&mut out, g);
                    }
                }
            }
        }
        for row in &self.log_bigram {
            f32s(&mut out, row);
        }
        out
    }

    /// Reads the compact file's bytes; `name` labels errors.
    pub fn from_bytes(bytes: &[u8], name: &str) -> Result<PhoneModel, PhoneError> {
        let bad = |what: &str| PhoneError::Model {
            name: name.to_string(),
            message: what.to_string(),
        };
        let mut r = Reader { bytes, at: 0 };
        if r.take(8).ok_or_else(|| bad("too short"))? != MAGIC {
            return Err(bad("not a headmotion phone model (no HMPHONES header)"));
        }
        let version = r.u32().ok_or_else(|| bad("truncated header"))?;
        if version != VERSION {
            return Err(bad(&format!("version {version}, expected {VERSION}")));
        }
        let count = r.u32().ok_or_else(|| bad("truncated header"))? as usize;
        let silence = r.u32().ok_or_else(|| bad("truncated header"))? as usize;
        if count == 0 || count > 256 || silence >= count {
            return Err(bad("phone count or silence index out of range"));
        }
        let truncated = || bad("truncated phone table");
        let mut phones = Vec::with_capacity(count);
        for _ in 0..count {
            let len = r.take(1).ok_or_else(truncated)?[0] as usize;
            let name = std::str::from_utf8(r.take(len).ok_or_else(truncated)?)
                .map_err(|_| bad("a phone name is not UTF-8"))?
                .to_string();
            let filler = r.take(1).ok_or_else(truncated)?[0] != 0;
            let mut log_trans = [[0f32; STATES + 1]; STATES];
            for row in &mut log_trans {
                r.f32s(row).ok_or_else(truncated)?;
            }
            let mut log_weights = vec![[[0f32; GAUSSIANS]; STREAMS]; STATES];
            for state in &mut log_weights {
                for stream in state.iter_mut() {
                    r.f32s(stream).ok_or_else(truncated)?;
                }
            }
            let mut tables = [
                vec![[[0f32; STREAM_DIM]; GAUSSIANS]; STREAMS],
                vec![[[0f32; STREAM_DIM]; GAUSSIANS]; STREAMS],
            ];
            for table in &mut tables {
                for stream in table.iter_mut() {
                    for g in stream.iter_mut() {
                        r.f32s(g).ok_or_else(truncated)?;
                    }
                }
            }
            let [means, variances] = tables;
            if variances
                .iter()
                .flatten()
                .flatten()
                .any(|v| v.is_nan() || *v <= 0.0)
            {
                return Err(bad(&format!(
                    "phone {name} has a variance that is not positive"
                )));
            }
            let phone =
                phone_of(&name, filler).ok_or_else(|| bad(&format!("unknown phone {name}")))?;
            phones.push(PhoneHmm {
                name,
                phone,
                filler,
                log_trans,
                log_weights,
                means,
                variances,
            });
        }
        let mut log_bigram = vec![vec![0f32; count]; count];
        for row in &mut log_bigram {
            r.f32s(row).ok_or_else(|| bad("truncated phone bigram"))?;
        }
        if r.at != bytes.len() {
            return Err(bad("trailing bytes after the phone bigram"));
        }
        Ok(PhoneModel {
            phones,
            silence,
            log_bigram,
        })
    }

    /// Converts the Sphinx model folder (`mdef`, `means`, `variances`,
    /// `sendump`, `transition_matrices`) to our model, with the phone
    /// bigram counted over `dict`.
    pub fn from_sphinx(dir: &std::path::Path, dict: &Dictionary) -> Result<PhoneModel, PhoneError> {
        let read = |file: &str| {
            let path = dir.join(file);
            std::fs::read(&path).map_err(|e| PhoneError::Model {
                name: path.display().to_string(),
                message: e.to_string(),
            })
        };
        let err = |file: &str, message: &str| PhoneError::Model {
            name: dir.join(file).display().to_string(),
            message: message.to_string(),
        };
        let mdef = sphinx::Mdef::parse(&read("mdef")?).ok_or_else(|| err("mdef", "unreadable"))?;
        let means = sphinx::s3_floats(&read("means")?).ok_or_else(|| err("means", "unreadable"))?;
        let vars =
            sphinx::s3_floats(&read("variances")?).ok_or_else(|| err("variances", "unreadable"))?;
        let tmat = sphinx::s3_floats(&read("transition_matrices")?)
            .ok_or_else(|| err("transition_matrices", "unreadable"))?;
        let mixw =
            sphinx::sendump(&read("sendump")?).ok_or_else(|| err("sendump", "unreadable"))?;
        let n = mdef.names.len();
        let per_codebook = STREAMS * GAUSSIANS * STREAM_DIM;
        if means.len() != n * per_codebook || vars.len() != means.len() {
            return Err(err("means", "codebook sizes do not match the phone set"));
        }
        if tmat.len() < n * STATES * (STATES + 1) || mixw.rows != STREAMS * GAUSSIANS {
            return Err(err("sendump", "sizes do not match the phone set"));
        }
        // Mixture weights are stored as −log₁.₀₀₀₁(p) / 1024 in 8 bits.
        let unit = -(1.0001f64.ln()) * 1024.0;
        let mut phones = Vec::with_capacity(n);
        for (p, name) in mdef.names.iter().enumerate() {
            let table = |src: &[f32], floor: f32| {
                (0..STREAMS)
                    .map(|f| {
                        std::array::from_fn(|g| {
                            std::array::from_fn(|d| {
                                src[p * per_codebook + (f * GAUSSIANS + g) * STREAM_DIM + d]
                                    .max(floor)
                            })
                        })
                    })
                    .collect::<Vec<[[f32; STREAM_DIM]; GAUSSIANS]>>()
            };
            let log_weights = (0..STATES)
                .map(|s| {
                    let senone = mdef.ci_senones[p][s];
                    std::array::from_fn(|f| {
                        std::array::from_fn(|g| {
                            (mixw.at(f * GAUSSIANS + g, senone) as f64 * unit) as f32
                        })
                    })
                })
                .collect();
            let t = mdef.ci_tmat[p] * STATES * (STATES + 1);
            let mut log_trans = [[f32::NEG_INFINITY; STATES + 1]; STATES];
            for (i, row) in log_trans.iter_mut().enumerate() {
                let src = &tmat[t + i * (STATES + 1)..t + (i + 1) * (STATES + 1)];
                // Only forward moves (stay, next, skip one) exist.
                let sum: f64 = (i..=(i + 2).min(STATES))
                    .map(|j| src[j].max(0.0) as f64)
                    .sum();
                for j in i..=(i + 2).min(STATES) {
                    let v = (src[j].max(0.0) as f64 / sum).max(1e-5);
                    row[j] = v.ln() as f32;
                }
            }
            phones.push(PhoneHmm {
                name: name.clone(),
                phone: phone_of(name, mdef.filler[p])
                    .ok_or_else(|| err("mdef", &format!("unknown phone {name}")))?,
                filler: mdef.filler[p],
                log_trans,
                log_weights,
                means: table(&means, f32::NEG_INFINITY),
                // Sphinx floors variances at 1e-4 (its -varfloor).
                variances: table(&vars, 1e-4),
            });
        }
        let silence = mdef
            .names
            .iter()
            .position(|s| s == "SIL")
            .ok_or_else(|| err("mdef", "no SIL phone"))?;
        let log_bigram = phone_bigram(&mdef.names, silence, dict);
        Ok(PhoneModel {
            phones,
            silence,
            log_bigram,
        })
    }
}

/// The phone bigram counted over the dictionary (see the module notes).
fn phone_bigram(names: &[String], silence: usize, dict: &Dictionary) -> Vec<Vec<f32>> {
    let k = names.len();
    let index = |p: &Phone| names.iter().position(|n| n == p.name());
    let mut within = vec![vec![0f64; k]; k];
    let mut ends = vec![0f64; k];
    let mut starts = vec![0f64; k];
    for pron in dict.pronunciations() {
        let ids: Vec<usize> = pron.iter().filter_map(&index).collect();
        if ids.len() != pron.len() || ids.is_empty() {
            continue;
        }
        for w in ids.windows(2) {
            within[w[0]][w[1]] += 1.0;
        }
        starts[ids[0]] += 1.0;
        ends[ids[ids.len() - 1]] += 1.0;
    }
    let start_total: f64 = starts.iter().sum::<f64>().max(1.0);
    const PAUSE: f64 = 0.2;
    (0..k)
        .map(|a| {
            let mut row: Vec<f64> = (0..k)
                .map(|b| {
                    let across = if a == silence {
                        // After a pause: a word starts.
                        (starts[b] / start_total) * ends.iter().sum::<f64>() / k as f64
                    } else {
                        ends[a]
                            * ((1.0 - PAUSE) * starts[b] / start_total
                                + if b == silence { PAUSE } else { 0.0 })
                    };
                    1.0 + within[a][b] + across
                })
                .collect();
            row[a] = 0.0; // a phone does not follow itself
            let sum: f64 = row.iter().sum();
            row.iter().map(|v| (v / sum).ln() as f32).collect()
        })
        .collect()
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(n)?;
        let s = self.bytes.get(self.at..end)?;
        self.at = end;
        Some(s)
    }

    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }

    fn f32s(&mut self, out: &mut [f32]) -> Option<()> {
        let b = self.take(4 * out.len())?;
        for (o, c) in out.iter_mut().zip(b.chunks_exact(4)) {
            *o = f32::from_le_bytes(c.try_into().ok()?);
        }
        Some(())
    }
}

/// Readers of the Sphinx files (only what the conversion needs).
mod sphinx {
    fn i32_at(b: &[u8], at: usize) -> Option<i32> {
        Some(i32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
    }

    /// The binary model definition (`BMDF`): base phone names, filler
    /// flags, and each base phone's senones and transition matrix.
    pub struct Mdef {
        pub names: Vec<String>,
        pub filler: Vec<bool>,
        pub ci_senones: Vec<[usize; 3]>,
        pub ci_tmat: Vec<usize>,
    }

    impl Mdef {
        pub fn parse(b: &[u8]) -> Option<Mdef> {
            if b.get(..4)? != b"BMDF" {
                return None;
            }
            let desc = i32_at(b, 8)? as usize;
            let mut at = 12 + desc;
            let mut h = [0usize; 10];
            for v in &mut h {
                *v = usize::try_from(i32_at(b, at)?).ok()?;
                at += 4;
            }
            let [n_ci, n_phone, n_emit, _n_ci_sen, _n_sen, _n_tmat, _n_sseq, _n_ctx, n_tree, _sil] =
                h;
            if n_emit != 3 || n_ci == 0 || n_ci > 256 {
                return None;
            }
            let names_start = at;
            let mut names = Vec::with_capacity(n_ci);
            for _ in 0..n_ci {
                let end = at + b.get(at..)?.iter().position(|c| *c == 0)?;
                names.push(String::from_utf8(b[at..end].to_vec()).ok()?);
                at = end + 1;
            }
            at = names_start + ((at - names_start + 3) & !3);
            at += n_tree * 8;
            let phones_at = at;
            let sseq_at = phones_at + n_phone * 12 + 4;
            let mut filler = Vec::with_capacity(n_ci);
            let mut ci_senones = Vec::with_capacity(n_ci);
            let mut ci_tmat = Vec::with_capacity(n_ci);
            for p in 0..n_ci {
                let e = phones_at + 12 * p;
                let ssid = usize::try_from(i32_at(b, e)?).ok()?;
                ci_tmat.push(usize::try_from(i32_at(b, e + 4)?).ok()?);
                filler.push(*b.get(e + 8)? != 0);
                let mut sen = [0usize; 3];
                for (s, v) in sen.iter_mut().enumerate() {
                    let o = sseq_at + 2 * (ssid * 3 + s);
                    *v = u16::from_le_bytes(b.get(o..o + 2)?.try_into().ok()?) as usize;
                }
                ci_senones.push(sen);
            }
            Some(Mdef {
                names,
                filler,
                ci_senones,
                ci_tmat,
            })
        }
    }

    /// The float array of a Sphinx-3 binary file (`means`, `variances`,
    /// `transition_matrices`): text header to `endhdr\n`, a byte-order
    /// word, dimensions, a float count, the floats.
    pub fn s3_floats(b: &[u8]) -> Option<Vec<f32>> {
        let tag = b"endhdr\n";
        let mut at = b.windows(tag.len()).position(|w| w == tag)? + tag.len();
        if u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?) != 0x1122_3344 {
            return None;
        }
        at += 4;
        // Dimension words until the float count that matches the rest.
        for _ in 0..16 {
            let n = usize::try_from(i32_at(b, at)?).ok()?;
            at += 4;
            let rest = b.len().checked_sub(at)?;
            // The floats, optionally followed by a 4-byte checksum.
            if rest == 4 * n || rest == 4 * n + 4 {
                return Some(
                    b[at..at + 4 * n]
                        .chunks_exact(4)
                        .map(|c| f32::from_le_bytes(c.try_into().unwrap_or([0; 4])))
                        .collect(),
                );
            }
        }
        None
    }

    /// 8-bit mixture weights, `rows` = streams × codewords, one column per
    /// senone.
    pub struct Sendump {
        pub rows: usize,
        pub cols: usize,
        data: Vec<u8>,
    }

    impl Sendump {
        pub fn at(&self, row: usize, col: usize) -> u8 {
            self.data[row * self.cols + col]
        }
    }

    pub fn sendump(b: &[u8]) -> Option<Sendump> {
        let mut at = 0;
        let mut clusters = 0;
        loop {
            let n = usize::try_from(i32_at(b, at)?).ok()?;
            at += 4;
            if n == 0 {
                break;
            }
            let s = std::str::from_utf8(b.get(at..at + n - 1)?).ok()?;
            if let Some(v) = s.strip_prefix("cluster_count ") {
                clusters = v.trim().parse().ok()?;
            }
            at += n;
        }
        if clusters != 0 {
            return None; // clustered (4-bit) weights are not supported
        }
        let codewords = usize::try_from(i32_at(b, at)?).ok()?;
        let cols = usize::try_from(i32_at(b, at + 4)?).ok()?;
        at += 8;
        let rows = b.len().checked_sub(at)? / cols.max(1);
        if rows % codewords != 0 || rows * cols != b.len() - at {
            return None;
        }
        Some(Sendump {
            rows,
            cols,
            data: b[at..].to_vec(),
        })
    }
}
