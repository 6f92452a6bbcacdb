//! Fits the pitch tracker's voicing cue (`assets/voicing.json`) on the six
//! Keele tuning speakers (f1–f3, m1–m3; laryngograph voicing). The other
//! four (f4, f5, m4, m5) are held out and never read here.
//!
//! `make-voicing [KEELE_DIR] [OUT] [--pitch NAME=VALUE,...] [--also DIR]...`,
//! by default `../shared/data/keele` and `assets/voicing.json` with the
//! tracker's default parameters. `--pitch` fits the cue for other tracker
//! settings (experiments); each `--also DIR` adds the tuning speakers'
//! recordings of another folder with the same names (e.g. filtered copies
//! from `scripts/pitch-conditions.sh`).

use anyhow::{bail, Context};
use headmotion::pitch::{apply_overrides, read_reference_file, voicing, PitchParams, VoicingModel};
use std::path::PathBuf;

/// The tuning speakers' recordings.
const TUNING: [&str; 6] = [
    "f1nw0000", "f2nw0000", "f3nw0000", "m1nw0000", "m2nw0000", "m3nw0000",
];

fn main() -> anyhow::Result<()> {
    let mut positional = Vec::new();
    let mut params = PitchParams::default();
    let mut also = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--pitch" => {
                let spec = args.next().context("--pitch needs NAME=VALUE,...")?;
                apply_overrides(&mut params, &spec).map_err(|e| anyhow::anyhow!("--pitch: {e}"))?;
            }
            "--also" => also.push(PathBuf::from(args.next().context("--also needs a folder")?)),
            _ if arg.starts_with("--") => bail!("unknown option {arg}"),
            _ => positional.push(arg),
        }
    }
    if positional.len() > 2 {
        bail!(
            "expected at most KEELE_DIR and OUT, got {}",
            positional.len()
        );
    }
    let mut positional = positional.into_iter();
    let dir = PathBuf::from(
        positional
            .next()
            .unwrap_or_else(|| "../shared/data/keele".into()),
    );
    let out = PathBuf::from(
        positional
            .next()
            .unwrap_or_else(|| "assets/voicing.json".into()),
    );
    let (mut x, mut y) = (Vec::new(), Vec::new());
    let mut trained_on = Vec::new();
    for folder in std::iter::once(&dir).chain(&also) {
        for stem in TUNING {
            let wav = folder.join(format!("{stem}.wav"));
            let csv = folder.join(format!("{stem}.f0.csv"));
            let audio = headmotion::audio::read_audio_file(&wav)?;
            let reference = read_reference_file(&csv)?;
            let (rows, labels) = voicing::recording_rows(&audio, &reference, &params);
            x.extend(rows);
            y.extend(labels);
            trained_on.push(if folder == &dir {
                format!("{stem}.wav")
            } else {
                format!("{}/{stem}.wav", folder.display())
            });
        }
    }
    let model = VoicingModel::fit(&x, &y, trained_on);
    headmotion::sink::atomic::write_atomic(&out, model.to_json().as_bytes())
        .with_context(|| format!("{}", out.display()))?;
    eprintln!("{}: fitted on {} frames", out.display(), y.len());
    Ok(())
}
