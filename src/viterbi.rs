//! Viterbi search through a loop of small left-to-right models, as a
//! recogniser decodes a word or phone loop: inside a model its own
//! transitions; leaving model k from state i (log-probability
//! `log_exit[k][i]`) enters model l at its entry states with
//! `log_switch[k][l]` added. The result is the most likely model per frame.
//!
//! The head-motion decoder (cluster HMMs joined by a bigram) and the phone
//! recogniser (phone HMMs joined by a phone bigram) both search this way.
//! [`LoopNetwork::decode`] keeps only the best exit of each model per
//! frame, so a frame costs O(K² + K·S²) instead of O((K·S)²).

/// A loop of `k` models of `s` states each, in the log domain; state (k, s)
/// has the flat index k·S + s. −∞ marks a transition that does not exist.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopNetwork {
    pub k: usize,
    pub s: usize,
    /// Entry into flat state i at t = 0.
    pub log_start: Vec<f64>,
    /// `[k][s]`: entering model k at state s after a switch.
    pub log_enter: Vec<Vec<f64>>,
    /// `[k][i][j]`: staying inside model k from state i to j.
    pub log_stay: Vec<Vec<Vec<f64>>>,
    /// `[k][i]`: leaving model k from state i.
    pub log_exit: Vec<Vec<f64>>,
    /// `[k][l]`: switching from model k to model l.
    pub log_switch: Vec<Vec<f64>>,
}

/// The decoded path and its log-score.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    /// The model (cluster, phone) at each frame.
    pub clusters: Vec<usize>,
    pub log_score: f64,
}

/// A per-frame, per-model log-score added during decoding (for example −∞
/// on models a constraint rules out at that frame).
pub type FrameBias<'a> = &'a dyn Fn(usize, usize) -> f64;

/// Natural log with ln 0 = −∞.
pub fn ln(v: f64) -> f64 {
    if v > 0.0 {
        v.ln()
    } else {
        f64::NEG_INFINITY
    }
}

/// The `[k][l]` switch scores `score(k, l)` between `count` models, −∞ on
/// the diagonal (a model does not follow itself).
pub fn switch_scores(count: usize, score: impl Fn(usize, usize) -> f64) -> Vec<Vec<f64>> {
    (0..count)
        .map(|a| {
            (0..count)
                .map(|b| {
                    if a == b {
                        f64::NEG_INFINITY
                    } else {
                        score(a, b)
                    }
                })
                .collect()
        })
        .collect()
}

impl LoopNetwork {
    /// The most likely path over `frames` frames; `emissions(t, out)` fills
    /// the log-likelihood of frame t in every flat state.
    pub fn decode(
        &self,
        frames: usize,
        mut emissions: impl FnMut(usize, &mut [f64]),
        bias: Option<FrameBias>,
    ) -> Decoded {
        let (k, s) = (self.k, self.s);
        if frames == 0 || k == 0 {
            return Decoded {
                clusters: Vec::new(),
                log_score: 0.0,
            };
        }
        let n = k * s;
        let mut back = vec![0u32; frames * n];
        let mut emit = vec![0.0; n];
        let mut delta = vec![0.0; n];
        emissions(0, &mut emit);
        for i in 0..n {
            let b = bias.map_or(0.0, |f| f(0, i / s));
            delta[i] = self.log_start[i] + emit[i] + b;
        }
        let mut next = vec![0.0; n];
        let mut exit_best = vec![(f64::NEG_INFINITY, 0u32); k];
        // `[l·k + c]`: the switch scores into model l, contiguous for the
        // search over c below (the same sums and comparisons as reading
        // `log_switch[c][l]`).
        let into: Vec<f64> = (0..k * k).map(|i| self.log_switch[i % k][i / k]).collect();
        for t in 1..frames {
            emissions(t, &mut emit);
            for (c, eb) in exit_best.iter_mut().enumerate() {
                *eb = (f64::NEG_INFINITY, 0);
                for i in 0..s {
                    let v = delta[c * s + i] + self.log_exit[c][i];
                    if v > eb.0 {
                        *eb = (v, (c * s + i) as u32);
                    }
                }
            }
            for (l, switch) in into.chunks_exact(k).enumerate() {
                let mut entry = (f64::NEG_INFINITY, 0u32);
                for (eb, sw) in exit_best.iter().zip(switch) {
                    let v = eb.0 + sw;
                    if v > entry.0 {
                        entry = (v, eb.1);
                    }
                }
                let b = bias.map_or(0.0, |f| f(t, l));
                for j in 0..s {
                    let mut best = (entry.0 + self.log_enter[l][j], entry.1);
                    for i in 0..s {
                        let v = delta[l * s + i] + self.log_stay[l][i][j];
                        if v > best.0 {
                            best = (v, (l * s + i) as u32);
                        }
                    }
                    next[l * s + j] = best.0 + emit[l * s + j] + b;
                    back[t * n + l * s + j] = best.1;
                }
            }
            std::mem::swap(&mut delta, &mut next);
        }
        backtrack(&delta, &back, n, s, frames)
    }

    /// Plain Viterbi over the flattened network (all (K·S)² transitions),
    /// for checking [`LoopNetwork::decode`].
    pub fn decode_reference(
        &self,
        frames: usize,
        mut emissions: impl FnMut(usize, &mut [f64]),
    ) -> Decoded {
        let (k, s) = (self.k, self.s);
        let n = k * s;
        let log_a = |from: usize, to: usize| -> f64 {
            let (a, i) = (from / s, from % s);
            let (b, j) = (to / s, to % s);
            if a == b {
                self.log_stay[a][i][j]
            } else {
                self.log_exit[a][i] + self.log_switch[a][b] + self.log_enter[b][j]
            }
        };
        let mut emit = vec![0.0; n];
        emissions(0, &mut emit);
        let mut delta: Vec<f64> = (0..n).map(|i| self.log_start[i] + emit[i]).collect();
        let mut back = vec![0u32; frames * n];
        for t in 1..frames {
            emissions(t, &mut emit);
            let mut next = vec![f64::NEG_INFINITY; n];
            for to in 0..n {
                for from in 0..n {
                    let v = delta[from] + log_a(from, to);
                    if v > next[to] {
                        next[to] = v;
                        back[t * n + to] = from as u32;
                    }
                }
                next[to] += emit[to];
            }
            delta = next;
        }
        backtrack(&delta, &back, n, s, frames)
    }
}

fn backtrack(delta: &[f64], back: &[u32], n: usize, s: usize, frames: usize) -> Decoded {
    let (mut state, log_score) =
        delta
            .iter()
            .enumerate()
            .fold((0usize, f64::NEG_INFINITY), |acc, (i, v)| {
                if *v > acc.1 {
                    (i, *v)
                } else {
                    acc
                }
            });
    let mut clusters = vec![0usize; frames];
    for t in (0..frames).rev() {
        clusters[t] = state / s;
        state = back[t * n + state] as usize;
    }
    Decoded {
        clusters,
        log_score,
    }
}
