//! `pts equilibrium | modes | simulate --model 3d`: the detailed spatial model of MODEL3D.md.

use serde::Serialize;

use super::{print_stdout, to_json};
use crate::cli::{AnalysisArgs, ModelArgs, SimulateArgs};
use crate::error::PtsError;
use crate::model3d::modes::{named_modes, render as render_modes};
use crate::model3d::simulation::{RunOptions, simulate_chapter5};
use crate::model3d::statics::{
    HoldingInputs3d, holding_input_vector, holding_inputs, render as render_statics, total_weight,
};
use crate::model3d::{Pts3dModel, generic_model};
use crate::results::ResultDir;
use crate::simulation::check_options;
use crate::solver::{Solver, apply_settings};
use crate::summary::{ComfortSummary, MILLI_G};

/// The CSV of `pts simulate --model 3d`.
pub const CSV_NAME: &str = "pts3d_chapter5.csv";

/// The spatial model the options ask for, with the `--set` overrides applied.
fn build(args: &ModelArgs) -> Result<Box<dyn mbs_runtime::Multibody>, PtsError> {
    let mut model: Box<dyn mbs_runtime::Multibody> = match Solver::from(args.solver) {
        Solver::Generated => Box::new(Pts3dModel::new()),
        Solver::Generic => Box::new(generic_model()?),
    };
    apply_settings(model.as_mut(), &args.set)?;
    Ok(model)
}

/// `pts equilibrium --model 3d`: the equilibrium inputs and the total weight.
#[derive(Debug, Serialize)]
struct EquilibriumReport3d {
    holding: HoldingInputs3d,
    total_weight_n: f64,
}

/// Print the inputs that hold the reference configuration.
pub fn equilibrium(args: &AnalysisArgs) -> Result<(), PtsError> {
    let model = build(&args.model)?;
    let holding = holding_inputs(model.as_ref())?;
    let report = EquilibriumReport3d {
        total_weight_n: total_weight(model.as_ref())?,
        holding,
    };
    if args.json {
        print_stdout(&to_json(&report))
    } else {
        print_stdout(&format!(
            "{}total weight (m_s + m_b + m_c + 2 m_A) g = {:.4} N\n",
            render_statics(&report.holding),
            report.total_weight_n
        ))
    }
}

/// Print the modes about the equilibrium of the holding inputs, each with its main direction.
pub fn modes(args: &AnalysisArgs) -> Result<(), PtsError> {
    let model = build(&args.model)?;
    let u = holding_input_vector(model.as_ref())?;
    let all = named_modes(model.as_ref(), &u)?;
    if args.json {
        print_stdout(&to_json(&all))
    } else {
        print_stdout(&render_modes(&all))
    }
}

/// Peak and RMS (5–10 s, from the samples) of one acceleration component (mg).
#[derive(Debug, Serialize)]
struct AxisFigures {
    axis: &'static str,
    peak_mg: f64,
    rms_mg_5_10: f64,
}

/// The summary of `pts simulate --model 3d`.
#[derive(Debug, Serialize)]
struct SimulateSummary3d {
    /// `|a|` of the cabin CoG over every accepted step (mg).
    comfort: ComfortSummary,
    /// Per world axis, from the output samples.
    axes: Vec<AxisFigures>,
    /// Largest closing residual over the samples (m).
    max_closing_residual_m: f64,
    /// Accepted integrator steps.
    steps: usize,
}

/// Run the chapter-5 disturbance on the spatial model, from the equilibrium of the holding
/// inputs: CSV `t, a_x, a_y, a_z, residual` and the summary.
pub fn simulate(args: &SimulateArgs) -> Result<(), PtsError> {
    // The spatial model's own default tolerances (`RunOptions`: rtol 1e-10, atol 1e-12).
    let (rtol, atol) = RunOptions::default().tolerances;
    let options = crate::simulation::SimulationOptions {
        t_end: args.t_end,
        rate_hz: args.rate,
        formulation: args.formulation.into(),
        relative_tolerance: args.rtol.unwrap_or(rtol),
        absolute_tolerance: args.atol.unwrap_or(atol),
        integrator: args.integrator.into(),
    };
    check_options(&options)?;
    if options.formulation != crate::simulation::Formulation::Partitioned {
        return Err(PtsError::Usage(
            "--model 3d runs the partitioned formulation only".to_owned(),
        ));
    }
    let model = build(&args.model)?;
    let held = holding_input_vector(model.as_ref())?;
    let run = simulate_chapter5(
        model.as_ref(),
        held,
        &RunOptions {
            t_end: options.t_end,
            rate_hz: options.rate_hz,
            tolerances: (options.relative_tolerance, options.absolute_tolerance),
            integrator: options.integrator,
        },
    )?;
    let mut out = ResultDir::prepare(&args.out)?;
    out.write_with(CSV_NAME, |w| {
        writeln!(w, "t_s,a_x_m_s2,a_y_m_s2,a_z_m_s2,closing_residual_m")?;
        for s in &run.samples {
            let [x, y, z] = s.cabin_acceleration;
            writeln!(w, "{},{x:e},{y:e},{z:e},{:e}", s.t, s.closing_residual)?;
        }
        Ok(())
    })?;
    let axes = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, &axis)| {
            let peak = run
                .samples
                .iter()
                .fold(0.0_f64, |m, s| m.max(s.cabin_acceleration[k].abs()));
            let window: Vec<f64> = run
                .samples
                .iter()
                .filter(|s| (5.0..=10.0).contains(&s.t))
                .map(|s| s.cabin_acceleration[k])
                .collect();
            let rms =
                (window.iter().map(|a| a * a).sum::<f64>() / window.len().max(1) as f64).sqrt();
            AxisFigures {
                axis,
                peak_mg: peak / MILLI_G,
                rms_mg_5_10: rms / MILLI_G,
            }
        })
        .collect();
    let summary = SimulateSummary3d {
        max_closing_residual_m: run
            .samples
            .iter()
            .fold(0.0, |m: f64, s| m.max(s.closing_residual)),
        comfort: run.comfort,
        axes,
        steps: run.steps,
    };
    out.finish(std::env::args().collect(), &summary)?;
    if args.json {
        print_stdout(&to_json(&summary))
    } else {
        let c = &summary.comfort;
        let mut text = format!(
            "pts3d, chapter-5 disturbance: |a| peak {:.3} mg at {:.3} s",
            c.peak_abs_acc_mg, c.peak_time_s
        );
        if let (Some(p), Some(r)) = (c.peak_abs_acc_mg_5_10, c.rms_abs_acc_mg_5_10) {
            text += &format!(", 5–10 s peak {p:.3} mg, RMS {r:.3} mg");
        }
        text += "\n";
        for a in &summary.axes {
            text += &format!(
                "  a_{}: peak {:.3} mg, RMS 5–10 s {:.3} mg (samples)\n",
                a.axis, a.peak_mg, a.rms_mg_5_10
            );
        }
        text += &format!(
            "{} steps, max closing residual {:.2e} m; CSV in {}\n",
            summary.steps,
            summary.max_closing_residual_m,
            args.out.join(CSV_NAME).display()
        );
        print_stdout(&text)
    }
}
