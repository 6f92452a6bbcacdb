//! Mouth figures: the face's mouth predicted from the audio alone against
//! captured mouths. Every take with a jaw gives a jaw row (BEAT2: the jaw
//! joint's rotation about X; Live Link Face: `JawOpen`); a Live Link Face
//! take also gives `MouthClose`, `MouthFunnel`, `MouthPucker` and
//! `MouthSmile` (left and right averaged) rows. Each row has Pearson r of
//! the lip sync (phones recognised in the audio, no transcript) at lag 0
//! and at the best lag within ±100 ms, beside two baselines: the older
//! loudness-driven mouth, and the loudness (energy in dB) itself.

use super::Take;
use crate::face::animate::{animate, FaceParams};
use crate::face::mouth::MouthDriver;
use crate::phones::{DecodeParams, Recogniser};
use crate::shapes::Shape;
use crate::stats::pearson;

/// One captured curve against its prediction.
#[derive(Clone, Debug, PartialEq)]
pub struct MouthRow {
    pub take: String,
    /// The captured curve (`jaw`, `JawOpen`, `MouthClose`, …).
    pub curve: String,
    /// The lip sync's weight it is compared with.
    pub predicted_by: String,
    /// r at lag 0.
    pub r: f64,
    /// Best r within ±100 ms, and that lag in ms (positive: the captured
    /// curve follows the prediction).
    pub r_best: f64,
    pub lag_ms: f64,
    /// r of the loudness-driven mouth's weight, lag 0.
    pub r_loudness_mouth: f64,
    /// r of the energy (dB) itself, lag 0.
    pub r_energy: f64,
}

/// The Live Link curves compared, with the weights that predict them.
const LIVE_LINK: [(&str, &[&str], &[Shape]); 5] = [
    ("JawOpen", &["JawOpen"], &[Shape::JawDrop]),
    ("MouthClose", &["MouthClose"], &[Shape::LipPressor]),
    ("MouthFunnel", &["MouthFunnel"], &[Shape::LipFunneler]),
    ("MouthPucker", &["MouthPucker"], &[Shape::LipPucker]),
    (
        "MouthSmile",
        &["MouthSmileLeft", "MouthSmileRight"],
        &[Shape::LipCornerPullerL, Shape::LipCornerPullerR],
    ),
];

/// A captured curve per feature frame: its name, values, and the weights
/// that predict it.
type CapturedCurve = (&'static str, Vec<f64>, &'static [Shape]);

/// The [`LIVE_LINK`] curves of a Live Link Face CSV (each the mean of its
/// columns), resampled to the take's feature frames (sample i at i / 60 s),
/// read in one pass; `None` when the file is not such a CSV. A curve whose
/// columns are missing is left out.
fn live_link_curves(
    path: &std::path::Path,
    frames: usize,
    rate: f64,
) -> Option<Vec<CapturedCurve>> {
    let mut reader = csv::Reader::from_path(path).ok()?;
    let headers = reader.headers().ok()?.clone();
    headers.iter().position(|h| h == "JawOpen")?;
    let wanted: Vec<(usize, Vec<usize>)> = LIVE_LINK
        .iter()
        .enumerate()
        .filter_map(|(k, (_, columns, _))| {
            let idx: Option<Vec<usize>> = columns
                .iter()
                .map(|c| headers.iter().position(|h| h == *c))
                .collect();
            Some((k, idx?))
        })
        .collect();
    let mut samples = vec![Vec::new(); wanted.len()];
    for rec in reader.records() {
        let rec = rec.ok()?;
        for ((_, idx), out) in wanted.iter().zip(samples.iter_mut()) {
            let sum: f64 = idx
                .iter()
                .map(|i| {
                    rec.get(*i)
                        .and_then(|s| s.trim().parse::<f64>().ok())
                        .unwrap_or(0.0)
                })
                .sum();
            out.push(sum / idx.len() as f64);
        }
    }
    if samples.first().is_none_or(|s| s.len() < 2) {
        return None;
    }
    const LIVE_LINK_FPS: f64 = 60.0;
    let resample = |s: &[f64]| -> Vec<f64> {
        (0..frames)
            .map(|j| {
                let x = j as f64 / rate * LIVE_LINK_FPS;
                let i = (x.floor() as usize).min(s.len() - 2);
                let f = (x - i as f64).clamp(0.0, 1.0);
                s[i] * (1.0 - f) + s[i + 1] * f
            })
            .collect()
    };
    Some(
        wanted
            .iter()
            .zip(&samples)
            .map(|((k, _), s)| (LIVE_LINK[*k].0, resample(s), LIVE_LINK[*k].2))
            .collect(),
    )
}

/// The phone recogniser's cepstra of a take's audio (corpus prosody is
/// analysed without them).
fn take_cepstra(t: &Take) -> Option<Vec<[f32; crate::phones::frontend::CEPSTRA]>> {
    let audio = crate::audio::read_audio_file(&t.audio_path).ok()?;
    let audio = crate::audio::resample(&audio, crate::phones::frontend::RATE);
    Some(crate::phones::frontend::cepstra(&audio.samples))
}

/// Sum of the named weights per frame.
fn weight_curve(weights: &[[f32; crate::shapes::SHAPE_COUNT]], shapes: &[Shape]) -> Vec<f64> {
    weights
        .iter()
        .map(|w| shapes.iter().map(|s| w[*s] as f64).sum::<f64>() / shapes.len().max(1) as f64)
        .collect()
}

/// Best r of `predicted` shifted by up to ±`reach` frames against `real`,
/// and the shift (positive: `real` later).
fn best_lag(predicted: &[f64], real: &[f64], reach: usize) -> (f64, isize) {
    let n = predicted.len().min(real.len());
    let mut best = (f64::NEG_INFINITY, 0isize);
    for lag in -(reach as isize)..=reach as isize {
        let (p, r) = if lag >= 0 {
            let l = lag as usize;
            (&predicted[..n - l.min(n)], &real[l.min(n)..n])
        } else {
            let l = (-lag) as usize;
            (&predicted[l.min(n)..n], &real[..n - l.min(n)])
        };
        let v = pearson(p, r);
        if v > best.0 {
            best = (v, lag);
        }
    }
    best
}

/// The mouth rows of every take with mouth truth.
pub fn mouth_rows(takes: &[Take]) -> Vec<MouthRow> {
    let Ok(recogniser) = Recogniser::bundled() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for t in takes {
        let rate = t.prosody.frame_rate;
        let frames = t.prosody.len();
        let live_link = live_link_curves(&t.audio_path.with_extension("csv"), frames, rate);
        if t.jaw.is_none() && live_link.is_none() {
            continue;
        }
        let Some(cepstra) = take_cepstra(t) else {
            continue;
        };
        let loudness_face = animate(&t.prosody, &FaceParams::default());
        let mut with_phones = t.prosody.clone();
        with_phones.phones = recogniser
            .recognise(&cepstra, None, &DecodeParams::default())
            .segments;
        let lip_sync = FaceParams {
            mouth: MouthDriver::Phones,
            ..Default::default()
        };
        let face = animate(&with_phones, &lip_sync);
        let energy: Vec<f64> = t.prosody.energy_db.iter().map(|v| *v as f64).collect();
        let reach = (0.1 * rate).round() as usize;
        let mut row = |curve: &str, real: Vec<f64>, names: &[Shape]| {
            let predicted = weight_curve(&face.weights, names);
            let (r_best, lag) = best_lag(&predicted, &real, reach);
            out.push(MouthRow {
                take: format!("{}/{}", t.source, t.name),
                curve: curve.to_string(),
                predicted_by: names.iter().map(|s| s.name()).collect::<Vec<_>>().join("+"),
                r: pearson(&predicted, &real),
                r_best,
                lag_ms: lag as f64 / rate * 1000.0,
                r_loudness_mouth: pearson(&weight_curve(&loudness_face.weights, names), &real),
                r_energy: pearson(&energy, &real),
            });
        };
        if let Some(curves) = live_link {
            for (curve, real, names) in curves {
                row(curve, real, names);
            }
        } else if let Some(jaw) = &t.jaw {
            row(
                "jaw",
                jaw.iter().map(|v| *v as f64).collect(),
                &[Shape::JawDrop],
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_best_lag_finds_a_known_delay() {
        let x: Vec<f64> = (0..600)
            .map(|i| ((i as f64) * 0.07).sin() + ((i as f64) * 0.013).cos())
            .collect();
        // The real curve is the prediction delayed by 5 frames.
        let real: Vec<f64> = (0..600).map(|i| x[i.max(5) - 5]).collect();
        let (r, lag) = best_lag(&x, &real, 12);
        assert_eq!(lag, 5);
        assert!(r > 0.999, "{r}");
    }
}
