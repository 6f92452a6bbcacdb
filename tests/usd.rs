//! The USD export checked against Pixar's OpenUSD (`pxr` from the usd-core
//! wheel, which `scripts/setup.sh --test-tools` installs into
//! `target/tools/`): `tests/usd/check.py` runs OpenUSD's validators on both
//! forms (.usda and .usdz, whole stage and animation layer: no errors),
//! reads the animation back through `pxr.UsdSkel` and compares it with the
//! track CSV `headmotion synth` wrote for the same take (weights <= 1e-6,
//! head rotation <= 0.01°), and computes the blend-shaped, skinned points
//! of the bundled head at a few frames, which must match our own morph of
//! the same frame within 0.05 mm. Skips without usd-core, unless
//! `HEADMOTION_REQUIRE` names `usd` (`.ci/run` does).

mod common;

use headmotion::face::{morph_part, Attach, ShapeMap};
use headmotion::motion::gaze_quat;
use headmotion::track::FrameRate;
use std::path::{Path, PathBuf};
use std::process::Command;

fn usd_python() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/tools/bin/python");
    let has_pxr = Command::new(&p)
        .args(["-c", "import pxr.UsdSkel"])
        .output()
        .is_ok_and(|o| o.status.success());
    common::available(
        "usd",
        has_pxr,
        "usd-core is not installed (scripts/setup.sh --test-tools)",
    )
    .then_some(p)
}

fn check(python: &Path, args: &[&str]) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/usd/check.py");
    let out = Command::new(python)
        .arg(script)
        .args(args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "check.py {args:?} failed:\n{text}");
    eprintln!("{text}");
    text
}

fn headmotion(args: &[&str]) {
    let out = common::run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn usd_exports_pass_openusd_and_read_back_as_the_track() {
    let Some(python) = usd_python() else { return };
    let dir = common::scratch("usd");
    let wav = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let p = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // NTSC film rate: time code k must be frame k at 24000/1001.
    let rate = "24000/1001";
    headmotion(&[
        "synth",
        wav.to_str().unwrap(),
        "-o",
        &p("track.csv"),
        "--fps",
        rate,
        "--seed",
        "3",
    ]);
    for (file, extra) in [
        ("stage.usda", &[][..]),
        ("stage.usdz", &[][..]),
        ("anim.usda", &["--animation-only"][..]),
        ("anim.usdz", &["--animation-only"][..]),
        (
            "anim-arkit.usda",
            &["--animation-only", "--shape-names", "arkit"][..],
        ),
    ] {
        let (track, out) = (p("track.csv"), p(file));
        let mut args = vec!["export", "--track", &track, "-o", &out];
        args.extend_from_slice(&["--fps", rate]);
        args.extend_from_slice(extra);
        headmotion(&args);
    }
    let text = check(
        &python,
        &[
            "validate",
            &p("stage.usda"),
            &p("stage.usdz"),
            &p("anim.usda"),
            &p("anim.usdz"),
            &p("anim-arkit.usda"),
        ],
    );
    assert!(text.contains("validate: OK"), "{text}");
    for file in ["stage.usda", "stage.usdz", "anim.usda", "anim.usdz"] {
        let text = check(&python, &["animation", &p(file), &p("track.csv")]);
        assert!(text.contains(": OK"), "{text}");
    }

    // Skinned, blend-shaped points against our own morph of the same frames.
    let track = headmotion::formats::track_csv::read_track_csv(
        std::fs::File::open(dir.join("track.csv")).unwrap(),
        "track.csv",
    )
    .unwrap();
    let fps = FrameRate::new(24000, 1001).unwrap();
    let frames: Vec<u64> = {
        let n = track.frame_count(fps);
        vec![0, n / 3, n / 2, n - 1]
    };
    let names: Vec<String> = frames.iter().map(|f| f.to_string()).collect();
    let stage = p("stage.usda");
    let mut args = vec!["points", &stage, dir.to_str().unwrap()];
    args.extend(names.iter().map(String::as_str));
    check(&python, &args);
    let rig = common::bundled_rig();
    let map = ShapeMap::new(&rig.shape_names);
    let mut worst = 0f32;
    let mut meshes = 0;
    for &k in &frames {
        let f = track.sample(fps.time_of(k));
        let mut weights = vec![0f32; rig.shape_names.len()];
        map.apply(&f.weights, &mut weights);
        let head = glam::Mat4::from_translation(rig.pivot)
            * glam::Mat4::from_quat(f.pose.to_quat())
            * glam::Mat4::from_translation(-rig.pivot);
        let mut morphed = Vec::new();
        for part in &rig.parts {
            morph_part(part, &weights, &mut morphed);
            let model = match part.attach {
                Attach::Static => glam::Mat4::IDENTITY,
                Attach::Head => head,
                Attach::Eye { centre } => {
                    head * glam::Mat4::from_translation(centre)
                        * glam::Mat4::from_quat(gaze_quat(f.gaze.0, f.gaze.1))
                        * glam::Mat4::from_translation(-centre)
                }
            };
            let file = dir.join(format!("{}-{k}.f32", prim_name(&part.name)));
            let bytes = std::fs::read(&file).unwrap_or_else(|e| {
                panic!(
                    "{}: {e} (no UsdSkel points for part {})",
                    file.display(),
                    part.name
                )
            });
            let theirs: Vec<f32> = bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
                .collect();
            assert_eq!(theirs.len(), morphed.len() * 3, "{}", part.name);
            for (i, v) in morphed.iter().enumerate() {
                let p = glam::Vec3::new(v[0], v[1], v[2]);
                let w = part.head_weights.get(i).copied();
                let ours = match w {
                    Some(w) => p + (head.transform_point3(p) - p) * w,
                    None => model.transform_point3(p),
                };
                let usd = glam::Vec3::from_slice(&theirs[i * 3..i * 3 + 3]);
                worst = worst.max(ours.distance(usd));
            }
            meshes += 1;
        }
    }
    eprintln!(
        "UsdSkel points vs our morph: {meshes} meshes x frames, worst {:.2e} mm",
        worst * 1000.0
    );
    assert!(worst <= 0.05e-3, "worst point {:.4} mm off", worst * 1000.0);
}

/// The exporter's prim name for a part (the bundled head's names are
/// already identifiers and unique).
fn prim_name(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

#[test]
fn unsupported_usd_forms_are_refused_with_exit_2() {
    let dir = common::scratch("usd-refused");
    let wav = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    for (file, extra, says) in [
        ("take.usdc", &[][..], "binary USD"),
        ("take.usd", &[][..], "binary USD"),
        (
            "take.glb",
            &["--animation-only"][..],
            "--animation-only applies",
        ),
        (
            "take.usda",
            &["--shape-names", "arkit"][..],
            "--shape-names applies",
        ),
        (
            "take.json",
            &["--shape-names", "/nonexistent/names.txt"][..],
            "/nonexistent/names.txt",
        ),
    ] {
        let out_path = dir.join(file);
        let mut args = vec![wav.to_str().unwrap(), "-o", out_path.to_str().unwrap()];
        args.insert(0, "export");
        args.extend_from_slice(extra);
        let out = common::run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file} {extra:?}: {err}");
        assert!(err.contains(says), "{file}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out_path.exists(), "{file} was written");
    }
}
