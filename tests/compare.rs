//! `headmotion compare` on folders, as a CI job uses it: every frame of
//! either folder accounted for (missing and extra frames fail and are
//! named), the JSON report, the pixel-count and maximum-error limits, the
//! same verdicts on one thread and several, and one-line errors for paths
//! that are not there.

mod common;

use common::run;
use std::path::Path;

fn write_png(path: &Path, f: impl Fn(u32, u32) -> [u8; 4]) {
    image::RgbaImage::from_fn(96, 64, |x, y| image::Rgba(f(x, y)))
        .save(path)
        .unwrap();
}

fn base(x: u32, y: u32) -> [u8; 4] {
    [(x * 2) as u8, (y * 3) as u8, 90, 255]
}

/// `base` with a red square of `side` pixels at the top left.
fn with_square(side: u32) -> impl Fn(u32, u32) -> [u8; 4] {
    move |x, y| {
        if x < side && y < side {
            [255, 0, 0, 255]
        } else {
            base(x, y)
        }
    }
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json_report(args: &[&str]) -> (Option<i32>, serde_json::Value) {
    let mut all = args.to_vec();
    all.push("--json");
    let o = run(&all);
    let text = stdout(&o);
    let v = serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text}"));
    (o.status.code(), v)
}

/// `compare EXPECTED ACTUAL` with limits loose enough that only missing
/// and extra frames fail, and `extra` flags.
fn loose(expected: &Path, actual: &Path, extra: &[&str]) -> Vec<String> {
    let mut v = vec!["compare".to_string(), s(expected), s(actual)];
    v.extend(["--max-mean", "1", "--max-p99", "1"].map(String::from));
    v.extend(extra.iter().map(|x| x.to_string()));
    v
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Two folders: frames 0–3 alike, frame 2 with a changed square.
fn folders(name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = common::scratch(name);
    let (e, a) = (dir.join("expected"), dir.join("actual"));
    std::fs::create_dir_all(&e).unwrap();
    std::fs::create_dir_all(&a).unwrap();
    for k in 0..4 {
        let n = format!("frame_{k:06}.png");
        write_png(&e.join(&n), base);
        if k == 2 {
            write_png(&a.join(&n), with_square(4));
        } else {
            std::fs::copy(e.join(&n), a.join(&n)).unwrap();
        }
    }
    (e, a)
}

#[test]
fn extra_frames_fail_and_are_named() {
    let (e, a) = folders("compare-extra");
    std::fs::copy(e.join("frame_000000.png"), a.join("frame_000004.png")).unwrap();
    std::fs::copy(e.join("frame_000000.png"), a.join("frame_000005.png")).unwrap();
    let o = run(&refs(&loose(&e, &a, &[])));
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let out = stdout(&o);
    assert!(out.contains("frame_000004.png:  FAIL (not in"), "{out}");
    assert!(out.contains("frame_000005.png:  FAIL"), "{out}");
    assert!(out.contains("4 of 6 images within limits"), "{out}");
    assert!(out.contains("2 extra"), "{out}");
    let (code, v) = json_report(&refs(&loose(&e, &a, &[])));
    assert_eq!(code, Some(1));
    assert_eq!(
        v["summary"]["extra"],
        serde_json::json!(["frame_000004.png", "frame_000005.png"])
    );
    assert_eq!(v["summary"]["missing"], serde_json::json!([]));
    assert_eq!(v["summary"]["total"], 6);
    // The other way round they are missing.
    let (code, v) = json_report(&refs(&loose(&a, &e, &[])));
    assert_eq!(code, Some(1));
    assert_eq!(v["summary"]["missing"].as_array().unwrap().len(), 2);
    assert_eq!(v["frames"][4]["status"], "missing");
    assert_eq!(v["frames"][4]["pass"], false);
}

#[test]
fn json_report_scores_every_frame() {
    let (e, a) = folders("compare-json");
    let (code, v) = json_report(&refs(&loose(&e, &a, &[])));
    assert_eq!(code, Some(0), "{v}");
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f["name"], format!("frame_{k:06}.png"));
        assert_eq!(f["pass"], true);
        if k == 2 {
            assert_eq!(f["status"], "scored");
            assert_eq!(f["differing_pixels"], 16);
            assert!(f["mean"].as_f64().unwrap() > 0.0, "{f}");
            assert!(f["max"].as_f64().unwrap() > 0.3, "{f}");
        } else {
            assert_eq!(f["status"], "identical");
            assert_eq!(f["mean"], 0.0);
        }
    }
    assert_eq!(v["summary"]["identical"], 3);
    assert_eq!(v["summary"]["pass"], true);
}

#[test]
fn pixel_count_and_maximum_error_limits() {
    let (e, a) = folders("compare-limits");
    let code = |extra: &[&str]| run(&refs(&loose(&e, &a, extra))).status.code();
    let (_, report) = json_report(&refs(&loose(&e, &a, &[])));
    let over = report["frames"][2]["pixels_over"].as_u64().unwrap();
    let max = report["frames"][2]["max"].as_f64().unwrap();
    assert!(
        over >= 16,
        "the 16 changed pixels and some around them: {over}"
    );
    assert_eq!(code(&["--max-pixels", &over.to_string()]), Some(0));
    assert_eq!(code(&["--max-pixels", &(over - 1).to_string()]), Some(1));
    assert_eq!(code(&["--max-error", &format!("{}", max + 1e-4)]), Some(0));
    assert_eq!(code(&["--max-error", &format!("{}", max - 1e-3)]), Some(1));
    // A higher threshold counts fewer pixels.
    let (_, high) = json_report(&refs(&loose(&e, &a, &["--pixel-threshold", "0.9"])));
    assert!(high["frames"][2]["pixels_over"].as_u64().unwrap() < over);
}

#[test]
fn one_thread_and_several_agree() {
    let (e, a) = folders("compare-threads");
    write_png(&a.join("frame_000001.png"), with_square(9));
    let (_, one) = json_report(&["compare", &s(&e), &s(&a), "--jobs", "1"]);
    let (_, four) = json_report(&["compare", &s(&e), &s(&a), "--jobs", "4"]);
    assert_eq!(one["frames"], four["frames"]);
    assert_eq!(one["summary"], four["summary"]);
}

#[test]
fn same_pixels_in_other_bytes_score_zero() {
    let dir = common::scratch("compare-reencoded");
    let (p, q) = (dir.join("a.png"), dir.join("b.png"));
    write_png(&p, base);
    // The same pixels, stored as 8-bit RGB instead of RGBA.
    let rgb = image::RgbImage::from_fn(96, 64, |x, y| {
        let [r, g, b, _] = base(x, y);
        image::Rgb([r, g, b])
    });
    rgb.save(&q).unwrap();
    assert_ne!(std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
    let (code, v) = json_report(&[
        "compare",
        &s(&p),
        &s(&q),
        "--max-mean",
        "0",
        "--max-p99",
        "0",
    ]);
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(v["frames"][0]["status"], "scored");
    assert_eq!(v["frames"][0]["differing_pixels"], 0);
}

#[test]
fn paths_that_are_not_there_or_not_alike() {
    let dir = common::scratch("compare-paths");
    let p = dir.join("a.png");
    write_png(&p, base);
    let nope = dir.join("nope");
    for (args, needle) in [
        (
            vec![s(&p), s(&nope)],
            format!("{}: no such file or folder", nope.display()),
        ),
        (
            vec![s(&nope), s(&p)],
            format!("{}: no such file or folder", nope.display()),
        ),
        (
            vec![s(&p), s(&dir)],
            "compare two images or two folders".to_string(),
        ),
    ] {
        let o = run(&["compare", &args[0], &args[1]]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(&needle), "`{needle}` not in {err}");
    }
    // A file that is not an image is bad input, even when both are alike.
    let (x, y) = (dir.join("x.png"), dir.join("y.png"));
    std::fs::write(&x, b"not a picture").unwrap();
    std::fs::write(&y, b"not a picture").unwrap();
    let o = run(&["compare", &s(&x), &s(&y)]);
    assert_eq!(o.status.code(), Some(2));
}
