//! The render-farm template (`farm/headmotion-render.yaml`, Open Job
//! Description 2023-09 with task chunking) run locally by `openjd-cli`: the
//! frames its chunked tasks write equal a direct render byte for byte, and
//! its encode step makes the video. `scripts/setup.sh --test-tools` installs
//! openjd-cli into `target/tools/`; without it the test skips, unless
//! `HEADMOTION_REQUIRE` names `openjd` (`.ci/run` does).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn openjd() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/tools/bin/openjd");
    let present = p.is_file();
    common::available(
        "openjd",
        present,
        "openjd-cli is not installed (scripts/setup.sh --test-tools)",
    )
    .then_some(p)
}

/// `headmotion info AUDIO --fps F --json`: the clip's frame count.
fn frames_of(audio: &Path, fps: &str) -> u64 {
    let o = common::run(&["info", audio.to_str().unwrap(), "--fps", fps, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["frames"].as_u64().unwrap()
}

fn probe(video: &Path, entries: &str) -> String {
    let o = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-show_entries"])
        .args([entries, "-of", "default=noprint_wrappers=1"])
        .arg(video)
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The whole clip by default, in parts of any length; the encode step
/// tags colour as `render --video` does and keeps the exact NTSC rate.
#[test]
fn the_farm_template_renders_the_whole_clip_in_parts() {
    if !common::gpu_available() {
        return;
    }
    let Some(openjd) = openjd() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let template = root.join("farm/headmotion-render.yaml");
    let audio = root.join("assets/sample.wav");
    let dir = common::scratch("farm");
    let farm = dir.join("farm");
    let fps = "23.976";
    let params = |step: &str| {
        let mut cmd = Command::new(&openjd);
        cmd.arg("run")
            .arg(&template)
            .args(["--step", step])
            .arg("-p")
            .arg(format!("Audio={}", audio.display()))
            .arg("-p")
            .arg(format!("OutDir={}", farm.display()))
            .args(["-p", "Parts=5", "-p", "Size=64x48", "-p"])
            .arg(format!("Fps={fps}"))
            .arg("-p")
            .arg(format!("Headmotion={}", common::bin().display()))
            .env("XDG_RUNTIME_DIR", std::env::temp_dir());
        cmd
    };
    let o = params("Render").output().unwrap();
    let log = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{log}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let count = frames_of(&audio, fps);
    assert!(count > 150, "7.15 s at 23.976 frames/s: {count}");
    let direct = dir.join("direct");
    let o = common::run(&[
        "render",
        audio.to_str().unwrap(),
        "-o",
        direct.to_str().unwrap(),
        "--fps",
        fps,
        "--size",
        "64x48",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for k in 0..count {
        let name = format!("frame_{k:06}.png");
        let a = std::fs::read(farm.join(&name))
            .unwrap_or_else(|e| panic!("{name}: not rendered by the farm: {e}\n{log}"));
        let b = std::fs::read(direct.join(&name)).unwrap();
        assert!(
            a == b,
            "{name} differs between the farm and a direct render"
        );
    }
    let name = format!("frame_{count:06}.png");
    assert!(!farm.join(&name).exists());
    assert!(!direct.join(&name).exists(), "info's count is render's");
    if !common::ffmpeg() {
        return;
    }
    let o = params("Encode").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let video = farm.join("headmotion.mp4");
    let tags = probe(
        &video,
        "stream=nb_frames,r_frame_rate,color_space,color_primaries,color_transfer,width,height",
    );
    for want in [
        format!("nb_frames={count}"),
        "r_frame_rate=24000/1001".to_string(),
        "color_space=bt709".to_string(),
        "color_primaries=bt709".to_string(),
        "color_transfer=bt709".to_string(),
        "width=64".to_string(),
    ] {
        assert!(tags.contains(&want), "{want} not in {tags}");
    }
}

/// More parts than frames: the empty parts succeed, the rest render.
#[test]
fn parts_beyond_a_short_clip_render_nothing_and_succeed() {
    if !common::gpu_available() {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let audio = root.join("assets/sample.wav");
    let count = frames_of(&audio, "2");
    assert_eq!(count, 15, "7.15 s at 2 frames/s: frames 0..=14");
    let dir = common::scratch("farm-parts");
    let out = dir.join("frames");
    for i in [1, 7, 20] {
        let o = common::run(&[
            "render",
            audio.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--fps",
            "2",
            "--size",
            "32x24",
            "--part",
            &format!("{i}/20"),
            "--progress",
            "json",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "part {i}/20: {err}");
        for line in err.lines() {
            let v: serde_json::Value = serde_json::from_str(line)
                .unwrap_or_else(|e| panic!("not a JSON event ({e}): {line}"));
            assert!(v["event"].is_string(), "{line}");
        }
    }
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // 15 frames in 20 parts: part 1 holds none, part 7 frame 4 (7·15/20 = 5.25),
    // part 20 frame 14.
    assert_eq!(names, ["frame_000004.png", "frame_000014.png"]);
}
