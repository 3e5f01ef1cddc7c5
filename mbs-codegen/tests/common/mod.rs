//! Shared helpers of the derivation tests: spec loading, seeded random states, comparisons.
#![allow(dead_code)]

use mbs_codegen::eom::{Equations, State, parameter_values};
use mbs_spec::{Model, ParameterDefinition};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Load a spec of the workspace's `tests/specs` (or any path relative to the workspace root).
pub fn load(relative: &str) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    mbs_spec::load(&path).unwrap_or_else(|d| panic!("{}", d.one_line()))
}

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random state: literal parameters scaled by a random factor in [0.5, 2] (so no two equal
/// spec values stay equal), coordinates and rates in [-2, 2].
pub fn random_state(model: &Model, rng: &mut ChaCha8Rng) -> State {
    let factors: Vec<f64> = (0..model.parameters.len())
        .map(|_| rng.random_range(0.5..2.0))
        .collect();
    let parameters = parameter_values(model, &|i| match model.parameters[i].definition {
        ParameterDefinition::Literal(v) => v * factors[i],
        ParameterDefinition::Derived(_) => f64::NAN,
    });
    let n = model.open_dofs();
    let mut vector = |len: usize| -> Vec<f64> { (0..len).map(|_| rng.random_range(-2.0..2.0)).collect() };
    State {
        parameters,
        y: vector(n),
        yd: vector(n),
        ydd: vector(n),
        u: vector(model.inputs.len()),
        t: 0.7,
    }
}

/// The value of parameter `name` in `state`.
pub fn param(model: &Model, state: &State, name: &str) -> f64 {
    state.parameters[model.parameter(name).expect("parameter exists").0]
}

/// Assert `actual ≈ expected` to `1e-12` relative to the larger of the entry and the vector's
/// largest expected magnitude (a cancellation in one entry is still rounding at that scale).
pub fn assert_close(what: &str, actual: &[f64], expected: &[f64]) {
    assert_eq!(actual.len(), expected.len(), "{what}: length");
    let scale = expected.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= 1e-12 * scale,
            "{what}[{i}]: got {a:e}, expected {e:e} (scale {scale:e})"
        );
    }
}

/// Flatten a row-major matrix.
pub fn flat(rows: &[Vec<f64>]) -> Vec<f64> {
    rows.iter().flatten().copied().collect()
}

/// Derive, panicking with the error.
pub fn derive(model: &Model) -> Equations {
    Equations::derive(model).unwrap_or_else(|e| panic!("{e}"))
}
