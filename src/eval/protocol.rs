//! Evaluation protocols: the paper's 80/20 split over its eight
//! configurations, leave-one-take-out and leave-one-source-out
//! cross-validation, each with baselines (the model driven by mismatched
//! audio, a path drawn from the bigram alone, the training mean pose). They
//! take corpora and settings and return scores and tracks as data; the
//! command writes the report and the plots.

use super::metrics::{angular_speed, coupling, distances, pose_rows, spread};
use crate::corpus::{utterance_units, Take};
use crate::model::hmm::{Obs, Topology};
use crate::model::nods::Vowel;
use crate::model::{train, Model, ModelConfig, SynthParams, TrainError, TrainParams, Utterance};
use crate::motion::Pose;
use crate::stats::{cca, mean_std};

/// The paper's eight configurations (its Table 1, in docs/DESIGN.md, The
/// method).
pub fn paper_configs() -> Vec<ModelConfig> {
    let c = |clusters, states, mixtures, topology| ModelConfig {
        clusters,
        states,
        mixtures,
        topology,
    };
    use Topology::{Ergodic as E, Lr as L};
    vec![
        c(16, 5, 2, L),
        c(16, 5, 4, L),
        c(16, 3, 2, L),
        c(16, 3, 2, E),
        c(16, 3, 4, E),
        c(32, 5, 1, L),
        c(32, 3, 2, L),
        c(32, 3, 1, E),
    ]
}

/// `obs` repeated or cut to `len` frames.
fn fit_length(obs: &[Obs], len: usize) -> Vec<Obs> {
    (0..len).map(|i| obs[i % obs.len().max(1)]).collect()
}

/// Scores of one model on test utterances, with baselines.
#[derive(Clone, Debug, Default)]
pub struct SplitScores {
    pub d: (f64, f64),
    pub cca: (f64, f64),
    pub d_mismatched: (f64, f64),
    pub cca_mismatched: (f64, f64),
    pub d_bigram: (f64, f64),
    pub cca_bigram: (f64, f64),
    pub d_mean_pose: (f64, f64),
}

pub fn score_split(
    model: &Model,
    test: &[&Utterance],
    train_mean: Pose,
    params: &SynthParams,
) -> SplitScores {
    let mut d_all = Vec::new();
    let mut d_mis = Vec::new();
    let mut d_big = Vec::new();
    let mut d_mean = Vec::new();
    let (mut c_all, mut c_mis, mut c_big) = (Vec::new(), Vec::new(), Vec::new());
    for (i, u) in test.iter().enumerate() {
        let own = model.synthesize(&[&u.obs], params);
        let other = test[(i + 1) % test.len()];
        let mis = model.synthesize(&[&fit_length(&other.obs, u.obs.len())], params);
        let big = model.poses_from_path(
            &model.sample_path(u.obs.len(), params.seed + i as u64),
            &[],
            &[],
            params,
        );
        d_all.extend(distances(&own, &u.poses));
        d_mis.extend(distances(&mis, &u.poses));
        d_big.extend(distances(&big, &u.poses));
        d_mean.extend(distances(&vec![train_mean; u.poses.len()], &u.poses));
        let real = pose_rows(&u.poses);
        c_all.push(cca(&pose_rows(&own), &real));
        c_mis.push(cca(&pose_rows(&mis), &real));
        c_big.push(cca(&pose_rows(&big), &real));
    }
    SplitScores {
        d: mean_std(&d_all),
        cca: mean_std(&c_all),
        d_mismatched: mean_std(&d_mis),
        cca_mismatched: mean_std(&c_mis),
        d_bigram: mean_std(&d_big),
        cca_bigram: mean_std(&c_big),
        d_mean_pose: mean_std(&d_mean),
    }
}

pub fn mean_pose(units: &[&Utterance]) -> Pose {
    let q: Vec<glam::Quat> = units
        .iter()
        .flat_map(|u| u.poses.iter().map(|p| p.to_quat()))
        .collect();
    Pose::from_quat(crate::motion::mean_quat(&q))
}

/// Per-take cross-validation results.
#[derive(Clone, Debug, Default)]
pub struct TakeScores {
    pub name: String,
    pub d: f64,
    pub cca: f64,
    pub cca_mismatched: f64,
    pub coupling_real: f64,
    pub coupling_synth: f64,
    pub coupling_mismatched: f64,
    pub spread_real: f64,
    pub spread_synth: f64,
    pub speed_real: f64,
    pub speed_synth: f64,
    /// The take's real motion, the synthesized one and the one made from
    /// mismatched audio, and the take's speech energy (dB): for plots and
    /// the naturalness classifier.
    pub real: Vec<Pose>,
    pub synthesized: Vec<Pose>,
    pub mismatched: Vec<Pose>,
    pub energy_db: Vec<f32>,
    /// The tracker's F0 per frame (0 unvoiced), for pauses.
    pub f0_hz: Vec<f32>,
    /// Frames of the prosodic accents (candidate nod times) of its audio.
    pub accents: Vec<usize>,
    /// Frames of the centres of its primary-stressed vowels, from a
    /// transcript aligned to its audio (empty without one).
    pub stressed: Vec<usize>,
    /// The motion synthesized with the transcript's vowels and stress (as
    /// `synth --text` does), when the take has an aligned transcript.
    pub with_transcript: Option<Vec<Pose>>,
    pub capture: crate::model::capture::Capture,
}

/// Trains on `train_takes`, synthesizes each of `test_takes` from its own
/// audio and from `mismatch`'s audio with each of `settings`, and scores
/// them: one list of take scores per setting. Styles in `train_params`
/// name takes by their index in `all_takes`. `test_vowels`, parallel to
/// `test_takes` (or empty), holds the vowels of a take's aligned
/// transcript (seconds from its start; empty without one).
fn cross_validate(
    all_takes: &[&Take],
    train_takes: &[&Take],
    test_takes: &[&Take],
    test_vowels: &[&[Vowel]],
    mismatch: &dyn Fn(&Take) -> Vec<Obs>,
    train_params: &TrainParams,
    settings: &[SynthParams],
) -> Result<Vec<Vec<TakeScores>>, TrainError> {
    let owned: Vec<Take> = train_takes.iter().map(|t| (*t).clone()).collect();
    let units = utterance_units(&owned);
    // Styles re-indexed to the training takes (a held-out take drops out).
    let position = |i: usize| {
        train_takes
            .iter()
            .position(|t| std::ptr::eq(*t, all_takes[i]))
    };
    let styles = train_params
        .styles
        .iter()
        .map(|s| crate::model::units::Style {
            name: s.name.clone(),
            takes: s.takes.iter().filter_map(|&i| position(i)).collect(),
        })
        .collect();
    let model = train(
        &units,
        &TrainParams {
            styles,
            ..train_params.clone()
        },
        vec![],
    )?;
    settings
        .iter()
        .map(|params| {
            Ok(score_takes(
                &model,
                test_takes,
                test_vowels,
                mismatch,
                params,
            ))
        })
        .collect()
}

/// Scores `model` on each of `test_takes` (with the vowels of each one's
/// aligned transcript in `test_vowels`, parallel or empty).
fn score_takes(
    model: &Model,
    test_takes: &[&Take],
    test_vowels: &[&[Vowel]],
    mismatch: &dyn Fn(&Take) -> Vec<Obs>,
    params: &SynthParams,
) -> Vec<TakeScores> {
    let mut out = Vec::new();
    for (i, take) in test_takes.iter().enumerate() {
        let unit_obs: Vec<Vec<Obs>> = take
            .utterances
            .iter()
            .map(|r| take.prosody.observations(r.clone()))
            .collect();
        let refs: Vec<&[Obs]> = unit_obs.iter().map(|u| u.as_slice()).collect();
        let own = model.synthesize(&refs, params);
        let other = mismatch(take);
        let mis = model.synthesize(&[&other], params);
        let rate = take.prosody.frame_rate;
        let vowels = test_vowels.get(i).copied().unwrap_or(&[]);
        let stressed: Vec<usize> = vowels
            .iter()
            .filter(|v| v.stress == Some(1))
            .map(|v| (v.centre() * rate).round() as usize)
            .collect();
        // Vowel times from the first utterance's start, as synthesis takes
        // them (the utterances cover the take, so that is its start).
        let start = take
            .utterances
            .first()
            .map_or(0.0, |r| r.start as f64 / rate);
        let shifted: Vec<Vowel> = vowels
            .iter()
            .map(|v| Vowel {
                start: v.start - start,
                end: v.end - start,
                stress: v.stress,
            })
            .collect();
        let with_transcript =
            (!vowels.is_empty()).then(|| model.synthesize_with_vowels(&refs, &shifted, params));
        let (mut c_own, mut c_mis) = (Vec::new(), Vec::new());
        for r in &take.utterances {
            let real = pose_rows(&take.poses[r.clone()]);
            c_own.push(cca(&pose_rows(&own[r.clone()]), &real));
            c_mis.push(cca(&pose_rows(&mis[r.clone()]), &real));
        }
        out.push(TakeScores {
            name: format!("{}/{}", take.source, take.name),
            d: mean_std(&distances(&own, &take.poses)).0,
            cca: mean_std(&c_own).0,
            cca_mismatched: mean_std(&c_mis).0,
            coupling_real: coupling(&take.prosody.energy_db, &take.poses, rate),
            coupling_synth: coupling(&take.prosody.energy_db, &own, rate),
            coupling_mismatched: coupling(&take.prosody.energy_db, &mis, rate),
            spread_real: spread(&take.poses),
            spread_synth: spread(&own),
            speed_real: mean_std(&angular_speed(&take.poses, rate)).0,
            speed_synth: mean_std(&angular_speed(&own, rate)).0,
            real: take.poses.clone(),
            synthesized: own,
            mismatched: mis,
            energy_db: take.prosody.energy_db.clone(),
            f0_hz: take.prosody.f0_hz.clone(),
            accents: crate::model::nods::accents(&refs, rate, &[])
                .iter()
                .map(|a| a.frame)
                .collect(),
            stressed,
            with_transcript,
            capture: take.capture,
        });
    }
    out
}

/// Summary of cross-validation over takes (means over takes).
#[derive(Clone, Debug, Default)]
pub struct CvSummary {
    pub d: f64,
    pub cca: f64,
    pub cca_mismatched: f64,
    pub coupling_real: f64,
    pub coupling_synth: f64,
    pub coupling_mismatched: f64,
    pub spread_ratio: f64,
    pub speed_ratio: f64,
}

pub fn summarise(s: &[TakeScores]) -> CvSummary {
    let m = |f: fn(&TakeScores) -> f64| mean_std(&s.iter().map(f).collect::<Vec<_>>()).0;
    CvSummary {
        d: m(|t| t.d),
        cca: m(|t| t.cca),
        cca_mismatched: m(|t| t.cca_mismatched),
        coupling_real: m(|t| t.coupling_real),
        coupling_synth: m(|t| t.coupling_synth),
        coupling_mismatched: m(|t| t.coupling_mismatched),
        spread_ratio: m(|t| t.spread_synth) / m(|t| t.spread_real).max(1e-9),
        speed_ratio: m(|t| t.speed_synth) / m(|t| t.speed_real).max(1e-9),
    }
}

/// Leave-one-take-out over `takes`: every take synthesized by a model that
/// never saw it, with each of `settings` (one list of take scores per
/// setting); the mismatched control uses the next take's audio. `vowels`,
/// parallel to `takes` (or empty), holds the vowels of each take's aligned
/// transcript (empty for a take without one): those takes are also
/// synthesized with them, and their stressed vowels scored.
pub fn leave_one_take_out(
    takes: &[Take],
    vowels: &[Vec<Vowel>],
    train_params: &TrainParams,
    settings: &[SynthParams],
) -> Result<Vec<Vec<TakeScores>>, TrainError> {
    let refs: Vec<&Take> = takes.iter().collect();
    let mut all = vec![Vec::new(); settings.len()];
    for (i, take) in takes.iter().enumerate() {
        let rest: Vec<&Take> = takes
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, t)| t)
            .collect();
        let other = &takes[(i + 1) % takes.len()];
        let mismatch = |t: &Take| -> Vec<Obs> {
            let o = other.prosody.observations(0..other.prosody.len());
            fit_length(&o, t.frames())
        };
        let own_vowels: Vec<&[Vowel]> = vowels.get(i).map(|v| v.as_slice()).into_iter().collect();
        let scores = cross_validate(
            &refs,
            &rest,
            &[take],
            &own_vowels,
            &mismatch,
            train_params,
            settings,
        )?;
        for (row, s) in all.iter_mut().zip(scores) {
            row.extend(s);
        }
    }
    Ok(all)
}

/// Leave-one-source-out: each source's takes synthesized by a model trained
/// on the other sources.
pub fn leave_one_source_out(
    takes: &[Take],
    train_params: &TrainParams,
    params: &SynthParams,
) -> Result<Vec<(String, Vec<TakeScores>)>, TrainError> {
    let refs: Vec<&Take> = takes.iter().collect();
    let mut sources: Vec<String> = takes.iter().map(|t| t.source.clone()).collect();
    sources.sort();
    sources.dedup();
    let mut out = Vec::new();
    for s in &sources {
        let (test, rest): (Vec<&Take>, Vec<&Take>) = takes.iter().partition(|t| &t.source == s);
        if rest.is_empty() {
            continue;
        }
        let other = rest[0];
        let mismatch = |t: &Take| -> Vec<Obs> {
            let o = other.prosody.observations(0..other.prosody.len());
            fit_length(&o, t.frames())
        };
        let mut scores = cross_validate(
            &refs,
            &rest,
            &test,
            &[],
            &mismatch,
            train_params,
            std::slice::from_ref(params),
        )?;
        out.push((s.clone(), scores.remove(0)));
    }
    Ok(out)
}
