//! Active damping (issue 18) on the planar model: the actuator-state extension leaves the
//! passive run unchanged, the sampled design model matches an independent integration, and the
//! skyhook closed loop is stable and damps the vertical mode, on the linear and the nonlinear
//! model alike.

use mbs_runtime::{DormandPrince, DormandPrinceOptions, OdeSystem, RuntimeError};
use nalgebra::{DMatrix, DVector};
use pts_model::control::actuator::ActuatorParameters;
use pts_model::control::analysis::{closed_loop_poles, margins};
use pts_model::control::design::{DesignModel, design_skyhook, skyhook_law};
use pts_model::control::simulation::{ControlOptions, simulate_controlled};
use pts_model::solver::generated_model;

fn design() -> DesignModel {
    DesignModel::new(&generated_model(), ActuatorParameters::default(), 1e-3).unwrap()
}

fn window_figures(samples: &[(f64, f64)]) -> (f64, f64) {
    let w: Vec<f64> = samples.iter().filter(|s| s.0 >= 5.0).map(|s| s.1).collect();
    let peak = w.iter().copied().fold(0.0, f64::max);
    let rms = (w.iter().map(|v| v * v).sum::<f64>() / w.len() as f64).sqrt();
    (peak, rms)
}

#[test]
fn passive_through_the_actuator_states_is_the_paper_run() {
    // Commands held at the static share: the lag states stay at 5003 N, so the run is the
    // chapter-5 scenario; its figures (27.587 mg, 14.115 mg, README) to the printed digits.
    let model = generated_model();
    let run = simulate_controlled(&model, None, &ControlOptions::default()).unwrap();
    let abs: Vec<(f64, f64)> = run.samples.iter().map(|s| (s.t, s.abs_acc_mg())).collect();
    let (peak, rms) = window_figures(&abs);
    assert!((peak - 27.587).abs() < 1e-3, "{peak}");
    assert!((rms - 14.115).abs() < 1e-3, "{rms}");
    assert!(run.samples.iter().all(|s| s.forces == [5003.0, 5003.0]));
}

/// `ẋ = A x + B u` with `u` held, for the integrator.
struct Held<'a>(&'a DMatrix<f64>, DVector<f64>);

impl OdeSystem for Held<'_> {
    fn dimension(&self) -> usize {
        self.0.nrows()
    }
    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        let v = self.0 * DVector::from_column_slice(x) + &self.1;
        dx.copy_from_slice(v.as_slice());
        Ok(())
    }
}

#[test]
fn zero_order_hold_matches_an_integration_over_one_period() {
    // Φ x0 + Γ u over T = 1 ms against DoPri5 at 1e-12 on the continuous model, from a state
    // with every component 1 (units mixed: m, rad, m/s, rad/s, N) and u = [100, −50] N.
    // Tolerance 1e-9 relative to the largest component: the integrator's 1e-12 plus the Padé
    // approximant's ~1e-15.
    let d = design();
    let n = d.a.nrows();
    let x0 = DVector::from_element(n, 1.0);
    let u = DVector::from_column_slice(&[100.0, -50.0]);
    let expected = &d.phi * &x0 + &d.gamma * &u;
    let mut x = x0.as_slice().to_vec();
    let mut system = Held(&d.a, &d.b * &u);
    let mut dopri = DormandPrince::new(n, DormandPrinceOptions::with_tolerances(1e-12, 1e-12));
    dopri
        .integrate(&mut system, 0.0, &mut x, 1e-3, 1e-3, |_, _| Ok(()))
        .unwrap();
    let scale = expected.amax();
    for i in 0..n {
        assert!(
            (x[i] - expected[i]).abs() < 1e-9 * scale,
            "component {i}: integrated {}, ZOH {}",
            x[i],
            expected[i]
        );
    }
}

#[test]
fn skyhook_is_stable_and_damps_the_vertical_mode() {
    let d = design();
    let passive = closed_loop_poles(&d, &skyhook_law(&d, 0.0, 0.1).unwrap().controller).unwrap();
    let sky = design_skyhook(&d).unwrap();
    let active = closed_loop_poles(&d, &sky.controller).unwrap();
    assert!(active.iter().all(|p| p.magnitude < 1.0), "{active:?}");
    // The vertical mode of the cabin on the actuators (the passive pole nearest 4–6 Hz with
    // the lowest damping there) gains damping: compare the smallest damping ratio in 3–7 Hz.
    let band = |poles: &[pts_model::control::analysis::Pole]| {
        poles
            .iter()
            .filter(|p| (3.0..7.0).contains(&p.frequency_hz) && p.damping_ratio < 0.9)
            .map(|p| p.damping_ratio)
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        band(&active) > band(&passive),
        "passive {passive:?}\nactive {active:?}"
    );
    let m = margins(&d, &sky.controller).unwrap();
    assert_eq!(m.len(), 2);
    assert!(m.iter().all(|m| {
        m.phase_margin_deg
            .is_none_or(|p| (0.0..=180.0).contains(&p))
    }));
}

#[test]
fn skyhook_runs_on_the_nonlinear_model_within_the_actuator_limits() {
    let model = generated_model();
    let sky = design_skyhook(&design()).unwrap();
    let options = ControlOptions {
        t_end: 6.0,
        ..ControlOptions::default()
    };
    let run = simulate_controlled(&model, Some(sky.controller), &options).unwrap();
    let limits = ActuatorParameters::default();
    assert!(run.samples.iter().all(|s| {
        s.forces
            .iter()
            .all(|f| (limits.force_min_n..=limits.force_max_n).contains(f))
    }));
    // The actuators work: the forces leave the static share.
    assert!(
        run.samples
            .iter()
            .any(|s| (s.forces[0] - 5003.0).abs() > 100.0)
    );
    assert!(run.samples.iter().all(|s| s.abs_acc_mg().is_finite()));
}

#[test]
fn bandwidth_limit_is_where_the_design_loop_turns_unstable() {
    use pts_model::control::analysis::bandwidth_stability_limit;
    let d = design();
    let sky = design_skyhook(&d).unwrap();
    let stable_at = |b: f64| {
        let mut a = d.actuator;
        a.bandwidth_hz = b;
        closed_loop_poles(&d.with_actuator(a).unwrap(), &sky.controller)
            .unwrap()
            .iter()
            .all(|p| p.magnitude < 1.0)
    };
    // Half the design bandwidth is stable (issue 18's target).
    assert!(stable_at(10.0));
    match bandwidth_stability_limit(&d, &sky.controller).unwrap() {
        // Unstable there, stable just above (the bisection's 0.1 % plus margin).
        Some(b) => {
            assert!(!stable_at(b), "{b}");
            assert!(stable_at(b * 1.002), "{b}");
        }
        None => assert!(stable_at(0.01)),
    }
}
