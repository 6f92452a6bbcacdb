//! The project's track CSV: a header naming at least
//! `time_s,pitch_deg,yaw_deg,roll_deg` (any order; angles in the head-pose
//! convention of docs/DESIGN.md, Conventions), optionally blendshape weight
//! columns named by shape (canonical, short or ARKit names) and
//! `gaze_yaw_deg,gaze_pitch_deg`; times strictly increasing, at any rate.
//! Read and written with the `csv` crate, so quoted fields, a byte-order
//! mark and CRLF line ends are fine; lines starting with `#` are comments.

use super::FormatError;
use crate::motion::Pose;
use crate::shapes::{shape_targets, Shape};
use crate::shapes::{SHAPE_COUNT, SHAPE_NAMES};
use crate::text::LineCounter;
use crate::track::{Track, MAX_DURATION_S};
use std::io::{Read, Write};

enum Column {
    Time,
    Pitch,
    Yaw,
    Roll,
    GazeYaw,
    GazePitch,
    Shapes(Vec<(Shape, f32)>),
    /// A column that names no canonical shape: kept by name (a rig's own
    /// shape, looked up when the rig is known), index into `track.extra`.
    Extra(usize),
}

/// A record that is empty or a `#` comment line.
fn is_blank_or_comment(r: &csv::StringRecord) -> bool {
    r.iter().all(str::is_empty)
        || r.get(0)
            .is_some_and(|f| f.trim_start_matches('\u{feff}').starts_with('#'))
}

/// Reads a track CSV; `name` (usually the path) appears in errors, with
/// the line number where a line is at fault.
pub fn read_track_csv(reader: impl Read, name: &str) -> Result<Track, FormatError> {
    let invalid = |message: String| FormatError::new(name, message);
    let at = |line: u64, message: String| FormatError::new(name, format!("line {line}: {message}"));
    let (reader, lines) = LineCounter::wrap(reader);
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(reader);
    let mut track = Track::default();
    let mut record = csv::StringRecord::new();
    let mut next = |record: &mut csv::StringRecord| -> Result<Option<u64>, FormatError> {
        loop {
            match csv.read_record(record) {
                Ok(false) => return Ok(None),
                Ok(true) if is_blank_or_comment(record) => {}
                Ok(true) => return Ok(Some(lines.line_of(&csv))),
                Err(e) => return Err(FormatError::csv(name, "cannot read", e)),
            }
        }
    };
    let Some(header_line) = next(&mut record)? else {
        return Err(invalid(
            "empty file: expected a header `time_s,pitch_deg,yaw_deg,roll_deg`".into(),
        ));
    };
    let columns = header_columns(&record, &mut track.extra);
    check_required(&columns).map_err(|m| at(header_line, m))?;
    let has_shapes = columns.iter().any(|c| matches!(c, Column::Shapes(_)));
    let mut extra_text = vec![false; track.extra.len()];
    let has_gaze = columns
        .iter()
        .any(|c| matches!(c, Column::GazeYaw | Column::GazePitch));
    while let Some(line_no) = next(&mut record)? {
        let row = read_row(&record, &columns, &mut track.extra, &mut extra_text)
            .and_then(|row| check_time(row.time, track.times.last().copied()).map(|_| row))
            .map_err(|m| at(line_no, m))?;
        track.times.push(row.time);
        track.poses.push(row.pose);
        if has_shapes {
            track.weights.push(row.weights);
        }
        if has_gaze {
            track.gaze.push(row.gaze);
        }
    }
    if track.times.is_empty() {
        return Err(invalid("no samples after the header".into()));
    }
    set_aside_text_columns(&mut track, extra_text);
    Ok(track)
}

/// What each header field names; a field that names no canonical shape
/// becomes an extra column, appended to `extra`.
fn header_columns(header: &csv::StringRecord, extra: &mut Vec<(String, Vec<f32>)>) -> Vec<Column> {
    header
        .iter()
        .map(|c| {
            match c
                .trim_start_matches('\u{feff}')
                .to_ascii_lowercase()
                .as_str()
            {
                "time_s" | "time" => Column::Time,
                "pitch_deg" | "pitch" => Column::Pitch,
                "yaw_deg" | "yaw" => Column::Yaw,
                "roll_deg" | "roll" => Column::Roll,
                "gaze_yaw_deg" => Column::GazeYaw,
                "gaze_pitch_deg" => Column::GazePitch,
                _ => {
                    let mapped = shape_targets(c);
                    if mapped.is_empty() {
                        extra.push((c.to_string(), Vec::new()));
                        Column::Extra(extra.len() - 1)
                    } else {
                        Column::Shapes(mapped)
                    }
                }
            }
        })
        .collect()
}

/// The header's fault when it lacks one of the time and pose columns.
fn check_required(columns: &[Column]) -> Result<(), String> {
    type IsColumn = fn(&Column) -> bool;
    let required: [(IsColumn, &str); 4] = [
        (|c| matches!(c, Column::Time), "time_s"),
        (|c| matches!(c, Column::Pitch), "pitch_deg"),
        (|c| matches!(c, Column::Yaw), "yaw_deg"),
        (|c| matches!(c, Column::Roll), "roll_deg"),
    ];
    for (want, label) in required {
        if !columns.iter().any(want) {
            return Err(format!(
                "no `{label}` column (the header must name time_s,pitch_deg,yaw_deg,roll_deg)"
            ));
        }
    }
    Ok(())
}

/// One sample of the track, as a row gives it.
struct Row {
    time: f64,
    pose: Pose,
    weights: [f32; SHAPE_COUNT],
    gaze: (f32, f32),
}

/// The sample in `record`, or what is wrong with it. Extra columns take
/// their value (or, when it is no number, are marked in `extra_text`).
fn read_row(
    record: &csv::StringRecord,
    columns: &[Column],
    extra: &mut [(String, Vec<f32>)],
    extra_text: &mut [bool],
) -> Result<Row, String> {
    if record.len() != columns.len() {
        return Err(format!(
            "{} fields, the header has {}",
            record.len(),
            columns.len()
        ));
    }
    let mut row = Row {
        time: 0.0,
        pose: Pose::NEUTRAL,
        weights: [0f32; SHAPE_COUNT],
        gaze: (0.0, 0.0),
    };
    for (field, column) in record.iter().zip(columns) {
        if let Column::Extra(k) = column {
            // Any number, or the column is not a shape at all.
            match field.parse::<f32>() {
                Ok(v) if v.is_finite() => extra[*k].1.push(v),
                _ => extra_text[*k] = true,
            }
            continue;
        }
        let v: f64 = field
            .parse()
            .map_err(|_| format!("`{field}` is not a number"))?;
        if !v.is_finite() {
            return Err(format!("`{field}` is not a finite number"));
        }
        match column {
            Column::Time => row.time = v,
            Column::Pitch => row.pose.pitch = v as f32,
            Column::Yaw => row.pose.yaw = v as f32,
            Column::Roll => row.pose.roll = v as f32,
            Column::GazeYaw => row.gaze.0 = v as f32,
            Column::GazePitch => row.gaze.1 = v as f32,
            Column::Shapes(targets) => {
                for (s, gain) in targets {
                    row.weights[*s] += v as f32 * gain;
                }
            }
            Column::Extra(_) => {}
        }
    }
    Ok(row)
}

/// A sample time's fault: negative, past the length limit, or not after
/// the previous sample's.
fn check_time(time: f64, previous: Option<f64>) -> Result<(), String> {
    if time < 0.0 {
        return Err(format!("negative time {time}"));
    }
    if time > MAX_DURATION_S {
        return Err(format!(
            "time {time} s is past {MAX_DURATION_S} s (24 hours)"
        ));
    }
    if let Some(prev) = previous {
        if time <= prev {
            return Err(format!(
                "time {time} is not after the previous {prev} (times must increase)"
            ));
        }
    }
    Ok(())
}

/// Moves the extra columns that held anything but numbers (they name no
/// shape) from `track.extra` to `track.unknown_columns`.
fn set_aside_text_columns(track: &mut Track, extra_text: Vec<bool>) {
    let extra = std::mem::take(&mut track.extra);
    for ((name, values), text) in extra.into_iter().zip(extra_text) {
        if text {
            track.unknown_columns.push(name);
        } else {
            track.extra.push((name, values));
        }
    }
}

/// Writes a track CSV row by row (so an hour of frames is never held as
/// text): the pose columns, then the 46 shapes (canonical names) and the
/// gaze columns when asked for.
pub struct TrackCsvWriter<W: Write> {
    csv: csv::Writer<W>,
    weights: bool,
    gaze: bool,
    row: Vec<String>,
}

impl<W: Write> TrackCsvWriter<W> {
    /// Writes the header.
    pub fn new(w: W, weights: bool, gaze: bool) -> std::io::Result<Self> {
        let mut csv = csv::WriterBuilder::new().from_writer(w);
        let mut header = vec!["time_s", "pitch_deg", "yaw_deg", "roll_deg"];
        if weights {
            header.extend(SHAPE_NAMES);
        }
        if gaze {
            header.extend(["gaze_yaw_deg", "gaze_pitch_deg"]);
        }
        csv.write_record(&header)?;
        Ok(TrackCsvWriter {
            csv,
            weights,
            gaze,
            row: Vec::new(),
        })
    }

    /// One row: time 5 decimals, angles and weights 4, gaze 3. Weights and
    /// gaze are written when the header has them (zeros when `None`).
    pub fn row(
        &mut self,
        t: f64,
        p: &Pose,
        weights: Option<&[f32; SHAPE_COUNT]>,
        gaze: Option<(f32, f32)>,
    ) -> std::io::Result<()> {
        self.row.clear();
        self.row.push(format!("{t:.5}"));
        self.row
            .extend([p.pitch, p.yaw, p.roll].map(|v| format!("{v:.4}")));
        if self.weights {
            let zero = [0f32; SHAPE_COUNT];
            self.row
                .extend(weights.unwrap_or(&zero).iter().map(|v| format!("{v:.4}")));
        }
        if self.gaze {
            let (y, p) = gaze.unwrap_or((0.0, 0.0));
            self.row.extend([format!("{y:.3}"), format!("{p:.3}")]);
        }
        self.csv.write_record(&self.row)?;
        Ok(())
    }

    /// Flushes and gives the writer back.
    pub fn finish(self) -> std::io::Result<W> {
        self.csv
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))
    }
}

/// Writes a whole track (its weights and gaze columns when it has them).
pub fn write_track_csv(track: &Track, w: impl Write) -> std::io::Result<()> {
    let mut out = TrackCsvWriter::new(w, !track.weights.is_empty(), !track.gaze.is_empty())?;
    for (i, (t, p)) in track.times.iter().zip(&track.poses).enumerate() {
        out.row(*t, p, track.weights.get(i), track.gaze.get(i).copied())?;
    }
    out.finish().map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Result<Track, FormatError> {
        read_track_csv(s.as_bytes(), "test.csv")
    }

    #[test]
    fn columns_naming_no_canonical_shape_are_kept_by_name() {
        let t = read(
            "time_s,pitch_deg,yaw_deg,roll_deg,jawOpen,tongueCurl,note\n0,0,0,0,0.5,0.25,a\n1,0,0,0,1,0.75,b\n",
        )
        .unwrap();
        assert_eq!(t.extra, vec![("tongueCurl".to_string(), vec![0.25, 0.75])]);
        assert_eq!(t.unknown_columns, vec!["note".to_string()]);
        assert!((t.sample(0.5).extra[0] - 0.5).abs() < 1e-6);
        assert!((t.sample(0.5).weights[Shape::JawDrop] - 0.75).abs() < 1e-6);
    }

    #[test]
    fn reads_and_round_trips() {
        let t = read("time_s,pitch_deg,yaw_deg,roll_deg\n0.0,1.5,-3.25,0.5\n0.5,2,3,4\n").unwrap();
        assert_eq!(t.times, vec![0.0, 0.5]);
        assert_eq!(t.poses[0], Pose::new(1.5, -3.25, 0.5));
        let mut out = Vec::new();
        write_track_csv(&t, &mut out).unwrap();
        let back = read(std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn weight_columns_by_any_name() {
        let t = read(
            "time_s,yaw_deg,pitch_deg,roll_deg,JawDrop,eyeBlinkLeft,whatever\n0,0,0,0,0.5,1,3\n",
        )
        .unwrap();
        let jaw = Shape::JawDrop;
        let blink = Shape::BlinkL;
        assert_eq!(t.weights[0][jaw], 0.5);
        assert_eq!(t.weights[0][blink], 1.0);
        // A number column of another name is kept for a rig's own shape.
        assert_eq!(t.extra, vec![("whatever".to_string(), vec![3.0])]);
        assert!(t.unknown_columns.is_empty());
    }

    #[test]
    fn quoting_byte_order_mark_crlf_and_comments_read_the_same() {
        let plain = read("time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.5,2,3,4\n").unwrap();
        for text in [
            "\u{feff}time_s,pitch_deg,yaw_deg,roll_deg\n0,1,2,3\n0.5,2,3,4\n",
            "time_s,pitch_deg,yaw_deg,roll_deg\r\n0,1,2,3\r\n0.5,2,3,4\r\n",
            "\"time_s\",\"pitch_deg\",yaw_deg,roll_deg\n\"0\",1,2,3\n0.5,\"2\",3,4\n",
            "# a comment\ntime_s,pitch_deg,yaw_deg,roll_deg\n\n0,1,2,3\n# another\n0.5,2,3,4\n",
        ] {
            assert_eq!(read(text).unwrap(), plain, "{text:?}");
        }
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
        let e = read("time_s,pitch_deg,yaw_deg,roll_deg\n0,\"unterminated,0,0\n").unwrap_err();
        assert!(e.to_string().starts_with("test.csv: "), "{e}");
    }
}
