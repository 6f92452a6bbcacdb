//! Audio files of every supported format, made from the bundled sample by
//! ffmpeg (skipped with a message without it; WAV encodings `hound` does not
//! decode, A-law, µ-law, ADPCM and 64-bit float, go to `symphonia`): lossless ones give exactly
//! the WAV's performance, lossy ones nearly the same (the loudness-driven
//! mouth curve r >= 0.9 at lag 0, so encoder delays are trimmed; the lip
//! sync's curve also depends on which phones the recogniser hears in the
//! coded sound, so it is not the measure of decoding here), and formats
//! that cannot be read are one clear error line with exit 2.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::run;

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav")
}

fn ffmpeg(args: &[&str], out: &Path) -> bool {
    Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-i"])
        .arg(sample())
        .args(args)
        .arg(out)
        .status()
        .is_ok_and(|s| s.success())
}

/// The jaw-drop column of `synth`'s CSV for `audio` (`--lip-sync MODE`).
fn jaw_with(audio: &Path, dir: &Path, mode: &str) -> Vec<f64> {
    let out = dir.join(format!(
        "{}-{mode}.csv",
        audio.file_name().unwrap().to_string_lossy()
    ));
    let o = run(&[
        "synth",
        audio.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--lip-sync",
        mode,
    ]);
    assert!(
        o.status.success(),
        "{}: {}",
        audio.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let mut csv = csv::Reader::from_path(&out).unwrap();
    let column = csv
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "AU26_JawDrop")
        .unwrap();
    csv.records()
        .map(|r| r.unwrap()[column].parse().unwrap())
        .collect()
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let ma = a.iter().sum::<f64>() / n as f64;
    let mb = b.iter().sum::<f64>() / n as f64;
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += (x - ma) * (y - mb);
        aa += (x - ma) * (x - ma);
        bb += (y - mb) * (y - mb);
    }
    ab / (aa * bb).sqrt()
}

#[test]
fn every_format_gives_the_wav_performance() {
    if !common::ffmpeg() {
        return;
    }
    let dir = common::scratch("audio-formats");
    let jaw = |f: &Path, d: &Path| jaw_with(f, d, "phones");
    let wav = jaw(&sample(), &dir);
    let lossless: [(&str, &[&str]); 5] = [
        ("flac", &[]),
        ("aiff", &[]),
        ("caf", &[]),
        ("wav-float.wav", &["-c:a", "pcm_f32le"]),
        ("alac.m4a", &["-c:a", "alac"]),
    ];
    for (name, args) in lossless {
        let file = dir.join(if name.contains('.') {
            name.to_string()
        } else {
            format!("speech.{name}")
        });
        assert!(ffmpeg(args, &file), "ffmpeg could not make {name}");
        let got = jaw(&file, &dir);
        assert_eq!(got.len(), wav.len(), "{name}");
        let worst = got
            .iter()
            .zip(&wav)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "{name}: differs from the WAV by {worst}");
    }
    let lossy: [(&str, &[&str]); 9] = [
        ("alaw.wav", &["-c:a", "pcm_alaw"]),
        ("mulaw.wav", &["-c:a", "pcm_mulaw"]),
        ("adpcm.wav", &["-c:a", "adpcm_ms"]),
        ("float64.wav", &["-c:a", "pcm_f64le"]),
        ("speech.mp3", &["-b:a", "128k"]),
        (
            "stereo-44k.mp3",
            &["-ac", "2", "-ar", "44100", "-b:a", "192k"],
        ),
        ("speech.ogg", &["-c:a", "libvorbis", "-q:a", "5"]),
        ("speech.m4a", &["-c:a", "aac", "-b:a", "128k"]),
        ("speech.mka", &["-c:a", "flac"]),
    ];
    let wav = jaw_with(&sample(), &dir, "loudness");
    for (name, args) in lossy {
        let file = dir.join(name);
        assert!(ffmpeg(args, &file), "ffmpeg could not make {name}");
        let got = jaw_with(&file, &dir, "loudness");
        // The start is aligned (r at lag 0 below); the end may carry up to
        // one codec frame of padding (AAC: 1024 samples, 46 ms here).
        assert!(
            got.len().abs_diff(wav.len()) <= 6,
            "{name}: {} frames, the WAV {}",
            got.len(),
            wav.len()
        );
        let r = pearson(&got, &wav);
        assert!(r >= 0.9, "{name}: mouth curve r = {r:.3} against the WAV");
    }
}

#[test]
fn formats_that_cannot_be_read_are_one_clear_line() {
    if !common::ffmpeg() {
        return;
    }
    let dir = common::scratch("audio-unreadable");
    let opus = dir.join("speech.opus");
    assert!(ffmpeg(&["-c:a", "libopus"], &opus));
    let silent_video = dir.join("no-audio.mp4");
    let made = Command::new("ffmpeg")
        .args([
            "-v",
            "error",
            "-y",
            "-f",
            "lavfi",
            "-i",
            "testsrc=d=1:s=64x64",
        ])
        .arg(&silent_video)
        .status()
        .is_ok_and(|s| s.success());
    assert!(made);
    let junk = dir.join("junk.mp3");
    std::fs::write(&junk, b"this is not audio at all, just text").unwrap();
    for (file, needle) in [
        (&opus, "Opus"),
        (&silent_video, "no audio track"),
        (&junk, "not a readable audio file"),
    ] {
        let out = dir.join("out.csv");
        let o = run(&["synth", file.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains(file.to_str().unwrap()) && err.contains(needle),
            "{err}"
        );
        assert!(!out.exists());
    }
}

/// `info AUDIO --json`: the duration and the frame count at `fps`.
fn length(audio: &Path, fps: &str) -> (f64, u64) {
    let o = run(&["info", audio.to_str().unwrap(), "--fps", fps, "--json"]);
    assert!(
        o.status.success(),
        "{}: {}",
        audio.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    (
        v["duration"].as_f64().unwrap(),
        v["frames"].as_u64().unwrap(),
    )
}

/// Every decoder gives the WAV's length: the encoders' priming and
/// padding (MP3's LAME header, AAC's edit list) are trimmed, so the last
/// feature frame and the clip's frame count are the WAV's exactly.
#[test]
fn every_decoder_gives_the_wavs_exact_length() {
    if !headmotion::sink::video::ffmpeg_available() {
        eprintln!("skipped: ffmpeg is not installed (it makes the test files)");
        return;
    }
    let dir = common::scratch("audio-lengths");
    let want = length(&sample(), "120");
    let want_24 = length(&sample(), "24");
    let formats: [(&str, &[&str]); 10] = [
        ("speech.flac", &[]),
        ("speech.aiff", &[]),
        ("alac.m4a", &["-c:a", "alac"]),
        ("speech.mp3", &["-b:a", "128k"]),
        (
            "stereo-44k.mp3",
            &["-ac", "2", "-ar", "44100", "-b:a", "192k"],
        ),
        ("cbr-64k.mp3", &["-b:a", "64k"]),
        ("speech.ogg", &["-c:a", "libvorbis", "-q:a", "5"]),
        ("speech.m4a", &["-c:a", "aac", "-b:a", "128k"]),
        (
            "stereo-48k.m4a",
            &["-ac", "2", "-ar", "48000", "-c:a", "aac"],
        ),
        ("mulaw.wav", &["-c:a", "pcm_mulaw"]),
    ];
    let mut wrong = Vec::new();
    for (name, args) in formats {
        let file = dir.join(name);
        assert!(ffmpeg(args, &file), "ffmpeg could not make {name}");
        let got = length(&file, "120");
        let got_24 = length(&file, "24");
        if got != want || got_24 != want_24 {
            wrong.push(format!(
                "{name}: {:.4} s, {} frames at 120 fps, {} at 24 (the WAV: {:.4} s, {}, {})",
                got.0, got.1, got_24.1, want.0, want.1, want_24.1
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// A raw ADTS `.aac` stream records no length: its priming (1024 samples,
/// as ffmpeg's encoder writes) is trimmed, so it starts with the WAV, and
/// its end lies within one AAC frame (1024 samples) past the WAV's; `info`
/// warns so, once, in one line. Prints the error in frames at 24 and 120 fps.
#[test]
fn an_adts_stream_ends_within_one_aac_frame_and_says_so() {
    if !headmotion::sink::video::ffmpeg_available() {
        eprintln!("skipped: ffmpeg is not installed (it makes the test files)");
        return;
    }
    let dir = common::scratch("audio-adts");
    let file = dir.join("speech.aac");
    assert!(ffmpeg(&["-c:a", "aac", "-b:a", "128k"], &file));
    let rate = 22050.0; // assets/sample.wav
    let frame = 1024.0 / rate;
    let step = 1.0 / headmotion::prosody::FRAME_RATE;
    for fps in ["24", "120"] {
        let want = length(&sample(), fps);
        let got = length(&file, fps);
        let late = got.0 - want.0;
        eprintln!(
            "ADTS at {fps} fps: {:.4} s, {} frames (the WAV: {:.4} s, {}): {:+} frames",
            got.0,
            got.1,
            want.0,
            want.1,
            got.1 as i64 - want.1 as i64
        );
        assert!(
            late > -step / 2.0 && late < frame + step / 2.0,
            "ends {late:+.4} s from the WAV's end, not within one AAC frame ({frame:.4} s) after it"
        );
        let fps: f64 = fps.parse().unwrap();
        let most = (frame * fps).ceil() as i64 + 1;
        assert!((got.1 as i64 - want.1 as i64).abs() <= most);
    }
    let o = run(&["info", file.to_str().unwrap(), "--fps", "24"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one warning line: {err}");
    assert!(
        lines[0].contains("warning")
            && lines[0].contains("ADTS")
            && lines[0].contains("1024 samples")
            && lines[0].contains("M4A"),
        "{err}"
    );
}

/// An MS-ADPCM WAV decodes in whole blocks (2036 samples here); its `fact`
/// chunk's count ends it. ffmpeg's encoder pads the last block and counts
/// the padding in `fact`, so its file ends at the block boundary (within
/// one block of the WAV); with the true count in `fact` (as encoders that
/// record it write) the length is the WAV's exactly.
#[test]
fn an_adpcm_wav_ends_at_its_fact_count() {
    if !headmotion::sink::video::ffmpeg_available() {
        eprintln!("skipped: ffmpeg is not installed (it makes the test files)");
        return;
    }
    let dir = common::scratch("audio-adpcm");
    let padded = dir.join("ffmpeg-adpcm.wav");
    assert!(ffmpeg(&["-c:a", "adpcm_ms"], &padded));
    let true_count = {
        let wav = hound::WavReader::open(sample()).unwrap();
        wav.duration()
    };
    let mut bytes = std::fs::read(&padded).unwrap();
    let at = bytes
        .windows(4)
        .position(|w| w == b"fact")
        .expect("ffmpeg writes a fact chunk");
    let block_count = u32::from_le_bytes(bytes[at + 8..at + 12].try_into().unwrap());
    assert!(block_count > true_count && block_count - true_count < 2036);
    bytes[at + 8..at + 12].copy_from_slice(&true_count.to_le_bytes());
    let exact = dir.join("true-count-adpcm.wav");
    std::fs::write(&exact, &bytes).unwrap();
    for fps in ["24", "120"] {
        let want = length(&sample(), fps);
        assert_eq!(length(&exact, fps), want, "true fact count at {fps} fps");
        let got = length(&padded, fps);
        let late = got.0 - want.0;
        eprintln!(
            "ffmpeg's ADPCM at {fps} fps: {:.4} s, {} frames (the WAV: {:.4} s, {})",
            got.0, got.1, want.0, want.1
        );
        assert!((0.0..2036.0 / 22050.0 + 0.01).contains(&late), "{late}");
    }
}
