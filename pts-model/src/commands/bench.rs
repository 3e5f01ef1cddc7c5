//! `pts bench [--json]`: the side-by-side timing report of [`crate::bench`].

use super::{print_stdout, to_json};
use crate::bench::{BenchOptions, run_bench};
use crate::cli::BenchArgs;
use crate::error::PtsError;

/// Run the report and print it (table, or one JSON object with `--json`).
pub fn run(args: &BenchArgs) -> Result<(), PtsError> {
    let mut options = BenchOptions::default();
    if let Some(seed) = args.seed {
        options.seed = seed;
    }
    let report = run_bench(&options).map_err(|e| PtsError::Bench(e.to_string()))?;
    if args.json {
        print_stdout(&to_json(&report))?;
    } else {
        print_stdout(&report.table())?;
    }
    Ok(())
}
