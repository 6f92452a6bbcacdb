//! The `headmotion` binary: parses the arguments, runs the command, exits
//! with its code. A bad flag is one line on standard error and exit 2,
//! before any file is read.

mod cmd;

use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::Parser;
use cmd::exit::Failure;

/// A clap error as one line: `--flag value: why` where clap knows the flag
/// and the value, else its message without the usage block.
fn one_line(e: &clap::Error) -> String {
    let text = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    if let (Some(arg), Some(value)) = (
        text(ContextKind::InvalidArg),
        text(ContextKind::InvalidValue),
    ) {
        let flag = arg.split_whitespace().next().unwrap_or(&arg).to_string();
        let why = match (std::error::Error::source(e), e.get(ContextKind::ValidValue)) {
            (Some(source), _) => source.to_string(),
            (None, Some(ContextValue::Strings(valid))) => {
                format!("expected one of {}", valid.join(", "))
            }
            _ => "not a valid value".to_string(),
        };
        return format!("{flag} {value}: {why}");
    }
    let rendered = e.render().to_string();
    rendered
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
        .trim_start_matches("error: ")
        .to_string()
}

/// Mesa's Vulkan loader complains on standard error ("XDG_RUNTIME_DIR is
/// invalid or not set") when the variable names no folder, as under cron,
/// CI runners and containers. The program sets up its own private one then,
/// so its standard error holds only its own messages. Runs first, before any
/// thread exists (setting a variable is not thread-safe).
fn ensure_runtime_dir() {
    let usable = std::env::var_os("XDG_RUNTIME_DIR")
        .map(std::path::PathBuf::from)
        .is_some_and(|p| p.is_absolute() && p.is_dir());
    if usable {
        return;
    }
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let uid = std::fs::metadata("/proc/self").map_or(0, |m| m.uid());
    let dir = std::env::temp_dir().join(format!("headmotion-runtime-{uid}"));
    let made = std::fs::create_dir_all(&dir)
        .and_then(|_| std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)));
    if made.is_ok() {
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

/// Lavapipe (Mesa's software Vulkan) rasterises on one thread per core by
/// default, and its raster threads wait on the thread that shades the
/// vertices and bins the triangles, and on ours (the morph, the PNG
/// encoders). With one renderer two more threads than cores keep the cores
/// busier: on the 2-core development machine `render` of the 10 s clip at
/// 512² took 9.2–10.0 s against 10.9–12.8 s (three pairs), `bench` 1.07×
/// the frames/s at 512² (median of 10 pairs). Where `render` draws on two
/// devices, one's binning overlaps the other's rasterising and a thread a
/// core each does best (512²: 8.47–8.82 s against 8.74–8.97 s with two
/// more, three pairs; 1080p even). The frames are the same byte for byte
/// either way. A value the user set is kept; other drivers ignore the
/// variable. Runs before any thread exists, as `ensure_runtime_dir` does.
fn tune_lavapipe_threads(cli: &cmd::Cli) {
    if std::env::var_os("LP_NUM_THREADS").is_some() {
        return;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let spare = if cli.draws_on_several_devices(cores) {
        0
    } else {
        2
    };
    std::env::set_var("LP_NUM_THREADS", (cores + spare).to_string());
}

fn main() {
    ensure_runtime_dir();
    let cli = match cmd::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match e.kind() {
            ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            _ => {
                eprintln!("headmotion: error: {}", one_line(&e));
                std::process::exit(2);
            }
        },
    };
    tune_lavapipe_threads(&cli);
    cmd::interrupt::install();
    if let Err(failure) = cmd::run(cli) {
        match &failure {
            Failure::BadInput(m) | Failure::Runtime(m) => cmd::report::error(None, m),
            Failure::CompareFailed => {}
            // In JSON the render has said so in its `interrupted` event.
            Failure::Interrupted(_) if cmd::report::is_json() => {}
            Failure::Interrupted(m) => eprintln!("headmotion: {m}"),
        }
        std::process::exit(failure.exit_code());
    }
}
