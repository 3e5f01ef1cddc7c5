//! `pts simulate`: the chapter-5 run, its CSV, Figs. 5 and 6 and the comfort summary.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use super::{build_generated, build_model, to_json};
use crate::cli::SimulateArgs;
use crate::csv;
use crate::error::PtsError;
use crate::plot::{Figure, write_png_and_svg};
use crate::simulation::{SimulationOptions, Trajectory, check_options, simulate, simulate_fixed};
use crate::solver::Solver;
use crate::summary::{COMFORT_LIMIT_MG, ComfortReport, ComfortSummary, comfort_report};

/// Runs longer than this (simulated seconds) show a progress bar on stderr; the paper's 10 s
/// take well under a second in a release build and show none.
pub const PROGRESS_THRESHOLD_S: f64 = 30.0;

/// The CSV's file name.
pub const CSV_NAME: &str = "pts2d_scenario.csv";
/// Stem of Fig. 5 (`.png`, `.svg`).
pub const FIG5_STEM: &str = "fig5_disturbance";
/// Stem of Fig. 6 (`.png`, `.svg`).
pub const FIG6_STEM: &str = "fig6_cabin_acceleration";

/// Simulate, write the files, print the summary.
pub fn run(args: &SimulateArgs) -> Result<(), PtsError> {
    let options = SimulationOptions {
        t_end: args.t_end,
        rate_hz: args.rate,
        formulation: args.formulation.into(),
        relative_tolerance: args.rtol,
        absolute_tolerance: args.atol,
        integrator: args.integrator.into(),
    };
    check_options(&options)?;
    let model = build_model(&args.model)?;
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
    let written = write_results(&args.out, &trajectory, &names)?;
    let abs: Vec<(f64, f64)> = trajectory
        .samples
        .iter()
        .map(|s| (s.t, s.abs_acc_mg()))
        .collect();
    let summary = ComfortSummary::from_samples(&abs, trajectory.wall_s);
    let accelerations: Vec<(f64, f64, f64)> = trajectory
        .samples
        .iter()
        .map(|s| (s.t, s.cabin_acceleration[0], s.cabin_acceleration[1]))
        .collect();
    let report = comfort_report(summary, &accelerations)?;
    if args.json {
        println!("{}", to_json(&report));
    } else {
        print!("{}", render(&report, &trajectory, &options, args, &written));
    }
    Ok(())
}

/// Write the CSV and both figures into `dir`; returns the paths written.
pub fn write_results(
    dir: &std::path::Path,
    trajectory: &Trajectory,
    coordinate_names: &[&str],
) -> Result<Vec<PathBuf>, PtsError> {
    std::fs::create_dir_all(dir).map_err(|e| PtsError::io(dir, e))?;
    let csv_path = dir.join(CSV_NAME);
    csv::write_file(&csv_path, &trajectory.samples, coordinate_names)?;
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
        dir,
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
        dir,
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
    text += &format!(
        "peak |a|             {:8.3} mg\npeak |a| 5–10 s      {:8.3} mg\nRMS |a| 5–10 s       {:8.3} mg\nexceeds 10 mg        {}\nwall time            {:8.3} s ({} steps, {} rejected, {} evaluations)\n",
        summary.peak_abs_acc_mg,
        summary.peak_abs_acc_mg_5_10,
        summary.rms_abs_acc_mg_5_10,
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
