//! Bigram over cluster labels, counted over consecutive segments as a word
//! bigram is over words: P(next cluster | this cluster), with interpolated
//! smoothing toward the unigram so pairs never seen keep a small
//! probability. A segment is a maximal run of one label, so a cluster never
//! follows itself.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bigram {
    /// P(first cluster of an utterance).
    pub start: Vec<f64>,
    /// P(j | i), rows sum to one, zero diagonal.
    pub transitions: Vec<Vec<f64>>,
}

/// Mass given to the unigram in each row, in pseudo-counts.
pub const SMOOTHING: f64 = 1.0;

impl Bigram {
    /// From label sequences of segments (one sequence per utterance).
    pub fn train(sequences: &[Vec<usize>], k: usize) -> Bigram {
        let mut counts = vec![vec![0f64; k]; k];
        let mut unigram = vec![1f64; k]; // add-one
        let mut starts = vec![0.5f64; k];
        for seq in sequences {
            if let Some(&first) = seq.first() {
                starts[first] += 1.0;
            }
            for &l in seq {
                unigram[l] += 1.0;
            }
            for w in seq.windows(2) {
                if w[0] != w[1] {
                    counts[w[0]][w[1]] += 1.0;
                }
            }
        }
        let transitions = (0..k)
            .map(|i| {
                // Unigram without i itself.
                let u_sum: f64 = (0..k).filter(|&j| j != i).map(|j| unigram[j]).sum();
                let c_sum: f64 = counts[i].iter().sum();
                (0..k)
                    .map(|j| {
                        if j == i || k == 1 {
                            0.0
                        } else {
                            (counts[i][j] + SMOOTHING * unigram[j] / u_sum) / (c_sum + SMOOTHING)
                        }
                    })
                    .collect()
            })
            .collect();
        let s_sum: f64 = starts.iter().sum();
        Bigram {
            start: starts.iter().map(|v| v / s_sum).collect(),
            transitions,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_dominate_and_unseen_pairs_keep_some_probability() {
        let seqs = vec![vec![0, 1, 0, 1, 2], vec![0, 1, 2]];
        let b = Bigram::train(&seqs, 4);
        for row in &b.transitions {
            assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert_eq!(b.transitions[1][1], 0.0);
        assert!(b.transitions[0][1] > 0.7);
        assert!(b.transitions[0][3] > 0.0 && b.transitions[0][3] < 0.1);
        assert!(b.start[0] > b.start[1]);
    }
}
