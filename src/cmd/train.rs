//! `headmotion train`: a head-motion model from corpora of takes (WAV + BVH
//! / Live Link Face CSV / track CSV / TRC), written as JSON.

use super::args::{CorpusArgs, ModelArgs, SynthOptionArgs};
use super::exit::{bad_input, Failure};
use clap::Args;
use headmotion::sink::write_atomic;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Corpus folders (subfolders are read too; each is a source).
    #[arg(required = true)]
    pub corpus: Vec<PathBuf>,
    /// Model file to write (JSON).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Baum–Welch iterations at most.
    #[arg(long, default_value_t = 20)]
    pub iterations: usize,
    #[command(flatten)]
    pub corpus_args: CorpusArgs,
    /// Synthesis defaults stored in the model.
    #[command(flatten)]
    pub synth: SynthOptionArgs,
}

pub fn run(a: TrainArgs) -> Result<(), Failure> {
    let config = a.model.config()?;
    let mut params = headmotion::model::TrainParams {
        config,
        max_iterations: a.iterations,
        ..Default::default()
    };
    params.validate()?;
    params.synthesis =
        headmotion::model::SynthDefaults::default().with_overrides(&a.synth.overrides())?;
    let start = Instant::now();
    let takes =
        headmotion::corpus::load_corpus(&a.corpus, &a.corpus_args.options()).map_err(bad_input)?;
    let styles = a.corpus_args.styles(&takes)?;
    let units = headmotion::corpus::utterance_units(&takes);
    let loaded = start.elapsed().as_secs_f64();
    params.styles = styles;
    let names = takes
        .iter()
        .map(|t| format!("{}/{}", t.source, t.name))
        .collect();
    let model = headmotion::model::train(&units, &params, names).map_err(bad_input)?;
    let text = model.to_json().map_err(bad_input)?;
    write_atomic(&a.output, text.as_bytes())?;
    eprintln!(
        "headmotion: trained {} on {} takes, {} utterances, {} frames ({:.1} s of speech) in {:.2} s ({:.2} s reading and features); wrote {}",
        config.label(),
        takes.len(),
        model.training.utterances,
        model.training.frames,
        model.training.frames as f64 / headmotion::prosody::FRAME_RATE,
        start.elapsed().as_secs_f64(),
        loaded,
        a.output.display()
    );
    Ok(())
}
