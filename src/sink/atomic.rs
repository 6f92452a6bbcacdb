//! Atomic file output: every file the program writes goes through a
//! temporary name in the same folder and a rename, so a file under its final
//! name is always complete, and a failure leaves no partial file behind.
//! A target that exists and is not a regular file (`/dev/null`, a named
//! pipe, a terminal) is written in place: renaming over it would replace
//! the device with a file, which for `-o /dev/null` run as root breaks
//! every later program that reads or writes `/dev/null`.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The temporary name `path` is written under: `path.partial`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    PathBuf::from(tmp)
}

/// Writes `bytes` to `path` through a temporary file in the same folder
/// and a rename, so readers never see a partial file under `path`; the
/// data reaches the disk before the rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes `path` through a temporary file and a rename like
/// [`write_atomic`], with the content produced by `write` into a buffered
/// writer (for outputs too large to hold in memory).
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    write_renamed_with(path, true, write)
}

/// Writes `bytes` to `path` through a temporary file and a rename, without
/// waiting for the disk: for the many files of a frame sequence, whose
/// folder is flushed once at the end by [`sync_folder`]. If the program
/// stops at any point, a file under its final name is complete; only a
/// crash of the whole machine before the flush can leave one empty or
/// short (which `--resume` checks for).
pub fn write_renamed(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_renamed_with(path, false, |w| w.write_all(bytes))
}

fn write_renamed_with(
    path: &Path,
    sync: bool,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let io = |source| WriteError {
        path: path.to_path_buf(),
        source,
    };
    let special = is_special(path);
    let tmp = partial_path(path);
    let file = if special {
        std::fs::OpenOptions::new().write(true).open(path)
    } else {
        std::fs::File::create(&tmp)
    };
    let result = file.and_then(|f| {
        let mut w = std::io::BufWriter::new(f);
        write(&mut w)?;
        w.flush()?;
        if sync && !special {
            w.get_ref().sync_data()?;
        }
        Ok(())
    });
    if special {
        return result.map_err(io);
    }
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Whether `path` exists and is neither a regular file nor a folder: a
/// device or a named pipe, which is written in place rather than replaced.
fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Makes everything written into `dir` durable: on Linux one `syncfs` of
/// its file system (a single journal commit for a whole frame sequence,
/// where a sync per file cost a tenth of the CPU time of a 512×512
/// render); elsewhere a sync of the folder itself.
pub fn sync_folder(dir: &Path) -> Result<(), WriteError> {
    let io = |source| WriteError {
        path: dir.to_path_buf(),
        source,
    };
    let folder = std::fs::File::open(dir).map_err(io)?;
    #[cfg(target_os = "linux")]
    return rustix::fs::syncfs(&folder).map_err(|e| io(e.into()));
    #[cfg(not(target_os = "linux"))]
    folder.sync_all().map_err(io)
}

/// Writes `bytes` to `path` atomically, or to standard output for `-`. A
/// reader of standard output that stopped early (`| head`) is not an error.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_output_with(path, |w| w.write_all(bytes))
}

/// [`write_atomic_with`], or the same content to standard output for `-`.
pub fn write_output_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    if path.as_os_str() != "-" {
        return write_atomic_with(path, write);
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match write(&mut out).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.map_err(|source| WriteError {
            path: PathBuf::from("standard output"),
            source,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_neither_file_nor_partial() {
        let dir = std::env::temp_dir().join(format!("headmotion-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        let e = write_atomic_with(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("out.txt") && e.to_string().contains("disk on fire"));
        assert!(!path.exists() && !partial_path(&path).exists());
        write_atomic(&path, b"whole").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"whole");
        assert!(!partial_path(&path).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place_not_replaced() {
        let null = Path::new("/dev/null");
        if !is_special(null) {
            eprintln!("skipped: /dev/null is not a device on this machine");
            return;
        }
        let before = std::fs::metadata(null).unwrap();
        write_atomic(null, b"discarded").unwrap();
        write_renamed(null, b"discarded").unwrap();
        let after = std::fs::metadata(null).unwrap();
        assert!(
            is_special(null),
            "writing /dev/null replaced it with a file"
        );
        use std::os::unix::fs::MetadataExt;
        assert_eq!(before.ino(), after.ino(), "/dev/null is a new inode");
        assert!(!partial_path(null).exists());
    }
}
