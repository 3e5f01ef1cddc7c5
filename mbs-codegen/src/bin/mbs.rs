//! `mbs`: check a spec, print the generated code, or its statistics.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Multibody spec tool.
#[derive(Debug, Parser)]
#[command(name = "mbs", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check a spec and report every problem with file:line:col.
    Check {
        /// The spec file (TOML).
        spec: PathBuf,
    },
    /// Print the formatted generated Rust code of a spec.
    Emit {
        /// The spec file (TOML).
        spec: PathBuf,
        /// Name of the user type (default: the model name in upper camel case).
        #[arg(long)]
        type_name: Option<String>,
    },
    /// Print, per generated function, the operation counts before and after CSE and the
    /// emitted line count.
    Stats {
        /// The spec file (TOML).
        spec: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { spec } => check(&spec),
        Command::Emit { spec, type_name } => emit(&spec, type_name.as_deref()),
        Command::Stats { spec } => stats(&spec),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}

/// `mbs check`: load and validate.
fn check(spec: &Path) -> Result<(), String> {
    let model = mbs_spec::load(spec).map_err(|d| d.render(false))?;
    println!(
        "{}: ok (f^b = {}, q = {}, f = {})",
        spec.display(),
        model.open_dofs(),
        model.constraint_count(),
        model.minimal_dofs()
    );
    Ok(())
}

fn generate(spec: &Path, type_name: Option<&str>) -> Result<mbs_codegen::GeneratedCode, String> {
    let model = mbs_spec::load(spec).map_err(|d| d.render(false))?;
    let type_name = type_name.map_or_else(|| mbs_codegen::upper_camel_case(&model.name), str::to_owned);
    mbs_codegen::generate(&model, &type_name).map_err(|e| format!("{}: {e}", spec.display()))
}

/// `mbs emit`: the formatted code on stdout.
fn emit(spec: &Path, type_name: Option<&str>) -> Result<(), String> {
    let code = generate(spec, type_name)?;
    print!("{}", code.source);
    Ok(())
}

/// `mbs stats`: a table of operation counts and line counts per function.
fn stats(spec: &Path) -> Result<(), String> {
    let started = std::time::Instant::now();
    let code = generate(spec, None)?;
    let elapsed = started.elapsed();
    println!(
        "{:<20} {:>28} {:>28} {:>7}",
        "function", "before CSE (+ * / sqrt trig other)", "after CSE", "lines"
    );
    let counts = |c: &mbs_codegen::symbolic::OpCounts| {
        format!(
            "{} {} {} {} {} {}",
            c.add, c.mul, c.div, c.sqrt, c.trig, c.other
        )
    };
    for f in &code.functions {
        println!(
            "{:<20} {:>28} {:>28} {:>7}",
            f.name,
            counts(&f.before),
            counts(&f.after),
            f.lines
        );
    }
    println!(
        "total emitted lines {}; generated in {:.3} s",
        code.source.lines().count(),
        elapsed.as_secs_f64()
    );
    Ok(())
}
