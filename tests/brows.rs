//! Brows and upper face from the voice, measured: the 95th percentiles of
//! AU1, AU2, AU4 and AU5 on the bundled sample and on the Live Link Face
//! take's audio, and the Pearson r of our AU1 with the take's captured
//! `BrowInnerUp` (lag 0 and the best lag within ±100 ms) beside a
//! loudness-only baseline, and the fit held out: leave half out (fit on
//! one half of the take, score on the other) and four blocks of 5 s (fit
//! on three, score on the fourth), the held-out frames pooled into one
//! r over the take beside the loudness shaped and scaled alike. The
//! defaults were fitted on this same take, so the whole-take r is a fit,
//! not a held-out score. Prints the figures (`cargo test --test brows --
//! --nocapture`).

mod common;

use headmotion::face::animate::{animate, FaceParams};
use headmotion::face::brows::{
    best_lag_r, features, fit, lagged_r, loudness_baseline, range_gain, select, upper_face,
    BrowParams, BrowTargets, FIT_LEAD_STEPS, FIT_LEAD_STEP_S, FIT_TAUS_S,
};
use headmotion::face::Shape;
use headmotion::prosody::Prosody;
use headmotion::stats::{percentile, smooth_zero_phase};
use std::ops::Range;
use std::path::Path;

/// ±100 ms at the 120 frames/s of the prosody.
const MAX_LAG: i64 = 12;

/// p95 of AU1, AU2, AU4, AU5 (left side) of the face animated from `prosody`.
fn p95s(prosody: &Prosody) -> [f32; 4] {
    let face = animate(prosody, &FaceParams::default());
    let col = |s: Shape| -> Vec<f32> { face.weights.iter().map(|w| w[s]).collect() };
    [
        Shape::InnerBrowRaiserL,
        Shape::OuterBrowRaiserL,
        Shape::BrowLowererL,
        Shape::UpperLidRaiserL,
    ]
    .map(|s| percentile(&col(s), 95.0))
}

/// `values` at `times` sampled linearly at frames j / `rate`, j < `n`.
fn resample(times: &[f64], values: &[f32], n: usize, rate: f64) -> Vec<f32> {
    let mut k = 0;
    (0..n)
        .map(|j| {
            let t = j as f64 / rate;
            while k + 2 < times.len() && times[k + 1] < t {
                k += 1;
            }
            let (t0, t1) = (times[k], times[(k + 1).min(times.len() - 1)]);
            let x = if t1 > t0 {
                ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (a, b) = (values[k], values[(k + 1).min(values.len() - 1)]);
            a + (b - a) * x as f32
        })
        .collect()
}

#[test]
fn the_brows_move_with_the_voice() {
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let prosody = headmotion::prosody::analyse_wav_file(&sample, &Default::default()).unwrap();
    let p = p95s(&prosody);
    println!(
        "assets/sample.wav p95: AU1 {:.2}, AU2 {:.2}, AU4 {:.2}, AU5 {:.2}",
        p[0], p[1], p[2], p[3]
    );
    let sample_p95 = p;
    // How long the face animation takes (mouth by loudness, brows, blinks,
    // gaze plan; the phone recogniser is not part of it): printed, not
    // asserted, best of three.
    let seconds = prosody.len() as f64 / prosody.frame_rate;
    let best = (0..3)
        .map(|_| {
            let t = std::time::Instant::now();
            std::hint::black_box(animate(&prosody, &FaceParams::default()));
            t.elapsed().as_secs_f64()
        })
        .fold(f64::MAX, f64::min);
    println!(
        "face animation of assets/sample.wav ({seconds:.1} s): {:.1} ms, {:.0}× real time (this build's profile, one thread)",
        best * 1000.0,
        seconds / best
    );

    // The brows rise on speech; they lower on speech with flat, low
    // phrases (the Live Link take has one; the sample's two phrases both
    // raise, and a phrase does not do both).
    let raises = |p: [f32; 4]| assert!(p[0] >= 0.3 || p[1] >= 0.3, "brow raise p95 {p:?}");
    let lowers = |p: [f32; 4]| assert!(p[2] > 0.02, "AU4 unused: p95 {}", p[2]);
    let Some(dir) = common::shared_data("headmotion/livelinkface") else {
        raises(sample_p95);
        return;
    };
    let prosody =
        headmotion::prosody::analyse_wav_file(&dir.join("take1.wav"), &Default::default()).unwrap();
    let p = p95s(&prosody);
    println!(
        "Live Link take1 audio p95: AU1 {:.2}, AU2 {:.2}, AU4 {:.2}, AU5 {:.2}",
        p[0], p[1], p[2], p[3]
    );
    let take_p95 = p;

    let file = std::fs::File::open(dir.join("take1.csv")).unwrap();
    let take = headmotion::formats::livelink::read_livelink(file, "take1.csv").unwrap();
    let n = prosody.len();
    let rate = prosody.frame_rate;
    let curve = |s: Shape| {
        let v: Vec<f32> = take.weights.iter().map(|w| w[s]).collect();
        resample(&take.motion.times, &v, n, rate)
    };
    let inner_up = curve(Shape::InnerBrowRaiserL);
    let outer_up = curve(Shape::OuterBrowRaiserL);
    let down = curve(Shape::BrowLowererL);
    let wide = curve(Shape::UpperLidRaiserL);
    let cheek = curve(Shape::CheekRaiserL);
    println!(
        "Live Link take1 capture p95: BrowInnerUp {:.2}, BrowOuterUpLeft {:.2}, BrowDownLeft {:.2}, EyeWideLeft {:.2}, CheekSquintLeft {:.2}",
        percentile(&inner_up, 95.0),
        percentile(&outer_up, 95.0),
        percentile(&down, 95.0),
        percentile(&wide, 95.0),
        percentile(&cheek, 95.0)
    );

    let ours = upper_face(&prosody, &BrowParams::default());
    let r0 = lagged_r(&ours.inner, &inner_up, 0);
    let (rb, lag) = best_lag_r(&ours.inner, &inner_up, MAX_LAG);
    // The baselines: the loudness alone, shaped (smoothed, delayed) as
    // the brows are, and plainly smoothed by 0.2 s.
    let f = features(&prosody);
    let loud = loudness_baseline(&f, &BrowParams::default());
    let plain = smooth_zero_phase(&f.loudness, 0.2, rate);
    let b0 = lagged_r(&loud, &inner_up, 0);
    let (bb, blag) = best_lag_r(&loud, &inner_up, MAX_LAG);
    let (pb, plag) = best_lag_r(&plain, &inner_up, MAX_LAG);
    println!(
        "AU1 vs BrowInnerUp (fitted on this take): r {r0:.3} at lag 0, best {rb:.3} at {:+.0} ms; loudness baseline shaped alike {b0:.3} at lag 0, best {bb:.3} at {:+.0} ms; plain loudness (0.2 s smoothing) {:.3} at lag 0, best {pb:.3} at {:+.0} ms",
        lag as f64 / rate * 1000.0,
        blag as f64 / rate * 1000.0,
        lagged_r(&plain, &inner_up, 0),
        plag as f64 / rate * 1000.0
    );
    // Raised inner brows and lowered brows are antagonists in the capture;
    // ours must not move them together.
    let real_pair = lagged_r(&inner_up, &down, 0);
    let ours_pair = lagged_r(&ours.inner, &ours.lower, 0);
    println!("AU1 with AU4: r {ours_pair:.3} (BrowInnerUp with BrowDownLeft in the capture {real_pair:.3})");
    for (name, model, target) in [
        ("AU2 vs BrowOuterUpLeft", &ours.outer, &outer_up),
        ("AU4 vs BrowDownLeft", &ours.lower, &down),
        ("AU5 vs EyeWideLeft", &ours.wide, &wide),
    ] {
        let (r, l) = best_lag_r(model, target, MAX_LAG);
        println!(
            "{name}: r {:.3} at lag 0, best {r:.3} at {:+.0} ms",
            lagged_r(model, target, 0),
            l as f64 / rate * 1000.0
        );
    }

    // The fit, and the fit held out: each fold fits on the frames outside
    // its test block and predicts the block; the predictions of all the
    // folds are pooled into one r over the take (per block, r is often
    // undefined: this take's brows rest through whole blocks).
    let targets = BrowTargets {
        inner_up: &inner_up,
        outer_up: &outer_up,
        down: &down,
        wide: &wide,
    };
    let full = fit(&prosody, &targets, std::slice::from_ref(&(0..n)));
    println!("fit on the whole take: {full:?}");
    // The defaults are that fit, inside the grid searched.
    assert_eq!(full, BrowParams::default());
    let leads = FIT_LEAD_STEPS.start as f64 * FIT_LEAD_STEP_S
        ..(FIT_LEAD_STEPS.end - 1) as f64 * FIT_LEAD_STEP_S;
    assert!(
        leads.start < full.lead_s && full.lead_s < leads.end,
        "lead {} at the grid's edge",
        full.lead_s
    );
    assert!(
        full.tau_s < FIT_TAUS_S[FIT_TAUS_S.len() - 1],
        "smoothing {} at the grid's edge",
        full.tau_s
    );
    let block = |a: f64, b: f64| ((a * rate) as usize).min(n)..((b * rate) as usize).min(n);
    let schemes: [(&str, Vec<Range<usize>>); 2] = [
        ("leave half out", vec![0..n / 2, n / 2..n]),
        (
            "4 blocks of 5 s",
            vec![
                block(0.0, 5.0),
                block(5.0, 10.0),
                block(10.0, 15.0),
                block(15.0, 99.0),
            ],
        ),
    ];
    let mut held_out = Vec::new();
    for (name, folds) in &schemes {
        let (mut pred, mut base) = (vec![0f32; n], vec![0f32; n]);
        for test in folds {
            let train = [0..test.start, test.end..n];
            let p = fit(&prosody, &targets, &train);
            let model = upper_face(&prosody, &p).inner;
            let loud = loudness_baseline(&f, &p);
            let g = range_gain(&select(&loud, &train), &select(&inner_up, &train));
            for j in test.clone() {
                pred[j] = model[j];
                base[j] = (g * loud[j]).clamp(0.0, 1.0);
            }
            println!(
                "{name}, fit outside {:.1}–{:.1} s: AU1 r {:.3} in the block (loudness {:.3}); tau {} s, lead {:+.3} s",
                test.start as f64 / rate,
                test.end as f64 / rate,
                lagged_r(&model[test.clone()], &inner_up[test.clone()], 0),
                lagged_r(&loud[test.clone()], &inner_up[test.clone()], 0),
                p.tau_s,
                p.lead_s
            );
        }
        let (r, b) = (lagged_r(&pred, &inner_up, 0), lagged_r(&base, &inner_up, 0));
        println!(
            "{name}: held-out AU1 r {r:.3} over the take, loudness shaped and scaled alike {b:.3}"
        );
        held_out.push((r, b));
    }
    raises(sample_p95);
    raises(take_p95);
    lowers(take_p95);
    assert!(
        ours_pair < 0.0,
        "AU1 and AU4 move together (r {ours_pair}); the capture's are {real_pair}"
    );
    assert!(
        r0 > b0,
        "AU1 r {r0} does not beat the loudness baseline {b0}"
    );
    for (r, b) in held_out {
        assert!(
            r > b,
            "held out, AU1 r {r} does not beat the loudness baseline {b}"
        );
    }
}
