//! The `pts bench` report as a bench target too (`cargo run --release -p pts-model -- bench`
//! is the same report): `cargo bench -p pts-model --bench report [-- --json]`.

use std::process::ExitCode;

use pts_model::bench::{BenchOptions, run_bench};

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`; only `--json` matters here.
    let json = std::env::args().any(|a| a == "--json");
    match run_bench(&BenchOptions::default()) {
        Ok(report) => {
            if json {
                match serde_json::to_string_pretty(&report) {
                    Ok(text) => println!("{text}"),
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::FAILURE;
                    }
                }
            } else {
                print!("{}", report.table());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
