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
        let mut out = [(0.0, 1.0); FEATURE_DIM];
        for (f, cb) in self.codebooks[phone].iter().enumerate() {
            let w = &self.log_weights[phone][state][f];
            let xs = &x[f * CEPSTRA..(f + 1) * CEPSTRA];
            let score = |g: usize| {
                let mut d = cb.constant[g] + w[g];
                for (k, xd) in xs.iter().enumerate() {
                    let diff = xd - cb.means[k][g];
                    d -= diff * diff * cb.half_precision[k][g];
                }
                d
            };
            let best = (0..GAUSSIANS)
                .map(|g| (score(g), g))
                .fold((f32::NEG_INFINITY, 0), |a, b| if b.0 > a.0 { b } else { a })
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
                    dens.copy_from_slice(&cb.constant);
                    let xs = &x[f * CEPSTRA..(f + 1) * CEPSTRA];
                    for d in 0..STREAM_DIM {
                        let (m, h, xd) = (&cb.means[d], &cb.half_precision[d], xs[d]);
                        for g in 0..GAUSSIANS {
                            let diff = xd - m[g];
                            dens[g] -= diff * diff * h[g];
                        }
                    }
                    let top = top_n(&dens);
                    for (s, w) in weights.iter().enumerate() {
                        let terms = top.map(|g| w[g] + dens[g]);
                        let best = terms.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
                        let sum: f32 = terms.iter().map(|v| (v - best).exp()).sum();
                        row[(p - first) * STATES + s] += best + sum.ln();
                    }
                }
            }
        }
        out
    }
}

/// Indices of the `TOP_N` largest values, best first (the earlier index
/// on ties): one pass that rejects a value with a single comparison
/// against the fourth best so far, the usual case.
#[inline(always)]
fn top_n(v: &[f32; GAUSSIANS]) -> [usize; TOP_N] {
    let mut best = [(f32::NEG_INFINITY, 0usize); TOP_N];
    for (g, &x) in v.iter().enumerate() {
        // Later indices lose ties, so only a strictly larger value enters.
        if x > best[TOP_N - 1].0 {
            let mut i = TOP_N - 1;
            while i > 0 && x > best[i - 1].0 {
                best[i] = best[i - 1];
                i -= 1;
            }
            best[i] = (x, g);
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
