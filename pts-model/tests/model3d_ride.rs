//! Rides of the spatial model: a jerk-limited ride over wavy, jointed rails ends at its height
//! with its loops closed, and constant-speed runs over a wavy rail respond most where the
//! excitation frequency v/λ meets the cabin's in-plane pitch mode.

use mbs_runtime::Multibody;
use pts_model::model3d::Pts3dModel;
use pts_model::model3d::modes::named_modes;
use pts_model::model3d::statics::holding_input_vector;
use pts_model::ride::profile::TravelProfile;
use pts_model::ride::run::{RideOptions, constant_speed, ride};

#[test]
fn a_ride_over_wavy_jointed_rails_ends_at_its_height_with_closed_loops() {
    let mut model = Pts3dModel::new();
    for (name, value) in [
        ("A_xl", 1.5e-3),
        ("A_xr", 1.5e-3),
        ("A_yl", 0.5e-3),
        ("A_yr", 0.5e-3),
        ("phi_r", -1.0),
        ("h_Sxl", 0.2e-3),
        ("h_Sxr", 0.2e-3),
        ("h_Syl", 0.2e-3),
        ("h_Syr", 0.2e-3),
        ("kappa_xl", 1e-4),
        ("kappa_yr", 1e-4),
        ("A_mr", 100.0),
    ] {
        model.set_parameter(name, value).unwrap();
    }
    let profile = TravelProfile::new(6.0, 2.0, 1.0, 2.0).unwrap();
    let duration = profile.duration();
    let (samples, summary) = ride(
        &model,
        profile,
        &RideOptions {
            rate_hz: 200.0,
            ..RideOptions::default()
        },
    )
    .unwrap();
    assert!((samples.last().unwrap().t - (duration + 1.0)).abs() < 1e-9);
    // The travel loop (2 Hz, ζ ≈ 0.7) with exact feedforward ends within a millimetre of the
    // target one second after the profile (the static sag of the loop under the ripple,
    // 100 N / 2.3e5 N/m = 0.4 mm, bounds it).
    assert!((summary.final_height_m - 6.0).abs() < 1e-3, "{summary:?}");
    // Loop closure along the whole ride to the Newton tolerance.
    assert!(summary.max_closing_residual_m <= 1e-10, "{summary:?}");
    // The rails excite every axis; everything finite.
    for a in &summary.axes {
        assert!(a.peak_mg.is_finite() && a.rms_mg > 0.0, "{a:?}");
    }
    assert!(
        summary.axes[1].rms_mg > 1e-3,
        "lateral waviness must show in a_y: {summary:?}"
    );
}

#[test]
fn the_speed_sweep_peaks_where_the_excitation_meets_the_cabin_x_mode() {
    let mut model = Pts3dModel::new();
    // Frontal waviness on both rails in phase, λ = 2.5 m: an in-plane excitation at v/λ.
    let wavelength = 2.5;
    for (name, value) in [("lambda_R", wavelength), ("A_xl", 1.5e-3), ("A_xr", 1.5e-3)] {
        model.set_parameter(name, value).unwrap();
    }
    let u = holding_input_vector(&model).unwrap();
    let modes = named_modes(&model, &u).unwrap();
    // The cabin's x mode (≈ 5.6 Hz, ζ ≈ 0.017: its start transient decays in ~2 s).
    let mode = modes
        .iter()
        .find(|m| m.direction == "x of cabin" && m.frequency_hz < 10.0)
        .expect("the cabin's x mode");
    let resonant = wavelength * mode.frequency_hz;
    // rtol 1e-7: the amplitudes need three digits, not ten (and the test stays short).
    let options = RideOptions {
        rate_hz: 200.0,
        tolerances: (1e-7, 1e-9),
        ..RideOptions::default()
    };
    let response: Vec<f64> = [0.7, 1.0, 1.3]
        .iter()
        .map(|f| {
            let v = f * resonant;
            let r = constant_speed(&model, v, v / wavelength, 8.0, 4.0, &options).unwrap();
            r.harmonic_mg[0]
        })
        .collect();
    eprintln!(
        "x mode {} Hz, v = {resonant} m/s; a_x at v/λ for 0.7, 1, 1.3 v: {response:?} mg",
        mode.frequency_hz
    );
    // At resonance the response is amplified by ~1/(2ζ) ≈ 30 over the static one, off it by
    // 1/|1 − 0.7²| ≈ 2 at most (and the rail's slope, ∝ v, changes it by 1.3 at most).
    assert!(
        response[1] > 3.0 * response[0] && response[1] > 3.0 * response[2],
        "{response:?}"
    );
}
