//! The recursive formulation of the derivation (Newton–Euler subtree wrenches, composite
//! inertias) against the generic solver (numeric kinematics, no shared derivation code): every
//! member of the scaling family up to N = 20 and every spec shipped in the repository, at
//! seeded states, for `M^b`, `k^b`, `q^b`, `c`, `C`, `γ`, evaluated in process through the CSE
//! program the emitted code is written from. And the growth of `k` + `q`: linear in the
//! number of links of both chains.

use mbs_bench::family::Family;
use mbs_bench::states::{DEFAULT_SEED, seeded_states};
use mbs_codegen::eom::{Equations, Formulation, State, parameter_values};
use mbs_codegen::symbolic::{ExprId, Program};
use mbs_runtime::{Evaluation, GenericModel, Multibody};
use mbs_spec::{Model, ParameterDefinition};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Everything `evaluate` returns, flattened in a fixed order, with the lengths of the parts.
fn roots(equations: &Equations) -> Vec<ExprId> {
    let mut roots: Vec<ExprId> = equations
        .mass_matrix
        .to_rows()
        .into_iter()
        .flatten()
        .collect();
    roots.extend_from_slice(&equations.k);
    roots.extend_from_slice(&equations.q);
    roots.extend_from_slice(&equations.c);
    roots.extend(equations.closing_jacobian.iter().flatten().copied());
    roots.extend_from_slice(&equations.gamma);
    roots
}

fn generic_values(evaluation: &Evaluation) -> Vec<f64> {
    // nalgebra is column-major; the equations are row-major.
    let row_major = |m: &mbs_runtime::nalgebra::DMatrix<f64>| -> Vec<f64> {
        (0..m.nrows())
            .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| m[(i, j)])
            .collect()
    };
    let mut out = row_major(&evaluation.mass_matrix);
    out.extend(evaluation.k.iter());
    out.extend(evaluation.q.iter());
    out.extend(evaluation.c.iter());
    out.extend(row_major(&evaluation.closing_jacobian));
    out.extend(evaluation.gamma.iter());
    out
}

/// `states` seeded states (coordinates ±π, velocities ±2, inputs ±100, t in [0, 10)); the
/// formulation's values and the generic solver's agree to 1e-10 relative in the max-norm of
/// all quantities together (entries span orders of magnitude; an entry-wise test would
/// measure the rounding of the small ones against nothing). Rounding of the two evaluation
/// orders is ~1e-15 relative; 1e-10 leaves room for the cancellation in deep chains.
fn check(name: &str, model: &Model, formulation: Formulation, states: usize) {
    let equations = Equations::derive_in(model, None, Some(formulation))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(equations.formulation, formulation);
    let generic = GenericModel::new(model).unwrap_or_else(|e| panic!("{name}: {e}"));
    let dims = generic.dimensions();
    let parameters = parameter_values(model, &|i| match model.parameters[i].definition {
        ParameterDefinition::Literal(v) => v,
        ParameterDefinition::Derived(_) => f64::NAN,
    });
    let constants = equations.parameter_constant_values(&State {
        parameters: parameters.clone(),
        ..State::default()
    });
    let roots = roots(&equations);
    let program = Program::new(&equations.arena, &roots);
    let mut rng = ChaCha8Rng::seed_from_u64(DEFAULT_SEED);
    let mut evaluation = Evaluation::new(dims);
    let mut values = vec![0.0; roots.len()];
    for (index, state) in seeded_states(dims.open_coordinates, states, DEFAULT_SEED)
        .iter()
        .enumerate()
    {
        let u: Vec<f64> = (0..dims.inputs)
            .map(|_| rng.random_range(-100.0..100.0))
            .collect();
        let t = rng.random_range(0.0..10.0);
        generic
            .evaluate(&state.y, &state.yd, &u, t, &mut evaluation)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let expected = generic_values(&evaluation);
        let at = State {
            parameters: parameters.clone(),
            y: state.y.clone(),
            yd: state.yd.clone(),
            ydd: Vec::new(),
            u,
            t,
        };
        program.eval(&|s| equations.symbol_value(&at, &constants, s), &mut values);
        let scale = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let error = (values.iter().zip(&expected)).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            error <= 1e-10 * scale.max(1e-300),
            "{name} ({formulation:?}), state {index}: differs by {error:e} (scale {scale:e})"
        );
    }
}

fn member(family: Family, n: usize) -> Model {
    mbs_spec::parse_str(&family.spec(n), &format!("{}.toml", family.model_name(n)))
        .unwrap_or_else(|d| panic!("{}: {}", family.model_name(n), d.one_line()))
}

#[test]
fn the_scaling_family_up_to_20_links_matches_the_generic_solver() {
    for (family, sizes, states) in [
        (Family::PlanarChain, &[1, 2, 5, 10, 20][..], 200),
        (Family::SpatialChain, &[1, 2, 5, 10, 20][..], 100),
        (Family::FourBarChain, &[1, 2, 5][..], 100),
    ] {
        for &n in sizes {
            check(
                &family.model_name(n),
                &member(family, n),
                Formulation::Recursive,
                states,
            );
        }
    }
}

#[test]
fn every_shipped_spec_matches_the_generic_solver_in_both_formulations() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut specs = vec![root.join("pts-model/specs/pts2d.toml")];
    let mut textbook: Vec<_> = std::fs::read_dir(root.join("tests/specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    textbook.sort();
    specs.extend(textbook);
    assert!(specs.len() >= 5, "{specs:?}");
    for path in specs {
        let model = mbs_spec::load(&path).unwrap_or_else(|d| panic!("{}: {d}", path.display()));
        let name = path.display().to_string();
        for formulation in [Formulation::Recursive, Formulation::Projection] {
            check(&name, &model, formulation, 200);
        }
    }
}

/// Operations after CSE of `k` and `q` together.
fn k_and_q_operations(model: &Model) -> u64 {
    let equations = Equations::derive_in(model, None, Some(Formulation::Recursive)).unwrap();
    let mut roots = equations.k.clone();
    roots.extend_from_slice(&equations.q);
    Program::new(&equations.arena, &roots)
        .op_counts_after()
        .total()
}

#[test]
fn k_and_q_grow_linearly_on_both_chains() {
    // Linear from small N: the cost of each added link is the same whether the chain grows
    // from N to 2N or from 2N to 4N (within 10 % from N = 5, within 5 % from the longer
    // chains). Measured (ops after CSE of k and q together, parameter-only parts hoisted into
    // the prepared parameters): planar N = 10 / 20 / 40 / 80: 377 / 797 / 1637 / 3317, 42.0
    // per added link each time; spatial N = 5 / 10 / 20 / 40: 1985 / 4042 / 8118 / 16320,
    // 411, 408, 410 per added link. (Before the hoisting: planar 5 / 10 / 20 / 40: 220 / 490
    // / 1061 / 2141, 54.0 then 57.1 per link; spatial 5 / 10 / 20: 2058 / 4184 / 8435.)
    // Flattening sums without computing them from their parts (`Arena::sum_part`), the form
    // before, summed `ω_k = Σ θ̇` and the subtree forces again term by term up to 16
    // operands, and fails both checks: planar 281 / 774 / 2004 / 4160 (98.6 then 123 per
    // added link, ×2.08 from 20 to 40), spatial 2310 / 5005 / 10469 (×2.09 from 10 to 20).
    // The projection form (quadratic: planar 20 → 40 ×3.9) fails too. (A ratio of the
    // totals would not do: with the constants hoisted, planar is 42 N − 43 ops, whose
    // doubling from 20 to 40 is ×2.05 although every link costs the same.)
    for (family, n) in [(Family::PlanarChain, 5), (Family::SpatialChain, 5)] {
        let ops = [n, 2 * n, 4 * n].map(|m| k_and_q_operations(&member(family, m)) as f64);
        let first = (ops[1] - ops[0]) / n as f64;
        let second = (ops[2] - ops[1]) / (2 * n) as f64;
        assert!(
            second <= 1.1 * first,
            "{}: k + q {ops:?} ops at N = {n}, {}, {}: {first:.1} then {second:.1} per added link",
            family.name(),
            2 * n,
            4 * n
        );
    }
    for (family, n) in [(Family::PlanarChain, 20), (Family::SpatialChain, 10)] {
        let ops = [n, 2 * n, 4 * n].map(|m| k_and_q_operations(&member(family, m)) as f64);
        let first = (ops[1] - ops[0]) / n as f64;
        let second = (ops[2] - ops[1]) / (2 * n) as f64;
        assert!(
            second <= 1.05 * first,
            "{}: k + q {ops:?} ops at N = {n}, {}, {}: {first:.1} then {second:.1} per added link",
            family.name(),
            2 * n,
            4 * n
        );
    }
}
