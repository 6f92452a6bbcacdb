//! Image comparison with NVIDIA FLIP, for regression tests of rendered
//! frames: two PNGs, or two folders of frames, scored by the mean and the
//! 99th percentile of the per-pixel FLIP error (0 = identical, 1 = as
//! different as it gets), at FLIP's default 67 pixels per degree.
//!
//! Images with alpha are composited over black first, so coverage
//! differences count as colour differences.

use image::{RgbImage, RgbaImage};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{path}: {message}")]
    Input { path: PathBuf, message: String },
}

/// FLIP statistics of one image pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlipScore {
    pub mean: f32,
    pub p99: f32,
    pub max: f32,
    /// Pixels whose RGBA bytes differ at all.
    pub differing_pixels: u64,
}

/// Outcome for one pair in a comparison.
#[derive(Debug)]
pub enum PairResult {
    Scored(FlipScore),
    /// The pair cannot be scored (missing frame, different size).
    Mismatch(String),
}

fn composite(img: &RgbaImage) -> Vec<u8> {
    img.pixels()
        .flat_map(|p| {
            let a = p[3] as u32;
            [0, 1, 2].map(|c| ((p[c] as u32 * a + 127) / 255) as u8)
        })
        .collect()
}

/// Scores two same-size images; also returns FLIP's error map in the
/// magma colour scale.
pub fn flip_images(expected: &RgbaImage, actual: &RgbaImage) -> (FlipScore, RgbImage) {
    let (w, h) = expected.dimensions();
    let differing_pixels = expected
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .count() as u64;
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &composite(expected));
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &composite(actual));
    let error_map = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut values = error_map.to_vec();
    let mean = (values.iter().map(|v| *v as f64).sum::<f64>() / values.len().max(1) as f64) as f32;
    values.sort_by(|a, b| a.total_cmp(b));
    let pick = |q: f64| {
        if values.is_empty() {
            0.0
        } else {
            values[((values.len() - 1) as f64 * q).round() as usize]
        }
    };
    let visual = error_map.apply_color_lut(&nv_flip::magma_lut());
    let diff = RgbImage::from_raw(w, h, visual.to_vec()).unwrap_or_else(|| RgbImage::new(w, h));
    (
        FlipScore {
            mean,
            p99: pick(0.99),
            max: pick(1.0),
            differing_pixels,
        },
        diff,
    )
}

/// Reads a PNG (or any image the `image` crate decodes) as RGBA.
pub fn read_image(path: &Path) -> Result<RgbaImage, CompareError> {
    image::open(path)
        .map(|i| i.to_rgba8())
        .map_err(|e| CompareError::Input {
            path: path.to_path_buf(),
            message: format!("cannot read image: {e}"),
        })
}

/// Compares two images, or two folders of PNG frames (every PNG of
/// `expected` must exist in `actual`). Returns one result per pair, and
/// writes FLIP maps to `diff` (a file for two images, a folder for two
/// folders) when given.
pub fn compare_paths(
    expected: &Path,
    actual: &Path,
    diff: Option<&Path>,
) -> Result<Vec<(String, PairResult)>, CompareError> {
    let input = |path: &Path, message: String| CompareError::Input {
        path: path.to_path_buf(),
        message,
    };
    let pairs: Vec<(String, PathBuf, PathBuf, Option<PathBuf>)> =
        match (expected.is_dir(), actual.is_dir()) {
            (true, true) => {
                let mut names: Vec<String> = std::fs::read_dir(expected)
                    .map_err(|e| input(expected, format!("cannot list: {e}")))?
                    .filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| n.to_ascii_lowercase().ends_with(".png"))
                    .collect();
                names.sort();
                if names.is_empty() {
                    return Err(input(expected, "no PNG files to compare".into()));
                }
                if let Some(d) = diff {
                    std::fs::create_dir_all(d)
                        .map_err(|e| input(d, format!("cannot create: {e}")))?;
                }
                names
                    .into_iter()
                    .map(|n| {
                        let d = diff.map(|d| d.join(&n));
                        (n.clone(), expected.join(&n), actual.join(&n), d)
                    })
                    .collect()
            }
            (false, false) => {
                for p in [expected, actual] {
                    if !p.is_file() {
                        return Err(input(p, "no such image".into()));
                    }
                }
                vec![(
                    actual.display().to_string(),
                    expected.to_path_buf(),
                    actual.to_path_buf(),
                    diff.map(Path::to_path_buf),
                )]
            }
            _ => {
                return Err(input(
                    actual,
                    "compare needs two images or two folders, not one of each".into(),
                ))
            }
        };
    let mut results = Vec::new();
    for (name, e, a, d) in pairs {
        let exp = read_image(&e)?;
        if !a.exists() {
            results.push((
                name,
                PairResult::Mismatch(format!("{} is missing", a.display())),
            ));
            continue;
        }
        let act = read_image(&a)?;
        if exp.dimensions() != act.dimensions() {
            let (ew, eh) = exp.dimensions();
            let (aw, ah) = act.dimensions();
            results.push((
                name,
                PairResult::Mismatch(format!("size {aw}x{ah}, expected {ew}x{eh}")),
            ));
            continue;
        }
        let (score, map) = flip_images(&exp, &act);
        if let Some(d) = d {
            map.save(&d)
                .map_err(|err| input(&d, format!("cannot write: {err}")))?;
        }
        results.push((name, PairResult::Scored(score)));
    }
    Ok(results)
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
    }
}
