//! The command line: exit codes and one-line errors for bad input, compare's
//! verdicts, and frames that do not depend on how a render is split or how
//! many threads lavapipe uses.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::run;

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 2 and one error line that contains every `needle`.
fn assert_bad_input(args: &[&str], needles: &[&str]) {
    let o = run(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(
        lines.len(),
        1,
        "{args:?}: expected one error line, got: {err}"
    );
    for n in needles {
        assert!(lines[0].contains(n), "{args:?}: `{n}` not in: {err}");
    }
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    let dir = common::scratch("cli-bad");
    let out = dir.join("o.png");
    let out = out.to_str().unwrap();
    assert_bad_input(&["still", "-o", out, "--size", "0x0"], &["--size"]);
    assert_bad_input(
        &["still", "-o", out, "--size", "big"],
        &["--size", "WIDTHxHEIGHT"],
    );
    assert_bad_input(
        &["still", "-o", out, "--size", "100000x100000"],
        &["100000x100000"],
    );
    assert_bad_input(
        &["still", "-o", out, "--background", "purple"],
        &["--background", "#rrggbb"],
    );
    assert_bad_input(&["still", "-o", out, "--msaa", "3"], &["--msaa"]);
    assert_bad_input(&["still", "-o", out, "--fov", "0"], &["--fov", "1 to 120"]);
    assert_bad_input(&["still", "-o", out, "--framing", "torso"], &["--framing"]);
    assert_bad_input(&["still", "-o", out, "--weights", "Nope=1"], &["Nope"]);
    assert_bad_input(
        &["still", "-o", out, "--weights", "JawDrop=x"],
        &["JawDrop=x"],
    );
    assert_bad_input(&["still", "-o", out, "--gaze", "1"], &["--gaze"]);
    assert_bad_input(&["still", "-o", out, "--look-at", "1,2"], &["--look-at"]);
    assert_bad_input(
        &[
            "synth",
            "assets/sample.wav",
            "-o",
            "-",
            "--look-at",
            "0,0,0",
        ],
        &["--look-at", "at the eyes"],
    );
    assert_bad_input(&["still", "-o", out, "--yaw", "NaN"], &["finite"]);
    assert_bad_input(
        &["still", "-o", out, "--head", "/nonexistent/head.glb"],
        &["/nonexistent/head.glb"],
    );
    assert!(!Path::new(out).exists(), "no output after an error");

    let track = dir.join("bad.csv");
    std::fs::write(
        &track,
        "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n0,1,1,1\n",
    )
    .unwrap();
    let t = track.to_str().unwrap();
    let frames = dir.join("frames");
    let f = frames.to_str().unwrap();
    assert_bad_input(&["render", "--track", t, "-o", f], &["bad.csv", "line 3"]);
    assert_bad_input(
        &["render", "--track", "/nonexistent.csv", "-o", f],
        &["/nonexistent.csv"],
    );
    let good = dir.join("good.csv");
    std::fs::write(
        &good,
        "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n0.1,1,1,1\n",
    )
    .unwrap();
    let g = good.to_str().unwrap();
    assert_bad_input(
        &["render", "--track", g, "-o", f, "--frames", "5..500"],
        &["--frames", "13 frames"],
    );
    assert_bad_input(
        &["render", "--track", g, "-o", f, "--frames", "9..3"],
        &["--frames"],
    );
    assert_bad_input(&["render", "--track", g, "-o", f, "--fps", "0"], &["--fps"]);
    // An output folder that cannot be created (its parent is a file).
    assert_bad_input(
        &["render", "--track", g, "-o", &format!("{g}/sub")],
        &["good.csv/sub"],
    );
}

fn write_png(path: &Path, f: impl Fn(u32, u32) -> [u8; 4]) {
    image::RgbaImage::from_fn(64, 64, |x, y| image::Rgba(f(x, y)))
        .save(path)
        .unwrap();
}

#[test]
fn compare_exit_codes() {
    let dir = common::scratch("cli-compare");
    let a = dir.join("a.png");
    let b = dir.join("b.png");
    let c = dir.join("c.png");
    write_png(&a, |x, y| [x as u8 * 4, y as u8 * 4, 90, 255]);
    write_png(&b, |x, y| [x as u8 * 4, y as u8 * 4, 90, 255]);
    write_png(&c, |x, y| {
        if x < 32 {
            [255, 0, 0, 255]
        } else {
            [x as u8 * 4, y as u8 * 4, 90, 255]
        }
    });
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let o = run(&["compare", &s(&a), &s(&b)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("identical"));
    let diff = dir.join("diff.png");
    let o = run(&["compare", &s(&a), &s(&c), "--diff", &s(&diff)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("FAIL"));
    assert!(diff.exists(), "difference map written");
    // Generous limits let the same pair pass.
    let o = run(&[
        "compare",
        &s(&a),
        &s(&c),
        "--max-mean",
        "1",
        "--max-p99",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0));
    // Folders: a missing frame fails.
    let (e, g) = (dir.join("expected"), dir.join("actual"));
    std::fs::create_dir_all(&e).unwrap();
    std::fs::create_dir_all(&g).unwrap();
    std::fs::copy(&a, e.join("frame_000000.png")).unwrap();
    std::fs::copy(&a, e.join("frame_000001.png")).unwrap();
    std::fs::copy(&a, g.join("frame_000000.png")).unwrap();
    let o = run(&["compare", &s(&e), &s(&g)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("missing"));
    // Unreadable input is bad input.
    assert_bad_input(&["compare", &s(&a), &s(&dir.join("nope.png"))], &[]);
    assert_bad_input(&["compare", &s(&a), &s(&e)], &["two images or two folders"]);
}

fn sorted_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn frame_ranges_and_thread_counts_give_identical_frames() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("cli-frames");
    let track = dir.join("track.csv");
    std::fs::write(
        &track,
        "time_s,pitch_deg,yaw_deg,roll_deg,AU26_JawDrop,eyeBlinkLeft\n0,0,0,0,0,0\n0.05,10,-20,5,1,1\n0.1,-5,15,-3,0.2,0\n",
    )
    .unwrap();
    let t = track.to_str().unwrap();
    let full = dir.join("full");
    let o = run(&[
        "render",
        "--track",
        t,
        "-o",
        full.to_str().unwrap(),
        "--fps",
        "100",
        "--size",
        "96x80",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let frames = sorted_files(&full);
    let names: Vec<&str> = frames.iter().map(|(n, _)| n.as_str()).collect();
    let want: Vec<String> = (0..=10).map(|k| format!("frame_{k:06}.png")).collect();
    assert_eq!(names, want, "frame k at t = k / fps, 0.1 s at 100 fps");
    let img = image::load_from_memory(&frames[0].1).unwrap();
    assert_eq!((img.width(), img.height()), (96, 80));
    // The track moves, so frames differ.
    assert_ne!(frames[0].1, frames[5].1);

    // Chunks rendered separately, out of order, equal the full render.
    let chunks = dir.join("chunks");
    for range in ["6..10", "0..2", "3..5"] {
        let o = run(&[
            "render",
            "--track",
            t,
            "-o",
            chunks.to_str().unwrap(),
            "--fps",
            "100",
            "--size",
            "96x80",
            "--frames",
            range,
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    assert!(
        sorted_files(&chunks) == frames,
        "chunked render differs from the full one"
    );

    // Same bytes whatever lavapipe's thread count.
    let still = |threads: &str, name: &str| {
        let out = dir.join(name);
        let o = Command::new(common::bin())
            .args([
                "still",
                "-o",
                out.to_str().unwrap(),
                "--yaw",
                "12",
                "--weights",
                "JawDrop=0.5",
                "--msaa",
                "4",
            ])
            .env("LP_NUM_THREADS", threads)
            .env("XDG_RUNTIME_DIR", std::env::temp_dir())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        std::fs::read(out).unwrap()
    };
    let one = still("1", "t1.png");
    assert!(one == still("4", "t4.png"), "LP_NUM_THREADS=1 and 4 differ");
    assert!(one == still("1", "t1-again.png"), "two runs differ");
}

#[test]
fn transparent_background_is_coverage() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("cli-alpha");
    let out = dir.join("a.png");
    let o = run(&[
        "still",
        "-o",
        out.to_str().unwrap(),
        "--background",
        "transparent",
        "--size",
        "128x160",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (128, 160));
    assert_eq!(img.get_pixel(0, 0)[3], 0, "corner is background");
    assert_eq!(img.get_pixel(64, 70)[3], 255, "centre is the face");
}

/// A bad flag value is refused by the argument parser, before any input is
/// opened: pointed at files that do not exist, the one error line is about
/// the flag, not the file.
#[test]
fn bad_flag_values_are_refused_before_any_input_is_opened() {
    let dir = common::scratch("cli-flags-first");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let missing = "/nonexistent/voice.wav";
    let cases: [(Vec<&str>, &str); 8] = [
        (
            vec!["render", missing, "-o", o, "--progress", "foo"],
            "--progress foo",
        ),
        (
            vec!["render", missing, "-o", o, "--size", "0x0"],
            "--size 0x0",
        ),
        (vec!["render", missing, "-o", o, "--fps", "-1"], "--fps -1"),
        (
            vec!["render", missing, "-o", o, "--frames", "9..3"],
            "--frames 9..3",
        ),
        (
            vec!["synth", missing, "-o", o, "--key", "soon"],
            "--key soon",
        ),
        (vec!["export", missing, "-o", o, "--fps", "0"], "--fps 0"),
        (
            vec!["train", missing, "-o", o, "--topology", "circle"],
            "--topology circle",
        ),
        (
            vec![
                "still",
                "-o",
                o,
                "--gaze",
                "1",
                "--head",
                "/nonexistent/head.glb",
            ],
            "--gaze 1",
        ),
    ];
    for (args, flag) in &cases {
        let o = run(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(lines.len(), 1, "{args:?}: expected one error line: {err}");
        assert!(lines[0].contains(flag), "{args:?}: `{flag}` not in: {err}");
        assert!(
            !err.contains("nonexistent"),
            "{args:?}: a file was opened: {err}"
        );
    }
    assert!(!out.exists(), "no output after a refused flag");
}

/// Run as a pipeline or cron job would, without a usable XDG_RUNTIME_DIR,
/// a successful render says nothing on standard error.
#[test]
fn no_driver_messages_without_a_runtime_dir() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("cli-runtime-dir");
    let out = dir.join("still.png");
    for value in [None, Some("/nonexistent/runtime"), Some("relative")] {
        let mut cmd = Command::new(common::bin());
        cmd.args(["still", "-o", out.to_str().unwrap(), "--size", "64x64"]);
        match value {
            Some(v) => cmd.env("XDG_RUNTIME_DIR", v),
            None => cmd.env_remove("XDG_RUNTIME_DIR"),
        };
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{value:?}: {}", stderr(&o));
        assert_eq!(stderr(&o), "", "{value:?}: standard error must stay empty");
        assert!(out.is_file());
    }
}

/// `info` speaks plain words (no debug formatting) and lists how a rig's
/// own shape names map to the canonical set, and what maps to nothing.
#[test]
fn info_reports_the_rig_and_its_name_mapping_in_words() {
    let o = run(&["info"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    for debug in ["Vec3(", "{", "Some(", "Eye {"] {
        assert!(
            !text.contains(debug),
            "debug formatting `{debug}` in: {text}"
        );
    }
    assert!(
        text.contains("all 46 canonical shapes are present"),
        "{text}"
    );
    assert!(text.contains("turns with the gaze"), "{text}");
    // An OBJ set named the ARKit way, with one shape of its own.
    let dir = common::scratch("cli-info");
    let tri = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";
    let moved = "v 0 0.01 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";
    std::fs::write(dir.join("neutral.obj"), tri).unwrap();
    for name in ["jawOpen", "eyeBlinkLeft", "wobble"] {
        std::fs::write(dir.join(format!("{name}.obj")), moved).unwrap();
    }
    let o = run(&["info", "--head", dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(text.contains("jawOpen -> AU26_JawDrop"), "{text}");
    assert!(text.contains("eyeBlinkLeft -> AU45_Blink_L"), "{text}");
    assert!(
        text.contains("match no canonical name (1), never driven: wobble"),
        "{text}"
    );
    assert!(text.contains("the rig lacks (44 of 46)"), "{text}");
}

#[test]
fn info_model_names_the_bundled_models_data_terms() {
    let o = run(&["info", "--model"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("non-commercial") && text.contains("CC BY-NC 4.0"),
        "{text}"
    );
}

/// `-q` silences the notes (here: the rig drives only 1 of the 46 shapes)
/// and nothing else: without it the note is one line, said once for a
/// render of several frames; with it the run is silent; an error still
/// prints with `-q`, as one line with exit code 2.
#[test]
fn quiet_silences_notes_but_not_errors() {
    let dir = common::scratch("cli-quiet");
    let rig = dir.join("rig");
    std::fs::create_dir_all(&rig).unwrap();
    std::fs::write(
        rig.join("neutral.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        rig.join("jawOpen.obj"),
        "v 0 -0.5 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let wav = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let frames = dir.join("frames");
    let args = |quiet: bool, head: &Path| {
        let mut v = vec![
            "render".to_string(),
            wav.display().to_string(),
            "--head".into(),
            head.display().to_string(),
            "-o".into(),
            frames.display().to_string(),
            "--size".into(),
            "32x32".into(),
            "--frames".into(),
            "0..3".into(),
            "--progress".into(),
            "none".into(),
        ];
        if quiet {
            v.push("-q".into());
        }
        v
    };
    let call = |v: Vec<String>| run(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let loud = call(args(false, &rig));
    let err = stderr(&loud);
    assert!(loud.status.success(), "{err}");
    let notes: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("drives 1 of the 46"))
        .collect();
    assert_eq!(notes.len(), 1, "one note, once: {err}");
    assert!(notes[0].contains("headmotion info --head"), "{err}");

    let quiet = call(args(true, &rig));
    let err = stderr(&quiet);
    assert!(quiet.status.success(), "{err}");
    assert_eq!(err.trim(), "", "-q leaves nothing on stderr");

    let missing = dir.join("no-such-rig");
    let failed = call(args(true, &missing));
    let err = stderr(&failed);
    assert_eq!(failed.status.code(), Some(2), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].contains("error") && lines[0].contains("no-such-rig"),
        "{err}"
    );
}

#[test]
fn eval_transcripts_must_be_a_folder_holding_a_take_s_words() {
    let dir = common::scratch("cli-eval-transcripts");
    let report = dir.join("report");
    let report = report.to_str().unwrap();
    // Refused before the corpus is read.
    assert_bad_input(
        &[
            "eval",
            "nowhere",
            "-o",
            report,
            "--transcripts",
            "no-such-folder",
        ],
        &["--transcripts", "no-such-folder", "not a folder"],
    );
    let Some(corpus) = common::shared_data("headmotion/livelinkface") else {
        return;
    };
    let corpus = corpus.to_str().unwrap();
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let empty = empty.to_str().unwrap();
    let args = [
        "eval",
        corpus,
        "-o",
        report,
        "--quick",
        "--transcripts",
        empty,
    ];
    assert_bad_input(&args, &["--transcripts", "no TAKE.txt", "take1.txt"]);
    std::fs::write(dir.join("empty/take1.txt"), " \n").unwrap();
    assert_bad_input(&args, &["take1.txt", "no words"]);
}
