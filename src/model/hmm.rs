//! Hidden Markov models with diagonal-Gaussian mixture states over the 6-D
//! prosody vector: segmental k-means initialisation from the known
//! segmentation, then Baum–Welch re-estimation in scaled arithmetic.
//!
//! The model has a start distribution and a transition matrix whose rows sum
//! to one (as in hmmlearn, so both give the same likelihoods on the same
//! data), and in addition an exit probability per state, estimated from
//! where training segments end, used when decoding runs through a network
//! of models.

use crate::prosody::DIM;
use serde::{Deserialize, Serialize};

/// Observation vector.
pub type Obs = [f32; DIM];

const LOG_2PI: f64 = 1.837_877_066_409_345_5;

/// Most Gaussians a state may have: the fast scorer keeps the component
/// values on the stack, and model files and training refuse more.
pub const MAX_MIXTURES: usize = 8;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Topology {
    /// Left to right: each state loops or moves to the next; starts in the
    /// first state.
    Lr,
    /// Ergodic: any state to any state.
    Ergodic,
}

/// Gaussian mixture of one state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mixture {
    pub weights: Vec<f64>,
    pub means: Vec<[f64; DIM]>,
    pub variances: Vec<[f64; DIM]>,
}

impl Mixture {
    /// Per-component log(w · N(x)), and their log-sum.
    fn component_logs(&self, x: &Obs, out: &mut [f64]) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for (m, slot) in out.iter_mut().enumerate().take(self.weights.len()) {
            let (mu, var) = (&self.means[m], &self.variances[m]);
            let mut q = 0.0;
            let mut logdet = 0.0;
            for d in 0..DIM {
                let diff = x[d] as f64 - mu[d];
                q += diff * diff / var[d];
                logdet += var[d].ln();
            }
            *slot = self.weights[m].ln() - 0.5 * (q + logdet + DIM as f64 * LOG_2PI);
            best = best.max(*slot);
        }
        if best == f64::NEG_INFINITY {
            return best;
        }
        let s: f64 = out
            .iter()
            .take(self.weights.len())
            .map(|v| (v - best).exp())
            .sum();
        best + s.ln()
    }

    pub fn log_density(&self, x: &Obs) -> f64 {
        let mut buf = vec![0.0; self.weights.len()];
        self.component_logs(x, &mut buf)
    }
}

/// Precomputed form of a mixture for fast scoring: weights, means and
/// inverse variances folded into constants.
#[derive(Clone, Debug)]
pub struct FastMixture {
    log_consts: Vec<f64>,
    means: Vec<[f32; DIM]>,
    inv_var: Vec<[f32; DIM]>,
}

impl FastMixture {
    pub fn new(m: &Mixture) -> Self {
        FastMixture {
            log_consts: (0..m.weights.len())
                .map(|i| {
                    let logdet: f64 = m.variances[i].iter().map(|v| v.ln()).sum();
                    m.weights[i].ln() - 0.5 * (logdet + DIM as f64 * LOG_2PI)
                })
                .collect(),
            means: m
                .means
                .iter()
                .map(|mu| std::array::from_fn(|d| mu[d] as f32))
                .collect(),
            inv_var: m
                .variances
                .iter()
                .map(|v| std::array::from_fn(|d| (1.0 / v[d]) as f32))
                .collect(),
        }
    }

    pub fn log_density(&self, x: &Obs) -> f64 {
        let mut best = f64::NEG_INFINITY;
        let mut vals = [0f64; MAX_MIXTURES];
        // Checked on load and in training; a longer mixture cannot get here.
        let n = self.log_consts.len().min(MAX_MIXTURES);
        for m in 0..n {
            let mut q = 0f32;
            for d in 0..DIM {
                let diff = x[d] - self.means[m][d];
                q += diff * diff * self.inv_var[m][d];
            }
            let v = self.log_consts[m] - 0.5 * q as f64;
            vals[m] = v;
            best = best.max(v);
        }
        if n == 1 {
            return best;
        }
        best + vals[..n].iter().map(|v| (v - best).exp()).sum::<f64>().ln()
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hmm {
    pub start: Vec<f64>,
    /// Row-stochastic S×S.
    pub transitions: Vec<Vec<f64>>,
    /// Probability of leaving the model from each state, per frame.
    pub exit: Vec<f64>,
    pub states: Vec<Mixture>,
}

/// Training settings.
#[derive(Clone, Debug, PartialEq)]
pub struct HmmParams {
    pub states: usize,
    pub mixtures: usize,
    pub topology: Topology,
    /// Baum–Welch iterations at most.
    pub max_iterations: usize,
    /// Stop when the log-likelihood gains less than this fraction.
    pub tolerance: f64,
    /// Variance floor, as a fraction of the variance over all training
    /// frames of the dimension (features are normalised, so about 1).
    pub variance_floor: f64,
}

impl Default for HmmParams {
    fn default() -> Self {
        HmmParams {
            states: 3,
            mixtures: 2,
            topology: Topology::Lr,
            max_iterations: 20,
            tolerance: 1e-4,
            variance_floor: 0.01,
        }
    }
}

impl Hmm {
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// log b_s(o_t) for every frame and state.
    pub fn emission_logs(&self, seq: &[Obs]) -> Vec<Vec<f64>> {
        let fast: Vec<FastMixture> = self.states.iter().map(FastMixture::new).collect();
        seq.iter()
            .map(|o| fast.iter().map(|f| f.log_density(o)).collect())
            .collect()
    }

    /// Log-likelihood of a sequence (segment ends anywhere).
    pub fn log_likelihood(&self, seq: &[Obs]) -> f64 {
        forward_backward(self, seq, false).log_likelihood
    }
}

/// Forward–backward results for one sequence.
pub struct Posteriors {
    pub log_likelihood: f64,
    /// γ_t(s), T×S.
    pub gamma: Vec<Vec<f64>>,
    /// Σ_t ξ_t(i, j), S×S.
    pub xi_sum: Vec<Vec<f64>>,
}

/// Scaled forward–backward: each frame's emissions are divided by their
/// maximum and α normalised per frame, the scales kept in log form.
pub fn forward_backward(hmm: &Hmm, seq: &[Obs], want_xi: bool) -> Posteriors {
    let s_count = hmm.state_count();
    let t_count = seq.len();
    let log_b = hmm.emission_logs(seq);
    let mut b = vec![vec![0.0; s_count]; t_count];
    let mut log_scale = 0.0;
    for t in 0..t_count {
        let m = log_b[t].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let m = if m.is_finite() { m } else { 0.0 };
        log_scale += m;
        for s in 0..s_count {
            b[t][s] = (log_b[t][s] - m).exp();
        }
    }
    let mut alpha = vec![vec![0.0; s_count]; t_count];
    let mut c = vec![0.0; t_count];
    for t in 0..t_count {
        for j in 0..s_count {
            let prior = if t == 0 {
                hmm.start[j]
            } else {
                (0..s_count)
                    .map(|i| alpha[t - 1][i] * hmm.transitions[i][j])
                    .sum()
            };
            alpha[t][j] = prior * b[t][j];
        }
        c[t] = alpha[t].iter().sum::<f64>();
        if c[t] <= 0.0 || !c[t].is_finite() {
            c[t] = 1e-300;
        }
        for v in alpha[t].iter_mut() {
            *v /= c[t];
        }
    }
    let log_likelihood = log_scale + c.iter().map(|v| v.ln()).sum::<f64>();
    let mut beta = vec![vec![1.0; s_count]; t_count];
    for t in (0..t_count.saturating_sub(1)).rev() {
        for i in 0..s_count {
            beta[t][i] = (0..s_count)
                .map(|j| hmm.transitions[i][j] * b[t + 1][j] * beta[t + 1][j])
                .sum::<f64>()
                / c[t + 1];
        }
    }
    let gamma: Vec<Vec<f64>> = (0..t_count)
        .map(|t| {
            let row: Vec<f64> = (0..s_count).map(|s| alpha[t][s] * beta[t][s]).collect();
            let sum: f64 = row.iter().sum::<f64>().max(1e-300);
            row.into_iter().map(|v| v / sum).collect()
        })
        .collect();
    let mut xi_sum = vec![vec![0.0; s_count]; s_count];
    if want_xi {
        for t in 0..t_count.saturating_sub(1) {
            for i in 0..s_count {
                for j in 0..s_count {
                    xi_sum[i][j] +=
                        alpha[t][i] * hmm.transitions[i][j] * b[t + 1][j] * beta[t + 1][j]
                            / c[t + 1];
                }
            }
        }
    }
    Posteriors {
        log_likelihood,
        gamma,
        xi_sum,
    }
}

/// Viterbi state path of one sequence within a single model.
pub fn viterbi(hmm: &Hmm, seq: &[Obs]) -> Vec<usize> {
    let s_count = hmm.state_count();
    let log_b = hmm.emission_logs(seq);
    let log_a: Vec<Vec<f64>> = hmm
        .transitions
        .iter()
        .map(|r| r.iter().map(|v| v.ln()).collect())
        .collect();
    let mut delta: Vec<f64> = (0..s_count)
        .map(|s| hmm.start[s].ln() + log_b[0][s])
        .collect();
    let mut back = vec![vec![0usize; s_count]; seq.len()];
    for t in 1..seq.len() {
        let mut next = vec![f64::NEG_INFINITY; s_count];
        for j in 0..s_count {
            for i in 0..s_count {
                let v = delta[i] + log_a[i][j];
                if v > next[j] {
                    next[j] = v;
                    back[t][j] = i;
                }
            }
            next[j] += log_b[t][j];
        }
        delta = next;
    }
    let mut s = (0..s_count)
        .max_by(|a, b| delta[*a].total_cmp(&delta[*b]))
        .unwrap_or(0);
    let mut path = vec![0; seq.len()];
    for t in (0..seq.len()).rev() {
        path[t] = s;
        s = back[t][s];
    }
    path
}

/// Why a model cannot be trained.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HmmError {
    #[error("{mixtures} mixtures per state: expected 1..={MAX_MIXTURES}")]
    Mixtures { mixtures: usize },
    #[error("{frames} frames in {segments} usable segments: too few for {states} states × {mixtures} mixtures (needs at least {needed} frames); use fewer clusters, states or mixtures, or more data")]
    TooLittleData {
        frames: usize,
        segments: usize,
        states: usize,
        mixtures: usize,
        needed: usize,
    },
}

/// Frames needed per Gaussian for a trustworthy estimate (mean and
/// variance of 6 dimensions).
pub const FRAMES_PER_GAUSSIAN: usize = 10;

/// k-means of `frames` into `m` diagonal Gaussians (deterministic splitting
/// start), variances floored.
fn fit_mixture(frames: &[Obs], m: usize, floor: &[f64; DIM]) -> Mixture {
    let n = frames.len().max(1);
    let mean_of = |idx: &[usize]| -> [f64; DIM] {
        let k = idx.len().max(1) as f64;
        std::array::from_fn(|d| idx.iter().map(|&i| frames[i][d] as f64).sum::<f64>() / k)
    };
    let all: Vec<usize> = (0..frames.len()).collect();
    let mut centres = vec![mean_of(&all)];
    let dist =
        |a: &Obs, c: &[f64; DIM]| -> f64 { (0..DIM).map(|d| (a[d] as f64 - c[d]).powi(2)).sum() };
    let mut assign = vec![0usize; frames.len()];
    while centres.len() < m {
        let splits = (m - centres.len()).min(centres.len());
        for i in 0..splits {
            let c = centres[i];
            centres[i] = std::array::from_fn(|d| c[d] + 0.1);
            centres.push(std::array::from_fn(|d| c[d] - 0.1));
        }
        for _ in 0..20 {
            for (f, a) in frames.iter().zip(assign.iter_mut()) {
                *a = (0..centres.len())
                    .min_by(|x, y| dist(f, &centres[*x]).total_cmp(&dist(f, &centres[*y])))
                    .unwrap_or(0);
            }
            for (k, c) in centres.iter_mut().enumerate() {
                let members: Vec<usize> = (0..frames.len()).filter(|&i| assign[i] == k).collect();
                if !members.is_empty() {
                    *c = mean_of(&members);
                }
            }
        }
    }
    for (f, a) in frames.iter().zip(assign.iter_mut()) {
        *a = (0..centres.len())
            .min_by(|x, y| dist(f, &centres[*x]).total_cmp(&dist(f, &centres[*y])))
            .unwrap_or(0);
    }
    let mut mix = Mixture {
        weights: Vec::with_capacity(m),
        means: Vec::with_capacity(m),
        variances: Vec::with_capacity(m),
    };
    for (k, centre) in centres.iter().enumerate() {
        let members: Vec<usize> = (0..frames.len()).filter(|&i| assign[i] == k).collect();
        let count = members.len();
        let mean = if count > 0 {
            mean_of(&members)
        } else {
            *centre
        };
        let var: [f64; DIM] = std::array::from_fn(|d| {
            let v = members
                .iter()
                .map(|&i| (frames[i][d] as f64 - mean[d]).powi(2))
                .sum::<f64>()
                / count.max(1) as f64;
            v.max(floor[d])
        });
        mix.weights.push(((count as f64) / n as f64).max(1e-3));
        mix.means.push(mean);
        mix.variances.push(var);
    }
    let total: f64 = mix.weights.iter().sum();
    for w in &mut mix.weights {
        *w /= total;
    }
    mix
}

/// Allowed transitions of a topology (true = may be non-zero).
fn allowed(topology: Topology, s: usize) -> Vec<Vec<bool>> {
    (0..s)
        .map(|i| {
            (0..s)
                .map(|j| match topology {
                    Topology::Lr => j == i || j == i + 1,
                    Topology::Ergodic => true,
                })
                .collect()
        })
        .collect()
}

/// The segments a model of `states` states can pass through: a
/// left-to-right model needs one frame per state, an ergodic one a frame.
pub fn usable_segments<'a>(
    segments: &[&'a [Obs]],
    states: usize,
    topology: Topology,
) -> Vec<&'a [Obs]> {
    segments
        .iter()
        .copied()
        .filter(|s| match topology {
            Topology::Lr => s.len() >= states,
            Topology::Ergodic => !s.is_empty(),
        })
        .collect()
}

/// Initial model from the known segmentation (segmental k-means): each
/// segment cut evenly into S parts, state Gaussians by k-means, then three
/// rounds of Viterbi re-alignment and re-fitting.
pub fn initialise(
    segments: &[&[Obs]],
    params: &HmmParams,
    floor: &[f64; DIM],
) -> Result<Hmm, HmmError> {
    let s_count = params.states;
    if !(1..=MAX_MIXTURES).contains(&params.mixtures) {
        return Err(HmmError::Mixtures {
            mixtures: params.mixtures,
        });
    }
    let usable = usable_segments(segments, s_count, params.topology);
    let frames: usize = usable.iter().map(|s| s.len()).sum();
    let needed = s_count * params.mixtures * FRAMES_PER_GAUSSIAN;
    if frames < needed || usable.is_empty() {
        return Err(HmmError::TooLittleData {
            frames,
            segments: usable.len(),
            states: s_count,
            mixtures: params.mixtures,
            needed,
        });
    }
    let mut alignment: Vec<Vec<usize>> = usable
        .iter()
        .map(|seg| (0..seg.len()).map(|t| t * s_count / seg.len()).collect())
        .collect();
    let mask = allowed(params.topology, s_count);
    let mut hmm = Hmm {
        start: vec![0.0; s_count],
        transitions: vec![vec![0.0; s_count]; s_count],
        exit: vec![0.0; s_count],
        states: Vec::new(),
    };
    for round in 0..4 {
        let mut per_state: Vec<Vec<Obs>> = vec![Vec::new(); s_count];
        let mut counts = vec![vec![0.0f64; s_count]; s_count];
        let mut starts = vec![0.0f64; s_count];
        let mut ends = vec![0.0f64; s_count];
        for (seg, path) in usable.iter().zip(&alignment) {
            starts[path[0]] += 1.0;
            ends[path[path.len() - 1]] += 1.0;
            for t in 0..seg.len() {
                per_state[path[t]].push(seg[t]);
                if t + 1 < seg.len() {
                    counts[path[t]][path[t + 1]] += 1.0;
                }
            }
        }
        // A state that lost every frame borrows its neighbours'.
        for s in 0..s_count {
            if per_state[s].len() < params.mixtures {
                let donor = (0..s_count)
                    .max_by_key(|&k| per_state[k].len())
                    .unwrap_or(0);
                per_state[s] = per_state[donor].clone();
            }
        }
        hmm.states = per_state
            .iter()
            .map(|f| fit_mixture(f, params.mixtures, floor))
            .collect();
        for i in 0..s_count {
            // Counts plus a little mass on every allowed transition, so that
            // ergodic models keep all paths open.
            let row: Vec<f64> = (0..s_count)
                .map(|j| if mask[i][j] { counts[i][j] + 0.5 } else { 0.0 })
                .collect();
            let sum: f64 = row.iter().sum();
            hmm.transitions[i] = row.into_iter().map(|v| v / sum).collect();
        }
        match params.topology {
            Topology::Lr => {
                hmm.start = (0..s_count)
                    .map(|s| if s == 0 { 1.0 } else { 0.0 })
                    .collect();
            }
            Topology::Ergodic => {
                let sum: f64 = starts.iter().map(|v| v + 0.5).sum();
                hmm.start = starts.iter().map(|v| (v + 0.5) / sum).collect();
            }
        }
        let occupancy: Vec<f64> = per_state.iter().map(|f| f.len() as f64).collect();
        hmm.exit = (0..s_count)
            .map(|s| (ends[s] / occupancy[s].max(1.0)).min(1.0))
            .collect();
        if round < 3 {
            alignment = usable.iter().map(|seg| viterbi(&hmm, seg)).collect();
        }
    }
    Ok(hmm)
}

/// Statistics accumulated over sequences in one E-step.
struct Accumulator {
    start: Vec<f64>,
    trans: Vec<Vec<f64>>,
    occupancy: Vec<f64>,
    ends: Vec<f64>,
    weight: Vec<Vec<f64>>,
    sum: Vec<Vec<[f64; DIM]>>,
    sum_sq: Vec<Vec<[f64; DIM]>>,
    log_likelihood: f64,
}

/// Where the variance update centres the data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarianceCentre {
    /// Around the newly estimated means: the exact maximum-likelihood
    /// M-step (the default).
    NewMeans,
    /// Around the previous iteration's means, as hmmlearn's GMMHMM does; a
    /// generalised-EM step, kept to compare with hmmlearn like for like.
    PreviousMeans,
}

/// One Baum–Welch iteration: E-step over all sequences, then M-step.
/// Returns the log-likelihood of the data under the model before the update.
pub fn baum_welch_step(hmm: &mut Hmm, sequences: &[&[Obs]], floor: &[f64; DIM]) -> f64 {
    baum_welch_step_with(hmm, sequences, floor, VarianceCentre::NewMeans)
}

/// [`baum_welch_step`] with a choice of variance centre.
pub fn baum_welch_step_with(
    hmm: &mut Hmm,
    sequences: &[&[Obs]],
    floor: &[f64; DIM],
    centre: VarianceCentre,
) -> f64 {
    let s_count = hmm.state_count();
    let m_count = hmm.states[0].weights.len();
    let mut acc = Accumulator {
        start: vec![0.0; s_count],
        trans: vec![vec![0.0; s_count]; s_count],
        occupancy: vec![0.0; s_count],
        ends: vec![0.0; s_count],
        weight: vec![vec![0.0; m_count]; s_count],
        sum: vec![vec![[0.0; DIM]; m_count]; s_count],
        sum_sq: vec![vec![[0.0; DIM]; m_count]; s_count],
        log_likelihood: 0.0,
    };
    let mut comp = vec![0.0; m_count];
    for seq in sequences {
        if seq.is_empty() {
            continue;
        }
        let post = forward_backward(hmm, seq, true);
        acc.log_likelihood += post.log_likelihood;
        for s in 0..s_count {
            acc.start[s] += post.gamma[0][s];
            acc.ends[s] += post.gamma[seq.len() - 1][s];
            for j in 0..s_count {
                acc.trans[s][j] += post.xi_sum[s][j];
            }
        }
        for (t, o) in seq.iter().enumerate() {
            for s in 0..s_count {
                let g = post.gamma[t][s];
                if g < 1e-12 {
                    continue;
                }
                acc.occupancy[s] += g;
                let total = hmm.states[s].component_logs(o, &mut comp);
                for m in 0..m_count {
                    let r = g * (comp[m] - total).exp();
                    acc.weight[s][m] += r;
                    for d in 0..DIM {
                        let x = o[d] as f64;
                        acc.sum[s][m][d] += r * x;
                        acc.sum_sq[s][m][d] += r * x * x;
                    }
                }
            }
        }
    }
    // M-step. Zero transitions stay zero, so topologies are kept.
    let start_sum: f64 = acc.start.iter().sum();
    if start_sum > 0.0 {
        hmm.start = acc.start.iter().map(|v| v / start_sum).collect();
    }
    for i in 0..s_count {
        let row_sum: f64 = acc.trans[i].iter().sum();
        if row_sum > 0.0 {
            hmm.transitions[i] = acc.trans[i].iter().map(|v| v / row_sum).collect();
        }
        hmm.exit[i] = (acc.ends[i] / acc.occupancy[i].max(1e-12)).min(1.0);
        let total_w: f64 = acc.weight[i].iter().sum();
        if total_w <= 1e-9 {
            continue; // state unused this round: keep its parameters
        }
        let mix = &mut hmm.states[i];
        for m in 0..m_count {
            let w = acc.weight[i][m];
            mix.weights[m] = (w / total_w).max(1e-6);
            if w > 1e-9 {
                for d in 0..DIM {
                    let mean = acc.sum[i][m][d] / w;
                    let (ex, ex2) = (mean, acc.sum_sq[i][m][d] / w);
                    // E[(x − c)²] = E[x²] − 2c·E[x] + c².
                    let c = match centre {
                        VarianceCentre::NewMeans => mean,
                        VarianceCentre::PreviousMeans => mix.means[m][d],
                    };
                    mix.means[m][d] = mean;
                    mix.variances[m][d] = (ex2 - 2.0 * c * ex + c * c).max(floor[d]);
                }
            }
        }
        let ws: f64 = mix.weights.iter().sum();
        for w in &mut mix.weights {
            *w /= ws;
        }
    }
    acc.log_likelihood
}

/// Initialises and trains one model; returns it with the log-likelihood
/// history (one value per iteration, before that iteration's update).
pub fn train(
    segments: &[&[Obs]],
    params: &HmmParams,
    floor: &[f64; DIM],
) -> Result<(Hmm, Vec<f64>), HmmError> {
    let mut hmm = initialise(segments, params, floor)?;
    let usable = usable_segments(segments, params.states, params.topology);
    let mut history = Vec::new();
    for _ in 0..params.max_iterations {
        let ll = baum_welch_step(&mut hmm, &usable, floor);
        let converged = history
            .last()
            .is_some_and(|&prev: &f64| (ll - prev).abs() <= params.tolerance * prev.abs());
        history.push(ll);
        if converged {
            break;
        }
    }
    Ok((hmm, history))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::{pick, uniform, Stream};

    fn gauss(seed: u64, i: u64) -> f64 {
        // Box–Muller from the counter-based generator.
        let u1 = uniform(seed, Stream::BigramPath, 2 * i).max(1e-12);
        let u2 = uniform(seed, Stream::BigramPath, 2 * i + 1);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    fn tiny_model() -> Hmm {
        let state = |m: f64, v: f64| Mixture {
            weights: vec![1.0],
            means: vec![[m; DIM]],
            variances: vec![[v; DIM]],
        };
        Hmm {
            start: vec![0.6, 0.4],
            transitions: vec![vec![0.7, 0.3], vec![0.2, 0.8]],
            exit: vec![0.0, 0.1],
            states: vec![state(-1.0, 0.5), state(1.5, 1.0)],
        }
    }

    /// Sample a sequence from `hmm` (single-Gaussian states).
    fn sample(hmm: &Hmm, len: usize, seed: u64) -> Vec<Obs> {
        let mut out = Vec::new();
        let mut s = pick(&hmm.start, uniform(seed, Stream::Gaze, 0));
        for t in 0..len {
            let st = &hmm.states[s];
            out.push(std::array::from_fn(|d| {
                (st.means[0][d] + st.variances[0][d].sqrt() * gauss(seed, (t * DIM + d) as u64))
                    as f32
            }));
            s = pick(
                &hmm.transitions[s],
                uniform(seed, Stream::Gaze, t as u64 + 1),
            );
        }
        out
    }

    #[test]
    fn forward_and_viterbi_match_brute_force_on_a_tiny_model() {
        let hmm = tiny_model();
        let seq: Vec<Obs> = [-1.0f32, 0.2, 1.4, 1.0].iter().map(|v| [*v; DIM]).collect();
        let b = |s: usize, t: usize| hmm.states[s].log_density(&seq[t]);
        let mut total = 0.0f64;
        let mut best = (f64::NEG_INFINITY, vec![]);
        for code in 0..16usize {
            let path: Vec<usize> = (0..4).map(|t| (code >> t) & 1).collect();
            let mut lp = hmm.start[path[0]].ln() + b(path[0], 0);
            for t in 1..4 {
                lp += hmm.transitions[path[t - 1]][path[t]].ln() + b(path[t], t);
            }
            total += lp.exp();
            if lp > best.0 {
                best = (lp, path);
            }
        }
        let fb = forward_backward(&hmm, &seq, true);
        assert!(
            (fb.log_likelihood - total.ln()).abs() < 1e-5,
            "{} vs {}",
            fb.log_likelihood,
            total.ln()
        );
        assert_eq!(viterbi(&hmm, &seq), best.1);
        for g in &fb.gamma {
            assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn baum_welch_recovers_a_known_model() {
        let truth = tiny_model();
        let seqs: Vec<Vec<Obs>> = (0..40).map(|k| sample(&truth, 200, 100 + k)).collect();
        let refs: Vec<&[Obs]> = seqs.iter().map(|s| s.as_slice()).collect();
        // Start from a deliberately poor guess.
        let mut hmm = tiny_model();
        hmm.transitions = vec![vec![0.5, 0.5], vec![0.5, 0.5]];
        hmm.states[0].means[0] = [-0.2; DIM];
        hmm.states[1].means[0] = [0.3; DIM];
        hmm.states[0].variances[0] = [2.0; DIM];
        hmm.states[1].variances[0] = [2.0; DIM];
        let floor = [1e-3; DIM];
        let mut history = Vec::new();
        for _ in 0..30 {
            history.push(baum_welch_step(&mut hmm, &refs, &floor));
        }
        // The likelihood never decreases.
        for w in history.windows(2) {
            assert!(w[1] >= w[0] - 1e-6 * w[0].abs(), "{w:?}");
        }
        for s in 0..2 {
            for d in 0..DIM {
                assert!((hmm.states[s].means[0][d] - truth.states[s].means[0][d]).abs() < 0.05);
                let rel = hmm.states[s].variances[0][d] / truth.states[s].variances[0][d];
                assert!((rel - 1.0).abs() < 0.1, "state {s} variance ratio {rel}");
            }
            for j in 0..2 {
                assert!(
                    (hmm.transitions[s][j] - truth.transitions[s][j]).abs() < 0.03,
                    "a[{s}][{j}] = {}",
                    hmm.transitions[s][j]
                );
            }
        }
    }

    #[test]
    fn variance_update_centres_on_new_or_previous_means() {
        // One state, one Gaussian: the M-step is the sample mean and the
        // mean square deviation about the chosen centre.
        let xs = [1.0f32, 2.0, 4.0, 7.0];
        let seq: Vec<Obs> = xs.iter().map(|v| [*v; DIM]).collect();
        let model = || Hmm {
            start: vec![1.0],
            transitions: vec![vec![1.0]],
            exit: vec![0.0],
            states: vec![Mixture {
                weights: vec![1.0],
                means: vec![[0.0; DIM]],
                variances: vec![[1.0; DIM]],
            }],
        };
        let mut a = model();
        baum_welch_step_with(&mut a, &[&seq], &[1e-9; DIM], VarianceCentre::NewMeans);
        assert!((a.states[0].means[0][0] - 3.5).abs() < 1e-9);
        assert!((a.states[0].variances[0][0] - 5.25).abs() < 1e-9);
        let mut b = model();
        baum_welch_step_with(&mut b, &[&seq], &[1e-9; DIM], VarianceCentre::PreviousMeans);
        // Mean square about the old mean 0: (1 + 4 + 16 + 49) / 4.
        assert!((b.states[0].variances[0][0] - 17.5).abs() < 1e-9);
    }

    #[test]
    fn too_little_data_is_a_clear_error() {
        let seq: Vec<Obs> = vec![[0.0; DIM]; 20];
        let params = HmmParams {
            states: 5,
            mixtures: 4,
            ..Default::default()
        };
        let e = train(&[&seq], &params, &[0.01; DIM]).unwrap_err();
        assert!(
            e.to_string().contains("too few for 5 states × 4 mixtures"),
            "{e}"
        );
        // More Gaussians than the scorer holds: refused, not truncated.
        let many: Vec<Obs> = (0..2000).map(|i| [i as f32; DIM]).collect();
        let params = HmmParams {
            states: 1,
            mixtures: MAX_MIXTURES + 1,
            ..Default::default()
        };
        let e = train(&[&many], &params, &[0.01; DIM]).unwrap_err();
        assert_eq!(e, HmmError::Mixtures { mixtures: 9 });
        assert_eq!(e.to_string(), "9 mixtures per state: expected 1..=8");
    }

    #[test]
    fn usable_segments_depend_on_the_topology() {
        let (short, long) = (vec![[0.0; DIM]; 2], vec![[0.0; DIM]; 3]);
        let segs: Vec<&[Obs]> = vec![&short, &[], &long];
        assert_eq!(usable_segments(&segs, 3, Topology::Lr).len(), 1);
        assert_eq!(usable_segments(&segs, 3, Topology::Ergodic).len(), 2);
    }

    #[test]
    fn left_to_right_stays_left_to_right() {
        let truth = tiny_model();
        let seqs: Vec<Vec<Obs>> = (0..10).map(|k| sample(&truth, 60, k)).collect();
        let refs: Vec<&[Obs]> = seqs.iter().map(|s| s.as_slice()).collect();
        let params = HmmParams {
            states: 3,
            mixtures: 2,
            ..Default::default()
        };
        let (hmm, history) = train(&refs, &params, &[0.01; DIM]).unwrap();
        assert_eq!(hmm.start, vec![1.0, 0.0, 0.0]);
        for i in 0..3 {
            for j in 0..3 {
                if !(j == i || j == i + 1) {
                    assert_eq!(hmm.transitions[i][j], 0.0);
                }
            }
        }
        assert!(history.len() >= 2);
    }
}
