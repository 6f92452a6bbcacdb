//! The command line: one file per subcommand, each owning its clap `Args`
//! and its `run`; `args` holds the flag groups and value parsers several
//! commands share, `common` what they do alike (load the model and the rig,
//! build the performance), `exit` the failures and their exit codes. Flags
//! are checked by clap and turned into the library's checked parameter types
//! here; the library never sees a flag.

pub mod args;
pub mod batch;
pub mod bench;
pub mod bench_model;
pub mod common;
pub mod compare;
pub mod encode;
pub mod eval;
pub mod exit;
pub mod export;
pub mod features;
pub mod info;
pub mod interrupt;
pub mod lipsync_eval;
pub mod pitch_eval;
pub mod render;
pub mod report;
pub mod still;
pub mod synth;
pub mod train;
pub mod visemes;

use clap::{Parser, Subcommand};
use exit::Failure;

#[derive(Parser, Debug)]
#[command(
    name = "headmotion",
    version,
    about = "Talking-head animation: head motion, blendshapes, headless rendering"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// The command may draw on more than one device at once on a machine of
    /// `cores` cores: a `render` of more than one renderer for a long clip
    /// (the clip's length is not known yet).
    pub fn draws_on_several_devices(&self, cores: usize) -> bool {
        match &self.command {
            Command::Render(a) => a.renderer_count(cores, usize::MAX, false) > 1,
            _ => false,
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render one posed frame to a PNG.
    Still(still::StillArgs),
    /// Animate speech (or a given track) and render it: PNG frames, video.
    Render(render::RenderArgs),
    /// Compare two PNGs or two frame folders with NVIDIA FLIP.
    Compare(compare::CompareArgs),
    /// Encode a folder of rendered frames (and the speech) into a video,
    /// as `render --video` would.
    Encode(encode::EncodeArgs),
    /// Describe a rig (parts, triangles, shapes, which of the 46 it lacks),
    /// a model (--model), or the clip an AUDIO file makes (duration, frames).
    Info(info::InfoArgs),
    /// Measure rendering speed by stage (a benchmark, not a test).
    Bench(bench::BenchArgs),
    /// Prosodic features of speech at 120 frames/s (F0, energy, derivatives).
    Features(features::FeaturesArgs),
    /// Score the pitch tracker on a folder of X.wav + X.f0.csv references
    /// (e.g. the Keele database): GPE, VDE, FFE and speed.
    PitchEval(pitch_eval::PitchEvalArgs),
    /// Score lip sync on speech with known words: phone error rate, lips
    /// closed at p/b/m, open in vowels (recordings with transcripts, or
    /// word-timed espeak-ng speech).
    LipsyncEval(lipsync_eval::LipsyncEvalArgs),
    /// Train a head-motion model on corpora of takes (WAV + BVH / Live
    /// Link Face CSV / track CSV / TRC).
    Train(train::TrainArgs),
    /// Synthesize a head track (and face weights) from speech.
    Synth(synth::SynthArgs),
    /// Mouth shapes for 2D animation: Rhubarb Lip Sync's cues (A–H, X) as
    /// TSV or JSON, from the phones heard or the transcript aligned.
    Visemes(visemes::VisemesArgs),
    /// Export the animation for other tools: glTF (.glb) or BVH.
    Export(export::ExportArgs),
    /// Evaluate models on corpora (the paper's protocol, cross-validation,
    /// baselines, coupling) and write a Markdown report with plots.
    Eval(eval::EvalArgs),
    /// Time features, training, synthesis and Baum–Welch on a corpus (a
    /// benchmark, not a test).
    BenchModel(bench_model::BenchModelArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Still(a) => still::run(a),
        Command::Render(a) => render::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Encode(a) => encode::run(a),
        Command::Info(a) => info::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Features(a) => features::run(a),
        Command::PitchEval(a) => pitch_eval::run(a),
        Command::LipsyncEval(a) => lipsync_eval::run(a),
        Command::Train(a) => train::run(a),
        Command::Synth(a) => synth::run(a),
        Command::Visemes(a) => visemes::run(a),
        Command::Export(a) => export::run(a),
        Command::Eval(a) => eval::run(a),
        Command::BenchModel(a) => bench_model::run(a),
    }
}
