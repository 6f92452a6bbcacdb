//! `headmotion eval`: models evaluated on corpora (the paper's protocol,
//! cross-validation, baselines, coupling, the mouth against the real jaw);
//! writes `report.md` and PNG plots of the held-out takes.

use super::args::{CorpusArgs, ModelArgs, SynthOptionArgs};
use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::eval::{evaluate, plot::plot_angles, report, EvalSettings};
use headmotion::model::SynthDefaults;
use headmotion::phones::Transcript;
use headmotion::sink::write_atomic;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Corpus folders.
    #[arg(required = true)]
    pub corpus: Vec<PathBuf>,
    /// Report folder (report.md and PNG plots).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Only the default configuration (K=16 S=3 M=2 LR) instead of the
    /// paper's eight, for the 80/20 protocol.
    #[arg(long)]
    pub quick: bool,
    #[command(flatten)]
    pub corpus_args: CorpusArgs,
    #[command(flatten)]
    pub synth: SynthOptionArgs,
    /// Seed for noise and baselines.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Configuration for the cross-validations.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Folder of transcripts TAKE.txt (e.g. words recognised by
    /// scripts/transcribe.py): each take with one has its words aligned to
    /// its audio, and the report scores nods on primary-stressed vowels.
    #[arg(long, value_name = "DIR")]
    pub transcripts: Option<PathBuf>,
}

/// Each take's transcript `dir/TAKE.txt`, where there is one; an error
/// when the folder holds none for any take.
fn read_transcripts(
    dir: &std::path::Path,
    takes: &[headmotion::corpus::Take],
) -> Result<Vec<Option<Transcript>>, Failure> {
    let mut out = Vec::new();
    for take in takes {
        let path = dir.join(format!("{}.txt", take.name));
        out.push(if path.is_file() {
            Some(Transcript::read(&path).map_err(bad_input)?)
        } else {
            None
        });
    }
    if out.iter().all(|t| t.is_none()) {
        return Err(bad(format!(
            "--transcripts {}: no TAKE.txt for any of the {} takes (e.g. {}.txt)",
            dir.display(),
            takes.len(),
            takes.first().map_or("", |t| t.name.as_str())
        )));
    }
    Ok(out)
}

pub fn run(a: EvalArgs) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let mut settings = EvalSettings {
        synthesis: SynthDefaults::default().with_overrides(&a.synth.overrides())?,
        seed: a.seed,
        quick: a.quick,
        cross_validation: a.model.config()?,
        styles: Vec::new(),
        transcripts: Vec::new(),
    };
    std::fs::create_dir_all(&a.output).map_err(|e| {
        bad(format!(
            "{}: cannot create the report folder: {e}",
            a.output.display()
        ))
    })?;
    if let Some(dir) = a.transcripts.as_ref().filter(|d| !d.is_dir()) {
        return Err(bad(format!(
            "--transcripts {}: not a folder",
            dir.display()
        )));
    }
    let takes =
        headmotion::corpus::load_corpus(&a.corpus, &a.corpus_args.options()).map_err(bad_input)?;
    settings.styles = a.corpus_args.styles(&takes)?;
    if let Some(dir) = &a.transcripts {
        settings.transcripts = read_transcripts(dir, &takes)?;
    }
    let evaluation = evaluate(&takes, &settings, &mut |line| {
        eprintln!("headmotion: eval: {line}")
    })
    .map_err(bad_input)?;
    for t in &evaluation.methods[0].takes {
        let name = t.name.rsplit('/').next().unwrap_or(&t.name);
        let path = a.output.join(format!("loto-{name}.png"));
        plot_angles(
            &path,
            &t.real,
            &t.synthesized,
            headmotion::prosody::FRAME_RATE,
        )
        .map_err(bad_input)?;
    }
    let md = report::markdown(&evaluation, &settings, started.elapsed().as_secs_f64());
    write_atomic(&a.output.join("report.md"), md.as_bytes())?;
    println!("{md}");
    Ok(())
}
