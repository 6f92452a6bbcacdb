//! Helpers shared by the integration tests.
#![allow(dead_code)]

use headmotion::face::Rig;
use headmotion::render::{RenderConfig, RenderError, Renderer};
use std::path::PathBuf;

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
