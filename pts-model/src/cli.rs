//! The command line of `pts` (clap). Malformed options exit with 2 (clap's usage error code);
//! the checks clap cannot do (a positive horizon, a known `--set` name) exit with 2 too, see
//! [`crate::error::PtsError::Usage`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::simulation::Formulation;
use crate::solver::{Solver, parse_setting};

/// `pts`: the rope-free lift cabin of Missler et al., simulated and analysed.
#[derive(Debug, Parser)]
#[command(name = "pts", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the chapter-5 scenario (Figs. 5 and 6): CSV, figures and a comfort summary.
    Simulate(SimulateArgs),
    /// Eq. 4: the inputs that hold the reference configuration, and the rest position under
    /// the paper's rounded inputs.
    Equilibrium(AnalysisArgs),
    /// Natural frequencies and damping ratios about the equilibrium.
    Modes(AnalysisArgs),
    /// Time the generated model against the generic solver, side by side in one process
    /// (medians of interleaved rounds): the six quantities, one closed-loop right-hand side,
    /// the whole scenario.
    Bench(BenchArgs),
    /// Active cabin damping (issue 18): design a controller on the linearized model, or run it
    /// on the nonlinear model beside the passive cabin.
    Control(ControlArgs),
    /// A whole ride of the spatial model (`--model 3d`): jerk-limited travel over wavy rails
    /// with joints and motor ripple; CSV, figures of the cabin acceleration and the travel,
    /// JSON summary with comfort figures per axis; `--sweep` runs constant speeds instead.
    Ride(RideArgs),
    /// Work–precision diagram of the chapter-5 scenario: error of the end state against a
    /// tight reference vs. wall time, per integrator and formulation (CSV, PNG, SVG, table).
    WorkPrecision(WorkPrecisionArgs),
    /// The model as an FMI 3.0 FMU (model exchange and co-simulation) with the chapter-5
    /// scenario inside, for Simulink, Modelica tools and FMPy.
    Fmu(crate::commands::fmu::FmuArgs),
}

/// Options of `pts control`.
#[derive(Debug, Args)]
pub struct ControlArgs {
    /// `design` or `simulate`.
    #[command(subcommand)]
    pub command: ControlCommand,
}

/// The subcommands of `pts control`.
#[derive(Debug, Subcommand)]
pub enum ControlCommand {
    /// Gains, closed-loop poles and margins at each actuator input.
    Design(ControlDesignArgs),
    /// The chapter-5 scenario passive and active: CSV, one figure, the comfort summaries.
    Simulate(ControlSimulateArgs),
    /// The controller designed on the nominal model, run with the cabin mass and the
    /// stiffnesses at ±20 % (peak and RMS over 5–10 s per grid point), and the actuator
    /// bandwidth at which the loop fails.
    Robustness(ControlRobustnessArgs),
}

/// Options of `pts control robustness`.
#[derive(Debug, Args)]
pub struct ControlRobustnessArgs {
    /// The controller.
    #[arg(long, value_enum, default_value_t = ControllerArg::Lqg)]
    pub controller: ControllerArg,
    /// Vary the mass and each stiffness independently (2⁶ corners) instead of the mass and
    /// one common stiffness factor (3 × 3).
    #[arg(long)]
    pub corners: bool,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The solver (the `--set` values are the grid's; any given are applied first).
    #[command(flatten)]
    pub model: ModelArgs,
}

/// `--controller` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// Vertical skyhook damping on the measured cabin acceleration (both actuators alike).
    Skyhook,
    /// LQG with an internal model of the 1 Hz rail excitation (Kalman filter on the
    /// accelerometers, resonators at 1 Hz, DARE solved in the project).
    Lqg,
}

/// Options of `pts control design`.
#[derive(Debug, Args)]
pub struct ControlDesignArgs {
    /// The controller.
    #[arg(long, value_enum, default_value_t = ControllerArg::Skyhook)]
    pub controller: ControllerArg,
    /// Actuator bandwidth (Hz; default 20).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub bandwidth: Option<f64>,
    /// Also write the sampled law as Rust constants to this file.
    #[arg(long, value_name = "FILE")]
    pub emit_rust: Option<PathBuf>,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The model.
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Options of `pts control simulate`.
#[derive(Debug, Args)]
pub struct ControlSimulateArgs {
    /// The controller (designed on the nominal model, run on the `--set` model); `lqg` also
    /// runs the skyhook, so that the figure and the summaries show all three.
    #[arg(long, value_enum, default_value_t = ControllerArg::Skyhook)]
    pub controller: ControllerArg,
    /// End time (s).
    #[arg(
        long,
        default_value_t = 10.0,
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    pub t_end: f64,
    /// Actuator bandwidth of the run (Hz; default 20, the design's).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub bandwidth: Option<f64>,
    /// Accelerometer noise, standard deviation per axis (mg).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub noise_mg: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Directory for the CSV and the figure (created if missing).
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
    /// Print the summaries as one JSON array.
    #[arg(long)]
    pub json: bool,
    /// The model the controller runs on: the planar model it was designed on (`2d`) or the
    /// detailed spatial model (`3d`: each planar actuator is a pair, the command split over
    /// it; the sensor reads the spatial cabin's in-plane acceleration).
    #[arg(long = "model", value_enum, default_value_t = ModelVariant::Planar)]
    pub variant: ModelVariant,
    /// The model.
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Options of `pts bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Seed of the random states (default: the report's fixed seed).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// Options of `pts ride`.
#[derive(Debug, Args)]
pub struct RideArgs {
    /// The model: only `3d` has a travel.
    #[arg(long = "model", value_enum, default_value_t = ModelVariant::Spatial)]
    pub variant: ModelVariant,
    /// Ride height (m).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub height: f64,
    /// Speed limit of the profile (m/s).
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub speed: f64,
    /// Acceleration limit (m/s²).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub accel: f64,
    /// Jerk limit (m/s³).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub jerk: f64,
    /// Rail waviness wavelength (m; sets `lambda_R`).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub wavelength: f64,
    /// Frontal (x) waviness amplitude of both rails (mm; `A_xl`, `A_xr`). The paper's 3 mm
    /// rail unevenness as peak-to-peak.
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
    pub amplitude_x_mm: f64,
    /// Lateral (y) waviness amplitude of both rails (mm; `A_yl`, `A_yr`), the right rail a
    /// quarter wave behind the left (`phi_r = −π/2`).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub amplitude_y_mm: f64,
    /// Rail joint step in both directions of both rails, every rail length of 5 m: each rail
    /// piece starts this much further out than the previous one ended (mm; `h_Sxl`, `h_Sxr`,
    /// `h_Syl`, `h_Syr`), smoothed over `w_J` = 5 mm.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub joint_mm: f64,
    /// Rail joint kink in both directions of both rails: the slope change at every joint (mrad;
    /// `kappa_xl`, `kappa_xr`, `kappa_yl`, `kappa_yr`).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub kink_mrad: f64,
    /// Motor force ripple amplitude (N; `A_mr`), pole pitch `lambda_m`.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub ripple_n: f64,
    /// Instead of one ride: constant-speed runs at `FROM:TO:COUNT` speeds (m/s), each
    /// `--sweep-duration` long, comfort figures over its second half.
    #[arg(long, value_name = "FROM:TO:COUNT")]
    pub sweep: Option<String>,
    /// Duration of each constant-speed run of `--sweep` (s).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub sweep_duration: f64,
    /// Output sample rate (Hz).
    #[arg(long, default_value_t = 1000.0, allow_negative_numbers = true)]
    pub rate: f64,
    /// Also ride with this controller (designed on the planar model, its internal model tuned
    /// to the ride's constant-speed excitation `v/λ`) and compare it with the passive ride
    /// (both in the closed-loop simulation at the controller's 1 kHz).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// Directory for the CSV, the figures and the summary (created if missing).
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The model (the `--set` values are applied after the rail options).
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Options of `pts work-precision`.
#[derive(Debug, Args)]
pub struct WorkPrecisionArgs {
    /// End time of every run (s).
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub t_end: f64,
    /// Loosest relative tolerance of the ladder (10^-k down to `--tightest`).
    #[arg(long, value_name = "RTOL", default_value_t = 1e-4)]
    pub loosest: f64,
    /// Tightest relative tolerance of the ladder.
    #[arg(long, value_name = "RTOL", default_value_t = 1e-12)]
    pub tightest: f64,
    /// Directory for `work_precision.csv`, `.png`, `.svg` and `manifest.json`.
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: std::path::PathBuf,
    /// Print the result as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Override a spec parameter of the generated model (repeatable), e.g. `--set k_A=1e9`.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    pub set: Vec<(String, f64)>,
}

/// Which model to build.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Override a spec parameter (repeatable), e.g. `--set m_c=1200`.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    pub set: Vec<(String, f64)>,
    /// The implementation of the equations of motion.
    #[arg(long, value_enum, default_value_t = SolverArg::Generated)]
    pub solver: SolverArg,
}

/// `--solver` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SolverArg {
    /// Generated at compile time by `#[derive(Multibody)]`.
    Generated,
    /// The generic run-time solver.
    Generic,
}

impl From<SolverArg> for Solver {
    fn from(value: SolverArg) -> Self {
        match value {
            SolverArg::Generated => Solver::Generated,
            SolverArg::Generic => Solver::Generic,
        }
    }
}

/// `--model` values: which PTS model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelVariant {
    /// The planar design model (`specs/pts2d.toml`, MODEL.md).
    #[value(name = "2d")]
    Planar,
    /// The detailed spatial model (`specs/pts3d.toml`, MODEL3D.md).
    #[value(name = "3d")]
    Spatial,
}

/// `--formulation` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormulationArg {
    /// Coordinate partitioning in the six minimal coordinates.
    Partitioned,
    /// Lagrange multipliers in the ten open-loop coordinates.
    Multipliers,
}

impl From<FormulationArg> for Formulation {
    fn from(value: FormulationArg) -> Self {
        match value {
            FormulationArg::Partitioned => Formulation::Partitioned,
            FormulationArg::Multipliers => Formulation::Multipliers,
        }
    }
}

/// `--integrator` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// DOP853 (Dormand–Prince 5(4) at loose tolerances or on a model stiff on the sample
    /// grid), switching to Radau IIA 5 when its stiffness test fires.
    Auto,
    /// Dormand–Prince 5(4) (explicit) throughout.
    Dopri5,
    /// Dormand–Prince 8(5,3) (explicit, eighth order, for tight tolerances) throughout.
    Dop853,
    /// Radau IIA 5 (implicit, L-stable) throughout.
    Radau5,
}

impl From<IntegratorArg> for mbs_runtime::Method {
    fn from(value: IntegratorArg) -> Self {
        match value {
            IntegratorArg::Auto => mbs_runtime::Method::Auto,
            IntegratorArg::Dopri5 => mbs_runtime::Method::DormandPrince,
            IntegratorArg::Dop853 => mbs_runtime::Method::Dop853,
            IntegratorArg::Radau5 => mbs_runtime::Method::Radau5,
        }
    }
}

/// Options of `pts simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// End time (s).
    #[arg(
        long,
        default_value_t = 10.0,
        value_name = "SECONDS",
        allow_negative_numbers = true
    )]
    pub t_end: f64,
    /// Output sample rate (Hz).
    #[arg(
        long,
        default_value_t = 1000.0,
        value_name = "HZ",
        allow_negative_numbers = true
    )]
    pub rate: f64,
    /// Directory for the CSV and the figures (created if missing).
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
    /// How the closed loops are handled.
    #[arg(long, value_enum, default_value_t = FormulationArg::Partitioned)]
    pub formulation: FormulationArg,
    /// The integrator: `auto` runs DOP853 (Dormand–Prince 5(4) at rtol above 1e-8, or when
    /// the model is stiff on the sample grid) and switches to Radau IIA 5 when the step size
    /// is limited by stability (a stiff coupling, e.g. `--set k_A=1e12`).
    #[arg(long, value_enum, default_value_t = IntegratorArg::Auto)]
    pub integrator: IntegratorArg,
    /// Relative tolerance of the integrator's error control, per state component [default:
    /// 1e-8 for the planar model, which gives its comfort figures to ~1e-9 mg (see the
    /// README); 1e-10 for the spatial one].
    #[arg(long, value_name = "RTOL", allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the integrator's error control (m, rad, m/s, rad/s, filter
    /// states) [default: 1e-10 planar, 1e-12 spatial].
    #[arg(long, value_name = "ATOL", allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Which model: the planar design model of MODEL.md (`2d`) or the detailed spatial model
    /// of MODEL3D.md (`3d`).
    #[arg(long = "model", value_enum, default_value_t = ModelVariant::Planar)]
    pub variant: ModelVariant,
    /// The model.
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Options of `pts equilibrium` and `pts modes`.
#[derive(Debug, Args)]
pub struct AnalysisArgs {
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Which model: the planar design model of MODEL.md (`2d`) or the detailed spatial model
    /// of MODEL3D.md (`3d`).
    #[arg(long = "model", value_enum, default_value_t = ModelVariant::Planar)]
    pub variant: ModelVariant,
    /// The model.
    #[command(flatten)]
    pub model: ModelArgs,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_run() {
        let cli = Cli::try_parse_from(["pts", "simulate"]).unwrap();
        let Command::Simulate(args) = cli.command else {
            panic!("not simulate")
        };
        assert_eq!((args.t_end, args.rate), (10.0, 1000.0));
        assert_eq!(args.out, PathBuf::from("results"));
        assert_eq!(args.formulation, FormulationArg::Partitioned);
        assert!(args.model.set.is_empty() && !args.json);
        // Unset tolerances: each model's library default (the commands fill them in).
        assert_eq!((args.rtol, args.atol), (None, None));
        assert_eq!(args.integrator, IntegratorArg::Auto);
    }

    #[test]
    fn model_option_selects_the_planar_or_the_spatial_model() {
        let cli = Cli::try_parse_from(["pts", "modes"]).unwrap();
        let Command::Modes(args) = cli.command else {
            panic!("not modes")
        };
        assert_eq!(args.variant, ModelVariant::Planar);
        let cli = Cli::try_parse_from(["pts", "simulate", "--model", "3d"]).unwrap();
        let Command::Simulate(args) = cli.command else {
            panic!("not simulate")
        };
        assert_eq!(args.variant, ModelVariant::Spatial);
        let error = Cli::try_parse_from(["pts", "equilibrium", "--model", "4d"]).unwrap_err();
        assert_eq!(error.exit_code(), 2);
    }

    #[test]
    fn malformed_options_are_usage_errors() {
        for args in [
            &["pts"][..],
            &["pts", "simulate", "--rate", "fast"],
            &["pts", "simulate", "--set", "m_c"],
            &["pts", "simulate", "--set", "m_c=heavy"],
            &["pts", "simulate", "--solver", "magic"],
            &["pts", "simulate", "--formulation", "lagrange"],
            &["pts", "modes", "--t-end", "3"],
            &["pts", "fly"],
        ] {
            let error = Cli::try_parse_from(args).unwrap_err();
            assert_eq!(error.exit_code(), 2, "{args:?}");
        }
        let cli =
            Cli::try_parse_from(["pts", "modes", "--set", "k_A=2e6", "--set", "m_c=900"]).unwrap();
        let Command::Modes(args) = cli.command else {
            panic!("not modes")
        };
        assert_eq!(
            args.model.set,
            vec![("k_A".to_string(), 2e6), ("m_c".to_string(), 900.0)]
        );
    }
}
