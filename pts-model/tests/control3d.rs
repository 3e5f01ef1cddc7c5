//! The proof on the detailed model (issue 18): the LQG designed on the planar design model
//! runs unchanged on the nonlinear spatial model (`pts3d`, compliant guides, travel loop,
//! four actuators as two pairs) under the chapter-5 disturbance and meets the targets
//! there, with the passive and the active figures both computed here; and on a ride over wavy
//! rails, with its internal model tuned to the ride's speed, it lowers the in-plane figures.

use mbs_runtime::Multibody;
use pts_model::control::actuator::ActuatorParameters;
use pts_model::control::design::DesignModel;
use pts_model::control::lqg::{LqgWeights, design_lqg};
use pts_model::control::ride::ride_controlled;
use pts_model::control::simulation::{ControlOptions, simulate_controlled_spatial};
use pts_model::model3d::Pts3dModel;
use pts_model::model3d::simulation::{RunOptions, simulate_chapter5};
use pts_model::model3d::statics::holding_input_vector;
use pts_model::ride::profile::TravelProfile;
use pts_model::ride::run::{RideOptions, ride};
use pts_model::solver::generated_model;
use pts_model::summary::COMFORT_LIMIT_MG;

#[test]
fn the_planar_lqg_meets_the_targets_on_the_spatial_model() {
    let spatial = Pts3dModel::new();
    let design = DesignModel::new(&generated_model(), ActuatorParameters::default(), 1e-3).unwrap();
    let lqg = design_lqg(&design, &LqgWeights::default()).unwrap();
    let options = ControlOptions::default();
    let passive = simulate_controlled_spatial(&spatial, None, &options).unwrap();
    let active = simulate_controlled_spatial(&spatial, Some(lqg.controller), &options).unwrap();
    let (p, a) = (passive.comfort(), active.comfort());
    let (p_peak, p_rms) = (
        p.peak_abs_acc_mg_5_10.unwrap(),
        p.rms_abs_acc_mg_5_10.unwrap(),
    );
    let (a_peak, a_rms) = (
        a.peak_abs_acc_mg_5_10.unwrap(),
        a.rms_abs_acc_mg_5_10.unwrap(),
    );
    eprintln!(
        "passive {p_peak:.4} / {p_rms:.4} mg, LQG {a_peak:.4} / {a_rms:.4} mg, walls {:.1} + {:.1} s",
        passive.wall_s, active.wall_s
    );
    // The passive spatial cabin exceeds the line, so the target is not met trivially.
    assert!(p_peak > COMFORT_LIMIT_MG, "{p_peak}");
    // The targets on the detailed model.
    assert!(a_peak < COMFORT_LIMIT_MG, "{a_peak} mg");
    assert!(p_rms / a_rms >= 5.0, "RMS {p_rms} vs {a_rms} mg");
    // Forces (sums over each pair) inside the pair's 0…12 kN, starting at the static share of
    // MODEL3D.md, (m_c/2 + m_A) g = 5003.1 N per pair.
    let limits = ActuatorParameters::default();
    let [lo, hi] = active.force_range_n();
    assert!(
        lo > limits.force_min_n && hi < limits.force_max_n,
        "{lo} … {hi} N"
    );
    let share = passive.samples[0].forces;
    for f in share {
        assert!((f - 510.0 * 9.81).abs() < 1e-6, "{share:?}");
    }
    for run in [&passive, &active] {
        for s in &run.samples {
            // The loops stay closed to the Newton tolerance of the closure.
            assert!(s.closing_residual <= 1e-10, "{}", s.closing_residual);
            // Symmetric model, in-plane excitation and commands: the out-of-plane acceleration
            // stays at rounding level (1e-6 mg, against the ~10 mg in-plane response).
            assert!(
                s.lateral_acceleration.abs() < 1e-8,
                "{}",
                s.lateral_acceleration
            );
        }
    }
    // The passive closed-loop run (actuators as lags at their static share, 1 kHz segments)
    // is the spatial chapter-5 run of `model3d::simulation` (constant actuator inputs, one
    // integration, comfort over every accepted step), computed independently of the loop's
    // actuator mapping and sampling: the 5–10 s figures agree to 1e-4 relative (the loop
    // interpolates |a| linearly between its 1 ms samples; at 1 Hz that misses a peak by
    // (π · 1e-3)²/2 ≈ 5e-6 relative, more at the 10–20 Hz content; measured 1e-6 and 7e-6).
    let reference = simulate_chapter5(
        &spatial,
        holding_input_vector(&spatial).unwrap(),
        &RunOptions {
            rate_hz: 100.0,
            tolerances: (1e-9, 1e-10),
            integrator: mbs_runtime::Method::DormandPrince,
            ..RunOptions::default()
        },
    )
    .unwrap()
    .comfort;
    let (r_peak, r_rms) = (
        reference.peak_abs_acc_mg_5_10.unwrap(),
        reference.rms_abs_acc_mg_5_10.unwrap(),
    );
    eprintln!("reference {r_peak:.4} / {r_rms:.4} mg");
    assert!(
        (p_peak - r_peak).abs() < 1e-4 * r_peak,
        "{p_peak} vs {r_peak}"
    );
    assert!((p_rms - r_rms).abs() < 1e-4 * r_rms, "{p_rms} vs {r_rms}");
}

/// Frontal waviness only (both rails 1.5 mm, the right a quarter wave behind, λ = 2 m: 1 Hz
/// at 2 m/s), no joints, no ripple.
fn wavy_spatial_model() -> Pts3dModel {
    let mut model = Pts3dModel::new();
    for (name, value) in [
        ("lambda_R", 2.0),
        ("A_xl", 1.5e-3),
        ("A_xr", 1.5e-3),
        ("phi_r", -std::f64::consts::FRAC_PI_2),
    ] {
        model.set_parameter(name, value).unwrap();
    }
    model
}

#[test]
fn the_lqg_tuned_to_the_ride_speed_lowers_the_in_plane_ride_figures() {
    let model = wavy_spatial_model();
    let profile = TravelProfile::new(6.0, 2.0, 1.0, 2.0).unwrap();
    let design = DesignModel::new(&generated_model(), ActuatorParameters::default(), 1e-3).unwrap();
    let weights = LqgWeights {
        excitation_hz: profile.peak_speed() / 2.0,
        ..LqgWeights::default()
    };
    let lqg = design_lqg(&design, &weights).unwrap();
    let options = ControlOptions::default();
    let passive = ride_controlled(&model, &profile, None, 1.0, &options).unwrap();
    let active = ride_controlled(&model, &profile, Some(lqg.controller), 1.0, &options).unwrap();
    let (p, a) = (passive.axes(), active.axes());
    let (pi, ai) = (
        passive.iso_18738_1().unwrap(),
        active.iso_18738_1().unwrap(),
    );
    eprintln!("passive {p:?}\n{pi:?}\nactive {a:?}\n{ai:?}");
    // The independent passive ride of `ride::run` (actuator inputs set exactly, one
    // integration, its own sampling): the closed-loop passive ride differs from it only by the
    // actuators' 8 ms lag behind the travel-scaled static share, and by the tolerances.
    let (_, reference) = ride(
        &model,
        profile.clone(),
        &RideOptions {
            rate_hz: 1000.0,
            ..RideOptions::default()
        },
    )
    .unwrap();
    for (mine, theirs) in p.iter().zip(&reference.axes) {
        eprintln!("{mine:?} vs {theirs:?}");
    }
    // The lateral axis: the actuators act in the plane (pairs commanded alike), so the
    // out-of-plane response is the same passive and active, to 1 %.
    assert!(
        (a[1].rms_mg - p[1].rms_mg).abs() < 1e-2 * p[1].rms_mg,
        "{a:?} vs {p:?}"
    );
    assert!((p[1].rms_mg - reference.axes[1].rms_mg).abs() < 1e-3 * p[1].rms_mg);
    // In the plane the lag shows: the travel-scaled share changes at up to ~1 kN/s, an 8 ms
    // lag is ~8 N, ~0.8 mg on the cabin at the ends of the acceleration phases; measured 0.9 %
    // (a_x) and 1.0 % (a_z) of the RMS, bounded here by 3 %.
    for k in [0, 2] {
        let (mine, theirs) = (p[k].rms_mg, reference.axes[k].rms_mg);
        assert!(
            (mine - theirs).abs() < 3e-2 * theirs,
            "axis {k}: {mine} vs {theirs}"
        );
    }
    // In the plane, the active ride is better on every figure; a_x (the waviness's direction)
    // at least 1.5× in RMS.
    assert!(p[0].rms_mg / a[0].rms_mg >= 1.5, "{p:?} vs {a:?}");
    assert!(a[2].rms_mg < p[2].rms_mg, "{p:?} vs {a:?}");
    for k in [0, 2] {
        let (pp, ap) = (
            pi[k].max_peak_to_peak_mg.unwrap(),
            ai[k].max_peak_to_peak_mg.unwrap(),
        );
        assert!(ap < pp, "axis {k}: {ap} vs {pp} mg");
    }
    for ride in [&passive, &active] {
        // The travel loop ends within a millimetre of the height (as the passive ride test).
        assert!((ride.samples.last().unwrap().travel.0 - 6.0).abs() < 1e-3);
        assert!(ride.samples.iter().all(|s| s.closing_residual <= 1e-10));
        let [lo, hi] = ride.trajectory.force_range_n();
        assert!(lo > 0.0 && hi < 12_000.0, "{lo} … {hi} N");
    }
}
