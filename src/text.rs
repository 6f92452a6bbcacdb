//! Line numbers for the CSV readers. The `csv` crate's line count lags by
//! one after CRLF line ends (a record's position there is the `\n` that
//! ends the line before), and error messages must name the line a person
//! sees in an editor. [`LineCounter`] wraps the reader, notes where every
//! newline is as bytes go by, and turns the reader's position after a
//! record into the line the record ends on (its only line, unless a quoted
//! field spans lines). It holds only the newlines of the bytes read ahead and not
//! yet asked about, so memory stays flat on files of any length.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::io::Read;
use std::rc::Rc;

#[derive(Default)]
struct Newlines {
    /// Byte offsets of newlines not yet passed, ascending.
    pending: VecDeque<u64>,
    /// Bytes read so far.
    read: u64,
    /// Newlines passed (lines before the current position).
    passed: u64,
}

/// A reader that notes newline offsets; see [`LineCounter::line_at`].
pub struct CountingReader<R> {
    inner: R,
    newlines: Rc<RefCell<Newlines>>,
}

impl<R: Read> Read for CountingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let mut nl = self.newlines.borrow_mut();
        let start = nl.read;
        for (i, b) in buf[..n].iter().enumerate() {
            if *b == b'\n' {
                nl.pending.push_back(start + i as u64);
            }
        }
        nl.read += n as u64;
        Ok(n)
    }
}

/// Turns byte offsets of the wrapped reader into 1-based line numbers.
pub struct LineCounter {
    newlines: Rc<RefCell<Newlines>>,
}

impl LineCounter {
    /// Wraps `reader`; read through the returned reader.
    pub fn wrap<R: Read>(reader: R) -> (CountingReader<R>, LineCounter) {
        let newlines = Rc::new(RefCell::new(Newlines::default()));
        (
            CountingReader {
                inner: reader,
                newlines: Rc::clone(&newlines),
            },
            LineCounter { newlines },
        )
    }

    /// The line on which a record ends, from the reader's position just
    /// after it (`csv::Reader::position` once the record is read: one past
    /// its terminating `\r` or `\n`, or the end of the input). Records must
    /// be asked about in order.
    pub fn line_ending_at(&self, end: u64) -> u64 {
        let last = end.saturating_sub(1);
        let mut nl = self.newlines.borrow_mut();
        while nl.pending.front().is_some_and(|&p| p < last) {
            nl.pending.pop_front();
            nl.passed += 1;
        }
        nl.passed + 1
    }

    /// The line the record just read by `csv` ends on.
    pub fn line_of<R: Read>(&self, csv: &csv::Reader<R>) -> u64 {
        self.line_ending_at(csv.position().byte())
    }
}

/// Reads the next record that is not empty (blank lines); its line number,
/// or `None` at the end.
pub fn next_record<R: Read>(
    csv: &mut csv::Reader<R>,
    lines: &LineCounter,
    record: &mut csv::StringRecord,
) -> Result<Option<u64>, csv::Error> {
    while csv.read_record(record)? {
        if !record.iter().all(str::is_empty) {
            return Ok(Some(lines.line_of(csv)));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_follow_lf_crlf_blank_lines_and_quoted_newlines() {
        for (text, want) in [
            ("a,b\n0,0\n1\n", vec![1, 2, 3]),
            ("a,b\r\n0,0\r\n1\r\n", vec![1, 2, 3]),
            ("# c\na,b\n\n0,0\n# x\n1\n", vec![1, 2, 4, 5, 6]),
            ("a,b\r\n\r\n0,0\r\n", vec![1, 3]),
            ("a,\"b\nc\"\n1,2\n", vec![2, 3]),
            ("a,b\n1,2", vec![1, 2]),
        ] {
            let (reader, lines) = LineCounter::wrap(text.as_bytes());
            let mut csv = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .buffer_capacity(4)
                .from_reader(reader);
            let mut got = Vec::new();
            let mut record = csv::StringRecord::new();
            while csv.read_record(&mut record).unwrap() {
                got.push(lines.line_of(&csv));
            }
            assert_eq!(got, want, "{text:?}");
        }
    }
}
