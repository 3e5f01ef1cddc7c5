//! The project's DARE solver (structured doubling, `control::riccati`) against an independent
//! solver, `scipy.linalg.solve_discrete_are` (a QZ / generalized-Schur method in LAPACK), on
//! the two Riccati problems of the LQG design of the PTS cabin (the regulator on the plant
//! with actuator lags and 1 Hz resonators, and the Kalman filter's dual problem), and on a
//! textbook case with a closed form. Needs `scipy` and `numpy` (`.ci/requirements.txt`); fails
//! naming them when they are missing.

use std::process::Command;

use nalgebra::DMatrix;
use pts_model::control::actuator::ActuatorParameters;
use pts_model::control::design::DesignModel;
use pts_model::control::lqg::{LqgWeights, RiccatiProblem, estimator_problem, regulator_problem};
use pts_model::control::riccati::solve_dare;
use pts_model::control::state_space::rows;
use pts_model::solver::generated_model;

const SCRIPT: &str = r#"
import json, sys
try:
    import numpy as np
    import scipy.linalg
except ImportError as e:
    sys.exit(f"missing Python package: {e.name} (pip install -r .ci/requirements.txt)")
p = json.load(sys.stdin)
x = scipy.linalg.solve_discrete_are(*(np.array(p[k], dtype=float) for k in "abqr"))
print(json.dumps(x.tolist()))
"#;

fn scipy_dare(p: &RiccatiProblem) -> DMatrix<f64> {
    let json = serde_json::json!({
        "a": rows(&p.a), "b": rows(&p.b), "q": rows(&p.q), "r": rows(&p.r),
    });
    let mut child = Command::new("python3")
        .arg("-c")
        .arg(SCRIPT)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("python3 must be installed for this test");
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(json.to_string().as_bytes()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "scipy check failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let x: Vec<Vec<f64>> = serde_json::from_slice(&out.stdout).unwrap();
    let n = x.len();
    DMatrix::from_fn(n, n, |i, j| x[i][j])
}

/// `‖X_ours − X_scipy‖_F / ‖X_scipy‖_F`.
fn compare(p: &RiccatiProblem) -> f64 {
    let ours = solve_dare(&p.a, &p.b, &p.q, &p.r).unwrap();
    let theirs = scipy_dare(p);
    (&ours.x - &theirs).norm() / theirs.norm()
}

fn design() -> DesignModel {
    DesignModel::new(&generated_model(), ActuatorParameters::default(), 1e-3).unwrap()
}

#[test]
fn pts_regulator_matches_scipy() {
    let d = design();
    let e = compare(&regulator_problem(&d, &LqgWeights::default()).unwrap());
    // Two different algorithms (doubling here, QZ there) on a problem whose solution spans
    // many orders of magnitude (mixed units m, rad, N): 1e-6 relative in the Frobenius norm
    // is far below what changes the gain's effect, and far above both methods' rounding on
    // this conditioning (measured ~1e-10).
    assert!(e < 1e-6, "relative difference {e:e}");
}

#[test]
fn pts_kalman_filter_matches_scipy() {
    let d = design();
    let e = compare(&estimator_problem(&d, &LqgWeights::default()).unwrap());
    // As above.
    assert!(e < 1e-6, "relative difference {e:e}");
}

#[test]
fn textbook_case_matches_scipy_and_the_closed_form() {
    // A = diag(2, 0.5), B = Q = R = I: decoupled scalar DAREs x = a²x/(1 + x) + 1, i.e.
    // x² − a² x − 1 = 0, x = (a² + √(a⁴ + 4))/2: 4.236068 and 1.132782.
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[2.0, 0.5]));
    let eye = DMatrix::identity(2, 2);
    let p = RiccatiProblem {
        a: a.clone(),
        b: eye.clone(),
        q: eye.clone(),
        r: eye.clone(),
    };
    let root = |a: f64| (a * a + (a.powi(4) + 4.0).sqrt()) / 2.0;
    let ours = solve_dare(&p.a, &p.b, &p.q, &p.r).unwrap();
    let theirs = scipy_dare(&p);
    for (i, a) in [2.0, 0.5].into_iter().enumerate() {
        // Well conditioned: both solvers to rounding.
        assert!((ours.x[(i, i)] - root(a)).abs() < 1e-12, "{}", ours.x);
        assert!((theirs[(i, i)] - root(a)).abs() < 1e-10, "{theirs}");
    }
    assert!(ours.x[(0, 1)].abs() < 1e-14 && ours.x[(1, 0)].abs() < 1e-14);
}
