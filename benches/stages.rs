//! Benchmarks of the hot paths, one group per stage, sizes as parameters,
//! seeded data: LBG vector quantization, one Baum–Welch iteration, network
//! Viterbi decoding, CPU morphing of the bundled head, PNG encoding.
//! `cargo bench` runs them (a measurement, not a test).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use headmotion::model::decode::{decode, NetworkParams};
use headmotion::model::hmm::{baum_welch_step, Obs};
use headmotion::model::{vq, Model};
use headmotion::random::{uniform, Stream};
use std::hint::black_box;

/// Seeded observations: smooth curves plus noise, like normalised prosody.
fn observations(frames: usize, seed: u64) -> Vec<Obs> {
    (0..frames)
        .map(|t| {
            std::array::from_fn(|d| {
                let phase = t as f32 * 0.05 * (d + 1) as f32;
                phase.sin() + (uniform(seed, Stream::Gaze, (t * 6 + d) as u64) as f32 - 0.5)
            })
        })
        .collect()
}

fn bench_vq(c: &mut Criterion) {
    let mut g = c.benchmark_group("vq");
    for n in [2_000usize, 20_000] {
        let points: Vec<[f64; 3]> = (0..n as u64)
            .map(|i| {
                let u = |k: u64| 20.0 * (uniform(7, Stream::Gaze, 3 * i + k) - 0.5);
                [u(0), u(1), u(2)]
            })
            .collect();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("lbg-16", n), &points, |b, p| {
            b.iter(|| vq::lbg(black_box(p), 16))
        });
    }
    g.finish();
}

fn bench_hmm(c: &mut Criterion) {
    let model = Model::bundled().expect("the bundled model loads");
    let mut g = c.benchmark_group("hmm");
    for frames in [1_200usize, 12_000] {
        let seqs: Vec<Vec<Obs>> = (0..10).map(|s| observations(frames / 10, s)).collect();
        let refs: Vec<&[Obs]> = seqs.iter().map(|s| s.as_slice()).collect();
        let floor = [0.01; headmotion::prosody::DIM];
        g.throughput(Throughput::Elements(frames as u64));
        g.bench_with_input(
            BenchmarkId::new("baum-welch-iteration", frames),
            &refs,
            |b, refs| {
                b.iter(|| {
                    let mut h = model.hmms[0].clone();
                    baum_welch_step(&mut h, black_box(refs), &floor)
                })
            },
        );
    }
    g.finish();
}

fn bench_decode(c: &mut Criterion) {
    let model = Model::bundled().expect("the bundled model loads");
    let mut g = c.benchmark_group("decode");
    for frames in [1_200usize, 7_200] {
        let obs = observations(frames, 3);
        g.throughput(Throughput::Elements(frames as u64));
        g.bench_with_input(BenchmarkId::new("network-viterbi", frames), &obs, |b, o| {
            b.iter(|| {
                decode(
                    &model.hmms,
                    &model.bigram,
                    &NetworkParams::default(),
                    black_box(o),
                    None,
                )
            })
        });
    }
    g.finish();
}

fn bench_morph(c: &mut Criterion) {
    let rig = headmotion::face::bundled::bundled_head().expect("the bundled head loads");
    let part = rig
        .parts
        .iter()
        .max_by_key(|p| p.targets.len())
        .expect("the head has parts");
    let mut g = c.benchmark_group("morph");
    for active in [4usize, 46] {
        let weights: Vec<f32> = (0..rig.shape_names.len())
            .map(|i| if i < active { 0.5 } else { 0.0 })
            .collect();
        let mut out = Vec::new();
        g.throughput(Throughput::Elements(part.positions.len() as u64));
        g.bench_function(BenchmarkId::new("bundled-head-shapes", active), |b| {
            b.iter(|| headmotion::face::morph_part(part, black_box(&weights), &mut out))
        });
    }
    g.finish();
}

fn bench_png(c: &mut Criterion) {
    let mut g = c.benchmark_group("png");
    for (w, h) in [(512u32, 512u32), (1920, 1080)] {
        let rgba: Vec<u8> = (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                [(x % 256) as u8, (y % 256) as u8, 90, 255]
            })
            .collect();
        let frame = headmotion::render::Frame {
            width: w,
            height: h,
            rgba,
        };
        g.throughput(Throughput::Bytes(frame.rgba.len() as u64));
        g.bench_function(BenchmarkId::new("encode", format!("{w}x{h}")), |b| {
            b.iter(|| headmotion::sink::encode_png(black_box(&frame)))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_vq,
    bench_hmm,
    bench_decode,
    bench_morph,
    bench_png
);
criterion_main!(benches);
