//! The three ways of emitting the residual Jacobians: symbolic matrices (one CSE program,
//! differentiated entry by entry, `jacobians = "symbolic"`) and columns from the emitted
//! forward-mode residual tangent (`"tangents"`, the default) agree for pts2d at seeded random
//! states, and the tangent is the Jacobian times the direction; with `"none"` neither is
//! emitted and the trait call, linearization and statics fail with a clear error.

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

#[allow(dead_code)]
mod symbolic {
    use mbs_runtime::Multibody;

    /// pts2d with its residual Jacobians as symbolic matrices.
    #[derive(Debug, Multibody)]
    #[mbs(spec = "../pts-model/specs/pts2d.toml", jacobians = "symbolic")]
    pub struct Pts2d;
}

#[allow(dead_code)]
mod omitted {
    use mbs_runtime::Multibody;

    /// The double pendulum without residual Jacobians.
    #[derive(Debug, Multibody)]
    #[mbs(spec = "specs/double_pendulum.toml", jacobians = "none")]
    pub struct DoublePendulumWithoutJacobians;
}

#[allow(dead_code)]
mod by_tangents {
    include!(concat!(env!("OUT_DIR"), "/pts2d_by_tangents.rs"));
}

use by_tangents::{Pts2dByTangents, Pts2dByTangentsResidualJacobians};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use symbolic::{Pts2d, Pts2dPreparedParameters, Pts2dResidualJacobians};

fn random<const N: usize>(rng: &mut ChaCha8Rng, scale: f64) -> [f64; N] {
    std::array::from_fn(|_| rng.random_range(-scale..scale))
}

fn max_abs<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> f64 {
    m.iter().flatten().fold(0.0, |a, b| a.max(b.abs()))
}

fn assert_same<const R: usize, const C: usize>(what: &str, a: &[[f64; C]; R], b: &[[f64; C]; R]) {
    // Same derivatives, different association order: agreement to rounding, relative to the
    // largest entry (entries span 1e-3 … 1e7 here: stiffnesses next to small lever arms).
    let scale = max_abs(a).max(1.0);
    for i in 0..R {
        for j in 0..C {
            assert!(
                (a[i][j] - b[i][j]).abs() <= 1e-12 * scale,
                "{what}[{i}][{j}]: symbolic {} vs by tangents {}",
                a[i][j],
                b[i][j]
            );
        }
    }
}

#[test]
fn symbolic_and_tangent_jacobians_agree() {
    let p = Pts2dPreparedParameters::default();
    let pt = by_tangents::Pts2dByTangentsPreparedParameters::default();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..50 {
        let mut y = Pts2d::REFERENCE_COORDINATES;
        let dy: [f64; 10] = random(&mut rng, 0.05);
        y.iter_mut().zip(dy).for_each(|(y, d)| *y += d);
        let yd: [f64; 10] = random(&mut rng, 0.5);
        let ydd: [f64; 10] = random(&mut rng, 5.0);
        let u: [f64; 7] = random(&mut rng, 1e4);
        let t = rng.random_range(0.0..10.0);
        let mut a = Pts2dResidualJacobians::default();
        Pts2d::residual_jacobians(&p, &y, &yd, &ydd, &u, t, &mut a);
        let mut b = Pts2dByTangentsResidualJacobians::default();
        Pts2dByTangents::residual_jacobians(&pt, &y, &yd, &ydd, &u, t, &mut b);
        assert_same("d_coordinates", &a.d_coordinates, &b.d_coordinates);
        assert_same("d_velocities", &a.d_velocities, &b.d_velocities);
        assert_same("d_inputs", &a.d_inputs, &b.d_inputs);

        // The tangent along a random direction is J_y δy + J_ẏ δẏ + J_u δu.
        let (vy, vyd, vu): ([f64; 10], [f64; 10], [f64; 7]) = (
            random(&mut rng, 1.0),
            random(&mut rng, 1.0),
            random(&mut rng, 1.0),
        );
        let mut tangent = [0.0; 10];
        Pts2d::residual_tangent(&p, &y, &yd, &ydd, &u, t, &vy, &vyd, &vu, &mut tangent);
        let scale = max_abs(&a.d_coordinates)
            .max(max_abs(&a.d_velocities))
            .max(1.0);
        for i in 0..10 {
            let expected: f64 = (0..10)
                .map(|j| a.d_coordinates[i][j] * vy[j] + a.d_velocities[i][j] * vyd[j])
                .sum::<f64>()
                + (0..7).map(|j| a.d_inputs[i][j] * vu[j]).sum::<f64>();
            assert!(
                (tangent[i] - expected).abs() <= 1e-11 * scale,
                "tangent[{i}] {} vs J·v {expected}",
                tangent[i]
            );
        }
    }
}

#[test]
fn without_jacobians_the_trait_linearization_and_statics_say_so() {
    use mbs_runtime::{ModelError, Multibody, ResidualJacobians, RuntimeError};
    let model = omitted::DoublePendulumWithoutJacobiansModel::new();
    let dims = model.dimensions();
    let mut out = ResidualJacobians::new(dims);
    let error = model
        .residual_jacobians(&[0.0; 2], &[0.0; 2], &[0.0; 2], &[], 0.0, &mut out)
        .unwrap_err();
    assert!(
        matches!(
            error,
            ModelError::NotGenerated {
                function: "residual_jacobians",
                ..
            }
        ),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("jacobians = \"none\"") && message.contains("\"tangents\""),
        "{message}"
    );
    // The model itself still evaluates.
    let mut evaluation = mbs_runtime::Evaluation::new(dims);
    model
        .evaluate(&[0.1, 0.2], &[0.0; 2], &[], 0.0, &mut evaluation)
        .unwrap();
    assert!(evaluation.mass_matrix[(0, 0)] > 0.0);
    // Linearization about the hanging equilibrium needs the Jacobians: the error says why.
    let linear = mbs_runtime::linearize(&model, &[0.0, 0.0], &[], &[], &[]).unwrap_err();
    assert!(
        matches!(linear, RuntimeError::Model(ModelError::NotGenerated { .. })),
        "{linear:?}"
    );
    assert!(
        linear.to_string().contains("residual_jacobians"),
        "{linear}"
    );
    // So does the statics' Newton iteration.
    let statics = mbs_runtime::equilibrium(
        &model,
        &[],
        &[0.1, 0.1],
        mbs_runtime::StaticsOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            statics,
            RuntimeError::Model(ModelError::NotGenerated { .. })
        ),
        "{statics:?}"
    );
}
