//! The `headmotion` binary: parses arguments and reports failures.

use clap::Parser;

fn main() {
    let cli = headmotion::cli::Cli::parse();
    headmotion::interrupt::install();
    if let Err(failure) = headmotion::cli::run(cli) {
        match &failure {
            headmotion::cli::Failure::BadInput(m) | headmotion::cli::Failure::Runtime(m) => {
                eprintln!("headmotion: error: {m}");
            }
            headmotion::cli::Failure::CompareFailed => {}
            headmotion::cli::Failure::Interrupted(m) => eprintln!("headmotion: {m}"),
        }
        std::process::exit(failure.exit_code());
    }
}
