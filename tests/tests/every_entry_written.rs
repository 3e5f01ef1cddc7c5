//! Every emitted output-writing function writes every entry of its output: each is called
//! twice at the same seeded state, once into a buffer pre-filled with NaN and once into one
//! pre-filled with 0.0, and the results must be bit-identical. An entry the function left
//! unwritten keeps its pre-fill and differs (NaN against 0.0), so this fails if the emitter
//! skips a structural zero (the functions do not zero their buffers first).
//!
//! Models: pts2d (symbolic residual Jacobians), pts2d with the Jacobians from residual
//! tangents, and the slider-crank textbook spec (a closed loop).

#[allow(dead_code)]
mod pts2d {
    include!(concat!(env!("OUT_DIR"), "/pts2d.rs"));
}

#[allow(dead_code)]
mod pts2d_by_tangents {
    include!(concat!(env!("OUT_DIR"), "/pts2d_by_tangents.rs"));
}

#[allow(dead_code)]
mod slider_crank {
    include!(concat!(env!("OUT_DIR"), "/agree_slider_crank.rs"));
}

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The bits of every entry, in order (NaNs compare by their bits).
fn bits<'a>(values: impl IntoIterator<Item = &'a f64>) -> Vec<u64> {
    values.into_iter().map(|v| v.to_bits()).collect()
}

fn random<const N: usize>(rng: &mut ChaCha8Rng, scale: f64) -> [f64; N] {
    std::array::from_fn(|_| rng.random_range(-scale..scale))
}

/// Calls `write` into `fill`-filled buffers made by `make(fill)`, for NaN and 0.0, and asserts
/// the entries (listed by `entries`) are bit-identical and that there are `expected` of them.
fn check<B>(
    what: &str,
    expected: usize,
    make: impl Fn(f64) -> B,
    entries: impl Fn(&B) -> Vec<u64>,
    write: impl Fn(&mut B),
) {
    let mut from_nan = make(f64::NAN);
    let mut from_zero = make(0.0);
    write(&mut from_nan);
    write(&mut from_zero);
    let (a, b) = (entries(&from_nan), entries(&from_zero));
    assert_eq!(a.len(), expected, "{what}: entry count");
    let unwritten: Vec<usize> = (0..a.len()).filter(|&i| a[i] != b[i]).collect();
    assert!(
        unwritten.is_empty(),
        "{what}: entries {unwritten:?} (flattened, row-major) are not written"
    );
}

/// The check for every output-writing function of one generated model.
macro_rules! every_entry_written {
    ($test:ident, $module:ident, $ty:ident, $params:ident, $evaluation:ident, $jacobians:ident) => {
        #[test]
        fn $test() {
            use $module::{$evaluation, $jacobians, $params, $ty};
            const N: usize = $ty::OPEN_COORDINATES;
            const NC: usize = $ty::CONSTRAINTS;
            const NU: usize = $ty::INPUTS;
            const NO: usize = $ty::OUTPUTS;
            let p = $params::default();
            let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0008);
            for _ in 0..5 {
                let mut y = $ty::REFERENCE_COORDINATES;
                let dy0: [f64; N] = random(&mut rng, 0.05);
                y.iter_mut().zip(dy0).for_each(|(y, d)| *y += d);
                let yd: [f64; N] = random(&mut rng, 0.5);
                let ydd: [f64; N] = random(&mut rng, 5.0);
                let u: [f64; NU] = random(&mut rng, 1e3);
                let t = rng.random_range(0.0..10.0);
                let (dy, dyd): ([f64; N], [f64; N]) =
                    (random(&mut rng, 1.0), random(&mut rng, 1.0));
                let du: [f64; NU] = random(&mut rng, 1.0);

                let vector = |v: &[f64]| bits(v);
                let matrix = |m: &[[f64; N]]| bits(m.iter().flatten());
                check(
                    "mass_matrix",
                    N * N,
                    |f| [[f; N]; N],
                    |m| matrix(m),
                    |m| $ty::mass_matrix(&p, &y, m),
                );
                check(
                    "k",
                    N,
                    |f| [f; N],
                    |v| vector(v),
                    |v| $ty::k(&p, &y, &yd, v),
                );
                check(
                    "q",
                    N,
                    |f| [f; N],
                    |v| vector(v),
                    |v| $ty::q(&p, &y, &yd, &u, t, v),
                );
                check(
                    "closing_conditions",
                    NC,
                    |f| [f; NC],
                    |v| vector(v),
                    |v| $ty::closing_conditions(&p, &y, v),
                );
                check(
                    "closing_jacobian",
                    NC * N,
                    |f| [[f; N]; NC],
                    |m| matrix(m),
                    |m| $ty::closing_jacobian(&p, &y, m),
                );
                check(
                    "gamma",
                    NC,
                    |f| [f; NC],
                    |v| vector(v),
                    |v| $ty::gamma(&p, &y, &yd, v),
                );
                check(
                    "outputs",
                    NO,
                    |f| [f; NO],
                    |v| vector(v),
                    |v| $ty::outputs(&p, &y, &yd, &ydd, v),
                );
                check(
                    "residual_tangent",
                    N,
                    |f| [f; N],
                    |v| vector(v),
                    |v| $ty::residual_tangent(&p, &y, &yd, &ydd, &u, t, &dy, &dyd, &du, v),
                );
                check(
                    "evaluate",
                    N * N + 2 * N + NC + NC * N + NC,
                    |f| $evaluation {
                        mass_matrix: [[f; N]; N],
                        k: [f; N],
                        q: [f; N],
                        c: [f; NC],
                        closing_jacobian: [[f; N]; NC],
                        gamma: [f; NC],
                    },
                    |e| {
                        let mut all = matrix(&e.mass_matrix);
                        all.extend(vector(&e.k));
                        all.extend(vector(&e.q));
                        all.extend(vector(&e.c));
                        all.extend(matrix(&e.closing_jacobian));
                        all.extend(vector(&e.gamma));
                        all
                    },
                    |e| $ty::evaluate(&p, &y, &yd, &u, t, e),
                );
                check(
                    "residual_jacobians",
                    2 * N * N + N * NU,
                    |f| $jacobians {
                        d_coordinates: [[f; N]; N],
                        d_velocities: [[f; N]; N],
                        d_inputs: [[f; NU]; N],
                    },
                    |j| {
                        let mut all = matrix(&j.d_coordinates);
                        all.extend(matrix(&j.d_velocities));
                        all.extend(bits(j.d_inputs.iter().flatten()));
                        all
                    },
                    |j| $ty::residual_jacobians(&p, &y, &yd, &ydd, &u, t, j),
                );
            }
        }
    };
}

every_entry_written!(
    pts2d_writes_every_entry,
    pts2d,
    Pts2d,
    Pts2dPreparedParameters,
    Pts2dEvaluation,
    Pts2dResidualJacobians
);
every_entry_written!(
    pts2d_by_tangents_writes_every_entry,
    pts2d_by_tangents,
    Pts2dByTangents,
    Pts2dByTangentsPreparedParameters,
    Pts2dByTangentsEvaluation,
    Pts2dByTangentsResidualJacobians
);
every_entry_written!(
    slider_crank_writes_every_entry,
    slider_crank,
    AgreeSliderCrank,
    AgreeSliderCrankPreparedParameters,
    AgreeSliderCrankEvaluation,
    AgreeSliderCrankResidualJacobians
);

/// The check itself can fail: a function that skips an entry is caught.
#[test]
fn a_skipped_entry_is_detected() {
    let result = std::panic::catch_unwind(|| {
        check("skips entry 1", 2, |f| [f; 2], |v| bits(v), |v| v[0] = 1.0);
    });
    assert!(result.is_err());
    check(
        "writes both",
        2,
        |f| [f; 2],
        |v| bits(v),
        |v| *v = [1.0, 2.0],
    );
}
