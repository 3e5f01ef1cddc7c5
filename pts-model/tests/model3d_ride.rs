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
        ("h_Jx", 0.2e-3),
        ("h_Jy", 0.2e-3),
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
fn the_speed_sweep_peaks_where_the_excitation_meets_the_cabin_pitch_mode() {
    let mut model = Pts3dModel::new();
    // Frontal waviness on both rails in phase, λ = 5 m: an in-plane excitation at v/λ.
    for (name, value) in [("lambda_R", 5.0), ("A_xl", 1.5e-3), ("A_xr", 1.5e-3)] {
        model.set_parameter(name, value).unwrap();
    }
    let u = holding_input_vector(&model).unwrap();
    let modes = named_modes(&model, &u).unwrap();
    let pitch = modes
        .iter()
        .find(|m| m.direction == "pitch of cabin" && m.frequency_hz < 10.0)
        .expect("the cabin's pitch mode");
    let resonant = 5.0 * pitch.frequency_hz;
    let options = RideOptions {
        rate_hz: 200.0,
        ..RideOptions::default()
    };
    let rms: Vec<f64> = [0.85, 1.0, 1.15]
        .iter()
        .map(|f| {
            let figures = constant_speed(&model, f * resonant, 16.0, 8.0, &options).unwrap();
            figures[0].rms_mg
        })
        .collect();
    eprintln!(
        "pitch mode {} Hz, v = {resonant} m/s; RMS a_x at 0.85, 1, 1.15 v: {rms:?}",
        pitch.frequency_hz
    );
    // With ζ ≈ 0.01 the resonance amplifies by ~1/(2ζ) against 1/|1 − 0.85²| ≈ 3.6 off it.
    assert!(rms[1] > 2.0 * rms[0] && rms[1] > 2.0 * rms[2], "{rms:?}");
}
