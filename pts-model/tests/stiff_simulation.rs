//! Stiff couplings in the chapter-5 scenario (issue 16): Radau IIA 5 finishes where the
//! explicit pair crawls or fails, and agrees with Dormand–Prince where both can run; `auto`
//! switches on its own and says so.

use mbs_runtime::{Method, Multibody};
use pts_model::simulation::{SimulationOptions, Trajectory, simulate_fixed};
use pts_model::solver::generated_model;

/// A short horizon keeps the debug-profile test fast (the stiff transients are in the first
/// milliseconds); 0.05 s covers 50 output samples.
const HORIZON_S: f64 = 0.05;

fn run(setting: (&str, f64), integrator: Method) -> Trajectory {
    let mut model = generated_model();
    model.set_parameter(setting.0, setting.1).unwrap();
    let options = SimulationOptions {
        t_end: HORIZON_S,
        integrator,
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

#[test]
fn practically_rigid_couplings_finish_with_radau5() {
    for setting in [("k_A", 1e12), ("k_xB", 1e10)] {
        let radau = run(setting, Method::Radau5);
        assert_eq!(radau.samples.len(), 51);
        let s = radau.statistics;
        // The explicit pair needs > 1e5 steps per second here (h ρ ≤ 3.3 with ρ ≥ 1.5e4 1/s);
        // Radau's steps follow the motion (~400 per second measured over 10 s).
        assert!(s.accepted < 500, "{setting:?}: {} steps", s.accepted);
        for sample in &radau.samples {
            assert!(
                sample.closing_residual <= 1e-10,
                "{setting:?} at {}",
                sample.t
            );
            assert!(sample.abs_acc_mg().is_finite());
        }
    }
}

#[test]
fn auto_switches_to_radau5_for_rigid_actuators_and_says_why() {
    let auto = run(("k_A", 1e12), Method::Auto);
    let methods: Vec<Method> = auto.integration.runs.iter().map(|r| r.method).collect();
    assert_eq!(
        methods,
        [Method::DormandPrince, Method::Radau5],
        "{}",
        auto.integration.reason
    );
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
    // The default scenario stays explicit.
    let nominal = run(("k_A", 1e6), Method::Auto);
    assert_eq!(
        nominal.integration.runs.len(),
        1,
        "{}",
        nominal.integration.reason
    );
    assert_eq!(nominal.integration.runs[0].method, Method::DormandPrince);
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
