//! `headmotion bench`: renders a moving head (pose, jaw, blinks, gaze) to
//! PNG files at several sizes and prints frames per second, the time per
//! frame of each stage, and peak resident memory. A benchmark to read, not a
//! test: nothing here asserts.

use super::common::load_head;
use super::exit::{bad, Failure};
use clap::Args;
use headmotion::render::bench::moving_frame;
use headmotion::render::{Background, RenderConfig, Renderer};
use headmotion::sink::PngSink;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Frames per configuration.
    #[arg(long, default_value_t = 1200)]
    pub frames: u64,
    /// Folder for the frames (default: a temporary folder, removed after).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Only these configurations, e.g. `512`, `512-msaa4`, `1080p`.
    #[arg(long, value_delimiter = ',', default_value = "512,512-msaa4,1080p")]
    pub configs: Vec<String>,
    /// Rig to render (default: the bundled head), framed as its whole head
    /// when it brings no camera. Give it more than once to compare rigs:
    /// each configuration then runs every rig in turn.
    #[arg(long)]
    pub head: Vec<PathBuf>,
    /// Level of detail, pixels of error (0: every triangle).
    #[arg(long, default_value_t = headmotion::render::DEFAULT_LOD_PIXELS, value_parser = super::args::lod_pixels)]
    pub lod: f32,
}

/// Peak resident memory of this process in MiB (Linux), if known.
pub fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub fn run(a: BenchArgs) -> Result<(), Failure> {
    let heads: Vec<Option<PathBuf>> = if a.head.is_empty() {
        vec![None]
    } else {
        a.head.iter().cloned().map(Some).collect()
    };
    let mut rigs = Vec::new();
    for (i, head) in heads.iter().enumerate() {
        let rig = load_head(head.as_deref())?;
        println!(
            "rig {}: {}, {} triangles",
            i + 1,
            head.as_deref()
                .map_or("bundled head".to_string(), |p| p.display().to_string()),
            rig.triangle_count(),
        );
        rigs.push(rig);
    }
    println!("{} frames per configuration; PNG written to disk", a.frames);
    let temp;
    let root = match &a.output {
        Some(p) => p.clone(),
        None => {
            temp = std::env::temp_dir().join(format!("headmotion-bench-{}", std::process::id()));
            temp.clone()
        }
    };
    let workers = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    for name in &a.configs {
        let (width, height, msaa) = match name.as_str() {
            "512" => (512, 512, 1),
            "512-msaa4" => (512, 512, 4),
            "1080p" => (1920, 1080, 1),
            "1080p-msaa4" => (1920, 1080, 4),
            other => {
                return Err(bad(format!(
                "--configs: unknown configuration `{other}` (512, 512-msaa4, 1080p, 1080p-msaa4)"
            )))
            }
        };
        for (i, rig) in rigs.iter().enumerate() {
            let dir = root.join(format!("{name}-{}", i + 1));
            std::fs::create_dir_all(&dir).map_err(|e| bad(format!("{}: {e}", dir.display())))?;
            let config = RenderConfig {
                width,
                height,
                msaa,
                background: Background::Solid([40, 44, 52]),
                lod_pixels: a.lod,
                light: Default::default(),
                hair: true,
                detail: Default::default(),
            };
            let mut renderer = Renderer::new(rig.clone(), config)?;
            // Warm up (pipeline compilation, first allocations).
            renderer.render_frame(&moving_frame(0.0))?;
            renderer.times = Default::default();
            let sink = PngSink::new(&dir, workers);
            let start = Instant::now();
            let mut rss_quarter = None;
            let quarter = a.frames / 4;
            let frames = (0..a.frames).map(|k| (k, moving_frame(k as f64 / 120.0)));
            renderer.render_sequence(frames, |k, frame| -> Result<(), Failure> {
                sink.push(k, frame)?;
                if k == quarter {
                    rss_quarter = peak_rss_mib();
                }
                Ok(())
            })?;
            let sink_times = sink.finish()?;
            let wall = start.elapsed().as_secs_f64();
            let t = renderer.times;
            let per = |d: std::time::Duration| d.as_secs_f64() * 1000.0 / a.frames as f64;
            println!(
            "rig {} {name:>10} {width}x{height} msaa {msaa}, {} triangles drawn: {:7.1} frames/s | per frame: morph {:.2} ms, submit {:.2} ms, render+copy wait {:.2} ms, readback {:.2} ms, encode {:.2} ms, write {:.2} ms (encode/write on {workers} threads) | {:.0} KiB/frame | peak RSS {:.0} MiB after {quarter} frames, {:.0} MiB after {}",
            i + 1,
            renderer.drawn_triangles(),
            a.frames as f64 / wall,
            per(t.morph),
            per(t.submit),
            per(t.gpu_wait),
            per(t.readback),
            per(sink_times.encode),
            per(sink_times.write),
            sink_times.bytes as f64 / 1024.0 / a.frames as f64,
            rss_quarter.unwrap_or(f64::NAN),
            peak_rss_mib().unwrap_or(f64::NAN),
            a.frames,
        );
        }
    }
    if a.output.is_none() {
        let _ = std::fs::remove_dir_all(&root);
    }
    Ok(())
}
