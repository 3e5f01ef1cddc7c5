//! The proof on the detailed model (issue 18): the LQG designed on the planar design model
//! runs unchanged on the nonlinear spatial model (`pts3d`, compliant guides, travel loop,
//! four actuators as two pairs) under the chapter-5 disturbance and meets the targets
//! there, with the passive and the active figures both computed here.

use pts_model::control::actuator::ActuatorParameters;
use pts_model::control::design::DesignModel;
use pts_model::control::lqg::{LqgWeights, design_lqg};
use pts_model::control::simulation::{ControlOptions, simulate_controlled_spatial};
use pts_model::model3d::Pts3dModel;
use pts_model::model3d::simulation::{RunOptions, simulate_chapter5};
use pts_model::model3d::statics::holding_input_vector;
use pts_model::solver::generated_model;
use pts_model::summary::COMFORT_LIMIT_MG;

#[test]
fn the_planar_lqg_meets_the_targets_on_the_spatial_model() {
    let spatial = Pts3dModel::new();
    let design = DesignModel::new(
        &generated_model(),
        ActuatorParameters::default(),
        1e-3,
    )
    .unwrap();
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
    assert!(lo > limits.force_min_n && hi < limits.force_max_n, "{lo} … {hi} N");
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
            assert!(s.lateral_acceleration.abs() < 1e-8, "{}", s.lateral_acceleration);
        }
    }
    // The passive closed-loop run (actuators as lags at their static share, 1 kHz segments)
    // is the spatial chapter-5 run of `model3d::simulation` (constant actuator inputs, one
    // integration, comfort over every accepted step), computed independently of the loop's
    // actuator mapping and sampling: the 5–10 s figures agree to 1e-3 relative (the loop
    // interpolates |a| linearly between its 1 ms samples; at 1 Hz that misses a peak by
    // (π · 1e-3)²/2 ≈ 5e-6 relative, more at the 10–20 Hz content).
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
    assert!((p_peak - r_peak).abs() < 1e-3 * r_peak, "{p_peak} vs {r_peak}");
    assert!((p_rms - r_rms).abs() < 1e-3 * r_rms, "{p_rms} vs {r_rms}");
}
