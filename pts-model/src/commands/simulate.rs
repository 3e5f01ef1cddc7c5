//! `pts simulate`: the chapter-5 run, its CSV, Figs. 5 and 6 and the comfort summary.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use serde::Serialize;

use super::{build_generated, build_model, print_stdout, to_json, warn};
use crate::cli::SimulateArgs;
use crate::csv;
use crate::error::PtsError;
use crate::plot::{Figure, write_png_and_svg};
use crate::results::ResultDir;
use crate::simulation::{SimulationOptions, Trajectory, check_options, simulate, simulate_fixed};
use crate::solver::Solver;
use crate::summary::{COMFORT_LIMIT_MG, ComfortReport, comfort_report};

/// Runs longer than this (simulated seconds) show a progress bar on stderr; the paper's 10 s
/// take well under a second in a release build and show none.
pub const PROGRESS_THRESHOLD_S: f64 = 30.0;

/// The CSV's file name.
pub const CSV_NAME: &str = "pts2d_scenario.csv";
/// Stem of Fig. 5 (`.png`, `.svg`).
pub const FIG5_STEM: &str = "fig5_disturbance";
/// Stem of Fig. 6 (`.png`, `.svg`).
pub const FIG6_STEM: &str = "fig6_cabin_acceleration";

/// What `manifest.json` records about the run besides the command line and the files.
#[derive(Debug, Serialize)]
pub struct SimulateRecord<'a> {
    /// `generated` or `generic`.
    pub solver: String,
    /// `partitioned` or `multipliers`.
    pub formulation: String,
    /// End time (s).
    pub t_end_s: f64,
    /// Output sample rate (Hz).
    pub rate_hz: f64,
    /// The `--integrator` asked for (`auto`, `dopri5`, `dop853`, `radau5`).
    pub integrator: String,
    /// Which integrators ran and why.
    pub integration: &'a str,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Absolute tolerance of the integrator (state units).
    pub atol: f64,
    /// Every spec parameter at the value the run used (`--set` applied), spec order, SI units.
    pub parameters: Vec<ParameterValue>,
    /// The comfort summary the command printed (unweighted and ISO 18738-1).
    pub summary: &'a ComfortReport,
}

/// One parameter and its value (SI units).
#[derive(Debug, Serialize)]
pub struct ParameterValue {
    /// Spec name.
    pub name: String,
    /// Value used.
    pub value: f64,
}

/// Simulate, write the files, print the summary. The `--out` directory is checked (and
/// created) before the simulation starts.
pub fn run(args: &SimulateArgs) -> Result<(), PtsError> {
    if args.variant == crate::cli::ModelVariant::Spatial {
        return super::spatial::simulate(args);
    }
    let options = SimulationOptions {
        t_end: args.t_end,
        rate_hz: args.rate,
        formulation: args.formulation.into(),
        integrator: args.integrator.into(),
        relative_tolerance: args.rtol.unwrap_or(crate::simulation::DEFAULT_RTOL),
        absolute_tolerance: args.atol.unwrap_or(crate::simulation::DEFAULT_ATOL),
    };
    check_options(&options)?;
    let model = build_model(&args.model)?;
    let mut results = ResultDir::prepare(&args.out)?;
    let progress = if options.t_end > PROGRESS_THRESHOLD_S {
        let samples = (options.t_end * options.rate_hz).floor() as u64 + 1;
        let bar = ProgressBar::new(samples);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} samples, {elapsed} ({eta} left)")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(bar)
    } else {
        None
    };
    let tick = |_| {
        if let Some(bar) = &progress {
            bar.inc(1);
        }
    };
    // The generated model runs with its fixed-size loop closure (same results to rounding).
    let trajectory = match Solver::from(args.model.solver) {
        Solver::Generated => simulate_fixed(&build_generated(&args.model)?, &options, tick)?,
        Solver::Generic => simulate(model.as_ref(), &options, tick)?,
    };
    if let Some(bar) = &progress {
        bar.finish_and_clear();
    }
    let names: Vec<&str> = (0..model.dimensions().open_coordinates)
        .map(|i| model.coordinate_name(i))
        .collect();
    write_results(&mut results, &trajectory, &names)?;
    for warning in &trajectory.comfort.warnings {
        warn(warning);
    }
    let accelerations: Vec<(f64, f64, f64)> = trajectory
        .samples
        .iter()
        .map(|s| (s.t, s.cabin_acceleration[0], s.cabin_acceleration[1]))
        .collect();
    let report = comfort_report(trajectory.comfort.clone(), &accelerations)?;
    let record = SimulateRecord {
        solver: value_name(args.model.solver),
        formulation: value_name(args.formulation),
        integrator: value_name(args.integrator),
        integration: &trajectory.integration.reason,
        t_end_s: options.t_end,
        rate_hz: options.rate_hz,
        rtol: options.relative_tolerance,
        atol: options.absolute_tolerance,
        parameters: (0..model.parameter_count())
            .map(|i| {
                let name = model.parameter_name(i).to_owned();
                let value = model.parameter(&name).unwrap_or(f64::NAN);
                ParameterValue { name, value }
            })
            .collect(),
        summary: &report,
    };
    let written = results.finish(std::env::args().collect(), &record)?;
    if args.json {
        print_stdout(&to_json(&report))
    } else {
        print_stdout(&render(&report, &trajectory, &options, args, &written))
    }
}

/// Write the CSV and both figures into `results` (each complete or absent); returns the paths
/// written.
pub fn write_results(
    results: &mut ResultDir,
    trajectory: &Trajectory,
    coordinate_names: &[&str],
) -> Result<Vec<PathBuf>, PtsError> {
    let csv_path = results.write_with(CSV_NAME, |w| {
        csv::write_samples(w, &trajectory.samples, coordinate_names)
    })?;
    let torque: Vec<(f64, f64)> = trajectory
        .samples
        .iter()
        .map(|s| (s.t, s.disturbance_torque))
        .collect();
    let acceleration: Vec<(f64, f64)> = trajectory
        .samples
        .iter()
        .map(|s| (s.t, s.abs_acc_mg()))
        .collect();
    let fig5 = write_png_and_svg(
        &Figure {
            title: "Fig. 5: disturbance torque T_d = F(s){A_Td sin 2πt}",
            x_label: "t [s]",
            y_label: "T_d [N m]",
            samples: &torque,
            series_label: "T_d",
            limit: None,
        },
        results,
        FIG5_STEM,
    )?;
    let fig6 = write_png_and_svg(
        &Figure {
            title: "Fig. 6: absolute acceleration of the cabin CoG",
            x_label: "t [s]",
            y_label: "|a| [mg]",
            samples: &acceleration,
            series_label: "|a| at C_c",
            limit: Some((COMFORT_LIMIT_MG, "10 mg comfort limit")),
        },
        results,
        FIG6_STEM,
    )?;
    let mut written = vec![csv_path];
    written.extend(fig5);
    written.extend(fig6);
    Ok(written)
}

/// The command-line spelling of an option value (`generated`, `partitioned`, …).
fn value_name(value: impl clap::ValueEnum) -> String {
    value
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned())
}

fn render(
    report: &ComfortReport,
    trajectory: &Trajectory,
    options: &SimulationOptions,
    args: &SimulateArgs,
    written: &[PathBuf],
) -> String {
    let summary = &report.comfort;
    let stats = trajectory.statistics;
    let mut text = format!(
        "pts2d chapter-5 scenario ({} solver, {} formulation, rtol {:e}, atol {:e}): 0–{} s, {} samples at {} Hz\n",
        value_name(args.model.solver),
        value_name(args.formulation),
        options.relative_tolerance,
        options.absolute_tolerance,
        options.t_end,
        trajectory.samples.len(),
        options.rate_hz
    );
    let window = |value: Option<f64>| {
        value.map_or_else(
            || "     n/a (the run ends before 5 s)".to_owned(),
            |v| format!("{v:8.3} mg"),
        )
    };
    text += &format!(
        "peak |a|             {:8.3} mg (at {:.4} s)\npeak |a| 5–10 s      {}\nRMS |a| 5–10 s       {}\nexceeds 10 mg        {}\nwall time            {:8.3} s ({} steps, {} rejected, {} evaluations)\n",
        summary.peak_abs_acc_mg,
        summary.peak_time_s,
        window(summary.peak_abs_acc_mg_5_10),
        window(summary.rms_abs_acc_mg_5_10),
        if summary.exceeds_10mg { "yes" } else { "no" },
        summary.wall_s,
        stats.accepted,
        stats.rejected,
        stats.evaluations,
    );
    text += &format!("integrator           {}\n", trajectory.integration.reason);
    for run in &trajectory.integration.runs {
        let s = run.statistics;
        text += &format!(
            "  {:<7} {:>9.6}–{:<9.6} s: {} steps, {} rejected, {} right-hand sides, {} Jacobians, {} LU\n",
            run.method.name(),
            run.from,
            run.to,
            s.accepted,
            s.rejected,
            s.evaluations,
            s.jacobians,
            s.factorizations
        );
    }
    text += &report.iso_18738_1.render();
    for path in written {
        text += &format!("wrote {}\n", path.display());
    }
    text
}
