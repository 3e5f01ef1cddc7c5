//! The subcommands of `pts`, one per file, and the model construction they share.

mod bench;
mod control;
mod control_ride;
mod equilibrium;
pub mod fmu;
mod modes;
mod ride;
mod simulate;
mod spatial;
mod work_precision;

use std::io::Write;

use mbs_runtime::Multibody;

use crate::cli::{Cli, Command, ModelArgs};
use crate::error::PtsError;
use crate::model::Pts2dModel;
use crate::solver::{Solver, apply_settings, generated_model, generic_model};

/// Run the parsed command line, printing to stdout (results) and stderr (progress).
pub fn run(cli: Cli) -> Result<(), PtsError> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Equilibrium(args) => equilibrium::run(&args),
        Command::Modes(args) => modes::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Control(args) => control::run(&args),
        Command::Ride(args) => ride::run(&args),
        Command::WorkPrecision(args) => work_precision::run(&args),
        Command::Fmu(args) => fmu::run(&args),
    }
}

/// The generated model with the `--set` values applied.
pub fn build_generated(args: &ModelArgs) -> Result<Pts2dModel, PtsError> {
    let mut model = generated_model();
    apply_settings(&mut model, &args.set)?;
    Ok(model)
}

/// The model the options ask for, with the `--set` overrides applied.
pub fn build_model(args: &ModelArgs) -> Result<Box<dyn Multibody>, PtsError> {
    let mut model: Box<dyn Multibody> = match Solver::from(args.solver) {
        Solver::Generated => Box::new(generated_model()),
        Solver::Generic => Box::new(generic_model()?),
    };
    apply_settings(model.as_mut(), &args.set)?;
    Ok(model)
}

/// Serialize a report as one line of JSON, newline-terminated.
fn to_json<T: serde::Serialize>(value: &T) -> String {
    // Serializing plain structs of numbers, strings and vectors cannot fail; a NaN becomes null.
    let mut text =
        serde_json::to_string(value).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"));
    text.push('\n');
    text
}

/// Write `text` to standard output and flush it. A reader that went away
/// (`pts modes | head -1`) is [`PtsError::BrokenPipe`], which ends the run quietly; any other
/// failure (`> /dev/full`) is a one-line error. (`print!` would panic on both.)
fn print_stdout(text: &str) -> Result<(), PtsError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(PtsError::stdout)
}

/// Write a warning line to standard error (ignored if standard error cannot be written).
fn warn(message: &str) {
    let _ = writeln!(std::io::stderr(), "warning: {message}");
}
