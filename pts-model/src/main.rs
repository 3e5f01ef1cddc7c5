//! `pts`: simulate and analyse the PTS cabin model. Exit codes: 0 success, 1 a failed run,
//! 2 a usage error (malformed option, unknown parameter).

use std::process::ExitCode;

use clap::Parser;
use pts_model::cli::Cli;

fn main() -> ExitCode {
    // clap prints usage errors and exits with 2 itself (0 for --help and --version).
    let cli = Cli::parse();
    match pts_model::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
