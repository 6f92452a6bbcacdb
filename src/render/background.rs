//! What lies behind the head when the background is not one flat colour:
//! a vertical gradient or an image file, laid under the frame after
//! readback (the GPU clears to transparent for them). Both are made once
//! per renderer at the output size, so each frame only blends.
//!
//! An image is decoded as sRGB, taken to linear light, cropped about its
//! centre to the frame's aspect and resampled to cover the frame
//! (triangle filter, in linear light, so a downscaled pattern keeps its
//! brightness), then encoded back to sRGB. The image's own alpha is
//! ignored. Everything is plain single-threaded float arithmetic, so the
//! backdrop, like the frames, is the same on every machine.

use crate::face::srgb_to_linear;
use image::imageops::{self, FilterType};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An image file to lay behind the head: its pixels in linear light.
#[derive(Clone, PartialEq)]
pub struct BackgroundImage {
    path: PathBuf,
    linear: Arc<image::Rgb32FImage>,
}

impl std::fmt::Debug for BackgroundImage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BackgroundImage({}, {}x{})",
            self.path.display(),
            self.linear.width(),
            self.linear.height()
        )
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BackgroundError {
    #[error("{}: cannot read the background image: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a readable PNG or JPEG image ({reason})", path.display())]
    Decode { path: PathBuf, reason: String },
    #[error("{}: the image has no pixels", path.display())]
    Empty { path: PathBuf },
}

impl BackgroundImage {
    /// Reads and decodes a PNG or JPEG (8 or 16 bits, grey or colour,
    /// with or without alpha; palettes expanded), taken as sRGB.
    pub fn open(path: &Path) -> Result<Self, BackgroundError> {
        let bytes = std::fs::read(path).map_err(|source| BackgroundError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let decoded = image::load_from_memory(&bytes).map_err(|e| BackgroundError::Decode {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        if decoded.width() == 0 || decoded.height() == 0 {
            return Err(BackgroundError::Empty {
                path: path.to_path_buf(),
            });
        }
        let mut linear = decoded.to_rgb32f();
        for v in linear.iter_mut() {
            *v = srgb_decode(*v);
        }
        Ok(BackgroundImage {
            path: path.to_path_buf(),
            linear: Arc::new(linear),
        })
    }

    /// Makes one from linear-light RGB pixels, row by row (for tests and
    /// callers with pixels already in memory). None when the sizes disagree
    /// or the image is empty.
    pub fn from_linear(width: u32, height: u32, rgb: Vec<f32>) -> Option<Self> {
        let image = image::Rgb32FImage::from_raw(width, height, rgb)?;
        (width > 0 && height > 0).then(|| BackgroundImage {
            path: PathBuf::from("(in memory)"),
            linear: Arc::new(image),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The image scaled (uniformly) to cover `width`×`height` and cropped
    /// about its centre: sRGB codes as floats 0..255, row by row.
    fn cover(&self, width: u32, height: u32) -> Vec<[f32; 3]> {
        let (w, h) = self.linear.dimensions();
        let scale = (width as f64 / w as f64).max(height as f64 / h as f64);
        // The source rectangle that maps onto the frame.
        let cw = ((width as f64 / scale).round() as u32).clamp(1, w);
        let ch = ((height as f64 / scale).round() as u32).clamp(1, h);
        let crop = imageops::crop_imm(self.linear.as_ref(), (w - cw) / 2, (h - ch) / 2, cw, ch);
        let scaled = imageops::resize(&*crop, width, height, FilterType::Triangle);
        scaled
            .pixels()
            .map(|p| std::array::from_fn(|c| (srgb_encode(p.0[c] as f64) * 255.0) as f32))
            .collect()
    }
}

/// What a renderer lays under each frame: sRGB codes as floats 0..255,
/// one per row (a gradient) or one per pixel (an image).
pub(super) enum Backdrop {
    Rows(Vec<[f32; 3]>),
    Pixels(Vec<[f32; 3]>),
}

impl Backdrop {
    /// A vertical gradient from `top` to `bottom` (interpolated in linear
    /// light) over `height` rows.
    pub(super) fn gradient(top: [u8; 3], bottom: [u8; 3], height: u32) -> Self {
        let rows = height as usize;
        Backdrop::Rows(
            (0..rows)
                .map(|y| {
                    let t = if rows > 1 {
                        y as f64 / (rows - 1) as f64
                    } else {
                        0.0
                    };
                    std::array::from_fn(|c| {
                        let lin =
                            srgb_to_linear(top[c]) * (1.0 - t) + srgb_to_linear(bottom[c]) * t;
                        (srgb_encode(lin) * 255.0) as f32
                    })
                })
                .collect(),
        )
    }

    pub(super) fn image(image: &BackgroundImage, width: u32, height: u32) -> Self {
        Backdrop::Pixels(image.cover(width, height))
    }

    /// Lays the frame (straight alpha, sRGB) over the backdrop, leaving it
    /// opaque.
    pub(super) fn composite(&self, rgba: &mut [u8], width: usize) {
        let width = width.max(1);
        for (y, row) in rgba.chunks_exact_mut(4 * width).enumerate() {
            for (x, px) in row.chunks_exact_mut(4).enumerate() {
                if px[3] == 255 {
                    continue;
                }
                let bg = match self {
                    Backdrop::Rows(rows) => rows[y],
                    Backdrop::Pixels(pixels) => pixels[y * width + x],
                };
                let a = px[3] as f64 / 255.0;
                for (p, b) in px[..3].iter_mut().zip(bg) {
                    *p = (*p as f64 * a + b as f64 * (1.0 - a)).round() as u8;
                }
                px[3] = 255;
            }
        }
    }
}

/// The sRGB transfer function, linear light to code (both 0..1).
pub(super) fn srgb_encode(lin: f64) -> f64 {
    let enc = if lin <= 0.003_130_8 {
        lin * 12.92
    } else {
        1.055 * lin.min(1.0).powf(1.0 / 2.4) - 0.055
    };
    enc.clamp(0.0, 1.0)
}

/// The sRGB code (0..1) to linear light.
fn srgb_decode(code: f32) -> f32 {
    if code <= 0.040_45 {
        code / 12.92
    } else {
        ((code + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wide_image_covers_a_square_frame_by_its_middle() {
        // 4×2, each row black, red, green, black (linear); a 2×2 frame
        // shows the middle two columns, red on the left, green on the right.
        let row = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        let image = BackgroundImage::from_linear(4, 2, [row, row].concat()).unwrap();
        let px = image.cover(2, 2);
        assert_eq!(px.len(), 4);
        for row in 0..2 {
            let (l, r) = (px[row * 2], px[row * 2 + 1]);
            assert!(l[0] > 200.0 && l[1] < 60.0, "left {l:?}");
            assert!(r[1] > 200.0 && r[0] < 60.0, "right {r:?}");
        }
    }

    #[test]
    fn downscaling_averages_in_linear_light() {
        // A fine black-and-white checker shrunk 8 times is mid grey in
        // linear light (sRGB code about 188), not the code average 128.
        let (w, h) = (64, 64);
        let rgb: Vec<f32> = (0..w * h)
            .flat_map(|i| {
                let v = ((i % w + i / w) % 2) as f32;
                [v, v, v]
            })
            .collect();
        let image = BackgroundImage::from_linear(w, h, rgb).unwrap();
        for p in image.cover(8, 8) {
            assert!((p[0] - 188.0).abs() < 6.0, "{p:?}");
        }
    }

    #[test]
    fn compositing_keeps_the_head_and_fills_the_rest() {
        let backdrop = Backdrop::Pixels(vec![[10.0, 20.0, 30.0], [200.0, 100.0, 50.0]]);
        let mut rgba = vec![255, 255, 255, 255, 0, 0, 0, 0];
        backdrop.composite(&mut rgba, 2);
        assert_eq!(rgba, vec![255, 255, 255, 255, 200, 100, 50, 255]);
    }

    #[test]
    fn a_file_that_is_not_an_image_is_named_in_the_error() {
        let path =
            std::env::temp_dir().join(format!("look2-not-an-image-{}.png", std::process::id()));
        std::fs::write(&path, b"not a png").unwrap();
        let e = BackgroundImage::open(&path).unwrap_err().to_string();
        std::fs::remove_file(&path).ok();
        assert!(
            e.contains("look2-not-an-image") && e.contains("PNG or JPEG"),
            "{e}"
        );
        let missing = BackgroundImage::open(Path::new("/nonexistent/bg.jpg")).unwrap_err();
        assert!(missing
            .to_string()
            .starts_with("/nonexistent/bg.jpg: cannot read"));
    }
}
