//! Malformed and hostile inputs: every one gets exit code 2, a single error
//! line naming the file (or argument) and the problem, no panic, and leaves
//! an existing output exactly as it was, with no `.partial` file behind.
//! Odd but valid audio (silence, noise, clipping, DC offset, one sample, an
//! odd channel mask) is accepted, with a warning where there is no speech.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::run;

const SENTINEL: &[u8] = b"an earlier output that must survive\n";

/// Runs `args` (which write `output`, pre-filled with a sentinel) and checks
/// the failure. Returns the error line.
fn rejects(label: &str, args: &[&str], output: &Path, needles: &[&str]) -> String {
    std::fs::write(output, SENTINEL).unwrap();
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{label}: {args:?}\n{err}");
    assert!(!err.contains("panicked"), "{label}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(lines.len(), 1, "{label}: expected one error line:\n{err}");
    for n in needles {
        assert!(
            lines[0].contains(n),
            "{label}: `{n}` missing from: {}",
            lines[0]
        );
    }
    assert_eq!(
        std::fs::read(output).unwrap(),
        SENTINEL,
        "{label}: output overwritten"
    );
    let dir = output.parent().unwrap();
    let partial = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .any(|e| e.file_name().to_string_lossy().ends_with(".partial"));
    assert!(
        !partial,
        "{label}: a .partial file was left in {}",
        dir.display()
    );
    lines[0].to_string()
}

// ---------------------------------------------------------------------------
// WAV bytes.

fn riff(fmt: &[u8], data: &[u8], data_len: Option<u32>, riff_len: Option<u32>) -> Vec<u8> {
    let mut body = b"WAVEfmt ".to_vec();
    body.extend((fmt.len() as u32).to_le_bytes());
    body.extend(fmt);
    body.extend(b"data");
    body.extend(data_len.unwrap_or(data.len() as u32).to_le_bytes());
    body.extend(data);
    let mut out = b"RIFF".to_vec();
    out.extend(riff_len.unwrap_or(body.len() as u32).to_le_bytes());
    out.extend(body);
    out
}

fn fmt(tag: u16, channels: u16, rate: u32, bits: u16, extra: &[u8]) -> Vec<u8> {
    let block = channels as u32 * bits as u32 / 8;
    let mut v = Vec::new();
    v.extend(tag.to_le_bytes());
    v.extend(channels.to_le_bytes());
    v.extend(rate.to_le_bytes());
    v.extend(rate.wrapping_mul(block).to_le_bytes());
    v.extend((block as u16).to_le_bytes());
    v.extend(bits.to_le_bytes());
    v.extend(extra);
    v
}

fn pcm16(samples: impl Iterator<Item = f64>) -> Vec<u8> {
    samples
        .flat_map(|s| ((s.clamp(-1.0, 1.0) * 32767.0) as i16).to_le_bytes())
        .collect()
}

fn tone(n: usize) -> Vec<u8> {
    pcm16((0..n).map(|i| 0.3 * (i as f64 * 0.1).sin()))
}

/// A speech-like voice (harmonics with syllables), 16 kHz.
fn voice(seconds: f64) -> Vec<u8> {
    let mut phase = 0.0f64;
    pcm16((0..(seconds * 16_000.0) as usize).map(|i| {
        let t = i as f64 / 16_000.0;
        phase += std::f64::consts::TAU * (130.0 + 30.0 * t.sin()) / 16_000.0;
        let syl = ((t * 4.0).fract() * std::f64::consts::PI).sin();
        0.3 * syl
            * (1..6)
                .map(|h| (h as f64 * phase).sin() / h as f64)
                .sum::<f64>()
    }))
}

fn bad_wavs() -> Vec<(&'static str, Vec<u8>, &'static str)> {
    let f16 = fmt(1, 1, 16_000, 16, &[]);
    let floats = |bad: f32| -> Vec<u8> {
        (0..16_000)
            .flat_map(|i| (if i == 500 { bad } else { 0.1f32 }).to_le_bytes())
            .collect()
    };
    let f64_samples: Vec<u8> = (0..16_000)
        .flat_map(|i| (0.1 * (i as f64 * 0.1).sin()).to_le_bytes())
        .collect();
    vec![
        ("empty.wav", Vec::new(), "not a readable WAV"),
        ("header-only.wav", riff(&f16, &[], None, None), "no samples"),
        (
            "truncated-data.wav",
            riff(&f16, &tone(16_000), None, None)[..1000].to_vec(),
            "ends early",
        ),
        (
            "wrong-chunk-size.wav",
            riff(&f16, &tone(16_000), Some(999_999), None),
            "WAV",
        ),
        (
            "zero-channels.wav",
            riff(&fmt(1, 0, 16_000, 16, &[]), &tone(100), None, None),
            "channels",
        ),
        (
            "zero-rate.wav",
            riff(&fmt(1, 1, 0, 16, &[]), &tone(100), None, None),
            "0 Hz",
        ),
        (
            "absurd-rate.wav",
            riff(&fmt(1, 1, 4_000_000_000, 16, &[]), &tone(100), None, None),
            "WAV",
        ),
        (
            "float64.wav",
            riff(&fmt(3, 1, 16_000, 64, &[]), &f64_samples, None, None),
            "WAV",
        ),
        (
            "alaw.wav",
            riff(&fmt(6, 1, 8_000, 8, &[]), &[0u8; 8000], None, None),
            "not supported",
        ),
        (
            "mulaw.wav",
            riff(&fmt(7, 1, 8_000, 8, &[]), &[0u8; 8000], None, None),
            "not supported",
        ),
        (
            "adpcm.wav",
            riff(&fmt(2, 1, 16_000, 4, &[0, 0]), &[0u8; 8000], None, None),
            "WAV",
        ),
        (
            "nan-samples.wav",
            riff(&fmt(3, 1, 16_000, 32, &[]), &floats(f32::NAN), None, None),
            "NaN",
        ),
        (
            "inf-samples.wav",
            riff(
                &fmt(3, 1, 16_000, 32, &[]),
                &floats(f32::INFINITY),
                None,
                None,
            ),
            "infinity",
        ),
        (
            "ten-hour-header.wav",
            riff(
                &fmt(1, 1, 48_000, 16, &[]),
                &tone(48_000),
                Some(48_000 * 2 * 36_000),
                Some(48_000 * 2 * 36_000 + 36),
            ),
            "ends early",
        ),
        (
            "not-a-wav.wav",
            b"hello, I am a text file\n".repeat(10),
            "not a readable WAV",
        ),
    ]
}

#[test]
fn bad_wavs_are_refused() {
    let dir = common::scratch("hostile-wav");
    let out = dir.join("track.csv");
    for (name, bytes, needle) in bad_wavs() {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        rejects(
            name,
            &["synth", path.to_str().unwrap(), "-o", out.to_str().unwrap()],
            &out,
            &[name, needle],
        );
    }
}

#[test]
fn odd_but_valid_audio_is_accepted() {
    let dir = common::scratch("hostile-valid-wav");
    let f16 = fmt(1, 1, 16_000, 16, &[]);
    let mut mask = vec![22, 0, 16, 0, 0x45, 0x23, 0x01, 0];
    mask.extend([
        1, 0, 0, 0, 0, 0, 0x10, 0, 0x80, 0, 0, 0xaa, 0, 0x38, 0x9b, 0x71,
    ]);
    let stereo: Vec<u8> = voice(2.0)
        .chunks(2)
        .flat_map(|s| [s[0], s[1], s[0], s[1]])
        .collect();
    let mut noise_state = 1u32;
    let noise = pcm16((0..48_000).map(|_| {
        noise_state = noise_state
            .wrapping_mul(1_664_525)
            .wrapping_add(1_013_904_223);
        (noise_state >> 8) as f64 / (1u32 << 24) as f64 - 0.5
    }));
    let cases: Vec<(&str, Vec<u8>, bool)> = vec![
        (
            "silence.wav",
            riff(&f16, &vec![0u8; 96_000], None, None),
            true,
        ),
        ("noise.wav", riff(&f16, &noise, None, None), true),
        (
            "clipped.wav",
            riff(&f16, &pcm16(voice_f64(3.0).map(|v| v * 8.0)), None, None),
            false,
        ),
        (
            "dc-offset.wav",
            riff(&f16, &pcm16(voice_f64(3.0).map(|v| v + 0.4)), None, None),
            false,
        ),
        (
            "one-sample.wav",
            riff(&f16, &100i16.to_le_bytes(), None, None),
            true,
        ),
        (
            "odd-channel-mask.wav",
            riff(&fmt(0xFFFE, 2, 16_000, 16, &mask), &stereo, None, None),
            false,
        ),
    ];
    for (name, bytes, no_speech) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let o = run(&["synth", path.to_str().unwrap(), "-o", "-", "--head-only"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{name}: {err}");
        let rows: Vec<Vec<f64>> = String::from_utf8_lossy(&o.stdout)
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert!(!rows.is_empty(), "{name}");
        if no_speech {
            assert!(
                err.contains("warning") && err.contains("no voiced speech"),
                "{name}: {err}"
            );
            assert!(
                rows.iter().all(|r| r[1..].iter().all(|v| *v == 0.0)),
                "{name}: the head moved"
            );
        } else {
            assert!(!err.contains("error"), "{name}: {err}");
        }
    }
}

fn voice_f64(seconds: f64) -> impl Iterator<Item = f64> {
    let bytes = voice(seconds);
    let v: Vec<f64> = bytes
        .chunks(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]) as f64 / 32767.0)
        .collect();
    v.into_iter()
}

// ---------------------------------------------------------------------------
// Rigs.

/// A one-triangle glTF with its buffer in `name`.bin, `bytes` long.
fn gltf(dir: &Path, name: &str, bin: &[u8], claimed: u64, accessors: &str, mesh: &str) -> PathBuf {
    std::fs::write(dir.join(format!("{name}.bin")), bin).unwrap();
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(
        &path,
        format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{name}.bin","byteLength":{claimed}}}],
            "bufferViews":[{{"buffer":0,"byteLength":{claimed}}}],
            "accessors":[{accessors}],
            "meshes":[{mesh}],"nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#
        ),
    )
    .unwrap();
    path
}

fn floats(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

#[test]
fn bad_rigs_are_refused() {
    let dir = common::scratch("hostile-rig");
    let out = dir.join("still.png");
    let tri = floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let pos = r#"{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}"#;
    let plain = r#"{"primitives":[{"attributes":{"POSITION":0}}]}"#;
    let mut cases: Vec<(String, PathBuf, &str)> = Vec::new();
    // The .bin is missing.
    let missing = gltf(&dir, "missing-buffer", &tri, 36, pos, plain);
    std::fs::remove_file(dir.join("missing-buffer.bin")).unwrap();
    cases.push(("missing buffer".into(), missing, "buffer"));
    // An accessor past the end of its buffer.
    cases.push((
        "out-of-range accessor".into(),
        gltf(&dir, "short", &tri[..24], 24, pos, plain),
        "bytes",
    ));
    // A morph target of 2 vertices on a 3-vertex mesh.
    let mut two = tri.clone();
    two.extend(floats(&[0.0; 6]));
    let target = r#"{"bufferView":0,"byteOffset":36,"componentType":5126,"count":2,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}"#;
    let morph = r#"{"primitives":[{"attributes":{"POSITION":0},"targets":[{"POSITION":1}]}],"extras":{"targetNames":["AU26_JawDrop"]}}"#;
    cases.push((
        "morph target of the wrong length".into(),
        gltf(
            &dir,
            "wrong-target",
            &two,
            60,
            &format!("{pos},{target}"),
            morph,
        ),
        "target",
    ));
    // Zero triangles.
    let two_points = r#"{"bufferView":0,"componentType":5126,"count":2,"type":"VEC3","min":[0,0,0],"max":[1,0,0]}"#;
    cases.push((
        "zero triangles".into(),
        gltf(&dir, "no-triangles", &tri[..24], 24, two_points, plain),
        "triangle",
    ));
    // NaN vertices.
    let nan = floats(&[0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0, 1.0, 0.0]);
    cases.push((
        "NaN vertices".into(),
        gltf(&dir, "nan-vertex", &nan, 36, pos, plain),
        "NaN",
    ));
    // Indices far past the vertex count.
    let mut huge = tri.clone();
    huge.extend(
        [0u32, 1, 4_000_000_000]
            .iter()
            .flat_map(|i| i.to_le_bytes()),
    );
    let idx = r#"{"bufferView":0,"byteOffset":36,"componentType":5125,"count":3,"type":"SCALAR"}"#;
    let indexed = r#"{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}"#;
    cases.push((
        "huge index values".into(),
        gltf(
            &dir,
            "huge-index",
            &huge,
            48,
            &format!("{pos},{idx}"),
            indexed,
        ),
        "index",
    ));
    // A buffer claiming 2 GB over a 36-byte file.
    cases.push((
        "2 GB claimed buffer".into(),
        gltf(&dir, "claims-2gb", &tri, 2_147_483_648, pos, plain),
        "buffer",
    ));
    for (label, path, needle) in &cases {
        let name = path.file_name().unwrap().to_str().unwrap();
        rejects(
            label,
            &[
                "still",
                "-o",
                out.to_str().unwrap(),
                "--head",
                path.to_str().unwrap(),
            ],
            &out,
            &[name, needle],
        );
    }
}

// ---------------------------------------------------------------------------
// Tracks, BVH, Live Link Face, models.

#[test]
fn bad_tracks_bvh_livelink_and_models_are_refused() {
    let dir = common::scratch("hostile-files");
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let out_frame = frames.join("frame_000000.png");
    let head = "time_s,pitch_deg,yaw_deg,roll_deg";
    let bvh_head = "HIERARCHY\nROOT head\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\n";
    let llf_head = "Timecode,BlendshapeCount,JawOpen,HeadYaw,HeadPitch,HeadRoll\n";
    let files: Vec<(&str, String, &str)> = vec![
        (
            "wrong-columns.csv",
            "time_s,pitch_deg,roll_deg\n0,0,0\n".into(),
            "yaw_deg",
        ),
        (
            "non-monotonic.csv",
            format!("{head}\n0,0,0,0\n1,0,0,0\n0.5,0,0,0\n"),
            "line 4",
        ),
        (
            "duplicated-time.csv",
            format!("{head}\n0,0,0,0\n1,0,0,0\n1,0,0,0\n"),
            "line 4",
        ),
        (
            "nan-angle.csv",
            format!("{head}\n0,0,0,0\n1,NaN,0,0\n"),
            "line 3",
        ),
        (
            "short-row.csv",
            format!("{head}\n0,0,0,0\n1,0,0\n"),
            "line 3",
        ),
        ("empty.csv", String::new(), "empty"),
        (
            "unterminated-quote.csv",
            format!("{head}\n0,0,0,0\n1,\"0,0,0\n"),
            "unterminated-quote.csv",
        ),
        (
            "crlf-short-row.csv",
            format!("{head}\r\n0,0,0,0\r\n1,0,0\r\n"),
            "line 3",
        ),
        (
            "lying-frame-count.bvh",
            bvh_head.to_string() + "Frames: 4000000000\nFrame Time: 0.1\n0 0 0\n0 0 0\n",
            "ends early",
        ),
        (
            "huge-time.csv",
            format!("{head}\n0,0,0,0\n1e308,0,0,0\n"),
            "24 hours",
        ),
        (
            "unknown-channel.bvh",
            bvh_head.replace("Xrotation", "Wrotation") + "Frames: 1\nFrame Time: 0.1\n0 0 0\n",
            "Wrotation",
        ),
        (
            "nan-motion.bvh",
            bvh_head.to_string() + "Frames: 2\nFrame Time: 0.1\n0 0 0\n0 nan 0\n",
            "finite",
        ),
        (
            "truncated-motion.bvh",
            bvh_head.to_string() + "Frames: 3\nFrame Time: 0.1\n0 0 0\n0 0\n",
            "ends early",
        ),
        (
            "zero-frame-time.bvh",
            bvh_head.to_string() + "Frames: 1\nFrame Time: 0\n0 0 0\n",
            "Frame Time",
        ),
        (
            "no-hierarchy.bvh",
            "MOTION\nFrames: 1\n".into(),
            "not a BVH",
        ),
        (
            "no-head-angles.csv",
            "Timecode,BlendshapeCount,HeadYaw\n10:00:00:01.0,61,0\n".into(),
            "HeadPitch",
        ),
        (
            "nan-livelink.csv",
            format!("{llf_head}10:00:00:01.0,61,0,NaN,0,0\n"),
            "HeadYaw",
        ),
        (
            "backwards-livelink.csv",
            format!("{llf_head}10:00:00:05.0,61,0,0,0,0\n10:00:00:02.0,61,0,0,0,0\n"),
            "does not increase",
        ),
    ];
    for (name, text, needle) in &files {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        rejects(
            name,
            &[
                "render",
                "--track",
                path.to_str().unwrap(),
                "-o",
                frames.to_str().unwrap(),
                "-q",
            ],
            &out_frame,
            &[name, needle],
        );
    }
    // Models: the bundled one, damaged.
    let bundled =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/model.json"))
            .unwrap();
    let mut model: serde_json::Value = serde_json::from_str(&bundled).unwrap();
    let wav = dir.join("voice.wav");
    std::fs::write(
        &wav,
        riff(&fmt(1, 1, 16_000, 16, &[]), &voice(1.0), None, None),
    )
    .unwrap();
    let out = dir.join("track.csv");
    let mut models: Vec<(&str, String, &str)> = vec![
        (
            "version-7.json",
            bundled.replacen("\"version\": 1", "\"version\": 7", 1),
            "version 7",
        ),
        ("not-json.json", "{ \"format\": ".into(), "not a JSON model"),
        (
            "not-a-model.json",
            "{\"hello\": 1}".into(),
            "not a headmotion model",
        ),
    ];
    model["codebook"][2]["covariance"] =
        serde_json::json!([[1.0, 3.0, 0.0], [3.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    models.push((
        "not-positive-definite.json",
        model.to_string(),
        "positive definite",
    ));
    let mut model: serde_json::Value = serde_json::from_str(&bundled).unwrap();
    model["hmms"][0]["states"][1]["variances"][0][3] = serde_json::json!(-0.5);
    models.push(("negative-variance.json", model.to_string(), "variances"));
    let mut model: serde_json::Value = serde_json::from_str(&bundled).unwrap();
    model["hmms"].as_array_mut().unwrap().pop();
    models.push(("missing-hmm.json", model.to_string(), "HMMs"));
    for (name, text, needle) in &models {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        rejects(
            name,
            &[
                "synth",
                wav.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--model",
                path.to_str().unwrap(),
            ],
            &out,
            &[name, needle],
        );
    }
}

// ---------------------------------------------------------------------------
// Arguments.

#[test]
fn bad_arguments_are_refused() {
    let dir = common::scratch("hostile-args");
    let wav = dir.join("voice.wav");
    std::fs::write(
        &wav,
        riff(&fmt(1, 1, 16_000, 16, &[]), &voice(1.0), None, None),
    )
    .unwrap();
    let w = wav.to_str().unwrap();
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let f = frames.to_str().unwrap();
    let frame = frames.join("frame_000000.png");
    let out = dir.join("out.csv");
    let o = out.to_str().unwrap();
    let cases: Vec<(&str, Vec<&str>, &Path, Vec<&str>)> = vec![
        (
            "size 0x0",
            vec!["render", w, "-o", f, "--size", "0x0"],
            &frame,
            vec!["--size"],
        ),
        (
            "size past the device",
            vec!["render", w, "-o", f, "--size", "100000x100000"],
            &frame,
            vec!["100000x100000"],
        ),
        (
            "fps 0",
            vec!["render", w, "-o", f, "--fps", "0"],
            &frame,
            vec!["--fps 0"],
        ),
        (
            "frames past the clip",
            vec!["render", w, "-o", f, "--frames", "500..600"],
            &frame,
            vec!["--frames", "0..120"],
        ),
        (
            "frames backwards",
            vec!["render", w, "-o", f, "--frames", "9..3"],
            &frame,
            vec!["--frames"],
        ),
        (
            "unwritable folder",
            vec!["render", w, "-o", "/proc/headmotion-frames", "-q"],
            &frame,
            vec!["/proc/headmotion-frames"],
        ),
        (
            "unwritable file",
            vec!["synth", w, "-o", "/proc/headmotion.csv"],
            &out,
            vec!["/proc/headmotion.csv"],
        ),
        (
            "key after the end",
            vec!["synth", w, "-o", o, "--key", "5:0,0,0"],
            &out,
            vec!["--key", "after the end"],
        ),
        (
            "motion scale",
            vec!["synth", w, "-o", o, "--motion-scale", "-2"],
            &out,
            vec!["--motion-scale"],
        ),
        (
            "msaa 3",
            vec!["render", w, "-o", f, "--msaa", "3"],
            &frame,
            vec!["--msaa"],
        ),
        (
            "topology",
            vec!["train", f, "-o", o, "--topology", "circle"],
            &out,
            vec!["--topology circle"],
        ),
        (
            "missing audio",
            vec!["synth", "/nonexistent/voice.wav", "-o", o],
            &out,
            vec!["/nonexistent/voice.wav"],
        ),
        (
            "progress",
            vec!["render", w, "-o", f, "--progress", "loud"],
            &frame,
            vec!["--progress"],
        ),
    ];
    for (label, args, output, needles) in &cases {
        rejects(label, args, output, needles);
    }
}

/// A full disk, on a 256 KiB tmpfs when this machine allows mounting one
/// (root in a privileged environment); otherwise skipped with a message.
#[test]
fn a_full_disk_is_a_clear_error_and_leaves_no_partial_file() {
    let dir = common::scratch("hostile-disk");
    let mnt = dir.join("small");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=256k", "tmpfs"])
        .arg(&mnt)
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        eprintln!(
            "skipped: cannot mount a small tmpfs here (needs root and a privileged environment)"
        );
        return;
    }
    let wav = dir.join("voice.wav");
    std::fs::write(
        &wav,
        riff(&fmt(1, 1, 16_000, 16, &[]), &voice(3.0), None, None),
    )
    .unwrap();
    // A track of about 130 KB fits; fill the disk first so it does not.
    std::fs::write(mnt.join("filler"), vec![0u8; 200 * 1024]).unwrap();
    let out = mnt.join("track.csv");
    let o = run(&["synth", wav.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let leftovers: Vec<String> = std::fs::read_dir(&mnt)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let _ = Command::new("umount").arg(&mnt).status();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("track.csv") && err.contains("No space left"),
        "{err}"
    );
    assert_eq!(
        leftovers,
        vec!["filler".to_string()],
        "left behind: {leftovers:?}"
    );
}
