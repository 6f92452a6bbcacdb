//! Checked parameters: the one error every stage returns for a setting out of
//! its range. It names the parameter by [`Param`], in the library's own terms
//! (`clusters`, `keyframe_rate`), with the value and what is allowed; the
//! command line maps each [`Param`] to its flag by an exhaustive match, so
//! library messages never mention flags and a parameter without a flag does
//! not compile.

/// Every setting a stage checks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    Clusters,
    States,
    Mixtures,
    Iterations,
    KeyframeRate,
    Noise,
    GrammarWeight,
    InsertionPenalty,
    MotionScale,
    BlinksPerMinute,
    GazeSpread,
    MouthGain,
    KeyTime,
    KeyPose,
    FrameRate,
    /// A pitch-tracker setting, by its field name in
    /// `pitch::PitchParams` (`min_f0_hz`).
    Pitch(&'static str),
}

impl Param {
    /// The parameter as the library calls it.
    pub fn name(self) -> &'static str {
        match self {
            Param::Clusters => "clusters",
            Param::States => "states",
            Param::Mixtures => "mixtures",
            Param::Iterations => "max_iterations",
            Param::KeyframeRate => "keyframe_rate",
            Param::Noise => "noise",
            Param::GrammarWeight => "grammar_weight",
            Param::InsertionPenalty => "insertion_penalty",
            Param::MotionScale => "motion_scale",
            Param::BlinksPerMinute => "blinks_per_minute",
            Param::GazeSpread => "gaze_spread",
            Param::MouthGain => "mouth_gain",
            Param::KeyTime => "key time",
            Param::KeyPose => "key pose",
            Param::FrameRate => "frame rate",
            Param::Pitch(field) => field,
        }
    }
}

/// A parameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{} {value}: expected {expected}", param.name())]
pub struct RangeError {
    pub param: Param,
    /// The value given, as text.
    pub value: String,
    /// The allowed range, in words.
    pub expected: String,
}

impl RangeError {
    pub fn new(param: Param, value: impl ToString, expected: impl Into<String>) -> Self {
        RangeError {
            param,
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

/// `Ok(value)` when it is finite and inside `range`, else a [`RangeError`]
/// saying `expected` (e.g. "0..=5").
pub fn check_range(
    param: Param,
    value: f64,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) -> Result<f64, RangeError> {
    if value.is_finite() && range.contains(&value) {
        Ok(value)
    } else {
        Err(RangeError::new(
            param,
            value,
            format!("{}..={}{unit}", range.start(), range.end()),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_message_names_the_parameter_the_value_and_the_range() {
        let e = check_range(Param::Noise, 12.0, 0.0..=10.0, " degrees").unwrap_err();
        assert_eq!(e.to_string(), "noise 12: expected 0..=10 degrees");
        assert_eq!(e.param, Param::Noise);
        assert!(check_range(Param::Noise, f64::NAN, 0.0..=10.0, "").is_err());
        assert_eq!(check_range(Param::Noise, 10.0, 0.0..=10.0, ""), Ok(10.0));
        let e = RangeError::new(Param::Pitch("min_f0_hz"), 5, "20..=2000 Hz");
        assert_eq!(e.to_string(), "min_f0_hz 5: expected 20..=2000 Hz");
    }
}
