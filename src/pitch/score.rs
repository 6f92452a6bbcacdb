//! Scores of a pitch track against a reference (the Keele database's
//! laryngograph F0): gross pitch error, voicing decision error and F0 frame
//! error, counted over frames; and the reader of reference files.

/// Pitch-tracking scores against a reference, counted over frames.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PitchScores {
    /// Frames scored (reference not uncertain).
    pub frames: usize,
    /// Voiced in both.
    pub both_voiced: usize,
    /// Of those, |f − f_ref| / f_ref > 20 %.
    pub gross_errors: usize,
    /// Voiced/unvoiced disagreements.
    pub voicing_errors: usize,
    /// Of those, voiced in the reference only.
    pub missed_voicing: usize,
}

impl PitchScores {
    pub fn add(&mut self, o: &PitchScores) {
        self.frames += o.frames;
        self.both_voiced += o.both_voiced;
        self.gross_errors += o.gross_errors;
        self.voicing_errors += o.voicing_errors;
        self.missed_voicing += o.missed_voicing;
    }
    /// Gross pitch error, %.
    pub fn gpe(&self) -> f64 {
        100.0 * self.gross_errors as f64 / self.both_voiced.max(1) as f64
    }
    /// Voicing decision error, %.
    pub fn vde(&self) -> f64 {
        100.0 * self.voicing_errors as f64 / self.frames.max(1) as f64
    }
    /// Voicing misses (reference voiced, estimate not), % of frames.
    pub fn missed_pct(&self) -> f64 {
        100.0 * self.missed_voicing as f64 / self.frames.max(1) as f64
    }
    /// F0 frame error, %.
    pub fn ffe(&self) -> f64 {
        100.0 * (self.voicing_errors + self.gross_errors) as f64 / self.frames.max(1) as f64
    }
}

/// Scores `f0` (frames at `frame_rate`) against reference `(time_s, f0_hz)`
/// rows: f0 > 0 voiced, 0 unvoiced, negative uncertain (skipped). Each
/// reference time takes the nearest frame.
pub fn score(f0: &[f32], frame_rate: f64, reference: &[(f64, f64)]) -> PitchScores {
    let mut s = PitchScores::default();
    for &(t, f_ref) in reference {
        if f_ref < 0.0 {
            continue;
        }
        let j = (t * frame_rate).round();
        let est = if j >= 0.0 && (j as usize) < f0.len() {
            f0[j as usize] as f64
        } else {
            0.0
        };
        s.frames += 1;
        let (rv, ev) = (f_ref > 0.0, est > 0.0);
        if rv != ev {
            s.voicing_errors += 1;
            s.missed_voicing += rv as usize;
        } else if rv {
            s.both_voiced += 1;
            if ((est - f_ref) / f_ref).abs() > 0.2 {
                s.gross_errors += 1;
            }
        }
    }
    s
}

/// A reference F0 file that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name}: {message}")]
pub struct ReferenceError {
    pub name: String,
    pub message: String,
}

/// [`read_reference`] of the file at `path` (errors name the path).
pub fn read_reference_file(path: &std::path::Path) -> Result<Vec<(f64, f64)>, ReferenceError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| ReferenceError {
        name: name.clone(),
        message: format!("cannot read: {e}"),
    })?;
    read_reference(std::io::BufReader::new(file), &name)
}

/// Reads a reference F0 CSV: a header, then `time_s,f0_hz` rows (f0 > 0
/// voiced, 0 unvoiced, negative uncertain); quoted fields, a byte-order mark
/// and CRLF line ends are accepted.
pub fn read_reference(
    reader: impl std::io::Read,
    name: &str,
) -> Result<Vec<(f64, f64)>, ReferenceError> {
    let err = |message: String| ReferenceError {
        name: name.to_string(),
        message,
    };
    let (reader, lines) = crate::text::LineCounter::wrap(reader);
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(reader);
    let mut rows = Vec::new();
    let mut record = csv::StringRecord::new();
    while let Some(line) = crate::text::next_record(&mut csv, &lines, &mut record)
        .map_err(|e| err(format!("cannot read: {e}")))?
    {
        let number = |i: usize| {
            record
                .get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
        };
        match (number(0), number(1)) {
            (Some(t), Some(f)) => rows.push((t, f)),
            _ => return Err(err(format!("line {line}: expected time_s,f0_hz numbers"))),
        }
    }
    Ok(rows)
}
