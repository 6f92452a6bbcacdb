//! Image comparison with NVIDIA FLIP, for regression tests of rendered
//! frames: two PNGs, or two folders of frames, scored by the mean, the 99th
//! percentile and the maximum of the per-pixel FLIP error (0 = identical,
//! 1 = as different as it gets), at FLIP's default 67 pixels per degree,
//! and by how many pixels lie over a threshold.
//!
//! Folders are matched by file name, and every PNG of either folder is
//! accounted for: a frame only in the expected folder is missing, one only
//! in the actual folder is extra, and both fail. Pairs are scored on several
//! threads. Most pairs in a golden test are identical, so the work per pair
//! is kept to what its difference needs: identical bytes are not decoded,
//! identical pixels are not filtered, and FLIP runs only on the rectangle
//! around the differing pixels, grown by a margin wider than FLIP's filters
//! reach (pixels farther than that from any change score exactly 0, so the
//! statistics of the whole image follow from the rectangle's). Tests check
//! the cropped score against FLIP on the whole image.
//!
//! FLIP itself is [`crate::flip`], which equals the reference
//! implementation's map bit for bit and is faster; `nv_flip` still draws
//! the magma maps.
//!
//! Images with alpha are composited over black first, so coverage
//! differences count as colour differences.

use image::{RgbImage, RgbaImage};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{path}: {message}")]
    Input { path: PathBuf, message: String },
}

fn input(path: &Path, message: impl Into<String>) -> CompareError {
    CompareError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// FLIP statistics of one image pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlipScore {
    pub mean: f32,
    pub p99: f32,
    pub max: f32,
    /// Pixels whose RGBA bytes differ at all.
    pub differing_pixels: u64,
    /// Pixels whose FLIP error is over the threshold the comparison was
    /// asked for (see [`CompareOptions::pixel_threshold`]).
    pub pixels_over: u64,
}

impl FlipScore {
    /// The score of two identical images.
    pub const ZERO: FlipScore = FlipScore {
        mean: 0.0,
        p99: 0.0,
        max: 0.0,
        differing_pixels: 0,
        pixels_over: 0,
    };
}

/// Outcome for one name in a comparison.
#[derive(Clone, Debug, PartialEq)]
pub enum PairResult {
    /// Both files hold the same bytes; nothing was decoded.
    Identical,
    /// Scored with FLIP (or found pixel-identical after decoding).
    Scored(FlipScore),
    /// In the expected folder only.
    Missing,
    /// In the actual folder only.
    Extra,
    /// Both exist but differ in size: `(expected, actual)`.
    Size((u32, u32), (u32, u32)),
}

impl PairResult {
    /// The FLIP score, where the pair could be scored.
    pub fn score(&self) -> Option<FlipScore> {
        match self {
            PairResult::Identical => Some(FlipScore::ZERO),
            PairResult::Scored(s) => Some(*s),
            _ => None,
        }
    }
}

/// How to compare.
#[derive(Clone, Debug)]
pub struct CompareOptions {
    /// Write FLIP maps here: a PNG for two images, a folder for two folders
    /// (one map per pair whose pixels differ).
    pub diff: Option<PathBuf>,
    /// A pixel counts in [`FlipScore::pixels_over`] when its FLIP error is
    /// above this (0..1).
    pub pixel_threshold: f32,
    /// Threads scoring pairs (at least 1).
    pub threads: usize,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            diff: None,
            pixel_threshold: 0.1,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

fn composite(img: &RgbaImage) -> Vec<u8> {
    img.pixels()
        .flat_map(|p| {
            let a = p[3] as u32;
            [0, 1, 2].map(|c| ((p[c] as u32 * a + 127) / 255) as u8)
        })
        .collect()
}

/// FLIP's error map of two same-size images, whole (the plain reference
/// that the cropped path is checked against), on `threads` threads.
fn flip_map(expected: &RgbaImage, actual: &RgbaImage, threads: usize) -> Vec<f32> {
    let (w, h) = expected.dimensions();
    crate::flip::error_map(
        &composite(expected),
        &composite(actual),
        w as usize,
        h as usize,
        threads,
    )
}

/// Statistics of an error map whose `values` are the non-zero-able part
/// of an image of `total` pixels (the rest scoring exactly 0).
fn statistics(mut values: Vec<f32>, total: usize, differing: u64, threshold: f32) -> FlipScore {
    let mean = (values.iter().map(|v| *v as f64).sum::<f64>() / total.max(1) as f64) as f32;
    let pixels_over = values.iter().filter(|v| **v > threshold).count() as u64;
    let zeros = total - values.len();
    // The k-th smallest of the whole image, from a partial selection among
    // the values (the zeros outside them come first).
    let mut pick = |q: f64| {
        if total == 0 {
            return 0.0;
        }
        let k = ((total - 1) as f64 * q).round() as usize;
        if k < zeros {
            0.0
        } else {
            *values
                .select_nth_unstable_by(k - zeros, |a, b| a.total_cmp(b))
                .1
        }
    };
    FlipScore {
        mean,
        p99: pick(0.99),
        max: pick(1.0),
        differing_pixels: differing,
        pixels_over,
    }
}

/// Scores two same-size images over the whole frame; also returns FLIP's
/// error map in the magma colour scale. The pixel threshold is 0.1.
pub fn flip_images(expected: &RgbaImage, actual: &RgbaImage) -> (FlipScore, RgbImage) {
    let (w, h) = expected.dimensions();
    let differing = expected
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .count() as u64;
    let threads = CompareOptions::default().threads;
    let map = flip_map(expected, actual, threads);
    let image = magma(&map, w, h);
    let score = statistics(map, (w * h) as usize, differing, 0.1);
    (score, image)
}

/// An error map in FLIP's magma colour scale.
fn magma(map: &[f32], w: u32, h: u32) -> RgbImage {
    let map = nv_flip::FlipImageFloat::with_data(w, h, map);
    let visual = map.apply_color_lut(&nv_flip::magma_lut());
    RgbImage::from_raw(w, h, visual.to_vec()).unwrap_or_else(|| RgbImage::new(w, h))
}

/// How far FLIP's error at a pixel can depend on other pixels, at 67
/// pixels per degree: its spatial filter reaches 10 pixels and its feature
/// filter 9. A crop grown by twice this around every change holds every
/// pixel with a non-zero error and all the pixels those read.
const FLIP_REACH: u32 = 12;

/// The smallest rectangle `(x0, y0, x1, y1)` (exclusive ends) holding
/// every pixel that differs, and their count; `None` when none differs.
fn changed_box(expected: &RgbaImage, actual: &RgbaImage) -> Option<((u32, u32, u32, u32), u64)> {
    let (w, _) = expected.dimensions();
    let (a, b) = (expected.as_raw(), actual.as_raw());
    let row = w as usize * 4;
    let mut found: Option<(u32, u32, u32, u32)> = None;
    let mut count = 0u64;
    for (y, (ra, rb)) in a.chunks_exact(row).zip(b.chunks_exact(row)).enumerate() {
        if ra == rb {
            continue;
        }
        for (x, (pa, pb)) in ra.chunks_exact(4).zip(rb.chunks_exact(4)).enumerate() {
            if pa != pb {
                count += 1;
                let (x, y) = (x as u32, y as u32);
                found = Some(match found {
                    None => (x, y, x + 1, y + 1),
                    Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1)),
                });
            }
        }
    }
    found.map(|b| (b, count))
}

/// Scores two same-size images as [`flip_images`] does, running FLIP only
/// on the part around the changes, on `threads` threads. The map, when
/// asked for, covers the whole frame (black where the error is 0).
pub fn flip_cropped(
    expected: &RgbaImage,
    actual: &RgbaImage,
    threshold: f32,
    want_map: bool,
    threads: usize,
) -> (FlipScore, Option<RgbImage>) {
    let (w, h) = expected.dimensions();
    let Some(((x0, y0, x1, y1), differing)) = changed_box(expected, actual) else {
        let map = want_map.then(|| RgbImage::from_pixel(w, h, zero_colour()));
        return (FlipScore::ZERO, map);
    };
    let m = 2 * FLIP_REACH;
    let (cx0, cy0) = (x0.saturating_sub(m), y0.saturating_sub(m));
    let (cx1, cy1) = ((x1 + m).min(w), (y1 + m).min(h));
    let (cw, ch) = (cx1 - cx0, cy1 - cy0);
    let crop = |img: &RgbaImage| image::imageops::crop_imm(img, cx0, cy0, cw, ch).to_image();
    let map = flip_map(&crop(expected), &crop(actual), threads);
    let full = want_map.then(|| {
        let part = magma(&map, cw, ch);
        let mut out = RgbImage::from_pixel(w, h, zero_colour());
        image::imageops::replace(&mut out, &part, cx0 as i64, cy0 as i64);
        out
    });
    let score = statistics(map, (w * h) as usize, differing, threshold);
    (score, full)
}

/// The magma colour of error 0 (FLIP's scale starts near black, not at it).
fn zero_colour() -> image::Rgb<u8> {
    static ZERO: std::sync::OnceLock<image::Rgb<u8>> = std::sync::OnceLock::new();
    *ZERO.get_or_init(|| {
        let rgb = nv_flip::FlipImageFloat::new(1, 1)
            .apply_color_lut(&nv_flip::magma_lut())
            .to_vec();
        image::Rgb([rgb[0], rgb[1], rgb[2]])
    })
}

/// Reads a PNG (or any image the `image` crate decodes) as RGBA.
pub fn read_image(path: &Path) -> Result<RgbaImage, CompareError> {
    image::open(path)
        .map(|i| i.to_rgba8())
        .map_err(|e| input(path, format!("cannot read image: {e}")))
}

fn decode(path: &Path, bytes: &[u8]) -> Result<RgbaImage, CompareError> {
    image::load_from_memory(bytes)
        .map(|i| i.into_rgba8())
        .map_err(|e| input(path, format!("cannot read image: {e}")))
}

/// Compares one pair of files that both exist.
fn compare_files(
    expected: &Path,
    actual: &Path,
    diff: Option<&Path>,
    threshold: f32,
    threads: usize,
) -> Result<PairResult, CompareError> {
    let read = |p: &Path| std::fs::read(p).map_err(|e| input(p, format!("cannot read: {e}")));
    let (eb, ab) = (read(expected)?, read(actual)?);
    if eb == ab {
        // Same bytes: the same picture, if it is one. A golden set of files
        // that are not images must not pass, and checking the signature is
        // cheap; anything else is decoded once to make sure.
        if !eb.starts_with(b"\x89PNG\r\n\x1a\n") {
            decode(expected, &eb)?;
        }
        return Ok(PairResult::Identical);
    }
    let (exp, act) = (decode(expected, &eb)?, decode(actual, &ab)?);
    if exp.dimensions() != act.dimensions() {
        return Ok(PairResult::Size(exp.dimensions(), act.dimensions()));
    }
    let (score, map) = flip_cropped(&exp, &act, threshold, diff.is_some(), threads);
    if let (Some(d), Some(map)) = (diff, map) {
        if score.differing_pixels > 0 {
            map.save(d)
                .map_err(|err| input(d, format!("cannot write: {err}")))?;
        }
    }
    Ok(PairResult::Scored(score))
}

/// The PNG names in a folder, sorted.
fn png_names(dir: &Path) -> Result<BTreeSet<String>, CompareError> {
    Ok(std::fs::read_dir(dir)
        .map_err(|e| input(dir, format!("cannot list: {e}")))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file() || t.is_symlink()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.to_ascii_lowercase().ends_with(".png"))
        .collect())
}

fn kind(path: &Path) -> Result<bool, CompareError> {
    match std::fs::metadata(path) {
        Ok(m) => Ok(m.is_dir()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(input(path, "no such file or folder"))
        }
        Err(e) => Err(input(path, format!("cannot open: {e}"))),
    }
}

/// Compares two images, or two folders of PNG frames (every PNG of
/// either folder is accounted for). Returns one result per name, sorted by
/// name; unreadable images are errors.
pub fn compare_paths(
    expected: &Path,
    actual: &Path,
    options: &CompareOptions,
) -> Result<Vec<(String, PairResult)>, CompareError> {
    let diff = options.diff.as_deref();
    match (kind(expected)?, kind(actual)?) {
        (false, false) => {
            let threads = options.threads.max(1);
            let r = compare_files(expected, actual, diff, options.pixel_threshold, threads)?;
            Ok(vec![(actual.display().to_string(), r)])
        }
        (true, true) => compare_folders(expected, actual, options),
        (e, _) => {
            let what = |d: bool| if d { "a folder" } else { "a file" };
            Err(input(
                actual,
                format!(
                    "is {} but {} is {}: compare two images or two folders",
                    what(!e),
                    expected.display(),
                    what(e)
                ),
            ))
        }
    }
}

fn compare_folders(
    expected: &Path,
    actual: &Path,
    options: &CompareOptions,
) -> Result<Vec<(String, PairResult)>, CompareError> {
    let (en, an) = (png_names(expected)?, png_names(actual)?);
    if en.is_empty() && an.is_empty() {
        return Err(input(expected, "no PNG files to compare"));
    }
    if let Some(d) = &options.diff {
        std::fs::create_dir_all(d).map_err(|e| input(d, format!("cannot create: {e}")))?;
    }
    let names: Vec<&String> = en.union(&an).collect();
    let slots: Vec<Option<Result<PairResult, CompareError>>> =
        std::iter::repeat_with(|| None).take(names.len()).collect();
    let results = Mutex::new(slots);
    let next = AtomicUsize::new(0);
    let failed = std::sync::atomic::AtomicBool::new(false);
    let threads = options.threads.clamp(1, names.len().max(1));
    // The workers take names from a shared counter until none are left;
    // each scores its pair on one thread, except in the last round, where
    // fewer pairs than workers are left and a pair may use them all.
    let inner = |i: usize| {
        if names.len() - i < threads {
            options.threads.max(1)
        } else {
            1
        }
    };
    let work = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= names.len() || failed.load(Ordering::Relaxed) {
            break;
        }
        let name = names[i];
        let r = match (en.contains(name), an.contains(name)) {
            (true, false) => Ok(PairResult::Missing),
            (false, true) => Ok(PairResult::Extra),
            _ => {
                let d = options.diff.as_ref().map(|d| d.join(name));
                compare_files(
                    &expected.join(name),
                    &actual.join(name),
                    d.as_deref(),
                    options.pixel_threshold,
                    inner(i),
                )
            }
        };
        if r.is_err() {
            failed.store(true, Ordering::Relaxed);
        }
        results.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(r);
    };
    crate::parallel::fan_out(threads, |_| work());
    let results = results.into_inner().unwrap_or_else(|p| p.into_inner());
    // After an error the workers stop, leaving later names unscored; the
    // first error in name order is returned.
    let mut out = Vec::with_capacity(names.len());
    for (name, r) in names.into_iter().zip(results) {
        if let Some(r) = r {
            out.push((name.clone(), r?));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_score_zero() {
        let img = RgbaImage::from_fn(32, 32, |x, y| {
            image::Rgba([x as u8 * 8, y as u8 * 8, 100, 255])
        });
        let (s, _) = flip_images(&img, &img);
        assert_eq!(s.mean, 0.0);
        assert_eq!(s.p99, 0.0);
        assert_eq!(s.differing_pixels, 0);
        assert_eq!(flip_cropped(&img, &img, 0.1, false, 1).0, FlipScore::ZERO);
    }

    #[test]
    fn a_changed_block_scores_above_zero() {
        let a = RgbaImage::from_pixel(32, 32, image::Rgba([128, 128, 128, 255]));
        let mut b = a.clone();
        for y in 0..8 {
            for x in 0..8 {
                b.put_pixel(x, y, image::Rgba([255, 0, 0, 255]));
            }
        }
        let (s, _) = flip_images(&a, &b);
        assert!(s.mean > 0.01, "{s:?}");
        assert!(s.max > 0.3, "{s:?}");
        assert_eq!(s.differing_pixels, 64);
        assert!(s.pixels_over >= 64, "{s:?}");
    }

    /// A textured frame with a few small changes far apart, and one near
    /// an edge: the cropped score must equal FLIP on the whole frame.
    #[test]
    fn cropped_flip_equals_whole_frame_flip() {
        let a = RgbaImage::from_fn(300, 200, |x, y| {
            let v = ((x * 7 + y * 13) % 251) as u8;
            image::Rgba([v, (x % 200) as u8, (y % 180) as u8, 255])
        });
        for changes in [
            vec![(150u32, 100u32)],
            vec![(40, 30), (41, 31), (60, 90)],
            vec![(0, 0), (299, 199)],
            vec![(120, 2), (200, 150)],
        ] {
            let mut b = a.clone();
            for &(cx, cy) in &changes {
                for y in cy.saturating_sub(2)..(cy + 3).min(200) {
                    for x in cx.saturating_sub(2)..(cx + 3).min(300) {
                        b.put_pixel(x, y, image::Rgba([255, 20, 200, 255]));
                    }
                }
            }
            let (whole, whole_map) = flip_images(&a, &b);
            let (cropped, map) = flip_cropped(&a, &b, 0.1, true, 2);
            assert_eq!(whole, cropped, "changes at {changes:?}");
            assert!(whole.mean > 0.0);
            assert_eq!(map.as_ref(), Some(&whole_map), "maps at {changes:?}");
        }
    }

    #[test]
    fn percentiles_count_the_zero_pixels_outside_the_crop() {
        // 98 zeros, then 0.5 and 1.0: the 99th percentile is index 98.
        let s = statistics(vec![0.5, 1.0], 100, 2, 0.1);
        assert_eq!(s.p99, 0.5);
        assert_eq!(s.max, 1.0);
        assert!((s.mean - 0.015).abs() < 1e-7);
        assert_eq!(s.pixels_over, 2);
        let s = statistics(vec![0.5, 1.0], 1000, 2, 0.1);
        assert_eq!(s.p99, 0.0);
    }
}
