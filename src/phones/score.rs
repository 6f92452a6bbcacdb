//! Senone scores: the log-likelihood of a feature frame in every phone
//! state. Each stream's codebook is evaluated in full, the best four
//! Gaussians are kept (as Sphinx's `-topn 4` does) and each state mixes
//! those with its own weights; the three streams' scores add.

use super::frontend::{CEPSTRA, FEATURE_DIM};
use super::model::{PhoneModel, GAUSSIANS, STATES, STREAMS, STREAM_DIM};

const TOP_N: usize = 4;

/// One codebook stream laid out dimension-major, so the inner loop runs
/// over the 128 Gaussians (and vectorises).
struct Codebook {
    means: [[f32; GAUSSIANS]; STREAM_DIM],
    half_precision: [[f32; GAUSSIANS]; STREAM_DIM],
    constant: [f32; GAUSSIANS],
}

/// The model prepared for scoring.
pub struct Scorer {
    codebooks: Vec<[Codebook; STREAMS]>,
    /// `[phone][state][stream][gaussian]`.
    log_weights: Vec<Vec<[[f32; GAUSSIANS]; STREAMS]>>,
}

impl Scorer {
    pub fn new(model: &PhoneModel) -> Scorer {
        let ln_2pi = (std::f64::consts::TAU).ln();
        let codebooks = model
            .phones
            .iter()
            .map(|p| {
                std::array::from_fn(|f| {
                    let mut cb = Codebook {
                        means: [[0.0; GAUSSIANS]; STREAM_DIM],
                        half_precision: [[0.0; GAUSSIANS]; STREAM_DIM],
                        constant: [0.0; GAUSSIANS],
                    };
                    for g in 0..GAUSSIANS {
                        let mut c = 0.0f64;
                        for d in 0..STREAM_DIM {
                            let v = p.variances[f][g][d] as f64;
                            cb.means[d][g] = p.means[f][g][d];
                            cb.half_precision[d][g] = (0.5 / v) as f32;
                            c += ln_2pi + v.ln();
                        }
                        cb.constant[g] = (-0.5 * c) as f32;
                    }
                    cb
                })
            })
            .collect();
        Scorer {
            codebooks,
            log_weights: model.phones.iter().map(|p| p.log_weights.clone()).collect(),
        }
    }

    /// For frame `x` in state `state` of phone `phone`: the mean and the
    /// variance of each feature dimension under the Gaussian of each
    /// stream that adds most to the state's score (the frame's nearest
    /// component, for adapting the features to the model).
    pub fn dominant(
        &self,
        x: &[f32; FEATURE_DIM],
        phone: usize,
        state: usize,
    ) -> [(f32, f32); FEATURE_DIM] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor was just found to support AVX2, the only
            // feature the function is compiled for.
            #[allow(unsafe_code)]
            return unsafe { self.dominant_avx2(x, phone, state) };
        }
        self.dominant_portable(x, phone, state)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(unsafe_code)]
    unsafe fn dominant_avx2(
        &self,
        x: &[f32; FEATURE_DIM],
        phone: usize,
        state: usize,
    ) -> [(f32, f32); FEATURE_DIM] {
        self.dominant_portable(x, phone, state)
    }

    #[inline(always)]
    fn dominant_portable(
        &self,
        x: &[f32; FEATURE_DIM],
        phone: usize,
        state: usize,
    ) -> [(f32, f32); FEATURE_DIM] {
        let mut out = [(0.0, 1.0); FEATURE_DIM];
        let mut scores = [0f32; GAUSSIANS];
        for (f, cb) in self.codebooks[phone].iter().enumerate() {
            let w = &self.log_weights[phone][state][f];
            let start: [f32; GAUSSIANS] = std::array::from_fn(|g| cb.constant[g] + w[g]);
            densities(cb, stream(x, f), &start, &mut scores);
            let best = scores
                .iter()
                .enumerate()
                .fold(
                    (f32::NEG_INFINITY, 0),
                    |a, (g, &s)| if s > a.0 { (s, g) } else { a },
                )
                .1;
            for k in 0..STREAM_DIM {
                out[f * CEPSTRA + k] = (cb.means[k][best], 0.5 / cb.half_precision[k][best]);
            }
        }
        out
    }

    /// Number of flat states (phones × 3).
    pub fn states(&self) -> usize {
        self.codebooks.len() * STATES
    }

    /// The log-likelihood of every frame in every state, `[t][p·3 + s]`,
    /// the phones shared among the available cores.
    pub fn score_all(&self, frames: &[[f32; FEATURE_DIM]]) -> Vec<Vec<f32>> {
        let phones = self.codebooks.len();
        let threads = crate::parallel::workers(phones, 8);
        let per = phones.div_ceil(threads);
        let parts = crate::parallel::fan_out(threads, |i| {
            let range = (i * per).min(phones)..((i + 1) * per).min(phones);
            (range.start, self.score_phones(frames, range))
        });
        let mut out = vec![vec![0f32; self.states()]; frames.len()];
        for (first, part) in parts {
            for (row, src) in out.iter_mut().zip(part) {
                row[first * STATES..first * STATES + src.len()].copy_from_slice(&src);
            }
        }
        out
    }

    /// The scores of phones `range` (`[t][(p − start)·3 + s]`), in 256-bit
    /// vectors where the processor has AVX2 (the same operations in the
    /// same order, so the same bits: no fused multiply-adds).
    fn score_phones(
        &self,
        frames: &[[f32; FEATURE_DIM]],
        range: std::ops::Range<usize>,
    ) -> Vec<Vec<f32>> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor was just found to support AVX2, the only
            // feature the function is compiled for.
            #[allow(unsafe_code)]
            return unsafe { self.score_phones_avx2(frames, range) };
        }
        self.score_phones_portable(frames, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(unsafe_code)]
    unsafe fn score_phones_avx2(
        &self,
        frames: &[[f32; FEATURE_DIM]],
        range: std::ops::Range<usize>,
    ) -> Vec<Vec<f32>> {
        self.score_phones_portable(frames, range)
    }

    /// The loops run codebook by codebook over all frames, so each
    /// codebook (26 KB) is read from memory once, not once per frame.
    #[inline(always)]
    fn score_phones_portable(
        &self,
        frames: &[[f32; FEATURE_DIM]],
        range: std::ops::Range<usize>,
    ) -> Vec<Vec<f32>> {
        let first = range.start;
        let mut out = vec![vec![0f32; range.len() * STATES]; frames.len()];
        let mut dens = [0f32; GAUSSIANS];
        for (p, books) in self
            .codebooks
            .iter()
            .enumerate()
            .take(range.end)
            .skip(first)
        {
            for (f, cb) in books.iter().enumerate() {
                let weights: [&[f32; GAUSSIANS]; STATES] =
                    std::array::from_fn(|s| &self.log_weights[p][s][f]);
                for (x, row) in frames.iter().zip(out.iter_mut()) {
                    densities(cb, stream(x, f), &cb.constant, &mut dens);
                    let top = top_n(&dens);
                    for (s, w) in weights.iter().enumerate() {
                        let terms = top.map(|g| w[g] + dens[g]);
                        let best = terms.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
                        // exp(0) is exactly 1: the best term needs no call.
                        let sum: f32 = terms
                            .iter()
                            .map(|v| {
                                let e = v - best;
                                if e == 0.0 {
                                    1.0
                                } else {
                                    e.exp()
                                }
                            })
                            .sum();
                        row[(p - first) * STATES + s] += best + sum.ln();
                    }
                }
            }
        }
        out
    }
}

/// Gaussians held in registers together by [`densities`] (four 256-bit
/// vectors).
const G_BLOCK: usize = 32;
/// Values compared together by [`top_n`]'s first pass (a 256-bit vector).
const LANES: usize = 8;

/// Stream `f`'s coefficients of feature frame `x`.
#[inline(always)]
fn stream(x: &[f32; FEATURE_DIM], f: usize) -> &[f32; STREAM_DIM] {
    x[f * CEPSTRA..(f + 1) * CEPSTRA]
        .try_into()
        .expect("a stream is STREAM_DIM wide")
}

/// `start[g] − Σ_d (x_d − μ_gd)²·h_gd` for every Gaussian g of codebook
/// `cb` at stream features `xs`, dimension by dimension in order with no
/// fused multiply-adds: the operations of one Gaussian alone, so the
/// blocking (`G_BLOCK` Gaussians kept in registers over the 13
/// dimensions) changes no bit.
#[inline(always)]
fn densities(
    cb: &Codebook,
    xs: &[f32; STREAM_DIM],
    start: &[f32; GAUSSIANS],
    out: &mut [f32; GAUSSIANS],
) {
    for g0 in (0..GAUSSIANS).step_by(G_BLOCK) {
        let block = |row: &[f32; GAUSSIANS]| -> [f32; G_BLOCK] {
            row[g0..g0 + G_BLOCK]
                .try_into()
                .expect("G_BLOCK divides GAUSSIANS")
        };
        let mut acc = block(start);
        for (d, &xd) in xs.iter().enumerate() {
            let (m, h) = (block(&cb.means[d]), block(&cb.half_precision[d]));
            for g in 0..G_BLOCK {
                let diff = xd - m[g];
                acc[g] -= diff * diff * h[g];
            }
        }
        out[g0..g0 + G_BLOCK].copy_from_slice(&acc);
    }
}

/// Indices of the `TOP_N` largest values, best first (the earlier index
/// on ties). The fourth largest of the [`LANES`] column maxima (values
/// `g`, `g + LANES`, …) is a floor under the fourth largest value, so only
/// the groups of `LANES` holding a value at or above it need the exact
/// insertion, which gives the same indices as over all values.
#[inline(always)]
fn top_n(v: &[f32; GAUSSIANS]) -> [usize; TOP_N] {
    let mut column = [f32::NEG_INFINITY; LANES];
    for chunk in v.chunks_exact(LANES) {
        for (c, &x) in column.iter_mut().zip(chunk) {
            *c = if x > *c { x } else { *c };
        }
    }
    let mut four = [f32::NEG_INFINITY; TOP_N];
    for mut x in column {
        for t in four.iter_mut() {
            let (hi, lo) = if x > *t { (x, *t) } else { (*t, x) };
            *t = hi;
            x = lo;
        }
    }
    let floor = four[TOP_N - 1];
    let mut mask = 0u128;
    for (c, chunk) in v.chunks_exact(LANES).enumerate() {
        let bits = chunk
            .iter()
            .enumerate()
            .fold(0u32, |m, (i, &x)| m | (((x >= floor) as u32) << i));
        mask |= (bits as u128) << (c * LANES);
    }
    let mut best = [(f32::NEG_INFINITY, 0usize); TOP_N];
    while mask != 0 {
        let g = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let x = v[g];
        // Later indices lose ties, so only a strictly larger value enters.
        if x > best[TOP_N - 1].0 {
            let mut k = TOP_N - 1;
            while k > 0 && x > best[k - 1].0 {
                best[k] = best[k - 1];
                k -= 1;
            }
            best[k] = (x, g);
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 build of the scorer runs the portable code's operations in
    /// the same order, so its scores must equal the portable ones bit for
    /// bit (what keeps recognition identical across machines).
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_scorer_gives_the_portable_scores_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("skipped: this processor has no AVX2");
            return;
        }
        let model = &crate::phones::Recogniser::bundled().unwrap().model;
        let scorer = Scorer::new(model);
        // Speech-like features: cepstra of a few voiced and noisy frames.
        let frames: Vec<[f32; FEATURE_DIM]> = (0..40)
            .map(|t| {
                std::array::from_fn(|d| {
                    let h = ((t * FEATURE_DIM + d) as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                    ((h >> 40) % 2000) as f32 / 100.0 - 10.0
                })
            })
            .collect();
        let phones = 0..model.phones.len();
        let portable = scorer.score_phones_portable(&frames, phones.clone());
        // SAFETY: AVX2 was found above.
        #[allow(unsafe_code)]
        let avx2 = unsafe { scorer.score_phones_avx2(&frames, phones) };
        let bits = |rows: &[Vec<f32>]| -> Vec<u32> {
            rows.iter().flatten().map(|v| v.to_bits()).collect()
        };
        assert_eq!(bits(&portable), bits(&avx2));
        assert!(portable.iter().flatten().all(|v| v.is_finite()));
    }

    /// Feature frames near the model's Gaussians (a mean of some phone's
    /// codebook in each stream, moved by up to two standard deviations),
    /// so that the best few Gaussians of a codebook are close contenders.
    fn frames_near_the_model(model: &PhoneModel, count: usize) -> Vec<[f32; FEATURE_DIM]> {
        let mut h = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            h
        };
        (0..count)
            .map(|_| {
                let p = &model.phones[next() as usize % model.phones.len()];
                let mut x = [0f32; FEATURE_DIM];
                for f in 0..STREAMS {
                    let g = next() as usize % GAUSSIANS;
                    for d in 0..STREAM_DIM {
                        let u = (next() >> 40) as f32 / (1u64 << 24) as f32 * 4.0 - 2.0;
                        x[f * CEPSTRA + d] = p.means[f][g][d] + u * p.variances[f][g][d].sqrt();
                    }
                }
                x
            })
            .collect()
    }

    /// The scores the plain way: each Gaussian's density on its own, the
    /// best four by a full sort (higher first, the earlier index on
    /// ties), every term's exponential taken.
    fn reference_scores(scorer: &Scorer, frames: &[[f32; FEATURE_DIM]]) -> Vec<Vec<f32>> {
        frames
            .iter()
            .map(|x| {
                let mut row = vec![0f32; scorer.states()];
                for (p, books) in scorer.codebooks.iter().enumerate() {
                    for (f, cb) in books.iter().enumerate() {
                        let dens: Vec<f32> = (0..GAUSSIANS)
                            .map(|g| {
                                let mut v = cb.constant[g];
                                for d in 0..STREAM_DIM {
                                    let diff = x[f * CEPSTRA + d] - cb.means[d][g];
                                    v -= diff * diff * cb.half_precision[d][g];
                                }
                                v
                            })
                            .collect();
                        let mut order: Vec<usize> = (0..GAUSSIANS).collect();
                        order.sort_by(|a, b| dens[*b].total_cmp(&dens[*a]).then(a.cmp(b)));
                        for s in 0..STATES {
                            let w = &scorer.log_weights[p][s][f];
                            let terms: Vec<f32> =
                                order[..TOP_N].iter().map(|&g| w[g] + dens[g]).collect();
                            let best = terms.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
                            let sum: f32 = terms.iter().map(|v| (v - best).exp()).sum();
                            row[p * STATES + s] += best + sum.ln();
                        }
                    }
                }
                row
            })
            .collect()
    }

    /// The fast scorer (registers blocking, the floor under the top four,
    /// no exponential of the best term) gives the plain scores bit for
    /// bit, and so does the dominant Gaussian.
    #[test]
    fn the_scorer_gives_the_plain_scores_bit_for_bit() {
        let model = &crate::phones::Recogniser::bundled().unwrap().model;
        let scorer = Scorer::new(model);
        let mut frames = frames_near_the_model(model, 60);
        // And a frame far from every Gaussian.
        frames.push([40.0; FEATURE_DIM]);
        let bits = |rows: &[Vec<f32>]| -> Vec<u32> {
            rows.iter().flatten().map(|v| v.to_bits()).collect()
        };
        let fast = scorer.score_all(&frames);
        assert_eq!(bits(&fast), bits(&reference_scores(&scorer, &frames)));
        assert!(fast.iter().flatten().all(|v| v.is_finite()));
        for (t, x) in frames.iter().enumerate().take(20) {
            let (p, s) = (t % model.phones.len(), t % STATES);
            let got = scorer.dominant(x, p, s);
            for f in 0..STREAMS {
                let w = &scorer.log_weights[p][s][f];
                let cb = &scorer.codebooks[p][f];
                let score = |g: usize| {
                    let mut v = cb.constant[g] + w[g];
                    for d in 0..STREAM_DIM {
                        let diff = x[f * CEPSTRA + d] - cb.means[d][g];
                        v -= diff * diff * cb.half_precision[d][g];
                    }
                    v
                };
                let best = (0..GAUSSIANS)
                    .fold((f32::NEG_INFINITY, 0), |a, g| {
                        if score(g) > a.0 {
                            (score(g), g)
                        } else {
                            a
                        }
                    })
                    .1;
                for d in 0..STREAM_DIM {
                    assert_eq!(got[f * CEPSTRA + d].0, cb.means[d][best], "frame {t}");
                }
            }
        }
    }

    /// The same order as a full sort (higher first, the earlier index on
    /// ties), with many ties, infinities and NaNs (never chosen).
    #[test]
    fn top_n_orders_ties_and_odd_values_as_a_full_sort() {
        let reference = |v: &[f32; GAUSSIANS]| -> Vec<usize> {
            let mut order: Vec<usize> = (0..GAUSSIANS)
                .filter(|g| v[*g] > f32::NEG_INFINITY)
                .collect();
            order.sort_by(|a, b| v[*b].total_cmp(&v[*a]).then(a.cmp(b)));
            order.resize(TOP_N.max(order.len()), 0);
            order.truncate(TOP_N);
            order
        };
        for seed in 0..200u64 {
            let v: [f32; GAUSSIANS] = std::array::from_fn(|g| {
                let h = (g as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    ^ seed.wrapping_mul(0xD6E8_FEB8_6659_FD93);
                let h = h ^ (h >> 29);
                match seed % 5 {
                    // Five values only: ties everywhere.
                    0 => (h % 5) as f32,
                    // Mostly −∞, a few values in one column.
                    1 => {
                        if g % LANES == 3 && h.is_multiple_of(7) {
                            (h % 11) as f32
                        } else {
                            f32::NEG_INFINITY
                        }
                    }
                    // NaNs among the values.
                    2 => {
                        if h.is_multiple_of(9) {
                            f32::NAN
                        } else {
                            (h % 1000) as f32
                        }
                    }
                    // The best values crowded into one column.
                    3 => {
                        if g % LANES == 5 {
                            1000.0 + (h % 100) as f32
                        } else {
                            (h % 1000) as f32
                        }
                    }
                    _ => ((h >> 20) % 100_000) as f32 / 7.0 - 5000.0,
                }
            });
            assert_eq!(top_n(&v).to_vec(), reference(&v), "seed {seed}: {v:?}");
        }
        assert_eq!(top_n(&[f32::NAN; GAUSSIANS]), [0; TOP_N]);
    }

    #[test]
    fn top_n_finds_the_largest_values_wherever_they_are() {
        for seed in 0..50u64 {
            let v: [f32; GAUSSIANS] = std::array::from_fn(|g| {
                let h = (g as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ seed.wrapping_mul(31);
                ((h >> 40) % 1000) as f32 - if seed % 3 == 0 && g < 8 { -2000.0 } else { 0.0 }
            });
            let mut order: Vec<usize> = (0..GAUSSIANS).collect();
            order.sort_by(|a, b| v[*b].total_cmp(&v[*a]).then(a.cmp(b)));
            let mut got = top_n(&v).to_vec();
            let mut want = order[..TOP_N].to_vec();
            got.sort();
            want.sort();
            assert_eq!(got, want, "seed {seed}");
        }
    }
}
