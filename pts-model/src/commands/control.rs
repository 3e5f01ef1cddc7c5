//! `pts control design`, `simulate` and `robustness`: the active cabin damping of issue 18,
//! designed on the planar model, run on the planar or (`simulate --model 3d`) the spatial
//! model.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{build_model, to_json};
use crate::cli::{
    ControlArgs, ControlCommand, ControlDesignArgs, ControlRobustnessArgs, ControlSimulateArgs,
    ControllerArg, ModelVariant,
};
use crate::control::actuator::ActuatorParameters;
use crate::control::analysis::{
    Margins, Pole, bandwidth_stability_limit, closed_loop_poles, margins,
};
use crate::control::design::{DesignModel, SAMPLE_RATE_HZ, Skyhook, design_skyhook};
use crate::control::figure::write_comparison;
use crate::control::lqg::{Lqg, LqgWeights, design_lqg};
use crate::control::robustness::{Grid, GridPoint, run_grid};
use crate::control::simulation::{
    ControlOptions, ControlTrajectory, simulate_controlled, simulate_controlled_spatial,
};
use crate::control::state_space::DiscreteLti;
use crate::control::state_space::{LtiJson, rows};
use crate::error::PtsError;
use crate::model3d::Pts3dModel;
use crate::solver::{Solver, apply_settings};
use crate::summary::{ComfortReport, MILLI_G, comfort_report};

/// The CSV of `pts control simulate`.
pub const CSV_NAME: &str = "pts2d_control.csv";
/// Stem of the passive-vs-active figure.
pub const FIGURE_STEM: &str = "control_passive_vs_active";
/// The CSV of `pts control simulate --model 3d`.
pub const CSV_NAME_3D: &str = "pts3d_control.csv";
/// Stem of the passive-vs-active figure of `--model 3d`.
pub const FIGURE_STEM_3D: &str = "control3d_passive_vs_active";

/// Run `pts control …`.
pub fn run(args: &ControlArgs) -> Result<(), PtsError> {
    match &args.command {
        ControlCommand::Design(a) => run_design(a),
        ControlCommand::Simulate(a) => run_simulate(a),
        ControlCommand::Robustness(a) => run_robustness(a),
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
    /// Skyhook damping per unit mass `c` (1/s); skyhook only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skyhook_gain_per_s: Option<f64>,
    /// Leak corner of the velocity estimate (Hz); skyhook only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skyhook_leak_hz: Option<f64>,
    /// The LQG design; LQG only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lqg: Option<LqgReport>,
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

/// The LQG part of the design report.
#[derive(Debug, Serialize)]
pub struct LqgReport {
    /// Weights and noise levels.
    pub weights: LqgWeights,
    /// Doublings of the regulator's and the estimator's DARE.
    pub doublings: [usize; 2],
    /// Relative residuals of the two DARE solutions.
    pub relative_residuals: [f64; 2],
    /// `K_x` (N per plant state unit; states `[δy, δẏ, δF_1, δF_2]`).
    pub state_gain: Vec<Vec<f64>>,
    /// `K_ξ` (N per m/s; resonator states of `a_x`, then `a_z`).
    pub resonator_gain: Vec<Vec<f64>>,
    /// Kalman predictor gain `L` (state units per m/s²).
    pub estimator_gain: Vec<Vec<f64>>,
}

impl LqgReport {
    fn of(l: &Lqg) -> Self {
        LqgReport {
            weights: l.weights,
            doublings: [l.regulator.doublings, l.estimator.doublings],
            relative_residuals: [l.regulator.relative_residual, l.estimator.relative_residual],
            state_gain: rows(&l.state_gain),
            resonator_gain: rows(&l.resonator_gain),
            estimator_gain: rows(&l.estimator_gain),
        }
    }
}

/// A designed law.
enum Law {
    Skyhook(Box<Skyhook>),
    Lqg(Box<Lqg>),
}

impl Law {
    fn controller(&self) -> &DiscreteLti {
        match self {
            Law::Skyhook(s) => &s.controller,
            Law::Lqg(l) => &l.controller,
        }
    }
    fn name(&self) -> &'static str {
        match self {
            Law::Skyhook(_) => "skyhook",
            Law::Lqg(_) => "lqg",
        }
    }
}

fn design(
    model: &dyn mbs_runtime::Multibody,
    actuator: ActuatorParameters,
    controller: ControllerArg,
) -> Result<(DesignModel, Law), PtsError> {
    let d = DesignModel::new(model, actuator, 1.0 / SAMPLE_RATE_HZ)?;
    let law = match controller {
        ControllerArg::Skyhook => Law::Skyhook(Box::new(design_skyhook(&d)?)),
        ControllerArg::Lqg => Law::Lqg(Box::new(design_lqg(&d, &LqgWeights::default())?)),
    };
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
    let model = build_model(&args.model)?;
    let actuator = actuator_of(args.bandwidth);
    let (d, law) = design(model.as_ref(), actuator, args.controller)?;
    let k = law.controller();
    let report = DesignReport {
        controller: law.name(),
        sample_rate_hz: SAMPLE_RATE_HZ,
        actuator,
        force_to_acceleration: rows(d.force_to_acceleration()),
        skyhook_gain_per_s: match &law {
            Law::Skyhook(s) => Some(s.gain_per_s),
            Law::Lqg(_) => None,
        },
        skyhook_leak_hz: match &law {
            Law::Skyhook(s) => Some(s.leak_hz),
            Law::Lqg(_) => None,
        },
        lqg: match &law {
            Law::Skyhook(_) => None,
            Law::Lqg(l) => Some(LqgReport::of(l)),
        },
        law: k.to_json(),
        closed_loop_poles: closed_loop_poles(&d, k)?,
        margins: margins(&d, k)?,
        unstable_at_bandwidth_hz: bandwidth_stability_limit(&d, k)?,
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
    if let (Some(c), Some(leak)) = (r.skyhook_gain_per_s, r.skyhook_leak_hz) {
        t += &format!("skyhook gain c = {c:.4} 1/s, velocity leak {leak} Hz\n");
    }
    if let Some(l) = &r.lqg {
        let w = &l.weights;
        t += &format!(
            "LQG: internal model at {} Hz; weights q_a = {:e} per (m/s²)², q_ξ = {:e} per (m/s)², r = {:e} per N²; \
             Kalman noise σ_u = {} N, σ_y = {:e} m/s²; DARE doublings {:?}, relative residuals {:.1e} / {:.1e}\n",
            w.excitation_hz,
            w.acceleration_weight,
            w.resonator_weight,
            w.force_weight,
            w.process_noise_n,
            w.sensor_noise_mps2,
            l.doublings,
            l.relative_residuals[0],
            l.relative_residuals[1]
        );
        t += &format!("K_ξ [N per m/s] = {:?}\n", l.resonator_gain);
    }
    t += &format!("D = dA/dF [m/s² per N] = {:?}\n", r.force_to_acceleration);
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
    if let Some(e) = &r.law.e {
        s += &matrix(
            "E",
            "Anti-windup gain: add `E (sat(u_k) − u_k)` to `ξ_(k+1)` when the command offsets are clamped to the actuator limits (per N).",
            e,
        );
    }
    if let Some(h) = &r.law.headroom {
        s += &format!(
            "/// Headroom governor (`pts_model::control::headroom`): per command `i`, the utilisation\n\
             /// `r_i = u_i/upper_i` (`u_i ≥ 0`) or `u_i/lower_i` of the limits about the feedforward, its\n\
             /// peak `ρ_i` over the last `HEADROOM_WINDOW` samples, the leak\n\
             /// `ε_i ← clamp(ε_i + HEADROOM_GAIN (ρ_i − HEADROOM_ONSET), 0, HEADROOM_MAX_LEAK)`, and the\n\
             /// states `GOVERNED_STATES` of `ξ_(k+1)` less `C_ξ⁺ diag(ε) C_ξ ξ_(k+1)`, with `C_ξ` the\n\
             /// columns `GOVERNED_STATES` of `C`.\n\
             pub const GOVERNED_STATES: core::ops::Range<usize> = {}..{};\n\
             /// Peak window (samples): one excitation period.\npub const HEADROOM_WINDOW: usize = {};\n\
             /// Utilisation the governor holds the peak command at.\npub const HEADROOM_ONSET: f64 = {:e};\n\
             /// Integral gain (per sample per unit of utilisation).\npub const HEADROOM_GAIN: f64 = {:e};\n\
             /// Largest leak per sample.\npub const HEADROOM_MAX_LEAK: f64 = {:e};\n",
            h.states.start,
            h.states.end,
            h.window,
            h.settings.onset,
            h.settings.integral_gain,
            h.settings.max_leak_per_sample
        );
    }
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
    /// Largest excursion from the static share `max |F − F_static|` (N).
    pub max_dynamic_force_n: f64,
    /// Largest force rate between consecutive samples (N/s).
    pub max_force_rate_n_per_s: f64,
    /// Whether every force stayed inside the actuator's force limits.
    pub forces_within_limits: bool,
    /// Peak `|a_y|` of the cabin CoG (mg; 0 on the planar model).
    pub peak_lateral_mg: f64,
    /// Largest closing residual `max |c(y^b)|` over the samples (m).
    pub max_closing_residual_m: f64,
}

fn summarize(
    name: &str,
    run: &ControlTrajectory,
    actuator: &ActuatorParameters,
    share: f64,
) -> Result<RunSummary, PtsError> {
    let acc: Vec<(f64, f64, f64)> = run
        .samples
        .iter()
        .map(|s| (s.t, s.cabin_acceleration[0], s.cabin_acceleration[1]))
        .collect();
    let [lo, hi] = run.force_range_n();
    Ok(RunSummary {
        controller: name.to_owned(),
        comfort: comfort_report(run.comfort(), &acc)?,
        force_range_n: [lo, hi],
        max_dynamic_force_n: (hi - share).abs().max((share - lo).abs()),
        max_force_rate_n_per_s: run.max_force_rate_n_per_s(),
        forces_within_limits: lo >= actuator.force_min_n && hi <= actuator.force_max_n,
        peak_lateral_mg: run
            .samples
            .iter()
            .fold(0.0, |m: f64, s| m.max(s.lateral_acceleration.abs()))
            / MILLI_G,
        max_closing_residual_m: run
            .samples
            .iter()
            .fold(0.0, |m: f64, s| m.max(s.closing_residual)),
    })
}

/// The nominal model (Table 2) with the solver of `model`: controllers are designed on it.
fn nominal_of(model: &crate::cli::ModelArgs) -> Result<Box<dyn mbs_runtime::Multibody>, PtsError> {
    build_model(&crate::cli::ModelArgs {
        set: Vec::new(),
        solver: model.solver,
    })
}

/// The spatial model with the `--set` values applied.
fn build_spatial(
    args: &crate::cli::ModelArgs,
) -> Result<Box<dyn mbs_runtime::Multibody>, PtsError> {
    let mut model: Box<dyn mbs_runtime::Multibody> = match Solver::from(args.solver) {
        Solver::Generated => Box::new(Pts3dModel::new()),
        Solver::Generic => Box::new(crate::model3d::generic_model()?),
    };
    apply_settings(model.as_mut(), &args.set)?;
    Ok(model)
}

fn run_simulate(args: &ControlSimulateArgs) -> Result<(), PtsError> {
    let spatial = args.variant == ModelVariant::Spatial;
    let model = if spatial {
        build_spatial(&args.model)?
    } else {
        build_model(&args.model)?
    };
    let actuator = actuator_of(args.bandwidth);
    // Designed on the nominal planar model (Table 2) with the nominal actuators, run on the
    // model with the `--set` values and the `--bandwidth` actuators (the robustness check of
    // issue 18), planar or spatial (the proof on the detailed model).
    let nominal = nominal_of(&args.model)?;
    let mut laws = vec![
        design(
            nominal.as_ref(),
            ActuatorParameters::default(),
            ControllerArg::Skyhook,
        )?
        .1,
    ];
    if args.controller == ControllerArg::Lqg {
        laws.push(
            design(
                nominal.as_ref(),
                ActuatorParameters::default(),
                ControllerArg::Lqg,
            )?
            .1,
        );
    }
    let options = ControlOptions {
        t_end: args.t_end,
        actuator,
        noise_std: args.noise_mg * MILLI_G,
        seed: args.seed,
        ..ControlOptions::default()
    };
    let simulate = |law: Option<DiscreteLti>| {
        if spatial {
            simulate_controlled_spatial(model.as_ref(), law, &options)
        } else {
            simulate_controlled(model.as_ref(), law, &options)
        }
    };
    let mut runs = vec![("passive", simulate(None)?)];
    for law in &laws {
        runs.push((law.name(), simulate(Some(law.controller().clone()))?));
    }
    let share = runs[0].1.samples.first().map_or(0.0, |s| s.forces[0]);
    let summaries = runs
        .iter()
        .map(|(name, run)| summarize(name, run, &actuator, share))
        .collect::<Result<Vec<_>, _>>()?;
    let (csv_name, stem) = if spatial {
        (CSV_NAME_3D, FIGURE_STEM_3D)
    } else {
        (CSV_NAME, FIGURE_STEM)
    };
    let written = write_files(&args.out, &runs, csv_name, stem)?;
    if args.json {
        println!("{}", to_json(&summaries));
    } else {
        let mut t = format!(
            "chapter-5 scenario, {} nonlinear model, controllers at {} Hz (designed on the nominal planar model, 20 Hz actuators), actuators of the run {} Hz\n",
            if spatial {
                "spatial (pts3d; each planar actuator a pair, the command split over it)"
            } else {
                "planar"
            },
            SAMPLE_RATE_HZ,
            actuator.bandwidth_hz
        );
        for law in &laws {
            if let Law::Skyhook(s) = law {
                t += &format!("skyhook c = {:.3} 1/s\n", s.gain_per_s);
            }
        }
        let window = |v: Option<f64>| v.map_or_else(|| "n/a".to_owned(), |v| format!("{v:8.3}"));
        for s in &summaries {
            let c = &s.comfort.comfort;
            t += &format!(
                "{:8}: peak |a| 5–10 s {:>8} mg, RMS 5–10 s {:>8} mg, forces {:.0}…{:.0} N, max rate {:.0} N/s (within limits: {})\n",
                s.controller,
                window(c.peak_abs_acc_mg_5_10),
                window(c.rms_abs_acc_mg_5_10),
                s.force_range_n[0],
                s.force_range_n[1],
                s.max_force_rate_n_per_s,
                if s.forces_within_limits { "yes" } else { "no" }
            );
            if spatial {
                t += &format!(
                    "          peak |a_y| {:.3e} mg, max closing residual {:.2e} m\n",
                    s.peak_lateral_mg, s.max_closing_residual_m
                );
            }
            t += &s.comfort.iso_18738_1.render();
        }
        for p in written {
            t += &format!("wrote {}\n", p.display());
        }
        print!("{t}");
    }
    Ok(())
}

/// `pts control robustness --json`.
#[derive(Debug, Serialize)]
pub struct RobustnessReport {
    /// The controller.
    pub controller: &'static str,
    /// `common` (mass × one stiffness factor) or `corners` (2⁶).
    pub grid: &'static str,
    /// One entry per grid point.
    pub points: Vec<GridPoint>,
    /// The largest peak over the grid (mg).
    pub worst_peak_mg: f64,
    /// Design-model bandwidth (Hz) below which the loop is unstable (`None`: none found down
    /// to 0.01 Hz).
    pub unstable_at_bandwidth_hz: Option<f64>,
    /// Peak and RMS over 5–10 s of the nominal nonlinear run with 10 Hz actuators (mg).
    pub half_bandwidth_peak_rms_mg: [f64; 2],
}

fn run_robustness(args: &ControlRobustnessArgs) -> Result<(), PtsError> {
    let nominal = nominal_of(&args.model)?;
    let (d, law) = design(
        nominal.as_ref(),
        ActuatorParameters::default(),
        args.controller,
    )?;
    let grid = if args.corners {
        Grid::Corners
    } else {
        Grid::Common
    };
    let build = || build_model(&args.model);
    let options = ControlOptions::default();
    let points = run_grid(&build, law.controller(), grid, &options)?;
    let half = ControlOptions {
        actuator: actuator_of(Some(10.0)),
        ..options
    };
    let run = simulate_controlled(build()?.as_ref(), Some(law.controller().clone()), &half)?;
    let c = run.comfort();
    let report = RobustnessReport {
        controller: law.name(),
        grid: if args.corners { "corners" } else { "common" },
        worst_peak_mg: points.iter().map(|p| p.peak_mg).fold(0.0, f64::max),
        points,
        unstable_at_bandwidth_hz: bandwidth_stability_limit(&d, law.controller())?,
        half_bandwidth_peak_rms_mg: [
            c.peak_abs_acc_mg_5_10.unwrap_or(f64::NAN),
            c.rms_abs_acc_mg_5_10.unwrap_or(f64::NAN),
        ],
    };
    if args.json {
        println!("{}", to_json(&report));
        return Ok(());
    }
    let mut t = format!(
        "{} designed on the nominal model, chapter-5 scenario on the nonlinear model, grid {} (m_c, then {}):\n",
        report.controller,
        report.grid,
        crate::control::robustness::STIFFNESSES.join(", ")
    );
    for p in &report.points {
        t += &format!(
            "  m×{:.1} k×{:?}: peak {:7.3} mg, RMS {:7.3} mg, forces {:.0}…{:.0} N, linear |z|max {:.6}, cancellation needs {:.0} / {:.0} N\n",
            p.mass_factor,
            p.stiffness_factors,
            p.peak_mg,
            p.rms_mg,
            p.force_range_n[0],
            p.force_range_n[1],
            p.linear_spectral_radius,
            p.cancellation_amplitude_n[0],
            p.cancellation_amplitude_n[1]
        );
    }
    t += &format!(
        "worst peak over the grid: {:.3} mg; {} of {} points below 10 mg\n",
        report.worst_peak_mg,
        report.points.iter().filter(|p| p.peak_mg < 10.0).count(),
        report.points.len()
    );
    t += &format!(
        "10 Hz actuators (half the design's): peak {:.3} mg, RMS {:.3} mg\n",
        report.half_bandwidth_peak_rms_mg[0], report.half_bandwidth_peak_rms_mg[1]
    );
    t += &match report.unstable_at_bandwidth_hz {
        Some(b) => format!("design model: unstable below {b:.3} Hz actuator bandwidth\n"),
        None => "design model: stable for every actuator bandwidth down to 0.01 Hz\n".to_owned(),
    };
    print!("{t}");
    Ok(())
}

fn write_files(
    dir: &Path,
    runs: &[(&str, ControlTrajectory)],
    csv_name: &str,
    stem: &str,
) -> Result<Vec<PathBuf>, PtsError> {
    std::fs::create_dir_all(dir).map_err(|e| PtsError::io(dir, e))?;
    let mut csv = String::from("t_s");
    for (name, _) in runs {
        csv += &format!(",{name}_a_x_mps2,{name}_a_z_mps2,{name}_abs_a_mg");
    }
    for (name, _) in &runs[1..] {
        csv += &format!(",{name}_F_A1_N,{name}_F_A2_N,{name}_command_1_N,{name}_command_2_N");
    }
    csv.push('\n');
    let steps = runs.iter().map(|r| r.1.samples.len()).min().unwrap_or(0);
    for k in 0..steps {
        csv += &format!("{}", runs[0].1.samples[k].t);
        for (_, run) in runs {
            let s = &run.samples[k];
            csv += &format!(
                ",{:e},{:e},{:e}",
                s.cabin_acceleration[0],
                s.cabin_acceleration[1],
                s.abs_acc_mg()
            );
        }
        for (_, run) in &runs[1..] {
            let s = &run.samples[k];
            csv += &format!(
                ",{:e},{:e},{:e},{:e}",
                s.forces[0], s.forces[1], s.commands[0], s.commands[1]
            );
        }
        csv.push('\n');
    }
    let csv_path = dir.join(csv_name);
    write_atomically(&csv_path, &csv)?;
    let series: Vec<(&str, Vec<(f64, f64)>)> = runs
        .iter()
        .map(|(name, run)| {
            (
                *name,
                run.samples.iter().map(|s| (s.t, s.abs_acc_mg())).collect(),
            )
        })
        .collect();
    let refs: Vec<(&str, &[(f64, f64)])> = series.iter().map(|(n, v)| (*n, v.as_slice())).collect();
    let mut written = vec![csv_path];
    written.extend(write_comparison(dir, stem, &refs)?);
    Ok(written)
}
