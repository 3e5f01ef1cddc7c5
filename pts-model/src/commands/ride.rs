//! `pts ride --model 3d`: one jerk-limited ride, or a constant-speed sweep (`--sweep`), of the
//! spatial model over wavy rails with joints and motor ripple; with `--controller`, the ride
//! passive and active (`control_ride`).

use serde::Serialize;

use super::{print_stdout, to_json};
use crate::cli::{ModelVariant, RideArgs};
use crate::error::PtsError;
use crate::model3d::modes::named_modes;
use crate::model3d::statics::holding_input_vector;
use crate::model3d::{Pts3dModel, generic_model};
use crate::plot::{Figure, write_png_and_svg};
use crate::results::ResultDir;
use crate::ride::profile::TravelProfile;
use crate::ride::run::{ConstantSpeedResponse, RideOptions, constant_speed, ride};
use crate::solver::{Solver, apply_settings};

/// The ride's CSV.
pub const RIDE_CSV: &str = "ride.csv";
/// The sweep's CSV.
pub const SWEEP_CSV: &str = "ride_sweep.csv";

/// The model with the rail options and then the `--set` values applied.
fn build(args: &RideArgs) -> Result<Box<dyn mbs_runtime::Multibody>, PtsError> {
    if args.variant != ModelVariant::Spatial {
        return Err(PtsError::Usage(
            "`pts ride` needs `--model 3d`: the planar model has no travel".to_owned(),
        ));
    }
    let mut model: Box<dyn mbs_runtime::Multibody> = match Solver::from(args.model.solver) {
        Solver::Generated => Box::new(Pts3dModel::new()),
        Solver::Generic => Box::new(generic_model()?),
    };
    let rails = [
        ("lambda_R", args.wavelength),
        ("A_xl", args.amplitude_x_mm * 1e-3),
        ("A_xr", args.amplitude_x_mm * 1e-3),
        ("A_yl", args.amplitude_y_mm * 1e-3),
        ("A_yr", args.amplitude_y_mm * 1e-3),
        ("phi_r", -std::f64::consts::FRAC_PI_2),
        ("h_Sxl", args.joint_mm * 1e-3),
        ("h_Sxr", args.joint_mm * 1e-3),
        ("h_Syl", args.joint_mm * 1e-3),
        ("h_Syr", args.joint_mm * 1e-3),
        ("kappa_xl", args.kink_mrad * 1e-3),
        ("kappa_xr", args.kink_mrad * 1e-3),
        ("kappa_yl", args.kink_mrad * 1e-3),
        ("kappa_yr", args.kink_mrad * 1e-3),
        ("A_mr", args.ripple_n),
    ];
    for (name, value) in rails {
        model.set_parameter(name, value).map_err(|e| {
            PtsError::Usage(format!("rail option for `{name}` = {value} rejected: {e}"))
        })?;
    }
    apply_settings(model.as_mut(), &args.model.set)?;
    Ok(model)
}

/// The summary of a sweep.
#[derive(Debug, Serialize)]
struct SweepSummary {
    wavelength_m: f64,
    /// `(speed [m/s], excitation v/λ [Hz], figures)`.
    points: Vec<(f64, f64, ConstantSpeedResponse)>,
    /// The speed of the largest a_x amplitude at v/λ and its excitation frequency.
    peak_speed_m_s: f64,
    peak_excitation_hz: f64,
    /// The modes below 10 Hz (Hz, main direction), for comparison.
    modes_below_10_hz: Vec<(f64, String)>,
}

/// Parse `FROM:TO:COUNT`.
fn parse_sweep(text: &str) -> Result<Vec<f64>, PtsError> {
    let bad = || PtsError::Usage(format!("--sweep expects FROM:TO:COUNT (m/s), got `{text}`"));
    let parts: Vec<&str> = text.split(':').collect();
    let [from, to, count] = parts.as_slice() else {
        return Err(bad());
    };
    let (from, to): (f64, f64) = (
        from.parse().map_err(|_| bad())?,
        to.parse().map_err(|_| bad())?,
    );
    let count: usize = count.parse().map_err(|_| bad())?;
    if !(from > 0.0 && to >= from && to.is_finite() && (1..=200).contains(&count)) {
        return Err(bad());
    }
    Ok((0..count)
        .map(|i| {
            if count == 1 {
                from
            } else {
                from + (to - from) * i as f64 / (count - 1) as f64
            }
        })
        .collect())
}

/// Run and write the files.
pub fn run(args: &RideArgs) -> Result<(), PtsError> {
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 1e5) {
        return Err(PtsError::Usage(format!(
            "--rate must be in (0, 1e5] Hz, got {}",
            args.rate
        )));
    }
    let model = build(args)?;
    let options = RideOptions {
        rate_hz: args.rate,
        ..RideOptions::default()
    };
    if let (Some(_), Some(_)) = (&args.sweep, args.controller) {
        return Err(PtsError::Usage(
            "--controller compares one ride passive and active; it does not combine with --sweep"
                .to_owned(),
        ));
    }
    if let Some(sweep) = &args.sweep {
        let speeds = parse_sweep(sweep)?;
        if !(args.sweep_duration.is_finite() && args.sweep_duration > 0.0) {
            return Err(PtsError::Usage(
                "--sweep-duration must be positive".to_owned(),
            ));
        }
        let mut out = ResultDir::prepare(&args.out)?;
        let mut points = Vec::new();
        for &v in &speeds {
            let figures = constant_speed(
                model.as_ref(),
                v,
                v / args.wavelength,
                args.sweep_duration,
                args.sweep_duration / 2.0,
                &options,
            )?;
            points.push((v, v / args.wavelength, figures));
        }
        let (peak_speed, peak_excitation) = points
            .iter()
            .max_by(|a, b| a.2.harmonic_mg[0].total_cmp(&b.2.harmonic_mg[0]))
            .map_or((0.0, 0.0), |p| (p.0, p.1));
        let u = holding_input_vector(model.as_ref())?;
        let modes_below_10_hz = named_modes(model.as_ref(), &u)?
            .into_iter()
            .filter(|m| m.frequency_hz < 10.0)
            .map(|m| (m.frequency_hz, m.direction))
            .collect();
        out.write_with(SWEEP_CSV, |w| {
            writeln!(
                w,
                "speed_m_s,excitation_hz,harmonic_x_mg,harmonic_y_mg,harmonic_z_mg,peak_x_mg,rms_x_mg,peak_y_mg,rms_y_mg,peak_z_mg,rms_z_mg"
            )?;
            for (v, f, r) in &points {
                let (a, h) = (&r.axes, r.harmonic_mg);
                writeln!(
                    w,
                    "{v},{f},{},{},{},{},{},{},{},{},{}",
                    h[0], h[1], h[2],
                    a[0].peak_mg, a[0].rms_mg, a[1].peak_mg, a[1].rms_mg, a[2].peak_mg, a[2].rms_mg
                )?;
            }
            Ok(())
        })?;
        let curve: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.2.harmonic_mg[0])).collect();
        write_png_and_svg(
            &Figure {
                title: "Constant-speed runs over wavy rails: cabin a_x at v/λ vs speed",
                x_label: "speed v [m/s]",
                y_label: "amplitude of a_x at v/λ [mg]",
                samples: &curve,
                series_label: "a_x amplitude at v/λ (second half of each run)",
                limit: None,
            },
            &mut out,
            "ride_sweep_x",
        )?;
        let summary = SweepSummary {
            wavelength_m: args.wavelength,
            points,
            peak_speed_m_s: peak_speed,
            peak_excitation_hz: peak_excitation,
            modes_below_10_hz,
        };
        let text = to_json(&summary);
        out.write_with("ride_sweep_summary.json", |w| w.write_all(text.as_bytes()))?;
        out.finish(std::env::args().collect(), &summary)?;
        return if args.json {
            print_stdout(&text)
        } else {
            let mut report = format!(
                "speed sweep, λ = {} m: largest a_x at v/λ for v = {:.3} m/s (v/λ = {:.3} Hz)\nmodes below 10 Hz:\n",
                args.wavelength, summary.peak_speed_m_s, summary.peak_excitation_hz
            );
            for (f, d) in &summary.modes_below_10_hz {
                report += &format!("  {f:.4} Hz  {d}\n");
            }
            print_stdout(&report)
        };
    }
    let profile = TravelProfile::new(args.height, args.speed, args.accel, args.jerk)?;
    if let Some(controller) = args.controller {
        return super::control_ride::run(args, model.as_ref(), profile, controller);
    }
    let mut out = ResultDir::prepare(&args.out)?;
    let (samples, summary) = ride(model.as_ref(), profile, &options)?;
    out.write_with(RIDE_CSV, |w| {
        writeln!(w, "t_s,z_m,v_m_s,z_ref_m,v_ref_m_s,a_ref_m_s2,a_x_m_s2,a_y_m_s2,a_z_m_s2,closing_residual_m")?;
        for s in &samples {
            let [x, y, z] = s.cabin_acceleration;
            writeln!(
                w,
                "{},{},{},{},{},{},{x:e},{y:e},{z:e},{:e}",
                s.t, s.travel.0, s.travel.1, s.set_point.0, s.set_point.1, s.set_point.2, s.closing_residual
            )?;
        }
        Ok(())
    })?;
    let mg = crate::summary::MILLI_G;
    let series = |k: usize| -> Vec<(f64, f64)> {
        samples
            .iter()
            .map(|s| {
                let a = if k == 2 {
                    s.cabin_acceleration[2] - s.set_point.2
                } else {
                    s.cabin_acceleration[k]
                };
                (s.t, a / mg)
            })
            .collect()
    };
    for (k, (stem, title)) in [
        (
            "ride_cabin_ax",
            "Cabin CoG acceleration a_x during the ride",
        ),
        (
            "ride_cabin_ay",
            "Cabin CoG acceleration a_y during the ride",
        ),
        (
            "ride_cabin_az",
            "Cabin CoG acceleration a_z − a_ref during the ride",
        ),
    ]
    .iter()
    .enumerate()
    {
        let data = series(k);
        write_png_and_svg(
            &Figure {
                title,
                x_label: "t [s]",
                y_label: "acceleration [mg]",
                samples: &data,
                series_label: stem,
                limit: Some((crate::summary::COMFORT_LIMIT_MG, "10 mg")),
            },
            &mut out,
            stem,
        )?;
    }
    let travel: Vec<(f64, f64)> = samples.iter().map(|s| (s.t, s.travel.1)).collect();
    write_png_and_svg(
        &Figure {
            title: "Travel profile: sledge speed",
            x_label: "t [s]",
            y_label: "v [m/s]",
            samples: &travel,
            series_label: "sledge speed",
            limit: None,
        },
        &mut out,
        "ride_travel",
    )?;
    let text = to_json(&summary);
    out.write_with("ride_summary.json", |w| w.write_all(text.as_bytes()))?;
    out.finish(std::env::args().collect(), &summary)?;
    if args.json {
        print_stdout(&text)
    } else {
        let mut report = format!(
            "ride of {:.2} m in {:.3} s (peak speed {:.3} m/s), sledge ends at {:.4} m\n",
            summary.height_m, summary.duration_s, summary.peak_speed_m_s, summary.final_height_m
        );
        for a in &summary.axes {
            report += &format!(
                "  a_{}: peak {:.3} mg, RMS {:.3} mg\n",
                a.axis, a.peak_mg, a.rms_mg
            );
        }
        report += &format!(
            "max closing residual {:.2e} m; files in {}\n",
            summary.max_closing_residual_m,
            args.out.display()
        );
        print_stdout(&report)
    }
}
