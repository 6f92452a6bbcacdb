//! Interrupted renders and determinism.
//!
//! - A render stopped by SIGINT or SIGTERM at a random moment leaves only
//!   whole frames and no `.partial` file, exits 130, and `--resume` then
//!   completes it byte-identical to an uninterrupted render.
//! - The same inputs and seed give byte-identical tracks, exports and frames
//!   across runs, across `LP_NUM_THREADS` values and across `--frames`
//!   chunkings.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn cmd(args: &[&str]) -> Command {
    let mut c = Command::new(common::bin());
    c.args(args).env("XDG_RUNTIME_DIR", std::env::temp_dir());
    c
}

fn ok(c: &mut Command) -> Output {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn sample() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/sample.wav")
        .to_string_lossy()
        .into_owned()
}

/// The files of `dir` by name; none when it does not exist (a signal that
/// lands before the render starts ends the process before it makes the
/// folder, which is a clean stop too).
fn folder(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        assert!(!dir.exists(), "{} cannot be read", dir.display());
        return Vec::new();
    };
    let mut v: Vec<(String, Vec<u8>)> = entries
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// A pseudo-random delay from the clock: a different moment each run.
fn random_delay(max_ms: u64) -> Duration {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64;
    Duration::from_millis(300 + nanos % max_ms)
}

#[test]
fn a_killed_render_resumes_to_the_same_frames() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("robust-kill");
    let w = sample();
    let base = ["--size", "128x128", "--fps", "60", "-q"];
    let full = dir.join("full");
    let mut args = vec!["render", w.as_str(), "-o", full.to_str().unwrap()];
    args.extend(base);
    ok(&mut cmd(&args));
    let expected = folder(&full);
    for (signal, attempt) in [("INT", 0), ("TERM", 1)] {
        let out = dir.join(format!("killed-{attempt}"));
        let mut args = vec!["render", w.as_str(), "-o", out.to_str().unwrap()];
        args.extend(base);
        let mut child = cmd(&args).spawn().unwrap();
        let delay = random_delay(1500);
        let start = Instant::now();
        while start.elapsed() < delay {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        if child.try_wait().unwrap().is_none() {
            let _ = Command::new("kill")
                .args([format!("-{signal}"), child.id().to_string()])
                .status();
        }
        let status = child.wait().unwrap();
        let partial: Vec<String> = folder(&out)
            .into_iter()
            .map(|(n, _)| n)
            .filter(|n| n.ends_with(".partial"))
            .collect();
        assert!(partial.is_empty(), "{signal}: left {partial:?}");
        // Every frame on disk is whole: it equals the uninterrupted one.
        let got = folder(&out);
        for (name, bytes) in &got {
            let want = expected.iter().find(|(n, _)| n == name).unwrap();
            assert!(&want.1 == bytes, "{signal}: {name} differs");
        }
        // A render that finished before the signal, or that the signal
        // reached after its last frame was written, has nothing to stop: it
        // completes and exits 0. The exit code must say which happened.
        match status.code() {
            Some(0) => assert!(got == expected, "{signal}: exit 0 but incomplete"),
            code => {
                assert_eq!(code, Some(130), "{signal} after {delay:?}");
                assert!(
                    got.len() < expected.len(),
                    "{signal}: exit 130 with nothing left to do"
                );
            }
        }
        let mut args = vec![
            "render",
            w.as_str(),
            "-o",
            out.to_str().unwrap(),
            "--resume",
        ];
        args.extend(base);
        ok(&mut cmd(&args));
        assert!(folder(&out) == expected, "{signal}: resumed render differs");
    }
}

fn track(args: &[&str], threads: &str) -> Vec<u8> {
    ok(cmd(args).env("LP_NUM_THREADS", threads)).stdout
}

#[test]
fn tracks_exports_and_frames_are_byte_identical_across_runs_threads_and_chunks() {
    let dir = common::scratch("robust-determinism");
    let w = sample();
    // Tracks and exports: two runs, two thread settings.
    let synth = [
        "synth",
        w.as_str(),
        "-o",
        "-",
        "--seed",
        "9",
        "--noise",
        "0.3",
    ];
    let a = track(&synth, "1");
    assert_eq!(a, track(&synth, "1"));
    assert_eq!(a, track(&synth, "4"));
    for ext in ["glb", "bvh"] {
        let outputs: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("e{i}.{ext}"))).collect();
        for (i, o) in outputs.iter().enumerate() {
            let threads = if i == 2 { "4" } else { "1" };
            ok(cmd(&[
                "export",
                w.as_str(),
                "-o",
                o.to_str().unwrap(),
                "--seed",
                "9",
                "--fps",
                "30",
            ])
            .env("LP_NUM_THREADS", threads));
        }
        let bytes: Vec<Vec<u8>> = outputs.iter().map(|o| std::fs::read(o).unwrap()).collect();
        assert!(
            bytes[0] == bytes[1] && bytes[0] == bytes[2],
            "{ext} exports differ"
        );
    }
    if !common::gpu_available() {
        return;
    }
    // Frames: a full render with one lavapipe thread, another with four,
    // and one made of three chunks out of order.
    let base = ["--size", "96x96", "--fps", "24", "-q", "--seed", "9"];
    let render = |out: &Path, frames: Option<&str>, threads: &str| {
        let mut args = vec!["render", w.as_str(), "-o", out.to_str().unwrap()];
        args.extend(base);
        if let Some(f) = frames {
            args.extend(["--frames", f]);
        }
        ok(cmd(&args).env("LP_NUM_THREADS", threads));
    };
    let one = dir.join("one-thread");
    let four = dir.join("four-threads");
    let chunks = dir.join("chunks");
    render(&one, None, "1");
    render(&four, None, "4");
    for f in ["100..", "0..49", "50..99"] {
        render(&chunks, Some(f), "2");
    }
    let reference = folder(&one);
    assert_eq!(reference.len(), 172); // 0 ..= floor(7.15 s * 24)
    assert!(folder(&four) == reference, "LP_NUM_THREADS changes frames");
    assert!(folder(&chunks) == reference, "chunked frames differ");
}
