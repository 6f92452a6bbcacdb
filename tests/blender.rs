//! Ground truth for the conventions, from Blender (Debian's 3.4 runs headless;
//! `.ci/run` installs it). Skips with a message when `blender` is missing.
//!
//! 1. Silhouettes: `tests/blender/silhouettes.py` poses the bundled head in
//!    Blender from (pitch, yaw, roll) by the documented convention and
//!    renders Workbench masks through the file's camera; they must match
//!    `headmotion still --background transparent` (IoU >= 0.99, centroid
//!    within 0.5 px at 512x512) for ±30° on each axis and mixed poses, and
//!    with the camera orbited (`--camera-yaw 35`, `--camera-pitch 15`, both,
//!    and both beside a turned head), the orbit built in the script from
//!    its documented definition.
//! 2. Animation: `tests/blender/animation.py` imports a `headmotion export`
//!    and checks the head's world rotation (< 0.01°) and morph weights
//!    (< 1e-4) against the track `headmotion synth` wrote; `skinned.py`
//!    does the same for the export of a skinned rig, whose keyed bone must
//!    be `Head`, the joint `render` turns.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn blender() -> bool {
    common::tool("blender", "scripts/setup.sh --test-tools")
}

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/blender")
        .join(name)
}

fn run_blender(script_name: &str, args: &[&str]) -> String {
    let out = Command::new("blender")
        .args(["-b", "--factory-startup", "--python"])
        .arg(script(script_name))
        .arg("--")
        .args(args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "blender {script_name} failed:\n{text}"
    );
    assert!(
        !text.contains("Traceback"),
        "blender {script_name}:\n{text}"
    );
    text
}

fn headmotion(args: &[&str]) {
    let out = Command::new(common::bin())
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Alpha >= 128 as a mask.
fn mask(path: &Path) -> (u32, Vec<bool>) {
    let img = image::open(path).unwrap().to_rgba8();
    (img.width(), img.pixels().map(|p| p[3] >= 128).collect())
}

fn centroid(width: u32, m: &[bool]) -> (f64, f64) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (i, on) in m.iter().enumerate() {
        if *on {
            sx += (i as u32 % width) as f64;
            sy += (i as u32 / width) as f64;
            n += 1.0;
        }
    }
    (sx / n, sy / n)
}

#[test]
fn silhouettes_match_blender_for_every_axis() {
    if !blender() || !common::gpu_available() {
        return;
    }
    let dir = common::scratch("blender-silhouettes");
    let head = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/head.glb");
    // Pitch, yaw, roll of the head; yaw and pitch of the orbiting camera.
    let poses: [(f32, f32, f32, f32, f32, &str); 14] = [
        (0.0, 0.0, 0.0, 0.0, 0.0, "neutral"),
        (30.0, 0.0, 0.0, 0.0, 0.0, "+pitch"),
        (-30.0, 0.0, 0.0, 0.0, 0.0, "-pitch"),
        (0.0, 30.0, 0.0, 0.0, 0.0, "+yaw"),
        (0.0, -30.0, 0.0, 0.0, 0.0, "-yaw"),
        (0.0, 0.0, 30.0, 0.0, 0.0, "+roll"),
        (0.0, 0.0, -30.0, 0.0, 0.0, "-roll"),
        (10.0, -20.0, 5.0, 0.0, 0.0, "mixed 1"),
        (-15.0, 25.0, -10.0, 0.0, 0.0, "mixed 2"),
        (20.0, 15.0, 20.0, 0.0, 0.0, "mixed 3"),
        (0.0, 0.0, 0.0, 35.0, 0.0, "camera yaw 35"),
        (0.0, 0.0, 0.0, 0.0, 15.0, "camera pitch 15"),
        (0.0, 0.0, 0.0, 35.0, 15.0, "camera yaw 35, pitch 15"),
        (
            10.0,
            -20.0,
            5.0,
            -35.0,
            15.0,
            "mixed 1, camera yaw -35, pitch 15",
        ),
    ];
    let specs: Vec<String> = poses
        .iter()
        .map(|&(p, y, r, cy, cp, _)| {
            if cy == 0.0 && cp == 0.0 {
                format!("{p},{y},{r}")
            } else {
                format!("{p},{y},{r},{cy},{cp}")
            }
        })
        .collect();
    let mut args = vec![head.to_str().unwrap(), dir.to_str().unwrap(), "512"];
    args.extend(specs.iter().map(|s| s.as_str()));
    run_blender("silhouettes.py", &args);
    let mut failures = Vec::new();
    for ((p, y, r, cy, cp, label), spec) in poses.iter().zip(&specs) {
        let ours = dir.join(format!("ours_{}.png", spec.replace(',', "_")));
        headmotion(&[
            "still",
            "-o",
            ours.to_str().unwrap(),
            "--background",
            "transparent",
            "--size",
            "512x512",
            // The GLB's geometry only: the hair's shells are the
            // renderer's, not in the file Blender imports.
            "--hair",
            "none",
            &format!("--pitch={p}"),
            &format!("--yaw={y}"),
            &format!("--roll={r}"),
            &format!("--camera-yaw={cy}"),
            &format!("--camera-pitch={cp}"),
        ]);
        let (w, a) = mask(&dir.join(format!("blender_{}.png", spec.replace(',', "_"))));
        let (_, b) = mask(&ours);
        let inter = a.iter().zip(&b).filter(|(x, y)| **x && **y).count() as f64;
        let union = a.iter().zip(&b).filter(|(x, y)| **x || **y).count() as f64;
        let iou = inter / union;
        let (ca, cb) = (centroid(w, &a), centroid(w, &b));
        let shift = ((ca.0 - cb.0).powi(2) + (ca.1 - cb.1).powi(2)).sqrt();
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        eprintln!(
            "{label} ({spec}): IoU {iou:.5}, centroid shift {shift:.3} px, {differ} pixels differ"
        );
        if iou < 0.99 || shift > 0.5 {
            failures.push(format!(
                "{label} (pitch {p}, yaw {y}, roll {r}, camera yaw {cy}, pitch {cp}): IoU {iou:.4}, centroid {cb:?} vs Blender {ca:?} ({shift:.2} px)"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "poses that differ from Blender:\n{}",
        failures.join("\n")
    );
}

#[test]
fn exported_animation_plays_back_in_blender_as_the_track() {
    if !blender() {
        return;
    }
    let dir = common::scratch("blender-animation");
    let text = export_and_check(&dir, None, "animation.py");
    assert!(text.contains(": OK"), "{text}");
}

/// Exports the sample's motion at Blender's scene rate, 24 fps (so keys
/// fall on frames), onto `head` or the bundled head, writes the track
/// `synth` makes with the same seed, and runs `script` on both.
fn export_and_check(dir: &Path, head: Option<&Path>, script: &str) -> String {
    let wav = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let w = wav.to_str().unwrap();
    let glb = dir.join("export.glb");
    let csv = dir.join("track.csv");
    let (glb, csv) = (glb.to_str().unwrap(), csv.to_str().unwrap());
    let timing = ["--fps", "24", "--seed", "5"];
    let mut export = vec!["export", w, "-o", glb];
    if let Some(h) = head {
        export.extend(["--head", h.to_str().unwrap()]);
    }
    export.extend(timing);
    headmotion(&export);
    let mut synth = vec!["synth", w, "-o", csv];
    synth.extend(timing);
    headmotion(&synth);
    run_blender(script, &[glb, csv])
}

/// 2b. A skinned rig: `tests/blender/skinned.py` imports the `export
///    --head` GLB of the skinned column (tests/common) and checks that the
///    `Head` bone, the joint `render` turns, is the only one keyed, and that
///    its world rotation matches the track within 0.01° at sampled frames.
#[test]
fn skinned_export_keys_the_head_joint_in_blender() {
    if !blender() {
        return;
    }
    let dir = common::scratch("blender-skinned");
    let rig = dir.join("avatar.glb");
    std::fs::write(&rig, common::skinned_column()).unwrap();
    let text = export_and_check(&dir, Some(&rig), "skinned.py");
    assert!(text.contains(": OK"), "{text}");
    for line in text
        .lines()
        .filter(|l| l.contains("worst") || l.contains("keys"))
    {
        eprintln!("{line}");
    }
}

/// 3. The add-on: `tests/blender/addon.py` installs the zip that
///    `scripts/make-blender-addon.sh` makes, animates a rig of its own with
///    `bpy.ops.headmotion.animate` and checks every frame against the track
///    (shape keys <= 1e-4, head and eye bones <= 0.05°).
#[test]
fn the_blender_addon_keys_a_rig_as_the_track() {
    if !blender() {
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = common::scratch("blender-addon");
    let zip = dir.join("headmotion_blender.zip");
    let made = Command::new(root.join("scripts/make-blender-addon.sh"))
        .arg(&zip)
        .output()
        .unwrap();
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let wav = root.join("assets/sample.wav");
    let csv = dir.join("track.csv");
    // The add-on exports at the scene's rate (set to 23.976 by the script)
    // with the default seed.
    headmotion(&[
        "synth",
        wav.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--fps",
        "24000/1001",
    ]);
    // The add-on installs into a scratch user folder, not the user's own.
    let out = Command::new("blender")
        .args(["-b", "--factory-startup", "--python"])
        .arg(script("addon.py"))
        .arg("--")
        .args([&zip, &common::bin(), &wav, &csv])
        .env("BLENDER_USER_SCRIPTS", dir.join("scripts"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    eprintln!("{text}");
    assert!(out.status.success(), "addon.py failed:\n{text}");
    assert!(!text.contains("Traceback"), "addon.py:\n{text}");
    assert!(text.contains(": OK"), "{text}");
}
