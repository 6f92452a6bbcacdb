//! `headmotion pitch-eval`: the pitch tracker scored on a folder of
//! X.wav + X.f0.csv references (e.g. the Keele database): GPE, VDE, FFE per
//! file, for the tuning and held-out speakers, and the speed.

use super::args;
use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::pitch::{
    read_reference_file, score, voicing, Analyzer, Condition, PitchParams, PitchScores,
    VoicingModel,
};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct PitchEvalArgs {
    /// Folder of X.wav with X.f0.csv (time_s,f0_hz; 0 unvoiced, -1 uncertain).
    pub folder: PathBuf,
    /// File-name prefixes held out from tuning, reported separately
    /// (e.g. f4,f5,m4,m5).
    #[arg(long, value_delimiter = ',', default_value = "f4,f5,m4,m5")]
    pub holdout: Vec<String>,
    /// Tracker overrides, NAME=VALUE,...: min_f0_hz, max_f0_hz,
    /// correlation_window_ms, candidate_threshold, max_candidates,
    /// lag_weight, frequency_weight, octave_jump_cost, voicing_switch_cost,
    /// voicing_switch_energy, voicing_bias, silence_db, reference_percentile,
    /// noise_floor_percentile, silence_floor_db, noise_subtraction,
    /// max_noise_gain, edge_shift_ms, speaker_range_octaves,
    /// voicing_cue_weight (0 = no learned voicing cue), band_limit_db,
    /// pause_band_limit_db, band_limited_floor_db, band_limited_bias,
    /// noisy_snr_db, noisy_high_band_db, noisy_subtraction (the recording
    /// condition's tests and rules; band_limit_db=0 or noisy_snr_db=0 turns
    /// one off).
    #[arg(long, default_value = "", value_parser = args::pitch_params)]
    pub pitch: PitchParams,
    /// Fit the voicing cue afresh instead of using the bundled one: each
    /// tuning file is tracked with a cue fitted on the other tuning files
    /// (leave one file out: one speaker per file in Keele), each held-out
    /// file with one fitted on all tuning files (how the bundled cue is
    /// made).
    #[arg(long)]
    pub cross_validate: bool,
    /// Voicing-cue file to use instead of the bundled one (as written by
    /// `make-voicing`).
    #[arg(long, conflicts_with = "cross_validate")]
    pub voicing: Option<PathBuf>,
}

/// One recording with its reference.
struct Recording {
    stem: String,
    audio: headmotion::audio::Audio,
    reference: Vec<(f64, f64)>,
    held_out: bool,
}

/// One table row: label, frames, GPE, VDE (missed + false), FFE, and the
/// recording condition the tracker judged a file to be in.
fn row(label: &str, s: &PitchScores, condition: Option<&Condition>) {
    let condition = condition.map_or(String::new(), |c| {
        let rules = match (c.band_limited, c.noisy) {
            (false, false) => "clean",
            (true, false) => "band-limited",
            (false, true) => "noisy",
            (true, true) => "band-limited, noisy",
        };
        format!(
            " {rules}: low band {:.1} dB, in pauses {:.1} dB; SNR {:.1} dB, pauses' high band {:.1} dB |",
            c.low_band_db, c.pause_low_band_db, c.snr_db, c.pause_high_band_db
        )
    });
    println!(
        "| {label} | {} | {:.2} | {:.2} ({:.2} + {:.2}) | {:.2} |{condition}",
        s.frames,
        s.gpe(),
        s.vde(),
        s.missed_pct(),
        s.vde() - s.missed_pct(),
        s.ffe()
    );
}

pub fn run(a: PitchEvalArgs) -> Result<(), Failure> {
    let params = &a.pitch;
    let mut wavs: Vec<PathBuf> = std::fs::read_dir(&a.folder)
        .map_err(|e| bad(format!("{}: cannot list: {e}", a.folder.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("wav")))
        .collect();
    wavs.sort();
    if wavs.is_empty() {
        return Err(bad(format!("{}: no .wav files", a.folder.display())));
    }
    let mut recordings = Vec::with_capacity(wavs.len());
    for wav in &wavs {
        let stem = wav
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let reference = read_reference_file(&wav.with_file_name(format!("{stem}.f0.csv")))
            .map_err(bad_input)?;
        let audio = headmotion::audio::read_audio_file(wav).map_err(bad_input)?;
        let held_out = a
            .holdout
            .iter()
            .any(|h| !h.is_empty() && stem.starts_with(h));
        recordings.push(Recording {
            stem,
            audio,
            reference,
            held_out,
        });
    }
    let models = if a.cross_validate {
        Some(cross_validated_models(&recordings, params)?)
    } else if let Some(path) = &a.voicing {
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(format!("{}: cannot read: {e}", path.display())))?;
        let model = VoicingModel::from_json(&text)
            .map_err(|e| bad(format!("{}: not a voicing cue: {e}", path.display())))?;
        Some(vec![model; recordings.len()])
    } else {
        None
    };
    let (mut tuning, mut held, mut all) = (
        PitchScores::default(),
        PitchScores::default(),
        PitchScores::default(),
    );
    let (mut seconds, mut busy) = (0.0, 0.0);
    println!("| file | frames | GPE % | VDE % (missed + false) | FFE % | condition |");
    println!("|---|---|---|---|---|---|");
    for (i, r) in recordings.iter().enumerate() {
        let mut analyzer = Analyzer::new(r.audio.rate, params);
        if let Some(m) = &models {
            analyzer = analyzer.with_voicing(m[i].clone());
        }
        let start = Instant::now();
        analyzer.push(&r.audio.samples);
        let track = analyzer.finish();
        busy += start.elapsed().as_secs_f64();
        seconds += r.audio.duration();
        let s = score(&track.f0_hz, params.frame_rate, &r.reference);
        if r.held_out {
            held.add(&s);
        } else {
            tuning.add(&s);
        }
        all.add(&s);
        row(
            &format!("{}{}", r.stem, if r.held_out { " (held out)" } else { "" }),
            &s,
            Some(&track.condition),
        );
    }
    for (name, s) in [("tuning", tuning), ("held out", held), ("all", all)] {
        if s.frames > 0 {
            row(&format!("**{name}**"), &s, None);
        }
    }
    println!(
        "speed: {seconds:.1} s of audio tracked in {busy:.3} s on one thread ({:.0}x real time)",
        seconds / busy.max(1e-9)
    );
    Ok(())
}

/// The voicing cue for each recording under `--cross-validate`: fitted on
/// the tuning recordings other than itself (all of them for a held-out one).
fn cross_validated_models(
    recordings: &[Recording],
    params: &PitchParams,
) -> Result<Vec<VoicingModel>, Failure> {
    let rows: Vec<Option<_>> = recordings
        .iter()
        .map(|r| (!r.held_out).then(|| voicing::recording_rows(&r.audio, &r.reference, params)))
        .collect();
    if rows.iter().flatten().count() < 2 {
        return Err(bad(
            "--cross-validate needs at least two recordings outside --holdout".to_string(),
        ));
    }
    Ok((0..recordings.len())
        .map(|i| {
            let (mut x, mut y, mut names) = (Vec::new(), Vec::new(), Vec::new());
            for (k, r) in rows.iter().enumerate() {
                if let (Some((rx, ry)), true) = (r, k != i) {
                    x.extend_from_slice(rx);
                    y.extend_from_slice(ry);
                    names.push(format!("{}.wav", recordings[k].stem));
                }
            }
            VoicingModel::fit(&x, &y, names)
        })
        .collect())
}
