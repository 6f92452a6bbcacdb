//! Expressions on cue from the command line: `--weights` and
//! `--expression` on `synth`, `export`, `render` and `still`, layered on the
//! speech, and their bad values refused with exit code 2.

mod common;

use common::run;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The CSV track as (header, rows of numbers).
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn synth_layers_expressions_and_offsets_on_the_speech() {
    let dir = common::scratch("expr-synth");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sample.wav");
    let plain = dir.join("plain.csv");
    let layered = dir.join("layered.csv");
    let base = ["synth", sample, "--lip-sync", "loudness", "--fps", "30"];
    let o = run(&[&base[..], &["-o", plain.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        &base[..],
        &[
            "-o",
            layered.to_str().unwrap(),
            "--expression",
            "smile:0.8@2-4",
            "--expression",
            "frown@5-",
            "--weights",
            "browInnerUp=0.3,AU4_BrowLowerer_L=0",
        ],
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, plain) = read_csv(&plain);
    let (h2, layered) = read_csv(&layered);
    assert_eq!(h, h2);
    assert_eq!(plain.len(), layered.len());
    let cheek = column(&h, "AU6_CheekRaiser_L");
    let corner = column(&h, "AU12_LipCornerPuller_R");
    let lowerer = column(&h, "AU4_BrowLowerer_R");
    let inner_l = column(&h, "AU1_InnerBrowRaiser_L");
    let jaw = column(&h, "AU26_JawDrop");
    let at = |t: f64| (t * 30.0).round() as usize;
    // The smile: cheeks (AU6) and lip corners (AU12) up inside its span,
    // on top of the speech; nothing of it before or after.
    assert!(layered[at(3.0)][cheek] > 0.5, "{}", layered[at(3.0)][cheek]);
    assert!(layered[at(3.0)][corner] >= (plain[at(3.0)][corner] + 0.6).min(1.0));
    assert_eq!(layered[at(1.0)][cheek], plain[at(1.0)][cheek]);
    assert_eq!(layered[at(4.5)][cheek], plain[at(4.5)][cheek]);
    // The frown holds from 5 s to the end.
    assert!(layered[at(6.5)][lowerer] > 0.75);
    assert_eq!(layered[at(1.0)][lowerer], plain[at(1.0)][lowerer]);
    // The offsets (canonical and ARKit names) on every frame, the speech
    // kept: the jaw is unchanged.
    for (p, l) in plain.iter().zip(&layered) {
        assert!(l[inner_l] >= (p[inner_l] + 0.3).min(1.0) - 1e-3);
        assert_eq!(l[jaw], p[jaw]);
    }
}

#[test]
fn export_carries_a_smile_to_live_link_curves() {
    let dir = common::scratch("expr-export");
    let track = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sample-track.csv");
    let out = dir.join("ll.csv");
    let o = run(&[
        "export",
        "--track",
        track,
        "-o",
        out.to_str().unwrap(),
        "--expression",
        "smile",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let squint = header
        .iter()
        .position(|h| h.eq_ignore_ascii_case("CheekSquintLeft"))
        .expect("CheekSquintLeft column");
    let row: Vec<&str> = text.lines().nth(10).unwrap().split(',').collect();
    let v: f64 = row[squint].parse().unwrap();
    assert!(v > 0.5, "CheekSquintLeft {v}");
}

#[test]
fn bad_cues_exit_2_naming_the_value() {
    let dir = common::scratch("expr-bad");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sample.wav");
    let out = dir.join("out.csv");
    let o = out.to_str().unwrap();
    let frames = dir.join("frames");
    let f = frames.to_str().unwrap();
    let png = dir.join("still.png");
    let p = png.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["synth", sample, "-o", o, "--expression", "grin"],
            "grin",
        ),
        (
            vec!["export", sample, "-o", o, "--expression", "smile:3"],
            "smile:3",
        ),
        (
            vec!["render", sample, "-o", f, "--expression", "smile@4-2"],
            "smile@4-2",
        ),
        (
            vec!["synth", sample, "-o", o, "--weights", "NoSuchShape=1"],
            "NoSuchShape",
        ),
        (
            vec!["export", sample, "-o", o, "--weights", "JawDrop=x"],
            "JawDrop=x",
        ),
        (
            vec!["still", "-o", p, "--expression", "smile@1-2"],
            "no time",
        ),
    ];
    for (args, needle) in &cases {
        let r = run(args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].contains(needle),
            "{args:?}: `{needle}` not in {err}"
        );
    }
    assert!(!out.exists() && !png.exists() && !frames.exists());
}

#[test]
fn a_still_smiles_on_request() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("expr-still");
    let plain = dir.join("plain.png");
    let smile = dir.join("smile.png");
    let size = ["--size", "96x96"];
    let o = run(&[&["still", "-o", plain.to_str().unwrap()][..], &size].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        &[
            "still",
            "-o",
            smile.to_str().unwrap(),
            "--expression",
            "smile",
        ][..],
        &size,
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(
        std::fs::read(&plain).unwrap(),
        std::fs::read(&smile).unwrap()
    );
}
