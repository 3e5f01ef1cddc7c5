//! DOP853 (Dormand–Prince 8(5,3)) against closed forms: the eighth order of the step, the
//! seventh order of the dense output, the stiffness test on a stiff linear problem and not on
//! a non-stiff one, rejected trials that cannot be evaluated, a collapsing step that names the
//! state component, and the checkpoint after every accepted step.

use mbs_runtime::{
    Dop853, Dop853Options, DormandPrince, DormandPrinceOptions, Method, OdeSystem, RuntimeError,
    integrate_sampled,
};

/// `y' = 1 + y²`, `y(0) = 0`: `y = tan t` (nonlinear, so no special cancellation of the
/// linear problems helps the order).
struct Tangent;

impl OdeSystem for Tangent {
    fn dimension(&self) -> usize {
        1
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = 1.0 + x[0] * x[0];
        Ok(())
    }
}

/// `ẍ = −x` from `(1, 0)`: `(cos t, −sin t)`.
struct Oscillator;

impl OdeSystem for Oscillator {
    fn dimension(&self) -> usize {
        2
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = x[1];
        dx[1] = -x[0];
        Ok(())
    }
}

/// Options for steps of exactly `h`: tolerances so loose that every trial is accepted, the
/// step held by `max_step`.
fn fixed(h: f64) -> Dop853Options {
    Dop853Options {
        initial_step: Some(h),
        // A hair above h, so that rounding of the sum of the steps leaves no sliver at the end.
        max_step: h * (1.0 + 1e-12),
        ..Dop853Options::with_tolerances(1e6, 1e6)
    }
}

/// The global error at `t_end` of steps of `t_end / steps` on `tan t`.
fn tangent_error(steps: usize, t_end: f64) -> f64 {
    let h = t_end / steps as f64;
    let mut dop = Dop853::new(1, fixed(h));
    let mut x = [0.0];
    let stats = dop
        .integrate(&mut Tangent, 0.0, &mut x, t_end, t_end, |_, _| Ok(()))
        .unwrap();
    assert_eq!(stats.accepted, steps, "fixed steps of {h}");
    assert_eq!(stats.rejected, 0);
    (x[0] - t_end.tan()).abs()
}

#[test]
fn the_step_is_of_order_eight() {
    // tan on [0, 1.2] with 8, 16, 32 steps: errors ≈ C h⁸ (≈ 1e-6 … 1e-11, well above the
    // rounding floor ~1e-15 of the result ≈ 2.57), so each halving divides the error by
    // ≈ 2⁸ = 256. A seventh-order method (128) or a wrong coefficient (order ≤ 5, ≤ 32)
    // fails the bound 2^7.5 ≈ 181.
    let t_end = 1.2;
    let errors: Vec<f64> = [8, 16, 32]
        .iter()
        .map(|&n| tangent_error(n, t_end))
        .collect();
    eprintln!("tan, 8/16/32 steps: errors {errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        let order = ratio.log2();
        assert!(
            (7.5..9.0).contains(&order),
            "error ratio on halving h: {ratio:.1} (order {order:.2}), errors {errors:?}"
        );
    }
}

#[test]
fn the_oscillator_converges_with_order_eight() {
    // One period of the oscillator with 8 and 16 steps (h = 0.79, 0.39: errors ~1e-5, 5e-8).
    let err = |steps: usize| {
        let t_end = 2.0 * std::f64::consts::PI;
        let mut dop = Dop853::new(2, fixed(t_end / steps as f64));
        let mut x = [1.0, 0.0];
        dop.integrate(&mut Oscillator, 0.0, &mut x, t_end, t_end, |_, _| Ok(()))
            .unwrap();
        (x[0] - t_end.cos()).abs().max((x[1] + t_end.sin()).abs())
    };
    let (e8, e16) = (err(8), err(16));
    eprintln!("oscillator, 8/16 steps: errors {e8:e}, {e16:e}");
    let order = (e8 / e16).log2();
    assert!(
        (7.5..9.0).contains(&order),
        "order {order:.2} ({e8:e}, {e16:e})"
    );
}

/// The dense-output error of one step of `h` from `t = 0.3` on `tan t`, at the interior
/// points θ = 0.2, 0.5, 0.9 (the maximum).
fn dense_error(h: f64) -> f64 {
    let t0 = 0.3;
    let mut dop = Dop853::new(1, fixed(h));
    dop.start(&mut Tangent, t0, &[t0.tan()]).unwrap();
    let t1 = dop.step(&mut Tangent, t0 + h).unwrap();
    assert!((t1 - (t0 + h)).abs() < 1e-15);
    let mut out = [0.0];
    [0.2, 0.5, 0.9]
        .iter()
        .map(|theta| {
            let t = t0 + theta * h;
            dop.dense_output(t, &mut out);
            (out[0] - t.tan()).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_dense_output_is_of_order_seven() {
    // Inside one step the interpolant of order 7 has an error O(h⁸): halving h divides it by
    // ≈ 256 (and it is exact at both ends). A fourth-order (Hermite-only) interpolant would
    // give 32; the bound 2^7 ≈ 128 sits between. The errors at h = 0.4, 0.2, 0.1 are
    // ~3e-7, 3e-10, 7e-13 (measured ratios 2^9.6, 2^8.9: at these h the O(h⁹) terms still
    // weigh in; the test asks for at least order 7), well above the rounding floor (~1e-16; at h = 0.05 the error is 8 ulp).
    let errors: Vec<f64> = [0.4, 0.2, 0.1].iter().map(|&h| dense_error(h)).collect();
    eprintln!("dense output, h = 0.4/0.2/0.1: errors {errors:?}");
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(
            (7.0..11.0).contains(&order),
            "dense-output error ratio 2^{order:.2}, errors {errors:?}"
        );
    }
    assert!(errors[1] < 1e-8, "{errors:?}");
}

#[test]
fn the_dense_output_between_steps_follows_the_closed_form_at_tight_tolerances() {
    // Adaptive steps at rtol 1e-12 over 0–10 s of the oscillator, samples every 0.01 s (many
    // per step): each sample within 1e-10 of (cos t, −sin t) (the global error of the run,
    // ~10 rtol, plus the interpolant's, smaller at the step sizes tol^(1/8) gives).
    let mut dop = Dop853::new(2, Dop853Options::with_tolerances(1e-12, 1e-14));
    let mut x = [1.0, 0.0];
    let mut worst: f64 = 0.0;
    let mut samples = 0;
    let stats = dop
        .integrate(&mut Oscillator, 0.0, &mut x, 10.0, 0.01, |t, s| {
            worst = worst
                .max((s[0] - t.cos()).abs())
                .max((s[1] + t.sin()).abs());
            samples += 1;
            Ok(())
        })
        .unwrap();
    assert_eq!(samples, 1001);
    assert!(
        stats.accepted < 200,
        "{stats:?}: the steps span many samples"
    );
    assert!(worst < 1e-10, "worst sample error {worst:e}");
    // 15 right-hand sides per accepted step (12 of the step, 3 of the dense output), 12 per
    // rejected trial, 1 at the start and 1 for the starting-step heuristic.
    assert_eq!(
        stats.evaluations,
        15 * stats.accepted + 11 * stats.rejected + 2,
        "{stats:?}"
    );
}

#[test]
fn dop853_needs_fewer_steps_than_dopri5_at_tight_tolerances() {
    // The point of the eighth order: at rtol 1e-12 on the oscillator, DOP853 takes fewer
    // right-hand sides than Dormand–Prince 5(4) for the same accuracy asked.
    let mut x = [1.0, 0.0];
    let dop = Dop853::new(2, Dop853Options::with_tolerances(1e-12, 1e-14))
        .integrate(&mut Oscillator, 0.0, &mut x, 20.0, 20.0, |_, _| Ok(()))
        .unwrap();
    let e_dop = (x[0] - 20.0_f64.cos()).abs();
    let mut x = [1.0, 0.0];
    let dp = DormandPrince::new(2, DormandPrinceOptions::with_tolerances(1e-12, 1e-14))
        .integrate(&mut Oscillator, 0.0, &mut x, 20.0, 20.0, |_, _| Ok(()))
        .unwrap();
    assert!(
        dop.evaluations * 2 < dp.evaluations,
        "dop853 {dop:?} vs dopri5 {dp:?}"
    );
    assert!(e_dop < 1e-10, "{e_dop:e}");
}

/// `ẋ = −λ (x − cos t)`: stiff for large `λ`; the solution follows `cos t`.
struct Relaxation {
    lambda: f64,
}

impl OdeSystem for Relaxation {
    fn dimension(&self) -> usize {
        1
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = -self.lambda * (x[0] - t.cos());
        Ok(())
    }
}

#[test]
fn the_stiffness_test_fires_on_a_stiff_linear_problem() {
    // λ = 1e5: on the smooth solution the accuracy would allow h ~ 0.1 s, stability only
    // h ≲ 6/λ = 6e-5 s: Hairer's estimate h |λ| reaches the boundary (≈ 6.1) within a few
    // dozen steps. Without the spectral radius: Hairer's estimate alone.
    let options = Dop853Options {
        stop_when_stiff: true,
        ..Dop853Options::with_tolerances(1e-6, 1e-8)
    };
    let mut dop = Dop853::new(1, options);
    let mut x = [1.0];
    dop.integrate(
        &mut Relaxation { lambda: 1e5 },
        0.0,
        &mut x,
        1.0,
        0.1,
        |_, _| Ok(()),
    )
    .unwrap();
    let (t, ratio) = dop.stiffness_detected().expect("the stiffness test fires");
    assert!(t < 0.01, "fired at {t}");
    assert!(dop.time() < 1.0, "the run stops where the test fired");
    // The estimate of h|λ| is the exact h λ here (a linear scalar problem): beyond 6.1, inside
    // the stability boundary's neighbourhood.
    assert!((6.1..7.0).contains(&ratio), "h|λ| ≈ {ratio}");

    // Not on the oscillator (|λ| = 1, steps ~0.3 s: h|λ| ≈ 0.3).
    let mut dop = Dop853::new(2, options);
    let mut x = [1.0, 0.0];
    dop.integrate(&mut Oscillator, 0.0, &mut x, 50.0, 1.0, |_, _| Ok(()))
        .unwrap();
    assert_eq!(dop.stiffness_detected(), None);
    assert_eq!(dop.time(), 50.0);
}

#[test]
fn dop853_asked_for_runs_throughout_and_is_named() {
    // `integrate_sampled` with DOP853 asked for runs it throughout, even where stiff (no
    // switch), and reports it by name.
    let mut x = [1.0];
    let report = integrate_sampled(
        Method::Dop853,
        &mut Relaxation { lambda: 100.0 },
        0.0,
        &mut x,
        1.0,
        0.1,
        1e-10,
        1e-12,
        |_, _| Ok(()),
    )
    .unwrap();
    assert_eq!(report.runs.len(), 1);
    assert_eq!(report.runs[0].method, Method::Dop853);
    assert_eq!(report.reason, "dop853 asked for");
    // The closed form of ẋ = −λ(x − cos t), x(0) = 1.
    let l: f64 = 100.0;
    let exact = (l * l * 1.0_f64.cos() + l * 1.0_f64.sin()) / (l * l + 1.0)
        + (1.0 - l * l / (l * l + 1.0)) * (-l).exp();
    assert!((x[0] - exact).abs() < 1e-9, "{} vs {exact}", x[0]);
}

/// `ẏ = 1 − y`, `y(0) = 0`, refusing to evaluate beyond `y = 1` (like a loop that cannot be
/// closed there); counts the checkpoints and restores the integrator asks for.
#[derive(Default)]
struct Bounded {
    refusals: usize,
    checkpoints: usize,
    restores: usize,
}

impl OdeSystem for Bounded {
    fn dimension(&self) -> usize {
        1
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        if x[0] > 1.0 {
            self.refusals += 1;
            return Err(RuntimeError::ClosureNotConverged {
                jacobian_conditioning: None,
                time: t,
                constraint: 0,
                at: String::new(),
                residual: x[0] - 1.0,
                iterations: 50,
                partition: None,
            });
        }
        dx[0] = 1.0 - x[0];
        Ok(())
    }

    fn checkpoint(&mut self) {
        self.checkpoints += 1;
    }

    fn restore_checkpoint(&mut self) {
        self.restores += 1;
    }
}

#[test]
fn a_trial_that_cannot_be_evaluated_is_retried_and_every_accepted_step_checkpoints() {
    let mut system = Bounded::default();
    let options = Dop853Options {
        initial_step: Some(50.0),
        ..Dop853Options::with_tolerances(1e-10, 1e-12)
    };
    let mut dop = Dop853::new(1, options);
    let mut x = [0.0];
    let mut samples = Vec::new();
    let stats = dop
        .integrate(&mut system, 0.0, &mut x, 30.0, 5.0, |t, x| {
            samples.push((t, x[0]));
            Ok(())
        })
        .expect("the integrator steps around the region it cannot evaluate");
    // The first trial (the whole 30 s) puts its second stage at y = 30 c₂ ≈ 1.6.
    assert!(system.refusals > 0, "the first trial overshoots y = 1");
    assert!(stats.rejected >= 1);
    // One checkpoint at the start and one per accepted step; a restore after every rejected
    // trial and after every step's dense-output stages.
    assert_eq!(system.checkpoints, 1 + stats.accepted);
    assert_eq!(system.restores, stats.rejected + stats.accepted);
    assert_eq!(samples.len(), 7);
    for (t, y) in samples {
        let exact = 1.0 - (-t).exp();
        assert!((y - exact).abs() < 1e-9, "y({t}) = {y}, exact {exact}");
    }
}

/// `ẋ₀ = 0`, `ẋ₁ = x₁²` from `x₁ = 1`: `x₁ = 1 / (1 − t)` blows up at t = 1.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dimension(&self) -> usize {
        2
    }

    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = 0.0;
        dx[1] = x[1] * x[1];
        Ok(())
    }

    fn state_name(&self, i: usize) -> String {
        ["calm", "runaway"][i].into()
    }
}

#[test]
fn a_collapsing_step_names_the_component_that_limits_it() {
    let mut dop = Dop853::new(2, Dop853Options::with_tolerances(1e-8, 1e-10));
    let mut x = [1.0, 1.0];
    let err = dop
        .integrate(&mut BlowUp, 0.0, &mut x, 2.0, 0.1, |_, _| Ok(()))
        .unwrap_err();
    match err {
        RuntimeError::StepSizeCollapsed {
            time, component, ..
        } => {
            assert_eq!(component, "runaway");
            assert!((time - 1.0).abs() < 1e-3, "collapsed at {time}");
        }
        other => panic!("expected StepSizeCollapsed, got {other}"),
    }
}

/// Under `auto` (DOP853 at rtol 1e-10 on a non-stiff oscillator), an error of the step hook is
/// the caller's stop (the re-partitioning driver stops the integrator this way): it comes back
/// as it is, and no integrator runs on (calls the hook again) after it. A hook error taken for
/// a failure of the explicit method would continue with Radau5 from the last sample.
#[test]
fn under_auto_a_step_hook_error_stops_the_run_and_nothing_runs_after_it() {
    let mut x = [1.0, 0.0];
    let mut calls_after_stop = 0;
    let mut stopped = false;
    let mut hook = |_: &mut Oscillator, t: f64, _: &dyn Fn(f64, &mut [f64])| {
        if stopped {
            calls_after_stop += 1;
            return Err(RuntimeError::InvalidArgument {
                message: "called again".into(),
            });
        }
        if t > 0.5 {
            stopped = true;
            return Err(RuntimeError::InvalidArgument {
                message: "enough".into(),
            });
        }
        Ok(())
    };
    let outcome = mbs_runtime::integrate_sampled_with_steps(
        Method::Auto,
        &mut Oscillator,
        0.0,
        &mut x,
        2.0,
        0.01,
        1e-10,
        1e-12,
        |_, _| Ok(()),
        &mut hook,
    );
    match outcome {
        Err(RuntimeError::InvalidArgument { message }) => assert_eq!(message, "enough"),
        other => panic!("{other:?}"),
    }
    assert!(stopped);
    assert_eq!(
        calls_after_stop, 0,
        "an integrator ran on after the hook's stop"
    );
    // And the method was DOP853 (else this would test the Dormand–Prince path).
    assert_eq!(
        mbs_runtime::auto_explicit_method(1e-10, 1.0, 0.01),
        Method::Dop853
    );
}
