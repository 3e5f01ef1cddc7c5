//! Every spec shipped in the repository compiles into a generic model whose `C`, `γ` and
//! residual Jacobians agree with finite differences of its own `c` and `evaluate` at seeded
//! random states near the reference; and the PTS model reproduces the paper's Eq. 4 statics
//! (MODEL.md): with the equilibrium inputs, the applied forces at the reference configuration
//! are balanced by joint reactions alone, `q − k ∈ range(Cᵀ)`.

mod generic_support;

use std::path::PathBuf;

use generic_support::*;
use mbs_runtime::generic::GenericModel;
use mbs_runtime::{ModelNames, Multibody, ResidualJacobians};
use nalgebra::{DMatrix, DVector};

const SPECS: [&str; 5] = [
    "pts-model/specs/pts2d.toml",
    "tests/specs/double_pendulum.toml",
    "tests/specs/slider_crank.toml",
    "tests/specs/spatial_double_pendulum.toml",
    "tests/specs/spring_mass.toml",
];

fn load(relative: &str) -> GenericModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    let model = mbs_spec::load(&path).unwrap_or_else(|e| panic!("{relative}:\n{e}"));
    GenericModel::new(&model).unwrap_or_else(|e| panic!("{relative}: {e}"))
}

#[test]
fn shipped_specs_are_consistent_with_finite_differences() {
    for spec in SPECS {
        let model = load(spec);
        let d = model.dimensions();
        let n = d.open_coordinates;
        let mut reference = vec![0.0; n];
        model.reference_coordinates(&mut reference).unwrap();
        let mut rng = Rng(51);
        let mut jac = ResidualJacobians::new(d);
        for _ in 0..5 {
            let dy = rng.vector(n, -0.2, 0.2);
            let y = shifted(&reference, &dy, 1.0);
            let yd = rng.vector(n, -1.0, 1.0);
            let ydd = rng.vector(n, -1.0, 1.0);
            let u = rng.vector(d.inputs, -100.0, 100.0);
            let e = evaluate(&model, &y, &yd, &u, 0.3);
            let c_of = |q: &[f64]| {
                let mut c = vec![0.0; d.constraints];
                model.closing_conditions(q, &mut c).unwrap();
                c
            };
            // Five-point differences, h = 1e-3: see generic_consistency.rs for the tolerance.
            for i in 0..n {
                let fd = central(c_of, &y, &unit(n, i), 1e-3);
                assert_close(
                    &format!("{spec} C[:, {i}]"),
                    e.closing_jacobian.column(i).as_slice(),
                    &fd,
                    1e-8,
                );
            }
            let ydv = DVector::from_column_slice(&yd);
            let c_ydot = |q: &[f64]| {
                let mut cj = DMatrix::zeros(d.constraints, n);
                model.closing_jacobian(q, &mut cj).unwrap();
                (cj * &ydv).as_slice().to_vec()
            };
            assert_close(
                &format!("{spec} gamma"),
                e.gamma.as_slice(),
                &central(c_ydot, &y, &yd, 1e-3),
                1e-8,
            );
            let residual = |y: &[f64], yd: &[f64]| {
                let e = evaluate(&model, y, yd, &u, 0.3);
                (&e.mass_matrix * DVector::from_column_slice(&ydd) + &e.k - &e.q)
                    .as_slice()
                    .to_vec()
            };
            model
                .residual_jacobians(&y, &yd, &ydd, &u, 0.3, &mut jac)
                .unwrap();
            for i in 0..n {
                let fd = central(|q| residual(q, &yd), &y, &unit(n, i), 1e-3);
                assert_close(
                    &format!("{spec} dr/dy[{i}]"),
                    jac.d_coordinates.column(i).as_slice(),
                    &fd,
                    1e-8,
                );
                let fd = central(|v| residual(&y, v), &yd, &unit(n, i), 1e-3);
                assert_close(
                    &format!("{spec} dr/dyd[{i}]"),
                    jac.d_velocities.column(i).as_slice(),
                    &fd,
                    1e-8,
                );
            }
        }
    }
}

#[test]
fn pts_reference_configuration_is_in_equilibrium_with_eq4_inputs() {
    let model = load("pts-model/specs/pts2d.toml");
    let d = model.dimensions();
    let (n, g) = (d.open_coordinates, 9.81);
    let (m_b, m_c, m_a) = (200.0, 1000.0, 10.0);
    // MODEL.md, "Checks that follow from the paper".
    let f_a = (m_c / 2.0 + m_a) * g;
    let f_bz = (m_c + m_b + 2.0 * m_a) * g;
    let t_b = -g * (m_b * 0.165 + (m_c + 2.0 * m_a) * 0.915);
    let mut u = vec![0.0; d.inputs];
    for (i, value) in u.iter_mut().enumerate() {
        *value = match model.input_name(i) {
            "F_A1" | "F_A2" => f_a,
            "F_bz" => f_bz,
            "T_b" => t_b,
            _ => 0.0,
        };
    }
    let mut y = vec![0.0; n];
    model.reference_coordinates(&mut y).unwrap();
    let e = evaluate(&model, &y, &vec![0.0; n], &u, 0.0);
    assert!(
        e.c.amax() < 1e-12,
        "reference violates the closure: {}",
        e.c
    );
    assert!(
        e.k.amax() < 1e-6,
        "springs are deflected at the reference: {}",
        e.k
    );
    let f = &e.q - &e.k;
    let ct = e.closing_jacobian.transpose();
    let lambda = (&e.closing_jacobian * &ct)
        .lu()
        .solve(&(&e.closing_jacobian * &f))
        .unwrap();
    let unbalanced = &f - &ct * lambda;
    // Forces of O(1e4) N: 1e-9 relative is far below any geometry or sign error.
    assert!(
        unbalanced.amax() <= 1e-9 * f.amax(),
        "unbalanced {unbalanced}"
    );
    // And it is not trivially balanced: a 1 % wrong actuator force is not.
    for (i, value) in u.iter_mut().enumerate() {
        if model.input_name(i) == "F_A1" {
            *value *= 1.01;
        }
    }
    let e = evaluate(&model, &y, &vec![0.0; n], &u, 0.0);
    let f = &e.q - &e.k;
    let lambda = (&e.closing_jacobian * &ct)
        .lu()
        .solve(&(&e.closing_jacobian * &f))
        .unwrap();
    assert!((&f - &ct * lambda).amax() > 1.0);
}
