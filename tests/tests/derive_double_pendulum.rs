//! The double pendulum compiled through `#[derive(Multibody)]`: the generated fixed-size
//! functions and the `Multibody` impl against the hand-derived closed forms (Lagrange) at seeded
//! random states, to 1e-12 relative; dimension errors instead of panics; run-time parameters.

use mbs_runtime::{Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The textbook double pendulum of `tests/specs/double_pendulum.toml`.
#[derive(Debug, Multibody)]
#[mbs(spec = "specs/double_pendulum.toml")]
pub struct DoublePendulum;

/// The closed forms: `M`, `k`, `q`, `V` and the tip position (see `mbs-codegen/tests/textbook.rs`
/// for the derivation).
fn closed_forms(
    p: &DoublePendulumParameters,
    y: [f64; 2],
    yd: [f64; 2],
) -> ([f64; 4], [f64; 2], [f64; 2], f64, [f64; 2]) {
    let (g, m1, m2, l1, l2) = (p.g, p.m1, p.m2, p.l1, p.l2);
    let (p1, p2) = (y[0], y[1]);
    let (w1, w2) = (yd[0], yd[1]);
    let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * p2.cos();
    let m12 = m2 * l2 * l2 + m2 * l1 * l2 * p2.cos();
    let m22 = m2 * l2 * l2;
    let h = m2 * l1 * l2 * p2.sin();
    let k = [-h * (2.0 * w1 * w2 + w2 * w2), h * w1 * w1];
    let s12 = (p1 + p2).sin();
    let q = [
        -(m1 + m2) * g * l1 * p1.sin() - m2 * g * l2 * s12,
        -m2 * g * l2 * s12,
    ];
    let v = -g * (m1 * l1 * p1.cos() + m2 * (l1 * p1.cos() + l2 * (p1 + p2).cos()));
    let tip = [
        -l1 * p1.sin() - l2 * s12,
        -l1 * p1.cos() - l2 * (p1 + p2).cos(),
    ];
    ([m11, m12, m12, m22], k, q, v, tip)
}

fn close(what: &str, actual: &[f64], expected: &[f64]) {
    let scale = expected.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= 1e-12 * scale,
            "{what}[{i}]: {a:e} vs {e:e}"
        );
    }
    assert_eq!(actual.len(), expected.len(), "{what}");
}

#[test]
fn generated_functions_match_closed_forms() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..50 {
        let p = DoublePendulumParameters {
            m1: rng.random_range(0.5..2.0),
            m2: rng.random_range(0.5..2.0),
            l1: rng.random_range(0.5..2.0),
            l2: rng.random_range(0.5..2.0),
            ..DoublePendulumParameters::default()
        };
        let p = DoublePendulumPreparedParameters::new(&p);
        let y = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)];
        let yd = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)];
        let (mass, k, q, v, tip) = closed_forms(&p, y, yd);

        let mut m = [[0.0; 2]; 2];
        DoublePendulum::mass_matrix(&p, &y, &mut m);
        close("M", m.as_flattened(), &mass);
        let mut kk = [0.0; 2];
        DoublePendulum::k(&p, &y, &yd, &mut kk);
        close("k", &kk, &k);
        let mut qq = [0.0; 2];
        DoublePendulum::q(&p, &y, &yd, &[], 0.0, &mut qq);
        close("q", &qq, &q);
        close("V", &[DoublePendulum::potential_energy(&p, &y)], &[v]);
        let mut out = [0.0; 2];
        DoublePendulum::outputs(&p, &y, &yd, &[0.0; 2], &mut out);
        close("tip", &out, &tip);

        // The combined evaluation agrees with the single functions.
        let mut e = DoublePendulumEvaluation::default();
        DoublePendulum::evaluate(&p, &y, &yd, &[], 0.0, &mut e);
        close("evaluate M", e.mass_matrix.as_flattened(), &mass);
        close("evaluate k", &e.k, &k);
        close("evaluate q", &e.q, &q);
    }
}

#[test]
fn multibody_impl_matches_and_checks_lengths() {
    let mut model = DoublePendulumModel::new();
    model
        .set_parameter("l2", 0.7)
        .expect("l2 is a literal parameter");
    assert_eq!(model.parameter("l2"), Some(0.7));
    assert!(matches!(
        model.set_parameter("nope", 1.0),
        Err(ModelError::UnknownParameter { .. })
    ));
    let dims = model.dimensions();
    assert_eq!(
        (
            dims.open_coordinates,
            dims.constraints,
            dims.minimal_coordinates
        ),
        (2, 0, 2)
    );
    assert_eq!(model.coordinate_name(1), "phi2");
    assert_eq!(model.output_name(1), "tip_position_z");
    assert_eq!(model.coordinate_name(9), "");

    let (y, yd) = ([0.4, -1.1], [0.3, 2.0]);
    let mut out = Evaluation::new(dims);
    model
        .evaluate(&y, &yd, &[], 0.0, &mut out)
        .expect("sizes match");
    let (mass, k, q, _, _) = closed_forms(model.parameters(), y, yd);
    close("M", out.mass_matrix.as_slice(), &mass); // symmetric, so column-major is the same
    close("k", out.k.as_slice(), &k);
    close("q", out.q.as_slice(), &q);

    // Residual Jacobians against central differences of M ÿ + k − q.
    let ydd = [0.5, -0.25];
    let residual = |y: [f64; 2], yd: [f64; 2]| {
        let mut e = Evaluation::new(dims);
        model
            .evaluate(&y, &yd, &[], 0.0, &mut e)
            .expect("sizes match");
        [0, 1].map(|i| {
            e.mass_matrix[(i, 0)] * ydd[0] + e.mass_matrix[(i, 1)] * ydd[1] + e.k[i] - e.q[i]
        })
    };
    let mut jac = ResidualJacobians::new(dims);
    model
        .residual_jacobians(&y, &yd, &ydd, &[], 0.0, &mut jac)
        .expect("sizes match");
    let h = 1e-6;
    for j in 0..2 {
        let (mut yp, mut ym, mut vp, mut vm) = (y, y, yd, yd);
        yp[j] += h;
        ym[j] -= h;
        vp[j] += h;
        vm[j] -= h;
        let (rp, rm) = (residual(yp, yd), residual(ym, yd));
        let (sp, sm) = (residual(y, vp), residual(y, vm));
        for i in 0..2 {
            // Central differences: truncation O(h²) ~ 1e-12 times the third derivative, rounding
            // ~ 1e-16 / 1e-6; 1e-7 absolute bounds both for these O(10) magnitudes.
            assert!((jac.d_coordinates[(i, j)] - (rp[i] - rm[i]) / (2.0 * h)).abs() < 1e-7);
            assert!((jac.d_velocities[(i, j)] - (sp[i] - sm[i]) / (2.0 * h)).abs() < 1e-7);
        }
    }

    // Wrong lengths are errors, not panics.
    let err = model
        .evaluate(&[0.0; 3], &yd, &[], 0.0, &mut out)
        .unwrap_err();
    assert_eq!(
        err,
        ModelError::Dimension {
            argument: "y",
            expected: 2,
            actual: 3
        }
    );
    let mut small = Evaluation::new(mbs_runtime::Dimensions {
        open_coordinates: 1,
        ..dims
    });
    assert!(model.evaluate(&y, &yd, &[], 0.0, &mut small).is_err());
    assert!(model.outputs(&y, &yd, &[0.0], &mut [0.0; 2]).is_err());
    assert!(model.potential_energy(&[0.0]).is_err());
    let mut reference = [1.0; 2];
    model
        .reference_coordinates(&mut reference)
        .expect("sizes match");
    assert_eq!(reference, [0.0, 0.0]);
}

/// The model's prepared parameters follow every way of changing the parameters: the mass
/// matrix reads `l₂²` and `m₂ l₂` as hoisted constants, so a setter that did not prepare again
/// would leave the evaluation at the old values (and this test at 1e-12 would fail).
#[test]
fn parameter_changes_reach_the_hoisted_constants() {
    let (y, yd) = ([0.4, -1.1], [0.3, 2.0]);
    let evaluated = |model: &DoublePendulumModel| {
        let mut out = Evaluation::new(model.dimensions());
        model
            .evaluate(&y, &yd, &[], 0.0, &mut out)
            .expect("sizes match");
        (
            out.mass_matrix.as_slice().to_vec(),
            out.k.as_slice().to_vec(),
        )
    };
    let check = |model: &DoublePendulumModel, l2: f64| {
        assert_eq!(model.parameters().l2, l2);
        let (mass, k, _, _, _) = closed_forms(model.parameters(), y, yd);
        let (m, kk) = evaluated(model);
        close("M", &m, &mass);
        close("k", &kk, &k);
    };
    let mut model = DoublePendulumModel::new();
    check(&model, 1.0);
    model.update_parameters(|p| p.l2 = 0.6);
    check(&model, 0.6);
    model
        .update_parameters(|p| p.try_set("l2", 1.7))
        .expect("l2 is a literal parameter");
    check(&model, 1.7);
    model
        .set_parameter("l2", 0.3)
        .expect("l2 is a literal parameter");
    check(&model, 0.3);
    let mut p = *model.parameters();
    p.l2 = 2.5;
    model.set_parameters(p);
    check(&model, 2.5);
    check(&DoublePendulumModel::with_parameters(p), 2.5);
    // The prepared value is the parameters' own: equal parameters, equal prepared values.
    assert_eq!(
        *DoublePendulumModel::with_parameters(p).prepared(),
        DoublePendulumPreparedParameters::new(&p)
    );
}
