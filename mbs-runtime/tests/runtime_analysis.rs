//! Statics, linearization and modes against analytic values and against finite differences of
//! the full nonlinear reduced dynamics.
#![allow(clippy::needless_range_loop)]

mod common;

use std::f64::consts::PI;

use common::*;
use mbs_runtime::{
    ConstantInputs, Multibody, OdeSystem, PartitionedSystem, RuntimeError, StaticsOptions,
    equilibrium, holding_inputs, linearize, modes, undamped_modes,
};
use nalgebra::DMatrix;

/// `(∂ẋ/∂x, ∂ẋ/∂u, ∂out/∂x, ∂out/∂u)` of the nonlinear closed-loop system by central
/// differences at state `x0`, inputs `u0`.
fn finite_difference_linearization(
    model: &dyn Multibody,
    x0: &[f64],
    u0: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let dims = model.dimensions();
    let (n, nu, no) = (x0.len(), u0.len(), dims.outputs);
    let eval = |x: &[f64], u: &[f64]| {
        let mut sys = PartitionedSystem::new(model, ConstantInputs(u.to_vec())).unwrap();
        let mut dx = vec![0.0; n];
        sys.derivative(0.0, x, &mut dx).unwrap();
        let mut out = vec![0.0; no];
        sys.outputs(0.0, x, &mut out).unwrap();
        (dx, out)
    };
    let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, nu));
    let (mut c, mut d) = (DMatrix::zeros(no, n), DMatrix::zeros(no, nu));
    let h = 1e-6;
    for j in 0..n {
        let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
        xp[j] += h;
        xm[j] -= h;
        let ((fp, op), (fm, om)) = (eval(&xp, u0), eval(&xm, u0));
        for i in 0..n {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..no {
            c[(i, j)] = (op[i] - om[i]) / (2.0 * h);
        }
    }
    for j in 0..nu {
        let (mut up, mut um) = (u0.to_vec(), u0.to_vec());
        up[j] += h;
        um[j] -= h;
        let ((fp, op), (fm, om)) = (eval(x0, &up), eval(x0, &um));
        for i in 0..n {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..no {
            d[(i, j)] = (op[i] - om[i]) / (2.0 * h);
        }
    }
    (a, b, c, d)
}

fn assert_close(exact: &DMatrix<f64>, fd: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(exact.shape(), fd.shape(), "{what} shape");
    let scale = fd.amax().max(1.0);
    let err = (exact - fd).amax();
    assert!(
        err <= tol * scale,
        "{what}: exact\n{exact}\nvs finite differences\n{fd}\nerror {err:e}"
    );
}

/// Linearize at `y_eq` and compare A, B, C, D to finite differences of the nonlinear system.
fn check_linearization(model: &dyn Multibody, y_eq: &[f64], u_eq: &[f64]) {
    let dims = model.dimensions();
    let inputs: Vec<usize> = (0..dims.inputs).collect();
    let outputs: Vec<usize> = (0..dims.outputs).collect();
    let lin = linearize(model, y_eq, u_eq, &inputs, &outputs).unwrap();
    let mut x0 = y_eq.to_vec();
    x0.extend(vec![0.0; y_eq.len()]);
    let (a, b, c, d) = finite_difference_linearization(model, &x0, u_eq);
    assert_close(&lin.a, &a, 1e-6, "A");
    assert_close(&lin.b, &b, 1e-6, "B");
    assert_close(&lin.c, &c, 1e-6, "C");
    assert_close(&lin.d, &d, 1e-6, "D");
}

#[test]
fn point_pendulum_small_amplitude_frequency() {
    let model = Pendulum {
        mass: 1.5,
        length: 0.7,
        inertia: 0.0,
        damping: 0.0,
    };
    let lin = linearize(&model, &[0.0], &[0.0], &[0], &[0, 1]).unwrap();
    let m = modes(&lin.a).unwrap();
    assert_eq!(m.len(), 1);
    let expect = (G / 0.7).sqrt() / (2.0 * PI);
    assert!((m[0].frequency_hz - expect).abs() < 1e-12 * expect);
    assert!(m[0].damping_ratio.abs() < 1e-12);
    let u = undamped_modes(&lin.mass, &lin.stiffness).unwrap();
    assert!((u[0].frequency_hz - expect).abs() < 1e-12 * expect);
}

#[test]
fn double_pendulum_linear_modes() {
    let model = unit_double_pendulum();
    let lin = linearize(&model, &[0.0, 0.0], &[0.0], &[0], &[0, 1]).unwrap();
    let m = modes(&lin.a).unwrap();
    assert_eq!(m.len(), 2);
    let s2 = 2.0_f64.sqrt();
    let expect = [(G * (2.0 - s2)).sqrt(), (G * (2.0 + s2)).sqrt()];
    for (mode, w) in m.iter().zip(expect) {
        assert!(
            (mode.frequency_hz * 2.0 * PI - w).abs() < 1e-10 * w,
            "{} vs {w}",
            mode.frequency_hz * 2.0 * PI
        );
        assert!(mode.damping_ratio.abs() < 1e-10);
    }
    // Shapes: θ2/θ1 = +√2 (in phase, low) and −√2 (anti-phase, high); normalized to max = 1.
    let ratio = |k: usize| (m[k].shape[0] / m[k].shape[1]).re;
    assert!((ratio(0) - 1.0 / s2).abs() < 1e-8, "{}", ratio(0));
    assert!((ratio(1) + 1.0 / s2).abs() < 1e-8, "{}", ratio(1));
    let u = undamped_modes(&lin.mass, &lin.stiffness).unwrap();
    for (mode, w) in u.iter().zip(expect) {
        assert!((mode.omega_squared.sqrt() - w).abs() < 1e-10 * w);
    }
    // Away from rest the double pendulum is nonlinear: A against finite differences at an
    // equilibrium held by a torque.
    let hold =
        holding_inputs(&model, &[0.4, 0.2], &[0.0], &[0], StaticsOptions::default()).unwrap();
    // One torque on θ1 cannot hold θ = (0.4, 0.2): the θ2 row has gravity m2 g l2 sin θ2 only,
    // so least squares leaves exactly that residual and balances the θ1 row.
    assert!(
        (hold.residual - G * 0.2_f64.sin()).abs() < 1e-10,
        "{}",
        hold.residual
    );
    assert!((hold.inputs[0] - 2.0 * G * 0.4_f64.sin()).abs() < 1e-10);
    let t = 2.0 * G * 0.3_f64.sin();
    let eq = equilibrium(&model, &[t], &[0.0, 0.0], StaticsOptions::default()).unwrap();
    assert!(
        (eq.minimal[0] - 0.3).abs() < 1e-12 && eq.minimal[1].abs() < 1e-12,
        "{:?}",
        eq.minimal
    );
    check_linearization(&model, &eq.minimal, &[t]);
}

#[test]
fn spring_mass_frequency_damping_and_statics() {
    let (m, k, d) = (3.0, 1200.0, 6.0);
    let model = SpringMass {
        mass: m,
        stiffness: k,
        damping: d,
    };
    let eq = equilibrium(&model, &[0.0], &[0.0], StaticsOptions::default()).unwrap();
    assert!((eq.minimal[0] + m * G / k).abs() < 1e-14);
    let lin = linearize(&model, &eq.minimal, &[0.0], &[0], &[0]).unwrap();
    let mode = &modes(&lin.a).unwrap()[0];
    let wn = (k / m).sqrt();
    assert!((mode.frequency_hz * 2.0 * PI - wn).abs() < 1e-10 * wn);
    let zeta = d / (2.0 * (k * m).sqrt());
    assert!((mode.damping_ratio - zeta).abs() < 1e-12);
    assert!(
        (mode.damped_frequency_hz * 2.0 * PI - wn * (1.0 - zeta * zeta).sqrt()).abs() < 1e-10 * wn
    );
    let hold = holding_inputs(&model, &[0.0], &[0.0], &[0], StaticsOptions::default()).unwrap();
    assert!((hold.inputs[0] - m * G).abs() < 1e-10 && hold.residual < 1e-9);
    check_linearization(&model, &eq.minimal, &[0.0]);
}

/// The closed-loop pendulum's whole stiffness is geometric (from the constraint force through
/// the constraint curvature); it must match the open-chain pendulum.
#[test]
fn closed_loop_pendulum_modes_match_open_chain() {
    let (open, closed) = (rod_pendulum(), absolute_rod_pendulum());
    let phi0: f64 = 0.5;
    let (m, l, i) = (open.mass, open.length, open.inertia);
    let torque = m * G * l * phi0.sin();
    let eq = equilibrium(&closed, &[torque, 0.0], &[0.0], StaticsOptions::default()).unwrap();
    assert!((eq.minimal[0] - phi0).abs() < 1e-12);
    assert!(
        (eq.open[0] - l * phi0.sin()).abs() < 1e-12 && (eq.open[1] + l * phi0.cos()).abs() < 1e-12
    );
    let lc = linearize(&closed, &[phi0], &[torque, 0.0], &[0], &[0, 1]).unwrap();
    let lo = linearize(&open, &[phi0], &[torque], &[0], &[0, 1]).unwrap();
    let expect = (m * G * l * phi0.cos() / (i + m * l * l)).sqrt() / (2.0 * PI);
    let (fc, fo) = (
        modes(&lc.a).unwrap()[0].frequency_hz,
        modes(&lo.a).unwrap()[0].frequency_hz,
    );
    assert!((fc - expect).abs() < 1e-12 * expect, "{fc} vs {expect}");
    assert!((fo - expect).abs() < 1e-12 * expect);
    assert!((&lc.c - &lo.c).amax() < 1e-8 && (&lc.b - &lo.b).amax() < 1e-12);
    let damped = AbsolutePendulum {
        damping: 0.7,
        ..closed
    };
    check_linearization(&damped, &[phi0], &[torque, 0.0]);
}

#[test]
fn redundant_inputs_share_the_load_with_minimum_norm() {
    let model = absolute_rod_pendulum();
    let phi0: f64 = 0.6;
    let (m, l) = (model.mass, model.length);
    let needed = m * G * l * phi0.sin();
    // Generalized force on φ: T + l cos φ · F_x. Minimum norm: (T, F) ∝ (1, l cos φ).
    let k = needed / (1.0 + (l * phi0.cos()).powi(2));
    let hold = holding_inputs(
        &model,
        &[phi0],
        &[0.0, 0.0],
        &[0, 1],
        StaticsOptions::default(),
    )
    .unwrap();
    assert!((hold.inputs[0] - k).abs() < 1e-10, "{:?}", hold.inputs);
    assert!((hold.inputs[1] - k * l * phi0.cos()).abs() < 1e-10);
    assert!(hold.residual < 1e-9);
    // With the force held at 1 N only the torque is free.
    let hold = holding_inputs(
        &model,
        &[phi0],
        &[0.0, 1.0],
        &[0],
        StaticsOptions::default(),
    )
    .unwrap();
    assert!((hold.inputs[0] - (needed - l * phi0.cos())).abs() < 1e-10);
    assert_eq!(hold.inputs[1], 1.0);
}

#[test]
fn slider_crank_statics_and_linearization() {
    let model = SliderCrank::standard();
    let (r, l, k, s0) = (model.crank, model.rod, model.stiffness, model.spring_origin);
    let theta0: f64 = 0.9;
    // Independent virtual work: T = k (s − s0) ds/dθ.
    let root = (l * l - (r * theta0.sin()).powi(2)).sqrt();
    let s = r * theta0.cos() + root;
    let ds = -r * theta0.sin() - r * r * theta0.sin() * theta0.cos() / root;
    let torque = k * (s - s0) * ds;
    let hold = holding_inputs(&model, &[theta0], &[0.0], &[0], StaticsOptions::default()).unwrap();
    assert!(
        (hold.inputs[0] - torque).abs() < 1e-10 * torque.abs().max(1.0),
        "{} vs {torque}",
        hold.inputs[0]
    );
    let eq = equilibrium(&model, &[torque], &[0.6], StaticsOptions::default()).unwrap();
    assert!((eq.minimal[0] - theta0).abs() < 1e-10, "{:?}", eq.minimal);
    check_linearization(&model, &[theta0], &[torque]);
}

#[test]
fn linearization_away_from_equilibrium_is_refused() {
    let model = rod_pendulum();
    let err = linearize(&model, &[0.5], &[0.0], &[0], &[0]).unwrap_err();
    assert!(
        matches!(err, RuntimeError::NotAnEquilibrium { .. }),
        "{err}"
    );
    assert!(linearize(&model, &[0.0], &[0.0], &[3], &[0]).is_err());
}
