//! Training corpora: folders of takes, each a WAV plus the head motion that
//! went with it in any of the `formats` (BVH, Live Link Face CSV, track CSV,
//! TRC). Every take comes out the same way: prosody at 120 frames/s and one
//! head pose per feature frame, in the head-pose convention (docs/DESIGN.md,
//! Conventions) and relative to the take's mean orientation (speakers differ
//! in how they hold their heads; the model learns the motion about it), cut
//! into utterances at pauses. Takes become the model's training units here.

use crate::audio::read_audio_file;
use crate::formats::{read_motion_and_format, Format, FormatError, Motion, ReadOptions, Torso};
use crate::model::capture::Capture;
use crate::model::Utterance;
use crate::motion::{mean_quat, slerp, Pose};
use crate::pitch::PitchParams;
use crate::prosody::{analyse, split_utterances, Prosody, SegmentParams};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A problem with one corpus file (the same error the format readers give).
pub type CorpusError = FormatError;

/// How takes are read and cut.
#[derive(Clone, Debug)]
pub struct CorpusOptions {
    pub read: ReadOptions,
    pub segment: SegmentParams,
    pub pitch: PitchParams,
}

impl Default for CorpusOptions {
    /// BVH heads relative to the chest: a speaker's torso sway is not head
    /// motion to learn.
    fn default() -> Self {
        CorpusOptions {
            read: ReadOptions {
                torso: Torso::Auto,
                ..Default::default()
            },
            segment: SegmentParams::default(),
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
    /// How the motion was measured (from its file format).
    pub capture: Capture,
}

/// The capture type a motion format stands for: BVH and TRC come from
/// optical motion capture, Live Link Face from a phone's depth camera, the
/// track CSV from face trackers fitted to video.
pub fn capture_of(format: Format) -> Capture {
    match format {
        Format::Bvh | Format::Trc => Capture::Optical,
        Format::LiveLink => Capture::Phone,
        Format::TrackCsv => Capture::Video,
    }
}

impl Take {
    pub fn frames(&self) -> usize {
        self.poses.len()
    }
}

fn strip_name(message: &str, name: &str) -> String {
    message
        .strip_prefix(name)
        .and_then(|m| m.strip_prefix(": "))
        .unwrap_or(message)
        .to_string()
}

/// Training units: every utterance of every take.
pub fn utterance_units(takes: &[Take]) -> Vec<Utterance> {
    takes
        .iter()
        .enumerate()
        .flat_map(|(i, t)| {
            t.utterances.iter().map(move |r| Utterance {
                obs: t.prosody.observations(r.clone()),
                poses: t.poses[r.clone()].to_vec(),
                take: i,
                capture: t.capture,
            })
        })
        .collect()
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

/// Loads one take: the WAV and its motion file.
pub fn load_take(
    wav: &Path,
    motion_path: &Path,
    source: &str,
    options: &CorpusOptions,
) -> Result<Take, CorpusError> {
    let audio = read_audio_file(wav).map_err(|e| {
        let name = wav.display().to_string();
        CorpusError::new(&name, strip_name(&e.to_string(), &name))
    })?;
    let (motion, format) = read_motion_and_format(motion_path, &options.read)?;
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
    let utterances = split_utterances(&prosody, &options.segment);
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
        capture: capture_of(format),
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
    let seconds = frames as f64 / p.frame_rate.max(1.0);
    p.cepstra
        .truncate((seconds * crate::phones::frontend::FRAME_RATE).ceil() as usize);
    p.phones.retain(|s| s.start < seconds);
    p
}

const MOTION_EXTENSIONS: [&str; 3] = ["bvh", "csv", "trc"];

/// Finds (wav, motion, source) triples under `root`: the folder's own takes
/// have the folder's name as source; each subfolder's takes, the
/// subfolder's name.
pub fn discover(root: &Path) -> Result<Vec<(PathBuf, PathBuf, String)>, CorpusError> {
    let name = root.display().to_string();
    let meta =
        std::fs::metadata(root).map_err(|e| CorpusError::io(&name, "cannot open the corpus", e))?;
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
            .map_err(|e| CorpusError::io(&dir.display().to_string(), "cannot list", e))?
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
}
