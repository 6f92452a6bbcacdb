//! Head tracks: the CSV `time_s,pitch_deg,yaw_deg,roll_deg` (angles in the
//! DESIGN.md convention), optionally with blendshape weight columns named by
//! shape (canonical, short or ARKit names) and gaze columns
//! `gaze_yaw_deg,gaze_pitch_deg`; read from any `io::Read`, sampled at any
//! rate and resampled to video frames by slerp (frame k at t = k / fps).

use crate::face::names::{arkit_targets, shape_index};
use crate::face::{SHAPE_COUNT, SHAPE_NAMES};
use crate::motion::{slerp, Pose};
use crate::render::FrameInput;
use std::io::{BufRead, Write};

#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    #[error("{name}: {message}")]
    Invalid { name: String, message: String },
    #[error("{name}: line {line}: {message}")]
    Line {
        name: String,
        line: usize,
        message: String,
    },
}

/// Longest track accepted, seconds (24 hours).
pub const MAX_DURATION_S: f64 = 86_400.0;

/// A head track: poses (and optionally weights and gaze) at given times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track {
    /// Seconds from the start of the audio, strictly increasing.
    pub times: Vec<f64>,
    pub poses: Vec<Pose>,
    /// Canonical weights per sample (empty when the track has none).
    pub weights: Vec<[f32; SHAPE_COUNT]>,
    /// Gaze (yaw, pitch) per sample (empty when the track has none).
    pub gaze: Vec<(f32, f32)>,
    /// Shape columns that matched no known shape.
    pub unknown_columns: Vec<String>,
}

enum Column {
    Time,
    Pitch,
    Yaw,
    Roll,
    GazeYaw,
    GazePitch,
    Shapes(Vec<(usize, f32)>),
    Ignored,
}

impl Track {
    /// Reads a track CSV; `name` (usually the path) appears in errors.
    pub fn read(reader: impl BufRead, name: &str) -> Result<Track, TrackError> {
        let invalid = |message: String| TrackError::Invalid {
            name: name.to_string(),
            message,
        };
        let at = |line: usize, message: String| TrackError::Line {
            name: name.to_string(),
            line,
            message,
        };
        let mut lines = reader.lines().enumerate();
        let (header_line, header) = loop {
            match lines.next() {
                None => {
                    return Err(invalid(
                        "empty file: expected a header `time_s,pitch_deg,yaw_deg,roll_deg`".into(),
                    ))
                }
                Some((i, Ok(l))) => {
                    let t = l.trim().trim_start_matches('\u{feff}');
                    if !t.is_empty() && !t.starts_with('#') {
                        break (i + 1, t.to_string());
                    }
                }
                Some((i, Err(e))) => return Err(at(i + 1, format!("cannot read: {e}"))),
            }
        };
        let mut track = Track::default();
        let columns: Vec<Column> = header
            .split(',')
            .map(|c| {
                let c = c.trim();
                match c.to_ascii_lowercase().as_str() {
                    "time_s" | "time" => Column::Time,
                    "pitch_deg" | "pitch" => Column::Pitch,
                    "yaw_deg" | "yaw" => Column::Yaw,
                    "roll_deg" | "roll" => Column::Roll,
                    "gaze_yaw_deg" => Column::GazeYaw,
                    "gaze_pitch_deg" => Column::GazePitch,
                    _ => {
                        if let Some(i) = shape_index(c) {
                            Column::Shapes(vec![(i, 1.0)])
                        } else {
                            let mapped: Vec<_> = arkit_targets(c).collect();
                            if mapped.is_empty() {
                                track.unknown_columns.push(c.to_string());
                                Column::Ignored
                            } else {
                                Column::Shapes(mapped)
                            }
                        }
                    }
                }
            })
            .collect();
        let has = |want: fn(&Column) -> bool| columns.iter().any(want);
        type IsColumn = fn(&Column) -> bool;
        let required: [(IsColumn, &str); 4] = [
            (|c| matches!(c, Column::Time), "time_s"),
            (|c| matches!(c, Column::Pitch), "pitch_deg"),
            (|c| matches!(c, Column::Yaw), "yaw_deg"),
            (|c| matches!(c, Column::Roll), "roll_deg"),
        ];
        for (want, label) in required {
            if !has(want) {
                return Err(at(
                    header_line,
                    format!("no `{label}` column (the header must name time_s,pitch_deg,yaw_deg,roll_deg)"),
                ));
            }
        }
        let has_shapes = columns.iter().any(|c| matches!(c, Column::Shapes(_)));
        let has_gaze = columns
            .iter()
            .any(|c| matches!(c, Column::GazeYaw | Column::GazePitch));
        for (i, line) in lines {
            let line_no = i + 1;
            let line = line.map_err(|e| at(line_no, format!("cannot read: {e}")))?;
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != columns.len() {
                return Err(at(
                    line_no,
                    format!("{} fields, the header has {}", fields.len(), columns.len()),
                ));
            }
            let mut time = 0.0f64;
            let mut pose = Pose::NEUTRAL;
            let mut weights = [0f32; SHAPE_COUNT];
            let mut gaze = (0f32, 0f32);
            for (field, column) in fields.iter().zip(&columns) {
                if matches!(column, Column::Ignored) {
                    continue;
                }
                let v: f64 = field
                    .trim()
                    .parse()
                    .map_err(|_| at(line_no, format!("`{}` is not a number", field.trim())))?;
                if !v.is_finite() {
                    return Err(at(
                        line_no,
                        format!("`{}` is not a finite number", field.trim()),
                    ));
                }
                match column {
                    Column::Time => time = v,
                    Column::Pitch => pose.pitch = v as f32,
                    Column::Yaw => pose.yaw = v as f32,
                    Column::Roll => pose.roll = v as f32,
                    Column::GazeYaw => gaze.0 = v as f32,
                    Column::GazePitch => gaze.1 = v as f32,
                    Column::Shapes(targets) => {
                        for (s, gain) in targets {
                            weights[*s] += v as f32 * gain;
                        }
                    }
                    Column::Ignored => {}
                }
            }
            if time < 0.0 {
                return Err(at(line_no, format!("negative time {time}")));
            }
            if time > MAX_DURATION_S {
                return Err(at(
                    line_no,
                    format!("time {time} s is past {MAX_DURATION_S} s (24 hours)"),
                ));
            }
            if let Some(&prev) = track.times.last() {
                if time <= prev {
                    return Err(at(
                        line_no,
                        format!(
                            "time {time} is not after the previous {prev} (times must increase)"
                        ),
                    ));
                }
            }
            track.times.push(time);
            track.poses.push(pose);
            if has_shapes {
                track.weights.push(weights);
            }
            if has_gaze {
                track.gaze.push(gaze);
            }
        }
        if track.times.is_empty() {
            return Err(invalid("no samples after the header".into()));
        }
        Ok(track)
    }

    /// Duration in seconds (time of the last sample).
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Number of video frames at `fps` covering the track: frames 0 to
    /// floor(duration · fps) inclusive.
    pub fn frame_count(&self, fps: f64) -> u64 {
        ((self.duration() * fps + 1e-9).floor() as u64).saturating_add(1)
    }

    /// Every video frame at `fps`: (t = k / fps, its frame input), for
    /// k in 0..frame_count(fps).
    pub fn frames(&self, fps: f64) -> impl Iterator<Item = (f64, FrameInput)> + '_ {
        (0..self.frame_count(fps)).map(move |k| {
            let t = k as f64 / fps;
            (t, self.sample(t))
        })
    }

    /// The frame input at time `t`: poses by slerp between the neighbouring
    /// samples, weights and gaze linearly; held before the first and after
    /// the last sample.
    pub fn sample(&self, t: f64) -> FrameInput {
        let n = self.times.len();
        let (i, f) = if t <= self.times[0] {
            (0, 0.0)
        } else if t >= self.times[n - 1] {
            (n - 1, 0.0)
        } else {
            // Largest i with times[i] <= t.
            let i = self.times.partition_point(|&x| x <= t) - 1;
            let f = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
            (i, f as f32)
        };
        let j = (i + 1).min(n - 1);
        let pose = if f == 0.0 {
            self.poses[i]
        } else {
            Pose::from_quat(slerp(self.poses[i].to_quat(), self.poses[j].to_quat(), f))
        };
        let mut input = FrameInput {
            pose,
            ..Default::default()
        };
        if !self.weights.is_empty() {
            for s in 0..SHAPE_COUNT {
                input.weights[s] =
                    self.weights[i][s] + (self.weights[j][s] - self.weights[i][s]) * f;
            }
        }
        if !self.gaze.is_empty() {
            let (a, b) = (self.gaze[i], self.gaze[j]);
            input.gaze = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
        }
        input
    }

    /// Writes the track as CSV: the pose columns, then one column per shape
    /// (canonical names) and the gaze columns when the track has them.
    pub fn write_csv(&self, mut w: impl Write) -> std::io::Result<()> {
        write_csv_header(&mut w, !self.weights.is_empty(), !self.gaze.is_empty())?;
        for (i, (t, p)) in self.times.iter().zip(&self.poses).enumerate() {
            write_csv_row(
                &mut w,
                *t,
                p,
                self.weights.get(i),
                self.gaze.get(i).copied(),
            )?;
        }
        Ok(())
    }

    /// The track as JSON, column-wise: `format`, `version`, the convention
    /// in words, `time_s`, `pitch_deg`, `yaw_deg`, `roll_deg`, and when
    /// present `weights` (an object of one array per shape) and
    /// `gaze_yaw_deg`, `gaze_pitch_deg`.
    pub fn to_json(&self) -> String {
        let round = |v: f64, d: i32| {
            let f = 10f64.powi(d);
            (v * f).round() / f
        };
        let col = |f: &dyn Fn(&Pose) -> f32| -> Vec<f64> {
            self.poses.iter().map(|p| round(f(p) as f64, 4)).collect()
        };
        let mut doc = serde_json::json!({
            "format": "headmotion-track",
            "version": 1,
            "convention": "R = Ry(yaw) Rx(pitch) Rz(roll), degrees; +pitch face down, +yaw toward the subject's left, +roll toward the subject's right shoulder; +Y up, face along +Z",
            "time_s": self.times.iter().map(|t| round(*t, 5)).collect::<Vec<_>>(),
            "pitch_deg": col(&|p| p.pitch),
            "yaw_deg": col(&|p| p.yaw),
            "roll_deg": col(&|p| p.roll),
        });
        if !self.weights.is_empty() {
            let weights: serde_json::Map<String, serde_json::Value> = SHAPE_NAMES
                .iter()
                .enumerate()
                .map(|(s, n)| {
                    let v: Vec<f64> = self.weights.iter().map(|w| round(w[s] as f64, 4)).collect();
                    (n.to_string(), serde_json::json!(v))
                })
                .collect();
            doc["weights"] = serde_json::Value::Object(weights);
        }
        if !self.gaze.is_empty() {
            doc["gaze_yaw_deg"] = serde_json::json!(self
                .gaze
                .iter()
                .map(|g| round(g.0 as f64, 3))
                .collect::<Vec<_>>());
            doc["gaze_pitch_deg"] = serde_json::json!(self
                .gaze
                .iter()
                .map(|g| round(g.1 as f64, 3))
                .collect::<Vec<_>>());
        }
        serde_json::to_string(&doc).unwrap_or_default()
    }
}

/// The CSV header: pose columns, then the 46 shapes and the gaze columns
/// when asked for.
pub fn write_csv_header(w: &mut impl Write, weights: bool, gaze: bool) -> std::io::Result<()> {
    write!(w, "time_s,pitch_deg,yaw_deg,roll_deg")?;
    if weights {
        for n in SHAPE_NAMES {
            write!(w, ",{n}")?;
        }
    }
    if gaze {
        write!(w, ",gaze_yaw_deg,gaze_pitch_deg")?;
    }
    writeln!(w)
}

/// One CSV row, matching [`write_csv_header`].
pub fn write_csv_row(
    w: &mut impl Write,
    t: f64,
    p: &Pose,
    weights: Option<&[f32; SHAPE_COUNT]>,
    gaze: Option<(f32, f32)>,
) -> std::io::Result<()> {
    write!(w, "{t:.5},{:.4},{:.4},{:.4}", p.pitch, p.yaw, p.roll)?;
    if let Some(ws) = weights {
        for v in ws {
            write!(w, ",{v:.4}")?;
        }
    }
    if let Some((y, p)) = gaze {
        write!(w, ",{y:.3},{p:.3}")?;
    }
    writeln!(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Result<Track, TrackError> {
        Track::read(s.as_bytes(), "test.csv")
    }

    #[test]
    fn reads_and_round_trips() {
        let t = read("time_s,pitch_deg,yaw_deg,roll_deg\n0.0,1.5,-3.25,0.5\n0.5,2,3,4\n").unwrap();
        assert_eq!(t.times, vec![0.0, 0.5]);
        assert_eq!(t.poses[0], Pose::new(1.5, -3.25, 0.5));
        let mut out = Vec::new();
        t.write_csv(&mut out).unwrap();
        let back = read(std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn weight_columns_by_any_name() {
        let t = read(
            "time_s,yaw_deg,pitch_deg,roll_deg,JawDrop,eyeBlinkLeft,whatever\n0,0,0,0,0.5,1,3\n",
        )
        .unwrap();
        let jaw = shape_index("AU26_JawDrop").unwrap();
        let blink = shape_index("AU45_Blink_L").unwrap();
        assert_eq!(t.weights[0][jaw], 0.5);
        assert_eq!(t.weights[0][blink], 1.0);
        assert_eq!(t.unknown_columns, vec!["whatever".to_string()]);
    }

    #[test]
    fn resampling_slerps_and_holds() {
        let t = read("time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n1,0,20,0\n").unwrap();
        assert_eq!(t.frame_count(120.0), 121);
        let mid = t.sample(0.5).pose;
        assert!((mid.yaw - 10.0).abs() < 1e-3, "{mid:?}");
        assert_eq!(t.sample(-1.0).pose, Pose::NEUTRAL);
        assert_eq!(t.sample(5.0).pose.yaw, 20.0);
    }

    #[test]
    fn bad_tracks_name_the_line() {
        let e = read("time_s,pitch_deg,yaw_deg,roll_deg\n0,0,0,0\n0,1,1,1\n").unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = read("time_s,pitch_deg,yaw_deg\n0,0,0\n").unwrap_err();
        assert!(e.to_string().contains("roll_deg"), "{e}");
        let e = read("time_s,pitch_deg,yaw_deg,roll_deg\n0,NaN,0,0\n").unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        let e = read("").unwrap_err();
        assert!(e.to_string().contains("empty"), "{e}");
        let e = read("time_s,pitch_deg,yaw_deg,roll_deg\n0,x,0,0\n").unwrap_err();
        assert!(e.to_string().contains("not a number"), "{e}");
    }
}
