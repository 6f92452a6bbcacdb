//! Everything the commands say on standard error besides progress bars:
//! warnings, notes and errors, in one place so that the format follows the
//! run's mode. In text mode each is one `headmotion: warning: …` line; with
//! `--progress json` each is one JSON event (`{"event": "warning", …}`), so
//! that every line a pipeline reads parses. A message is said once per run
//! however many inputs raise it, and `-q` silences the notes (warnings that
//! do not change what is made, like shapes a rig lacks).
//!
//! The mode is set once, by the command, before any work starts.

use serde_json::{json, Value};
use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static JSON: AtomicBool = AtomicBool::new(false);
static QUIET: AtomicBool = AtomicBool::new(false);
static SAID: Mutex<Option<HashSet<String>>> = Mutex::new(None);

/// Events as JSON lines instead of text.
pub fn set_json(on: bool) {
    JSON.store(on, Ordering::Relaxed);
}

/// Notes silenced.
pub fn set_quiet(on: bool) {
    QUIET.store(on, Ordering::Relaxed);
}

pub fn is_json() -> bool {
    JSON.load(Ordering::Relaxed)
}

/// Writes one JSON event line, with the input it concerns.
pub fn event(mut v: Value, file: Option<&str>) {
    if let Some(f) = file {
        v["file"] = f.into();
    }
    eprintln!("{v}");
}

/// True the first time `key` is seen in this run.
fn first_time(key: String) -> bool {
    let mut said = SAID.lock().unwrap_or_else(|p| p.into_inner());
    said.get_or_insert_with(HashSet::new).insert(key)
}

fn say(kind: &str, file: Option<&str>, message: &str) {
    if !first_time(format!("{kind}\0{}\0{message}", file.unwrap_or(""))) {
        return;
    }
    if is_json() {
        event(json!({"event": "warning", "message": message}), file);
    } else {
        match file {
            Some(f) => eprintln!("headmotion: warning: {f}: {message}"),
            None => eprintln!("headmotion: warning: {message}"),
        }
    }
}

/// A warning: something the user asked for is not done as asked, or the
/// input is suspect. Said even with `-q`.
pub fn warn(file: Option<&str>, message: &str) {
    say("warning", file, message);
}

/// A note: a warning that changes nothing made (silenced by `-q`).
pub fn note(file: Option<&str>, message: &str) {
    if !QUIET.load(Ordering::Relaxed) {
        say("note", file, message);
    }
}

/// An error line (one per failure).
pub fn error(file: Option<&str>, message: &str) {
    if is_json() {
        event(json!({"event": "error", "message": message}), file);
    } else {
        eprintln!("headmotion: error: {message}");
    }
}

/// A list for one line: the first `shown` items, then how many more.
pub fn first_of(items: &[String], shown: usize) -> String {
    if items.len() <= shown {
        return items.join(", ");
    }
    format!(
        "{} and {} more",
        items[..shown].join(", "),
        items.len() - shown
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_lists_are_cut_with_a_count() {
        let items: Vec<String> = (0..2000).map(|k| format!("take_{k:04}.wav")).collect();
        let line = first_of(&items, 5);
        assert_eq!(
            line,
            "take_0000.wav, take_0001.wav, take_0002.wav, take_0003.wav, take_0004.wav and 1995 more"
        );
        assert_eq!(first_of(&items[..2], 5), "take_0000.wav, take_0001.wav");
    }

    #[test]
    fn a_message_is_said_once() {
        assert!(first_time("x\0a".into()));
        assert!(!first_time("x\0a".into()));
        assert!(first_time("x\0b".into()));
    }
}
