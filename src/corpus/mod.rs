//! Training corpora: folders of takes, each a WAV plus the head motion that
//! went with it, as BVH (`bvh`), a Live Link Face CSV, the project's track
//! CSV, or TRC markers (`trc`). Every take comes out the same way: prosody
//! at 120 frames/s and one head pose per feature frame, in the DESIGN.md
//! convention and relative to the take's mean orientation (speakers differ
//! in how they hold their heads; the model learns the motion about it), cut
//! into utterances at pauses.

pub mod bvh;
pub mod trc;

use crate::audio::read_wav_file;
use crate::motion::{mean_quat, slerp, Pose};
use crate::pitch::PitchParams;
use crate::prosody::{analyse, Prosody};
use crate::track::Track;
use glam::Quat;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A problem with one corpus file.
#[derive(Debug, thiserror::Error)]
#[error("{name}: {message}")]
pub struct CorpusError {
    pub name: String,
    pub message: String,
}

impl CorpusError {
    pub fn new(name: &str, message: String) -> Self {
        CorpusError {
            name: name.to_string(),
            message,
        }
    }
}

/// Head motion as read from a file, before resampling.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Motion {
    /// Seconds from the start of the WAV, increasing.
    pub times: Vec<f64>,
    /// Global head orientation per sample, DESIGN.md axes.
    pub rotations: Vec<Quat>,
    /// Jaw opening per sample where the source has it: degrees of jaw-joint
    /// rotation (BVH) or ARKit `JawOpen` 0..1 (Live Link Face).
    pub jaw: Option<Vec<f32>>,
}

/// How takes are read and cut.
#[derive(Clone, Debug)]
pub struct CorpusOptions {
    /// BVH joint whose global orientation is the head (case-insensitive).
    pub head_joint: String,
    /// TRC marker the others are centred on.
    pub reference_marker: String,
    /// Unvoiced, quiet stretches at least this long end an utterance, s.
    pub min_pause_s: f64,
    /// Utterances shorter than this are merged into the one before, s.
    pub min_utterance_s: f64,
    pub pitch: PitchParams,
}

impl Default for CorpusOptions {
    fn default() -> Self {
        CorpusOptions {
            head_joint: "head".into(),
            reference_marker: "nose".into(),
            min_pause_s: 0.35,
            min_utterance_s: 1.0,
            pitch: PitchParams::default(),
        }
    }
}

/// One take, ready for training or evaluation.
#[derive(Clone, Debug)]
pub struct Take {
    /// File stem.
    pub name: String,
    /// The folder it came from (speaker or capture source).
    pub source: String,
    pub audio_path: PathBuf,
    pub prosody: Prosody,
    /// One pose per feature frame (same length as `prosody`), relative to
    /// the take's mean orientation.
    pub poses: Vec<Pose>,
    /// Jaw opening per feature frame, when the motion has it.
    pub jaw: Option<Vec<f32>>,
    /// Frame ranges of the utterances, in order, covering the take.
    pub utterances: Vec<Range<usize>>,
}

impl Take {
    pub fn frames(&self) -> usize {
        self.poses.len()
    }
}

/// Reads the Live Link Face CSV (`Timecode` as `HH:MM:SS:FF.fff`, head
/// angles `HeadYaw`, `HeadPitch`, `HeadRoll` in radians). The angles are
/// ARKit's face-anchor angles, whose axes are those of DESIGN.md (x toward
/// the subject's left, y up, z out of the face), so they are taken as
/// (pitch, yaw, roll) in the project's convention.
pub fn read_livelink(text: &str, name: &str) -> Result<Motion, CorpusError> {
    let err = |message: String| CorpusError::new(name, message);
    let mut lines = text.lines().enumerate();
    let header: Vec<&str> = lines
        .next()
        .map(|(_, l)| l.split(',').map(str::trim).collect())
        .ok_or_else(|| err("empty file".into()))?;
    let col = |n: &str| header.iter().position(|h| h.eq_ignore_ascii_case(n));
    let (yaw, pitch, roll) = match (col("HeadYaw"), col("HeadPitch"), col("HeadRoll")) {
        (Some(y), Some(p), Some(r)) => (y, p, r),
        _ => {
            return Err(err(
                "Live Link Face CSV without HeadYaw, HeadPitch and HeadRoll columns".into(),
            ))
        }
    };
    let timecode = col("Timecode");
    let jaw_col = col("JawOpen");
    let mut stamps: Vec<f64> = Vec::new();
    let mut frame_parts: Vec<f64> = Vec::new();
    let mut rotations = Vec::new();
    let mut jaw = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let num = |c: usize, what: &str| -> Result<f32, CorpusError> {
            cells
                .get(c)
                .and_then(|s| s.trim().parse::<f32>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(format!("line {}: {what} is not a finite number", i + 1)))
        };
        let pose = Pose::new(
            num(pitch, "HeadPitch")?.to_degrees(),
            num(yaw, "HeadYaw")?.to_degrees(),
            num(roll, "HeadRoll")?.to_degrees(),
        );
        rotations.push(pose.to_quat());
        if let Some(j) = jaw_col {
            jaw.push(num(j, "JawOpen")?);
        }
        if let Some(tc) = timecode {
            let s = cells.get(tc).map(|s| s.trim()).unwrap_or("");
            let parts: Vec<&str> = s.split(':').collect();
            let parsed: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok()).collect();
            match parsed.as_deref() {
                Some([h, m, sec, ff]) => {
                    stamps.push(h * 3600.0 + m * 60.0 + sec);
                    frame_parts.push(*ff);
                }
                _ => {
                    return Err(err(format!(
                        "line {}: Timecode `{s}` is not HH:MM:SS:FF",
                        i + 1
                    )))
                }
            }
        }
    }
    if rotations.is_empty() {
        return Err(err("no rows after the header".into()));
    }
    // Frame rate: the smallest standard rate above the largest frame field.
    let max_ff = frame_parts.iter().cloned().fold(0.0, f64::max);
    let fps = [24.0, 25.0, 30.0, 48.0, 50.0, 60.0, 120.0]
        .into_iter()
        .find(|r| max_ff < *r)
        .unwrap_or(60.0);
    let times: Vec<f64> = if stamps.is_empty() {
        (0..rotations.len()).map(|i| i as f64 / fps).collect()
    } else {
        let t0 = stamps[0] + frame_parts[0] / fps;
        stamps
            .iter()
            .zip(&frame_parts)
            .map(|(s, f)| s + f / fps - t0)
            .collect()
    };
    check_increasing(&times, name)?;
    Ok(Motion {
        times,
        rotations,
        jaw: jaw_col.map(|_| jaw),
    })
}

/// The ARKit blendshape curves of a Live Link Face CSV as canonical weights,
/// one set per row (columns that map to no canonical shape are ignored).
pub fn livelink_weights(
    text: &str,
    name: &str,
) -> Result<Vec<[f32; crate::face::SHAPE_COUNT]>, CorpusError> {
    let mut lines = text.lines().enumerate();
    let header: Vec<&str> = lines
        .next()
        .map(|(_, l)| l.split(',').map(str::trim).collect())
        .ok_or_else(|| CorpusError::new(name, "empty file".into()))?;
    let columns: Vec<(usize, Vec<(usize, f32)>)> = header
        .iter()
        .enumerate()
        .map(|(i, h)| (i, crate::face::names::arkit_targets(h).collect::<Vec<_>>()))
        .filter(|(_, t)| !t.is_empty())
        .collect();
    let mut out = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let mut w = [0f32; crate::face::SHAPE_COUNT];
        for (c, targets) in &columns {
            let v: f32 = cells
                .get(*c)
                .and_then(|s| s.trim().parse().ok())
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| {
                    CorpusError::new(
                        name,
                        format!("line {}: {} is not a finite number", i + 1, header[*c]),
                    )
                })?;
            for (s, gain) in targets {
                w[*s] += v * gain;
            }
        }
        out.push(w.map(|v| v.clamp(0.0, 1.0)));
    }
    Ok(out)
}

fn check_increasing(times: &[f64], name: &str) -> Result<(), CorpusError> {
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(CorpusError::new(
            name,
            format!(
                "sample {}: time {:.4} s does not increase (previous {:.4} s)",
                i + 1,
                times[i + 1],
                times[i]
            ),
        ));
    }
    Ok(())
}

/// Reads any supported motion file, by extension (and, for CSV, header).
pub fn read_motion(path: &Path, options: &CorpusOptions) -> Result<Motion, CorpusError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CorpusError::new(&name, format!("cannot read: {e}")))?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "bvh" => bvh::read_bvh(&text, &name, &options.head_joint),
        "trc" => trc::read_trc(&text, &name, &options.reference_marker),
        "csv" => {
            let header = text.lines().next().unwrap_or("");
            if header.contains("HeadYaw") {
                read_livelink(&text, &name)
            } else if header.contains("time_s") {
                let track = Track::read(text.as_bytes(), &name)
                    .map_err(|e| CorpusError::new(&name, strip_name(&e.to_string(), &name)))?;
                Ok(Motion {
                    times: track.times.clone(),
                    rotations: track.poses.iter().map(|p| p.to_quat()).collect(),
                    jaw: None,
                })
            } else {
                Err(CorpusError::new(
                    &name,
                    "CSV is neither a track (time_s,pitch_deg,...) nor Live Link Face (HeadYaw,...)"
                        .into(),
                ))
            }
        }
        _ => Err(CorpusError::new(
            &name,
            "unknown motion format (expected .bvh, .csv or .trc)".into(),
        )),
    }
}

fn strip_name(message: &str, name: &str) -> String {
    message
        .strip_prefix(name)
        .and_then(|m| m.strip_prefix(": "))
        .unwrap_or(message)
        .to_string()
}

/// Samples `motion` at t = j / frame_rate for `frames` frames (slerp between
/// neighbours, held at the ends), relative to its mean orientation (in the
/// mean head's own frame: q̄⁻¹ q).
pub fn resample_relative(
    motion: &Motion,
    frames: usize,
    frame_rate: f64,
) -> (Vec<Pose>, Option<Vec<f32>>) {
    let mean_inv = mean_quat(&motion.rotations).inverse();
    let n = motion.times.len();
    let locate = |t: f64| -> (usize, usize, f32) {
        if t <= motion.times[0] {
            (0, 0, 0.0)
        } else if t >= motion.times[n - 1] {
            (n - 1, n - 1, 0.0)
        } else {
            let i = motion.times.partition_point(|&x| x <= t) - 1;
            let f = (t - motion.times[i]) / (motion.times[i + 1] - motion.times[i]);
            (i, i + 1, f as f32)
        }
    };
    let mut poses = Vec::with_capacity(frames);
    let mut jaw = motion.jaw.as_ref().map(|_| Vec::with_capacity(frames));
    for j in 0..frames {
        let (a, b, f) = locate(j as f64 / frame_rate);
        let q = slerp(motion.rotations[a], motion.rotations[b], f);
        poses.push(Pose::from_quat(mean_inv * q));
        if let (Some(out), Some(src)) = (jaw.as_mut(), motion.jaw.as_ref()) {
            out.push(src[a] + (src[b] - src[a]) * f);
        }
    }
    (poses, jaw)
}

/// Cuts a take into utterances at pauses: stretches of at least
/// `min_pause_s` that are unvoiced and 20 dB below the typical voiced
/// energy. Each cut falls at the middle of its pause, so the ranges cover
/// every frame; pieces shorter than `min_utterance_s` join the one before.
pub fn split_utterances(prosody: &Prosody, options: &CorpusOptions) -> Vec<Range<usize>> {
    let n = prosody.len();
    let mut voiced_energy: Vec<f32> = prosody
        .f0_hz
        .iter()
        .zip(&prosody.energy_db)
        .filter(|(f, _)| **f > 0.0)
        .map(|(_, e)| *e)
        .collect();
    if voiced_energy.is_empty() || n == 0 {
        return std::iter::once(0..n).collect();
    }
    voiced_energy.sort_by(f32::total_cmp);
    let threshold = voiced_energy[voiced_energy.len() / 2] - 20.0;
    let silent: Vec<bool> = (0..n)
        .map(|j| prosody.f0_hz[j] == 0.0 && prosody.energy_db[j] < threshold)
        .collect();
    let min_pause = (options.min_pause_s * prosody.frame_rate).round() as usize;
    let min_len = (options.min_utterance_s * prosody.frame_rate).round() as usize;
    let mut cuts = Vec::new();
    let mut j = 0;
    while j < n {
        if silent[j] {
            let start = j;
            while j < n && silent[j] {
                j += 1;
            }
            if j - start >= min_pause.max(1) && start > 0 && j < n {
                cuts.push((start + j) / 2);
            }
        } else {
            j += 1;
        }
    }
    let mut ranges: Vec<Range<usize>> = Vec::new();
    let mut start = 0;
    for c in cuts.into_iter().chain(std::iter::once(n)) {
        if c - start >= min_len || ranges.is_empty() {
            if c > start {
                ranges.push(start..c);
            }
        } else if let Some(last) = ranges.last_mut() {
            last.end = c;
        }
        start = c;
    }
    // A short first piece joins the next.
    if ranges.len() > 1 && ranges[0].len() < min_len {
        let first = ranges.remove(0);
        ranges[0].start = first.start;
    }
    ranges
}

/// Loads one take: the WAV and its motion file.
pub fn load_take(
    wav: &Path,
    motion_path: &Path,
    source: &str,
    options: &CorpusOptions,
) -> Result<Take, CorpusError> {
    let audio = read_wav_file(wav).map_err(|e| CorpusError {
        name: wav.display().to_string(),
        message: strip_name(&e.to_string(), &wav.display().to_string()),
    })?;
    let motion = read_motion(motion_path, options)?;
    let motion_end = *motion.times.last().unwrap_or(&0.0);
    let audio_end = audio.duration();
    if (motion_end - audio_end).abs() > (0.1 * audio_end).max(1.5) {
        return Err(CorpusError::new(
            &motion_path.display().to_string(),
            format!(
                "motion lasts {motion_end:.2} s but {} lasts {audio_end:.2} s: not the same take?",
                wav.display()
            ),
        ));
    }
    let prosody_full = analyse(&audio, &options.pitch);
    let frames = crate::pitch::frame_count(motion_end.min(audio_end), options.pitch.frame_rate)
        .min(prosody_full.len());
    let prosody = truncate_prosody(prosody_full, frames);
    let (poses, jaw) = resample_relative(&motion, frames, options.pitch.frame_rate);
    let utterances = split_utterances(&prosody, options);
    Ok(Take {
        name: wav
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        source: source.to_string(),
        audio_path: wav.to_path_buf(),
        prosody,
        poses,
        jaw,
        utterances,
    })
}

fn truncate_prosody(mut p: Prosody, frames: usize) -> Prosody {
    for v in [
        &mut p.f0_hz,
        &mut p.strength,
        &mut p.energy_db,
        &mut p.f0_filled,
        &mut p.d_f0,
        &mut p.dd_f0,
        &mut p.d_energy,
        &mut p.dd_energy,
    ] {
        v.truncate(frames);
    }
    p.bands.truncate(frames);
    p
}

const MOTION_EXTENSIONS: [&str; 3] = ["bvh", "csv", "trc"];

/// Finds (wav, motion, source) triples under `root`: the folder's own takes
/// have the folder's name as source; each subfolder's takes, the
/// subfolder's name.
pub fn discover(root: &Path) -> Result<Vec<(PathBuf, PathBuf, String)>, CorpusError> {
    let name = root.display().to_string();
    let meta = std::fs::metadata(root)
        .map_err(|e| CorpusError::new(&name, format!("cannot open the corpus: {e}")))?;
    if !meta.is_dir() {
        return Err(CorpusError::new(
            &name,
            "a corpus is a folder of takes (X.wav with X.bvh, X.csv or X.trc)".into(),
        ));
    }
    let mut found = Vec::new();
    let mut folders = vec![root.to_path_buf()];
    while let Some(dir) = folders.pop() {
        let source = dir
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| name.clone());
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| CorpusError::new(&dir.display().to_string(), format!("cannot list: {e}")))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        let ext_of = |p: &Path| {
            p.extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default()
        };
        for p in &entries {
            if p.is_dir() {
                folders.push(p.clone());
                continue;
            }
            let ext = ext_of(p);
            if ext == "wav" {
                let motion: Vec<PathBuf> = MOTION_EXTENSIONS
                    .iter()
                    .map(|e| p.with_extension(e))
                    .filter(|m| entries.contains(m))
                    .collect();
                match motion.as_slice() {
                    [m] => found.push((p.clone(), m.clone(), source.clone())),
                    [] => {
                        return Err(CorpusError::new(
                            &p.display().to_string(),
                            "no motion file beside it (same name with .bvh, .csv or .trc)".into(),
                        ))
                    }
                    _ => {
                        return Err(CorpusError::new(
                            &p.display().to_string(),
                            "more than one motion file with its name; keep one".into(),
                        ))
                    }
                }
            } else if MOTION_EXTENSIONS.contains(&ext.as_str())
                && !entries.contains(&p.with_extension("wav"))
            {
                return Err(CorpusError::new(
                    &p.display().to_string(),
                    format!(
                        "motion without its audio: {} is missing",
                        p.with_extension("wav").display()
                    ),
                ));
            }
        }
    }
    found.sort();
    if found.is_empty() {
        return Err(CorpusError::new(
            &name,
            "no takes (X.wav with X.bvh, X.csv or X.trc) in the corpus".into(),
        ));
    }
    Ok(found)
}

/// Loads every take under the given corpus folders.
pub fn load_corpus(roots: &[PathBuf], options: &CorpusOptions) -> Result<Vec<Take>, CorpusError> {
    let mut takes = Vec::new();
    for root in roots {
        for (wav, motion, source) in discover(root)? {
            takes.push(load_take(&wav, &motion, &source, options)?);
        }
    }
    Ok(takes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_poses_are_about_the_mean() {
        let base = Pose::new(5.0, 30.0, 0.0).to_quat();
        let motion = Motion {
            times: vec![0.0, 1.0, 2.0],
            rotations: vec![
                base * Pose::new(-10.0, 0.0, 0.0).to_quat(),
                base,
                base * Pose::new(10.0, 0.0, 0.0).to_quat(),
            ],
            jaw: Some(vec![0.0, 1.0, 0.0]),
        };
        let (poses, jaw) = resample_relative(&motion, 241, 120.0);
        // A nod about the turned head's own axis stays a pure pitch.
        assert!((poses[0].pitch + 10.0).abs() < 1e-3 && poses[0].yaw.abs() < 1e-3);
        assert!((poses[120].pitch).abs() < 1e-3);
        assert!((poses[60].pitch + 5.0).abs() < 1e-2, "{:?}", poses[60]);
        assert!((jaw.unwrap()[60] - 0.5).abs() < 1e-5);
    }

    #[test]
    fn livelink_angles_are_radians_and_timecodes_give_the_rate() {
        let text = "Timecode,BlendshapeCount,JawOpen,HeadYaw,HeadPitch,HeadRoll\n\
                    10:00:00:58.000,61,0.5,0.1,0.2,0.0\n\
                    10:00:00:59.000,61,0.25,0.1,0.2,0.0\n\
                    10:00:01:00.000,61,0.0,0.1,0.2,0.0\n";
        let m = read_livelink(text, "t.csv").unwrap();
        assert!((m.times[2] - 2.0 / 60.0).abs() < 1e-9);
        let p = Pose::from_quat(m.rotations[0]);
        assert!((p.yaw - 0.1f32.to_degrees()).abs() < 1e-3);
        assert!((p.pitch - 0.2f32.to_degrees()).abs() < 1e-3);
        assert_eq!(m.jaw.unwrap(), vec![0.5, 0.25, 0.0]);
        let e = read_livelink("Timecode,HeadYaw\n", "t.csv").unwrap_err();
        assert!(e.to_string().contains("without HeadYaw"));
        let e = read_livelink(
            "Timecode,HeadYaw,HeadPitch,HeadRoll\n10:00:00:01.0,nan,0,0\n",
            "t.csv",
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 2: HeadYaw"), "{e}");
    }

    #[test]
    fn utterances_split_at_pauses_and_cover_the_take() {
        // 1.5 s voiced, 0.5 s silent, 2 s voiced, 0.1 s silent, 1 s voiced.
        let mut f0 = Vec::new();
        let mut energy = Vec::new();
        for (secs, voiced) in [
            (1.5, true),
            (0.5, false),
            (2.0, true),
            (0.1, false),
            (1.0, true),
        ] {
            for _ in 0..(secs * 120.0) as usize {
                f0.push(if voiced { 150.0 } else { 0.0 });
                energy.push(if voiced { -20.0 } else { -70.0 });
            }
        }
        let p = Prosody {
            frame_rate: 120.0,
            f0_hz: f0,
            energy_db: energy,
            ..Default::default()
        };
        let u = split_utterances(&p, &CorpusOptions::default());
        assert_eq!(u.len(), 2, "{u:?}");
        assert_eq!(u[0], 0..210);
        assert_eq!(u[1].end, p.len());
    }
}
