//! `mbs-bench scaling [--json] [--no-compile] [--max-compile-bytes N] [--plot PATH | --no-plot]`: the scaling report
//! (table, growth exponents, log–log PNG; with `--json` the JSON goes to stdout, the table to
//! stderr). Run it as
//! `cargo run --release -p mbs-bench --features full-scaling -- scaling`.

use std::path::PathBuf;
use std::process::ExitCode;

use mbs_bench::scaling::{ScalingOptions, run_scaling};

const USAGE: &str = "usage: mbs-bench scaling [--json] [--no-compile] [--max-compile-bytes N] [--plot PATH | --no-plot]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) != Some("scaling") {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    }
    let mut json = false;
    let mut options = ScalingOptions::default();
    let mut plot = Some(PathBuf::from("docs/scaling.png"));
    let mut rest = args[1..].iter();
    while let Some(arg) = rest.next() {
        match arg.as_str() {
            "--json" => json = true,
            "--no-compile" => options.compile = false,
            "--no-plot" => plot = None,
            "--max-compile-bytes" => match rest.next().and_then(|v| v.parse().ok()) {
                Some(bytes) => options.max_compile_bytes = bytes,
                None => {
                    eprintln!("{USAGE}");
                    return ExitCode::from(2);
                }
            },
            "--plot" => match rest.next() {
                Some(path) => plot = Some(PathBuf::from(path)),
                None => {
                    eprintln!("{USAGE}");
                    return ExitCode::from(2);
                }
            },
            _ => {
                eprintln!("unknown argument `{arg}`\n{USAGE}");
                return ExitCode::from(2);
            }
        }
    }
    let report = run_scaling(&options, &mut |line| eprintln!("[scaling] {line}"));
    if json {
        match serde_json::to_string_pretty(&report) {
            Ok(text) => {
                println!("{text}");
                eprint!("{}", report.table());
            }
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    } else {
        print!("{}", report.table());
    }
    if let Some(path) = plot {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            let _ = std::fs::create_dir_all(dir);
        }
        match mbs_bench::plot::plot_scaling(&report, &path) {
            Ok(()) => eprintln!("[scaling] plot written to {}", path.display()),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
