//! Checked parameters: the one error every stage returns for a setting out of
//! its range. It names the parameter in the library's own terms (`clusters`,
//! `keyframe_rate`), the value and what is allowed; the command line maps the
//! name to its flag, so library messages never mention flags.

/// A parameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name} {value}: expected {expected}")]
pub struct RangeError {
    /// The parameter, as the library calls it.
    pub name: &'static str,
    /// The value given, as text.
    pub value: String,
    /// The allowed range, in words.
    pub expected: String,
}

impl RangeError {
    pub fn new(name: &'static str, value: impl ToString, expected: impl Into<String>) -> Self {
        RangeError {
            name,
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

/// `Ok(value)` when it is finite and inside `range`, else a [`RangeError`]
/// saying `expected` (e.g. "0..=5").
pub fn check_range(
    name: &'static str,
    value: f64,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) -> Result<f64, RangeError> {
    if value.is_finite() && range.contains(&value) {
        Ok(value)
    } else {
        Err(RangeError::new(
            name,
            value,
            format!("{}..={}{unit}", range.start(), range.end()),
        ))
    }
}
