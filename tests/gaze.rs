//! Gaze that addresses the camera, measured on whole performances: the
//! correlation of head-yaw velocity with eye-yaw velocity while the eyes
//! are on the camera (the vestibulo-ocular reflex makes it strongly
//! negative), and how much the eyes' world direction varies beside the
//! head's yaw; saccade durations against amplitude (the main sequence),
//! when aversions start and end relative to the speech, blinks with large
//! gaze shifts, and the eyes and lids of `--look-at` points. Prints the
//! figures (`cargo test --test gaze -- --nocapture`) for the bundled sample
//! and, when present, `../shared/data` speech.

mod common;

use headmotion::face::animate::{animate, FaceParams};
use headmotion::face::gaze::{phrases, plan, velocity_correlation, LookAt, EVOKED_BLINK_DEG};
use headmotion::face::Shape;
use headmotion::model::{Model, SynthParams};
use headmotion::perform::{perform, PerformanceParams};
use headmotion::prosody::Prosody;
use std::path::Path;

fn params(model: &Model, face: FaceParams) -> PerformanceParams {
    PerformanceParams {
        synth: SynthParams::from_model(model, 1),
        face,
        motion_scale: 1.0,
        keys: Vec::new(),
        segment: Default::default(),
        layers: Default::default(),
    }
}

fn prosody(path: &Path) -> Prosody {
    headmotion::prosody::analyse_wav_file(path, &Default::default()).unwrap()
}

/// (correlation outside aversions, world-gaze yaw sd / head-yaw sd).
fn figures(path: &Path) -> (f64, f64) {
    let model = Model::bundled().unwrap();
    let prosody = prosody(path);
    let params = params(&model, FaceParams::default());
    let averted = animate(&prosody, &params.face).averted;
    let track = perform(&model, prosody, &params).unwrap().track;
    let head: Vec<f32> = track.poses.iter().map(|p| p.yaw).collect();
    let eyes: Vec<f32> = track.gaze.iter().map(|g| g.0).collect();
    // Runs of frames on the camera (both neighbours too: no saccade).
    let on: Vec<bool> = averted.iter().map(|a| !a).collect();
    let (mut h, mut e) = (Vec::new(), Vec::new());
    for j in 1..on.len() {
        if on[j] && on[j - 1] {
            h.extend_from_slice(&[head[j - 1], head[j]]);
            e.extend_from_slice(&[eyes[j - 1], eyes[j]]);
        }
    }
    // Velocities pairwise within the runs.
    let dh: Vec<f64> = h.chunks(2).map(|p| (p[1] - p[0]) as f64).collect();
    let de: Vec<f64> = e.chunks(2).map(|p| (p[1] - p[0]) as f64).collect();
    let r = headmotion::stats::pearson(&dh, &de);
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let head64: Vec<f64> = head.iter().map(|v| *v as f64).collect();
    let world_yaw: Vec<f64> = head
        .iter()
        .zip(&eyes)
        .map(|(h, e)| (h + e) as f64)
        .collect();
    // The whole-clip correlation, for comparison with the old figure.
    let all = velocity_correlation(&head, &eyes);
    println!(
        "{}: r(head-yaw vel, eye-yaw vel) on camera {r:.2} (all frames {all:.2}); world gaze yaw sd {:.2}° vs head yaw sd {:.2}° (ratio {:.2})",
        path.display(),
        sd(&world_yaw),
        sd(&head64),
        sd(&world_yaw) / sd(&head64)
    );
    (r, sd(&world_yaw) / sd(&head64))
}

#[test]
fn the_eyes_hold_the_camera_while_the_head_turns() {
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let (r, ratio) = figures(&sample);
    assert!(r <= -0.6, "r = {r}");
    assert!(ratio <= 0.5, "world/head spread {ratio}");
    let Some(data) = common::shared_data("") else {
        return;
    };
    for sub in SHARED {
        let p = data.join(sub);
        if p.exists() {
            let (r, ratio) = figures(&p);
            assert!(r <= -0.6 && ratio <= 0.5, "{sub}: {r} {ratio}");
        }
    }
}

const SHARED: [&str; 2] = ["keele/f1nw0000.wav", "headmotion/livelinkface/take1.wav"];

/// The bundled sample and the shared speech present.
fn speech() -> Vec<std::path::PathBuf> {
    let mut out = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav")];
    if let Some(data) = common::shared_data("") {
        out.extend(SHARED.iter().map(|s| data.join(s)).filter(|p| p.exists()));
    }
    out
}

#[test]
fn saccades_last_as_the_main_sequence_says() {
    // Wide aversions, so the amplitudes spread out; on every speech file.
    let face = FaceParams {
        gaze_spread_deg: 6.0,
        ..FaceParams::default()
    };
    let (mut amp, mut dur) = (Vec::new(), Vec::new());
    for path in speech() {
        let prosody = prosody(&path);
        let g = plan(&prosody, &face).world;
        // Each movement: a run of frames where the world direction changes.
        let mut j = 1;
        while j < g.len() {
            if g[j] == g[j - 1] {
                j += 1;
                continue;
            }
            let a = j - 1;
            while j < g.len() && g[j] != g[j - 1] {
                j += 1;
            }
            let (from, to) = (g[a], g[j - 1]);
            let amplitude = ((to.0 - from.0) as f64).hypot((to.1 - from.1) as f64);
            // Frames a .. j-1 (last before, first after) span the
            // movement: j - 1 - a frames is the duration plus one frame on
            // average over the saccade's phase against the frames.
            amp.push(amplitude);
            dur.push((j - 2 - a) as f64 / prosody.frame_rate);
        }
    }
    assert!(amp.len() >= 6, "{} saccades", amp.len());
    // Least-squares line duration = slope · amplitude + intercept.
    let n = amp.len() as f64;
    let (ma, md) = (amp.iter().sum::<f64>() / n, dur.iter().sum::<f64>() / n);
    let sxy: f64 = amp.iter().zip(&dur).map(|(a, d)| (a - ma) * (d - md)).sum();
    let sxx: f64 = amp.iter().map(|a| (a - ma).powi(2)).sum();
    let slope = sxy / sxx;
    let intercept = md - slope * ma;
    let max = amp.iter().cloned().fold(0.0, f64::max);
    let min = amp.iter().cloned().fold(f64::MAX, f64::min);
    println!(
        "{} saccades of {min:.1}–{max:.1}°: duration = {:.2} ms/° × A + {:.1} ms (main sequence 2.2 ms/° + 21 ms)",
        amp.len(),
        slope * 1000.0,
        intercept * 1000.0
    );
    assert!((slope - 0.0022).abs() < 0.0006, "slope {slope}");
    assert!((intercept - 0.021).abs() < 0.009, "intercept {intercept}");
}

#[test]
fn aversions_come_with_utterance_starts_and_end_before_the_phrase_ends() {
    let (mut starts, mut near, mut ends, mut back) = (0, 0, 0, 0);
    let (mut early, mut early_n, mut rest, mut rest_n) = (0, 0, 0, 0);
    for path in speech() {
        let prosody = prosody(&path);
        let rate = prosody.frame_rate;
        let speech = phrases(&prosody);
        for seed in 1..=5 {
            let face = FaceParams {
                seed,
                ..FaceParams::default()
            };
            let g = plan(&prosody, &face);
            for s in g.saccades.iter().step_by(2) {
                starts += 1;
                // From a second before an onset to 0.1 s after it.
                near += speech
                    .iter()
                    .any(|(o, _)| (o - 1.0..=o + 0.1).contains(&s.start_s))
                    as usize;
            }
            for &(onset, end) in &speech {
                // On the target over the last 0.25 s of every phrase.
                let a = ((end - 0.25) * rate).max(0.0) as usize;
                let b = ((end * rate) as usize).min(g.averted.len());
                ends += 1;
                back += g.averted[a..b].iter().all(|v| !v) as usize;
                let c = ((onset + 1.0).min(end) * rate) as usize;
                let o = (onset * rate) as usize;
                early += g.averted[o..c.min(b)].iter().filter(|v| **v).count();
                early_n += c.min(b).saturating_sub(o);
                rest += g.averted[c.min(b)..b].iter().filter(|v| **v).count();
                rest_n += b.saturating_sub(c.min(b));
            }
        }
    }
    let share = |a: usize, n: usize| 100.0 * a as f64 / n.max(1) as f64;
    println!(
        "aversions: {near} of {starts} start within −1.0..+0.1 s of a speech onset ({:.0} %); back on the target over the last 0.25 s of {back} of {ends} phrases; averted {:.0} % of the first second of phrases against {:.0} % of the rest (seeds 1–5)",
        share(near, starts),
        share(early, early_n),
        share(rest, rest_n)
    );
    assert!(starts > 0);
    assert!(near * 10 >= starts * 6, "{near} of {starts}");
    assert_eq!(back, ends);
    assert!(share(early, early_n) > 2.0 * share(rest, rest_n));
}

#[test]
fn large_gaze_shifts_bring_a_blink() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let prosody = prosody(&path);
    let (mut large, mut blinked, mut small, mut small_blinked) = (0, 0, 0, 0);
    for seed in 1..=10 {
        let face = FaceParams {
            seed,
            gaze_spread_deg: 5.0,
            ..FaceParams::default()
        };
        let g = plan(&prosody, &face);
        let w = animate(&prosody, &face).weights;
        for s in &g.saccades {
            let a = (s.start_s * prosody.frame_rate) as usize;
            let b = (a + 18).min(w.len());
            let closed = w[a.min(b)..b].iter().any(|w| w[Shape::BlinkL] >= 0.99);
            if s.amplitude_deg >= EVOKED_BLINK_DEG {
                large += 1;
                blinked += closed as usize;
            } else {
                small += 1;
                small_blinked += closed as usize;
            }
        }
    }
    println!(
        "blinks within 150 ms of a saccade's start: {blinked} of {large} saccades ≥ {EVOKED_BLINK_DEG}°, {small_blinked} of {small} smaller (sample, spread 5°, seeds 1–10)"
    );
    assert!(large > 0);
    assert_eq!(blinked, large);
    assert!(small_blinked * 2 < small);
}

#[test]
fn look_at_turns_the_eyes_toward_the_point_and_the_lids_follow() {
    let model = Model::bundled().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    // Mean eye direction in the head, and the lids, over frames on target.
    let look = |look_at: LookAt| {
        let face = FaceParams {
            look_at,
            gaze_spread_deg: 0.0,
            blinks_per_minute: 0.0,
            ..FaceParams::default()
        };
        let mut p = params(&model, face);
        p.motion_scale = 0.0;
        let t = perform(&model, prosody(&path), &p).unwrap().track;
        let n = t.gaze.len() as f32;
        let mean = |f: &dyn Fn(usize) -> f32| (0..t.gaze.len()).map(f).sum::<f32>() / n;
        (
            mean(&|j| t.gaze[j].0),
            mean(&|j| t.gaze[j].1),
            mean(&|j| t.weights[j][Shape::BlinkL]),
            mean(&|j| t.weights[j][Shape::UpperLidRaiserL]),
        )
    };
    let camera = look(LookAt::Camera);
    let left_up = look(LookAt::Point([0.5, 0.5, 1.0]));
    let right_down = look(LookAt::Point([-0.5, -0.5, 1.0]));
    println!("eyes (yaw, pitch, blink, AU5): camera {camera:?}, point (0.5, 0.5, 1) {left_up:?}, point (−0.5, −0.5, 1) {right_down:?}");
    assert!(camera.0.abs() < 1e-4 && camera.1.abs() < 1e-4);
    // +X (the subject's left) is +yaw, +Y is +pitch: atan(0.5) = 26.6°,
    // atan(0.5 / 1.118) = 24.1°.
    assert!((left_up.0 - 26.57).abs() < 0.1 && (left_up.1 - 24.09).abs() < 0.1);
    assert!((right_down.0 + 26.57).abs() < 0.1 && (right_down.1 + 24.09).abs() < 0.1);
    // The lids: raised looking up, lowered looking down.
    assert!(left_up.3 > camera.3 + 0.2, "{left_up:?} {camera:?}");
    assert!(right_down.2 > camera.2 + 0.2, "{right_down:?} {camera:?}");
}
