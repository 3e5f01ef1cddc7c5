//! Finite-difference consistency of the generic solver at seeded random states of two models
//! that exercise every feature (see `planar_kitchen_sink`, `spatial_kitchen_sink`):
//! `C = ∂c/∂y`, `γ = (∂(C ẏ)/∂y) ẏ`, the residual Jacobians against central differences of
//! `evaluate`, output velocities and accelerations against differences of positions and
//! velocities, and Lagrange's identity for the velocity terms.
//!
//! Five-point central differences with h = 1e-3 have truncation error ~h⁴ |f⁽⁵⁾| ≈ 1e-12 and
//! rounding ~ε |f| / h ≈ 1e-10 for residuals of O(1e3) N, so 1e-8 relative (max-norm, scale at
//! least 1) leaves margin without hiding bugs (a wrong term is O(1)).

mod generic_support;

use generic_support::*;
use mbs_runtime::generic::GenericModel;
use mbs_runtime::{Multibody, ResidualJacobians};
use nalgebra::{DMatrix, DVector};

const H: f64 = 1e-3;
const TOL: f64 = 1e-8;

fn models() -> Vec<(&'static str, GenericModel)> {
    vec![
        ("planar", planar_kitchen_sink().build()),
        ("spatial", spatial_kitchen_sink().build()),
    ]
}

struct State {
    y: Vec<f64>,
    yd: Vec<f64>,
    ydd: Vec<f64>,
    u: Vec<f64>,
    t: f64,
}

fn states(model: &GenericModel, seed: u64, count: usize) -> Vec<State> {
    let d = model.dimensions();
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| State {
            y: rng.vector(d.open_coordinates, -1.0, 1.0),
            yd: rng.vector(d.open_coordinates, -2.0, 2.0),
            ydd: rng.vector(d.open_coordinates, -3.0, 3.0),
            u: rng.vector(d.inputs, -5.0, 5.0),
            t: rng.uniform(0.0, 2.0),
        })
        .collect()
}

fn residual(
    model: &GenericModel,
    y: &[f64],
    yd: &[f64],
    ydd: &[f64],
    u: &[f64],
    t: f64,
) -> Vec<f64> {
    let e = evaluate(model, y, yd, u, t);
    let r = &e.mass_matrix * DVector::from_column_slice(ydd) + &e.k - &e.q;
    r.as_slice().to_vec()
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for (name, model) in models() {
        for s in states(&model, 31, 20) {
            let e = evaluate(&model, &s.y, &s.yd, &s.u, s.t);
            assert_eq!(e.mass_matrix, e.mass_matrix.transpose(), "{name}");
            assert!(
                e.mass_matrix.clone().cholesky().is_some(),
                "{name}: M not positive definite"
            );
        }
    }
}

#[test]
fn closing_jacobian_and_gamma_match_finite_differences() {
    for (name, model) in models() {
        let d = model.dimensions();
        let n = d.open_coordinates;
        for s in states(&model, 32, 20) {
            let e = evaluate(&model, &s.y, &s.yd, &s.u, s.t);
            let c_of = |q: &[f64]| {
                let mut c = vec![0.0; d.constraints];
                model.closing_conditions(q, &mut c).unwrap();
                c
            };
            for i in 0..n {
                let fd = central(c_of, &s.y, &unit(n, i), H);
                assert_close(
                    &format!("{name} C[:, {i}]"),
                    e.closing_jacobian.column(i).as_slice(),
                    &fd,
                    TOL,
                );
            }
            let yd = DVector::from_column_slice(&s.yd);
            let c_ydot = |q: &[f64]| {
                let mut cj = DMatrix::zeros(d.constraints, n);
                model.closing_jacobian(q, &mut cj).unwrap();
                (cj * &yd).as_slice().to_vec()
            };
            let fd = central(c_ydot, &s.y, &s.yd, H);
            assert_close(&format!("{name} gamma"), e.gamma.as_slice(), &fd, TOL);
            assert_close(&format!("{name} c"), e.c.as_slice(), &c_of(&s.y), 0.0);
        }
    }
}

#[test]
fn residual_jacobians_match_central_differences_of_evaluate() {
    for (name, model) in models() {
        let d = model.dimensions();
        let n = d.open_coordinates;
        let mut jac = ResidualJacobians::new(d);
        for s in states(&model, 33, 10) {
            model
                .residual_jacobians(&s.y, &s.yd, &s.ydd, &s.u, s.t, &mut jac)
                .unwrap();
            for i in 0..n {
                let dir = unit(n, i);
                let fd = central(
                    |q| residual(&model, q, &s.yd, &s.ydd, &s.u, s.t),
                    &s.y,
                    &dir,
                    H,
                );
                assert_close(
                    &format!("{name} dr/dy[{i}]"),
                    jac.d_coordinates.column(i).as_slice(),
                    &fd,
                    TOL,
                );
                let fd = central(
                    |v| residual(&model, &s.y, v, &s.ydd, &s.u, s.t),
                    &s.yd,
                    &dir,
                    H,
                );
                assert_close(
                    &format!("{name} dr/dyd[{i}]"),
                    jac.d_velocities.column(i).as_slice(),
                    &fd,
                    TOL,
                );
            }
            for i in 0..d.inputs {
                let fd = central(
                    |u| residual(&model, &s.y, &s.yd, &s.ydd, u, s.t),
                    &s.u,
                    &unit(d.inputs, i),
                    H,
                );
                assert_close(
                    &format!("{name} dr/du[{i}]"),
                    jac.d_inputs.column(i).as_slice(),
                    &fd,
                    TOL,
                );
            }
        }
    }
}

#[test]
fn output_velocities_and_accelerations_are_time_derivatives() {
    for (name, model) in models() {
        let d = model.dimensions();
        let n = d.open_coordinates;
        // Outputs are [position, velocity, acceleration] of one point.
        let k = d.outputs / 3;
        for s in states(&model, 34, 20) {
            let outputs = |y: &[f64], yd: &[f64]| {
                let mut out = vec![0.0; d.outputs];
                model.outputs(y, yd, &s.ydd, &mut out).unwrap();
                out
            };
            let now = outputs(&s.y, &s.yd);
            let position = |y: &[f64]| outputs(y, &s.yd)[..k].to_vec();
            let fd = central(position, &s.y, &s.yd, H);
            assert_close(&format!("{name} velocity"), &now[k..2 * k], &fd, TOL);
            // Along the trajectory y(τ) = y + τ ẏ + …, ẏ(τ) = ẏ + τ ÿ.
            let mut x = s.y.clone();
            x.extend_from_slice(&s.yd);
            let mut dir = s.yd.clone();
            dir.extend_from_slice(&s.ydd);
            let velocity = |x: &[f64]| outputs(&x[..n], &x[n..])[k..2 * k].to_vec();
            let fd = central(velocity, &x, &dir, H);
            assert_close(&format!("{name} acceleration"), &now[2 * k..], &fd, TOL);
        }
    }
}

#[test]
fn velocity_terms_satisfy_lagranges_identity() {
    for mut b in [planar_kitchen_sink(), spatial_kitchen_sink()] {
        b.model.couplings.clear();
        let model = b.build();
        let n = model.dimensions().open_coordinates;
        for s in states(&model, 35, 10) {
            let mass = |q: &[f64]| evaluate(&model, q, &vec![0.0; n], &s.u, s.t).mass_matrix;
            let w = DVector::from_column_slice(&s.yd);
            let flat = |q: &[f64]| mass(q).as_slice().to_vec();
            let m_dot = DMatrix::from_column_slice(n, n, &central(flat, &s.y, &s.yd, H));
            let mut want = m_dot * &w;
            for i in 0..n {
                let dm = DMatrix::from_column_slice(n, n, &central(flat, &s.y, &unit(n, i), H));
                want[i] -= 0.5 * (w.transpose() * dm * &w)[0];
            }
            let e = evaluate(&model, &s.y, &s.yd, &s.u, s.t);
            assert_close("k vs Lagrange", e.k.as_slice(), want.as_slice(), TOL);
        }
    }
}
