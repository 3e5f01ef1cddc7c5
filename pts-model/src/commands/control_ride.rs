//! `pts ride --model 3d --controller skyhook|lqg`: the ride passive and active, both in the
//! closed-loop simulation at the controller's 1 kHz, with the figures per axis (peak, RMS,
//! ISO 18738-1) for both, one CSV, one figure with both, and the summary.
//!
//! The controller is designed on the nominal planar model (20 Hz actuators), as for the
//! chapter-5 runs. The LQG's internal model is a resonator pair at one frequency; on a ride
//! the rails excite at `v/λ`, which moves with the speed, so the resonators are tuned to the
//! ride's constant-speed excitation `v_max/λ_R` (the longest phase of the ride, and the one
//! the profile knows in advance); during acceleration and braking the excitation sweeps
//! through lower frequencies and the LQG acts there through its damping part only.

use serde::Serialize;

use super::to_json;
use crate::cli::{ControllerArg, RideArgs};
use crate::control::actuator::ActuatorParameters;
use crate::control::design::{DesignModel, SAMPLE_RATE_HZ, design_skyhook};
use crate::control::figure::write_comparison;
use crate::control::lqg::{LqgWeights, design_lqg};
use crate::control::ride::{AxisIso, ControlledRide, ride_controlled};
use crate::control::simulation::ControlOptions;
use crate::error::PtsError;
use crate::model3d::parameter;
use crate::results::ResultDir;
use crate::ride::profile::TravelProfile;
use crate::ride::run::{AxisComfort, RideOptions};

/// The CSV of a controlled ride.
pub const CSV_NAME: &str = "ride_control.csv";
/// Stem of the passive-vs-active figure of a ride.
pub const FIGURE_STEM: &str = "ride_passive_vs_active";
/// The summary file.
pub const SUMMARY_NAME: &str = "ride_control_summary.json";

/// One ride's figures.
#[derive(Debug, Serialize)]
pub struct RideRunSummary {
    /// `passive` or the controller.
    pub controller: String,
    /// Peak and RMS per axis over the whole ride (mg; z relative to `a_ref`).
    pub axes: Vec<AxisComfort>,
    /// ISO 18738-1 per axis over the whole ride (x, y: W_d; z: W_k).
    pub iso_18738_1: Vec<AxisIso>,
    /// Smallest and largest planar actuator force (pair sums) over the ride (N).
    pub force_range_n: [f64; 2],
    /// Largest force rate between consecutive samples (N/s).
    pub max_force_rate_n_per_s: f64,
    /// Where the sledge ends (m).
    pub final_height_m: f64,
    /// Largest closing residual over the samples (m).
    pub max_closing_residual_m: f64,
}

impl RideRunSummary {
    fn of(controller: &str, ride: &ControlledRide) -> Result<Self, PtsError> {
        Ok(RideRunSummary {
            controller: controller.to_owned(),
            axes: ride.axes(),
            iso_18738_1: ride.iso_18738_1()?,
            force_range_n: ride.trajectory.force_range_n(),
            max_force_rate_n_per_s: ride.trajectory.max_force_rate_n_per_s(),
            final_height_m: ride.samples.last().map_or(0.0, |s| s.travel.0),
            max_closing_residual_m: ride
                .samples
                .iter()
                .fold(0.0, |m: f64, s| m.max(s.closing_residual)),
        })
    }
}

/// The summary of `pts ride --controller …`.
#[derive(Debug, Serialize)]
pub struct RideControlSummary {
    /// Ride height (m), profile duration (s), peak speed (m/s).
    pub height_m: f64,
    /// Duration of the profile (s); the run lasts 1 s longer.
    pub duration_s: f64,
    /// Peak speed of the profile (m/s).
    pub peak_speed_m_s: f64,
    /// The rails' wavelength `λ_R` (m).
    pub wavelength_m: f64,
    /// The constant-speed excitation `v_max/λ_R` (Hz).
    pub excitation_hz: f64,
    /// Frequency of the LQG's internal model (Hz); `None` for the skyhook.
    pub internal_model_hz: Option<f64>,
    /// The passive, then the active ride.
    pub runs: Vec<RideRunSummary>,
}

/// Ride `model` (rails set) along `profile` passive and with `kind`, write the files.
pub fn run(
    args: &RideArgs,
    model: &dyn mbs_runtime::Multibody,
    profile: TravelProfile,
    kind: ControllerArg,
) -> Result<(), PtsError> {
    let wavelength = parameter(model, "lambda_R")?;
    let excitation_hz = profile.peak_speed() / wavelength;
    let nominal = crate::solver::generated_model();
    let design = DesignModel::new(
        &nominal,
        ActuatorParameters::default(),
        1.0 / SAMPLE_RATE_HZ,
    )?;
    let (law, internal_model_hz) = match kind {
        ControllerArg::Skyhook => (design_skyhook(&design)?.controller, None),
        ControllerArg::Lqg => {
            let weights = LqgWeights {
                excitation_hz,
                ..LqgWeights::default()
            };
            (
                design_lqg(&design, &weights)?.controller,
                Some(excitation_hz),
            )
        }
    };
    let name = match kind {
        ControllerArg::Skyhook => "skyhook",
        ControllerArg::Lqg => "lqg",
    };
    let options = ControlOptions::default();
    let settle = RideOptions::default().settle_s;
    let passive = ride_controlled(model, &profile, None, settle, &options)?;
    let active = ride_controlled(model, &profile, Some(law), settle, &options)?;
    let mut out = ResultDir::prepare(&args.out)?;
    out.write_with(CSV_NAME, |w| {
        writeln!(
            w,
            "t_s,z_m,v_m_s,a_ref_m_s2,passive_a_x_m_s2,passive_a_y_m_s2,passive_a_z_m_s2,{name}_a_x_m_s2,{name}_a_y_m_s2,{name}_a_z_m_s2,{name}_F_A1_N,{name}_F_A2_N"
        )?;
        for ((p, a), c) in passive
            .samples
            .iter()
            .zip(&active.samples)
            .zip(&active.trajectory.samples)
        {
            let ([px, py, pz], [ax, ay, az]) = (p.cabin_acceleration, a.cabin_acceleration);
            writeln!(
                w,
                "{},{},{},{},{px:e},{py:e},{pz:e},{ax:e},{ay:e},{az:e},{:e},{:e}",
                p.t, p.travel.0, p.travel.1, p.set_point.2, c.forces[0], c.forces[1]
            )?;
        }
        Ok(())
    })?;
    let series = |ride: &ControlledRide| -> Vec<(f64, f64)> {
        ride.trajectory
            .samples
            .iter()
            .map(|s| (s.t, s.abs_acc_mg()))
            .collect()
    };
    let (sp, sa) = (series(&passive), series(&active));
    let figures = write_comparison(
        out.path(),
        FIGURE_STEM,
        &[("passive", sp.as_slice()), (name, sa.as_slice())],
    )?;
    let summary = RideControlSummary {
        height_m: profile.at(profile.duration()).position,
        duration_s: profile.duration(),
        peak_speed_m_s: profile.peak_speed(),
        wavelength_m: wavelength,
        excitation_hz,
        internal_model_hz,
        runs: vec![
            RideRunSummary::of("passive", &passive)?,
            RideRunSummary::of(name, &active)?,
        ],
    };
    let text = to_json(&summary);
    out.write_with(SUMMARY_NAME, |w| w.write_all(text.as_bytes()))?;
    let dir = out.path().to_path_buf();
    out.finish(std::env::args().collect(), &summary)?;
    if args.json {
        return super::print_stdout(&text);
    }
    let mut report = format!(
        "ride of {:.2} m in {:.3} s (peak speed {:.3} m/s), rails λ = {} m: constant-speed excitation {:.3} Hz; {}\n",
        summary.height_m,
        summary.duration_s,
        summary.peak_speed_m_s,
        wavelength,
        excitation_hz,
        match internal_model_hz {
            Some(f) => format!("LQG internal model at {f:.3} Hz"),
            None => "skyhook (no internal model)".to_owned(),
        }
    );
    let mg = |v: Option<f64>| v.map_or_else(|| "n/a".to_owned(), |v| format!("{v:.3}"));
    for r in &summary.runs {
        report += &format!(
            "{}: forces {:.0}…{:.0} N, max rate {:.0} N/s\n",
            r.controller, r.force_range_n[0], r.force_range_n[1], r.max_force_rate_n_per_s
        );
        for (a, iso) in r.axes.iter().zip(&r.iso_18738_1) {
            report += &format!(
                "  a_{}: peak {:.3} mg, RMS {:.3} mg; ISO 18738-1 ({}) max p-p {} mg, A95 p-p {} mg\n",
                a.axis,
                a.peak_mg,
                a.rms_mg,
                iso.weighting,
                mg(iso.max_peak_to_peak_mg),
                mg(iso.a95_peak_to_peak_mg)
            );
        }
    }
    for p in figures {
        report += &format!("wrote {}\n", p.display());
    }
    report += &format!("files in {}\n", dir.display());
    super::print_stdout(&report)
}
