//! `headmotion compare`: two PNGs or two frame folders scored with NVIDIA
//! FLIP against stated limits; exit 1 when any image is over them, or when
//! a frame is missing from either folder. The report is text (a line per
//! pair that is not identical, then a summary) or one JSON document.

use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::compare::{compare_paths, CompareOptions, FlipScore, PairResult};
use serde_json::json;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CompareArgs {
    pub expected: PathBuf,
    pub actual: PathBuf,
    /// Largest allowed mean FLIP error (0..1).
    #[arg(long, default_value_t = 0.01)]
    pub max_mean: f32,
    /// Largest allowed 99th-percentile FLIP error (0..1).
    #[arg(long, default_value_t = 0.1)]
    pub max_p99: f32,
    /// Largest allowed FLIP error of any one pixel (0..1; 1 lets any pass).
    #[arg(long, default_value_t = 1.0)]
    pub max_error: f32,
    /// Largest allowed number of pixels whose FLIP error is over
    /// --pixel-threshold (default: any number).
    #[arg(long)]
    pub max_pixels: Option<u64>,
    /// The FLIP error over which a pixel counts for --max-pixels (0..1).
    #[arg(long, default_value_t = 0.1)]
    pub pixel_threshold: f32,
    /// Write FLIP error maps here: a PNG for two images, a folder for two
    /// folders (a map for each pair whose pixels differ).
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Print one JSON document (every pair and a summary) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Pairs scored at once (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Text report: only the summary and the failing pairs.
    #[arg(short, long)]
    pub quiet: bool,
}

/// What is wrong with a scored pair, if anything.
fn over_limits(s: &FlipScore, a: &CompareArgs) -> Vec<String> {
    let mut why = Vec::new();
    if s.mean > a.max_mean {
        why.push(format!("mean {:.6} > {}", s.mean, a.max_mean));
    }
    if s.p99 > a.max_p99 {
        why.push(format!("p99 {:.6} > {}", s.p99, a.max_p99));
    }
    if s.max > a.max_error {
        why.push(format!("max {:.6} > {}", s.max, a.max_error));
    }
    if let Some(n) = a.max_pixels {
        if s.pixels_over > n {
            why.push(format!(
                "{} pixels over {} > {n}",
                s.pixels_over, a.pixel_threshold
            ));
        }
    }
    why
}

fn status(r: &PairResult) -> &'static str {
    match r {
        PairResult::Identical => "identical",
        PairResult::Scored(_) => "scored",
        PairResult::Missing => "missing",
        PairResult::Extra => "extra",
        PairResult::Size(..) => "size",
    }
}

pub fn run(a: CompareArgs) -> Result<(), Failure> {
    for (flag, v) in [
        ("--max-mean", a.max_mean),
        ("--max-p99", a.max_p99),
        ("--max-error", a.max_error),
        ("--pixel-threshold", a.pixel_threshold),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(bad(format!("{flag} {v}: FLIP errors lie in 0..1")));
        }
    }
    if a.jobs == Some(0) {
        return Err(bad("--jobs 0: expected at least 1"));
    }
    let options = CompareOptions {
        diff: a.diff.clone(),
        pixel_threshold: a.pixel_threshold,
        threads: a.jobs.unwrap_or_else(|| CompareOptions::default().threads),
    };
    let results = compare_paths(&a.expected, &a.actual, &options).map_err(bad_input)?;
    let mut failed = Vec::new();
    let (mut missing, mut extra, mut identical) = (Vec::new(), Vec::new(), 0usize);
    let mut rows = Vec::new();
    for (name, r) in &results {
        let why = match r {
            PairResult::Identical => {
                identical += 1;
                Vec::new()
            }
            PairResult::Scored(s) => over_limits(s, &a),
            PairResult::Missing => {
                missing.push(name.as_str());
                vec![format!("missing from {}", a.actual.display())]
            }
            PairResult::Extra => {
                extra.push(name.as_str());
                vec![format!("not in {}", a.expected.display())]
            }
            PairResult::Size((ew, eh), (aw, ah)) => {
                vec![format!("size {aw}x{ah}, expected {ew}x{eh}")]
            }
        };
        let pass = why.is_empty();
        if !pass {
            failed.push(name.as_str());
        }
        if a.json {
            let mut row = json!({"name": name, "status": status(r), "pass": pass});
            if let Some(s) = r.score() {
                row["mean"] = s.mean.into();
                row["p99"] = s.p99.into();
                row["max"] = s.max.into();
                row["differing_pixels"] = s.differing_pixels.into();
                row["pixels_over"] = s.pixels_over.into();
            }
            if !pass {
                row["why"] = why.join("; ").into();
            }
            rows.push(row);
        } else if !pass || !a.quiet {
            let text = match r.score() {
                _ if matches!(r, PairResult::Identical) => format!("{name}: identical bytes"),
                Some(s) => format!(
                    "{name}: FLIP mean {:.6} p99 {:.6} max {:.6}, {} pixels differ, {} over {}",
                    s.mean, s.p99, s.max, s.differing_pixels, s.pixels_over, a.pixel_threshold
                ),
                None => format!("{name}:"),
            };
            if pass {
                println!("{text}");
            } else {
                println!("{text}  FAIL ({})", why.join("; "));
            }
        }
    }
    let limits = format!(
        "mean <= {}, p99 <= {}, max <= {}{}",
        a.max_mean,
        a.max_p99,
        a.max_error,
        a.max_pixels.map_or(String::new(), |n| format!(
            ", at most {n} pixels over {}",
            a.pixel_threshold
        ))
    );
    if a.json {
        let doc = json!({
            "expected": a.expected.display().to_string(),
            "actual": a.actual.display().to_string(),
            "limits": {
                "max_mean": a.max_mean, "max_p99": a.max_p99, "max_error": a.max_error,
                "max_pixels": a.max_pixels, "pixel_threshold": a.pixel_threshold,
            },
            "frames": rows,
            "summary": {
                "total": results.len(),
                "passed": results.len() - failed.len(),
                "failed": failed.len(),
                "identical": identical,
                "missing": missing,
                "extra": extra,
                "pass": failed.is_empty(),
            },
        });
        println!("{doc}");
    } else {
        let mut summary = format!(
            "{} of {} images within limits ({limits}); {identical} identical",
            results.len() - failed.len(),
            results.len(),
        );
        for (what, list) in [("missing", &missing), ("extra", &extra)] {
            if !list.is_empty() {
                summary.push_str(&format!("; {} {what}", list.len()));
            }
        }
        println!("{summary}");
    }
    if !failed.is_empty() {
        return Err(Failure::CompareFailed);
    }
    Ok(())
}
