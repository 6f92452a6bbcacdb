//! The head-motion model of Busso et al. (2005): a pose codebook (LBG), one
//! HMM per cluster over the prosody of the frames labelled with it, and a
//! bigram over cluster labels; synthesis decodes new prosody through that
//! network (`decode`), takes each frame's cluster mean, smooths it through
//! key poses by squad, and adds seeded uniform noise (`Method::Paper`).
//! Beyond the paper (`Method::Units`, the default of models trained now):
//! the decoded path is realised with windows of real motion from the
//! training takes that follow it (`units`), optionally of one named style,
//! each capture type's motion calibrated against the optical capture (the
//! pitch of video fits, the smoothness of every type: `capture`), settled
//! in pauses, and nods added on accented syllables (on the stressed vowels
//! when a transcript gives them) and phrase ends (`nods`).
//!
//! The model file is JSON (`"format": "headmotion-model"`, `"version": 1`),
//! every field named in the paper's terms; it is checked on load (shapes,
//! probabilities, positive variances, positive-definite covariances).

pub mod bigram;
pub mod capture;
pub mod decode;
pub mod hmm;
pub mod nods;
pub mod units;
pub mod vq;

use crate::motion::{smooth_keyframes, Pose};
use crate::params::{check_range, Param, RangeError};
use crate::prosody::DIM;
use crate::random::{pick, uniform, Stream};
use bigram::Bigram;
use capture::Capture;
use decode::{decode, FrameBias, NetworkParams};
use hmm::{Hmm, HmmParams, Obs, Topology};
use nods::{Accent, NodLayer, NodStats};
use serde::{Deserialize, Serialize};
use units::{Library, Style};
use vq::Cluster;

pub const MODEL_FORMAT: &str = "headmotion-model";

/// The bundled model's file, trained by `scripts/train-bundled.sh`.
pub const BUNDLED_MODEL: &str = include_str!("../../assets/model.json");

/// A model file that is not a valid model: what is wrong, in words.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ModelError(pub String);

/// A model file that cannot be used: unreadable (the `io::Error` kept as the
/// source) or not a valid model.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Invalid {
        path: std::path::PathBuf,
        source: ModelError,
    },
}
pub const MODEL_VERSION: u32 = 1;

/// Model structure (the paper's K, S, M and topology).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelConfig {
    pub clusters: usize,
    pub states: usize,
    pub mixtures: usize,
    pub topology: Topology,
}

impl Default for ModelConfig {
    fn default() -> Self {
        ModelConfig {
            clusters: 16,
            states: 3,
            mixtures: 2,
            topology: Topology::Lr,
        }
    }
}

impl ModelConfig {
    /// Checks the ranges (K 2..=64, S 1..=10, M 1..=[`hmm::MAX_MIXTURES`]); the error names the
    /// parameter, the value and the range.
    pub fn validate(&self) -> Result<(), RangeError> {
        for (param, value, range) in [
            (Param::Clusters, self.clusters, 2..=64),
            (Param::States, self.states, 1..=10),
            (Param::Mixtures, self.mixtures, 1..=hmm::MAX_MIXTURES),
        ] {
            if !range.contains(&value) {
                return Err(RangeError::new(
                    param,
                    value,
                    format!("{}..={}", range.start(), range.end()),
                ));
            }
        }
        Ok(())
    }

    pub fn label(&self) -> String {
        format!(
            "K={} S={} M={} {}",
            self.clusters,
            self.states,
            self.mixtures,
            match self.topology {
                Topology::Lr => "LR",
                Topology::Ergodic => "EG",
            }
        )
    }
}

/// How a decoded cluster path becomes motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's: cluster means, key poses and squad, uniform noise (what
    /// a model file without a method means).
    #[default]
    Paper,
    /// Windows of real motion from the training takes that follow the
    /// decoded path (`units`); needs a model with a motion library.
    Units,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Units => "units",
        }
    }
}

/// Synthesis settings stored with the model as its defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SynthDefaults {
    /// Path to motion (models written before methods existed: the paper's).
    #[serde(default)]
    pub method: Method,
    /// Key poses per second before squad (the paper: 6).
    pub keyframe_rate: f64,
    /// Amplitude of the uniform noise added to each angle, degrees (noise
    /// lies in ±amplitude).
    pub noise_deg: f64,
    pub grammar_weight: f64,
    pub insertion_penalty: f64,
}

/// Overrides of a model's synthesis defaults (`None` keeps the model's).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SynthOverrides {
    pub method: Option<Method>,
    pub keyframe_rate: Option<f64>,
    pub noise_deg: Option<f64>,
    pub grammar_weight: Option<f64>,
    pub insertion_penalty: Option<f64>,
}

impl SynthDefaults {
    /// These defaults with `overrides` applied, checked: key poses 0..=120
    /// per second (0 = no smoothing), noise 0..=10 degrees, grammar weight
    /// at least 0, a finite insertion penalty. The one place synthesis
    /// settings are built from a model and the user's choices.
    pub fn with_overrides(self, overrides: &SynthOverrides) -> Result<SynthDefaults, RangeError> {
        let d = SynthDefaults {
            method: overrides.method.unwrap_or(self.method),
            keyframe_rate: overrides.keyframe_rate.unwrap_or(self.keyframe_rate),
            noise_deg: overrides.noise_deg.unwrap_or(self.noise_deg),
            grammar_weight: overrides.grammar_weight.unwrap_or(self.grammar_weight),
            insertion_penalty: overrides
                .insertion_penalty
                .unwrap_or(self.insertion_penalty),
        };
        d.check()?;
        Ok(d)
    }

    /// Checks the ranges of [`SynthDefaults::with_overrides`].
    pub fn check(&self) -> Result<(), RangeError> {
        check_range(
            Param::KeyframeRate,
            self.keyframe_rate,
            0.0..=120.0,
            " key poses per second (0 = no smoothing)",
        )?;
        check_range(Param::Noise, self.noise_deg, 0.0..=10.0, " degrees")?;
        if !(self.grammar_weight.is_finite() && self.grammar_weight >= 0.0) {
            return Err(RangeError::new(
                Param::GrammarWeight,
                self.grammar_weight,
                "a number >= 0",
            ));
        }
        if !self.insertion_penalty.is_finite() {
            return Err(RangeError::new(
                Param::InsertionPenalty,
                self.insertion_penalty,
                "a finite number",
            ));
        }
        Ok(())
    }
}

impl Default for SynthDefaults {
    /// Motion units; the paper's smoothing values (key poses 6/s, noise
    /// ±0.2°) for when the paper's method is asked for.
    fn default() -> Self {
        SynthDefaults {
            method: Method::Units,
            keyframe_rate: 6.0,
            noise_deg: 0.2,
            grammar_weight: 1.0,
            insertion_penalty: 0.0,
        }
    }
}

/// What the model was trained on.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingInfo {
    pub takes: Vec<String>,
    pub utterances: usize,
    pub frames: usize,
    /// Baum–Welch iterations run, per cluster.
    pub iterations: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub format: String,
    pub version: u32,
    pub config: ModelConfig,
    pub synthesis: SynthDefaults,
    pub codebook: Vec<Cluster>,
    pub hmms: Vec<Hmm>,
    pub bigram: Bigram,
    pub training: TrainingInfo,
    /// Real motion for `Method::Units` (absent in older model files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub library: Option<Library>,
    /// Nods added to motion units (absent in older model files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nods: Option<NodLayer>,
}

/// One training or test unit: normalised prosody and the poses with it.
#[derive(Clone, Debug)]
pub struct Utterance {
    pub obs: Vec<Obs>,
    pub poses: Vec<Pose>,
    /// Index of the take it comes from.
    pub take: usize,
    /// How its motion was measured.
    pub capture: Capture,
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Config(#[from] RangeError),
    #[error("{frames} training frames: too few for {clusters} clusters (needs at least {needed}); use fewer clusters or more data")]
    TooFewFrames {
        frames: usize,
        clusters: usize,
        needed: usize,
    },
    #[error(
        "cluster {cluster} (mean pitch {pitch:.1}°, yaw {yaw:.1}°, roll {roll:.1}°): {source}"
    )]
    Cluster {
        cluster: usize,
        pitch: f64,
        yaw: f64,
        roll: f64,
        source: hmm::HmmError,
    },
}

/// Training settings beyond the structure.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainParams {
    pub config: ModelConfig,
    pub max_iterations: usize,
    pub variance_floor: f64,
    pub synthesis: SynthDefaults,
    /// Motion styles: named subsets of the takes (by index).
    pub styles: Vec<Style>,
}

impl Default for TrainParams {
    fn default() -> Self {
        TrainParams {
            config: ModelConfig::default(),
            max_iterations: 20,
            variance_floor: 0.01,
            synthesis: SynthDefaults::default(),
            styles: Vec::new(),
        }
    }
}

/// Baum–Welch iterations a training may ask for, at most per cluster (20
/// converge on every corpus we have; the cap keeps a typo from running for
/// hours).
pub const MAX_ITERATIONS: usize = 1000;

impl TrainParams {
    /// Checks the structure ([`ModelConfig::validate`]) and the iteration
    /// limit (1..=[`MAX_ITERATIONS`]); the error names the parameter, the
    /// value and the range.
    pub fn validate(&self) -> Result<(), RangeError> {
        self.config.validate()?;
        if !(1..=MAX_ITERATIONS).contains(&self.max_iterations) {
            return Err(RangeError::new(
                Param::Iterations,
                self.max_iterations,
                format!("1..={MAX_ITERATIONS}"),
            ));
        }
        Ok(())
    }
}

/// Frames per cluster needed at the least.
const FRAMES_PER_CLUSTER: usize = 20;

/// Maximal runs of one label: (label, start, end).
pub fn segments(labels: &[usize]) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for t in 1..=labels.len() {
        if t == labels.len() || labels[t] != labels[start] {
            if t > start {
                out.push((labels[start], start, t));
            }
            start = t;
        }
    }
    out
}

/// Each utterance's frames labelled with their nearest codeword and cut
/// into segments: the prosody of every segment, by cluster (the HMMs'
/// training data), and the cluster sequence of each utterance (the
/// bigram's). Poses are scaled per axis by their take's gain
/// ([`take_gains`]; a take without one: 1).
pub fn cluster_segments<'a>(
    units: &'a [Utterance],
    means: &[[f64; 3]],
    gains: &[[f64; 3]],
) -> (Vec<Vec<&'a [Obs]>>, Vec<Vec<usize>>) {
    let mut per_cluster: Vec<Vec<&[Obs]>> = vec![Vec::new(); means.len()];
    let mut sequences = Vec::with_capacity(units.len());
    for u in units {
        let g = gains.get(u.take).copied().unwrap_or([1.0; 3]);
        let labels: Vec<usize> = u
            .poses
            .iter()
            .map(|p| vq::nearest(means, &scaled_point(p, &g)))
            .collect();
        let segs = segments(&labels);
        sequences.push(segs.iter().map(|s| s.0).collect::<Vec<_>>());
        for (c, a, b) in segs {
            per_cluster[c].push(&u.obs[a..b]);
        }
    }
    (per_cluster, sequences)
}

/// A pose as a codebook point (pitch, yaw, roll).
pub fn pose_point(p: &Pose) -> [f64; 3] {
    [p.pitch as f64, p.yaw as f64, p.roll as f64]
}

/// A pose as a codebook point, each angle times its gain.
fn scaled_point(p: &Pose, gain: &[f64; 3]) -> [f64; 3] {
    let x = pose_point(p);
    std::array::from_fn(|a| x[a] * gain[a])
}

/// Per take (by index, up to the highest take of `units`): the standard
/// deviation of pitch, yaw and roll over its utterances' frames, about
/// their mean, degrees, rounded to thousandths (as the model file keeps
/// them); 0 for a take without frames.
pub fn take_spreads(units: &[Utterance]) -> Vec<[f64; 3]> {
    let takes = units.iter().map(|u| u.take + 1).max().unwrap_or(0);
    let mut sum = vec![[0f64; 3]; takes];
    let mut sum2 = vec![[0f64; 3]; takes];
    let mut count = vec![0usize; takes];
    for u in units {
        for p in &u.poses {
            let x = pose_point(p);
            for a in 0..3 {
                sum[u.take][a] += x[a];
                sum2[u.take][a] += x[a] * x[a];
            }
        }
        count[u.take] += u.poses.len();
    }
    (0..takes)
        .map(|t| {
            let n = count[t].max(1) as f64;
            std::array::from_fn(|a| {
                let m = sum[t][a] / n;
                let sd = (sum2[t][a] / n - m * m).max(0.0).sqrt();
                (sd * 1000.0).round() / 1000.0
            })
        })
        .collect()
}

/// Gains at most this far from 1 (either way): a take that hardly moves on
/// an axis is not blown up to the typical speaker's range.
const MAX_TAKE_GAIN: f64 = 10.0;

/// Per take, per axis: the median take's spread over the take's own
/// (1 where the take has none), within 1/[`MAX_TAKE_GAIN`]..=[`MAX_TAKE_GAIN`].
/// Scaling each take's poses by it before clustering puts every speaker's
/// range on the typical speaker's; with one take it is 1 (the paper's
/// clustering).
pub fn take_gains(spreads: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let moving: Vec<&[f64; 3]> = spreads
        .iter()
        .filter(|s| s.iter().all(|v| *v > 0.0))
        .collect();
    if moving.is_empty() {
        return vec![[1.0; 3]; spreads.len()];
    }
    let typical: [f64; 3] =
        std::array::from_fn(|a| units::median(moving.iter().map(|s| s[a]).collect()));
    spreads
        .iter()
        .map(|s| {
            std::array::from_fn(|a| {
                if s[a] > 0.0 {
                    (typical[a] / s[a]).clamp(1.0 / MAX_TAKE_GAIN, MAX_TAKE_GAIN)
                } else {
                    1.0
                }
            })
        })
        .collect()
}

/// The points the codebook is trained on: every frame's pose, each take's
/// scaled onto the median take's range (the codebook spans a typical
/// speaker's motion, not the liveliest takes'), and the gains per take
/// ([`take_gains`] of `spreads`, from [`take_spreads`]).
pub fn clustering_points(
    units: &[Utterance],
    spreads: &[[f64; 3]],
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let gains = take_gains(spreads);
    let points = units
        .iter()
        .flat_map(|u| {
            let g = gains.get(u.take).copied().unwrap_or([1.0; 3]);
            u.poses.iter().map(move |p| scaled_point(p, &g))
        })
        .collect();
    (points, gains)
}

/// Trains a model on `units`, with `takes` recorded as provenance.
pub fn train(
    units: &[Utterance],
    params: &TrainParams,
    takes: Vec<String>,
) -> Result<Model, TrainError> {
    let config = params.config;
    params.validate()?;
    let spreads = take_spreads(units);
    let (points, gains) = clustering_points(units, &spreads);
    let needed = config.clusters * FRAMES_PER_CLUSTER;
    if points.len() < needed {
        return Err(TrainError::TooFewFrames {
            frames: points.len(),
            clusters: config.clusters,
            needed,
        });
    }
    let codebook = vq::lbg(&points, config.clusters);
    let means: Vec<[f64; 3]> = codebook.iter().map(|c| c.mean).collect();
    // Global variance per dimension, for the floors.
    let n = points.len() as f64;
    let mut mean = [0f64; DIM];
    let mut var = [0f64; DIM];
    for u in units {
        for o in &u.obs {
            for d in 0..DIM {
                mean[d] += o[d] as f64 / n;
            }
        }
    }
    for u in units {
        for o in &u.obs {
            for d in 0..DIM {
                var[d] += (o[d] as f64 - mean[d]).powi(2) / n;
            }
        }
    }
    let floor: [f64; DIM] = std::array::from_fn(|d| (var[d] * params.variance_floor).max(1e-6));
    let (per_cluster, sequences) = cluster_segments(units, &means, &gains);
    let bigram = Bigram::train(&sequences, config.clusters);
    let hmm_params = HmmParams {
        states: config.states,
        mixtures: config.mixtures,
        topology: config.topology,
        max_iterations: params.max_iterations,
        tolerance: 1e-4,
        variance_floor: params.variance_floor,
    };
    // Clusters train independently: spread them over the cores.
    let workers = crate::parallel::workers(config.clusters, usize::MAX);
    let mut results: Vec<_> = crate::parallel::fan_out(workers, |w| {
        (w..per_cluster.len())
            .step_by(workers)
            .map(|c| (c, hmm::train(&per_cluster[c], &hmm_params, &floor)))
            .collect::<Vec<_>>()
    })
    .into_iter()
    .flatten()
    .collect();
    results.sort_by_key(|(c, _)| *c);
    let mut hmms = Vec::with_capacity(config.clusters);
    let mut iterations = Vec::with_capacity(config.clusters);
    for (c, r) in results {
        match r {
            Ok((h, history)) => {
                hmms.push(h);
                iterations.push(history.len());
            }
            Err(source) => {
                return Err(TrainError::Cluster {
                    cluster: c,
                    pitch: codebook[c].mean[0],
                    yaw: codebook[c].mean[1],
                    roll: codebook[c].mean[2],
                    source,
                })
            }
        }
    }
    let (mut library, nod_layer) = library_and_nods(units, params.styles.clone());
    library.take_spread = spreads;
    Ok(Model {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        config,
        synthesis: params.synthesis,
        codebook,
        hmms,
        bigram,
        training: TrainingInfo {
            takes,
            utterances: units.len(),
            frames: points.len(),
            iterations,
        },
        library: Some(library),
        nods: Some(nod_layer),
    })
}

/// The library of `units` with its capture calibration, and the nod layer
/// learned from the same motion (everything measured at the feature rate).
fn library_and_nods(units: &[Utterance], styles: Vec<Style>) -> (Library, NodLayer) {
    let rate = crate::prosody::FRAME_RATE;
    let angles: Vec<Vec<[f32; 3]>> = units
        .iter()
        .map(|u| u.poses.iter().map(|p| [p.pitch, p.yaw, p.roll]).collect())
        .collect();
    let calibration = capture::calibrate(
        &units
            .iter()
            .zip(&angles)
            .map(|(u, a)| capture::CaptureMotion {
                capture: u.capture,
                angles: a,
            })
            .collect::<Vec<_>>(),
        rate,
    );
    let pitch = |a: &[[f32; 3]]| a.iter().map(|f| f[0]).collect::<Vec<f32>>();
    let measured: Vec<(Capture, NodStats)> = Capture::ALL
        .iter()
        .filter_map(|&c| {
            let pieces: Vec<Vec<f32>> = units
                .iter()
                .zip(&angles)
                .filter(|(u, _)| u.capture == c)
                .map(|(_, a)| pitch(a))
                .collect();
            (!pieces.is_empty()).then(|| {
                (
                    c,
                    NodStats::measure(pieces.iter().map(|p| p.as_slice()), rate),
                )
            })
        })
        .collect();
    // The library as the units draw it: calibrated.
    let calibrated: Vec<Vec<f32>> = units
        .iter()
        .zip(&angles)
        .map(|(u, a)| {
            let mut a = a.clone();
            if let Some(cal) = calibration.iter().find(|c| c.capture == u.capture) {
                capture::apply(&mut a, rate, cal);
            }
            pitch(&a)
        })
        .collect();
    let stats_of = |keep: &dyn Fn(&Utterance) -> bool| {
        NodStats::measure(
            units
                .iter()
                .zip(&calibrated)
                .filter(|(u, _)| keep(u))
                .map(|(_, p)| p.as_slice()),
            rate,
        )
    };
    let library_stats = stats_of(&|_: &Utterance| true);
    let style_stats: Vec<NodStats> = styles
        .iter()
        .map(|s| stats_of(&|u: &Utterance| s.takes.contains(&u.take)))
        .collect();
    let mut library = Library::build(units, rate, styles);
    library.calibration = calibration;
    (
        library,
        NodLayer::learn(measured, library_stats, &style_stats),
    )
}

/// Largest factor by which [`scale_to_spread`] widens or narrows a target.
const MAX_TARGET_GAIN: f64 = 4.0;

/// Scales each angle of `target` about its mean so that its standard
/// deviation is `want` (degrees), by at most [`MAX_TARGET_GAIN`] either way
/// (a target that hardly moves on an axis stays near still).
pub fn scale_to_spread(target: &mut [glam::Quat], want: &[f64; 3]) {
    if target.is_empty() {
        return;
    }
    let poses: Vec<[f64; 3]> = target
        .iter()
        .map(|q| pose_point(&Pose::from_quat(*q)))
        .collect();
    let n = poses.len() as f64;
    let mean: [f64; 3] = std::array::from_fn(|a| poses.iter().map(|p| p[a]).sum::<f64>() / n);
    let gain: [f64; 3] = std::array::from_fn(|a| {
        let sd = (poses.iter().map(|p| (p[a] - mean[a]).powi(2)).sum::<f64>() / n).sqrt();
        if sd > 1e-6 {
            (want[a] / sd).clamp(1.0 / MAX_TARGET_GAIN, MAX_TARGET_GAIN)
        } else {
            1.0
        }
    });
    for (q, p) in target.iter_mut().zip(&poses) {
        let x: [f64; 3] = std::array::from_fn(|a| mean[a] + (p[a] - mean[a]) * gain[a]);
        *q = Pose::new(x[0] as f32, x[1] as f32, x[2] as f32).to_quat();
    }
}

/// Synthesis settings for one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthParams {
    pub method: Method,
    /// Index of the model's motion style to draw from (`Method::Units`);
    /// `None`: every take.
    pub style: Option<usize>,
    pub keyframe_rate: f64,
    pub noise_deg: f64,
    pub seed: u64,
    pub network: NetworkParams,
    /// Frames per second of the prosody (120).
    pub frame_rate: f64,
}

impl SynthParams {
    /// Settings for one run from checked defaults and a seed, at the
    /// prosody rate of 120 frames/s.
    pub fn new(d: &SynthDefaults, seed: u64) -> Self {
        SynthParams {
            method: d.method,
            style: None,
            keyframe_rate: d.keyframe_rate,
            noise_deg: d.noise_deg,
            seed,
            network: NetworkParams {
                grammar_weight: d.grammar_weight,
                insertion_penalty: d.insertion_penalty,
            },
            frame_rate: crate::prosody::FRAME_RATE,
        }
    }

    /// The model's own defaults with `seed`.
    pub fn from_model(model: &Model, seed: u64) -> Self {
        SynthParams::new(&model.synthesis, seed)
    }
}

impl Model {
    /// Cluster path for consecutive utterances (each normalised on its own).
    pub fn decode_units(
        &self,
        units: &[&[Obs]],
        network: &NetworkParams,
        bias: Option<FrameBias>,
    ) -> Vec<usize> {
        let mut path = Vec::new();
        let mut offset = 0;
        for u in units {
            let shifted = |t: usize, c: usize| bias.map_or(0.0, |f| f(t + offset, c));
            let d = decode(&self.hmms, &self.bigram, network, u, Some(&shifted));
            path.extend(d.clusters);
            offset += u.len();
        }
        path
    }

    /// Poses from a cluster path, with the normalised speech energy per
    /// frame (empty: none) and the candidate nods: library windows
    /// (`Method::Units`, where the model has a library), settled in pauses,
    /// with the nod layer on top; or means, key poses and squad (the
    /// paper's), then its noise.
    pub fn poses_from_path(
        &self,
        path: &[usize],
        energy: &[f32],
        accents: &[Accent],
        params: &SynthParams,
    ) -> Vec<Pose> {
        let quats: Vec<glam::Quat> = path
            .iter()
            .map(|&c| {
                let m = self.codebook[c].mean;
                Pose::new(m[0] as f32, m[1] as f32, m[2] as f32).to_quat()
            })
            .collect();
        let smooth = match (&self.library, params.method) {
            (Some(lib), Method::Units) => {
                let mut target =
                    smooth_keyframes(&quats, params.frame_rate, units::TARGET_KEY_RATE);
                // The decoded path says where the head goes, not how far
                // (the prosody says little about a speaker's range): its
                // spread is set to that of a speaker of the style.
                if let Some(want) = lib.target_spread(params.style) {
                    scale_to_spread(&mut target, &want);
                }
                let mut q = units::realise(
                    lib,
                    &target,
                    energy,
                    params.frame_rate,
                    params.style,
                    params.seed,
                );
                units::settle(&mut q, energy, params.frame_rate);
                if let Some(layer) = &self.nods {
                    let pitch = nods::nod_track(
                        accents,
                        q.len(),
                        params.frame_rate,
                        &layer.for_style(params.style),
                        params.seed,
                    );
                    for (q, p) in q.iter_mut().zip(pitch) {
                        // Pitch about the head's own x axis, after yaw:
                        // R = Ry · Rx · Rz, so the nod goes between the
                        // yaw and the rest.
                        let pose = Pose::from_quat(*q);
                        *q = Pose::new(pose.pitch + p, pose.yaw, pose.roll).to_quat();
                    }
                }
                q
            }
            _ if params.keyframe_rate > 0.0 => {
                smooth_keyframes(&quats, params.frame_rate, params.keyframe_rate)
            }
            _ => quats,
        };
        smooth
            .iter()
            .enumerate()
            .map(|(j, q)| {
                let p = Pose::from_quat(*q);
                let a = match params.method {
                    Method::Paper => params.noise_deg,
                    Method::Units => 0.0,
                };
                let noise =
                    |s: Stream| ((2.0 * uniform(params.seed, s, j as u64) - 1.0) * a) as f32;
                Pose::new(
                    p.pitch + noise(Stream::PoseNoisePitch),
                    p.yaw + noise(Stream::PoseNoiseYaw),
                    p.roll + noise(Stream::PoseNoiseRoll),
                )
            })
            .collect()
    }

    /// Synthesises poses for consecutive utterances (nods timed from the
    /// prosody alone).
    pub fn synthesize(&self, units: &[&[Obs]], params: &SynthParams) -> Vec<Pose> {
        self.synthesize_with_vowels(units, &[], params)
    }

    /// Synthesises poses for consecutive utterances, nods placed on the
    /// given vowels (seconds from the first utterance's start; empty:
    /// prosody alone).
    pub fn synthesize_with_vowels(
        &self,
        units: &[&[Obs]],
        vowels: &[nods::Vowel],
        params: &SynthParams,
    ) -> Vec<Pose> {
        let path = self.decode_units(units, &params.network, None);
        let energy: Vec<f32> = units.iter().flat_map(|u| u.iter().map(|o| o[1])).collect();
        let accents = nods::accents(units, params.frame_rate, vowels);
        self.poses_from_path(&path, &energy, &accents, params)
    }

    /// A cluster path of `frames` drawn from the bigram and the models' own
    /// durations, without audio (the "bigram alone" baseline).
    pub fn sample_path(&self, frames: usize, seed: u64) -> Vec<usize> {
        let mut counter = 0u64;
        let mut next_u = || {
            counter += 1;
            uniform(seed, Stream::BigramPath, counter)
        };
        let mut path = Vec::with_capacity(frames);
        let mut cluster = pick(&self.bigram.start, next_u());
        while path.len() < frames {
            let h = &self.hmms[cluster];
            let mut state = pick(&h.start, next_u());
            loop {
                path.push(cluster);
                if path.len() >= frames || next_u() < h.exit[state] {
                    break;
                }
                state = pick(&h.transitions[state], next_u());
            }
            cluster = pick(&self.bigram.transitions[cluster], next_u());
        }
        path
    }

    /// Serialises to the JSON model file.
    /// The model file's text; an error (never an empty file) when a value
    /// cannot be written as JSON.
    pub fn to_json(&self) -> Result<String, ModelError> {
        serde_json::to_string_pretty(self)
            .map_err(|e| ModelError(format!("cannot write the model as JSON: {e}")))
    }

    /// The bundled model, trained by `scripts/train-bundled.sh`.
    pub fn bundled() -> Result<Model, ModelError> {
        Model::from_json(BUNDLED_MODEL)
    }

    /// Reads and checks the model file at `path`.
    pub fn read(path: &std::path::Path) -> Result<Model, ModelFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelFileError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Model::from_json(&text).map_err(|source| ModelFileError::Invalid {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads and checks a model file's text.
    pub fn from_json(text: &str) -> Result<Model, ModelError> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| ModelError(format!("not a JSON model file: {e}")))?;
        if value.get("format").and_then(|v| v.as_str()) != Some(MODEL_FORMAT) {
            return Err(ModelError(format!(
                "not a headmotion model (no \"format\": \"{MODEL_FORMAT}\")"
            )));
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == MODEL_VERSION as u64 => {}
            Some(v) => {
                return Err(ModelError(format!(
                    "model version {v} is not supported (this headmotion reads version {MODEL_VERSION})"
                )))
            }
            None => return Err(ModelError("model has no \"version\"".into())),
        }
        let model: Model = serde_json::from_value(value)
            .map_err(|e| ModelError(format!("malformed model: {e}")))?;
        model.validate()?;
        Ok(model)
    }

    /// Checks shapes and numbers.
    pub fn validate(&self) -> Result<(), ModelError> {
        let c = &self.config;
        c.validate().map_err(|e| ModelError(e.to_string()))?;
        let (k, s, m) = (c.clusters, c.states, c.mixtures);
        if self.codebook.len() != k || self.hmms.len() != k {
            return Err(ModelError(format!(
                "{} codebook entries and {} HMMs for {k} clusters",
                self.codebook.len(),
                self.hmms.len()
            )));
        }
        if let Some(lib) = &self.library {
            lib.validate()
                .map_err(|e| ModelError(format!("motion library: {e}")))?;
        }
        if let Some(n) = &self.nods {
            for p in std::iter::once(&n.params).chain(&n.styles) {
                let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && (lo..=hi).contains(&v);
                if !(ok(p.rate_per_minute, 0.0, 600.0)
                    && ok(p.amplitude_deg, 0.0, 30.0)
                    && ok(p.duration_s, 0.05, 2.0))
                {
                    return Err(ModelError(format!(
                        "nods: {} per minute, {}°, {} s: expected 0..=600 per minute, 0..=30°, 0.05..=2 s",
                        p.rate_per_minute, p.amplitude_deg, p.duration_s
                    )));
                }
            }
        }
        let stochastic = |v: &[f64], what: &str| -> Result<(), ModelError> {
            if v.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err(ModelError(format!(
                    "{what}: probabilities must be finite and >= 0"
                )));
            }
            let sum: f64 = v.iter().sum();
            if (sum - 1.0).abs() > 1e-6 {
                return Err(ModelError(format!(
                    "{what}: probabilities sum to {sum}, not 1"
                )));
            }
            Ok(())
        };
        for (i, cl) in self.codebook.iter().enumerate() {
            if cl.mean.iter().any(|v| !v.is_finite()) {
                return Err(ModelError(format!("codebook[{i}]: mean is not finite")));
            }
            if !positive_definite(&cl.covariance) {
                return Err(ModelError(format!(
                    "codebook[{i}]: covariance is not positive definite"
                )));
            }
        }
        for (i, h) in self.hmms.iter().enumerate() {
            if h.start.len() != s
                || h.transitions.len() != s
                || h.exit.len() != s
                || h.states.len() != s
            {
                return Err(ModelError(format!("hmms[{i}]: expected {s} states")));
            }
            stochastic(&h.start, &format!("hmms[{i}].start"))?;
            for (r, row) in h.transitions.iter().enumerate() {
                if row.len() != s {
                    return Err(ModelError(format!(
                        "hmms[{i}].transitions[{r}]: expected {s} values"
                    )));
                }
                stochastic(row, &format!("hmms[{i}].transitions[{r}]"))?;
            }
            if h.exit.iter().any(|v| !(0.0..=1.0).contains(v)) {
                return Err(ModelError(format!(
                    "hmms[{i}].exit: probabilities must lie in 0..1"
                )));
            }
            for (j, st) in h.states.iter().enumerate() {
                let what = format!("hmms[{i}].states[{j}]");
                if st.weights.len() != m || st.means.len() != m || st.variances.len() != m {
                    return Err(ModelError(format!("{what}: expected {m} mixtures")));
                }
                stochastic(&st.weights, &format!("{what}.weights"))?;
                if st.weights.iter().any(|w| *w <= 0.0) {
                    return Err(ModelError(format!("{what}.weights: must be > 0")));
                }
                if st.means.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(ModelError(format!("{what}.means: not finite")));
                }
                if st
                    .variances
                    .iter()
                    .flatten()
                    .any(|v| !v.is_finite() || *v <= 0.0)
                {
                    return Err(ModelError(format!(
                        "{what}.variances: must be finite and > 0"
                    )));
                }
            }
        }
        stochastic(&self.bigram.start, "bigram.start")?;
        if self.bigram.start.len() != k || self.bigram.transitions.len() != k {
            return Err(ModelError(format!("bigram: expected {k} clusters")));
        }
        for (r, row) in self.bigram.transitions.iter().enumerate() {
            if row.len() != k {
                return Err(ModelError(format!(
                    "bigram.transitions[{r}]: expected {k} values"
                )));
            }
            stochastic(row, &format!("bigram.transitions[{r}]"))?;
        }
        self.synthesis
            .check()
            .map_err(|e| ModelError(format!("synthesis: {e}")))
    }
}

/// Cholesky test of a symmetric 3×3 matrix.
pub fn positive_definite(a: &[[f64; 3]; 3]) -> bool {
    for i in 0..3 {
        for j in 0..3 {
            if !a[i][j].is_finite() || (a[i][j] - a[j][i]).abs() > 1e-6 * (1.0 + a[i][j].abs()) {
                return false;
            }
        }
    }
    let mut l = [[0f64; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            let mut sum = a[i][j];
            for k in 0..j {
                sum -= l[i][k] * l[j][k];
            }
            if i == j {
                if sum <= 0.0 {
                    return false;
                }
                l[i][i] = sum.sqrt();
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_iteration_limit_is_checked_with_the_training_parameters() {
        for bad in [0, MAX_ITERATIONS + 1] {
            let params = TrainParams {
                max_iterations: bad,
                ..Default::default()
            };
            let e = params.validate().unwrap_err();
            assert_eq!(e.param, Param::Iterations);
            assert_eq!(
                e.to_string(),
                format!("max_iterations {bad}: expected 1..=1000")
            );
            let e = train(&[], &params, Vec::new()).unwrap_err();
            assert!(matches!(e, TrainError::Config(_)), "{e}");
        }
        for good in [1, 20, MAX_ITERATIONS] {
            let params = TrainParams {
                max_iterations: good,
                ..Default::default()
            };
            assert_eq!(params.validate(), Ok(()));
        }
    }

    #[test]
    fn an_unreadable_model_file_keeps_its_io_error() {
        use std::error::Error;
        let path = std::path::Path::new("/nonexistent/headmotion-test/model.json");
        let e = Model::read(path).unwrap_err();
        let io = e
            .source()
            .and_then(|s| s.downcast_ref::<std::io::Error>())
            .expect("an io::Error source");
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
        assert!(
            e.to_string()
                .starts_with("/nonexistent/headmotion-test/model.json: cannot read: "),
            "{e}"
        );
        // A file that is there but is no model: the model's own error.
        let dir = std::env::temp_dir().join(format!("headmotion-model-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("empty.json");
        std::fs::write(&file, "{}").unwrap();
        let e = Model::read(&file).unwrap_err();
        assert!(matches!(e, ModelFileError::Invalid { .. }), "{e}");
        assert!(e.source().unwrap().downcast_ref::<ModelError>().is_some());
        assert_eq!(
            e.to_string(),
            format!(
                "{}: not a headmotion model (no \"format\": \"{MODEL_FORMAT}\")",
                file.display()
            )
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Synthetic data: prosody that depends on the pose.
    fn synthetic_units() -> Vec<Utterance> {
        (0..12)
            .map(|u| {
                let len = 600;
                let poses: Vec<Pose> = (0..len)
                    .map(|t| {
                        let x = (t as f32 + 37.0 * u as f32) * 0.01;
                        Pose::new(8.0 * x.sin(), 12.0 * (0.7 * x).cos(), 3.0 * (1.3 * x).sin())
                    })
                    .collect();
                let obs = poses
                    .iter()
                    .enumerate()
                    .map(|(t, p)| {
                        std::array::from_fn(|d| match d {
                            0 => p.pitch / 8.0,
                            1 => p.yaw / 12.0,
                            _ => ((t * d) as f32 * 0.37).sin() * 0.3,
                        })
                    })
                    .collect();
                Utterance {
                    obs,
                    poses,
                    take: u % 3,
                    capture: if u % 3 == 0 {
                        Capture::Optical
                    } else {
                        Capture::Video
                    },
                }
            })
            .collect()
    }

    /// Utterances of three takes that turn with the given yaw amplitudes.
    fn turning_takes(amplitudes: [f32; 3]) -> Vec<Utterance> {
        (0..9)
            .map(|u| {
                let take = u % 3;
                let poses: Vec<Pose> = (0..600)
                    .map(|t| {
                        let x = (t as f32 + 37.0 * u as f32) * 0.01;
                        Pose::new(
                            2.0 * x.sin(),
                            amplitudes[take] * (0.7 * x).cos(),
                            1.5 * (1.3 * x).sin(),
                        )
                    })
                    .collect();
                let obs = poses
                    .iter()
                    .map(|p| {
                        std::array::from_fn(|d| if d == 1 { p.yaw / 4.0 } else { p.pitch / 2.0 })
                    })
                    .collect();
                Utterance {
                    obs,
                    poses,
                    take,
                    capture: Capture::Video,
                }
            })
            .collect()
    }

    #[test]
    fn poses_are_clustered_on_each_takes_own_range() {
        let params = TrainParams {
            config: ModelConfig {
                clusters: 4,
                states: 2,
                mixtures: 1,
                topology: Topology::Lr,
            },
            styles: vec![Style {
                name: "lively".into(),
                takes: vec![2],
            }],
            ..Default::default()
        };
        let raw_yaw = |units: &[Utterance]| {
            let points: Vec<[f64; 3]> = units
                .iter()
                .flat_map(|u| u.poses.iter().map(pose_point))
                .collect();
            vq::lbg(&points, 4)
                .iter()
                .map(|c| c.mean[1].abs())
                .fold(0.0, f64::max)
        };
        // One take turning 10° and two turning 2°: as recorded, the
        // codebook reaches far out along yaw; on each take's own range it
        // spans the typical (2°) take's.
        let units = turning_takes([2.0, 2.0, 10.0]);
        let model = train(&units, &params, vec![]).unwrap();
        let yaw = model
            .codebook
            .iter()
            .map(|c| c.mean[1].abs())
            .fold(0.0, f64::max);
        assert!(
            raw_yaw(&units) > 5.0,
            "raw codebook yaw {}",
            raw_yaw(&units)
        );
        assert!(yaw < 2.5, "codebook yaw reaches {yaw}°");
        // The codebook is in the median take's degrees; the target is
        // given the mean take's spread, or the style's own.
        let lib = model.library.as_ref().unwrap();
        let spreads = take_spreads(&units);
        assert_eq!(lib.take_spread, spreads);
        let median = lib.median_spread().unwrap();
        let all = lib.target_spread(None).unwrap();
        let lively = lib.target_spread(Some(0)).unwrap();
        for a in 0..3 {
            let mut v: Vec<f64> = spreads.iter().map(|s| s[a]).collect();
            v.sort_by(f64::total_cmp);
            assert_eq!(median[a], v[1]);
            assert!((all[a] - v.iter().sum::<f64>() / 3.0).abs() < 1e-12);
            assert_eq!(lively[a], spreads[2][a]);
        }
        assert!(lively[1] > 4.0 * median[1], "{lively:?} {median:?}");
        // Takes alike: every gain is 1 and the codebook is the paper's
        // (poses as recorded).
        let alike = turning_takes([4.0, 4.0, 4.0]);
        let one: Vec<Utterance> = alike
            .iter()
            .cloned()
            .map(|u| Utterance { take: 0, ..u })
            .collect();
        let model = train(&one, &params, vec![]).unwrap();
        let points: Vec<[f64; 3]> = one
            .iter()
            .flat_map(|u| u.poses.iter().map(pose_point))
            .collect();
        assert_eq!(model.codebook, vq::lbg(&points, 4));
        assert_eq!(take_gains(&take_spreads(&one)), vec![[1.0; 3]]);
    }

    #[test]
    fn targets_are_scaled_to_the_spread_asked_for() {
        let spread = |q: &[glam::Quat]| -> [f64; 3] {
            let p: Vec<[f64; 3]> = q.iter().map(|q| pose_point(&Pose::from_quat(*q))).collect();
            let n = p.len() as f64;
            std::array::from_fn(|a| {
                let m = p.iter().map(|x| x[a]).sum::<f64>() / n;
                (p.iter().map(|x| (x[a] - m).powi(2)).sum::<f64>() / n).sqrt()
            })
        };
        // Yaw swinging 6° about 2°, pitch a little, roll still.
        let mut target: Vec<glam::Quat> = (0..1000)
            .map(|t| {
                let x = t as f32 * 0.01;
                Pose::new(0.5 * (1.7 * x).sin(), 2.0 + 6.0 * x.sin(), 0.0).to_quat()
            })
            .collect();
        let mean_yaw =
            |q: &[glam::Quat]| q.iter().map(|q| Pose::from_quat(*q).yaw).sum::<f32>() / 1000.0;
        let (before, centre) = (spread(&target), mean_yaw(&target));
        scale_to_spread(&mut target, &[1.0, 3.0, 2.0]);
        let after = spread(&target);
        assert!(
            (after[1] - 3.0).abs() < 0.05,
            "yaw {after:?} from {before:?}"
        );
        assert!(
            (after[0] - 1.0).abs() < 0.05,
            "pitch {after:?} from {before:?}"
        );
        assert!(after[2] < 1e-3, "a still axis stays still: {after:?}");
        assert!(
            (mean_yaw(&target) - centre).abs() < 0.05,
            "scaled about its mean"
        );
        // At most 4× wider: 0.07° of yaw asked to be 3° becomes 0.28°.
        let mut little: Vec<glam::Quat> = (0..1000)
            .map(|t| Pose::new(0.0, 0.1 * (t as f32 * 0.01).sin(), 0.0).to_quat())
            .collect();
        let small = spread(&little)[1];
        scale_to_spread(&mut little, &[1.0, 3.0, 1.0]);
        assert!(small < 0.1 && (spread(&little)[1] - 4.0 * small).abs() < 1e-3);
    }

    #[test]
    fn model_round_trips_through_json_and_bad_files_are_refused() {
        let units = synthetic_units();
        let params = TrainParams {
            config: ModelConfig {
                clusters: 4,
                states: 3,
                mixtures: 1,
                topology: Topology::Lr,
            },
            ..Default::default()
        };
        let model = train(&units, &params, vec!["synthetic".into()]).unwrap();
        let text = model.to_json().unwrap();
        let back = Model::from_json(&text).unwrap();
        assert_eq!(back.config, model.config);
        assert_eq!(back.codebook.len(), 4);
        assert_eq!(back.synthesis.method, Method::Units);
        let lib = back.library.as_ref().expect("a motion library");
        assert_eq!(lib.units.len(), units.len());
        assert_eq!(
            lib.units[0].frames.len(),
            150,
            "600 frames at 120/s kept at 30/s"
        );
        // A model file from before methods and libraries: the paper's method.
        let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
        old["synthesis"].as_object_mut().unwrap().remove("method");
        old.as_object_mut().unwrap().remove("library");
        let old = Model::from_json(&old.to_string()).unwrap();
        assert_eq!(old.synthesis.method, Method::Paper);
        assert!(old.library.is_none());
        let v2 = text.replacen("\"version\": 1", "\"version\": 2", 1);
        assert!(Model::from_json(&v2)
            .unwrap_err()
            .0
            .contains("version 2 is not supported"));
        let mut bad = model.clone();
        bad.codebook[0].covariance = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(Model::from_json(&bad.to_json().unwrap())
            .unwrap_err()
            .0
            .contains("not positive definite"));
        let mut bad = model.clone();
        bad.hmms[1].states[0].variances[0][2] = -1.0;
        assert!(Model::from_json(&bad.to_json().unwrap())
            .unwrap_err()
            .0
            .contains("variances"));
        assert!(Model::from_json("{}")
            .unwrap_err()
            .0
            .contains("not a headmotion model"));
        // The nod layer and the capture calibration travel with the model
        // and are checked.
        assert_eq!(back.nods, model.nods);
        assert_eq!(lib.calibration.len(), 2, "optical and video takes");
        let mut bad = model.clone();
        bad.nods.as_mut().unwrap().params.amplitude_deg = 100.0;
        assert!(Model::from_json(&bad.to_json().unwrap())
            .unwrap_err()
            .0
            .contains("nods: "));
        let mut bad = model.clone();
        bad.library.as_mut().unwrap().calibration[1].gains[0] = 0.0;
        assert!(Model::from_json(&bad.to_json().unwrap())
            .unwrap_err()
            .0
            .contains("calibration of video capture"));
    }

    #[test]
    fn synthesis_follows_the_prosody_it_was_trained_with() {
        let units = synthetic_units();
        let model = train(&units, &TrainParams::default(), vec![]).unwrap();
        let params = SynthParams {
            method: Method::Paper,
            noise_deg: 0.0,
            ..SynthParams::from_model(&model, 1)
        };
        let test = &units[3];
        let poses = model.synthesize(&[&test.obs], &params);
        assert_eq!(poses.len(), test.poses.len());
        // Pitch and yaw are in the observations, so synthesis tracks them.
        let err: f32 = poses
            .iter()
            .zip(&test.poses)
            .map(|(a, b)| ((a.pitch - b.pitch).powi(2) + (a.yaw - b.yaw).powi(2)).sqrt())
            .sum::<f32>()
            / poses.len() as f32;
        assert!(err < 4.0, "mean error {err}°");
        // Same seed, same output; other seed, other noise.
        let noisy = SynthParams {
            noise_deg: 0.5,
            ..params
        };
        let a = model.synthesize(&[&test.obs], &noisy);
        assert_eq!(a, model.synthesize(&[&test.obs], &noisy));
        assert_ne!(
            a,
            model.synthesize(&[&test.obs], &SynthParams { seed: 2, ..noisy })
        );
        // Motion units: real motion from the library, not the paper's
        // smoothed means; seeded the same way.
        let units_params = SynthParams {
            method: Method::Units,
            ..params
        };
        let u = model.synthesize(&[&test.obs], &units_params);
        assert_eq!(u.len(), test.poses.len());
        assert!(u != poses, "motion units give the paper's poses");
        assert!(u == model.synthesize(&[&test.obs], &units_params));
        // The nod layer adds pitch only, and only down (face toward the
        // chest) at its nods.
        let mut without = model.clone();
        without.nods = None;
        let plain = without.synthesize(&[&test.obs], &units_params);
        let added: Vec<f32> = u
            .iter()
            .zip(&plain)
            .map(|(a, b)| a.pitch - b.pitch)
            .collect();
        assert!(added.iter().any(|d| *d > 0.5), "no nod added");
        assert!(added.iter().all(|d| *d > -1e-3), "a nod went up");
        assert!(u
            .iter()
            .zip(&plain)
            .all(|(a, b)| (a.yaw - b.yaw).abs() < 1e-3 && (a.roll - b.roll).abs() < 1e-3));
        let path = model.sample_path(500, 3);
        assert_eq!(path.len(), 500);
        assert_eq!(path, model.sample_path(500, 3));
    }
}
