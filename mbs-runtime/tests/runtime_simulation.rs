//! Simulation: energy conservation, both closed-loop formulations against each other and
//! against the open-chain pendulum, integrator accuracy against analytic solutions, the
//! disturbance filter, and error reporting.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, LinearFilter, MultiplierSystem, OdeSystem,
    PartitionedSystem, Rk4, RuntimeError, Scenario, Sdirk3, SdirkOptions,
};
use nalgebra::Complex;

fn tight() -> DormandPrinceOptions {
    DormandPrinceOptions::with_tolerances(1e-12, 1e-12)
}

#[test]
fn double_pendulum_conserves_energy_over_ten_seconds() {
    let model = unit_double_pendulum();
    let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let mut x = sys.initial_state(&[1.0, -0.5], &[0.0, 0.8]).unwrap();
    let e0 = sys.energy(0.0, &x).unwrap();
    let mut energies = Vec::new();
    let mut dp = DormandPrince::new(4, tight());
    dp.integrate(
        &mut integrated_system(&model),
        0.0,
        &mut x,
        10.0,
        0.1,
        |t, x| {
            energies.push((t, x.to_vec()));
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(energies.len(), 101);
    let mut worst: f64 = 0.0;
    for (t, x) in &energies {
        worst = worst.max(((sys.energy(*t, x).unwrap() - e0) / e0).abs());
    }
    assert!(worst < 1e-9, "relative energy drift {worst:e}");
}

fn integrated_system(
    model: &DoublePendulum,
) -> PartitionedSystem<'_, DoublePendulum, ConstantInputs> {
    PartitionedSystem::new(model, ConstantInputs(vec![0.0])).unwrap()
}

/// Absolute-coordinate pendulum: partitioning vs multipliers vs the open-chain pendulum.
#[test]
fn closed_loop_pendulum_formulations_agree() {
    let (open, closed) = (rod_pendulum(), absolute_rod_pendulum());
    let (phi0, w0) = (1.2, -0.7);
    let torque = |t: f64| 0.3 * (3.0 * t).sin();
    let scenario = || {
        Scenario::new(vec![0.0, 0.0])
            .with_signal(0, torque)
            .unwrap()
    };
    let sample = 0.05;
    let t_end = 4.0;

    let mut part = PartitionedSystem::new(&closed, scenario()).unwrap();
    let mut xp = part.initial_state(&[phi0], &[w0]).unwrap();
    let mut traj_p = Vec::new();
    DormandPrince::new(2, tight())
        .integrate(&mut part, 0.0, &mut xp, t_end, sample, |t, x| {
            traj_p.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();

    let mut mult = MultiplierSystem::new(&closed, scenario()).unwrap();
    let l = closed.length;
    let yb = [l * phi0.sin(), -l * phi0.cos(), phi0];
    let ydb = [l * phi0.cos() * w0, l * phi0.sin() * w0, w0];
    let mut xm = mult.initial_state(&yb, &ydb).unwrap();
    let mut traj_m = Vec::new();
    DormandPrince::new(6, tight())
        .integrate(&mut mult, 0.0, &mut xm, t_end, sample, |t, x| {
            traj_m.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();

    let mut chain = PartitionedSystem::new(
        &open,
        Scenario::new(vec![0.0]).with_signal(0, torque).unwrap(),
    )
    .unwrap();
    let mut xo = chain.initial_state(&[phi0], &[w0]).unwrap();
    let mut traj_o = Vec::new();
    DormandPrince::new(2, tight())
        .integrate(&mut chain, 0.0, &mut xo, t_end, sample, |t, x| {
            traj_o.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();

    assert_eq!(traj_p.len(), 81);
    assert_eq!(traj_m.len(), traj_p.len());
    assert_eq!(traj_o.len(), traj_p.len());
    let (mut out_p, mut out_m) = ([0.0; 2], [0.0; 2]);
    for ((p, m), o) in traj_p.iter().zip(&traj_m).zip(&traj_o) {
        assert_eq!(p.0, m.0);
        let (c, cv) = mult.constraint_violation(&m.1).unwrap();
        assert!(c <= 1e-10, "|c| = {c:e} at t = {}", p.0);
        assert!(cv <= 1e-9, "|C yd| = {cv:e} at t = {}", p.0);
        assert!(
            (p.1[0] - m.1[2]).abs() < 1e-8,
            "phi at t = {}: {} vs {}",
            p.0,
            p.1[0],
            m.1[2]
        );
        assert!((p.1[1] - m.1[5]).abs() < 1e-8, "phi' at t = {}", p.0);
        assert!(
            (p.1[0] - o.1[0]).abs() < 1e-8,
            "closed vs open chain at t = {}",
            p.0
        );
        // Dependent coordinates and outputs agree too.
        part.outputs(p.0, &p.1, &mut out_p).unwrap();
        mult.outputs(m.0, &m.1, &mut out_m).unwrap();
        let yb_p = part.closure().open_coordinates();
        for i in 0..3 {
            assert!((yb_p[i] - m.1[i]).abs() < 1e-8);
        }
        for i in 0..2 {
            assert!((out_p[i] - out_m[i]).abs() < 1e-7 * (1.0 + out_m[i].abs()));
        }
    }
}

/// The slider-crank: a nonlinear loop (Newton on the coupler angle), conservative, so both
/// formulations must conserve energy and agree.
#[test]
fn slider_crank_formulations_agree_and_conserve_energy() {
    let model = SliderCrank::standard();
    let (theta0, w0) = (0.3, 6.0);
    let mut part = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let mut xp = part.initial_state(&[theta0], &[w0]).unwrap();
    let e0 = part.energy(0.0, &xp).unwrap();
    let yb: Vec<f64> = part.closure().open_coordinates().to_vec();
    let ydb: Vec<f64> = part.closure().open_velocities().to_vec();
    // Independent check of the closure: r sin θ = L sin ψ, s = r cos θ + L cos ψ.
    let psi = (model.crank * theta0.sin() / model.rod).asin();
    assert!((yb[1] - psi).abs() < 1e-12);
    assert!((yb[2] - (model.crank * theta0.cos() + model.rod * psi.cos())).abs() < 1e-12);

    let mut traj_p = Vec::new();
    DormandPrince::new(2, tight())
        .integrate(&mut part, 0.0, &mut xp, 2.0, 0.02, |t, x| {
            traj_p.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();
    let mut mult = MultiplierSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let mut xm = mult.initial_state(&yb, &ydb).unwrap();
    let mut traj_m = Vec::new();
    DormandPrince::new(6, tight())
        .integrate(&mut mult, 0.0, &mut xm, 2.0, 0.02, |t, x| {
            traj_m.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();
    for (p, m) in traj_p.iter().zip(&traj_m) {
        let (c, cv) = mult.constraint_violation(&m.1).unwrap();
        assert!(c <= 1e-10 && cv <= 1e-9, "violation {c:e} {cv:e}");
        assert!(
            (p.1[0] - m.1[0]).abs() < 1e-8,
            "theta at {}: {} vs {}",
            p.0,
            p.1[0],
            m.1[0]
        );
        let ep = part.energy(p.0, &p.1).unwrap();
        let em = mult.energy(m.0, &m.1).unwrap();
        assert!(
            ((ep - e0) / e0).abs() < 1e-9,
            "partitioned energy drift at {}",
            p.0
        );
        assert!(
            ((em - e0) / e0).abs() < 1e-8,
            "multiplier energy drift at {}",
            p.0
        );
    }
    // The crank swung through a large, nonlinear range.
    let (lo, hi) = traj_p.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        (lo.min(p.1[0]), hi.max(p.1[0]))
    });
    assert!(hi - lo > 1.0, "crank range {lo}..{hi}");
}

/// Damped, forced spring–mass: z(t) analytic for z(0) = z_eq + a, ż(0) = 0.
fn spring_mass_exact(t: f64, a: f64, m: f64, k: f64, d: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = d / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let z_eq = -m * G / k;
    z_eq + a * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
}

#[test]
fn rk4_and_dopri5_match_the_damped_oscillator() {
    let (m, k, d) = (2.0, 800.0, 4.0);
    let model = SpringMass {
        mass: m,
        stiffness: k,
        damping: d,
    };
    let z_eq = -m * G / k;
    let a = 0.01;
    let run_rk4 = |h: f64| {
        let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
        let mut x = sys.initial_state(&[z_eq + a], &[0.0]).unwrap();
        Rk4::new(2)
            .integrate(&mut sys, 0.0, &mut x, 1.0, h, |_, _| Ok(()))
            .unwrap();
        (x[0] - spring_mass_exact(1.0, a, m, k, d)).abs()
    };
    let (e1, e2) = (run_rk4(2e-3), run_rk4(1e-3));
    let order = (e1 / e2).log2();
    assert!((order - 4.0).abs() < 0.2, "RK4 observed order {order}");
    assert!(e2 < 1e-8);

    let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let mut x = sys.initial_state(&[z_eq + a], &[0.0]).unwrap();
    let mut worst: f64 = 0.0;
    DormandPrince::new(2, DormandPrinceOptions::with_tolerances(1e-10, 1e-12))
        .integrate(&mut sys, 0.0, &mut x, 1.0, 0.0137, |t, x| {
            worst = worst.max((x[0] - spring_mass_exact(t, a, m, k, d)).abs());
            Ok(())
        })
        .unwrap();
    // Dense output at off-step times, relative to the amplitude 1e-2.
    assert!(worst < 1e-10, "dense-output error {worst:e}");
}

/// A stiff linear test `ẋ = −λ (x − cos t) − sin t` (exact `cos t` from `x(0) = 1`) with
/// `λ = 1e5`: explicit RK4 at h = 0.01 blows up, SDIRK3 stays accurate and converges at
/// third order on a non-stiff problem.
#[derive(Debug)]
struct Stiff(f64);
impl OdeSystem for Stiff {
    fn dimension(&self) -> usize {
        1
    }
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = -self.0 * (x[0] - t.cos()) - t.sin();
        Ok(())
    }
}

#[test]
fn sdirk3_handles_stiffness_and_has_order_three() {
    let mut x = [1.0];
    Sdirk3::new(1, SdirkOptions::default())
        .integrate(&mut Stiff(1e5), 0.0, &mut x, 2.0, 0.01, |_, _| Ok(()))
        .unwrap();
    assert!(
        (x[0] - 2.0_f64.cos()).abs() < 1e-6,
        "stiff error {}",
        x[0] - 2.0_f64.cos()
    );
    let mut y = [1.0];
    let exploded = Rk4::new(1).integrate(&mut Stiff(1e5), 0.0, &mut y, 2.0, 0.01, |_, _| Ok(()));
    assert!(exploded.is_err() || !y[0].is_finite() || (y[0] - 2.0_f64.cos()).abs() > 1.0);

    // Order on the spring–mass (not stiff): error ratio for halved h ≈ 2³.
    let model = SpringMass {
        mass: 1.0,
        stiffness: 100.0,
        damping: 0.5,
    };
    let run = |h: f64| {
        let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
        let z_eq = -G / 100.0;
        let mut x = sys.initial_state(&[z_eq + 0.01], &[0.0]).unwrap();
        Sdirk3::new(
            2,
            SdirkOptions {
                newton_tolerance: 1e-13,
                ..SdirkOptions::default()
            },
        )
        .integrate(&mut sys, 0.0, &mut x, 1.0, h, |_, _| Ok(()))
        .unwrap();
        (x[0] - spring_mass_exact(1.0, 0.01, 1.0, 100.0, 0.5)).abs()
    };
    let order = (run(4e-3) / run(2e-3)).log2();
    assert!((order - 3.0).abs() < 0.25, "SDIRK3 observed order {order}");
}

fn pts_filter() -> LinearFilter {
    // (s + 5)³ = s³ + 15 s² + 75 s + 125
    LinearFilter::from_transfer_function(&[517.8], &[1.0, 15.0, 75.0, 125.0]).unwrap()
}

#[test]
fn disturbance_filter_has_unit_gain_at_one_hertz() {
    let f = pts_filter();
    let w = 2.0 * std::f64::consts::PI;
    let s = Complex::new(5.0, w);
    let direct = Complex::new(517.8, 0.0) / (s * s * s);
    let state_space = f.frequency_response(w).unwrap();
    assert!((state_space - direct).norm() < 1e-12 * direct.norm());
    assert!((direct.norm() - 1.0).abs() < 1e-4, "gain {}", direct.norm());
    // And a proper filter with a direct feedthrough: (2s + 3)/(s + 4) at ω = 1.
    let g = LinearFilter::from_transfer_function(&[2.0, 3.0], &[1.0, 4.0]).unwrap();
    let j = Complex::new(0.0, 1.0);
    let expect = (j * 2.0 + 3.0) / (j + 4.0);
    assert!((g.frequency_response(1.0).unwrap() - expect).norm() < 1e-14);
    assert!(LinearFilter::from_transfer_function(&[1.0, 0.0, 0.0], &[1.0, 1.0]).is_err());
}

/// The filter as extra states of a simulation, driven by a unit step: output against
/// `517.8/125 · (1 − e^{−5t} (1 + 5t + 12.5 t²))`, with the mechanics running alongside.
#[test]
fn filter_step_response_as_extra_states() {
    let model = SpringMass {
        mass: 1.0,
        stiffness: 100.0,
        damping: 2.0,
    };
    let scenario = Scenario::new(vec![0.0])
        .with_filtered_signal(0, pts_filter(), |_| 1.0)
        .unwrap();
    let mut sys = PartitionedSystem::new(&model, scenario).unwrap();
    let mut x = sys.initial_state(&[0.0], &[0.0]).unwrap();
    assert_eq!(x.len(), 5);
    let f = pts_filter();
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    DormandPrince::new(5, DormandPrinceOptions::with_tolerances(1e-11, 1e-12))
        .integrate(&mut sys, 0.0, &mut x, 3.0, 0.1, |t, x| {
            let exact = 517.8 / 125.0 * (1.0 - (-5.0 * t).exp() * (1.0 + 5.0 * t + 12.5 * t * t));
            worst = worst.max((f.output(&x[2..], 1.0) - exact).abs());
            checked += 1;
            Ok(())
        })
        .unwrap();
    assert_eq!(checked, 31);
    assert!(worst < 1e-9, "step response error {worst:e}");
    // The filtered input reached the mechanics: the mass moved off the spring's rest point.
    assert!(x[0].abs() > 1e-3);
}

#[test]
fn impossible_loop_closure_is_an_error_naming_the_time() {
    // Crank longer than the coupler: at θ = π/2, r sin θ = L sin ψ has no solution.
    let model = SliderCrank {
        crank: 0.5,
        ..SliderCrank::standard()
    };
    let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let x = [std::f64::consts::FRAC_PI_2, 0.0];
    let mut dx = [0.0; 2];
    let err = sys.derivative(1.25, &x, &mut dx).unwrap_err();
    match err {
        RuntimeError::ClosureNotConverged { time, residual, .. } => {
            assert_eq!(time, 1.25);
            assert!(residual > 1e-3);
        }
        RuntimeError::SingularClosingJacobian { time, .. } => assert_eq!(time, 1.25),
        other => panic!("unexpected error {other}"),
    }
    assert!(err.to_string().contains("t = 1.25"));
    // A NaN state is rejected, not propagated.
    let err = sys.derivative(0.5, &[f64::NAN, 0.0], &mut dx).unwrap_err();
    assert!(matches!(err, RuntimeError::NonFinite { .. }), "{err}");
}

/// Inputs from a `Cell` set between integrations, as a sampled controller's commands are.
#[derive(Debug)]
struct CommandedForce(std::rc::Rc<std::cell::Cell<f64>>);

impl mbs_runtime::Excitation for CommandedForce {
    /// One extra state, a lag `ė = F − e` that reads the command without passing it as u.
    fn extra_states(&self) -> usize {
        1
    }
    fn inputs(&self, _t: f64, _y: &[f64], _yd: &[f64], _extra: &[f64], u: &mut [f64]) {
        u[0] = self.0.get();
    }
    fn extra_derivatives(
        &self,
        _t: f64,
        _y: &[f64],
        _yd: &[f64],
        extra: &[f64],
        _u: &[f64],
        dx: &mut [f64],
    ) {
        dx[0] = self.0.get() - extra[0];
    }
}

#[test]
fn a_command_changed_between_two_evaluations_at_the_same_state_is_seen() {
    // PartitionedSystem returns the last right-hand side again for the same (t, x) bits; an
    // excitation that changed behind `&self` in between must not get the stale one.
    let (m, k, d) = (2.0, 800.0, 4.0);
    let model = SpringMass {
        mass: m,
        stiffness: k,
        damping: d,
    };
    let command = std::rc::Rc::new(std::cell::Cell::new(0.0));
    let mut sys = PartitionedSystem::new(&model, CommandedForce(command.clone())).unwrap();
    let (z, v) = (0.01, 0.2);
    let mut x = sys.initial_state(&[z], &[v]).unwrap();
    assert_eq!(x.len(), 3);
    x[2] = 5.0;
    let mut dx = vec![0.0; 3];
    sys.derivative(0.5, &x, &mut dx).unwrap();
    // m z̈ = −k z − d ż − m g + F, by hand.
    let by_hand = |f: f64| (-k * z - d * v - m * G + f) / m;
    assert_eq!(dx[0], v);
    assert!((dx[1] - by_hand(0.0)).abs() <= 1e-13 * by_hand(0.0).abs());
    assert_eq!(dx[2], -5.0);
    command.set(30.0);
    sys.derivative(0.5, &x, &mut dx).unwrap();
    assert!(
        (dx[1] - by_hand(30.0)).abs() <= 1e-13 * by_hand(30.0).abs(),
        "after the command changed: {} against {}",
        dx[1],
        by_hand(30.0)
    );
    assert_eq!(
        dx[2], 25.0,
        "the lag's derivative after the command changed"
    );
}
