//! `pts control design` and `pts control simulate`: the active cabin damping of issue 18 on
//! the planar model (the detailed 3D model of issue 17 does not exist yet).

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{build_model, to_json};
use crate::cli::{
    ControlArgs, ControlCommand, ControlDesignArgs, ControlSimulateArgs, ControllerArg,
};
use crate::control::actuator::ActuatorParameters;
use crate::control::analysis::{
    Margins, Pole, bandwidth_stability_limit, closed_loop_poles, margins,
};
use crate::control::design::{DesignModel, SAMPLE_RATE_HZ, Skyhook, design_skyhook};
use crate::control::figure::write_comparison;
use crate::control::simulation::{ControlOptions, ControlTrajectory, simulate_controlled};
use crate::control::state_space::{LtiJson, rows};
use crate::error::PtsError;
use crate::summary::{ComfortIntegrator, ComfortReport, ComfortSummary, MILLI_G, comfort_report};

/// The CSV of `pts control simulate`.
pub const CSV_NAME: &str = "pts2d_control.csv";
/// Stem of the passive-vs-active figure.
pub const FIGURE_STEM: &str = "control_passive_vs_active";

/// Run `pts control …`.
pub fn run(args: &ControlArgs) -> Result<(), PtsError> {
    match &args.command {
        ControlCommand::Design(a) => run_design(a),
        ControlCommand::Simulate(a) => run_simulate(a),
    }
}

/// The design report (`pts control design --json`).
#[derive(Debug, Serialize)]
pub struct DesignReport {
    /// The controller.
    pub controller: &'static str,
    /// Controller sample rate (Hz).
    pub sample_rate_hz: f64,
    /// The actuators it was designed for.
    pub actuator: ActuatorParameters,
    /// `D = ∂[a_x, a_z]/∂[F_A1, F_A2]` (m/s² per N).
    pub force_to_acceleration: Vec<Vec<f64>>,
    /// Skyhook damping per unit mass `c` (1/s).
    pub skyhook_gain_per_s: f64,
    /// Leak corner of the velocity estimate (Hz).
    pub skyhook_leak_hz: f64,
    /// The sampled law: input measured `[a_x, a_z]` (m/s²), output command offsets (N).
    pub law: LtiJson,
    /// Closed-loop poles of the sampled design model.
    pub closed_loop_poles: Vec<Pole>,
    /// Loop-at-a-time margins at each actuator input.
    pub margins: Vec<Margins>,
    /// Highest actuator bandwidth (Hz) at which this law leaves the design-model loop
    /// unstable; `None`: stable down to 0.01 Hz.
    pub unstable_at_bandwidth_hz: Option<f64>,
}

fn design(
    model: &dyn mbs_runtime::Multibody,
    actuator: ActuatorParameters,
) -> Result<(DesignModel, Skyhook), PtsError> {
    let d = DesignModel::new(model, actuator, 1.0 / SAMPLE_RATE_HZ)?;
    let law = design_skyhook(&d)?;
    Ok((d, law))
}

fn actuator_of(bandwidth_hz: Option<f64>) -> ActuatorParameters {
    let mut a = ActuatorParameters::default();
    if let Some(b) = bandwidth_hz {
        a.bandwidth_hz = b;
    }
    a
}

fn run_design(args: &ControlDesignArgs) -> Result<(), PtsError> {
    let ControllerArg::Skyhook = args.controller;
    let model = build_model(&args.model)?;
    let actuator = actuator_of(args.bandwidth);
    let (d, law) = design(model.as_ref(), actuator)?;
    let report = DesignReport {
        controller: "skyhook",
        sample_rate_hz: SAMPLE_RATE_HZ,
        actuator,
        force_to_acceleration: rows(d.force_to_acceleration()),
        skyhook_gain_per_s: law.gain_per_s,
        skyhook_leak_hz: law.leak_hz,
        law: law.controller.to_json(),
        closed_loop_poles: closed_loop_poles(&d, &law.controller)?,
        margins: margins(&d, &law.controller)?,
        unstable_at_bandwidth_hz: bandwidth_stability_limit(&d, &law.controller)?,
    };
    if let Some(path) = &args.emit_rust {
        write_atomically(path, &rust_constants(&report))?;
    }
    if args.json {
        println!("{}", to_json(&report));
    } else {
        print!("{}", render_design(&report));
    }
    Ok(())
}

fn render_design(r: &DesignReport) -> String {
    let mut t = format!(
        "{} controller at {} Hz on the planar model linearized about Eq. 4 (actuators {} Hz, {}–{} N, {} N/s)\n",
        r.controller,
        r.sample_rate_hz,
        r.actuator.bandwidth_hz,
        r.actuator.force_min_n,
        r.actuator.force_max_n,
        r.actuator.rate_limit_n_per_s
    );
    t += &format!(
        "skyhook gain c = {:.4} 1/s, velocity leak {} Hz\nD = dA/dF [m/s² per N] = {:?}\n",
        r.skyhook_gain_per_s, r.skyhook_leak_hz, r.force_to_acceleration
    );
    t += "closed-loop poles (|z|, f [Hz], ζ):\n";
    for p in &r.closed_loop_poles {
        t += &format!(
            "  {:.6}  {:10.4}  {:.4}\n",
            p.magnitude, p.frequency_hz, p.damping_ratio
        );
    }
    let opt =
        |v: Option<f64>, unit: &str| v.map_or_else(|| "∞".to_owned(), |v| format!("{v:.2} {unit}"));
    for m in &r.margins {
        t += &format!(
            "margins at {}: gain {} (at {}), phase {} (at {})\n",
            m.input,
            opt(m.gain_margin_db, "dB"),
            opt(m.phase_crossover_hz, "Hz"),
            opt(m.phase_margin_deg, "°"),
            opt(m.gain_crossover_hz, "Hz"),
        );
    }
    t += &match r.unstable_at_bandwidth_hz {
        Some(b) => format!("with slower actuators, the loop is unstable at {b:.3} Hz bandwidth\n"),
        None => "the loop stays stable for every actuator bandwidth down to 0.01 Hz\n".to_owned(),
    };
    t
}

/// The law as Rust constants that need nothing but `core`.
fn rust_constants(r: &DesignReport) -> String {
    let matrix = |name: &str, doc: &str, m: &[Vec<f64>]| {
        let (n, k) = (m.len(), m.first().map_or(0, Vec::len));
        let mut s = format!("/// {doc}\npub const {name}: [[f64; {k}]; {n}] = [\n");
        for row in m {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
            s += &format!("    [{}],\n", cells.join(", "));
        }
        s + "];\n"
    };
    let mut s = format!(
        "// @generated by `pts control design --controller {}`; do not edit.\n\
         //! The sampled {} law of the PTS cabin: `ξ_(k+1) = A ξ_k + B y_k`, `u_k = C ξ_k + D y_k`,\n\
         //! `y` the measured cabin CoG acceleration `[a_x, a_z]` (m/s²), `u` the force command\n\
         //! offsets `[ΔF_A1, ΔF_A2]` (N) added to the static share.\n\n\
         /// Sample period (s).\npub const PERIOD_S: f64 = {:e};\n",
        r.controller, r.controller, r.law.period_s
    );
    s += &matrix("A", "State matrix.", &r.law.a);
    s += &matrix("B", "Input matrix (per m/s²).", &r.law.b);
    s += &matrix("C", "Output matrix (N per state unit).", &r.law.c);
    s += &matrix("D", "Feedthrough (N per m/s²).", &r.law.d);
    s
}

/// Write `text` to `path` through a temporary file in the same directory.
fn write_atomically(path: &Path, text: &str) -> Result<(), PtsError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| PtsError::io(dir, e))?;
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp"));
    let mut f = std::fs::File::create(&tmp).map_err(|e| PtsError::io(&tmp, e))?;
    f.write_all(text.as_bytes())
        .map_err(|e| PtsError::io(&tmp, e))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| PtsError::io(path, e))
}

/// One run's figures.
#[derive(Debug, Serialize)]
pub struct RunSummary {
    /// `passive` or the controller.
    pub controller: String,
    /// Unweighted and ISO 18738-1 figures.
    #[serde(flatten)]
    pub comfort: ComfortReport,
    /// Smallest and largest actuator force over the run (N).
    pub force_range_n: [f64; 2],
    /// Largest `|F − 5003 N|`-type excursion from the static share (N).
    pub max_dynamic_force_n: f64,
    /// Whether every force stayed inside the actuator's limits.
    pub forces_within_limits: bool,
}

/// The comfort figures of a controlled run from its samples `(t [s], |a| [mg])`. The run
/// restarts its integration at every controller sample (the command held between samples
/// jumps there), so the samples are the ends of its integration intervals; `|a|` between two
/// is taken as linear (the peak is the largest sample, the RMS the trapezoidal integral).
fn comfort_of_samples(abs: &[(f64, f64)], wall_s: f64) -> ComfortSummary {
    let (t0, a0) = abs.first().copied().unwrap_or((0.0, 0.0));
    let mut comfort = ComfortIntegrator::new(t0, a0);
    for pair in abs.windows(2) {
        let ((ta, aa), (tb, ab)) = (pair[0], pair[1]);
        let span = tb - ta;
        let linear = |t: f64| {
            Ok::<f64, std::convert::Infallible>(if span > 0.0 {
                aa + (ab - aa) * (t - ta) / span
            } else {
                ab
            })
        };
        // Infallible: the interpolation cannot fail.
        let _ = comfort.step(tb, linear);
    }
    comfort.finish(wall_s)
}

fn summarize(
    name: &str,
    run: &ControlTrajectory,
    actuator: &ActuatorParameters,
    share: f64,
) -> Result<RunSummary, PtsError> {
    let abs: Vec<(f64, f64)> = run.samples.iter().map(|s| (s.t, s.abs_acc_mg())).collect();
    let acc: Vec<(f64, f64, f64)> = run
        .samples
        .iter()
        .map(|s| (s.t, s.cabin_acceleration[0], s.cabin_acceleration[1]))
        .collect();
    let forces = run.samples.iter().flat_map(|s| s.forces);
    let (lo, hi) = forces.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| {
        (lo.min(f), hi.max(f))
    });
    Ok(RunSummary {
        controller: name.to_owned(),
        comfort: comfort_report(comfort_of_samples(&abs, run.wall_s), &acc)?,
        force_range_n: [lo, hi],
        max_dynamic_force_n: (hi - share).abs().max((share - lo).abs()),
        forces_within_limits: lo >= actuator.force_min_n && hi <= actuator.force_max_n,
    })
}

fn run_simulate(args: &ControlSimulateArgs) -> Result<(), PtsError> {
    let ControllerArg::Skyhook = args.controller;
    let model = build_model(&args.model)?;
    let actuator = actuator_of(args.bandwidth);
    // Designed on the nominal model (Table 2), run on the model with the `--set` values:
    // the robustness check of issue 18.
    let nominal = build_model(&crate::cli::ModelArgs {
        set: Vec::new(),
        solver: args.model.solver,
    })?;
    let (_, law) = design(nominal.as_ref(), ActuatorParameters::default())?;
    let options = ControlOptions {
        t_end: args.t_end,
        actuator,
        noise_std: args.noise_mg * MILLI_G,
        seed: args.seed,
        ..ControlOptions::default()
    };
    let passive = simulate_controlled(model.as_ref(), None, &options)?;
    let active = simulate_controlled(model.as_ref(), Some(law.controller.clone()), &options)?;
    let share = passive.samples.first().map_or(0.0, |s| s.forces[0]);
    let summaries = [
        summarize("passive", &passive, &actuator, share)?,
        summarize("skyhook", &active, &actuator, share)?,
    ];
    let written = write_files(&args.out, &passive, &active)?;
    if args.json {
        println!("{}", to_json(&summaries));
    } else {
        let mut t = format!(
            "chapter-5 scenario, planar nonlinear model, skyhook c = {:.3} 1/s at {} Hz, actuators {} Hz\n",
            law.gain_per_s, SAMPLE_RATE_HZ, actuator.bandwidth_hz
        );
        let window = |v: Option<f64>| v.map_or_else(|| "n/a".to_owned(), |v| format!("{v:8.3}"));
        for s in &summaries {
            let c = &s.comfort.comfort;
            t += &format!(
                "{:8}: peak |a| 5–10 s {:>8} mg, RMS 5–10 s {:>8} mg, forces {:.0}…{:.0} N (within limits: {})\n",
                s.controller,
                window(c.peak_abs_acc_mg_5_10),
                window(c.rms_abs_acc_mg_5_10),
                s.force_range_n[0],
                s.force_range_n[1],
                if s.forces_within_limits { "yes" } else { "no" }
            );
            t += &s.comfort.iso_18738_1.render();
        }
        for p in written {
            t += &format!("wrote {}\n", p.display());
        }
        print!("{t}");
    }
    Ok(())
}

fn write_files(
    dir: &Path,
    passive: &ControlTrajectory,
    active: &ControlTrajectory,
) -> Result<Vec<PathBuf>, PtsError> {
    std::fs::create_dir_all(dir).map_err(|e| PtsError::io(dir, e))?;
    let mut csv = String::from(
        "t_s,passive_a_x_mps2,passive_a_z_mps2,passive_abs_a_mg,active_a_x_mps2,active_a_z_mps2,active_abs_a_mg,F_A1_N,F_A2_N,command_1_N,command_2_N\n",
    );
    for (p, a) in passive.samples.iter().zip(&active.samples) {
        csv += &format!(
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.t,
            p.cabin_acceleration[0],
            p.cabin_acceleration[1],
            p.abs_acc_mg(),
            a.cabin_acceleration[0],
            a.cabin_acceleration[1],
            a.abs_acc_mg(),
            a.forces[0],
            a.forces[1],
            a.commands[0],
            a.commands[1]
        );
    }
    let csv_path = dir.join(CSV_NAME);
    write_atomically(&csv_path, &csv)?;
    let p: Vec<(f64, f64)> = passive
        .samples
        .iter()
        .map(|s| (s.t, s.abs_acc_mg()))
        .collect();
    let a: Vec<(f64, f64)> = active
        .samples
        .iter()
        .map(|s| (s.t, s.abs_acc_mg()))
        .collect();
    let mut written = vec![csv_path];
    written.extend(write_comparison(
        dir,
        FIGURE_STEM,
        &[("passive", &p), ("skyhook", &a)],
    )?);
    Ok(written)
}
