//! Helpers shared by the integration tests.
#![allow(dead_code)]

use headmotion::face::Rig;
use headmotion::render::{RenderConfig, RenderError, Renderer};
use std::path::{Path, PathBuf};

/// The one skip rule for tests that need something optional (a tool, the
/// data in `../shared/data`): `true` when `present`; otherwise the test
/// skips, saying `why` — unless `HEADMOTION_REQUIRE` (a comma-separated
/// list, set by `.ci/run` to everything it installs) names `what`, and then
/// the test fails, so a broken install cannot pass as a skip.
pub fn available(what: &str, present: bool, why: &str) -> bool {
    if present {
        return true;
    }
    let required = std::env::var("HEADMOTION_REQUIRE").unwrap_or_default();
    if required.split(',').any(|r| r.trim() == what) {
        panic!("{what} is required here (HEADMOTION_REQUIRE={required}): {why}");
    }
    eprintln!("skipped: {why}");
    false
}

/// Whether the command `name` runs (`name --version` succeeds), else a
/// skip (or a failure when required) naming the install step.
pub fn tool(name: &str, install: &str) -> bool {
    let present = std::process::Command::new(name)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    available(
        name,
        present,
        &format!("{name} is not installed ({install})"),
    )
}

/// Whether ffmpeg (and ffprobe) can be run.
pub fn ffmpeg() -> bool {
    available(
        "ffmpeg",
        headmotion::sink::video::ffmpeg_available(),
        "ffmpeg is not installed (scripts/setup.sh --test-tools)",
    )
}

/// `../shared/data/<sub>` (relative to the repository), or `None` with a
/// skip (a failure when `HEADMOTION_REQUIRE` names `data`).
pub fn shared_data(sub: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(sub);
    let present = p.exists();
    available("data", present, &format!("{} is absent", p.display())).then_some(p)
}

/// The bundled head.
pub fn bundled_rig() -> Rig {
    headmotion::face::bundled::bundled_head().expect("bundled head loads")
}

/// A renderer, or `None` (with a message) when there is no Vulkan adapter
/// and `HEADMOTION_SKIP_GPU=1` says to skip; without it, a missing adapter
/// fails the test.
pub fn renderer(rig: Rig, config: RenderConfig) -> Option<Renderer> {
    match Renderer::new(rig, config) {
        Ok(r) => Some(r),
        Err(RenderError::NoAdapter)
            if std::env::var("HEADMOTION_SKIP_GPU").as_deref() == Ok("1") =>
        {
            eprintln!("skipped: no Vulkan adapter and HEADMOTION_SKIP_GPU=1");
            None
        }
        Err(e) => panic!("{e} (set HEADMOTION_SKIP_GPU=1 to skip tests that render)"),
    }
}

/// Whether rendering tests can run here (prints why not).
pub fn gpu_available() -> bool {
    renderer(
        bundled_rig(),
        RenderConfig {
            width: 8,
            height: 8,
            ..Default::default()
        },
    )
    .is_some()
}

pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_headmotion"))
}

/// A fresh empty folder under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary with `args` (Mesa's runtime-directory warning silenced).
pub fn run(args: &[&str]) -> std::process::Output {
    std::process::Command::new(bin())
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap()
}
