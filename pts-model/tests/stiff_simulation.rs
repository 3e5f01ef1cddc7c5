//! Stiff couplings in the chapter-5 scenario (issue 16): Radau IIA 5 finishes where the
//! explicit pair crawls or fails, and agrees with Dormand–Prince where both can run; `auto`
//! switches on its own and says so.

use mbs_runtime::{Method, Multibody};
use pts_model::simulation::{SimulationOptions, Trajectory, simulate_fixed};
use pts_model::solver::generated_model;

/// A short horizon keeps the debug-profile test fast (the stiff transients are in the first
/// milliseconds); 0.05 s covers 50 output samples.
const HORIZON_S: f64 = 0.05;

/// The tolerances the agreements below were measured and bounded at (tighter than the
/// default 1e-8 / 1e-10, so that the integrators' own errors stay below the stiff couplings'
/// rounding noise they bound).
const RTOL: f64 = 1e-10;
const ATOL: f64 = 1e-12;

fn run(setting: (&str, f64), integrator: Method) -> Trajectory {
    let mut model = generated_model();
    model.set_parameter(setting.0, setting.1).unwrap();
    let options = SimulationOptions {
        t_end: HORIZON_S,
        integrator,
        relative_tolerance: RTOL,
        absolute_tolerance: ATOL,
        ..SimulationOptions::default()
    };
    simulate_fixed(&model, &options, |_| {}).unwrap_or_else(|e| {
        panic!(
            "{}={:e} with {}: {e}",
            setting.0,
            setting.1,
            integrator.name()
        )
    })
}

fn max_difference_mg(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .map(|(x, y)| {
            assert_eq!(x.t, y.t);
            (x.abs_acc_mg() - y.abs_acc_mg()).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn radau5_agrees_with_dopri5_on_a_moderately_stiff_actuator() {
    // k_A = 1e9: Dormand–Prince still runs (stability-limited steps), so it is the
    // independent reference. Both at rtol 1e-10; the cabin acceleration (~0.1 m/s², i.e.
    // ~10 mg) keeps ~8 digits (see simulation.rs), so 1e-5 mg is a thousandfold margin over
    // the measured difference and far below any method error of a wrong coefficient.
    let dopri = run(("k_A", 1e9), Method::DormandPrince);
    let radau = run(("k_A", 1e9), Method::Radau5);
    let diff = max_difference_mg(&dopri, &radau);
    assert!(diff < 1e-5, "max ||a| difference| {diff:e} mg");
    for s in &radau.samples {
        assert!(
            s.closing_residual <= 1e-10,
            "closing residual {:e} at {}",
            s.closing_residual,
            s.t
        );
    }
}

/// `run` at relative tolerance `rtol` (absolute `1e-2 rtol`, the default ratio).
fn run_at(setting: (&str, f64), integrator: Method, rtol: f64) -> Trajectory {
    let mut model = generated_model();
    model.set_parameter(setting.0, setting.1).unwrap();
    let options = SimulationOptions {
        t_end: HORIZON_S,
        integrator,
        relative_tolerance: rtol,
        absolute_tolerance: 1e-2 * rtol,
        ..SimulationOptions::default()
    };
    simulate_fixed(&model, &options, |_| {}).unwrap()
}

fn assert_finished(setting: (&str, f64), radau: &Trajectory, max_steps: usize) {
    assert_eq!(radau.samples.len(), 51);
    let s = radau.statistics;
    assert!(s.accepted < max_steps, "{setting:?}: {} steps", s.accepted);
    for sample in &radau.samples {
        assert!(
            sample.closing_residual <= 1e-10,
            "{setting:?} at {}",
            sample.t
        );
        assert!(sample.abs_acc_mg().is_finite());
    }
}

#[test]
fn practically_rigid_couplings_finish_with_radau5() {
    // The explicit pair needs > 1e5 steps per second here (h ρ ≤ 3.3 with ρ ≥ 1.5e4 1/s);
    // Radau's steps follow the motion.
    //
    // The floor: the strokes l_i are dependent coordinates, closed by Newton to within an ulp
    // (1.1e-16 m at 0.9 m), and k_A = 1e12 N/m turns one ulp into 1.1e-4 N, 2.2e-8 of the
    // 5 kN static force. A relative tolerance of 1e-9 is above that floor: 90 steps measured
    // (bound 150). At the default 1e-10 the step count depends on how the emitted sums round
    // (295 and 580 steps measured with two summation orders of the generator); it must still
    // finish, and the bound of 2000 catches the collapse this test was written for (57 827
    // steps, when each closure started from the last evaluation: see `PartitionedSystem`).
    let rigid_actuator = ("k_A", 1e12);
    assert_finished(
        rigid_actuator,
        &run_at(rigid_actuator, Method::Radau5, 1e-9),
        150,
    );
    assert_finished(rigid_actuator, &run(rigid_actuator, Method::Radau5), 2000);
    // The bushing at 1e10 N/m is above the floor at 1e-10 (~160 steps measured).
    let rigid_bushing = ("k_xB", 1e10);
    assert_finished(rigid_bushing, &run(rigid_bushing, Method::Radau5), 500);
}

#[test]
fn between_checkpoints_the_right_hand_side_is_one_function_of_the_state() {
    // Radau's Newton and its difference Jacobian need f(t, x) not to depend on which states
    // were evaluated before. With the loop closure started from the last evaluation, f at the
    // equilibrium moved by 1.6e-6 m/s² (k_A = 1e12) after an evaluation 1e-5 m away.
    use mbs_runtime::{OdeSystem, PartitionedSystem};
    use pts_model::model::FixedClosure;
    use pts_model::scenario::RailDisturbance;
    use pts_model::simulation::eq4_equilibrium;
    let mut model = generated_model();
    model.set_parameter("k_A", 1e12).unwrap();
    let start = eq4_equilibrium(&model).unwrap();
    let excitation = RailDisturbance::paper(&model).unwrap();
    let closure = FixedClosure::new(&model).unwrap();
    let mut system = PartitionedSystem::with_closure(&model, excitation, closure).unwrap();
    let x0 = system
        .initial_state(&start.minimal, &vec![0.0; start.minimal.len()])
        .unwrap();
    let n = x0.len();
    let (mut f0, mut f1, mut elsewhere) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    system.derivative(0.0, &x0, &mut f0).unwrap();
    system.checkpoint();
    system.derivative(0.0, &x0, &mut f0).unwrap();
    for j in 0..n {
        let mut x = x0.clone();
        x[j] += 1e-5;
        system.derivative(1e-4, &x, &mut elsewhere).unwrap();
        system.derivative(0.0, &x0, &mut f1).unwrap();
        assert_eq!(f0, f1, "after a state moved in component {j}");
    }
}

/// The integrators `run` went through, in order, are `expected`.
fn assert_integrators(run: &Trajectory, expected: &[Method]) {
    let methods: Vec<Method> = run.integration.runs.iter().map(|r| r.method).collect();
    assert_eq!(methods, expected, "{}", run.integration.reason);
}

#[test]
fn auto_switches_to_radau5_for_rigid_actuators_and_says_why() {
    let auto = run(("k_A", 1e12), Method::Auto);
    assert_integrators(&auto, &[Method::DormandPrince, Method::Radau5]);
    assert!(
        auto.integration.reason.contains("stiffness test fired"),
        "{}",
        auto.integration.reason
    );
    // The same samples as Radau alone, to what a practically rigid coupling allows: the
    // cabin acceleration carries (k_A / m) · δy from a coordinate error δy, 2e9 1/s² · 1e-15 m
    // (rounding of the coordinates) ≈ 2e-6 m/s² = 2e-4 mg (measured 2.1e-4 mg; the peaks agree
    // to 1e-6 mg); 1e-3 mg leaves margin and is far below the 10 mg comfort scale.
    let radau = run(("k_A", 1e12), Method::Radau5);
    let diff = max_difference_mg(&auto, &radau);
    assert!(diff < 1e-3, "auto vs radau5: {diff:e} mg");
    // The default scenario stays explicit, with DOP853 (ρ = 690 1/s at 1 kHz samples: within
    // DOP853's stability bound on the sample grid).
    let nominal = run(("k_A", 1e6), Method::Auto);
    assert_eq!(
        nominal.integration.runs.len(),
        1,
        "{}",
        nominal.integration.reason
    );
    assert_eq!(nominal.integration.runs[0].method, Method::Dop853);
}

#[test]
fn at_the_default_tolerances_auto_takes_rigid_actuators_from_dopri5_to_radau5() {
    // k_A = 1e12 (ρ = 3e5 1/s): stiff on the 1 kHz sample grid, so auto starts with
    // Dormand–Prince 5(4), whose stiffness test hands over to Radau5 within the first steps
    // (DOP853 ran into its step limit here, see `mbs_runtime::auto_explicit_method`).
    let mut model = generated_model();
    model.set_parameter("k_A", 1e12).unwrap();
    let options = SimulationOptions {
        t_end: HORIZON_S,
        ..SimulationOptions::default()
    };
    let auto = simulate_fixed(&model, &options, |_| {}).unwrap();
    assert_integrators(&auto, &[Method::DormandPrince, Method::Radau5]);
    assert!(
        auto.integration.runs[0].to < 1e-3,
        "{}",
        auto.integration.reason
    );
    assert_eq!(auto.samples.len(), 51);
    for s in &auto.samples {
        assert!(s.closing_residual <= 1e-10, "closing residual at {}", s.t);
    }
}

#[test]
fn auto_finishes_a_practically_rigid_bushing_after_dopri5_fails() {
    // k_xB = 1e10: Dormand–Prince's trial steps go unstable before its stiffness test can
    // fire; the fallback to Radau5 must start from the last accepted state's loop closure, not
    // from where the failed trials left the closure's warm start (which made it fail too).
    let auto = run(("k_xB", 1e10), Method::Auto);
    let methods: Vec<Method> = auto.integration.runs.iter().map(|r| r.method).collect();
    assert_eq!(
        methods.last(),
        Some(&Method::Radau5),
        "{}",
        auto.integration.reason
    );
    assert_eq!(auto.samples.len(), 51);
    // Against Radau5 alone: both at rtol 1e-10 on the same samples; the bushing's stiffness
    // turns 1e-15 m of coordinate rounding into (k_xB / m) · δy ≈ 1e-4 mg, as for k_A above.
    let radau = run(("k_xB", 1e10), Method::Radau5);
    let diff = max_difference_mg(&auto, &radau);
    assert!(diff < 1e-3, "auto vs radau5: {diff:e} mg");
    for s in &auto.samples {
        assert!(s.closing_residual <= 1e-10, "closing residual at {}", s.t);
    }
}
