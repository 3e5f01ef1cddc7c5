//! Dormand–Prince treats a trial stage that cannot be evaluated (a loop that does not close at
//! the trial state, a non-finite value) as a rejected step and retries with a smaller one; a
//! failure that persists is reported as itself, with its time.

use mbs_runtime::{DormandPrince, DormandPrinceOptions, OdeSystem, RuntimeError};

/// `ẏ = 1 − y`, `y(0) = 0`: the solution `1 − e^{−t}` stays below 1, but a large explicit
/// step overshoots past 1, where this system — like a closed loop that cannot be closed there
/// — refuses to evaluate.
struct Bounded {
    refusals: usize,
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
}

#[test]
fn a_trial_that_cannot_be_evaluated_is_retried_with_a_smaller_step() {
    let mut system = Bounded { refusals: 0 };
    let options = DormandPrinceOptions {
        initial_step: Some(5.0),
        ..DormandPrinceOptions::with_tolerances(1e-10, 1e-12)
    };
    let mut dopri = DormandPrince::new(1, options);
    let mut x = vec![0.0];
    let mut samples = Vec::new();
    let stats = dopri
        .integrate(&mut system, 0.0, &mut x, 3.0, 0.5, |t, x| {
            samples.push((t, x[0]));
            Ok(())
        })
        .expect("the integrator steps around the region it cannot evaluate");
    assert!(
        system.refusals > 0,
        "the first 5 s trial must overshoot y = 1"
    );
    assert!(stats.rejected >= 1);
    for (t, y) in samples {
        let exact = 1.0 - (-t).exp();
        assert!((y - exact).abs() < 1e-9, "y({t}) = {y}, exact {exact}");
    }
}

/// Refuses every state after t = 0.5 s: no step size helps.
struct Refuses;

impl OdeSystem for Refuses {
    fn dimension(&self) -> usize {
        1
    }

    fn derivative(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        if t > 0.5 {
            return Err(RuntimeError::ClosureNotConverged {
                jacobian_conditioning: None,
                time: t,
                constraint: 1,
                at: String::new(),
                residual: 0.25,
                iterations: 50,
                partition: None,
            });
        }
        dx[0] = 1.0;
        Ok(())
    }
}

#[test]
fn a_persistent_failure_is_reported_as_itself() {
    let mut dopri = DormandPrince::new(1, DormandPrinceOptions::default());
    let mut x = vec![0.0];
    let err = dopri
        .integrate(&mut Refuses, 0.0, &mut x, 1.0, 0.1, |_, _| Ok(()))
        .unwrap_err();
    match err {
        RuntimeError::ClosureNotConverged {
            time,
            constraint,
            residual,
            ..
        } => {
            assert!(time > 0.5 && time < 0.5 + 1e-9, "reported at t = {time}");
            assert_eq!((constraint, residual), (1, 0.25));
        }
        other => panic!("expected the closure failure, got {other}"),
    }
}
