//! Evaluation of head-motion models against real motion. Takes corpora
//! (`corpus::Take`) and synthesis settings; gives scores as data: the
//! paper's 80/20 protocol over its eight configurations (D̄ and CCA),
//! leave-one-take-out and leave-one-source-out cross-validation, baselines
//! beside every score (mean pose, mismatched audio, bigram alone),
//! speech–motion coupling, and the mouth's correlation with the real jaw.
//! `report` turns the results into Markdown and `plot` draws the tracks;
//! the command writes the files.

pub mod metrics;
pub mod plot;
pub mod protocol;
pub mod report;

use crate::corpus::{utterance_units, Take};
use crate::model::{train, ModelConfig, SynthDefaults, SynthParams, TrainError, TrainParams};
use crate::stats::{cca, mean_std, moving_average, pearson};
use metrics::pose_rows;
use protocol::{
    leave_one_source_out, leave_one_take_out, mean_pose, paper_configs, score_split, SplitScores,
    TakeScores,
};

/// What to evaluate.
#[derive(Clone, Debug)]
pub struct EvalSettings {
    /// Synthesis settings (checked).
    pub synthesis: SynthDefaults,
    /// Seed for noise and baselines.
    pub seed: u64,
    /// Only the default configuration in the 80/20 protocol, not the eight.
    pub quick: bool,
    /// The configuration of the cross-validations.
    pub cross_validation: ModelConfig,
}

/// One configuration's row of the 80/20 protocol.
#[derive(Debug)]
pub struct ConfigRow {
    pub config: ModelConfig,
    /// The scores, or why the configuration could not be trained.
    pub scores: Result<SplitScores, TrainError>,
    pub train_seconds: f64,
}

/// Everything the evaluation measured.
#[derive(Debug)]
pub struct Evaluation {
    pub takes: usize,
    pub utterances: usize,
    pub seconds: f64,
    /// Prosody–pose CCA of the data itself, mean ± std over utterances.
    pub data_cca: (f64, f64),
    pub train_utterances: usize,
    pub test_utterances: usize,
    pub paper: Vec<ConfigRow>,
    pub leave_one_take_out: Vec<TakeScores>,
    pub leave_one_source_out: Vec<(String, Vec<TakeScores>)>,
    /// (take, r, r after 100 ms smoothing) for takes with a real jaw.
    pub mouth: Vec<(String, f64, f64)>,
}

/// Runs every protocol on `takes`; `progress` hears a line as each
/// configuration finishes.
pub fn evaluate(
    takes: &[Take],
    settings: &EvalSettings,
    progress: &mut dyn FnMut(&str),
) -> Result<Evaluation, TrainError> {
    let units = utterance_units(takes);
    let params = SynthParams::new(&settings.synthesis, settings.seed);
    let data_cca: Vec<f64> = units
        .iter()
        .map(|u| {
            let x: Vec<Vec<f64>> = u
                .obs
                .iter()
                .map(|o| o.iter().map(|v| *v as f64).collect())
                .collect();
            cca(&x, &pose_rows(&u.poses))
        })
        .collect();

    // The paper's protocol: every fifth utterance tested.
    let test: Vec<_> = units.iter().skip(4).step_by(5).collect();
    let train_units: Vec<_> = units
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 5 != 4)
        .map(|(_, u)| u.clone())
        .collect();
    let train_refs: Vec<_> = train_units.iter().collect();
    let train_mean = mean_pose(&train_refs);
    let configs = if settings.quick {
        vec![ModelConfig::default()]
    } else {
        paper_configs()
    };
    let mut paper = Vec::new();
    for config in configs {
        let t0 = std::time::Instant::now();
        let tp = TrainParams {
            config,
            synthesis: settings.synthesis,
            ..Default::default()
        };
        let scores = train(&train_units, &tp, vec![])
            .map(|model| score_split(&model, &test, train_mean, &params));
        paper.push(ConfigRow {
            config,
            scores,
            train_seconds: t0.elapsed().as_secs_f64(),
        });
        progress(&format!("{} done", config.label()));
    }

    let tp = TrainParams {
        config: settings.cross_validation,
        synthesis: settings.synthesis,
        ..Default::default()
    };
    let loto = leave_one_take_out(takes, &tp, &params)?;
    let loso = leave_one_source_out(takes, &tp, &params)?;
    Ok(Evaluation {
        takes: takes.len(),
        utterances: units.len(),
        seconds: units.iter().map(|u| u.poses.len()).sum::<usize>() as f64
            / crate::prosody::FRAME_RATE,
        data_cca: mean_std(&data_cca),
        train_utterances: train_units.len(),
        test_utterances: test.len(),
        paper,
        leave_one_take_out: loto,
        leave_one_source_out: loso,
        mouth: mouth_correlations(takes),
    })
}

/// (take, r, r after 100 ms smoothing) for every take with jaw data: the
/// jaw drop predicted from the audio alone against the captured opening.
pub fn mouth_correlations(takes: &[Take]) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    for t in takes {
        let Some(jaw) = &t.jaw else { continue };
        let face =
            crate::face::animate::animate(&t.prosody, &crate::face::animate::FaceParams::default());
        let predicted: Vec<f64> = face.jaw_open().iter().map(|v| *v as f64).collect();
        let real: Vec<f64> = jaw.iter().map(|v| *v as f64).collect();
        let w = (0.1 * t.prosody.frame_rate) as usize;
        out.push((
            format!("{}/{}", t.source, t.name),
            pearson(&predicted, &real),
            pearson(&moving_average(&predicted, w), &moving_average(&real, w)),
        ));
    }
    out
}
