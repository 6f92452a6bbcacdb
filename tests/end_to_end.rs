//! Audio to frames, tracks, exports and video through the command line:
//! frame ranges and resumed renders byte-identical to one full render,
//! controls (motion scale, key poses), track and JSON outputs, video with
//! the audio in sync, YUV4MPEG2 on standard output, JSON progress.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::run;

fn ok(args: &[&str]) -> Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn sample() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/sample.wav")
        .to_string_lossy()
        .into_owned()
}

/// The first 1.5 s of the sample, so tests stay short.
fn short_sample(dir: &Path) -> PathBuf {
    let mut r = hound::WavReader::open(sample()).unwrap();
    let spec = r.spec();
    let samples: Vec<i16> = r
        .samples::<i16>()
        .take((spec.sample_rate as f64 * 1.5) as usize)
        .map(|s| s.unwrap())
        .collect();
    let path = dir.join("short.wav");
    let mut w = hound::WavWriter::create(&path, spec).unwrap();
    for s in samples {
        w.write_sample(s).unwrap();
    }
    w.finalize().unwrap();
    path
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn chunks_and_resumed_renders_equal_one_full_render() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("e2e-chunks");
    let wav = short_sample(&dir);
    let w = wav.to_str().unwrap();
    let base = ["--size", "96x96", "--fps", "30", "-q"];
    let full = dir.join("full");
    let mut args = vec!["render", w, "-o", full.to_str().unwrap()];
    args.extend(base);
    ok(&args);
    let expected = files(&full);
    assert_eq!(expected.len(), 46); // 0 ..= floor(1.5 * 30)
                                    // Out of order, in two chunks.
    let chunks = dir.join("chunks");
    for range in ["30..", "0..29"] {
        let mut args = vec![
            "render",
            w,
            "-o",
            chunks.to_str().unwrap(),
            "--frames",
            range,
        ];
        args.extend(base);
        ok(&args);
    }
    assert!(files(&chunks) == expected, "chunked render differs");
    // Three renderers drawing alternate frames (46 is no multiple of 3).
    let shared = dir.join("shared");
    let mut args = vec![
        "render",
        w,
        "-o",
        shared.to_str().unwrap(),
        "--renderers",
        "3",
    ];
    args.extend(base);
    ok(&args);
    assert!(
        files(&shared) == expected,
        "three renderers differ from one"
    );
    // An interrupted render (some frames gone, one left as .partial)
    // resumed: the missing frames are made, the others left alone.
    let resumed = dir.join("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    for (name, bytes) in expected.iter().take(20) {
        std::fs::write(resumed.join(name), bytes).unwrap();
    }
    let kept = resumed.join("frame_000005.png");
    let before = std::fs::metadata(&kept).unwrap().modified().unwrap();
    std::fs::write(resumed.join("frame_000020.png.partial"), b"half").unwrap();
    let mut args = vec!["render", w, "-o", resumed.to_str().unwrap(), "--resume"];
    args.extend(base);
    ok(&args);
    let _ = std::fs::remove_file(resumed.join("frame_000020.png.partial"));
    assert!(files(&resumed) == expected, "resumed render differs");
    assert_eq!(
        std::fs::metadata(&kept).unwrap().modified().unwrap(),
        before
    );
}

fn csv_rows(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn synth_writes_weights_gaze_and_json_and_honours_the_controls() {
    let dir = common::scratch("e2e-synth");
    let wav = short_sample(&dir);
    let w = wav.to_str().unwrap();
    let out = ok(&["synth", w, "-o", "-", "--fps", "60"]);
    let (header, rows) = csv_rows(&String::from_utf8_lossy(&out.stdout));
    assert_eq!(header.len(), 4 + 46 + 2, "{header:?}");
    assert_eq!(header[4], "AU1_InnerBrowRaiser_L");
    assert_eq!(header[51], "gaze_pitch_deg");
    assert_eq!(rows.len(), 91);
    let jaw = header.iter().position(|h| h == "AU26_JawDrop").unwrap();
    assert!(rows.iter().any(|r| r[jaw] > 0.1), "the mouth never opens");
    assert!(rows
        .iter()
        .flat_map(|r| r[4..50].iter())
        .all(|v| (0.0..=1.0).contains(v)));
    // JSON holds the same track.
    let json_path = dir.join("t.json");
    ok(&["synth", w, "-o", json_path.to_str().unwrap(), "--fps", "60"]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(doc["format"], "headmotion-track");
    assert_eq!(doc["time_s"].as_array().unwrap().len(), 91);
    let yaw = doc["yaw_deg"].as_array().unwrap();
    for (r, y) in rows.iter().zip(yaw) {
        assert!((r[2] - y.as_f64().unwrap()).abs() < 1e-3);
    }
    assert_eq!(doc["weights"]["AU26_JawDrop"].as_array().unwrap().len(), 91);
    // Motion scale 0 keeps the head still.
    let still = ok(&["synth", w, "-o", "-", "--motion-scale", "0", "--head-only"]);
    let (h, rows) = csv_rows(&String::from_utf8_lossy(&still.stdout));
    assert_eq!(h.len(), 4);
    assert!(rows.iter().all(|r| r[1..].iter().all(|v| v.abs() < 1e-6)));
    // A key pose is passed through at its time.
    let keyed = ok(&[
        "synth",
        w,
        "-o",
        "-",
        "--head-only",
        "--key",
        "0.75:12,-20,3",
    ]);
    let (_, rows) = csv_rows(&String::from_utf8_lossy(&keyed.stdout));
    let at = &rows[90]; // t = 0.75 s at 120 fps
    assert!((at[0] - 0.75).abs() < 1e-9);
    assert!(
        (at[1] - 12.0).abs() < 0.01 && (at[2] + 20.0).abs() < 0.01 && (at[3] - 3.0).abs() < 0.01,
        "{at:?}"
    );
    // Bad controls are one-line errors.
    for (args, needle) in [
        (vec!["--key", "9:0,0,0"], "after the end of the audio"),
        (vec!["--key", "1:0,0"], "TIME:PITCH,YAW,ROLL"),
        (vec!["--motion-scale", "-1"], "--motion-scale"),
    ] {
        let mut a = vec!["synth", w, "-o", "-"];
        a.extend(args);
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "{err}");
    }
}

#[test]
fn video_has_the_audio_in_sync_and_y4m_goes_to_stdout() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("e2e-video");
    let wav = short_sample(&dir);
    let w = wav.to_str().unwrap();
    // YUV4MPEG2: header, then one FRAME per video frame.
    let y4m = |renderers: &str| {
        ok(&[
            "render",
            w,
            "--video",
            "-",
            "--size",
            "64x48",
            "--fps",
            "24",
            "--progress",
            "none",
            "--renderers",
            renderers,
        ])
    };
    let o = y4m("1");
    let header_end = o.stdout.iter().position(|b| *b == b'\n').unwrap();
    let header = String::from_utf8_lossy(&o.stdout[..header_end]);
    assert!(header.starts_with("YUV4MPEG2 W64 H48 F24:1"), "{header}");
    let frame = 6 + 64 * 48 * 3;
    assert_eq!((o.stdout.len() - header_end - 1) % frame, 0);
    // Frames 0 ..= 36.
    assert_eq!((o.stdout.len() - header_end - 1) / frame, 37);
    // Two renderers hand the stream the same frames in the same order.
    assert!(y4m("2").stdout == o.stdout, "two renderers' stream differs");
    if !common::ffmpeg() {
        return;
    }
    let mp4 = dir.join("clip.mp4");
    let progress = ok(&[
        "render",
        w,
        "--video",
        mp4.to_str().unwrap(),
        "--size",
        "64x48",
        "--fps",
        "24",
        "--progress",
        "json",
    ]);
    let events: Vec<serde_json::Value> = String::from_utf8_lossy(&progress.stderr)
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(events.first().unwrap()["event"], "start");
    assert_eq!(events.first().unwrap()["frames"], 37);
    assert!(events.iter().any(|e| e["event"] == "progress"));
    assert_eq!(events.last().unwrap()["event"], "done");
    let probe = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "stream=codec_type,start_time,duration,nb_frames",
            "-of",
            "json",
        ])
        .arg(&mp4)
        .output()
        .unwrap();
    let info: serde_json::Value = serde_json::from_slice(&probe.stdout).unwrap();
    let streams = info["streams"].as_array().unwrap();
    let get = |kind: &str, key: &str| -> f64 {
        streams
            .iter()
            .find(|s| s["codec_type"] == kind)
            .unwrap_or_else(|| panic!("no {kind} stream"))[key]
            .as_str()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(get("video", "nb_frames"), 37.0);
    // Both start at 0; they end within one frame of each other.
    assert!(get("video", "start_time").abs() < 1e-6);
    assert!(
        get("audio", "start_time").abs() < 1.0 / 24.0,
        "{}",
        get("audio", "start_time")
    );
    assert!((get("video", "duration") - get("audio", "duration")).abs() < 1.0 / 24.0 + 0.03);
}

#[test]
fn exports_and_bad_requests() {
    let dir = common::scratch("e2e-export");
    let wav = short_sample(&dir);
    let w = wav.to_str().unwrap();
    let glb = dir.join("a.glb");
    ok(&["export", w, "-o", glb.to_str().unwrap(), "--fps", "30"]);
    let (doc, _, _) = gltf::import(&glb).unwrap();
    let anim = doc.animations().next().unwrap();
    assert_eq!(anim.name(), Some("headmotion"));
    assert!(anim.channels().count() >= 4); // pivot, two eyes, weights
    let bvh = dir.join("a.bvh");
    ok(&["export", w, "-o", bvh.to_str().unwrap(), "--fps", "30"]);
    let text = std::fs::read_to_string(&bvh).unwrap();
    assert!(text.contains("ROOT head") && text.contains("JOINT jaw"));
    assert!(text.contains("Frames: 46"));
    // The exported BVH and a Live Link Face capture render as tracks.
    let llf = dir.join("take.csv");
    let mut text =
        String::from("Timecode,BlendshapeCount,JawOpen,EyeBlinkLeft,HeadYaw,HeadPitch,HeadRoll\n");
    for k in 0..30 {
        text += &format!(
            "10:00:00:{k:02}.000,61,{},0,{},0.05,0\n",
            k as f32 / 30.0,
            0.01 * k as f32
        );
    }
    std::fs::write(&llf, text).unwrap();
    if common::gpu_available() {
        for t in [&bvh, &llf] {
            let frames = dir.join(format!("from-{}", t.extension().unwrap().to_str().unwrap()));
            ok(&[
                "render",
                "--track",
                t.to_str().unwrap(),
                "-o",
                frames.to_str().unwrap(),
                "--size",
                "64x64",
                "--fps",
                "30",
                "--frames",
                "0..3",
                "-q",
            ]);
            assert_eq!(files(&frames).len(), 4);
        }
    }
    let o = run(&["export", w, "-o", dir.join("a.fbx").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr)
        .contains(".glb, .bvh, .csv (Live Link Face), .usda, .usdz or .json"));
    // A Live Link Face take: the app's header, one row per key, and it
    // plays back as a track.
    let take = dir.join("take.csv");
    ok(&["export", w, "-o", take.to_str().unwrap(), "--fps", "60"]);
    let text = std::fs::read_to_string(&take).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("Timecode,BlendshapeCount,EyeBlinkLeft,EyeLookDownLeft,"));
    assert!(header.ends_with(",HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll"));
    assert_eq!(lines.count(), 91); // 1.5 s at 60 keys/s: 0..=90
    let bvh = dir.join("from-take.bvh");
    ok(&[
        "export",
        "--track",
        take.to_str().unwrap(),
        "-o",
        bvh.to_str().unwrap(),
    ]);
    let o = run(&["render", "-o", dir.join("x").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to animate"));
}

/// A track CSV with a byte-order mark, CRLF line ends, quoted fields and
/// comments exports exactly like the plain file.
#[test]
fn track_csv_dialects_export_like_the_plain_file() {
    let dir = common::scratch("e2e-csv-dialects");
    let plain =
        "time_s,pitch_deg,yaw_deg,roll_deg,JawDrop\n0,0,0,0,0\n0.5,4,-10,2,0.5\n1,0,5,0,0\n";
    let dialects = [
        ("plain.csv", plain.to_string()),
        (
            "bom-crlf.csv",
            format!("\u{feff}{}", plain.replace('\n', "\r\n")),
        ),
        (
            "quoted.csv",
            plain
                .replace("time_s,", "\"time_s\",")
                .replace("0.5,4", "\"0.5\",\"4\""),
        ),
        (
            "comments.csv",
            format!("# exported by hand\n{plain}# end\n"),
        ),
    ];
    let mut outputs = Vec::new();
    for (name, text) in &dialects {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = dir.join(format!("{name}.bvh"));
        let o = common::run(&[
            "export",
            "--track",
            path.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--fps",
            "30",
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        outputs.push(std::fs::read(&out).unwrap());
    }
    for (i, (name, _)) in dialects.iter().enumerate() {
        assert_eq!(outputs[i], outputs[0], "{name} differs from the plain file");
    }
}

/// Film and NTSC rates are exact fractions end to end: the Y4M header and
/// the MP4 carry 24000/1001 (also when asked for as 23.976), the frame
/// count is floor(duration · 24000/1001) + 1, and the BVH frame time is
/// 1001/24000 s.
#[test]
fn ntsc_rates_are_exact_in_video_and_exports() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("e2e-ntsc");
    let track = dir.join("two-seconds.csv");
    std::fs::write(
        &track,
        "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n2,0,10,0\n",
    )
    .unwrap();
    let t = track.to_str().unwrap();
    // 2 s at 23.976 frames/s: frames 0..=47 (frame 48 is at 2.002 s).
    for rate in ["24000/1001", "23.976"] {
        let o = ok(&[
            "render",
            "--track",
            t,
            "--video",
            "-",
            "--size",
            "32x32",
            "--fps",
            rate,
            "--progress",
            "none",
        ]);
        let header_end = o.stdout.iter().position(|b| *b == b'\n').unwrap();
        let header = String::from_utf8_lossy(&o.stdout[..header_end]);
        assert!(header.contains(" F24000:1001 "), "{rate}: {header}");
        assert_eq!(
            (o.stdout.len() - header_end - 1) / (6 + 32 * 32 * 3),
            48,
            "{rate}"
        );
    }
    let bvh = dir.join("a.bvh");
    ok(&[
        "export",
        "--track",
        t,
        "-o",
        bvh.to_str().unwrap(),
        "--fps",
        "23.976",
    ]);
    let text = std::fs::read_to_string(&bvh).unwrap();
    assert!(
        text.contains("Frames: 48\nFrame Time: 0.04170833\n"),
        "{text:.300}"
    );
    if !common::ffmpeg() {
        return;
    }
    let mp4 = dir.join("ntsc.mp4");
    ok(&[
        "render",
        "--track",
        t,
        "--video",
        mp4.to_str().unwrap(),
        "--size",
        "32x32",
        "--fps",
        "23.976",
        "--progress",
        "none",
    ]);
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-show_entries"])
        .args([
            "stream=r_frame_rate,avg_frame_rate,nb_frames",
            "-of",
            "csv=p=0",
        ])
        .arg(&mp4)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout);
    assert_eq!(info.trim(), "24000/1001,24000/1001,48", "{info}");
}

fn probe_streams(path: &Path) -> String {
    let o = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "stream=codec_type,codec_name",
        ])
        .args([
            "-show_entries",
            "stream_tags=alpha_mode",
            "-of",
            "compact=p=0",
        ])
        .arg(path)
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Video outputs are checked before a frame is drawn (exit 2, one line, no
/// frames), missing folders are created, and the container follows the
/// extension: H.264 + AAC in .mp4 and .mkv, VP9 + Opus in .webm (with alpha
/// on a transparent background), ProRes 4444 in .mov with alpha.
#[test]
fn video_outputs_are_checked_first_and_follow_the_extension() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("e2e-containers");
    let wav = short_sample(&dir);
    let w = wav.to_str().unwrap();
    let frames = dir.join("frames");
    let f = frames.to_str().unwrap();
    for (video, needle) in [
        (dir.join("clip.avi"), "unsupported video container `.avi`"),
        (
            PathBuf::from("/proc/headmotion/clip.mp4"),
            "cannot write the video",
        ),
    ] {
        let v = video.to_str().unwrap();
        let o = run(&["render", w, "-o", f, "--video", v, "--size", "32x32", "-q"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{v}: {err}");
        assert_eq!(err.lines().count(), 1, "{v}: {err}");
        assert!(err.contains(v) && err.contains(needle), "{v}: {err}");
        assert!(!frames.exists(), "{v}: frames rendered before the check");
    }
    if !common::ffmpeg() {
        return;
    }
    for (name, background, want) in [
        ("new/folder/clip.mp4", "#282c34", vec!["h264", "aac"]),
        ("clip.mkv", "#282c34", vec!["h264", "aac"]),
        (
            "clip.webm",
            "transparent",
            vec!["vp9", "opus", "alpha_mode=1"],
        ),
        ("clip.mov", "transparent", vec!["prores", "pcm_s16le"]),
    ] {
        let out = dir.join(name);
        ok(&[
            "render",
            w,
            "--video",
            out.to_str().unwrap(),
            "--size",
            "32x32",
            "--background",
            background,
            "-q",
        ]);
        let streams = probe_streams(&out);
        for codec in want {
            assert!(streams.contains(codec), "{name}: no {codec} in {streams}");
        }
        let partial = headmotion::sink::video::partial_video_path(&out);
        assert!(!partial.exists(), "{name}: temporary file left");
    }
}

/// When ffmpeg fails, its own words are in the one error line (exit 3), and
/// neither the video, its temporary file nor any frame of the run is left.
#[test]
fn a_failing_encoder_reports_its_reason_and_leaves_nothing() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("e2e-bad-encoder");
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    // Answers -version, then reads a little and dies like a broken build.
    std::fs::write(
        &fake,
        "#!/bin/sh\n[ \"$1\" = -version ] && exit 0\nhead -c 100000 >/dev/null\necho 'Unknown encoder libx264' >&2\nexit 1\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let track = dir.join("t.csv");
    std::fs::write(
        &track,
        "time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n2,0,10,0\n",
    )
    .unwrap();
    let frames = dir.join("frames");
    let video = dir.join("clip.mp4");
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let o = Command::new(common::bin())
        .args([
            "render",
            "--track",
            track.to_str().unwrap(),
            "-o",
            frames.to_str().unwrap(),
        ])
        .args(["--video", video.to_str().unwrap(), "--size", "64x64", "-q"])
        .env("PATH", path)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("Unknown encoder libx264"), "{err}");
    assert!(!video.exists());
    assert!(!headmotion::sink::video::partial_video_path(&video).exists());
    let left = std::fs::read_dir(&frames).map_or(0, |d| d.count());
    assert_eq!(left, 0, "frames of the failed run were left behind");
}

/// Several inputs in one run: one folder (and one video) per input named
/// by its stem, a list file, progress events that name the file, a bad input
/// reported while the rest go on, and refusals of outputs that would collide.
#[test]
fn batches_render_synthesize_and_report_each_input() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("e2e-batch");
    let first = short_sample(&dir);
    let second = dir.join("second.wav");
    std::fs::copy(&first, &second).unwrap();
    let (a, b) = (first.to_str().unwrap(), second.to_str().unwrap());
    let out = dir.join("frames");
    let o = out.to_str().unwrap();
    let video = dir.join("videos/{stem}.mp4");
    let mut args = vec![
        "render",
        a,
        b,
        "-o",
        o,
        "--size",
        "32x32",
        "--progress",
        "json",
    ];
    let with_video = headmotion::sink::video::ffmpeg_available();
    if with_video {
        args.extend(["--video", video.to_str().unwrap()]);
    }
    let run_ = ok(&args);
    for stem in ["short", "second"] {
        assert_eq!(
            std::fs::read_dir(out.join(stem)).unwrap().count(),
            181,
            "{stem}"
        );
        if with_video {
            assert!(dir.join(format!("videos/{stem}.mp4")).is_file(), "{stem}");
        }
    }
    let events: Vec<serde_json::Value> = String::from_utf8_lossy(&run_.stderr)
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for file in [a, b] {
        assert!(
            events
                .iter()
                .any(|e| e["event"] == "done" && e["file"] == file),
            "no done event for {file}"
        );
    }
    // A list with a bad entry: the others are done, the run says which failed.
    let list = dir.join("lines.txt");
    std::fs::write(&list, "# dialogue\nshort.wav\n\nmissing.wav\nsecond.wav\n").unwrap();
    let tracks = dir.join("tracks/{stem}.csv");
    let o = run(&[
        "synth",
        "--list",
        list.to_str().unwrap(),
        "-o",
        tracks.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("missing.wav"), "{err}");
    assert!(err.contains("2 of 3 files done; 1 failed"), "{err}");
    assert!(dir.join("tracks/short.csv").is_file() && dir.join("tracks/second.csv").is_file());
    // Outputs that would collide are refused before anything runs.
    let flat = dir.join("one.csv");
    let o = run(&["synth", a, b, "-o", flat.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("{stem}"));
    let twin = dir.join("twin");
    std::fs::create_dir_all(&twin).unwrap();
    std::fs::copy(&first, twin.join("short.wav")).unwrap();
    let o = run(&[
        "synth",
        a,
        twin.join("short.wav").to_str().unwrap(),
        "-o",
        tracks.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("share the name `short`"));
}
