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
use crate::viterbi::{ln, switch_scores, LoopNetwork};
pub use crate::viterbi::{Decoded, FrameBias};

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

/// The cluster network: the HMMs' own transitions inside a model, the
/// bigram (weighted) between models, and one emitter per flat state.
struct Network {
    net: LoopNetwork,
    emitters: Vec<FastMixture>,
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
        let net = LoopNetwork {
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
            log_switch: switch_scores(k, |a, b| {
                p.grammar_weight * ln(bigram.transitions[a][b]) + p.insertion_penalty
            }),
        };
        Network {
            net,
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
    net.net
        .decode(obs.len(), |t, out| net.emissions(&obs[t], out), bias)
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
    net.net
        .decode_reference(obs.len(), |t, out| net.emissions(&obs[t], out))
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
