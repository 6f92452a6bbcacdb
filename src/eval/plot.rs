//! Plots for the evaluation report: original and synthesized head angles
//! over time, three stacked panels (pitch, yaw, roll) with axes, labels and
//! a legend, drawn by `plotters` into a PNG. The label font (DejaVu Sans
//! Mono, `assets/fonts/`) is embedded, so plots look the same on every
//! machine and need no system fonts.

use crate::motion::Pose;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The embedded label font.
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");
/// The family name the font is registered under.
const FAMILY: &str = "headmotion-mono";

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot write the plot: {message}", path.display())]
pub struct PlotError {
    pub path: PathBuf,
    pub message: String,
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Registration fails only for bytes that are not a font; the label
        // text is then left out, the curves still drawn.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);

/// Three stacked panels (pitch, yaw, roll) of original (blue) and
/// synthesized (orange) angles over time, `rate` frames per second.
pub fn plot_angles(path: &Path, real: &[Pose], synth: &[Pose], rate: f64) -> Result<(), PlotError> {
    register_font();
    let fail = |e: &dyn std::fmt::Display| PlotError {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let root = BitMapBackend::new(path, (1200, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let panels = root.split_evenly((3, 1));
    let n = real.len().min(synth.len()).max(2);
    let seconds = (n - 1) as f64 / rate;
    type Angle = fn(&Pose) -> f32;
    let angles: [(&str, Angle); 3] = [
        ("pitch", |p| p.pitch),
        ("yaw", |p| p.yaw),
        ("roll", |p| p.roll),
    ];
    for (k, (panel, (name, angle))) in panels.iter().zip(angles).enumerate() {
        let lim = real
            .iter()
            .chain(synth)
            .map(angle)
            .fold(1.0f32, |a, v| a.max(v.abs())) as f64
            * 1.1;
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .x_label_area_size(if k == 2 { 36 } else { 18 })
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..seconds.max(1e-3), -lim..lim)
            .map_err(|e| fail(&e))?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(RGBColor(235, 235, 235))
            .label_style((FAMILY, 13))
            .y_desc(format!("{name} °"))
            .axis_desc_style((FAMILY, 14));
        if k == 2 {
            mesh.x_desc("time, s");
        }
        mesh.draw().map_err(|e| fail(&e))?;
        for (series, colour, label) in [(real, BLUE, "original"), (synth, ORANGE, "synthesized")] {
            let points = series
                .iter()
                .take(n)
                .enumerate()
                .map(|(i, p)| (i as f64 / rate, angle(p) as f64));
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(1)))
                .map_err(|e| fail(&e))?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour));
        }
        if k == 0 {
            chart
                .configure_series_labels()
                .label_font((FAMILY, 13))
                .background_style(WHITE.mix(0.8))
                .border_style(RGBColor(180, 180, 180))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| fail(&e))?;
        }
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plots_are_drawn_with_both_colours_and_labels() {
        let dir = std::env::temp_dir().join(format!("headmotion-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("angles.png");
        let real: Vec<Pose> = (0..600)
            .map(|i| Pose::new((i as f32 * 0.02).sin() * 5.0, 3.0, -2.0))
            .collect();
        let synth: Vec<Pose> = real.iter().map(|p| Pose::new(-p.pitch, 1.0, 1.0)).collect();
        plot_angles(&path, &real, &synth, 120.0).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (1200, 720));
        let has = |c: [u8; 3]| img.pixels().any(|p| p.0 == c);
        assert!(
            has([31, 119, 180]) && has([255, 127, 14]),
            "both series drawn"
        );
        // Text and axes: dark pixels in the label area left of the first panel.
        let dark = (0..56)
            .flat_map(|x| (0..240).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|v| *v < 100))
            .count();
        assert!(dark > 50, "axis labels drawn ({dark} dark pixels)");
        let _ = std::fs::remove_dir_all(&dir);
        let e = plot_angles(Path::new("/nonexistent/dir/p.png"), &real, &synth, 120.0).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/dir/p.png"), "{e}");
    }
}
