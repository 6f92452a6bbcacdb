//! Features, pitch scores, corpora, training and synthesis, through the
//! library and the command line. Tests that need `../shared/data` skip with
//! a message when it is absent.

mod common;

use common::{bin, scratch};
use headmotion::corpus::{load_corpus, CorpusOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn shared(sub: &str) -> Option<PathBuf> {
    common::shared_data(sub)
}

/// A speech-like signal: harmonic "syllables" of rising and falling pitch
/// with pauses, at `rate`.
fn write_voice(path: &Path, seconds: f64, rate: u32) {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).unwrap();
    let mut phase = 0.0f64;
    for i in 0..(seconds * rate as f64) as usize {
        let t = i as f64 / rate as f64;
        let syllable = (t * 4.0).fract();
        let word = (t / 2.0).fract() < 0.8; // 0.4 s pauses every 2 s
        let f0 = 140.0 + 40.0 * (t * 1.3).sin();
        phase += std::f64::consts::TAU * f0 / rate as f64;
        let amp = if word && syllable < 0.7 {
            (syllable / 0.7 * std::f64::consts::PI).sin()
        } else {
            0.0
        };
        let v: f64 = (1..=6).map(|h| (h as f64 * phase).sin() / h as f64).sum();
        w.write_sample((0.25 * amp * v * 32767.0) as i16).unwrap();
    }
    w.finalize().unwrap();
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin()).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn features_csv_has_one_row_per_frame_and_the_tracked_pitch() {
    let dir = scratch("features");
    let wav = dir.join("voice.wav");
    write_voice(&wav, 2.0, 22_050);
    let csv = dir.join("f.csv");
    let (code, _, err) = run(&[
        "features",
        wav.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("time_s,f0_hz,energy_db,"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 241); // frames at 0, 1/120, ..., 2 s
    for (j, r) in rows.iter().enumerate() {
        assert!((r[0] - j as f64 / 120.0).abs() < 1e-4);
    }
    // Voiced frames in the loud middle of a syllable carry the synthetic
    // pitch (within 3 %); pauses are unvoiced.
    let mut voiced = 0;
    for r in &rows {
        let t = r[0];
        let truth = 140.0 + 40.0 * (t * 1.3).sin();
        let syllable = (t * 4.0).fract();
        let loud = (t / 2.0).fract() < 0.8 && (0.15..0.55).contains(&syllable);
        if r[1] > 0.0 && loud {
            voiced += 1;
            assert!(
                (r[1] - truth).abs() < 0.03 * truth,
                "t {t}: {} vs {truth}",
                r[1]
            );
        }
        if (t / 2.0).fract() > 0.85 && (t / 2.0).fract() < 0.95 {
            assert_eq!(r[1], 0.0, "pause at {t} voiced");
        }
    }
    assert!(voiced > 60, "{voiced} of about 77 loud frames voiced");
    // `-o -` writes the same to standard output.
    let (code, stdout, _) = run(&["features", wav.to_str().unwrap(), "-o", "-"]);
    assert_eq!(code, 0);
    assert_eq!(stdout, text);
}

/// GPE and FFE of the table row that starts with `label`.
fn gpe_ffe(table: &str, label: &str) -> (f64, f64) {
    let line = table.lines().find(|l| l.starts_with(label)).unwrap();
    let cells: Vec<&str> = line.split('|').map(str::trim).collect();
    (cells[3].parse().unwrap(), cells[5].parse().unwrap())
}

#[test]
fn keele_scores_stay_at_their_measured_level() {
    let Some(keele) = shared("keele") else { return };
    let (code, out, err) = run(&["pitch-eval", keele.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // The targets (FFE <= 5 %, GPE <= 1.5 %) on the tuning and the held-out
    // speakers, and a guard around the measured 1.07 % / 4.64 % overall.
    for label in ["| **tuning**", "| **held out**"] {
        let (gpe, ffe) = gpe_ffe(&out, label);
        assert!(
            gpe <= 1.5 && ffe <= 5.0,
            "{label}: GPE {gpe} %, FFE {ffe} %"
        );
    }
    let (gpe, ffe) = gpe_ffe(&out, "| **all**");
    assert!(gpe < 1.2, "GPE {gpe} %");
    assert!(ffe < 4.8, "FFE {ffe} %");
    // Without the voicing cue the tracker is the correlation-only one, and
    // worse where the cue helps most (held out: 5.42 %).
    let (code, out, err) = run(&[
        "pitch-eval",
        keele.to_str().unwrap(),
        "--pitch",
        "voicing_cue_weight=0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(gpe_ffe(&out, "| **held out**").1 > 5.2, "{out}");
}

#[test]
fn bundled_voicing_cue_is_reproduced_by_make_voicing() {
    let Some(keele) = shared("keele") else { return };
    let out = scratch("voicing").join("voicing.json");
    let status = Command::new(env!("CARGO_BIN_EXE_make-voicing"))
        .args([keele.as_os_str(), out.as_os_str()])
        .status()
        .unwrap();
    assert!(status.success());
    assert!(
        std::fs::read(&out).unwrap()
            == std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/voicing.json"))
                .unwrap(),
        "assets/voicing.json differs: run make-voicing"
    );
}

#[test]
fn shared_corpus_loads_every_take_relative_to_its_mean() {
    let Some(data) = shared("headmotion") else {
        return;
    };
    let takes = load_corpus(&[data], &CorpusOptions::default()).unwrap();
    assert_eq!(takes.len(), 12);
    let mut sources: Vec<&str> = takes.iter().map(|t| t.source.as_str()).collect();
    sources.dedup();
    assert_eq!(sources, ["beat2", "livelinkface", "styletalk"]);
    for t in &takes {
        assert_eq!(t.poses.len(), t.prosody.len(), "{}", t.name);
        let n = t.poses.len() as f32;
        let mean_yaw: f32 = t.poses.iter().map(|p| p.yaw).sum::<f32>() / n;
        let mean_pitch: f32 = t.poses.iter().map(|p| p.pitch).sum::<f32>() / n;
        assert!(
            mean_yaw.abs() < 1.0 && mean_pitch.abs() < 1.0,
            "{}: {mean_pitch} {mean_yaw}",
            t.name
        );
        assert_eq!(t.utterances.first().unwrap().start, 0);
        assert_eq!(t.utterances.last().unwrap().end, t.frames());
        // Speech is voiced a fair share of the time.
        let voiced = t.prosody.voiced_fraction();
        assert!((0.2..0.9).contains(&voiced), "{}: voiced {voiced}", t.name);
    }
    // BEAT2 has its jaw; the Live Link take its JawOpen.
    assert!(takes.iter().filter(|t| t.jaw.is_some()).count() == 2);
}

#[test]
fn bundled_model_is_reproduced_by_its_documented_command() {
    let Some(data) = shared("headmotion") else {
        return;
    };
    let dir = scratch("bundled-model");
    let out = dir.join("model.json");
    // The arguments of scripts/train-bundled.sh.
    let (code, _, err) = run(&[
        "train",
        data.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--clusters",
        "16",
        "--states",
        "3",
        "--mixtures",
        "2",
        "--topology",
        "lr",
        "--method",
        "units",
        "--keyframe-rate",
        "6",
        "--noise",
        "0.2",
        "--define-style",
        "calm=livelinkface,styletalk/KristiNoem,styletalk/andrew,styletalk/feifeili_clip3",
        "--define-style",
        "lively=beat2,styletalk/Obama,styletalk/reagan,styletalk/feifeili_clip1,styletalk/feifeili_clip2",
    ]);
    assert_eq!(code, 0, "{err}");
    let fresh = std::fs::read_to_string(out).unwrap();
    let bundled =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/model.json"))
            .unwrap();
    assert!(
        fresh == bundled,
        "assets/model.json is stale: run scripts/train-bundled.sh"
    );
}

#[test]
fn synth_is_deterministic_and_honours_fps_and_seed() {
    let dir = scratch("synth");
    let wav = dir.join("voice.wav");
    write_voice(&wav, 5.0, 16_000);
    let w = wav.to_str().unwrap();
    let a = dir.join("a.csv");
    let b = dir.join("b.csv");
    for p in [&a, &b] {
        let (code, _, err) = run(&["synth", w, "-o", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    let ta = std::fs::read_to_string(&a).unwrap();
    assert_eq!(ta, std::fs::read_to_string(&b).unwrap());
    assert!(ta.starts_with("time_s,pitch_deg,yaw_deg,roll_deg,AU1_InnerBrowRaiser_L,"));
    assert_eq!(ta.lines().count(), 1 + 601);
    // The head moves, within plausible angles.
    let rows: Vec<Vec<f64>> = ta
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let range = |c: usize| {
        let v: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(
        range(1) + range(2) + range(3) > 1.0,
        "the head does not move"
    );
    assert!(rows.iter().all(|r| r[1..].iter().all(|v| v.abs() < 45.0)));
    let (code, out30, _) = run(&["synth", w, "-o", "-", "--fps", "30"]);
    assert_eq!(code, 0);
    assert_eq!(out30.lines().count(), 1 + 151);
    // The seed chooses the motion units; the same seed repeats.
    let units = |seed: &str| run(&["synth", w, "-o", "-", "--seed", seed]).1;
    assert_eq!(units("3"), units("3"));
    assert_ne!(units("3"), units("4"));
    // The paper's method: with noise, the seed matters.
    let noisy = |seed: &str| {
        run(&[
            "synth", w, "-o", "-", "--method", "paper", "--noise", "0.5", "--seed", seed,
        ])
        .1
    };
    assert_eq!(noisy("3"), noisy("3"));
    assert_ne!(noisy("3"), noisy("4"));
    assert_ne!(noisy("3"), units("3"));
}

/// Per-axis standard deviation (pitch, yaw, roll) of a synthesized CSV.
fn csv_spread(csv: &str) -> [f64; 3] {
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(4).map(|v| v.parse().unwrap()).collect())
        .collect();
    let n = rows.len() as f64;
    std::array::from_fn(|a| {
        let m = rows.iter().map(|r| r[a + 1]).sum::<f64>() / n;
        (rows.iter().map(|r| (r[a + 1] - m).powi(2)).sum::<f64>() / n).sqrt()
    })
}

#[test]
fn styles_move_the_head_differently_and_bad_choices_are_refused() {
    let dir = scratch("styles");
    let wav = dir.join("voice.wav");
    write_voice(&wav, 20.0, 16_000);
    let w = wav.to_str().unwrap();
    let spread = |style: &str| {
        let (code, out, err) = run(&["synth", w, "-o", "-", "--style", style]);
        assert_eq!(code, 0, "{err}");
        let s = csv_spread(&out);
        s.iter().map(|v| v * v).sum::<f64>().sqrt()
    };
    let (calm, lively) = (spread("calm"), spread("lively"));
    assert!(
        lively > 1.3 * calm,
        "lively {lively:.2}° is not livelier than calm {calm:.2}°"
    );
    one_line_error(
        &["synth", w, "-o", "-", "--style", "sleepy"],
        "--style sleepy: the model's styles are calm, lively",
    );
    one_line_error(
        &[
            "synth", w, "-o", "-", "--style", "calm", "--method", "paper",
        ],
        "--method paper does not use",
    );
    let (code, out, _) = run(&["info", "--model"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("synthesis: method units") && out.contains("style calm: spread"),
        "{out}"
    );
    // The capture calibration and the nod layer, per style.
    assert!(
        out.contains("capture video: ")
            && out.contains("nods found in optical capture: ")
            && out.contains("nods added, style calm: ")
            && out.contains("nods added, style lively: "),
        "{out}"
    );
    // A model file from before the motion library: the paper's method,
    // and no units or styles.
    let bundled =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/model.json"))
            .unwrap();
    let mut old: serde_json::Value = serde_json::from_str(&bundled).unwrap();
    old["synthesis"].as_object_mut().unwrap().remove("method");
    old.as_object_mut().unwrap().remove("library");
    let old_path = dir.join("old.json");
    write(&old_path, &old.to_string());
    let o = old_path.to_str().unwrap();
    let (code, _, err) = run(&["synth", w, "-o", "-", "--model", o]);
    assert_eq!(code, 0, "{err}");
    one_line_error(
        &["synth", w, "-o", "-", "--model", o, "--method", "units"],
        "this model has no motion library",
    );
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
}

fn one_line_error(args: &[&str], needle: &str) {
    let (code, _, err) = run(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected `{needle}` in {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_corpora_and_models_are_clear_errors() {
    let dir = scratch("bad-corpora");
    let out = dir.join("model.json");
    let track = "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n1,1,2,3\n2,0,0,0\n";
    let bvh = "HIERARCHY\nROOT head\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Qrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
    // (corpus, seconds of WAV or none, motion file and text or none, extra
    // arguments, expected words).
    type Case<'a> = (
        &'a str,
        Option<f64>,
        Option<(&'a str, &'a str)>,
        &'a [&'a str],
        &'a str,
    );
    let cases: &[Case] = &[
        (
            "no-motion",
            Some(2.0),
            None,
            &[],
            "take.wav: no motion file",
        ),
        (
            "no-wav",
            None,
            Some(("take.csv", track)),
            &[],
            "take.wav is missing",
        ),
        (
            "mismatch",
            Some(2.0),
            Some((
                "take.csv",
                "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n30,1,1,1\n",
            )),
            &[],
            "not the same take",
        ),
        (
            "nan",
            Some(2.0),
            Some((
                "take.csv",
                "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n1,nan,0,0\n2,0,0,0\n",
            )),
            &[],
            "take.csv",
        ),
        (
            "bvh",
            Some(1.0),
            Some(("take.bvh", bvh)),
            &[],
            "unknown channel `Qrotation`",
        ),
        (
            "small",
            Some(2.0),
            Some(("take.csv", track)),
            &[],
            "too few",
        ),
        (
            "clusters",
            Some(2.0),
            Some(("take.csv", track)),
            &["--clusters", "100"],
            "--clusters 100: expected 2..=64",
        ),
        (
            "style-prefix",
            Some(2.0),
            Some(("take.csv", track)),
            &["--define-style", "calm=nobody"],
            "--define-style calm=nobody: no take is `nobody`",
        ),
        (
            "style-form",
            Some(2.0),
            Some(("take.csv", track)),
            &["--define-style", "calm"],
            "expected NAME=TAKE[,TAKE...]",
        ),
        (
            "style-twice",
            Some(2.0),
            Some(("take.csv", track)),
            &[
                "--define-style",
                "a=style-twice",
                "--define-style",
                "a=style-twice",
            ],
            "a style of that name is defined already",
        ),
    ];
    for (name, wav, motion, extra, needle) in cases {
        let corpus = dir.join(name);
        std::fs::create_dir_all(&corpus).unwrap();
        if let Some(seconds) = wav {
            write_voice(&corpus.join("take.wav"), *seconds, 16_000);
        }
        if let Some((file, text)) = motion {
            write(&corpus.join(file), text);
        }
        let mut args = vec![
            "train",
            corpus.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        one_line_error(&args, needle);
        assert!(!out.exists(), "{name}: a model was written");
    }
    // Model files: unknown version, not a model.
    let wav = dir.join("small/take.wav");
    let bundled =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/model.json"))
            .unwrap();
    let v9 = dir.join("v9.json");
    write(
        &v9,
        &bundled.replacen("\"version\": 1", "\"version\": 9", 1),
    );
    one_line_error(
        &[
            "synth",
            wav.to_str().unwrap(),
            "-o",
            "-",
            "--model",
            v9.to_str().unwrap(),
        ],
        "version 9 is not supported",
    );
    let junk = dir.join("junk.json");
    write(&junk, "[1, 2");
    one_line_error(
        &[
            "synth",
            wav.to_str().unwrap(),
            "-o",
            "-",
            "--model",
            junk.to_str().unwrap(),
        ],
        "junk.json: not a JSON model file",
    );
}
