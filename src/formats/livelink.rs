//! Live Link Face CSV, as the iPhone app records it: `Timecode` as
//! `HH:MM:SS:FF.fff`, `BlendShapeCount`, the 52 ARKit curves (0..1) and the
//! head angles `HeadYaw`, `HeadPitch`, `HeadRoll` in radians. The angles are
//! ARKit's face-anchor angles, whose axes are ours (docs/DESIGN.md,
//! Conventions: x toward the subject's left, y up, z out of the face), so
//! they are taken as (pitch, yaw, roll) in the project's convention. The
//! curves become canonical weights through the ARKit name map.

use super::{check_increasing, FormatError, Motion};
use crate::motion::Pose;
use crate::shapes::SHAPE_COUNT;
use crate::shapes::{arkit_targets, Shape};
use crate::text::LineCounter;
use std::io::Read;

/// One Live Link Face take: the head motion and the face weights per row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LiveLinkTake {
    pub motion: Motion,
    /// Canonical weights per row from the ARKit curves (clamped to 0..1).
    pub weights: Vec<[f32; SHAPE_COUNT]>,
}

/// Reads a Live Link Face CSV (quoted fields, a byte-order mark and CRLF
/// line ends are accepted).
pub fn read_livelink(reader: impl Read, name: &str) -> Result<LiveLinkTake, FormatError> {
    let err = |message: String| FormatError::new(name, message);
    let (reader, lines) = LineCounter::wrap(reader);
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(reader);
    let header: Vec<String> = csv
        .headers()
        .map_err(|e| FormatError::csv(name, "cannot read the header", e))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.iter().all(|h| h.is_empty()) {
        return Err(err("empty file".into()));
    }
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
    let curves: Vec<(usize, Vec<(Shape, f32)>)> = header
        .iter()
        .enumerate()
        .map(|(i, h)| (i, arkit_targets(h).collect::<Vec<_>>()))
        .filter(|(_, t)| !t.is_empty())
        .collect();
    let mut stamps: Vec<f64> = Vec::new();
    let mut frame_parts: Vec<f64> = Vec::new();
    let mut rotations = Vec::new();
    let mut jaw = Vec::new();
    let mut weights = Vec::new();
    let mut record = csv::StringRecord::new();
    while let Some(line) = crate::text::next_record(&mut csv, &lines, &mut record)
        .map_err(|e| FormatError::csv(name, "cannot read", e))?
    {
        let num = |c: usize, what: &str| -> Result<f32, FormatError> {
            record
                .get(c)
                .and_then(|s| s.parse::<f32>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(format!("line {line}: {what} is not a finite number")))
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
        let mut w = [0f32; SHAPE_COUNT];
        for (c, targets) in &curves {
            let v = num(*c, &header[*c])?;
            for (s, gain) in targets {
                w[*s] += v * gain;
            }
        }
        weights.push(w.map(|v| v.clamp(0.0, 1.0)));
        if let Some(tc) = timecode {
            let s = record.get(tc).unwrap_or("");
            let (seconds, ff) = parse_timecode(s)
                .map_err(|why| err(format!("line {line}: Timecode `{s}`: {why}")))?;
            stamps.push(seconds);
            frame_parts.push(ff);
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
    Ok(LiveLinkTake {
        motion: Motion {
            times,
            rotations,
            jaw: jaw_col.map(|_| jaw),
        },
        weights,
    })
}

/// `HH:MM:SS:FF[.fff]` as (whole seconds of the day, frame with its
/// sub-frame fraction); hours 0..23, minutes and seconds 0..59, frames
/// 0..119 (Live Link Face records up to 60 frames/s; 120 leaves room).
fn parse_timecode(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(':').collect();
    let [h, m, sec, ff] = parts.as_slice() else {
        return Err("not HH:MM:SS:FF".into());
    };
    let whole = |p: &str, what: &str, limit: u32| -> Result<f64, String> {
        match p.parse::<u32>() {
            Ok(v) if v < limit => Ok(v as f64),
            Ok(v) => Err(format!("{what} {v} out of 0..{}", limit - 1)),
            Err(_) => Err(format!("{what} `{p}` is not a whole number")),
        }
    };
    let seconds = whole(h, "hours", 24)? * 3600.0
        + whole(m, "minutes", 60)? * 60.0
        + whole(sec, "seconds", 60)?;
    let frame = match ff.parse::<f64>() {
        Ok(f) if f.is_finite() && (0.0..120.0).contains(&f) => f,
        Ok(f) => return Err(format!("frame {f} out of 0..119")),
        Err(_) => return Err(format!("frame `{ff}` is not a number")),
    };
    Ok((seconds, frame))
}

#[cfg(test)]
mod tests {
    #[test]
    fn timecodes_out_of_range_are_named() {
        use super::parse_timecode;
        assert_eq!(parse_timecode("10:00:01:12.5"), Ok((36001.0, 12.5)));
        for (bad, why) in [
            ("99:99:99:99.999", "hours 99 out of 0..23"),
            ("10:60:00:00", "minutes 60"),
            ("10:00:75:00", "seconds 75"),
            ("10:00:00:-1", "frame -1"),
            ("10:00:00:NaN", "frame NaN"),
            ("10:00:00", "not HH:MM:SS:FF"),
            ("1.5:00:00:00", "hours `1.5`"),
        ] {
            let e = parse_timecode(bad).unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
        let e = super::read_livelink(
            "Timecode,HeadYaw,HeadPitch,HeadRoll\n99:99:99:99.999,0,0,0\n".as_bytes(),
            "t.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("t.csv") && e.contains("line 2") && e.contains("hours 99"),
            "{e}"
        );
    }

    use super::*;

    const TAKE: &str = "Timecode,BlendShapeCount,JawOpen,EyeBlinkLeft,HeadYaw,HeadPitch,HeadRoll\n\
        00:00:01:00.000,52,0.5,1,0.1,0,0\n\
        00:00:01:01.000,52,0.25,0,0.2,0,0\n";

    #[test]
    fn reads_angles_curves_and_timecodes() {
        let take = read_livelink(TAKE.as_bytes(), "take.csv").unwrap();
        assert_eq!(take.motion.times.len(), 2);
        assert!(take.motion.times[1] > 0.0);
        let yaw = Pose::from_quat(take.motion.rotations[1]).yaw;
        assert!((yaw - 0.2f32.to_degrees()).abs() < 1e-3, "{yaw}");
        assert_eq!(take.motion.jaw.as_deref(), Some(&[0.5, 0.25][..]));
        let blink = Shape::BlinkL;
        assert_eq!(take.weights[0][blink], 1.0);
    }

    #[test]
    fn quoting_byte_order_mark_and_crlf_read_the_same() {
        let plain = read_livelink(TAKE.as_bytes(), "take.csv").unwrap();
        let crlf = TAKE.replace('\n', "\r\n");
        let bom = format!("\u{feff}{crlf}");
        let quoted = TAKE.replace("0.1,", "\"0.1\",");
        for text in [crlf, bom, quoted] {
            assert_eq!(read_livelink(text.as_bytes(), "take.csv").unwrap(), plain);
        }
    }

    #[test]
    fn bad_rows_name_the_line() {
        let e = read_livelink(TAKE.replace("0.25", "x").as_bytes(), "take.csv").unwrap_err();
        assert!(
            e.to_string().contains("line 3") && e.to_string().contains("JawOpen"),
            "{e}"
        );
        let e = read_livelink("a,b\n1,2\n".as_bytes(), "take.csv").unwrap_err();
        assert!(e.to_string().contains("HeadYaw"), "{e}");
    }

    #[test]
    fn livelink_angles_are_radians_and_timecodes_give_the_rate() {
        let text = "Timecode,BlendshapeCount,JawOpen,HeadYaw,HeadPitch,HeadRoll\n\
                    10:00:00:58.000,61,0.5,0.1,0.2,0.0\n\
                    10:00:00:59.000,61,0.25,0.1,0.2,0.0\n\
                    10:00:01:00.000,61,0.0,0.1,0.2,0.0\n";
        let m = read_livelink(text.as_bytes(), "t.csv").unwrap().motion;
        assert!((m.times[2] - 2.0 / 60.0).abs() < 1e-9);
        let p = Pose::from_quat(m.rotations[0]);
        assert!((p.yaw - 0.1f32.to_degrees()).abs() < 1e-3);
        assert!((p.pitch - 0.2f32.to_degrees()).abs() < 1e-3);
        assert_eq!(m.jaw.unwrap(), vec![0.5, 0.25, 0.0]);
        let e = read_livelink("Timecode,HeadYaw\n".as_bytes(), "t.csv").unwrap_err();
        assert!(e.to_string().contains("without HeadYaw"));
        let e = read_livelink(
            "Timecode,HeadYaw,HeadPitch,HeadRoll\n10:00:00:01.0,nan,0,0\n".as_bytes(),
            "t.csv",
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 2: HeadYaw"), "{e}");
    }
}
