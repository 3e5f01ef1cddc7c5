//! `mbs`: check a spec, print the generated code or its statistics, and run any model end to
//! end without writing Rust: `simulate` (scenarios on the generic solver: CSV, figures, JSON
//! summary), `equilibrium`, `modes` and `linearize`.
//!
//! Exit codes: 0 success (also when the reader of standard output goes away), 1 the spec,
//! scenario or run has errors, 2 usage errors (clap's convention).

mod analysis;
mod fmu;
mod new;
mod output;
mod scenarios;
mod simulate;
mod summary;
mod sweep;

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use mbs_spec::{Dimension, Model};

use crate::output::finish;
use crate::scenarios::parse_assignment;

/// Command-line interface of the multibody code generator.
#[derive(Debug, Parser)]
#[command(
    name = "mbs",
    version,
    about = "Multibody-system spec checker and code generator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The subcommands; each is implemented by its own function.
#[derive(Debug, Subcommand)]
enum Command {
    /// Validate a spec and print a summary of the model, or every error found.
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
        /// How to emit the residual Jacobians: symbolic, tangents (default: code the size
        /// of the residual) or none.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(mbs_codegen::JacobianMode::NAMES))]
        jacobians: Option<String>,
    },
    /// Print, per generated function, the operation counts before and after CSE and the
    /// emitted line count.
    Stats {
        /// The spec file (TOML).
        spec: PathBuf,
        /// How to emit the residual Jacobians: symbolic, tangents (default: code the size
        /// of the residual) or none.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(mbs_codegen::JacobianMode::NAMES))]
        jacobians: Option<String>,
    },
    /// Run scenarios on the generic solver: CSV, PNG and SVG figures, JSON summary.
    Simulate {
        /// The spec file (TOML).
        spec: PathBuf,
        /// A scenario file (all its scenarios) or the name of one of the spec's
        /// `[[scenarios]]` (default: all of the spec's).
        #[arg(long)]
        scenario: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Print the summaries as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Set a parameter (spec units), after the scenario's own; repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
        sets: Vec<(String, f64)>,
        /// Skip the PNG and SVG figures.
        #[arg(long)]
        no_plots: bool,
    },
    /// The static equilibrium under the inputs of a scenario at t = 0 (default: all inputs 0).
    Equilibrium(analysis::AnalysisArgs),
    /// Modes about the equilibrium: frequencies, damping, shapes with kinetic-energy shares.
    Modes(analysis::AnalysisArgs),
    /// State-space model (A, B, C, D) about the equilibrium, as JSON, CSV and an Octave script.
    Linearize {
        #[command(flatten)]
        args: analysis::AnalysisArgs,
        /// Output directory for `<model>_linear.json`, `<model>_{A,B,C,D}.csv`, `<model>_linear.m`.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// Run a scenario over a parameter grid and Monte-Carlo draws, in parallel or in shards;
    /// `mbs sweep merge` joins the shards.
    Sweep(sweep::SweepArgs),
    /// Scaffold a Cargo crate around the model derived from a spec, running its scenarios.
    New(new::NewArgs),
    /// Build an FMI 3.0 FMU (model exchange and co-simulation) of the model derived from a
    /// spec, optionally driven by a scenario.
    Fmu(fmu::FmuArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { spec } => check(&spec),
        Command::Emit {
            spec,
            type_name,
            jacobians,
        } => emit(&spec, type_name.as_deref(), jacobian_mode(jacobians)),
        Command::Stats { spec, jacobians } => stats(&spec, jacobian_mode(jacobians)),
        Command::Simulate {
            spec,
            scenario,
            out,
            json,
            sets,
            no_plots,
        } => finish(simulate::simulate(&simulate::SimulateOptions {
            spec,
            scenario,
            out,
            json,
            sets,
            no_plots,
        })),
        Command::Equilibrium(args) => finish(analysis::equilibrium_report(&args)),
        Command::Modes(args) => finish(analysis::modes(&args)),
        Command::Linearize { args, out } => finish(analysis::linearize(&args, &out)),
        Command::Sweep(args) => finish(sweep::sweep(&args)),
        Command::New(args) => finish(new::new(&args)),
        Command::Fmu(args) => finish(fmu::fmu(&args)),
    }
}

/// The mode named by `--jacobians` (clap has checked the name).
fn jacobian_mode(name: Option<String>) -> Option<mbs_codegen::JacobianMode> {
    name.and_then(|name| name.parse().ok())
}

/// `mbs check SPEC`: the summary on stdout, or the rendered diagnostics on stderr (exit 1).
fn check(path: &Path) -> ExitCode {
    // Warnings (located, rendered like errors) go to stderr whether or not the spec passes.
    let checked = mbs_spec::check_file(path);
    eprint!(
        "{}",
        checked.warnings.render(std::io::stderr().is_terminal())
    );
    match checked.model {
        Ok(model) => finish(output::stdout(&summary(&model))),
        Err(diagnostics) => {
            eprint!("{}", diagnostics.render(std::io::stderr().is_terminal()));
            let count = diagnostics.len();
            eprintln!(
                "error: {} has {count} error{}",
                diagnostics.file(),
                if count == 1 { "" } else { "s" }
            );
            ExitCode::from(1)
        }
    }
}

/// The model summary printed by `mbs check`.
fn summary(model: &Model) -> String {
    let names = |items: Vec<&str>| {
        if items.is_empty() {
            "-".to_owned()
        } else {
            items.join(", ")
        }
    };
    let dimension = match (model.dimension, model.plane) {
        (Dimension::Planar, mbs_spec::Plane::Xy) => {
            "planar (x-y, counter-clockwise angles; stored as x-z)"
        }
        (Dimension::Planar, mbs_spec::Plane::Xz) => "planar (x-z, rotations about y)",
        (Dimension::Spatial, _) => "spatial",
    };
    let coordinates = model
        .coordinates
        .iter()
        .map(|c| {
            if c.minimal {
                c.name.clone()
            } else {
                format!("({})", c.name)
            }
        })
        .collect::<Vec<_>>()
        .join(", ");
    let lines = [
        format!("model        {}", model.name),
        format!("dimension    {dimension}"),
        format!(
            "bodies       {}: {}",
            model.bodies.len(),
            names(model.bodies.iter().map(|b| b.name.as_str()).collect())
        ),
        format!(
            "frames       {} besides world: {}",
            model.frames.len() - 1,
            names(model.frames[1..].iter().map(|f| f.name.as_str()).collect())
        ),
        format!("coordinates  f^b = {}: {coordinates}", model.open_dofs()),
        format!(
            "prescribed   {}: {}",
            model.prescribed.len(),
            names(model.prescribed.iter().map(|p| p.name.as_str()).collect())
        ),
        format!(
            "constraints  q = {} from {} closure{}",
            model.constraint_count(),
            model.closures.len(),
            if model.closures.len() == 1 { "" } else { "s" }
        ),
        format!("closures     {}: {}", model.closures.len(), {
            let listed: Vec<String> = (model.closures.iter())
                .map(|c| closure_summary(c, model.dimension))
                .collect();
            names(listed.iter().map(String::as_str).collect())
        }),
        format!(
            "rheonomic    {} of {} closures depend on t: {}",
            moving_closures(model).len(),
            model.closures.len(),
            names(moving_closures(model))
        ),
        format!(
            "by inputs    {} of {} closures depend on u: {}",
            input_driven_closures(model).len(),
            model.closures.len(),
            names(input_driven_closures(model))
        ),
        format!(
            "minimal      f = {}: {}",
            model.minimal_dofs(),
            names(
                model
                    .minimal_coordinates()
                    .iter()
                    .map(|&q| model.coordinates[q.0].name.as_str())
                    .collect()
            )
        ),
        format!(
            "inputs       {}: {}",
            model.inputs.len(),
            names(model.inputs.iter().map(|u| u.name.as_str()).collect())
        ),
        format!(
            "outputs      {}: {}",
            model.outputs.len(),
            names(model.outputs.iter().map(|o| o.name.as_str()).collect())
        ),
        format!(
            "parameters   {}: {}",
            model.parameters.len(),
            names(model.parameters.iter().map(|p| p.name.as_str()).collect())
        ),
        format!(
            "elements     {} points, {} couplings, {} loads",
            model.points.len(),
            model.couplings.len(),
            model.loads.len()
        ),
        {
            let laws = model.state_dependent_loads();
            format!(
                "state laws   {} of {} loads read the state: {}",
                laws.len(),
                model.loads.len(),
                names(laws.iter().map(|l| l.name()).collect())
            )
        },
    ];
    lines.map(|l| l + "\n").concat()
}

/// A closure as `mbs check` lists it: its name, kind and number of equations.
fn closure_summary(closure: &mbs_spec::Closure, dimension: Dimension) -> String {
    let kind = match closure {
        mbs_spec::Closure::Point { .. } => "point",
        mbs_spec::Closure::PointAlong { .. } => "point along axes",
        mbs_spec::Closure::Distance { .. } => "distance",
        mbs_spec::Closure::Rotation { .. } => "rotation",
    };
    let equations = closure.equations(dimension);
    format!("{} ({kind}, {equations})", closure.name())
}

/// Load and generate; errors are printed to stderr.
fn generate(
    path: &Path,
    type_name: Option<&str>,
    jacobians: Option<mbs_codegen::JacobianMode>,
) -> Result<mbs_codegen::GeneratedCode, ExitCode> {
    let model = mbs_spec::load(path).map_err(|diagnostics| {
        eprint!("{}", diagnostics.render(std::io::stderr().is_terminal()));
        ExitCode::from(1)
    })?;
    let type_name =
        type_name.map_or_else(|| mbs_codegen::upper_camel_case(&model.name), str::to_owned);
    let fail = |e: mbs_codegen::CodegenError| {
        eprintln!("error: {}: {e}", path.display());
        ExitCode::from(1)
    };
    let equations = mbs_codegen::eom::Equations::derive_with(&model, jacobians).map_err(fail)?;
    let code = mbs_codegen::generate::generate_from(&model, &equations, &type_name).map_err(fail);
    exit_without_freeing(equations);
    code
}

/// `mbs emit SPEC`: the formatted generated code on stdout.
fn emit(
    path: &Path,
    type_name: Option<&str>,
    jacobians: Option<mbs_codegen::JacobianMode>,
) -> ExitCode {
    match generate(path, type_name, jacobians) {
        Ok(code) => {
            let written = output::stdout(&code.source);
            exit_without_freeing(code);
            finish(written)
        }
        Err(code) => code,
    }
}

/// `mbs stats SPEC`: per function, operation counts before and after CSE and line counts.
fn stats(path: &Path, jacobians: Option<mbs_codegen::JacobianMode>) -> ExitCode {
    let model = match mbs_spec::load(path) {
        Ok(model) => model,
        Err(diagnostics) => {
            eprint!("{}", diagnostics.render(std::io::stderr().is_terminal()));
            return ExitCode::from(1);
        }
    };
    let started = std::time::Instant::now();
    let equations = match mbs_codegen::eom::Equations::derive_with(&model, jacobians) {
        Ok(equations) => equations,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(1);
        }
    };
    let derived = started.elapsed();
    let type_name = mbs_codegen::upper_camel_case(&model.name);
    let code = match mbs_codegen::generate::generate_from(&model, &equations, &type_name) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(1);
        }
    };
    let elapsed = started.elapsed();
    let counts = |c: &mbs_codegen::symbolic::OpCounts| {
        [c.add, c.mul, c.div, c.sqrt, c.trig, c.other]
            .map(operation_count)
            .join(" ")
    };
    let mut text = String::new();
    let _ = writeln!(text, "operation counts as `add mul div sqrt trig other`");
    let _ = writeln!(
        text,
        "{:<20} {:>32} {:>32} {:>7}",
        "function", "before CSE", "after CSE", "lines"
    );
    for f in &code.functions {
        let _ = writeln!(
            text,
            "{:<20} {:>32} {:>32} {:>7}",
            f.name,
            counts(&f.before),
            counts(&f.after),
            f.lines
        );
    }
    if let Some(line) = mbs_codegen::eom::jacobian_summary(&equations) {
        let _ = writeln!(text, "{line}");
    }
    let _ = writeln!(
        text,
        "total: {} lines emitted, {} expression nodes; derived in {:.3} s, generated in {:.3} s",
        code.source.lines().count(),
        equations.arena.len(),
        derived.as_secs_f64(),
        elapsed.as_secs_f64()
    );
    let _ = writeln!(
        text,
        "{}",
        mbs_codegen::eom::formulation_summary(&equations)
    );
    exit_without_freeing(equations);
    exit_without_freeing(code);
    finish(output::stdout(&text))
}

/// An operation count as `mbs stats` prints it: the number, or `>1.8e19` where the count of
/// the expressions as trees (no sharing) saturated at `u64::MAX` (a 50-link spatial chain's
/// `evaluate` before CSE).
fn operation_count(n: u64) -> String {
    if n == u64::MAX {
        ">1.8e19".to_owned()
    } else {
        n.to_string()
    }
}

/// Leave `value` to the operating system at exit instead of freeing it: for large models the
/// expression arena and the source are millions of small allocations, and freeing them one by
/// one took longer than the emission (1.6 s for the 50-link spatial chain).
fn exit_without_freeing<T>(value: T) {
    std::mem::forget(value);
}

/// The closures on a frame a prescribed coordinate moves (`c(y^b, t)`), in spec order.
fn moving_closures(model: &Model) -> Vec<&str> {
    let on_moved = model.closures_on(&model.frames_moved_by_prescribed());
    (model.closures.iter().zip(on_moved))
        .filter(|(_, moved)| *moved)
        .map(|(c, _)| c.name())
        .collect()
}

/// The closures on frames that a motion given by inputs moves (`c(y^b, u, t)`), a subset of
/// [`moving_closures`].
fn input_driven_closures(model: &Model) -> Vec<&str> {
    (model.closures.iter().zip(model.closures_driven_by_inputs()))
        .filter(|(_, driven)| *driven)
        .map(|(c, _)| c.name())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts2d() -> Model {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../pts-model/specs/pts2d.toml");
        mbs_spec::load(&path).unwrap()
    }

    #[test]
    fn a_saturated_operation_count_is_not_printed_as_a_number() {
        assert_eq!(operation_count(376), "376");
        assert_eq!(operation_count(u64::MAX - 1), "18446744073709551614");
        assert_eq!(operation_count(u64::MAX), ">1.8e19");
    }

    #[test]
    fn summary_reports_the_loop_counts_of_pts2d() {
        let text = summary(&pts2d());
        for expected in [
            "model        pts2d\n",
            "bodies       4: frame_body, cabin_body, rod_body_1, rod_body_2\n",
            "coordinates  f^b = 10: x_b, z_b, beta_b, x_c, z_c, beta_c, (l_1), (beta_1), (l_2), (beta_2)\n",
            "constraints  q = 4 from 2 closures\n",
            "closures     2: joint_1 (point, 2), joint_2 (point, 2)\n",
            "prescribed   0: -\n",
            "minimal      f = 6: x_b, z_b, beta_b, x_c, z_c, beta_c\n",
            "inputs       7: F_A1, F_A2, F_bx, F_bz, T_b, F_dx, T_d\n",
        ] {
            assert!(text.contains(expected), "missing {expected:?} in\n{text}");
        }
    }

    #[test]
    fn summary_names_the_force_laws_of_the_state() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/specs/force_laws.toml");
        let text = summary(&mbs_spec::load(&path).unwrap());
        let expected = "state laws   6 of 6 loads read the state: suspension_spring, damper, \
                        bump_stop, tyre, friction, drive\n";
        assert!(text.contains(expected), "missing {expected:?} in\n{text}");
        // pts2d's loads are inputs only.
        let text = summary(&pts2d());
        assert!(text.contains("state laws   0 of "), "{text}");
    }

    #[test]
    fn summary_says_the_written_plane_and_the_prescribed_coordinates() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/specs/prescribed_motion.toml");
        let text = summary(&mbs_spec::load(&path).unwrap());
        assert!(text.contains("prescribed   3: z_b, theta, z_r\n"), "{text}");
        assert!(
            text.contains("coordinates  f^b = 5: z1, x2, phi, r, z5\n"),
            "{text}"
        );
        assert!(text.contains("closures     0: -\n"), "{text}");
        assert!(
            text.contains("rheonomic    0 of 0 closures depend on t: -\n"),
            "{text}"
        );
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/specs/driven_slider_crank.toml");
        let text = summary(&mbs_spec::load(&path).unwrap());
        assert!(
            text.contains("rheonomic    1 of 1 closures depend on t: slider_joint\n"),
            "{text}"
        );
        assert!(
            text.contains("by inputs    0 of 1 closures depend on u: -\n"),
            "{text}"
        );
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/specs/input_driven_slider_crank.toml");
        let text = summary(&mbs_spec::load(&path).unwrap());
        assert!(
            text.contains("rheonomic    1 of 1 closures depend on t: slider_joint\n")
                && text.contains("by inputs    1 of 1 closures depend on u: slider_joint\n"),
            "{text}"
        );
        let xy = "[model]\nname = \"m\"\ndimension = \"planar\"\nplane = \"xy\"\n\
                  gravity = [0, -9.81]\n[[coordinates]]\nname = \"h\"\nkind = \"translational\"\n\
                  [[frames]]\nname = \"f\"\ntranslation = [0, \"h\"]\n\
                  [[bodies]]\nname = \"b\"\nframe = \"f\"\nmass = 1\ninertia = 0\n";
        let text = summary(&mbs_spec::parse_str(xy, "m.toml").unwrap());
        assert!(
            text.contains("dimension    planar (x-y, counter-clockwise angles; stored as x-z)\n"),
            "{text}"
        );
    }

    #[test]
    fn usage_errors_exit_with_2() {
        for args in [
            &["mbs"][..],
            &["mbs", "check"],
            &["mbs", "frobnicate", "x.toml"],
        ] {
            let error = Cli::try_parse_from(args).unwrap_err();
            assert_eq!(error.exit_code(), 2, "{args:?}");
        }
        let cli = Cli::try_parse_from(["mbs", "check", "spec.toml"]).unwrap();
        assert!(matches!(cli.command, Command::Check { spec } if spec == Path::new("spec.toml")));
    }
}
