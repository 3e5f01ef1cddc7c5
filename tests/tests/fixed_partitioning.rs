//! The fixed-size loop closure (`mbs_runtime::FixedPartitioning`, arrays and compile-time
//! sizes, used with generated models) against the run-time-sized one (`Partitioning`, used
//! with every model): same closed configuration, velocities, accelerations and reduced
//! equations at seeded states of pts2d, the slider–crank and the spatial bushing rig (a
//! rotation closure), the same errors, and the same `PartitionedSystem` right-hand side.

use mbs_runtime::{
    ClosureOptions, ConstantInputs, FixedPartitioning, Multibody, OdeSystem, PartitionedSystem,
    Partitioning, RuntimeError,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[allow(dead_code)]
mod pts2d {
    include!(concat!(env!("OUT_DIR"), "/agree_pts2d.rs"));
}
#[allow(dead_code)]
mod spatial_bushings {
    include!(concat!(env!("OUT_DIR"), "/agree_spatial_bushings.rs"));
}
#[allow(dead_code)]
mod slider_crank {
    include!(concat!(env!("OUT_DIR"), "/agree_slider_crank.rs"));
}

use pts2d::{AgreePts2d, AgreePts2dModel};
use slider_crank::{AgreeSliderCrank, AgreeSliderCrankModel};
use spatial_bushings::{AgreeSpatialBushings, AgreeSpatialBushingsModel};

/// `max |a − b| ≤ tolerance · max(1, max |a|)`.
fn assert_close(what: &str, a: &[f64], b: &[f64], tolerance: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let error = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        error <= tolerance * scale,
        "{what}: differ by {error:e} (scale {scale:e})\n fixed   {a:?}\n dynamic {b:?}"
    );
}

/// Both closures at `states` (minimal `y`, `ẏ`, inputs `u`), one after the other. The
/// formulas are the same but the summation orders differ (measured 1.6e-15 relative on the
/// pts2d accelerations when both took the same Newton steps), and so do their starts: the
/// fixed-size closure starts from its predictor along `X` and may finish with simplified
/// Newton (`fixed::partitioning`, issue 16), the run-time-sized one from its warm start with
/// full Newton. Each stops within its tolerance of the constraint manifold (`1e-12 · ℓ`) and
/// takes `X` there (the fixed-size one again at its final correction when it stopped above
/// 1e-3 of the tolerance), so the closed coordinates agree to rounding after the final exact
/// correction, but what `X` carries (dependent velocities, `J`, accelerations, the reduced
/// equations) agrees to the tolerance times the conditioning of `C_d`: measured up to 2.5e-12
/// relative (pts2d's dependent velocities). Tolerances: 1e-14 on coordinates (m, rad), 1e-11
/// relative on the rest, 4× the worst measured, still 10⁹ below a wrong formula.
const CARRIED: f64 = 1e-11;

fn compare<M, const N: usize, const F: usize, const Q: usize, const U: usize>(
    model: &M,
    states: &[([f64; F], [f64; F], [f64; U])],
) where
    M: mbs_runtime::FixedMultibody<N, Q, U>,
{
    let mut fixed = FixedPartitioning::<N, F, Q, U>::new(model).expect("sizes fit");
    let mut dynamic = Partitioning::new(model).expect("sizes fit");
    for (i, (y, yd, u)) in states.iter().enumerate() {
        let (mut ydd_fixed, mut ydd_dynamic) = ([0.0; F], [0.0; F]);
        fixed
            .accelerations(model, 0.5, y, yd, u, &mut ydd_fixed)
            .unwrap_or_else(|e| panic!("state {i}: fixed: {e}"));
        dynamic
            .accelerations(model, 0.5, y, yd, u, &mut ydd_dynamic)
            .unwrap_or_else(|e| panic!("state {i}: dynamic: {e}"));
        let state = format!("state {i}");
        assert_close(
            &format!("{state}: y^b"),
            fixed.open_coordinates(),
            dynamic.open_coordinates(),
            1e-14,
        );
        assert_close(
            &format!("{state}: ẏ^b"),
            fixed.open_velocities(),
            dynamic.open_velocities(),
            CARRIED,
        );
        assert_close(&format!("{state}: ÿ"), &ydd_fixed, &ydd_dynamic, CARRIED);
        assert_close(
            &format!("{state}: ÿ^b"),
            fixed.open_accelerations(),
            dynamic.open_accelerations(),
            CARRIED,
        );
        let m_red: Vec<f64> = (0..F * F)
            .map(|k| fixed.reduced_mass_matrix()[k % F][k / F])
            .collect();
        assert_close(
            &format!("{state}: Jᵀ M J"),
            &m_red,
            dynamic.reduced_mass_matrix().as_slice(),
            CARRIED,
        );
        assert_close(
            &format!("{state}: reduced forces"),
            fixed.reduced_forces(),
            dynamic.reduced_forces().as_slice(),
            CARRIED,
        );
        let x: Vec<f64> = (0..N * F)
            .map(|k| {
                let (row, column) = (k % N, k / N);
                match fixed.dependent_indices().iter().position(|&d| d == row) {
                    Some(r) => fixed.dependent_jacobian()[r][column],
                    None => f64::from(u8::from(fixed.minimal_indices()[column] == row)),
                }
            })
            .collect();
        assert_close(
            &format!("{state}: J"),
            &x,
            dynamic.velocity_jacobian().as_slice(),
            CARRIED,
        );
    }
}

fn pts2d_states(count: usize) -> Vec<([f64; 6], [f64; 6], [f64; 7])> {
    let minimal: Vec<usize> = (0..10).filter(|&i| AgreePts2d::MINIMAL[i]).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(0xf1ed);
    (0..count)
        .map(|_| {
            let y = std::array::from_fn(|k| {
                AgreePts2d::REFERENCE_COORDINATES[minimal[k]] + rng.random_range(-0.01..0.01)
            });
            let yd = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
            let mut u = [5003.0, 5003.0, 0.0, 1.2e4, -9479.0, 0.0, 0.0];
            u[5] = rng.random_range(-4e3..4e3);
            u[6] = rng.random_range(-2e4..2e4);
            (y, yd, u)
        })
        .collect()
}

#[test]
fn pts2d_fixed_and_dynamic_closures_agree() {
    compare::<_, 10, 6, 4, 7>(&AgreePts2dModel::new(), &pts2d_states(50));
}

#[test]
fn slider_crank_fixed_and_dynamic_closures_agree() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x51c);
    // Crank angles away from the dead centres (where C_d is singular). Each state starts
    // from the previous closure, so Newton runs from a distant warm start several times.
    let states: Vec<([f64; 1], [f64; 1], [f64; 1])> = (0..50)
        .map(|_| {
            let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            (
                [sign * rng.random_range(0.3..2.8)],
                [rng.random_range(-5.0..5.0)],
                [rng.random_range(-10.0..10.0)],
            )
        })
        .collect();
    let model = AgreeSliderCrankModel::new();
    assert_eq!(AgreeSliderCrank::OPEN_COORDINATES, 3);
    compare::<_, 3, 1, 2, 1>(&model, &states);
}

#[test]
fn spatial_rotation_closure_fixed_and_dynamic_closures_agree() {
    // f^b = 8, f = 7, q = 1 (a rotation closure about one axis), two inputs.
    let minimal: Vec<usize> = (0..8)
        .filter(|&i| AgreeSpatialBushings::MINIMAL[i])
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5b);
    let states: Vec<([f64; 7], [f64; 7], [f64; 2])> = (0..50)
        .map(|_| {
            (
                std::array::from_fn(|k| {
                    AgreeSpatialBushings::REFERENCE_COORDINATES[minimal[k]]
                        + rng.random_range(-0.2..0.2)
                }),
                std::array::from_fn(|_| rng.random_range(-1.0..1.0)),
                [rng.random_range(-50.0..50.0), rng.random_range(-5.0..5.0)],
            )
        })
        .collect();
    compare::<_, 8, 7, 1, 2>(&AgreeSpatialBushingsModel::new(), &states);
}

#[test]
fn the_same_errors_are_reported() {
    let model = AgreePts2dModel::new();
    let (y, yd, u) = pts2d_states(1)[0];
    let mut fixed = FixedPartitioning::<10, 6, 4, 7>::new(&model).expect("sizes fit");
    let mut dynamic = Partitioning::new(&model).expect("sizes fit");
    let mut ydd = [0.0; 6];

    let mut bad = y;
    bad[3] = f64::NAN;
    // The fixed-size closure reports indices; the system around it (or `named`) adds the spec
    // names, which the run-time-sized closure adds itself.
    let a = fixed
        .accelerations(&model, 1.5, &bad, &yd, &u, &mut ydd)
        .map_err(|e| e.named(&model));
    let b = dynamic.accelerations(&model, 1.5, &bad, &yd, &u, &mut ydd);
    assert!(
        matches!(a, Err(RuntimeError::NonFinite { index: 3, .. })),
        "{a:?}"
    );
    assert_eq!(a, b);

    // No Newton iteration allowed, far from the warm start: not converged, same residual.
    let options = ClosureOptions {
        max_iterations: 0,
        ..ClosureOptions::default()
    };
    let mut fixed = FixedPartitioning::<10, 6, 4, 7>::with_options(&model, options).unwrap();
    let mut dynamic = Partitioning::with_options(&model, options).unwrap();
    let mut far = y;
    far[2] += 0.05;
    let a = fixed
        .accelerations(&model, 2.5, &far, &yd, &u, &mut ydd)
        .map_err(|e| e.named(&model));
    let b = dynamic.accelerations(&model, 2.5, &far, &yd, &u, &mut ydd);
    assert!(
        matches!(
            a,
            Err(RuntimeError::ClosureNotConverged { iterations: 0, .. })
        ),
        "{a:?}"
    );
    assert_eq!(a, b);

    // Wrong lengths are errors, not panics.
    let mut fixed = FixedPartitioning::<10, 6, 4, 7>::new(&model).expect("sizes fit");
    let a = fixed.accelerations(&model, 0.0, &y[..5], &yd, &u, &mut ydd);
    assert!(matches!(a, Err(RuntimeError::Model(_))), "{a:?}");
    let a = fixed.accelerations(&model, 0.0, &y, &yd, &u[..3], &mut ydd);
    assert!(matches!(a, Err(RuntimeError::Model(_))), "{a:?}");

    // Sizes that do not fit the model's partition.
    let wrong = FixedPartitioning::<10, 5, 4, 7>::new(&model);
    assert!(
        matches!(wrong, Err(RuntimeError::Partition { .. })),
        "{wrong:?}"
    );
}

#[test]
fn partitioned_system_runs_on_either_closure() {
    let model = AgreePts2dModel::new();
    let inputs = vec![5003.0, 5003.0, 0.0, 1.2e4, -9479.0, 100.0, -50.0];
    let mut fixed = PartitionedSystem::with_closure(
        &model,
        ConstantInputs(inputs.clone()),
        FixedPartitioning::<10, 6, 4, 7>::new(&model).unwrap(),
    )
    .unwrap();
    let mut dynamic = PartitionedSystem::new(&model, ConstantInputs(inputs)).unwrap();
    assert_eq!(fixed.dimension(), dynamic.dimension());
    for (i, (y, yd, _)) in pts2d_states(20).iter().enumerate() {
        let x: Vec<f64> = y.iter().chain(yd).copied().collect();
        let (mut a, mut b) = (vec![0.0; 12], vec![0.0; 12]);
        fixed.derivative(0.25, &x, &mut a).unwrap();
        dynamic.derivative(0.25, &x, &mut b).unwrap();
        assert_close(&format!("state {i}: ẋ"), &a, &b, CARRIED);
        let (ea, eb) = (
            fixed.energy(0.25, &x).unwrap(),
            dynamic.energy(0.25, &x).unwrap(),
        );
        assert!((ea - eb).abs() <= 1e-13 * ea.abs().max(1.0), "{ea} vs {eb}");
    }
    assert_eq!(model.dimensions().minimal_coordinates, 6);
}
