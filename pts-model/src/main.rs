//! `pts`: simulate and analyse the PTS cabin model. Exit codes: 0 success, 1 a failed run
//! (solver, I/O, a full disk), 2 a usage error (malformed option, unknown or invalid
//! parameter), 141 when the reader of standard output closed it (nothing is printed then).

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;
use pts_model::PtsError;
use pts_model::cli::Cli;

fn main() -> ExitCode {
    // clap prints usage errors and exits with 2 itself (0 for --help and --version).
    let cli = Cli::parse();
    match pts_model::commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(PtsError::BrokenPipe) => ExitCode::from(PtsError::BrokenPipe.exit_code()),
        Err(e) => {
            // Not `eprintln!`, which panics if stderr cannot be written either.
            let _ = writeln!(std::io::stderr(), "error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
