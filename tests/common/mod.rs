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

/// A column of four rings (y = 0, 0.1, 0.2, 0.3) skinned to Hips > Neck >
/// Head: the lower two rings to the hips, the third half to the neck and
/// half to the head, the top ring to the head (tests/rig.rs, tests/blender.rs).
pub fn skinned_column() -> Vec<u8> {
    let mut b = headmotion::face::glb::GlbBuilder::default();
    let (mut pos, mut nrm, mut joints, mut weights, mut idx) =
        (vec![], vec![], vec![], vec![], vec![]);
    for ring in 0..4u32 {
        for k in 0..8u32 {
            let a = std::f32::consts::TAU * k as f32 / 8.0;
            pos.push([0.04 * a.sin(), 0.1 * ring as f32, 0.04 * a.cos()]);
            nrm.push([a.sin(), 0.0, a.cos()]);
            let (j, w): ([u16; 4], [f32; 4]) = match ring {
                0 | 1 => ([0, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]),
                2 => ([1, 2, 0, 0], [0.5, 0.5, 0.0, 0.0]),
                _ => ([2, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]),
            };
            joints.push(j);
            weights.push(w);
            if ring < 3 {
                let (c, n) = (ring * 8 + k, ring * 8 + (k + 1) % 8);
                idx.extend_from_slice(&[c, n, c + 8, n, n + 8, c + 8]);
            }
        }
    }
    let p = b.vec3(&pos, true);
    let n = b.vec3(&nrm, false);
    let jv = b.view(bytemuck::cast_slice(&joints), Some(34962));
    b.accessors.push(serde_json::json!({ "bufferView": jv, "componentType": 5123, "count": joints.len(), "type": "VEC4" }));
    let ja = b.accessors.len() - 1;
    let wv = b.view(bytemuck::cast_slice(&weights), Some(34962));
    b.accessors.push(serde_json::json!({ "bufferView": wv, "componentType": 5126, "count": weights.len(), "type": "VEC4" }));
    let wa = b.accessors.len() - 1;
    let ix = b.indices(&idx);
    // Bind pose = rest pose: inverse bind matrices undo each joint's place.
    let ibm: Vec<[f32; 16]> = [0.0f32, 0.1, 0.2]
        .iter()
        .map(|y| glam::Mat4::from_translation(glam::Vec3::new(0.0, -y, 0.0)).to_cols_array())
        .collect();
    let iv = b.view(bytemuck::cast_slice(&ibm), None);
    b.accessors.push(
        serde_json::json!({ "bufferView": iv, "componentType": 5126, "count": 3, "type": "MAT4" }),
    );
    let ia = b.accessors.len() - 1;
    b.finish(serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0, 3] }],
        "nodes": [
            { "name": "Hips", "children": [1] },
            { "name": "Neck", "translation": [0.0, 0.1, 0.0], "children": [2] },
            { "name": "Head", "translation": [0.0, 0.1, 0.0] },
            { "name": "Body", "mesh": 0, "skin": 0 },
        ],
        "skins": [{ "joints": [0, 1, 2], "inverseBindMatrices": ia }],
        "meshes": [{ "name": "Body", "primitives": [{
            "attributes": { "POSITION": p, "NORMAL": n, "JOINTS_0": ja, "WEIGHTS_0": wa },
            "indices": ix,
        }] }],
    }))
}

/// The rig with its mouth pure green and its teeth pure blue, their colours
/// fixed (not following the lips' gap), which no other surface of the head
/// comes near: their pixels can then be found whatever the shading.
pub fn mouth_marked(mut rig: Rig) -> Rig {
    for p in &mut rig.parts {
        let c = match p.name.as_str() {
            "Mouth" => [0, 255, 0, 255],
            "Teeth" => [0, 0, 255, 255],
            _ => continue,
        };
        p.colors.fill(c);
        p.narrow = None;
    }
    rig
}
