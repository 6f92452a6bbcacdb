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

#[test]
fn the_farm_template_renders_the_same_frames_in_chunks() {
    if !common::gpu_available() {
        return;
    }
    let Some(openjd) = openjd() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let template = root.join("farm/headmotion-render.yaml");
    let audio = root.join("assets/sample.wav");
    let dir = common::scratch("farm");
    let farm = dir.join("farm");
    let params = |step: &str| {
        let mut cmd = Command::new(&openjd);
        cmd.arg("run")
            .arg(&template)
            .args(["--step", step])
            .arg("-p")
            .arg(format!("Audio={}", audio.display()))
            .arg("-p")
            .arg(format!("OutDir={}", farm.display()))
            .args(["-p", "Frames=0-13", "-p", "ChunkSize=4", "-p", "Size=64x48"])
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
    assert!(log.contains("Chunks run: 4"), "{log}"); // 0-3, 4-7, 8-11, 12-13
    let direct = dir.join("direct");
    let o = common::run(&[
        "render",
        audio.to_str().unwrap(),
        "-o",
        direct.to_str().unwrap(),
        "--frames",
        "0..13",
        "--size",
        "64x48",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for k in 0..14 {
        let name = format!("frame_{k:06}.png");
        let a = std::fs::read(farm.join(&name)).unwrap();
        let b = std::fs::read(direct.join(&name)).unwrap();
        assert!(
            a == b,
            "{name} differs between the farm and a direct render"
        );
    }
    assert!(!farm.join("frame_000014.png").exists());
    if !common::ffmpeg() {
        return;
    }
    let o = params("Encode").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-show_entries"])
        .args(["stream=nb_frames", "-of", "csv=p=0"])
        .arg(farm.join("headmotion.mp4"))
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&probe.stdout).trim(), "14");
}
