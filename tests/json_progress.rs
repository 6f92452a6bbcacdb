//! `--progress json` as a pipeline reads it: every line on standard error
//! is one JSON event, warnings included, and an error is said once; a
//! batch's failures are each an event and its summary stays bounded.

mod common;

use common::run;
use serde_json::Value;

fn events(stderr: &[u8]) -> Vec<Value> {
    String::from_utf8_lossy(stderr)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}")))
        .collect()
}

#[test]
fn warnings_are_events_and_errors_are_said_once() {
    let dir = common::scratch("json-progress");
    // A track column that names no shape: a warning.
    let track = dir.join("track.csv");
    std::fs::write(
        &track,
        "time_s,pitch_deg,yaw_deg,roll_deg,Nope\n0,0,0,0,0.5\n0.1,0,0,0,0.5\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        "--track",
        track.to_str().unwrap(),
        "--size",
        "32x32",
        "-o",
        dir.join("frames").to_str().unwrap(),
        "--progress",
        "json",
    ]);
    let ev = events(&o.stderr);
    if o.status.code() == Some(3) {
        eprintln!("skipped the render: no Vulkan device here");
    } else {
        assert_eq!(o.status.code(), Some(0), "{ev:?}");
        let warnings: Vec<&Value> = ev.iter().filter(|e| e["event"] == "warning").collect();
        assert_eq!(warnings.len(), 1, "{ev:?}");
        assert!(warnings[0]["message"].as_str().unwrap().contains("Nope"));
        assert_eq!(ev.last().unwrap()["event"], "done");
    }
    // An input that is not there: one error event, nothing else.
    let o = run(&[
        "render",
        dir.join("missing.wav").to_str().unwrap(),
        "-o",
        dir.join("x").to_str().unwrap(),
        "--progress",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let ev = events(&o.stderr);
    assert_eq!(ev.len(), 1, "{ev:?}");
    assert_eq!(ev[0]["event"], "error");
    assert!(ev[0]["message"].as_str().unwrap().contains("missing.wav"));
}

#[test]
fn a_batch_of_missing_files_ends_with_a_bounded_summary() {
    let dir = common::scratch("json-batch");
    let list = dir.join("list.txt");
    let names: Vec<String> = (0..300).map(|k| format!("take_{k:04}.wav\n")).collect();
    std::fs::write(&list, names.concat()).unwrap();
    let out = dir.join("out");
    let o = run(&[
        "synth",
        "--list",
        list.to_str().unwrap(),
        "-o",
        &format!("{}/{{stem}}.csv", out.display()),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let lines: Vec<&str> = err.lines().collect();
    // One line per failure, then the summary.
    assert_eq!(lines.len(), 301, "{}", &err[..err.len().min(2000)]);
    let summary = lines.last().unwrap();
    assert!(summary.len() < 800, "{summary}");
    assert!(
        summary.contains("0 of 300 files done; 300 failed")
            && summary.contains("take_0004.wav and 295 more"),
        "{summary}"
    );
}

/// An odd size in H.264 is padded, and the warning says the size used.
#[test]
fn an_odd_video_size_is_warned_with_the_size_used() {
    if !headmotion::sink::video::ffmpeg_available() {
        eprintln!("skipped: ffmpeg is not installed");
        return;
    }
    let dir = common::scratch("json-odd-size");
    let video = dir.join("odd.mp4");
    let audio = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let o = run(&[
        "render",
        audio.to_str().unwrap(),
        "--video",
        video.to_str().unwrap(),
        "--size",
        "33x25",
        "--fps",
        "2",
        "--progress",
        "json",
    ]);
    if o.status.code() == Some(3) {
        eprintln!("skipped: no Vulkan device here");
        return;
    }
    let ev = events(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{ev:?}");
    let warning = ev
        .iter()
        .find(|e| e["event"] == "warning")
        .unwrap_or_else(|| panic!("no warning: {ev:?}"));
    let message = warning["message"].as_str().unwrap();
    assert!(
        message.contains("34x26") && message.contains("33x25"),
        "{message}"
    );
    let probe = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-show_entries"])
        .args(["stream=width,height", "-of", "csv=p=0"])
        .arg(&video)
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&probe.stdout).trim(), "34,26");
}
