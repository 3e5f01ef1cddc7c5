//! The hand-written test models are right: their Jacobians, closing Jacobians and γ agree with
//! central finite differences.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;

#[test]
fn test_model_derivatives_match_finite_differences() {
    let dp = unit_double_pendulum();
    check_model_derivatives(&dp, &[0.7, -0.4], &[1.3, -2.1], &[0.5, 0.9], &[0.3], 1e-7);
    let p = Pendulum {
        damping: 0.4,
        ..rod_pendulum()
    };
    check_model_derivatives(&p, &[0.9], &[1.2], &[0.1], &[0.2], 1e-7);
    let sm = SpringMass {
        mass: 2.0,
        stiffness: 300.0,
        damping: 3.0,
    };
    check_model_derivatives(&sm, &[0.1], &[0.7], &[0.0], &[1.0], 1e-7);
    let ap = AbsolutePendulum {
        damping: 0.3,
        ..absolute_rod_pendulum()
    };
    check_model_derivatives(
        &ap,
        &[0.2, -0.5, 0.4],
        &[0.3, 0.1, 1.7],
        &[0.1, 0.2, 0.3],
        &[0.5, 1.0],
        1e-7,
    );
    let sc = SliderCrank::standard();
    check_model_derivatives(
        &sc,
        &[0.6, -0.2, 0.35],
        &[3.0, -1.0, 0.4],
        &[0.0, 1.0, 2.0],
        &[0.1],
        1e-7,
    );
}
