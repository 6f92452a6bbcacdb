//! Batches: several AUDIO files (on the command line, or one path per line
//! in a `--list` file) in one run of `render`, `synth` or `export`, reusing
//! one model and one renderer. Outputs are named by each input's stem
//! (`{stem}` in an output path); one failing input is reported and the rest
//! go on, and a summary closes the run with the first failure's exit code.

use super::exit::{bad, Failure};
use super::report;

/// Failures named in a batch's summary line.
const SHOWN: usize = 5;
use std::path::{Path, PathBuf};

/// The inputs: the positional files, then those of `list` (blank lines and
/// `#` comments skipped; relative paths are relative to the list's folder).
pub fn inputs(positional: &[PathBuf], list: Option<&Path>) -> Result<Vec<PathBuf>, Failure> {
    let mut all = positional.to_vec();
    if let Some(list) = list {
        let text = std::fs::read_to_string(list)
            .map_err(|e| bad(format!("{}: cannot read the list: {e}", list.display())))?;
        let base = list.parent().unwrap_or(Path::new(""));
        for line in text.lines().map(str::trim) {
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let p = PathBuf::from(line);
            all.push(if p.is_absolute() { p } else { base.join(p) });
        }
        if all.len() == positional.len() {
            return Err(bad(format!("{}: the list names no files", list.display())));
        }
    }
    Ok(all)
}

/// The file stem that names an input's outputs.
pub fn stem(input: &Path) -> String {
    input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "input".into())
}

/// `pattern` with `{stem}` replaced.
pub fn expand(pattern: &Path, stem: &str) -> PathBuf {
    PathBuf::from(pattern.to_string_lossy().replace("{stem}", stem))
}

/// Checks that a batch's outputs cannot collide: `pattern` names `{stem}`
/// and no two inputs share a stem.
pub fn check_outputs(inputs: &[PathBuf], pattern: &Path, flag: &str) -> Result<(), Failure> {
    if !pattern.to_string_lossy().contains("{stem}") {
        return Err(bad(format!(
            "{flag} {}: with several inputs the output must contain {{stem}} (e.g. out/{{stem}}.mp4), one per input",
            pattern.display()
        )));
    }
    check_stems(inputs)
}

/// No two inputs share a stem (their outputs would overwrite each other).
pub fn check_stems(inputs: &[PathBuf]) -> Result<(), Failure> {
    let mut seen = std::collections::HashMap::new();
    for input in inputs {
        if let Some(other) = seen.insert(stem(input), input) {
            return Err(bad(format!(
                "{} and {} share the name `{}`: their outputs would overwrite each other",
                other.display(),
                input.display(),
                stem(input)
            )));
        }
    }
    Ok(())
}

/// Runs `job` on every input; failures are reported as they happen and the
/// batch goes on (an interruption stops it). Ends with a summary line.
pub fn run_all(
    inputs: &[PathBuf],
    quiet: bool,
    mut job: impl FnMut(&Path) -> Result<(), Failure>,
) -> Result<(), Failure> {
    let mut failed: Vec<(PathBuf, Failure)> = Vec::new();
    let mut done = 0usize;
    for input in inputs {
        match job(input) {
            Ok(()) => done += 1,
            Err(Failure::Interrupted(m)) => {
                return Err(Failure::Interrupted(format!(
                    "{m} ({done} of {} files done before it)",
                    inputs.len()
                )))
            }
            Err(f) => {
                if let Failure::BadInput(m) | Failure::Runtime(m) = &f {
                    report::error(Some(&input.display().to_string()), m);
                }
                failed.push((input.clone(), f));
            }
        }
    }
    let names: Vec<String> = failed
        .iter()
        .map(|(p, _)| p.display().to_string())
        .collect();
    if report::is_json() {
        report::event(
            serde_json::json!({
                "event": "batch", "total": inputs.len(), "done": done, "failed": failed.len(),
                "first_failures": names.iter().take(SHOWN).collect::<Vec<_>>(),
            }),
            None,
        );
    }
    if failed.is_empty() {
        if !quiet && !report::is_json() {
            eprintln!("headmotion: all {done} files done");
        }
        return Ok(());
    }
    // Bounded, however long the batch: the counts and the first failures
    // (each was reported in full as it happened).
    let summary = format!(
        "{done} of {} files done; {} failed: {}",
        inputs.len(),
        failed.len(),
        report::first_of(&names, SHOWN)
    );
    let code = failed[0].1.exit_code();
    Err(if code == 3 {
        Failure::Runtime(summary)
    } else {
        Failure::BadInput(summary)
    })
}
