//! Fits the pitch tracker's voicing cue (`assets/voicing.json`) on the six
//! Keele tuning speakers (f1–f3, m1–m3; laryngograph voicing). The other
//! four (f4, f5, m4, m5) are held out and never read here.
//!
//! `make-voicing [KEELE_DIR] [OUT]`, by default `../shared/data/keele` and
//! `assets/voicing.json`.

use anyhow::Context;
use headmotion::pitch::{read_reference_file, voicing, PitchParams, VoicingModel};
use std::path::PathBuf;

/// The tuning speakers' recordings.
const TUNING: [&str; 6] = [
    "f1nw0000", "f2nw0000", "f3nw0000", "m1nw0000", "m2nw0000", "m3nw0000",
];

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "../shared/data/keele".into()));
    let out = PathBuf::from(args.next().unwrap_or_else(|| "assets/voicing.json".into()));
    let params = PitchParams::default();
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for stem in TUNING {
        let wav = dir.join(format!("{stem}.wav"));
        let csv = dir.join(format!("{stem}.f0.csv"));
        let audio = headmotion::audio::read_audio_file(&wav)?;
        let reference = read_reference_file(&csv)?;
        let (rows, labels) = voicing::recording_rows(&audio, &reference, &params);
        x.extend(rows);
        y.extend(labels);
    }
    let trained_on = TUNING.iter().map(|s| format!("{s}.wav")).collect();
    let model = VoicingModel::fit(&x, &y, trained_on);
    headmotion::sink::atomic::write_atomic(&out, model.to_json().as_bytes())
        .with_context(|| format!("{}", out.display()))?;
    eprintln!("{}: fitted on {} frames", out.display(), y.len());
    Ok(())
}
