//! Plots for the evaluation report: original and synthesized head angles
//! over time, three stacked panels (pitch, yaw, roll), as PNG.

use crate::motion::Pose;
use std::path::{Path, PathBuf};

/// A plot that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot write the plot: {source}", path.display())]
pub struct PlotError {
    pub path: PathBuf,
    pub source: image::ImageError,
}

/// Three stacked panels (pitch, yaw, roll) of original (blue) and
/// synthesized (orange) angles over time.
pub fn plot_angles(path: &Path, real: &[Pose], synth: &[Pose], rate: f64) -> Result<(), PlotError> {
    let (w, h) = (1200u32, 600u32);
    let mut img = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let panel_h = h / 3;
    let n = real.len().min(synth.len()).max(2);
    let angles: [fn(&Pose) -> f32; 3] = [|p| p.pitch, |p| p.yaw, |p| p.roll];
    for (k, f) in angles.iter().enumerate() {
        let top = k as u32 * panel_h;
        let values: Vec<f32> = real.iter().chain(synth).map(f).collect();
        let lim = values.iter().fold(1.0f32, |a, v| a.max(v.abs())) * 1.1;
        let y_of = |v: f32| top as f32 + panel_h as f32 * (0.5 - 0.5 * v / lim);
        // Zero line and panel border.
        for x in 0..w {
            img.put_pixel(
                x,
                y_of(0.0).clamp(0.0, (h - 1) as f32) as u32,
                image::Rgb([200, 200, 200]),
            );
            img.put_pixel(x, top, image::Rgb([120, 120, 120]));
        }
        // Seconds ticks.
        let seconds = (n as f64 / rate) as u32;
        for s in 0..=seconds {
            let x = (s as f64 * rate / n as f64 * w as f64) as u32;
            for y in top..top + 6 {
                if x < w {
                    img.put_pixel(x, y, image::Rgb([120, 120, 120]));
                }
            }
        }
        for (series, colour) in [(real, [31, 119, 180]), (synth, [255, 127, 14])] {
            let mut prev: Option<(f32, f32)> = None;
            for (i, p) in series.iter().enumerate().take(n) {
                let x = i as f32 / (n - 1) as f32 * (w - 1) as f32;
                let y = y_of(f(p));
                if let Some((px, py)) = prev {
                    let steps = ((x - px).abs().max((y - py).abs()).ceil() as usize).max(1);
                    for s in 0..=steps {
                        let t = s as f32 / steps as f32;
                        let (xx, yy) = (px + (x - px) * t, py + (y - py) * t);
                        if xx >= 0.0 && yy >= 0.0 && (xx as u32) < w && (yy as u32) < h {
                            img.put_pixel(xx as u32, yy as u32, image::Rgb(colour));
                        }
                    }
                }
                prev = Some((x, y));
            }
        }
    }
    img.save(path).map_err(|source| PlotError {
        path: path.to_path_buf(),
        source,
    })
}
