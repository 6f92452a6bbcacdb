//! Lip sync end to end: the visemes command's Rhubarb files, transcript
//! errors, lips that close in the pixels, the scores on word-timed
//! synthetic speech (needs espeak-ng) and on transcribed natural speech
//! (needs `../shared/data/keele`), and the bundled phone files rebuilt from
//! the Sphinx model (needs `pocketsphinx-en-us`). Tests whose tool or data
//! is missing say so and pass.

mod common;

use common::run;
use headmotion::face::animate::{animate, FaceParams};
use headmotion::face::mouth::MouthDriver;
use headmotion::phones::{Phone, PhoneSegment};
use headmotion::prosody::Prosody;
use headmotion::shapes::SHAPE_NAMES;
use std::path::Path;
use std::process::Output;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn visemes_writes_rhubarb_tsv_and_json() {
    let dir = common::scratch("visemes");
    let tsv = ok(&run(&["visemes", "assets/sample.wav", "-o", "-"]));
    let mut last = -1.0;
    let rows: Vec<(f64, String)> = tsv
        .lines()
        .map(|l| {
            let (t, s) = l.split_once('\t').expect("START<TAB>SHAPE");
            (t.parse::<f64>().unwrap(), s.to_string())
        })
        .collect();
    assert!(rows.len() > 10, "{tsv}");
    for (t, s) in &rows {
        assert!(*t > last, "times must rise: {tsv}");
        last = *t;
        assert!("ABCDEFGHX".contains(s.as_str()) && s.len() == 1, "{s}");
    }
    assert_eq!(rows.last().unwrap().1, "X", "ends at rest");
    assert!(rows.iter().any(|r| r.1 == "A"), "some closed mouths");
    let json_path = dir.join("cues.json");
    ok(&run(&[
        "visemes",
        "assets/sample.wav",
        "-o",
        json_path.to_str().unwrap(),
        "--phones",
    ]));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let duration = doc["metadata"]["duration"].as_f64().unwrap();
    assert!((duration - 7.1).abs() < 0.2, "{duration}");
    let cues = doc["mouthCues"].as_array().unwrap();
    for w in cues.windows(2) {
        assert_eq!(w[0]["end"], w[1]["start"], "cues are contiguous");
        assert_ne!(w[0]["value"], w[1]["value"], "equal neighbours merge");
    }
    assert!(!doc["phones"].as_array().unwrap().is_empty());
}

/// Writes `seconds` of a held 220 Hz organ-like chord at 16 kHz.
fn write_held_chord(path: &Path, seconds: f64) {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 16_000,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).unwrap();
    for i in 0..(seconds * 16_000.0) as usize {
        let t = i as f64 / 16_000.0;
        let v: f64 = [220.0, 277.2, 329.6]
            .iter()
            .map(|f| (std::f64::consts::TAU * f * t).sin())
            .sum();
        w.write_sample((v * 6000.0) as i16).unwrap();
    }
    w.finalize().unwrap();
}

#[test]
fn music_falls_back_to_the_loudness_mouth_with_a_warning() {
    let dir = common::scratch("not-speech");
    let chord = dir.join("chord.wav");
    write_held_chord(&chord, 4.0);
    let out = run(&["visemes", chord.to_str().unwrap(), "-o", "-"]);
    let tsv = ok(&out);
    let warning = stderr(&out);
    assert_eq!(warning.lines().count(), 1, "{warning}");
    assert!(
        warning.contains("chord.wav")
            && warning.contains("not speech")
            && warning.contains("loudness"),
        "{warning}"
    );
    // The held chord opens the mouth by its loudness: one open shape, then rest.
    let shapes: Vec<&str> = tsv.lines().map(|l| l.split('\t').nth(1).unwrap()).collect();
    assert!(shapes.iter().any(|s| "BCD".contains(s)), "{tsv}");
    assert!(
        !shapes.contains(&"A"),
        "no closed-lip consonants in music: {tsv}"
    );
    // synth says the same and still writes its track.
    let track = dir.join("chord.csv");
    let out = run(&[
        "synth",
        chord.to_str().unwrap(),
        "-o",
        track.to_str().unwrap(),
    ]);
    ok(&out);
    assert!(stderr(&out).contains("not speech"), "{}", stderr(&out));
    assert!(track.exists());
    // Speech passes without a word.
    let out = run(&["visemes", "assets/sample.wav", "-o", "-"]);
    ok(&out);
    assert_eq!(stderr(&out), "");
}

#[test]
fn bad_transcripts_are_one_line_errors() {
    let dir = common::scratch("bad-text");
    let empty = dir.join("empty.txt");
    std::fs::write(&empty, " \n ,.; \n").unwrap();
    let latin1 = dir.join("latin1.txt");
    std::fs::write(&latin1, b"caf\xe9 au lait").unwrap();
    let out = dir.join("o.csv");
    let out = out.to_str().unwrap();
    for (text, needle) in [
        (empty.to_str().unwrap(), "no words"),
        (latin1.to_str().unwrap(), "not UTF-8"),
        ("/nonexistent/t.txt", "t.txt"),
    ] {
        for cmd in ["synth", "visemes"] {
            let o = run(&[cmd, "assets/sample.wav", "--text", text, "-o", out]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd} {text}: {err}");
            assert_eq!(err.lines().count(), 1, "{err}");
            assert!(err.contains(needle) && err.contains(".txt"), "{err}");
        }
    }
    let o = run(&[
        "synth",
        "assets/sample.wav",
        "--text",
        "tests/data/northwind.txt",
        "--lip-sync",
        "loudness",
        "-o",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A transcript of other words: a warning, and the phones heard.
    let o = run(&[
        "synth",
        "assets/sample.wav",
        "--text",
        "tests/data/northwind.txt",
        "-o",
        out,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("does not fit the audio"),
        "{}",
        stderr(&o)
    );
}

/// Pixels of the mouth box (face framing, 256²) that show the inside of
/// an open mouth: the teeth (every channel over 175) or the dark behind
/// them (luma under 30); closed lips have almost none.
fn mouth_interior_pixels(png: &Path) -> usize {
    let img = image::open(png).unwrap().to_rgb8();
    let mut n = 0;
    for y in 185..235 {
        for x in 88..168 {
            // The inside of the mouth: the dark behind the teeth, or the
            // teeth (shaded ivory: every channel over 130, within 45 of
            // each other), as tests/stills.rs counts it.
            let p = img.get_pixel(x, y);
            let (lo, hi) = (*p.0.iter().min().unwrap(), *p.0.iter().max().unwrap());
            let dark = p[0] < 60 && p[1] < 35;
            let teeth = lo > 130 && hi - lo < 45;
            n += (dark || teeth) as usize;
        }
    }
    n
}

#[test]
fn lips_together_weights_show_closed_lips() {
    if !common::gpu_available() {
        return;
    }
    // "ma ma": the lip sync's weights in the M and in the vowel.
    let seg = PhoneSegment::new;
    let n = 120;
    let prosody = Prosody {
        frame_rate: 120.0,
        f0_hz: vec![120.0; n],
        energy_db: vec![-20.0; n],
        phones: vec![
            seg(Phone::Sil, 0.0, 0.2),
            seg(Phone::M, 0.2, 0.28),
            seg(Phone::Aa, 0.28, 0.5),
            seg(Phone::M, 0.5, 0.58),
            seg(Phone::Aa, 0.58, 0.8),
            seg(Phone::Sil, 0.8, 1.0),
        ],
        ..Default::default()
    };
    let params = FaceParams {
        mouth: MouthDriver::Phones,
        ..Default::default()
    };
    let face = animate(&prosody, &params);
    let dir = common::scratch("lips-pixels");
    let mut dark = Vec::new();
    for (label, frame) in [("m", 29usize), ("aa", 46), ("m2", 65)] {
        let weights: Vec<String> = face.weights[frame]
            .iter()
            .zip(SHAPE_NAMES)
            .filter(|(v, n)| **v > 0.0 && !n.contains("Blink") && !n.contains("Brow"))
            .map(|(v, n)| format!("{n}={v}"))
            .collect();
        let png = dir.join(format!("{label}.png"));
        let o = run(&[
            "still",
            "-o",
            png.to_str().unwrap(),
            "--framing",
            "face",
            "--size",
            "256x256",
            "--weights",
            &weights.join(","),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        dark.push(mouth_interior_pixels(&png));
    }
    assert!(
        dark[0] < 30 && dark[2] < 30,
        "closed lips show the mouth: {dark:?}"
    );
    assert!(dark[1] > 100, "the open vowel shows no mouth: {dark:?}");
}

/// The "all"/"with transcript" row of a lipsync-eval table, as numbers.
fn table_row(out: &str, starts: &str) -> Vec<f64> {
    let line = out
        .lines()
        .find(|l| l.starts_with(starts))
        .unwrap_or_else(|| panic!("no row {starts:?} in {out}"));
    line.split('|')
        .skip(2)
        .filter_map(|c| c.split_whitespace().next()?.parse::<f64>().ok())
        .collect()
}

#[test]
fn word_timed_synthetic_speech_closes_the_lips_at_bilabial_onsets() {
    if !common::tool("espeak-ng", "scripts/setup.sh --test-tools") {
        return;
    }
    let out = ok(&run(&["lipsync-eval", "--espeak"]));
    // The rows over all voices and rates, today's recogniser.
    let with = table_row(&out, "| with transcript |");
    assert!(with[0] >= 90.0, "p/b/m onsets closed: {out}");
    assert!(with[1] <= 25.0, "lips shut inside other words: {out}");
    let without = table_row(&out, "| no transcript |");
    assert!(
        without[0] >= 60.0,
        "p/b/m onsets closed without the text: {out}"
    );
    assert!(without[1] <= 25.0, "{out}");
}

#[test]
fn transcribed_natural_speech_meets_the_closure_targets() {
    let Some(keele) = common::shared_data("keele") else {
        return;
    };
    let out = ok(&run(&[
        "lipsync-eval",
        keele.to_str().unwrap(),
        "--text",
        "tests/data/northwind.txt",
    ]));
    // After the label: seconds, phones, PER, closed without text, with
    // text, vowels shut without text, with text, speed.
    let all = table_row(&out, "| all |");
    assert!(all[3] >= 80.0, "p/b/m closed without the transcript: {out}");
    assert!(all[4] >= 90.0, "p/b/m closed with it: {out}");
    assert!(all[5] <= 20.0 && all[6] <= 20.0, "vowels shut: {out}");
    assert!(all[2] < 75.0, "phone error rate: {out}");
}

#[test]
fn the_bundled_phone_files_rebuild_byte_for_byte() {
    let src = Path::new("/usr/share/pocketsphinx/model/en-us");
    if !common::available(
        "pocketsphinx",
        src.join("en-us/mdef").exists(),
        "pocketsphinx-en-us is not installed (scripts/setup.sh --test-tools)",
    ) {
        return;
    }
    let (model, dict) = headmotion::phones::build_bundled(src).unwrap();
    assert!(
        model == std::fs::read("assets/phones/en-us.bin").unwrap(),
        "phone model differs: run make-phones"
    );
    assert!(
        dict == std::fs::read("assets/phones/cmudict.txt.gz").unwrap(),
        "dictionary differs: run make-phones"
    );
}
