//! The voicing cue: a logistic regression telling voiced frames from
//! unvoiced ones on the evidence around each frame (correlation peaks at
//! and either side of the centre, within and outside the speaker's range,
//! level, spectral tilt, how the level moves), frames j − 3 … j + 3. Its
//! log-odds enter the tracker's unvoiced cost ([`super::PitchParams`]'s
//! `voicing_cue_weight`), so the path search still makes the decision, with
//! the pitch continuity and switch costs it had.
//!
//! The bundled weights (`assets/voicing.json`) are fitted by `make-voicing`
//! on six Keele speakers' laryngograph voicing (f1–f3, m1–m3); the other four
//! are never used for fitting (see `headmotion pitch-eval --cross-validate`).

use crate::logistic::Logistic;
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Evidence per frame.
pub const CUES: usize = 10;
/// Names of the cues, in order (documentation and the model file).
pub const CUE_NAMES: [&str; CUES] = [
    "best correlation (any F0)",
    "its correlation edge_shift_ms before the centre",
    "its correlation at the centre",
    "its correlation edge_shift_ms after the centre",
    "best correlation within the speaker's range",
    "level re the median voiced level, /10 dB (at least -6)",
    "ln(power 500 Hz band / power 4.5 kHz band) / 5, re its median over voiced frames",
    "ln(power 1.5 kHz band / power 4.5 kHz band) / 5, re its median over voiced frames",
    "correlation peaks kept (at most 6) / 6",
    "level change from the previous frame, /10 dB",
];
/// Frames either side of the decided one that it sees.
pub const CONTEXT: usize = 3;
/// Frames seen: j − CONTEXT … j + CONTEXT.
pub const SPAN: usize = 2 * CONTEXT + 1;
/// Inputs of the regression: the cues of every frame seen.
pub const INPUTS: usize = CUES * SPAN;
/// L2 penalty of the fit (per row, on standardised inputs); chosen by
/// leave-one-speaker-out error on the six tuning speakers.
pub const L2: f64 = 0.03;

/// One frame's evidence.
pub type Cues = [f64; CUES];

/// A fitted voicing regression on raw cues: log-odds = bias + Σ weights ·
/// cues, `weights[k]` for frame j + k − CONTEXT.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VoicingModel {
    /// Where the weights come from.
    pub about: String,
    /// File names fitted on.
    pub trained_on: Vec<String>,
    pub cues: Vec<String>,
    pub context: usize,
    pub l2: f64,
    pub weights: Vec<Vec<f64>>,
    pub bias: f64,
}

/// The inputs of frame `j`: its cues and those of its neighbours, indices
/// clamped at the ends.
pub fn window(cues: &[Cues], j: usize) -> [f64; INPUTS] {
    let last = cues.len().saturating_sub(1) as i64;
    let mut x = [0.0; INPUTS];
    for k in 0..SPAN {
        let i = (j as i64 + k as i64 - CONTEXT as i64).clamp(0, last) as usize;
        x[k * CUES..(k + 1) * CUES].copy_from_slice(&cues[i]);
    }
    x
}

/// Training rows from one file: the window of the frame nearest each
/// reference time (`(time_s, f0_hz)`, f0 > 0 voiced, 0 unvoiced, negative
/// uncertain and skipped) and whether the reference is voiced there.
pub fn training_rows(
    cues: &[Cues],
    frame_rate: f64,
    reference: &[(f64, f64)],
) -> (Vec<[f64; INPUTS]>, Vec<bool>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for &(t, f) in reference {
        let j = (t * frame_rate).round();
        if f < 0.0 || j < 0.0 || j as usize >= cues.len() {
            continue;
        }
        x.push(window(cues, j as usize));
        y.push(f > 0.0);
    }
    (x, y)
}

/// Training rows of one recording with its reference: the tracker's cues
/// with `params` ([`training_rows`]).
pub fn recording_rows(
    audio: &crate::audio::Audio,
    reference: &[(f64, f64)],
    params: &super::PitchParams,
) -> (Vec<[f64; INPUTS]>, Vec<bool>) {
    let mut a = super::Analyzer::new(audio.rate, params);
    a.push(&audio.samples);
    training_rows(&a.finish_cues(), params.frame_rate, reference)
}

impl VoicingModel {
    /// The bundled model (`assets/voicing.json`, compiled in).
    pub fn bundled() -> &'static VoicingModel {
        static MODEL: OnceLock<VoicingModel> = OnceLock::new();
        MODEL.get_or_init(|| {
            VoicingModel::from_json(include_str!("../../assets/voicing.json"))
                .expect("assets/voicing.json is valid (a unit test reads it)")
        })
    }

    /// Reads a cue file written by `make-voicing`; the message says what
    /// is wrong with it.
    pub fn from_json(text: &str) -> Result<VoicingModel, String> {
        let m: VoicingModel = serde_json::from_str(text).map_err(|e| e.to_string())?;
        if !m.is_complete() {
            return Err(format!(
                "expected context {CONTEXT} and {SPAN} frames of {CUES} weights"
            ));
        }
        Ok(m)
    }

    fn is_complete(&self) -> bool {
        self.context == CONTEXT
            && self.weights.len() == SPAN
            && self.weights.iter().all(|w| w.len() == CUES)
    }

    /// Fits the regression on rows from [`training_rows`].
    pub fn fit(x: &[[f64; INPUTS]], y: &[bool], trained_on: Vec<String>) -> VoicingModel {
        let (w, bias) = Logistic::fit_newton(x, y, L2).folded();
        VoicingModel {
            about: "Voicing cue of the headmotion pitch tracker: logistic regression on \
                    Keele laryngograph voicing (make-voicing)"
                .into(),
            trained_on,
            cues: CUE_NAMES.iter().map(|s| s.to_string()).collect(),
            context: CONTEXT,
            l2: L2,
            weights: w.chunks(CUES).map(|c| c.to_vec()).collect(),
            bias,
        }
    }

    /// Log-odds that each frame is voiced.
    pub fn log_odds(&self, cues: &[Cues]) -> Vec<f64> {
        (0..cues.len())
            .map(|j| {
                let x = window(cues, j);
                self.bias
                    + self
                        .weights
                        .iter()
                        .flatten()
                        .zip(&x)
                        .map(|(w, v)| w * v)
                        .sum::<f64>()
            })
            .collect()
    }

    /// The model file's text (pretty JSON, one line per frame of weights).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("plain numbers and strings") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_model_has_its_shape_and_trusts_periodicity() {
        let m = VoicingModel::bundled();
        assert_eq!(m.cues.len(), CUES);
        assert!(!m
            .trained_on
            .iter()
            .any(|f| ["f4", "f5", "m4", "m5"].iter().any(|h| f.starts_with(h))));
        // A strongly periodic, loud stretch is voiced; a silent one with no
        // correlation peak is not.
        let voiced: Cues = [0.95, 0.95, 0.95, 0.95, 0.95, 0.0, 0.0, 0.0, 0.3, 0.0];
        let silent: Cues = [0.0, 0.0, 0.0, 0.0, 0.0, -6.0, 0.0, 0.0, 0.0, 0.0];
        let z = m.log_odds(&[voiced; 9]);
        assert!(z[4] > 2.0, "periodic frame log-odds {}", z[4]);
        let z = m.log_odds(&[silent; 9]);
        assert!(z[4] < -2.0, "silent frame log-odds {}", z[4]);
    }

    #[test]
    fn windows_clamp_at_the_ends_and_rows_skip_uncertain_frames() {
        let cues: Vec<Cues> = (0..5).map(|j| [j as f64; CUES]).collect();
        let x = window(&cues, 0);
        assert_eq!(x[0], 0.0); // frame −3 clamped to 0
        assert_eq!(x[CONTEXT * CUES], 0.0);
        assert_eq!(x[(SPAN - 1) * CUES], 3.0);
        let reference = [
            (0.0, 100.0),
            (1.0 / 120.0, -1.0),
            (2.0 / 120.0, 0.0),
            (9.0, 0.0),
        ];
        let (rows, labels) = training_rows(&cues, 120.0, &reference);
        assert_eq!(labels, [true, false]);
        assert_eq!(rows[1][CONTEXT * CUES], 2.0);
    }
}
