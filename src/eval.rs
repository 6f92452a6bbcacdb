//! Evaluation of head-motion models against real motion: the paper's 80/20
//! protocol over its eight configurations (D̄ and CCA), leave-one-take-out
//! and leave-one-source-out cross-validation, baselines beside every score
//! (mean pose, mismatched audio, bigram alone), and speech–motion coupling.
//! Writes `report.md` and PNG plots of original vs synthesized angles.

use crate::cli::{corpus_options, synth_defaults, utterance_units, EvalArgs, Failure};
use crate::corpus::Take;
use crate::model::decode::NetworkParams;
use crate::model::hmm::{Obs, Topology};
use crate::model::{train, Model, ModelConfig, SynthDefaults, SynthParams, TrainParams, Utterance};
use crate::motion::Pose;
use std::fmt::Write as _;
use std::path::Path;

// ---------------------------------------------------------------------------
// Measures.

/// Per-frame Euclidean distance between Euler-angle triples, degrees.
pub fn distances(a: &[Pose], b: &[Pose]) -> Vec<f64> {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            (((p.pitch - q.pitch).powi(2) + (p.yaw - q.yaw).powi(2) + (p.roll - q.roll).powi(2))
                as f64)
                .sqrt()
        })
        .collect()
}

pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt();
    (m, s)
}

/// Covariance of the columns of `x` (rows are observations).
fn covariance(x: &[Vec<f64>], y: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = x.len().max(1) as f64;
    let (p, q) = (x[0].len(), y[0].len());
    let mx: Vec<f64> = (0..p)
        .map(|i| x.iter().map(|r| r[i]).sum::<f64>() / n)
        .collect();
    let my: Vec<f64> = (0..q)
        .map(|j| y.iter().map(|r| r[j]).sum::<f64>() / n)
        .collect();
    (0..p)
        .map(|i| {
            (0..q)
                .map(|j| {
                    x.iter()
                        .zip(y)
                        .map(|(a, b)| (a[i] - mx[i]) * (b[j] - my[j]))
                        .sum::<f64>()
                        / n
                })
                .collect()
        })
        .collect()
}

/// Lower Cholesky factor of a symmetric matrix, regularised by a small
/// multiple of its trace so constant columns do not break it.
fn cholesky(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    let trace: f64 = (0..n).map(|i| a[i][i]).sum();
    let eps = 1e-9 * trace.max(1e-12);
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[i][j] + if i == j { eps } else { 0.0 };
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = if i == j {
                s.max(eps).sqrt()
            } else {
                s / l[j][j]
            };
        }
    }
    l
}

/// Solves L z = b (forward substitution).
fn forward(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut z = vec![0.0; n];
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i][k] * z[k]).sum();
        z[i] = (b[i] - s) / l[i][i];
    }
    z
}

/// First canonical correlation between the rows of `x` and `y`: the largest
/// singular value of Lx⁻¹ Cxy Ly⁻ᵀ (Cholesky whitening). 0 when either side
/// does not vary.
pub fn cca(x: &[Vec<f64>], y: &[Vec<f64>]) -> f64 {
    if x.len() < 3 || x.len() != y.len() {
        return 0.0;
    }
    let cxx = covariance(x, x);
    let cyy = covariance(y, y);
    let tx: f64 = (0..cxx.len()).map(|i| cxx[i][i]).sum();
    let ty: f64 = (0..cyy.len()).map(|i| cyy[i][i]).sum();
    if tx < 1e-12 || ty < 1e-12 {
        return 0.0;
    }
    let cxy = covariance(x, y);
    let (p, q) = (cxx.len(), cyy.len());
    let lx = cholesky(&cxx);
    let ly = cholesky(&cyy);
    // W = Lx⁻¹ Cxy, column by column; then M = W Ly⁻ᵀ, i.e. rows of M solve
    // Ly m = w_row.
    let mut w = vec![vec![0.0; q]; p];
    for j in 0..q {
        let col: Vec<f64> = (0..p).map(|i| cxy[i][j]).collect();
        let z = forward(&lx, &col);
        for i in 0..p {
            w[i][j] = z[i];
        }
    }
    let m: Vec<Vec<f64>> = w.iter().map(|row| forward(&ly, row)).collect();
    // Largest eigenvalue of MᵀM by power iteration.
    let mut v = vec![1.0; q];
    let mut sigma2 = 0.0;
    for _ in 0..200 {
        let mv: Vec<f64> = (0..p)
            .map(|i| (0..q).map(|j| m[i][j] * v[j]).sum())
            .collect();
        let mtmv: Vec<f64> = (0..q)
            .map(|j| (0..p).map(|i| m[i][j] * mv[i]).sum())
            .collect();
        let norm = mtmv.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm < 1e-300 {
            return 0.0;
        }
        let next: Vec<f64> = mtmv.iter().map(|x| x / norm).collect();
        let change: f64 = next.iter().zip(&v).map(|(a, b)| (a - b).abs()).sum();
        v = next;
        sigma2 = norm;
        if change < 1e-12 {
            break;
        }
    }
    sigma2.sqrt().min(1.0)
}

fn pose_rows(p: &[Pose]) -> Vec<Vec<f64>> {
    p.iter()
        .map(|p| vec![p.pitch as f64, p.yaw as f64, p.roll as f64])
        .collect()
}

/// Angular speed per frame, degrees per second (first frame copies the second).
pub fn angular_speed(p: &[Pose], rate: f64) -> Vec<f64> {
    let mut v: Vec<f64> = p
        .windows(2)
        .map(|w| w[0].to_quat().angle_between(w[1].to_quat()).to_degrees() as f64 * rate)
        .collect();
    if let Some(&first) = v.first() {
        v.insert(0, first);
    }
    v
}

/// Centred moving average over `window` frames.
pub fn moving_average(x: &[f64], window: usize) -> Vec<f64> {
    let half = window / 2;
    let mut prefix = vec![0.0; x.len() + 1];
    for (i, v) in x.iter().enumerate() {
        prefix[i + 1] = prefix[i] + v;
    }
    (0..x.len())
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(x.len());
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n < 3 {
        return 0.0;
    }
    let (ma, _) = mean_std(&a[..n]);
    let (mb, _) = mean_std(&b[..n]);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for i in 0..n {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma).powi(2);
        sbb += (b[i] - mb).powi(2);
    }
    if saa < 1e-12 || sbb < 1e-12 {
        return 0.0;
    }
    sab / (saa * sbb).sqrt()
}

/// Smoothing window of the coupling measure, seconds.
pub const COUPLING_WINDOW_S: f64 = 0.2;

/// Speech–motion coupling: Pearson r between the 25 ms energy (dB) and the
/// head's angular speed, both smoothed over 200 ms.
pub fn coupling(energy_db: &[f32], poses: &[Pose], rate: f64) -> f64 {
    let w = (COUPLING_WINDOW_S * rate).round() as usize;
    let e: Vec<f64> = energy_db.iter().map(|v| *v as f64).collect();
    let e = moving_average(&e, w);
    let s = moving_average(&angular_speed(poses, rate), w);
    pearson(&e, &s)
}

/// Spread of a track: RMS over the three axes of each angle's standard
/// deviation, degrees.
pub fn spread(p: &[Pose]) -> f64 {
    let axis = |f: fn(&Pose) -> f32| mean_std(&p.iter().map(|x| f(x) as f64).collect::<Vec<_>>()).1;
    let (a, b, c) = (axis(|x| x.pitch), axis(|x| x.yaw), axis(|x| x.roll));
    ((a * a + b * b + c * c) / 3.0).sqrt()
}

// ---------------------------------------------------------------------------
// Protocols.

/// The paper's eight configurations (Table 1 of DESIGN.md).
pub fn paper_configs() -> Vec<ModelConfig> {
    let c = |clusters, states, mixtures, topology| ModelConfig {
        clusters,
        states,
        mixtures,
        topology,
    };
    use Topology::{Ergodic as E, Lr as L};
    vec![
        c(16, 5, 2, L),
        c(16, 5, 4, L),
        c(16, 3, 2, L),
        c(16, 3, 2, E),
        c(16, 3, 4, E),
        c(32, 5, 1, L),
        c(32, 3, 2, L),
        c(32, 3, 1, E),
    ]
}

fn synth_params(d: &SynthDefaults, seed: u64) -> SynthParams {
    SynthParams {
        keyframe_rate: d.keyframe_rate,
        noise_deg: d.noise_deg,
        seed,
        network: NetworkParams {
            grammar_weight: d.grammar_weight,
            insertion_penalty: d.insertion_penalty,
        },
        frame_rate: 120.0,
    }
}

/// `obs` repeated or cut to `len` frames.
fn fit_length(obs: &[Obs], len: usize) -> Vec<Obs> {
    (0..len).map(|i| obs[i % obs.len().max(1)]).collect()
}

/// Scores of one model on test utterances, with baselines.
#[derive(Clone, Debug, Default)]
struct SplitScores {
    d: (f64, f64),
    cca: (f64, f64),
    d_mismatched: (f64, f64),
    cca_mismatched: (f64, f64),
    d_bigram: (f64, f64),
    cca_bigram: (f64, f64),
    d_mean_pose: (f64, f64),
}

fn score_split(
    model: &Model,
    test: &[&Utterance],
    train_mean: Pose,
    params: &SynthParams,
) -> SplitScores {
    let mut d_all = Vec::new();
    let mut d_mis = Vec::new();
    let mut d_big = Vec::new();
    let mut d_mean = Vec::new();
    let (mut c_all, mut c_mis, mut c_big) = (Vec::new(), Vec::new(), Vec::new());
    for (i, u) in test.iter().enumerate() {
        let own = model.synthesize(&[&u.obs], params);
        let other = test[(i + 1) % test.len()];
        let mis = model.synthesize(&[&fit_length(&other.obs, u.obs.len())], params);
        let big = model.poses_from_path(
            &model.sample_path(u.obs.len(), params.seed + i as u64),
            params,
        );
        d_all.extend(distances(&own, &u.poses));
        d_mis.extend(distances(&mis, &u.poses));
        d_big.extend(distances(&big, &u.poses));
        d_mean.extend(distances(&vec![train_mean; u.poses.len()], &u.poses));
        let real = pose_rows(&u.poses);
        c_all.push(cca(&pose_rows(&own), &real));
        c_mis.push(cca(&pose_rows(&mis), &real));
        c_big.push(cca(&pose_rows(&big), &real));
    }
    SplitScores {
        d: mean_std(&d_all),
        cca: mean_std(&c_all),
        d_mismatched: mean_std(&d_mis),
        cca_mismatched: mean_std(&c_mis),
        d_bigram: mean_std(&d_big),
        cca_bigram: mean_std(&c_big),
        d_mean_pose: mean_std(&d_mean),
    }
}

fn mean_pose(units: &[&Utterance]) -> Pose {
    let q: Vec<glam::Quat> = units
        .iter()
        .flat_map(|u| u.poses.iter().map(|p| p.to_quat()))
        .collect();
    Pose::from_quat(crate::motion::mean_quat(&q))
}

/// Per-take cross-validation results.
#[derive(Clone, Debug, Default)]
pub struct TakeScores {
    pub name: String,
    pub d: f64,
    pub cca: f64,
    pub cca_mismatched: f64,
    pub coupling_real: f64,
    pub coupling_synth: f64,
    pub coupling_mismatched: f64,
    pub spread_real: f64,
    pub spread_synth: f64,
    pub speed_real: f64,
    pub speed_synth: f64,
}

/// Trains on `train_takes`, synthesizes each of `test_takes` from its own
/// audio and from `mismatch`'s audio, and scores them.
fn cross_validate(
    train_takes: &[&Take],
    test_takes: &[&Take],
    mismatch: &dyn Fn(&Take) -> Vec<Obs>,
    train_params: &TrainParams,
    params: &SynthParams,
    plots: Option<(&Path, &str)>,
) -> Result<Vec<TakeScores>, Failure> {
    let owned: Vec<Take> = train_takes.iter().map(|t| (*t).clone()).collect();
    let units = utterance_units(&owned);
    let model =
        train(&units, train_params, vec![]).map_err(|e| Failure::BadInput(e.to_string()))?;
    let mut out = Vec::new();
    for take in test_takes {
        let unit_obs: Vec<Vec<Obs>> = take
            .utterances
            .iter()
            .map(|r| take.prosody.observations(r.clone()))
            .collect();
        let refs: Vec<&[Obs]> = unit_obs.iter().map(|u| u.as_slice()).collect();
        let own = model.synthesize(&refs, params);
        let other = mismatch(take);
        let mis = model.synthesize(&[&other], params);
        let rate = take.prosody.frame_rate;
        let (mut c_own, mut c_mis) = (Vec::new(), Vec::new());
        for r in &take.utterances {
            let real = pose_rows(&take.poses[r.clone()]);
            c_own.push(cca(&pose_rows(&own[r.clone()]), &real));
            c_mis.push(cca(&pose_rows(&mis[r.clone()]), &real));
        }
        if let Some((dir, tag)) = plots {
            let path = dir.join(format!("{tag}-{}.png", take.name));
            plot_angles(&path, &take.poses, &own, rate).map_err(Failure::BadInput)?;
        }
        out.push(TakeScores {
            name: format!("{}/{}", take.source, take.name),
            d: mean_std(&distances(&own, &take.poses)).0,
            cca: mean_std(&c_own).0,
            cca_mismatched: mean_std(&c_mis).0,
            coupling_real: coupling(&take.prosody.energy_db, &take.poses, rate),
            coupling_synth: coupling(&take.prosody.energy_db, &own, rate),
            coupling_mismatched: coupling(&take.prosody.energy_db, &mis, rate),
            spread_real: spread(&take.poses),
            spread_synth: spread(&own),
            speed_real: mean_std(&angular_speed(&take.poses, rate)).0,
            speed_synth: mean_std(&angular_speed(&own, rate)).0,
        });
    }
    Ok(out)
}

/// Summary of cross-validation over takes (means over takes).
#[derive(Clone, Debug, Default)]
pub struct CvSummary {
    pub d: f64,
    pub cca: f64,
    pub cca_mismatched: f64,
    pub coupling_real: f64,
    pub coupling_synth: f64,
    pub coupling_mismatched: f64,
    pub spread_ratio: f64,
    pub speed_ratio: f64,
}

pub fn summarise(s: &[TakeScores]) -> CvSummary {
    let m = |f: fn(&TakeScores) -> f64| mean_std(&s.iter().map(f).collect::<Vec<_>>()).0;
    CvSummary {
        d: m(|t| t.d),
        cca: m(|t| t.cca),
        cca_mismatched: m(|t| t.cca_mismatched),
        coupling_real: m(|t| t.coupling_real),
        coupling_synth: m(|t| t.coupling_synth),
        coupling_mismatched: m(|t| t.coupling_mismatched),
        spread_ratio: m(|t| t.spread_synth) / m(|t| t.spread_real).max(1e-9),
        speed_ratio: m(|t| t.speed_synth) / m(|t| t.speed_real).max(1e-9),
    }
}

/// Leave-one-take-out over `takes`: every take synthesized by a model that
/// never saw it; the mismatched control uses the next take's audio.
pub fn leave_one_take_out(
    takes: &[Take],
    train_params: &TrainParams,
    params: &SynthParams,
    plots: Option<(&Path, &str)>,
) -> Result<Vec<TakeScores>, Failure> {
    let mut all = Vec::new();
    for (i, take) in takes.iter().enumerate() {
        let rest: Vec<&Take> = takes
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, t)| t)
            .collect();
        let other = &takes[(i + 1) % takes.len()];
        let mismatch = |t: &Take| -> Vec<Obs> {
            let o = other.prosody.observations(0..other.prosody.len());
            fit_length(&o, t.frames())
        };
        all.extend(cross_validate(
            &rest,
            &[take],
            &mismatch,
            train_params,
            params,
            plots,
        )?);
    }
    Ok(all)
}

/// Leave-one-source-out: each source's takes synthesized by a model trained
/// on the other sources.
pub fn leave_one_source_out(
    takes: &[Take],
    train_params: &TrainParams,
    params: &SynthParams,
) -> Result<Vec<(String, Vec<TakeScores>)>, Failure> {
    let mut sources: Vec<String> = takes.iter().map(|t| t.source.clone()).collect();
    sources.sort();
    sources.dedup();
    let mut out = Vec::new();
    for s in &sources {
        let (test, rest): (Vec<&Take>, Vec<&Take>) = takes.iter().partition(|t| &t.source == s);
        if rest.is_empty() {
            continue;
        }
        let other = rest[0];
        let mismatch = |t: &Take| -> Vec<Obs> {
            let o = other.prosody.observations(0..other.prosody.len());
            fit_length(&o, t.frames())
        };
        out.push((
            s.clone(),
            cross_validate(&rest, &test, &mismatch, train_params, params, None)?,
        ));
    }
    Ok(out)
}

// ---------------------------------------------------------------------------
// Plots.

/// Three stacked panels (pitch, yaw, roll) of original (blue) and
/// synthesized (orange) angles over time.
pub fn plot_angles(path: &Path, real: &[Pose], synth: &[Pose], rate: f64) -> Result<(), String> {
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
    img.save(path)
        .map_err(|e| format!("{}: cannot write the plot: {e}", path.display()))
}

// ---------------------------------------------------------------------------
// The command.

fn f2((m, s): (f64, f64)) -> String {
    format!("{m:.2} ± {s:.2}")
}

pub fn run(a: EvalArgs) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let defaults = synth_defaults(SynthDefaults::default(), &a.synth)?;
    std::fs::create_dir_all(&a.output).map_err(|e| {
        Failure::BadInput(format!(
            "{}: cannot create the report folder: {e}",
            a.output.display()
        ))
    })?;
    let takes = crate::corpus::load_corpus(&a.corpus, &corpus_options(&a.corpus_args))
        .map_err(|e| Failure::BadInput(e.to_string()))?;
    let units = utterance_units(&takes);
    let params = synth_params(&defaults, a.seed);
    let mut md = String::new();
    let _ = writeln!(md, "# headmotion evaluation\n");
    let _ = writeln!(
        md,
        "Corpus: {} takes, {} utterances, {:.1} s. Synthesis: key poses {}/s, noise ±{}°, grammar weight {}, insertion penalty {}, seed {}.\n",
        takes.len(),
        units.len(),
        units.iter().map(|u| u.poses.len()).sum::<usize>() as f64 / 120.0,
        defaults.keyframe_rate,
        defaults.noise_deg,
        defaults.grammar_weight,
        defaults.insertion_penalty,
        a.seed
    );

    // Prosody–pose CCA of the data itself.
    let data_cca: Vec<f64> = units
        .iter()
        .map(|u| {
            let x: Vec<Vec<f64>> = u
                .obs
                .iter()
                .map(|o| o.iter().map(|v| *v as f64).collect())
                .collect();
            cca(&x, &pose_rows(&u.poses))
        })
        .collect();
    let _ = writeln!(
        md,
        "## Prosody–pose CCA of the data\n\nPer utterance, 6-D prosody vs 3-D pose: {} (the paper reports r ≈ 0.7 on its data).\n",
        f2(mean_std(&data_cca))
    );

    // The paper's protocol: every fifth utterance tested.
    let test: Vec<&Utterance> = units.iter().skip(4).step_by(5).collect();
    let train_units: Vec<Utterance> = units
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 5 != 4)
        .map(|(_, u)| u.clone())
        .collect();
    let train_refs: Vec<&Utterance> = train_units.iter().collect();
    let train_mean = mean_pose(&train_refs);
    let configs = if a.quick {
        vec![ModelConfig::default()]
    } else {
        paper_configs()
    };
    let _ = writeln!(
        md,
        "## The paper's protocol (80/20 by utterance)\n\n{} training and {} test utterances. D̄: Euclidean distance between original and synthesized Euler angles, degrees, mean ± std over frames. CCA: first canonical correlation per test utterance, mean ± std. Baselines on the same test utterances: the model driven by another test utterance's audio (mismatched), a path drawn from the bigram alone, and the training mean pose.\n",
        train_units.len(),
        test.len()
    );
    let _ = writeln!(
        md,
        "| config | D̄ | CCA | D̄ mismatched | CCA mismatched | D̄ bigram alone | CCA bigram alone | D̄ mean pose | train s |\n|---|---|---|---|---|---|---|---|---|"
    );
    for config in &configs {
        let t0 = std::time::Instant::now();
        let tp = TrainParams {
            config: *config,
            synthesis: defaults,
            ..Default::default()
        };
        let model = match train(&train_units, &tp, vec![]) {
            Ok(m) => m,
            Err(e) => {
                let _ = writeln!(md, "| {} | cannot train: {e} |||||||", config.label());
                continue;
            }
        };
        let secs = t0.elapsed().as_secs_f64();
        let s = score_split(&model, &test, train_mean, &params);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {secs:.2} |",
            config.label(),
            f2(s.d),
            f2(s.cca),
            f2(s.d_mismatched),
            f2(s.cca_mismatched),
            f2(s.d_bigram),
            f2(s.cca_bigram),
            f2(s.d_mean_pose)
        );
        eprintln!("headmotion: eval: {} done", config.label());
    }

    // Cross-validation.
    let cv_config = a.model.config()?;
    let tp = TrainParams {
        config: cv_config,
        synthesis: defaults,
        ..Default::default()
    };
    let loto = leave_one_take_out(&takes, &tp, &params, Some((&a.output, "loto")))?;
    let sum = summarise(&loto);
    let _ = writeln!(
        md,
        "\n## Leave one take out ({})\n\nEach take synthesized from its own audio by a model trained on the other takes. Coupling: Pearson r between 25 ms energy (dB) and head angular speed, both smoothed over 200 ms; the mismatched track is made from the next take's audio and scored against this take's speech. Spread: RMS over axes of each angle's std. Plots: `loto-TAKE.png` (blue original, orange synthesized; pitch, yaw, roll).\n",
        cv_config.label()
    );
    let _ = writeln!(
        md,
        "| take | D̄ ° | CCA | CCA mismatched | coupling real | coupling synth | coupling mismatched | spread real ° | spread synth ° | speed real °/s | speed synth °/s |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for t in &loto {
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.1} | {:.1} |",
            t.name, t.d, t.cca, t.cca_mismatched, t.coupling_real, t.coupling_synth, t.coupling_mismatched,
            t.spread_real, t.spread_synth, t.speed_real, t.speed_synth
        );
    }
    write_summary(&mut md, "mean over takes", &sum);

    let loso = leave_one_source_out(&takes, &tp, &params)?;
    let _ = writeln!(md, "\n## Leave one source out ({})\n", cv_config.label());
    let _ = writeln!(
        md,
        "| held-out source | takes | D̄ ° | CCA | CCA mismatched | coupling real | coupling synth | coupling mismatched | spread ratio | speed ratio |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for (source, scores) in &loso {
        let s = summarise(scores);
        let _ = writeln!(
            md,
            "| {source} | {} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} |",
            scores.len(),
            s.d,
            s.cca,
            s.cca_mismatched,
            s.coupling_real,
            s.coupling_synth,
            s.coupling_mismatched,
            s.spread_ratio,
            s.speed_ratio
        );
    }
    // Mouth opening from audio against the real jaw.
    let _ = writeln!(
        md,
        "\n## Mouth opening from audio vs the real jaw\n\nPearson r per take between the predicted jaw drop (`AU26_JawDrop` weight from the audio alone) and the captured opening (BEAT2: jaw-joint rotation about X, degrees; Live Link Face: ARKit `JawOpen`), raw and both smoothed over 100 ms.\n\n| take | r | r smoothed |\n|---|---|---|"
    );
    for (take, r, rs) in mouth_correlations(&takes)? {
        let _ = writeln!(md, "| {take} | {r:.3} | {rs:.3} |");
    }
    let _ = writeln!(
        md,
        "\nEvaluation took {:.1} s.",
        started.elapsed().as_secs_f64()
    );
    let path = a.output.join("report.md");
    crate::sink::write_atomic(&path, md.as_bytes())?;
    println!("{md}");
    Ok(())
}

/// (take, r, r after 100 ms smoothing) for every take with jaw data.
pub fn mouth_correlations(takes: &[Take]) -> Result<Vec<(String, f64, f64)>, Failure> {
    let mut out = Vec::new();
    for t in takes {
        let Some(jaw) = &t.jaw else { continue };
        let face =
            crate::face::animate::animate(&t.prosody, &crate::face::animate::FaceParams::default());
        let predicted: Vec<f64> = face.jaw_open().iter().map(|v| *v as f64).collect();
        let real: Vec<f64> = jaw.iter().map(|v| *v as f64).collect();
        let w = (0.1 * t.prosody.frame_rate) as usize;
        out.push((
            format!("{}/{}", t.source, t.name),
            pearson(&predicted, &real),
            pearson(&moving_average(&predicted, w), &moving_average(&real, w)),
        ));
    }
    Ok(out)
}

fn write_summary(md: &mut String, label: &str, s: &CvSummary) {
    let _ = writeln!(
        md,
        "\n**{label}**: D̄ {:.2}°, CCA {:.3} vs mismatched {:.3} (gain {:+.3}); coupling real {:.3}, synthesized {:.3}, mismatched {:.3}; spread ratio synth/real {:.2}; angular speed ratio {:.2}.",
        s.d,
        s.cca,
        s.cca_mismatched,
        s.cca - s.cca_mismatched,
        s.coupling_real,
        s.coupling_synth,
        s.coupling_mismatched,
        s.spread_ratio,
        s.speed_ratio
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cca_of_a_linear_map_is_one_and_of_noise_is_small() {
        let x: Vec<Vec<f64>> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.1;
                vec![t.sin(), (0.3 * t).cos(), (1.7 * t).sin()]
            })
            .collect();
        let y: Vec<Vec<f64>> = x
            .iter()
            .map(|r| vec![2.0 * r[0] - r[2], r[1] + 0.5 * r[0]])
            .collect();
        assert!((cca(&x, &y) - 1.0).abs() < 1e-6);
        let z: Vec<Vec<f64>> = (0..500)
            .map(|i| vec![crate::random::uniform(3, crate::random::Stream::Gaze, i) - 0.5])
            .collect();
        assert!(cca(&x, &z) < 0.2);
        let constant = vec![vec![1.0]; 500];
        assert_eq!(cca(&x, &constant), 0.0);
    }

    #[test]
    fn coupling_sees_motion_that_follows_energy() {
        let rate = 120.0;
        let energy: Vec<f32> = (0..2400)
            .map(|i| if (i / 240) % 2 == 0 { -20.0 } else { -60.0 })
            .collect();
        let mut yaw = 0.0f32;
        let poses: Vec<Pose> = energy
            .iter()
            .enumerate()
            .map(|(i, e)| {
                if *e > -30.0 {
                    yaw += 0.2 * ((i as f32) * 0.05).sin();
                }
                Pose::new(0.0, yaw, 0.0)
            })
            .collect();
        assert!(coupling(&energy, &poses, rate) > 0.5);
        let still = vec![Pose::NEUTRAL; 2400];
        assert_eq!(coupling(&energy, &still, rate), 0.0);
    }
}
