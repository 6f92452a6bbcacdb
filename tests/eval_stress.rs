//! `eval`'s nods-on-stress score end to end, without speech recognition:
//! three Keele speakers reading the North Wind passage
//! (`tests/data/northwind.txt`), each given a made-up head motion whose nods
//! sit on the primary-stressed vowels of the aligned transcript (two takes)
//! or between them (one take). Leave one take out with the transcripts'
//! vowels should find the first two takes' real nods on stress and the
//! third's off it, against a chance level in between.

mod common;

use headmotion::corpus::Take;
use headmotion::eval::gestures::{nods_near, speech_near, summarise};
use headmotion::eval::protocol::leave_one_take_out;
use headmotion::eval::stress::align_take;
use headmotion::model::capture::Capture;
use headmotion::model::hmm::Topology;
use headmotion::model::{ModelConfig, SynthDefaults, SynthParams, TrainParams};
use headmotion::motion::Pose;
use headmotion::phones::Transcript;
use std::path::Path;

/// 3°, 0.3 s nods peaking at `peaks` seconds, and slow turns and tilts
/// (below 0.3 Hz, for the model's clusters to have something to hold; the
/// nods are found in the pitch alone).
fn nodding(frames: usize, rate: f64, peaks: &[f64]) -> Vec<Pose> {
    (0..frames)
        .map(|j| {
            let t = j as f64 / rate;
            let mut pitch = 0.0;
            for c in peaks {
                let x = (t - c) / 0.3 + 0.5;
                if (0.0..=1.0).contains(&x) {
                    pitch += 1.5 * (1.0 - (2.0 * std::f64::consts::PI * x).cos());
                }
            }
            let yaw = 4.0 * (std::f64::consts::TAU * 0.23 * t).sin();
            let roll = 2.0 * (std::f64::consts::TAU * 0.11 * t + 1.0).sin();
            Pose::new(pitch as f32, yaw as f32, roll as f32)
        })
        .collect()
}

#[test]
fn real_nods_placed_on_stressed_vowels_score_on_stress_and_those_between_do_not() {
    let Some(dir) = common::shared_data("keele") else {
        return;
    };
    let text =
        Transcript::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/northwind.txt"))
            .unwrap();
    let options = headmotion::corpus::CorpusOptions::default();
    let mut takes = Vec::new();
    let mut vowels = Vec::new();
    for (speaker, on_stress) in [("f1", true), ("m1", false), ("f2", true)] {
        let wav = dir.join(format!("{speaker}nw0000.wav"));
        let audio = headmotion::audio::read_audio_file(&wav).unwrap();
        let prosody = headmotion::prosody::analyse(&audio, &options.pitch);
        let rate = prosody.frame_rate;
        let utterances = headmotion::prosody::split_utterances(&prosody, &options.segment);
        let frames = prosody.len();
        let mut take = Take {
            name: format!("{speaker}nw0000"),
            source: "keele".into(),
            audio_path: wav.clone(),
            prosody,
            poses: Vec::new(),
            jaw: None,
            utterances,
            capture: Capture::Video,
        };
        let stress = align_take(&take, &text).unwrap();
        assert!(stress.aligned, "{speaker}: the transcript should fit");
        assert_eq!(stress.words, text.words.len());
        let centres: Vec<f64> = stress
            .vowels
            .iter()
            .filter(|v| v.stress == Some(1))
            .map(|v| v.centre())
            .collect();
        assert!(centres.len() >= 40, "{speaker}: {} stressed", centres.len());
        // Nods at least 0.6 s apart (so that each stands alone): on a
        // stressed vowel, or in the middle of a gap of at least 0.5 s
        // between two (at least 0.25 s from either).
        let mut peaks: Vec<f64> = Vec::new();
        let candidates: Vec<f64> = if on_stress {
            centres.clone()
        } else {
            centres
                .windows(2)
                .filter(|w| w[1] - w[0] >= 0.5)
                .map(|w| 0.5 * (w[0] + w[1]))
                .collect()
        };
        for c in candidates {
            if peaks.last().is_none_or(|p| c - p >= 0.6)
                && c > 0.3
                && c < frames as f64 / rate - 0.3
            {
                peaks.push(c);
            }
        }
        assert!(peaks.len() >= 8, "{speaker}: {} nods placed", peaks.len());
        take.poses = nodding(frames, rate, &peaks);
        takes.push(take);
        vowels.push(stress.vowels);
    }
    let params = SynthParams::new(&SynthDefaults::default(), 1);
    let train = TrainParams {
        config: ModelConfig {
            clusters: 8,
            states: 3,
            mixtures: 1,
            topology: Topology::Lr,
        },
        ..Default::default()
    };
    let scores = leave_one_take_out(&takes, &vowels, &train, &[params])
        .unwrap()
        .remove(0);
    let rate = headmotion::prosody::FRAME_RATE;
    for (t, on_stress) in scores.iter().zip([true, false, true]) {
        assert!(t.with_transcript.is_some(), "{}", t.name);
        let (on, nods) = nods_near(&t.real, &t.stressed, rate);
        let (near, speech) = speech_near(&t.f0_hz, &t.stressed, rate);
        let chance = near as f64 / speech as f64;
        eprintln!(
            "{}: {on}/{nods} real nods on stress, chance {chance:.2}",
            t.name
        );
        assert!(nods >= 8, "{}: {nods} nods found", t.name);
        assert!(chance > 0.3 && chance < 0.95, "{}: chance {chance}", t.name);
        if on_stress {
            assert_eq!(on, nods, "{}", t.name);
        } else {
            assert_eq!(on, 0, "{}", t.name);
        }
    }
    let all = summarise(&scores, rate)[0]
        .stress
        .expect("stress over all takes");
    assert_eq!(all.takes, 3);
    let on_takes: usize = scores
        .iter()
        .step_by(2)
        .map(|t| nods_near(&t.real, &t.stressed, rate).1)
        .sum();
    assert_eq!(all.real.on, on_takes);
    // The synthesized motion has nods of its own, scored against the same
    // vowels.
    assert!(
        all.with_transcript.nods > 0 && all.synthesized.nods > 0,
        "{all:?}"
    );
}
