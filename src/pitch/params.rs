//! The pitch tracker's parameters, in physical terms (Hz, ms, dB), their
//! defaults and their checks, and `NAME=VALUE` overrides for experiments.

use crate::params::{check_range, Param, RangeError};

/// Feature frames per second: one per video frame at the default 120 fps.
/// The one definition of the rate; `prosody::FRAME_RATE` is this constant.
pub const FRAME_RATE: f64 = 120.0;

/// Tracker parameters. The defaults were tuned on six Keele speakers (f1–f3,
/// m1–m3) and checked on the other four (see `headmotion pitch-eval` and
/// `scripts/pitch-conditions.sh`), the band-limited and noisy rules on their
/// 300 Hz high-passed and noisy copies.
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
    /// Percentile of the frame energies taken as the noise floor (the
    /// pauses' level: 5 lands in them when a twentieth of the input or more
    /// is pause).
    pub noise_floor_percentile: f64,
    /// The silence rule's threshold is never more than this above the noise
    /// floor, dB: speech that lost its low band (a telephone's 300 Hz
    /// high-pass) keeps its quiet voiced frames above a quiet floor. The
    /// default, 120, is the loudest-frame rule alone. 25 leaves clean Keele
    /// as it was (the floor there lies 48–52 dB under the loudest frame)
    /// and lowers the threshold under a 300 Hz high-pass, whose floor falls
    /// 10 dB more (FFE 7.06 → 6.51 %), but costs a 100 Hz high-pass
    /// (4.68 → 4.77 %) and, on every input, changed the features the
    /// bundled model's styles were trained on, so it is not the default:
    /// input judged band-limited gets `band_limited_floor_db` instead
    /// ([`super::condition`]).
    pub silence_floor_db: f64,
    /// Share of the noise floor's power taken off each frame's power before
    /// its correlations are normalised (0..1; 0 = none, the default):
    /// additive noise lowers the correlation of a periodic frame by its
    /// share of the frame's power, and this undoes that share. 0.5 helps
    /// in white noise (Keele at 17–20 dB SNR) but costs clean speech a
    /// little, so it is not the default: input judged noisy gets
    /// `noisy_subtraction` instead ([`super::condition`]).
    pub noise_subtraction: f64,
    /// Most a frame's correlations are raised by the noise subtraction (a
    /// factor; 2 = up to twice, reached at a frame as loud as the floor).
    pub max_noise_gain: f64,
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
    /// The input counts as band-limited (a telephone's high-pass) when its
    /// power below 100 Hz over the loud frames lies more than this many dB
    /// under its F1 band's ([`super::condition`]; 0 = never)…
    pub band_limit_db: f64,
    /// … and that of its pauses more than this many dB under theirs.
    pub pause_band_limit_db: f64,
    /// The silence floor (`silence_floor_db`) applied to band-limited
    /// input, dB.
    pub band_limited_floor_db: f64,
    /// Added to `voicing_bias` for band-limited input (> 0 favours voiced).
    pub band_limited_bias: f64,
    /// The input counts as noisy when its speech level (the 90th
    /// percentile of the frame levels) lies less than this many dB above
    /// its noise floor ([`super::condition`]; 0 = never)…
    pub noisy_snr_db: f64,
    /// … and the floor is broadband: its pauses' power above 2.5 kHz lies
    /// less than this many dB under their whole power (a hum or a rumble,
    /// which correlates at pitch lags, is not subtracted).
    pub noisy_high_band_db: f64,
    /// The noise subtraction (`noise_subtraction`) applied to noisy input.
    pub noisy_subtraction: f64,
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
            noise_floor_percentile: 5.0,
            silence_floor_db: 120.0,
            noise_subtraction: 0.0,
            max_noise_gain: 2.0,
            edge_shift_ms: 6.0,
            speaker_range_octaves: 1.0,
            voicing_cue_weight: 0.15,
            band_limit_db: 22.0,
            pause_band_limit_db: 5.0,
            band_limited_floor_db: 25.0,
            band_limited_bias: 0.2,
            noisy_snr_db: 30.0,
            noisy_high_band_db: 8.0,
            noisy_subtraction: 0.5,
        }
    }
}

/// A real-valued field: its name (as `--pitch` and the errors spell it),
/// where it lives, its range and unit.
type Field = (
    &'static str,
    fn(&mut PitchParams) -> &mut f64,
    std::ops::RangeInclusive<f64>,
    &'static str,
);

/// Every real-valued field, the one list `apply_overrides` sets by name and
/// `validate` checks (`max_f0_hz` is also checked against `min_f0_hz`).
fn fields() -> [Field; 27] {
    [
        ("min_f0_hz", |p| &mut p.min_f0_hz, 20.0..=2000.0, " Hz"),
        ("max_f0_hz", |p| &mut p.max_f0_hz, 20.0..=2000.0, " Hz"),
        (
            "frame_rate",
            |p| &mut p.frame_rate,
            1.0..=1000.0,
            " frames/s",
        ),
        (
            "correlation_window_ms",
            |p| &mut p.correlation_window_ms,
            2.0..=50.0,
            " ms",
        ),
        (
            "candidate_threshold",
            |p| &mut p.candidate_threshold,
            0.0..=1.0,
            "",
        ),
        ("lag_weight", |p| &mut p.lag_weight, 0.0..=1.0, ""),
        (
            "frequency_weight",
            |p| &mut p.frequency_weight,
            0.0..=10.0,
            "",
        ),
        (
            "octave_jump_cost",
            |p| &mut p.octave_jump_cost,
            0.0..=10.0,
            "",
        ),
        (
            "voicing_switch_cost",
            |p| &mut p.voicing_switch_cost,
            0.0..=10.0,
            "",
        ),
        (
            "voicing_switch_energy",
            |p| &mut p.voicing_switch_energy,
            0.0..=10.0,
            "",
        ),
        ("voicing_bias", |p| &mut p.voicing_bias, -5.0..=5.0, ""),
        ("silence_db", |p| &mut p.silence_db, 0.0..=120.0, " dB"),
        (
            "reference_percentile",
            |p| &mut p.reference_percentile,
            1.0..=100.0,
            "",
        ),
        (
            "noise_floor_percentile",
            |p| &mut p.noise_floor_percentile,
            0.0..=50.0,
            "",
        ),
        (
            "silence_floor_db",
            |p| &mut p.silence_floor_db,
            0.0..=120.0,
            " dB",
        ),
        (
            "noise_subtraction",
            |p| &mut p.noise_subtraction,
            0.0..=1.0,
            "",
        ),
        ("max_noise_gain", |p| &mut p.max_noise_gain, 1.0..=10.0, ""),
        ("edge_shift_ms", |p| &mut p.edge_shift_ms, 0.0..=20.0, " ms"),
        (
            "speaker_range_octaves",
            |p| &mut p.speaker_range_octaves,
            0.0..=4.0,
            " octaves",
        ),
        (
            "voicing_cue_weight",
            |p| &mut p.voicing_cue_weight,
            0.0..=5.0,
            "",
        ),
        ("band_limit_db", |p| &mut p.band_limit_db, 0.0..=60.0, " dB"),
        (
            "pause_band_limit_db",
            |p| &mut p.pause_band_limit_db,
            -60.0..=60.0,
            " dB",
        ),
        (
            "band_limited_floor_db",
            |p| &mut p.band_limited_floor_db,
            0.0..=120.0,
            " dB",
        ),
        (
            "band_limited_bias",
            |p| &mut p.band_limited_bias,
            -5.0..=5.0,
            "",
        ),
        ("noisy_snr_db", |p| &mut p.noisy_snr_db, 0.0..=60.0, " dB"),
        (
            "noisy_high_band_db",
            |p| &mut p.noisy_high_band_db,
            0.0..=60.0,
            " dB",
        ),
        (
            "noisy_subtraction",
            |p| &mut p.noisy_subtraction,
            0.0..=1.0,
            "",
        ),
    ]
}

/// Sets parameters from `name=value` pairs (the field names above), for
/// experiments from the command line, and checks the result. The message
/// names the item that is not `NAME=VALUE`, not a number, or unknown, or
/// the parameter out of its range.
pub fn apply_overrides(params: &mut PitchParams, spec: &str) -> Result<(), String> {
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("`{item}` is not NAME=VALUE"))?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("`{item}`: not a finite number"))?;
        let name = name.trim();
        if name == "max_candidates" {
            // A count: a fraction is refused, not rounded.
            if v.fract() != 0.0 || !(1.0..=MAX_CANDIDATES as f64).contains(&v) {
                return Err(RangeError::new(
                    Param::Pitch("max_candidates"),
                    v,
                    format!("a whole number 1..={MAX_CANDIDATES}"),
                )
                .to_string());
            }
            params.max_candidates = v as usize;
            continue;
        }
        let (_, slot, _, _) = fields()
            .into_iter()
            .find(|f| f.0 == name)
            .ok_or_else(|| format!("unknown pitch parameter `{name}`"))?;
        *slot(params) = v;
    }
    params.validate().map_err(|e| e.to_string())
}

/// Most correlation peaks a frame keeps.
pub const MAX_CANDIDATES: usize = 32;

impl PitchParams {
    /// Checks every field's range; the error names the field, its value
    /// and the range.
    pub fn validate(&self) -> Result<(), RangeError> {
        // The accessors take `&mut`; a copy keeps `self` untouched.
        let mut copy = self.clone();
        for (name, slot, range, unit) in fields() {
            check_range(Param::Pitch(name), *slot(&mut copy), range, unit)?;
        }
        check_range(
            Param::Pitch("max_f0_hz"),
            self.max_f0_hz,
            1.5 * self.min_f0_hz..=2000.0,
            " Hz (at least 1.5 × min_f0_hz)",
        )?;
        if !(1..=MAX_CANDIDATES).contains(&self.max_candidates) {
            return Err(RangeError::new(
                Param::Pitch("max_candidates"),
                self.max_candidates,
                format!("1..={MAX_CANDIDATES}"),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_checked_and_counts_are_not_rounded() {
        assert_eq!(PitchParams::default().validate(), Ok(()));
        for spec in [
            "min_f0_hz=10",
            "max_f0_hz=60",
            "frame_rate=0",
            "correlation_window_ms=1",
            "candidate_threshold=1.5",
            "max_candidates=0",
            "max_candidates=2.5",
            "lag_weight=-1",
            "frequency_weight=11",
            "octave_jump_cost=-0.1",
            "voicing_switch_cost=20",
            "voicing_switch_energy=-1",
            "voicing_bias=9",
            "silence_db=-3",
            "reference_percentile=0",
            "noise_floor_percentile=60",
            "silence_floor_db=-1",
            "noise_subtraction=1.5",
            "max_noise_gain=0.5",
            "edge_shift_ms=30",
            "speaker_range_octaves=5",
            "voicing_cue_weight=6",
            "band_limit_db=-1",
            "pause_band_limit_db=61",
            "band_limited_floor_db=130",
            "band_limited_bias=6",
            "noisy_snr_db=70",
            "noisy_high_band_db=-1",
            "noisy_subtraction=2",
        ] {
            let mut p = PitchParams::default();
            let e = apply_overrides(&mut p, spec).unwrap_err();
            let name = spec.split('=').next().unwrap();
            assert!(e.starts_with(name), "{spec}: {e}");
        }
        let mut p = PitchParams::default();
        apply_overrides(&mut p, "max_candidates=8, voicing_bias=0.2").unwrap();
        assert_eq!((p.max_candidates, p.voicing_bias), (8, 0.2));
        assert!(apply_overrides(&mut p, "nonsense=1")
            .unwrap_err()
            .contains("unknown"));
    }
}
