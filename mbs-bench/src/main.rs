//! `mbs-bench scaling [--json] [--no-compile] [--no-peers] [--max-links N] [--max-compile-bytes N]
//! [--plot PATH | --no-plot]`: the scaling report
//! (table, growth exponents, log–log PNG; with `--json` the JSON goes to stdout, the table to
//! stderr). Run it as
//! `cargo run --release -p mbs-bench --features full-scaling -- scaling`.
//!
//! `mbs-bench pydy [--links N] [--generator cython|lambdify] [--json]`: PyDy's n-link
//! pendulum on a cart against ours (identity at 1e-10, then one right-hand side of each,
//! timed side by side; n = 20 needs `--features full-scaling`).

use std::path::PathBuf;
use std::process::ExitCode;

use mbs_bench::scaling::{ScalingOptions, run_scaling};

const USAGE: &str = "usage: mbs-bench scaling [--json] [--no-compile] [--no-peers] [--max-links N] \
                     [--max-compile-bytes N] [--plot PATH | --no-plot]\n\
  --json               the report as JSON on stdout (the tables go to stderr)\n\
  --no-compile         skip the compile-time measurement (one release build per member)\n\
  --no-peers           skip Pinocchio and MuJoCo (otherwise their absence is an error;\n\
                       they come from `python3 -m pip install -r .ci/requirements.txt`)\n\
  --max-links N        measure only the members with at most N links (default: all)\n\
  --max-compile-bytes  largest generated source whose compile time is measured\n\
  --plot PATH          where the log–log PNG goes (default docs/scaling.png)";

const PYDY_USAGE: &str = "usage: mbs-bench pydy [--links N] [--generator cython|lambdify] [--ours-only [--compile]] [--json]\n\
  --links N      links of the pendulum on a cart (default 20; compiled sizes: 3, and 10 and 20\n\
                 with --features full-scaling)\n\
  --generator G  PyDy's right-hand side generator (default cython)\n\
  --ours-only    our side only, PyDy not run (its derivation does not finish at n = 20):\n\
                 the generated model against the generic solver, and their timings\n\
  --compile      with --ours-only: also the release compile time of the generated crate\n\
  --json         the report as JSON on stdout (the table goes to stderr)";

fn pydy(args: &[String]) -> ExitCode {
    let (mut links, mut generator, mut json) = (20usize, "cython".to_owned(), false);
    let (mut ours_only, mut compile) = (false, false);
    let mut rest = args.iter();
    while let Some(arg) = rest.next() {
        match (arg.as_str(), rest.clone().next()) {
            ("--json", _) => json = true,
            ("--ours-only", _) => ours_only = true,
            ("--compile", _) => compile = true,
            ("--help" | "-h", _) => {
                println!("{PYDY_USAGE}");
                return ExitCode::SUCCESS;
            }
            ("--links", Some(v)) if v.parse::<usize>().is_ok_and(|n| n >= 1) => {
                links = v.parse().unwrap_or(20);
                rest.next();
            }
            ("--generator", Some(v)) if v == "cython" || v == "lambdify" => {
                generator = v.clone();
                rest.next();
            }
            _ => {
                eprintln!("unknown or incomplete argument `{arg}`\n{PYDY_USAGE}");
                return ExitCode::from(2);
            }
        }
    }
    if compile && !ours_only {
        eprintln!("--compile goes with --ours-only\n{PYDY_USAGE}");
        return ExitCode::from(2);
    }
    if ours_only {
        let root = std::env::temp_dir().join("mbs-bench-compile");
        let report = match mbs_bench::pydy::run_ours_report(
            links,
            15,
            std::time::Duration::from_millis(20),
            compile.then_some(root.as_path()),
            &mut |line| eprintln!("[pydy] {line}"),
        ) {
            Ok(report) => report,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        };
        return print_report(&report, &report.table(), json);
    }
    let dir = std::env::temp_dir().join("mbs-bench-pydy");
    let report = match mbs_bench::pydy::run_pydy_report(
        links,
        &generator,
        15,
        std::time::Duration::from_millis(20),
        &dir,
        &mut |line| eprintln!("[pydy] {line}"),
    ) {
        Ok(report) => report,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    print_report(&report, &report.table(), json)
}

/// The report as JSON on stdout and its table on stderr (`json`), or the table on stdout.
fn print_report(report: &impl serde::Serialize, table: &str, json: bool) -> ExitCode {
    if json {
        match serde_json::to_string_pretty(report) {
            Ok(text) => println!("{text}"),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
        eprint!("{table}");
    } else {
        print!("{table}");
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("scaling") => {}
        Some("pydy") => return pydy(&args[1..]),
        _ => {
            eprintln!("{USAGE}\n{PYDY_USAGE}");
            return ExitCode::from(2);
        }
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
            "--no-peers" => options.peers = false,
            "--help" | "-h" => {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            "--max-links" => match rest.next().and_then(|v| v.parse().ok()) {
                Some(n) => options.max_links = n,
                None => {
                    eprintln!("{USAGE}");
                    return ExitCode::from(2);
                }
            },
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
    let report = match run_scaling(&options, &mut |line| eprintln!("[scaling] {line}")) {
        Ok(report) => report,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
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
