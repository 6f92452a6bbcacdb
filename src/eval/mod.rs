//! Evaluation of head-motion models against real motion. Takes corpora
//! (`corpus::Take`) and synthesis settings; gives scores as data: the
//! paper's 80/20 protocol over its eight configurations (D̄ and CCA),
//! leave-one-take-out and leave-one-source-out cross-validation, baselines
//! beside every score (mean pose, mismatched audio, bigram alone),
//! speech–motion coupling, and the mouth's correlation with the real jaw.
//! `report` turns the results into Markdown and `plot` draws the tracks;
//! the command writes the files.

pub mod gestures;
pub mod lipsync;
pub mod metrics;
pub mod mouth;
pub mod naturalness;
pub mod plot;
pub mod protocol;
pub mod report;
pub mod stress;

use crate::corpus::{utterance_units, Take};
use crate::model::units::Style;
use crate::model::{
    train, Method, ModelConfig, SynthDefaults, SynthParams, TrainError, TrainParams,
};
use crate::stats::{cca, mean_std};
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
    /// Motion styles (takes by index into the evaluated takes).
    pub styles: Vec<Style>,
    /// Transcripts of the takes, parallel to them (`None` for a take
    /// without one; empty: no transcripts), for the nods-on-stress score.
    pub transcripts: Vec<Option<crate::phones::Transcript>>,
}

/// One way of synthesizing, as the cross-validation compares them.
#[derive(Clone, Debug)]
pub struct MethodSettings {
    pub synthesis: SynthDefaults,
    /// Index into [`EvalSettings::styles`].
    pub style: Option<usize>,
}

impl MethodSettings {
    /// In words: `units`, `units, style calm`, `paper (key poses 6/s, noise ±0.2°)`.
    pub fn label(&self, styles: &[Style]) -> String {
        let d = &self.synthesis;
        match (d.method, self.style) {
            (Method::Paper, _) => format!(
                "paper (key poses {}/s, noise ±{}°)",
                d.keyframe_rate, d.noise_deg
            ),
            (Method::Units, None) => "units".into(),
            (Method::Units, Some(s)) => format!("units, style {}", styles[s].name),
        }
    }
}

/// Leave-one-take-out results of one method.
#[derive(Debug)]
pub struct MethodRow {
    pub label: String,
    pub takes: Vec<TakeScores>,
    pub naturalness: Naturalness,
    /// Nods, pauses, smoothness and spread: all takes, then per capture.
    pub gestures: Vec<gestures::GestureSummary>,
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
    /// Leave one take out, per method: first the chosen settings, then
    /// the paper's method as published and with the smoothing tuned here,
    /// motion units, and motion units of each style.
    pub methods: Vec<MethodRow>,
    /// The classifier on real motion against real motion (the same for
    /// every method).
    pub real_baselines: RealBaselines,
    pub leave_one_source_out: Vec<(String, Vec<TakeScores>)>,
    /// (take, r, r after 100 ms smoothing) for takes with a real jaw.
    pub mouth: Vec<mouth::MouthRow>,
    /// The takes' transcripts aligned, for those that have one (empty
    /// without transcripts).
    pub stress: Vec<stress::TakeStress>,
}

/// How well 2 s windows of motion pass for real (leave one take out).
#[derive(Clone, Copy, Debug, Default)]
pub struct Naturalness {
    /// Balanced accuracy of telling real from synthesized windows (0.5:
    /// indistinguishable).
    pub synthesized: f64,
    /// The same for the model driven by another take's audio.
    pub mismatched: f64,
    /// Median over takes of synthesized / real standard deviation, per
    /// axis (pitch, yaw, roll).
    pub spread_ratio: [f64; 3],
    /// Median over takes of (synthesized pitch / roll spread) / (real pitch
    /// / roll spread): 1 when nodding and tilting are balanced as in life.
    pub pitch_roll_balance: f64,
    /// Median over takes of synthesized / real mean angular speed.
    pub speed_ratio: f64,
}

/// The same classifier on real motion against real motion: how far from 50 %
/// it gets on what is real, whatever the method.
#[derive(Clone, Copy, Debug, Default)]
pub struct RealBaselines {
    /// The real motion played backwards (a floor: reversal keeps every
    /// window statistic but the energy coupling).
    pub reversed: f64,
    /// Another take's real motion (the next take's, repeated or cut to
    /// length): how much real speakers differ.
    pub other_real: f64,
}

/// Balanced accuracy of telling each take's real motion from `candidates`
/// (one per take), leaving one take out.
fn classifier_score(
    loto: &[TakeScores],
    candidates: Vec<&[crate::motion::Pose]>,
    rate: f64,
) -> f64 {
    let takes: Vec<naturalness::TakeMotion> = loto
        .iter()
        .zip(candidates)
        .map(|(t, candidate)| naturalness::TakeMotion {
            real: &t.real,
            candidate,
            energy_db: &t.energy_db,
        })
        .collect();
    naturalness::leave_one_take_out(&takes, rate)
}

/// The real-against-real scores of a leave-one-take-out run.
pub fn real_baselines(loto: &[TakeScores], rate: f64) -> RealBaselines {
    let reversed: Vec<Vec<crate::motion::Pose>> = loto
        .iter()
        .map(|t| t.real.iter().rev().copied().collect())
        .collect();
    let other: Vec<Vec<crate::motion::Pose>> = (0..loto.len())
        .map(|i| {
            let o = &loto[(i + 1) % loto.len()].real;
            (0..loto[i].real.len()).map(|j| o[j % o.len()]).collect()
        })
        .collect();
    RealBaselines {
        reversed: classifier_score(loto, reversed.iter().map(|r| r.as_slice()).collect(), rate),
        other_real: classifier_score(loto, other.iter().map(|r| r.as_slice()).collect(), rate),
    }
}

/// The naturalness scores of a leave-one-take-out run.
pub fn naturalness(loto: &[TakeScores], rate: f64) -> Naturalness {
    use naturalness::{axis_spread, median};
    let score = |candidates| classifier_score(loto, candidates, rate);
    let mut ratio = [Vec::new(), Vec::new(), Vec::new()];
    let mut balance = Vec::new();
    let mut speed = Vec::new();
    for t in loto {
        speed.push(t.speed_synth / t.speed_real.max(1e-9));
        let (r, s) = (axis_spread(&t.real), axis_spread(&t.synthesized));
        for a in 0..3 {
            ratio[a].push(s[a] / r[a].max(1e-9));
        }
        balance.push((s[0] / s[2].max(1e-9)) / (r[0] / r[2].max(1e-9)));
    }
    Naturalness {
        synthesized: score(loto.iter().map(|t| t.synthesized.as_slice()).collect()),
        mismatched: score(loto.iter().map(|t| t.mismatched.as_slice()).collect()),
        spread_ratio: [median(&ratio[0]), median(&ratio[1]), median(&ratio[2])],
        pitch_roll_balance: median(&balance),
        speed_ratio: median(&speed),
    }
}

/// What can stop an evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Train(#[from] TrainError),
    #[error(transparent)]
    Transcript(#[from] stress::StressError),
}

/// Runs every protocol on `takes`; `progress` hears a line as each
/// configuration finishes.
pub fn evaluate(
    takes: &[Take],
    settings: &EvalSettings,
    progress: &mut dyn FnMut(&str),
) -> Result<Evaluation, EvalError> {
    // Transcripts aligned first: a bad one stops the run before training.
    let mut aligned = Vec::new();
    let mut vowels = Vec::new();
    if !settings.transcripts.is_empty() {
        for (take, transcript) in takes.iter().zip(&settings.transcripts) {
            match transcript {
                Some(t) => {
                    let s = stress::align_take(take, t)?;
                    vowels.push(s.vowels.clone());
                    aligned.push(s);
                }
                None => vowels.push(Vec::new()),
            }
        }
        progress(&format!(
            "transcripts aligned: {} of {} fit the audio",
            aligned.iter().filter(|s| s.aligned).count(),
            aligned.len()
        ));
    }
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
        styles: settings.styles.clone(),
        ..Default::default()
    };
    let compared = compared_methods(settings);
    let synth: Vec<SynthParams> = compared
        .iter()
        .map(|m| SynthParams {
            style: m.style,
            ..SynthParams::new(&m.synthesis, settings.seed)
        })
        .collect();
    let loto = leave_one_take_out(takes, &vowels, &tp, &synth)?;
    progress("leave one take out done");
    let real = real_baselines(&loto[0], crate::prosody::FRAME_RATE);
    let methods = compared
        .iter()
        .zip(loto)
        .map(|(m, takes)| MethodRow {
            label: m.label(&settings.styles),
            naturalness: naturalness(&takes, crate::prosody::FRAME_RATE),
            gestures: gestures::summarise(&takes, crate::prosody::FRAME_RATE),
            takes,
        })
        .collect();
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
        methods,
        real_baselines: real,
        leave_one_source_out: loso,
        mouth: mouth::mouth_rows(takes),
        stress: aligned,
    })
}

/// The methods leave-one-take-out compares: the chosen settings first,
/// then (where they differ from it) the paper's method as published (key
/// poses 6/s, noise ±0.2°) and with the smoothing chosen here earlier (3/s,
/// no noise), motion units, and motion units of each style.
pub fn compared_methods(settings: &EvalSettings) -> Vec<MethodSettings> {
    let base = settings.synthesis;
    let with = |method, keyframe_rate, noise_deg| SynthDefaults {
        method,
        keyframe_rate,
        noise_deg,
        ..base
    };
    let mut out = vec![MethodSettings {
        synthesis: base,
        style: None,
    }];
    let mut candidates = vec![
        MethodSettings {
            synthesis: with(Method::Paper, 6.0, 0.2),
            style: None,
        },
        MethodSettings {
            synthesis: with(Method::Paper, 3.0, 0.0),
            style: None,
        },
        MethodSettings {
            synthesis: with(Method::Units, base.keyframe_rate, base.noise_deg),
            style: None,
        },
    ];
    for s in 0..settings.styles.len() {
        candidates.push(MethodSettings {
            synthesis: with(Method::Units, base.keyframe_rate, base.noise_deg),
            style: Some(s),
        });
    }
    for c in candidates {
        let label = c.label(&settings.styles);
        if !out.iter().any(|o| o.label(&settings.styles) == label) {
            out.push(c);
        }
    }
    out
}
