//! Radau IIA (order 5) against closed-form solutions and published reference values: a
//! harmonic oscillator (exact solution, order of convergence, dense output), the stiff
//! Prothero–Robinson problem (exact solution), and Robertson's chemical kinetics (the reference
//! values of Hairer & Wanner's test set at t = 40).

use mbs_runtime::nalgebra::DMatrix;
use mbs_runtime::{OdeSystem, Radau5, Radau5Options, RuntimeError};

/// `ẍ = −ω² x`: `x = [position (m), velocity (m/s)]`, with its exact Jacobian.
struct Oscillator {
    omega: f64,
}

impl OdeSystem for Oscillator {
    fn dimension(&self) -> usize {
        2
    }
    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = x[1];
        dx[1] = -self.omega * self.omega * x[0];
        Ok(())
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _x: &[f64],
        j: &mut DMatrix<f64>,
    ) -> Result<bool, RuntimeError> {
        j.copy_from_slice(&[0.0, -self.omega * self.omega, 1.0, 0.0]);
        Ok(true)
    }
}

/// Prothero–Robinson: `ẏ = λ (y − sin t) + cos t`, exact `y = sin t` from `y(0) = 0`; the
/// Jacobian is left to finite differences.
struct ProtheroRobinson {
    lambda: f64,
}

impl OdeSystem for ProtheroRobinson {
    fn dimension(&self) -> usize {
        1
    }
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = self.lambda * (x[0] - t.sin()) + t.cos();
        Ok(())
    }
}

/// Robertson's reaction `A → B` (0.04), `B + C → A + C` (1e4), `2B → B + C` (3e7).
struct Robertson;

impl OdeSystem for Robertson {
    fn dimension(&self) -> usize {
        3
    }
    fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RuntimeError> {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[2] = 3e7 * y[1] * y[1];
        dy[1] = -dy[0] - dy[2];
        Ok(())
    }
}

fn run(system: &mut impl OdeSystem, options: Radau5Options, x: &mut [f64], t_end: f64) -> usize {
    let mut radau = Radau5::new(x.len(), options);
    let stats = radau
        .integrate(system, 0.0, x, t_end, t_end, |_, _| Ok(()))
        .unwrap();
    stats.accepted
}

#[test]
fn oscillator_matches_the_closed_form() {
    let omega = 2.0 * std::f64::consts::PI;
    let mut x = [1.0, 0.0];
    let options = Radau5Options::with_tolerances(1e-10, 1e-12);
    run(&mut Oscillator { omega }, options, &mut x, 10.0);
    // Ten periods at rtol 1e-10: the global error grows ~linearly with the periods, so a few
    // 1e-9 is the tolerance-proportional error (measured 1e-9 level); 1e-8 leaves margin but
    // would catch any wrong coefficient (errors of order h, 1e-2 and above).
    let exact = [(omega * 10.0).cos(), -omega * (omega * 10.0).sin()];
    assert!(
        (x[0] - exact[0]).abs() < 1e-8,
        "x = {} vs {}",
        x[0],
        exact[0]
    );
    assert!(
        (x[1] - exact[1]).abs() < 1e-8 * omega,
        "v = {} vs {}",
        x[1],
        exact[1]
    );
}

#[test]
fn order_five_in_fixed_steps() {
    // Fixed steps: a huge tolerance (every step accepted) and max_step = initial_step = h.
    // The Jacobian is exact and the problem linear, so Newton is exact and the error is the
    // method's alone: it must fall like h⁵ (Radau IIA, 3 stages, order 2s − 1 = 5).
    let omega = 1.0;
    let error = |h: f64| {
        let options = Radau5Options {
            relative_tolerance: 1.0,
            absolute_tolerance: 1.0,
            initial_step: Some(h),
            max_step: h,
            ..Radau5Options::default()
        };
        let mut x = [1.0, 0.0];
        let steps = run(&mut Oscillator { omega }, options, &mut x, 2.0);
        assert_eq!(steps, (2.0 / h).round() as usize);
        (x[0] - 2.0_f64.cos()).hypot(x[1] + 2.0_f64.sin())
    };
    let (e1, e2) = (error(0.2), error(0.1));
    let order = (e1 / e2).log2();
    // The asymptotic ratio is 32 (order 5.0); at h = 0.2 the next term still shows, 4.8–5.2
    // is the order and nothing of order 4 or 6 passes.
    assert!(
        (4.8..=5.2).contains(&order),
        "order {order} ({e1:e}, {e2:e})"
    );
}

#[test]
fn dense_output_follows_the_exact_solution() {
    let omega = 2.0 * std::f64::consts::PI;
    let mut radau = Radau5::new(2, Radau5Options::with_tolerances(1e-10, 1e-12));
    let mut worst: f64 = 0.0;
    let mut count = 0;
    let mut x = [1.0, 0.0];
    radau
        .integrate(&mut Oscillator { omega }, 0.0, &mut x, 2.0, 1e-3, |t, s| {
            worst = worst.max((s[0] - (omega * t).cos()).abs());
            count += 1;
            Ok(())
        })
        .unwrap();
    assert_eq!(count, 2001);
    // The collocation polynomial is of order 3 between the nodes; at rtol 1e-10 the steps
    // keep it at the 1e-9 level (measured); a wrong coefficient in it gives errors ~1e-3.
    assert!(worst < 1e-8, "dense output error {worst:e}");
}

#[test]
fn prothero_robinson_is_stiff_and_exact() {
    let mut x = [0.0];
    let options = Radau5Options::with_tolerances(1e-10, 1e-12);
    let steps = run(
        &mut ProtheroRobinson { lambda: -1e6 },
        options,
        &mut x,
        10.0,
    );
    // An explicit method would need |hλ| ≲ 3, i.e. > 3e6 steps; L-stability lets the steps
    // follow sin t alone (20 steps measured at rtol 1e-10).
    assert!(steps < 100, "{steps} steps");
    // Measured error 3.6e-11 at rtol 1e-10 (RADAU5's tolerance mapping aims at an error about
    // rtol); a first-order error (a wrong stage weight) would be ~1e-2.
    assert!(
        (x[0] - 10.0_f64.sin()).abs() < 1e-10,
        "y = {} vs {}",
        x[0],
        10.0_f64.sin()
    );
}

#[test]
fn robertson_matches_the_test_set_reference() {
    // Hairer & Wanner's test set (also scipy's Radau, LSODA and BDF at rtol 1e-13 agree with
    // these to 1e-12 relative): y(40).
    let reference = [
        0.715_827_068_719_313_5,
        9.185_534_764_557_763e-6,
        0.284_163_745_745_891_9,
    ];
    let mut y = [1.0, 0.0, 0.0];
    let options = Radau5Options::with_tolerances(1e-10, 1e-14);
    let steps = run(&mut Robertson, options, &mut y, 40.0);
    for (i, (v, r)) in y.iter().zip(&reference).enumerate() {
        // rtol 1e-10: the error is tolerance-proportional, 1e-8 relative leaves margin.
        assert!((v - r).abs() < 1e-8 * r, "y{} = {v:e} vs {r:e}", i + 1);
    }
    assert!(steps < 2000, "{steps} steps");
}
