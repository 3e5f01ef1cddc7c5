//! PyDy's n-link pendulum on a cart (Kane's method in sympy, relative angles) is the same
//! model as our spec of it: at seeded states, PyDy's mass matrix and forcing (`M u̇ =
//! forcing`) equal the generated model's and the generic solver's `M^b` and `q^b − k^b` to
//! 1e-10 relative. Runs `python3 mbs-bench/python/pydy_cart.py` (n = 3: Kane's method takes a
//! few seconds); `pydy` and `sympy` are pinned in `.ci/requirements.txt`, and a missing one
//! fails the test with a message naming it.

use mbs_bench::cart_pendulum;
use mbs_bench::generated::CartGenerated;
use mbs_bench::pydy::{differences, run_pydy};
use mbs_bench::states::{DEFAULT_SEED, seeded_states};
use mbs_runtime::GenericModel;

/// Two exact derivations (Kane's method vs our Newton–Euler projection) of one model in
/// double precision agree to ~1e-15; a wrong length, mass, angle convention or gravity sign
/// changes entries by 1e-2 or more.
const TOLERANCE: f64 = 1e-10;

#[test]
fn pydy_mass_matrix_and_forcing_equal_ours_at_three_links() {
    let n = 3;
    let states = seeded_states(n + 1, 6, DEFAULT_SEED);
    let dir = std::env::temp_dir().join(format!("mbs-bench-pydy-test-{}", std::process::id()));
    let run = run_pydy(n, &states, &dir, None, "lambdify").unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
    let generated = (CartGenerated::find(n)
        .expect("cart_pendulum_3 is always compiled")
        .model)();
    let spec = mbs_spec::parse_str(&cart_pendulum::spec(n), "cart.toml").unwrap();
    let generic = GenericModel::new(&spec).unwrap();
    for (name, model) in [
        ("generated", generated.as_ref()),
        ("generic", &generic as &dyn mbs_runtime::Multibody),
    ] {
        let (m, f) = differences(model, &states, &run.values).unwrap();
        eprintln!("PyDy vs {name}: M {m:.1e}, forcing {f:.1e}");
        assert!(
            m <= TOLERANCE && f <= TOLERANCE,
            "PyDy vs {name}: M {m:e}, forcing {f:e} (relative)"
        );
    }
}

/// `mbs-bench pydy --ours-only`: the generated model against the generic solver at the timed
/// states (the report refuses anything above 1e-10), and a timing for each candidate.
#[test]
fn ours_only_report_checks_the_generated_model_and_times_it() {
    let report = mbs_bench::pydy::run_ours_report(
        3,
        1,
        std::time::Duration::from_millis(2),
        None,
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (dm, df) = report.max_relative_difference;
    assert!(dm <= TOLERANCE && df <= TOLERANCE, "{dm:e} {df:e}");
    for ns in [
        report.rhs_ns_generated,
        report.eval_ns_generated,
        report.eval_ns_generic,
    ] {
        assert!(ns.is_finite() && ns > 0.0, "{report:?}");
    }
    assert_eq!(report.compile_s, None);
    assert!(report.table().contains("PyDy not run"));
}
