//! The two ways of emitting the residual Jacobians agree: symbolic matrices (one CSE program,
//! differentiated entry by entry) and columns from the emitted forward-mode residual tangent,
//! for pts2d at seeded random states; and the tangent is the Jacobian times the direction.

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

#[allow(dead_code)]
mod symbolic {
    include!(concat!(env!("OUT_DIR"), "/pts2d.rs"));
}

#[allow(dead_code)]
mod by_tangents {
    include!(concat!(env!("OUT_DIR"), "/pts2d_by_tangents.rs"));
}

use by_tangents::{Pts2dByTangents, Pts2dByTangentsResidualJacobians};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use symbolic::{Pts2d, Pts2dParameters, Pts2dResidualJacobians};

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
    let p = Pts2dParameters::default();
    let pt = by_tangents::Pts2dByTangentsParameters::default();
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
