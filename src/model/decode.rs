//! Viterbi decoding through the network of cluster HMMs joined by the
//! bigram, as a recogniser decodes words: inside a model, its own
//! transitions; leaving model k from state i (probability exit_k[i]) enters
//! model l with the bigram's P(l | k) raised to the grammar weight and the
//! insertion penalty added (log domain; negative values mean fewer cluster
//! changes). The result is the most likely cluster per frame.
//!
//! `decode` keeps only the best exit of each model per frame, so a frame
//! costs O(K² + K·S²) instead of O((K·S)²); `decode_reference` is the plain
//! Viterbi over the flattened network, kept to check it.

use super::bigram::Bigram;
use super::hmm::{FastMixture, Hmm, Obs};

/// How the network is weighted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetworkParams {
    /// Exponent on the bigram probabilities (1 = as trained).
    pub grammar_weight: f64,
    /// Log-score added at every change of cluster.
    pub insertion_penalty: f64,
}

impl Default for NetworkParams {
    fn default() -> Self {
        NetworkParams {
            grammar_weight: 1.0,
            insertion_penalty: 0.0,
        }
    }
}

fn ln(v: f64) -> f64 {
    if v > 0.0 {
        v.ln()
    } else {
        f64::NEG_INFINITY
    }
}

/// Log-domain network, flattened: state (k, s) has index k·S + s.
struct Network {
    k: usize,
    s: usize,
    log_start: Vec<f64>,          // entry into (k, s) at t = 0
    log_enter: Vec<Vec<f64>>,     // [k][s]: log start_k[s]
    log_stay: Vec<Vec<Vec<f64>>>, // [k][i][j]
    log_exit: Vec<Vec<f64>>,      // [k][i]
    log_switch: Vec<Vec<f64>>,    // [k][l]: gw·log P(l|k) + penalty
    emitters: Vec<FastMixture>,   // per flat state
}

impl Network {
    fn new(hmms: &[Hmm], bigram: &Bigram, p: &NetworkParams) -> Network {
        let k = hmms.len();
        let s = hmms[0].state_count();
        let log_enter: Vec<Vec<f64>> = hmms
            .iter()
            .map(|h| h.start.iter().map(|v| ln(*v)).collect())
            .collect();
        let mut log_start = Vec::with_capacity(k * s);
        for (c, enter) in log_enter.iter().enumerate() {
            for e in enter {
                log_start.push(p.grammar_weight * ln(bigram.start[c]) + e);
            }
        }
        Network {
            k,
            s,
            log_start,
            log_enter,
            log_stay: hmms
                .iter()
                .map(|h| {
                    (0..s)
                        .map(|i| {
                            (0..s)
                                .map(|j| ln(h.transitions[i][j]) + ln(1.0 - h.exit[i]))
                                .collect()
                        })
                        .collect()
                })
                .collect(),
            log_exit: hmms
                .iter()
                .map(|h| h.exit.iter().map(|v| ln(*v)).collect())
                .collect(),
            log_switch: (0..k)
                .map(|a| {
                    (0..k)
                        .map(|b| {
                            if a == b {
                                f64::NEG_INFINITY
                            } else {
                                p.grammar_weight * ln(bigram.transitions[a][b])
                                    + p.insertion_penalty
                            }
                        })
                        .collect()
                })
                .collect(),
            emitters: hmms
                .iter()
                .flat_map(|h| h.states.iter().map(FastMixture::new))
                .collect(),
        }
    }

    fn emissions(&self, o: &Obs, out: &mut [f64]) {
        for (slot, e) in out.iter_mut().zip(&self.emitters) {
            *slot = e.log_density(o);
        }
    }
}

/// Decoded path and its log-score.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    pub clusters: Vec<usize>,
    pub log_score: f64,
}

/// A per-frame, per-cluster log-score added during decoding (for example
/// −∞ on clusters a constraint rules out at that frame).
pub type FrameBias<'a> = &'a dyn Fn(usize, usize) -> f64;

/// Most likely cluster sequence for `obs`.
pub fn decode(
    hmms: &[Hmm],
    bigram: &Bigram,
    params: &NetworkParams,
    obs: &[Obs],
    bias: Option<FrameBias>,
) -> Decoded {
    if obs.is_empty() || hmms.is_empty() {
        return Decoded {
            clusters: Vec::new(),
            log_score: 0.0,
        };
    }
    let net = Network::new(hmms, bigram, params);
    let (k, s) = (net.k, net.s);
    let n = k * s;
    let t_count = obs.len();
    let mut back = vec![0u32; t_count * n];
    let mut emit = vec![0.0; n];
    let mut delta = vec![0.0; n];
    net.emissions(&obs[0], &mut emit);
    for i in 0..n {
        let b = bias.map_or(0.0, |f| f(0, i / s));
        delta[i] = net.log_start[i] + emit[i] + b;
    }
    let mut next = vec![0.0; n];
    let mut exit_best = vec![(f64::NEG_INFINITY, 0u32); k];
    for t in 1..t_count {
        net.emissions(&obs[t], &mut emit);
        for (c, eb) in exit_best.iter_mut().enumerate() {
            *eb = (f64::NEG_INFINITY, 0);
            for i in 0..s {
                let v = delta[c * s + i] + net.log_exit[c][i];
                if v > eb.0 {
                    *eb = (v, (c * s + i) as u32);
                }
            }
        }
        for l in 0..k {
            let mut entry = (f64::NEG_INFINITY, 0u32);
            for (c, eb) in exit_best.iter().enumerate() {
                let v = eb.0 + net.log_switch[c][l];
                if v > entry.0 {
                    entry = (v, eb.1);
                }
            }
            let b = bias.map_or(0.0, |f| f(t, l));
            for j in 0..s {
                let mut best = (entry.0 + net.log_enter[l][j], entry.1);
                for i in 0..s {
                    let v = delta[l * s + i] + net.log_stay[l][i][j];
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
    backtrack(&delta, &back, n, s, t_count)
}

fn backtrack(delta: &[f64], back: &[u32], n: usize, s: usize, t_count: usize) -> Decoded {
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
    let mut clusters = vec![0usize; t_count];
    for t in (0..t_count).rev() {
        clusters[t] = state / s;
        state = back[t * n + state] as usize;
    }
    Decoded {
        clusters,
        log_score,
    }
}

/// Plain Viterbi over the flattened network (all (K·S)² transitions), for
/// checking `decode`.
pub fn decode_reference(
    hmms: &[Hmm],
    bigram: &Bigram,
    params: &NetworkParams,
    obs: &[Obs],
) -> Decoded {
    let net = Network::new(hmms, bigram, params);
    let (k, s) = (net.k, net.s);
    let n = k * s;
    let log_a = |from: usize, to: usize| -> f64 {
        let (a, i) = (from / s, from % s);
        let (b, j) = (to / s, to % s);
        if a == b {
            net.log_stay[a][i][j]
        } else {
            net.log_exit[a][i] + net.log_switch[a][b] + net.log_enter[b][j]
        }
    };
    let mut emit = vec![0.0; n];
    net.emissions(&obs[0], &mut emit);
    let mut delta: Vec<f64> = (0..n).map(|i| net.log_start[i] + emit[i]).collect();
    let mut back = vec![0u32; obs.len() * n];
    for (t, o) in obs.iter().enumerate().skip(1) {
        net.emissions(o, &mut emit);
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
    backtrack(&delta, &back, n, s, obs.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hmm::Mixture;
    use crate::prosody::DIM;
    use crate::random::{uniform, Stream};

    fn random_model(k: usize, s: usize, seed: u64) -> (Vec<Hmm>, Bigram) {
        let mut c = 0u64;
        let mut u = || {
            c += 1;
            uniform(seed, Stream::BigramPath, c)
        };
        let norm = |n: usize, u: &mut dyn FnMut() -> f64| {
            let v: Vec<f64> = (0..n).map(|_| 0.05 + u()).collect();
            let sum: f64 = v.iter().sum();
            v.into_iter().map(|x| x / sum).collect::<Vec<f64>>()
        };
        let hmms: Vec<Hmm> = (0..k)
            .map(|_| Hmm {
                start: norm(s, &mut u),
                transitions: (0..s).map(|_| norm(s, &mut u)).collect(),
                exit: (0..s).map(|_| 0.3 * u()).collect(),
                states: (0..s)
                    .map(|_| Mixture {
                        weights: vec![0.5, 0.5],
                        means: vec![
                            std::array::from_fn(|_| 2.0 * u() - 1.0),
                            std::array::from_fn(|_| 2.0 * u() - 1.0),
                        ],
                        variances: vec![[0.5 + u(); DIM], [0.5 + u(); DIM]],
                    })
                    .collect(),
            })
            .collect();
        let mut transitions: Vec<Vec<f64>> = (0..k).map(|_| norm(k, &mut u)).collect();
        for (i, row) in transitions.iter_mut().enumerate() {
            row[i] = 0.0;
            let sum: f64 = row.iter().sum();
            row.iter_mut().for_each(|v| *v /= sum);
        }
        let start = norm(k, &mut u);
        (hmms, Bigram { start, transitions })
    }

    #[test]
    fn fast_decoding_equals_the_flat_reference() {
        for seed in 0..6 {
            let (hmms, bigram) = random_model(4, 3, seed);
            let obs: Vec<Obs> = (0..60)
                .map(|t| std::array::from_fn(|d| (t as f32 * 0.3 + d as f32).sin() * 1.5))
                .collect();
            for params in [
                NetworkParams::default(),
                NetworkParams {
                    grammar_weight: 3.0,
                    insertion_penalty: -5.0,
                },
            ] {
                let fast = decode(&hmms, &bigram, &params, &obs, None);
                let slow = decode_reference(&hmms, &bigram, &params, &obs);
                assert!((fast.log_score - slow.log_score).abs() < 1e-6 * slow.log_score.abs());
                assert_eq!(fast.clusters, slow.clusters, "seed {seed}");
            }
        }
    }

    #[test]
    fn insertion_penalty_reduces_cluster_changes_and_bias_constrains() {
        let (hmms, bigram) = random_model(5, 3, 11);
        let obs: Vec<Obs> = (0..300)
            .map(|t| std::array::from_fn(|d| (t as f32 * 0.21 + d as f32 * 0.7).sin() * 1.5))
            .collect();
        let changes = |c: &[usize]| c.windows(2).filter(|w| w[0] != w[1]).count();
        let free = decode(&hmms, &bigram, &NetworkParams::default(), &obs, None);
        let strict = decode(
            &hmms,
            &bigram,
            &NetworkParams {
                grammar_weight: 1.0,
                insertion_penalty: -40.0,
            },
            &obs,
            None,
        );
        assert!(changes(&strict.clusters) < changes(&free.clusters));
        // Frames 100..110 forced into cluster 2.
        let force = |t: usize, c: usize| {
            if (100..110).contains(&t) && c != 2 {
                f64::NEG_INFINITY
            } else {
                0.0
            }
        };
        let forced = decode(
            &hmms,
            &bigram,
            &NetworkParams::default(),
            &obs,
            Some(&force),
        );
        assert!(forced.clusters[100..110].iter().all(|c| *c == 2));
    }
}
