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

fn main() {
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
    headmotion::interrupt::install();
    if let Err(failure) = cmd::run(cli) {
        match &failure {
            Failure::BadInput(m) | Failure::Runtime(m) => eprintln!("headmotion: error: {m}"),
            Failure::CompareFailed => {}
            Failure::Interrupted(m) => eprintln!("headmotion: {m}"),
        }
        std::process::exit(failure.exit_code());
    }
}
