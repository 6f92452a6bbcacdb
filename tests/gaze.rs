//! Gaze that addresses the camera, measured on whole performances: the
//! correlation of head-yaw velocity with eye-yaw velocity while the eyes
//! are on the camera (the vestibulo-ocular reflex makes it strongly
//! negative), and how much the eyes' world direction varies beside the
//! head's yaw. Prints the figures (`cargo test --test gaze -- --nocapture`)
//! for the bundled sample and, when present, `../shared/data` speech.

mod common;

use headmotion::face::animate::{gaze, FaceParams};
use headmotion::face::gaze::velocity_correlation;
use headmotion::model::{Model, SynthParams};
use headmotion::perform::{perform, PerformanceParams};
use std::path::Path;

/// (correlation outside aversions, world-gaze yaw sd / head-yaw sd).
fn figures(path: &Path) -> (f64, f64) {
    let model = Model::bundled().unwrap();
    let prosody = headmotion::prosody::analyse_wav_file(path, &Default::default()).unwrap();
    let params = PerformanceParams {
        synth: SynthParams::from_model(&model, 1),
        face: FaceParams::default(),
        motion_scale: 1.0,
        keys: Vec::new(),
        segment: Default::default(),
        layers: Default::default(),
    };
    let world = gaze(prosody.len(), prosody.frame_rate, &params.face);
    let track = perform(&model, prosody, &params).unwrap().track;
    let head: Vec<f32> = track.poses.iter().map(|p| p.yaw).collect();
    let eyes: Vec<f32> = track.gaze.iter().map(|g| g.0).collect();
    // Runs of frames on the camera (both neighbours too: no saccade).
    let on: Vec<bool> = world.iter().map(|w| *w == (0.0, 0.0)).collect();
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
    for sub in ["keele/f1nw0000.wav", "headmotion/livelinkface/take1.wav"] {
        let p = data.join(sub);
        if p.exists() {
            let (r, ratio) = figures(&p);
            assert!(r <= -0.6 && ratio <= 0.5, "{sub}: {r} {ratio}");
        }
    }
}
