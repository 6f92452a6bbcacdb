//! The pitch tracker's parameters, in physical terms (Hz, ms, dB), their
//! defaults and their checks, and `NAME=VALUE` overrides for experiments.

/// Feature frames per second: one per video frame at the default 120 fps.
/// The one definition of the rate; `prosody::FRAME_RATE` is this constant.
pub const FRAME_RATE: f64 = 120.0;

/// A tracker parameter that is unknown, malformed or out of its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PitchParamError(pub String);

/// Tracker parameters. The defaults were tuned on six Keele speakers (f1–f3,
/// m1–m3) and checked on the other four (see `headmotion pitch-eval`).
#[derive(Clone, Debug, PartialEq)]
pub struct PitchParams {
    /// Lowest F0 searched, Hz. 50 covers low male voices.
    pub min_f0_hz: f64,
    /// Highest F0 searched, Hz. 500 covers children and high female voices.
    pub max_f0_hz: f64,
    /// Frames per second of the output (120: one value per video frame).
    pub frame_rate: f64,
    /// Length of each of the two correlated segments, ms.
    pub correlation_window_ms: f64,
    /// Correlation peaks below this (0..1) are not candidates.
    pub candidate_threshold: f64,
    /// Peaks kept per frame after the coarse pass.
    pub max_candidates: usize,
    /// Bias toward short periods (fights halving), as a fraction of the
    /// correlation at the longest lag: cost = 1 − r·(1 − w·lag/max_lag).
    pub lag_weight: f64,
    /// Cost per unit of |ln(f₁/f₂)| between consecutive voiced frames.
    pub frequency_weight: f64,
    /// Extra cost of an octave jump between consecutive frames (on top of
    /// the frequency cost of the remainder).
    pub octave_jump_cost: f64,
    /// Fixed cost of a voiced↔unvoiced switch.
    pub voicing_switch_cost: f64,
    /// Cost of a switch against the energy trend (voicing onset while the
    /// energy falls, offset while it rises), per unit of amplitude ratio.
    pub voicing_switch_energy: f64,
    /// Added to the unvoiced cost (> 0 favours voiced).
    pub voicing_bias: f64,
    /// Frames quieter than this, dB below the reference level of the
    /// input, are pushed toward unvoiced.
    pub silence_db: f64,
    /// Percentile of the frame energies taken as the reference level (100
    /// = the loudest frame; lower is robust to a single loud burst).
    pub reference_percentile: f64,
    /// The fine correlation is also measured this far before and after the
    /// frame centre and the best kept, so frames at voicing onsets and
    /// offsets (half of a centred window in silence) are still seen as
    /// periodic, ms (0 = centred only).
    pub edge_shift_ms: f64,
    /// Second pass: only F0 within this many octaves of the first pass's
    /// median voiced F0 (0 = one pass over the whole range).
    pub speaker_range_octaves: f64,
    /// Weight of the voicing cue's log-odds ([`super::voicing`]) in the
    /// second pass's unvoiced cost (0 = correlation alone, the tracker
    /// before the cue).
    pub voicing_cue_weight: f64,
}

impl Default for PitchParams {
    fn default() -> Self {
        PitchParams {
            min_f0_hz: 50.0,
            max_f0_hz: 500.0,
            frame_rate: FRAME_RATE,
            correlation_window_ms: 15.0,
            candidate_threshold: 0.3,
            max_candidates: 6,
            lag_weight: 0.45,
            frequency_weight: 0.8,
            octave_jump_cost: 0.3,
            voicing_switch_cost: 0.3,
            voicing_switch_energy: 0.3,
            voicing_bias: -0.1,
            silence_db: 28.0,
            reference_percentile: 100.0,
            edge_shift_ms: 6.0,
            speaker_range_octaves: 1.0,
            voicing_cue_weight: 0.15,
        }
    }
}

/// Sets parameters from `name=value` pairs (the field names above), for
/// experiments from the command line.
pub fn apply_overrides(params: &mut PitchParams, spec: &str) -> Result<(), PitchParamError> {
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| PitchParamError(format!("`{item}` is not NAME=VALUE")))?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| PitchParamError(format!("`{item}`: not a finite number")))?;
        let slot = match name.trim() {
            "min_f0_hz" => &mut params.min_f0_hz,
            "max_f0_hz" => &mut params.max_f0_hz,
            "correlation_window_ms" => &mut params.correlation_window_ms,
            "candidate_threshold" => &mut params.candidate_threshold,
            "lag_weight" => &mut params.lag_weight,
            "frequency_weight" => &mut params.frequency_weight,
            "octave_jump_cost" => &mut params.octave_jump_cost,
            "voicing_switch_cost" => &mut params.voicing_switch_cost,
            "voicing_switch_energy" => &mut params.voicing_switch_energy,
            "voicing_bias" => &mut params.voicing_bias,
            "silence_db" => &mut params.silence_db,
            "reference_percentile" => &mut params.reference_percentile,
            "edge_shift_ms" => &mut params.edge_shift_ms,
            "speaker_range_octaves" => &mut params.speaker_range_octaves,
            "voicing_cue_weight" => &mut params.voicing_cue_weight,
            "max_candidates" => {
                params.max_candidates = v.max(1.0) as usize;
                continue;
            }
            other => {
                return Err(PitchParamError(format!(
                    "unknown pitch parameter `{other}`"
                )))
            }
        };
        *slot = v;
    }
    params.validate()
}

impl PitchParams {
    /// Checks ranges; the message names the parameter and the valid range.
    pub fn validate(&self) -> Result<(), PitchParamError> {
        if !(20.0..=2000.0).contains(&self.min_f0_hz)
            || !(self.min_f0_hz * 1.5..=2000.0).contains(&self.max_f0_hz)
        {
            return Err(PitchParamError(format!(
                "F0 range {}..{} Hz: expected 20 <= min, 1.5 * min <= max <= 2000",
                self.min_f0_hz, self.max_f0_hz
            )));
        }
        if !(2.0..=50.0).contains(&self.correlation_window_ms) {
            return Err(PitchParamError(format!(
                "correlation_window_ms {}: expected 2..50",
                self.correlation_window_ms
            )));
        }
        if !(1.0..=100.0).contains(&self.reference_percentile) {
            return Err(PitchParamError(format!(
                "reference_percentile {}: expected 1..100",
                self.reference_percentile
            )));
        }
        if !(0.0..=20.0).contains(&self.edge_shift_ms)
            || !(0.0..=4.0).contains(&self.speaker_range_octaves)
        {
            return Err(PitchParamError(
                "edge_shift_ms expected 0..20, speaker_range_octaves 0..4".into(),
            ));
        }
        if !(0.0..=5.0).contains(&self.voicing_cue_weight) {
            return Err(PitchParamError(format!(
                "voicing_cue_weight {}: expected 0..5",
                self.voicing_cue_weight
            )));
        }
        if !(1.0..=1000.0).contains(&self.frame_rate) {
            return Err(PitchParamError(format!(
                "frame rate {}: expected 1..1000",
                self.frame_rate
            )));
        }
        Ok(())
    }
}
