//! Entry points of the fuzz targets (`fuzz/`, run by `scripts/fuzz.sh` with
//! cargo-fuzz) and of the regression tests that replay what they found
//! (`tests/fuzz_regressions.rs`): each takes arbitrary bytes and must return
//! without panicking, whatever the bytes.

use std::io::Cursor;
use std::path::Path;

/// WAV decoding, and for short inputs the whole analysis and face animation.
pub fn wav(data: &[u8]) {
    if let Ok(audio) = crate::audio::read_wav(Cursor::new(data), "fuzz.wav") {
        if audio.samples.len() <= 48_000 {
            let prosody = crate::prosody::analyse(&audio, &crate::pitch::PitchParams::default());
            let _ = crate::face::animate::animate(
                &prosody,
                &crate::face::animate::FaceParams::default(),
            );
        }
    }
}

/// The BVH reader.
pub fn bvh(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let _ = crate::formats::bvh::read_bvh(
        text.as_bytes(),
        "fuzz.bvh",
        "head",
        &crate::formats::Torso::Global,
    );
}

/// The text readers: track CSV, Live Link Face CSV (angles and curves), TRC.
pub fn csv(data: &[u8]) {
    if let Ok(track) = crate::formats::track_csv::read_track_csv(data, "fuzz.csv") {
        let _ = track.sample(0.5);
        if let Ok(rate) = crate::track::FrameRate::whole(120) {
            let _ = track.frame_count(rate);
        }
    }
    let text = String::from_utf8_lossy(data);
    let _ = crate::formats::livelink::read_livelink(text.as_bytes(), "fuzz.csv");
    let _ = crate::formats::trc::read_trc(text.as_bytes(), "fuzz.trc", "nose");
}

/// The model reader, and a short synthesis with any model it accepts.
pub fn model(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(model) = crate::model::Model::from_json(&text) {
        let obs: Vec<crate::model::hmm::Obs> =
            (0..60).map(|t| [(t as f32 * 0.1).sin(); 6]).collect();
        let params = crate::model::SynthParams::from_model(&model, 1);
        let _ = model.synthesize(&[&obs], &params);
    }
}

/// The glTF/GLB rig loader.
pub fn rig(data: &[u8]) {
    let _ = crate::face::load::load_gltf_bytes(data, Path::new("fuzz.glb"));
}
