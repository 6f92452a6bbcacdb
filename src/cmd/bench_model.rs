//! `headmotion bench-model`: times the synthesis side on a corpus (feature
//! extraction against real time on one core, training of the paper's eight
//! configurations, synthesis of 60 s of audio including features, and
//! Baum–Welch iterations) and can dump one cluster's training data and
//! initial model for `scripts/compare-hmmlearn.py`; with `--phones SPEECH`
//! (and `--text`), times only the synthesis of a minute of speech with
//! features and phones. A benchmark to read, not a test: nothing here
//! asserts.

use super::args::CorpusArgs;
use super::common::load_model;
use super::exit::{bad, bad_input, Failure};
use clap::Args;
use headmotion::audio::Audio;
use headmotion::corpus::utterance_units;
use headmotion::corpus::CorpusOptions;
use headmotion::eval::protocol::paper_configs;
use headmotion::model::hmm::{
    baum_welch_step_with, initialise, usable_segments, Hmm, HmmParams, Obs, VarianceCentre,
};
use headmotion::model::{
    cluster_segments, clustering_points, take_spreads, train, vq, ModelConfig, SynthParams,
    TrainParams, Utterance,
};
use headmotion::sink::write_atomic;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct BenchModelArgs {
    /// Corpus folders.
    #[arg(default_value = "../shared/data/headmotion")]
    pub corpus: Vec<PathBuf>,
    /// Baum–Welch iterations to time.
    #[arg(long, default_value_t = 10)]
    pub iterations: usize,
    /// Write one cluster's sequences, initial model and log-likelihoods
    /// here, for scripts/compare-hmmlearn.py.
    #[arg(long)]
    pub dump: Option<PathBuf>,
    /// Time only the synthesis of a minute of this speech with features and
    /// phones (heard, and aligned when `--text` is given), stage by stage.
    #[arg(long, value_name = "SPEECH")]
    pub phones: Option<PathBuf>,
    /// The transcript of the `--phones` speech, to time its alignment.
    #[arg(long, requires = "phones")]
    pub text: Option<PathBuf>,
    #[command(flatten)]
    pub corpus_args: CorpusArgs,
}

/// The head motion as `synth` makes it by default (seed 1, no keys).
fn plain_performance(model: &headmotion::model::Model) -> headmotion::perform::PerformanceParams {
    headmotion::perform::PerformanceParams {
        synth: SynthParams::from_model(model, 1),
        face: headmotion::face::animate::FaceParams::default(),
        motion_scale: 1.0,
        keys: Vec::new(),
        segment: Default::default(),
        layers: Default::default(),
    }
}

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(v);
    }
    (best, last.expect("at least one run"))
}

pub fn run(a: BenchModelArgs) -> Result<(), Failure> {
    let options = a.corpus_args.options();
    if let Some(speech) = &a.phones {
        return bench_phones(speech, a.text.as_deref(), &options.pitch);
    }
    let takes = time_corpus(&a.corpus, &options)?;
    let audios = time_features(&takes, &options)?;
    let units = utterance_units(&takes);
    time_training(&units);
    time_synthesis(&audios, &options)?;
    let (largest, seqs) = largest_cluster(&units);
    let bw = time_baum_welch(largest, &seqs, a.iterations)?;
    if let Some(dir) = &a.dump {
        dump(dir, &seqs, &bw)?;
    }
    Ok(())
}

/// Loads the corpus with its features, timed.
fn time_corpus(
    corpus: &[PathBuf],
    options: &CorpusOptions,
) -> Result<Vec<headmotion::corpus::Take>, Failure> {
    let (load_s, takes) = best_of(1, || headmotion::corpus::load_corpus(corpus, options));
    let takes = takes.map_err(bad_input)?;
    let audio_s: f64 = takes.iter().map(|t| t.frames() as f64 / 120.0).sum();
    println!(
        "corpus: {} takes, {audio_s:.1} s of audio, loaded with features in {load_s:.2} s",
        takes.len()
    );
    Ok(takes)
}

/// The takes' audio, and the time the features of all of it take on one
/// core.
fn time_features(
    takes: &[headmotion::corpus::Take],
    options: &CorpusOptions,
) -> Result<Vec<Audio>, Failure> {
    let audios: Vec<Audio> = takes
        .iter()
        .map(|t| headmotion::audio::read_audio_file(&t.audio_path))
        .collect::<Result<_, _>>()
        .map_err(bad_input)?;
    let seconds: f64 = audios.iter().map(|a| a.duration()).sum();
    let (feat_s, _) = best_of(3, || {
        audios
            .iter()
            .map(|au| headmotion::prosody::analyse(au, &options.pitch).len())
            .sum::<usize>()
    });
    println!(
        "features: {seconds:.1} s of audio in {feat_s:.3} s on one thread = {:.0}x real time",
        seconds / feat_s
    );
    Ok(audios)
}

/// Trains the paper's eight configurations, timing each.
fn time_training(units: &[Utterance]) {
    let mut total = 0.0;
    for config in paper_configs() {
        let params = TrainParams {
            config,
            ..Default::default()
        };
        let t = Instant::now();
        let r = train(units, &params, vec![]);
        let secs = t.elapsed().as_secs_f64();
        total += secs;
        match r {
            Ok(m) => println!(
                "train {}: {secs:.2} s, Baum-Welch iterations per cluster {:?}",
                config.label(),
                m.training.iterations
            ),
            Err(e) => println!("train {}: failed: {e}", config.label()),
        }
    }
    println!("train: all eight configurations in {total:.2} s (on all cores)");
}

/// Synthesis of 60 s (the longest take's audio, looped) including
/// features, with the bundled model, timed.
fn time_synthesis(audios: &[Audio], options: &CorpusOptions) -> Result<(), Failure> {
    let model = load_model(None)?;
    let longest = audios
        .iter()
        .max_by(|x, y| x.duration().total_cmp(&y.duration()))
        .ok_or_else(|| bad("no audio"))?;
    let minute = Audio {
        rate: longest.rate,
        samples: (0..longest.rate as usize * 60)
            .map(|i| longest.samples[i % longest.samples.len()])
            .collect(),
    };
    let params = plain_performance(&model);
    let (synth_s, poses) = best_of(5, || {
        let p = headmotion::prosody::analyse(&minute, &options.pitch);
        headmotion::perform::head_motion(&model, &p, &params)
    });
    let poses = poses.map_err(bad_input)?;
    println!(
        "synth: 60 s of audio ({} Hz) to {} poses in {synth_s:.3} s including features",
        minute.rate,
        poses.len()
    );
    Ok(())
}

/// The default configuration's largest cluster (by frames in usable
/// segments): its index and those segments.
fn largest_cluster(units: &[Utterance]) -> (usize, Vec<&[Obs]>) {
    let config = ModelConfig::default();
    let (points, gains) = clustering_points(units, &take_spreads(units));
    let book = vq::lbg(&points, config.clusters);
    let means: Vec<[f64; 3]> = book.iter().map(|c| c.mean).collect();
    let (per_cluster, _) = cluster_segments(units, &means, &gains);
    let usable = |c: usize| usable_segments(&per_cluster[c], config.states, config.topology);
    let largest = (0..config.clusters)
        .max_by_key(|&c| usable(c).iter().map(|s| s.len()).sum::<usize>())
        .unwrap_or(0);
    (largest, usable(largest))
}

/// What the Baum–Welch timing measured: the initial model, and per variance
/// centring the best time and the log-likelihood after each iteration.
struct BaumWelchRun {
    init: Hmm,
    iterations: usize,
    history: Vec<f64>,
    seconds_previous_means: f64,
    history_previous_means: Vec<f64>,
}

/// Baum–Welch iterations on `seqs` (cluster `largest`'s segments) on one
/// thread, timed, from the same initial model, with the variance centred on
/// the new means and on the previous ones.
fn time_baum_welch(
    largest: usize,
    seqs: &[&[Obs]],
    iterations: usize,
) -> Result<BaumWelchRun, Failure> {
    let config = ModelConfig::default();
    let frames: usize = seqs.iter().map(|s| s.len()).sum();
    let hmm_params = HmmParams {
        states: config.states,
        mixtures: config.mixtures,
        topology: config.topology,
        ..Default::default()
    };
    // A floor too small to bind, so the updates are plain maximum likelihood
    // (as hmmlearn's).
    let floor = [1e-10; headmotion::prosody::DIM];
    let init = initialise(seqs, &hmm_params, &floor).map_err(bad_input)?;
    let run_bw = |centre| {
        best_of(3, || {
            let mut h = init.clone();
            (0..iterations)
                .map(|_| baum_welch_step_with(&mut h, seqs, &floor, centre))
                .collect::<Vec<f64>>()
        })
    };
    let (bw_s, history) = run_bw(VarianceCentre::NewMeans);
    // hmmlearn centres the variance update on the previous means; the
    // dump uses that variant so the two can be compared like for like.
    let (bw_prev_s, history_prev) = run_bw(VarianceCentre::PreviousMeans);
    println!(
        "baum-welch: cluster {largest} ({} segments, {frames} frames, S={} M={}), {iterations} iterations in {bw_s:.4} s on one thread ({:.2} ms per iteration); log-likelihood {:.3} -> {:.3}",
        seqs.len(),
        config.states,
        config.mixtures,
        bw_s * 1e3 / iterations as f64,
        history.first().copied().unwrap_or(0.0),
        history.last().copied().unwrap_or(0.0)
    );
    Ok(BaumWelchRun {
        init,
        iterations,
        history,
        seconds_previous_means: bw_prev_s,
        history_previous_means: history_prev,
    })
}

/// Writes the cluster's sequences, the initial model and the
/// log-likelihoods into `dir`, for scripts/compare-hmmlearn.py.
fn dump(dir: &Path, seqs: &[&[Obs]], bw: &BaumWelchRun) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| bad(format!("{}: cannot create: {e}", dir.display())))?;
    headmotion::sink::write_atomic_with(&dir.join("sequences.csv"), |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "sequence",
            "f0",
            "energy",
            "d_f0",
            "d_energy",
            "dd_f0",
            "dd_energy",
        ])?;
        for (i, s) in seqs.iter().enumerate() {
            for o in s.iter() {
                let mut row = vec![i.to_string()];
                row.extend(o.iter().map(|v| format!("{v:e}")));
                csv.write_record(&row)?;
            }
        }
        csv.flush()
    })?;
    let write = |name: &str, text: &str| write_atomic(&dir.join(name), text.as_bytes());
    write(
        "initial.json",
        &serde_json::to_string_pretty(&bw.init).unwrap_or_default(),
    )?;
    let result = serde_json::json!({
        "iterations": bw.iterations,
        "seconds": bw.seconds_previous_means,
        "log_likelihood": bw.history_previous_means,
        "exact_ml_log_likelihood": bw.history,
    });
    write("headmotion.json", &result.to_string())?;
    println!(
        "dumped the cluster's data and initial model to {}",
        dir.display()
    );
    Ok(())
}

/// `--phones SPEECH`: synthesis of a minute of speech with features and
/// phones, each stage timed (best of five): the speech looped to at least
/// 60 s (whole passes when `text` is given, the transcript once per pass),
/// its features with the recogniser's cepstra, the phones heard (free
/// decoding), the phones of the transcript aligned, and the head motion
/// with the nod layer on those phones. Release build for figures.
fn bench_phones(
    speech: &std::path::Path,
    text: Option<&std::path::Path>,
    pitch: &headmotion::pitch::PitchParams,
) -> Result<(), Failure> {
    use headmotion::phones::{DecodeParams, Recogniser, Transcript};
    let audio = headmotion::audio::read_audio_file(speech).map_err(bad_input)?;
    let transcript = text
        .map(|t| Transcript::read(t).map_err(bad_input))
        .transpose()?;
    let one = audio.samples.len().max(1);
    let passes = (60.0 / audio.duration().max(1e-3)).ceil().max(1.0) as usize;
    let samples = match transcript {
        Some(_) => passes * one,
        None => audio.rate as usize * 60,
    };
    let long = headmotion::audio::Audio {
        rate: audio.rate,
        samples: (0..samples).map(|i| audio.samples[i % one]).collect(),
    };
    let transcript = transcript.map(|t| Transcript {
        words: (0..passes).flat_map(|_| t.words.iter().cloned()).collect(),
        ..t
    });
    let seconds = long.duration();
    let model = load_model(None)?;
    let recogniser = Recogniser::bundled().map_err(bad_input)?;
    let _ = recogniser.dictionary();
    let decode = DecodeParams::default();
    let (features_s, prosody) = best_of(5, || headmotion::prosody::analyse_speech(&long, pitch));
    let (heard_s, heard) = best_of(5, || recogniser.recognise(&prosody.cepstra, None, &decode));
    println!(
        "phones: {seconds:.1} s of audio, features with cepstra in {features_s:.3} s, {} phones heard in {heard_s:.3} s",
        heard.segments.len()
    );
    let params = plain_performance(&model);
    let mut timed = vec![("heard", heard_s, heard)];
    if let Some(t) = &transcript {
        let (align_s, aligned) = best_of(5, || {
            recogniser.recognise(&prosody.cepstra, Some(t), &decode)
        });
        println!(
            "phones: {} words aligned ({}) in {align_s:.3} s, free decoding included",
            t.words.len(),
            if aligned.aligned {
                "fits"
            } else {
                "did not fit: phones heard"
            }
        );
        timed.push(("aligned", align_s, aligned));
    }
    for (what, phones_s, recognition) in timed {
        let mut p = prosody.clone();
        p.phones = recognition.segments;
        let (head_s, poses) = best_of(5, || headmotion::perform::head_motion(&model, &p, &params));
        let poses = poses.map_err(bad_input)?;
        println!(
            "synth with phones {what}: {seconds:.1} s of audio to {} poses in {:.3} s (features {features_s:.3} + phones {phones_s:.3} + head motion {head_s:.3})",
            poses.len(),
            features_s + phones_s + head_s
        );
    }
    Ok(())
}
