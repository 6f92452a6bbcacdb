//! `headmotion compare`: two PNGs or two frame folders scored with NVIDIA
//! FLIP against stated limits; exit 1 when any image is over them.

use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::compare::{compare_paths, PairResult};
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
    /// Write the FLIP error map(s) here (a PNG, or a folder for folders).
    #[arg(long)]
    pub diff: Option<PathBuf>,
}

pub fn run(a: CompareArgs) -> Result<(), Failure> {
    for (flag, v) in [("--max-mean", a.max_mean), ("--max-p99", a.max_p99)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(bad(format!("{flag} {v}: FLIP errors lie in 0..1")));
        }
    }
    let results = compare_paths(&a.expected, &a.actual, a.diff.as_deref()).map_err(bad_input)?;
    let mut failed = 0;
    for (name, r) in &results {
        match r {
            PairResult::Scored(s) => {
                let over = s.mean > a.max_mean || s.p99 > a.max_p99;
                if over {
                    failed += 1;
                }
                println!(
                    "{name}: FLIP mean {:.6} p99 {:.6} max {:.6}, {} pixels differ{}",
                    s.mean,
                    s.p99,
                    s.max,
                    s.differing_pixels,
                    if over { "  FAIL" } else { "" }
                );
            }
            PairResult::Mismatch(m) => {
                failed += 1;
                println!("{name}: {m}  FAIL");
            }
        }
    }
    println!(
        "{} of {} compared images within limits (mean <= {}, p99 <= {})",
        results.len() - failed,
        results.len(),
        a.max_mean,
        a.max_p99
    );
    if failed > 0 {
        return Err(Failure::CompareFailed);
    }
    Ok(())
}
