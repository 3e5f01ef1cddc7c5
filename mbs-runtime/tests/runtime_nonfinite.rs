//! A non-finite model output is an error naming the quantity, the entry and the time, also
//! through the partitioned system's fast path (which checks the reduced results first and the
//! model outputs only when those are not finite).

mod common;

use common::*;
use mbs_runtime::{ConstantInputs, OdeSystem, PartitionedSystem, RuntimeError};

fn first_error<M: mbs_runtime::Multibody>(model: &M, x: &[f64], inputs: usize) -> RuntimeError {
    let mut sys = PartitionedSystem::new(model, ConstantInputs(vec![0.0; inputs])).unwrap();
    let mut dx = vec![0.0; x.len()];
    sys.derivative(0.75, x, &mut dx).unwrap_err()
}

fn assert_non_finite(err: RuntimeError, expected: &str, expected_index: usize, named: &str) {
    let text = err.to_string();
    match err {
        RuntimeError::NonFinite {
            quantity,
            index,
            at,
            time,
        } => {
            assert_eq!(quantity, expected);
            assert_eq!(index, expected_index);
            assert_eq!(at, named);
            assert_eq!(time, 0.75);
            // The message names the entry, never an index like `k[0]`.
            assert!(text.contains(named) && !text.contains('['), "{text}");
        }
        other => panic!("expected a non-finite {expected}, got {other}"),
    }
}

#[test]
fn non_finite_open_chain_outputs_are_named() {
    // k = s z + d ż with d = ∞ and ż = 0: NaN in k (M and q finite).
    let model = SpringMass {
        mass: 2.0,
        stiffness: 100.0,
        damping: f64::INFINITY,
    };
    assert_non_finite(
        first_error(&model, &[0.1, 0.0], 1),
        "k",
        0,
        "generalized force of `z`",
    );
    // A NaN mass spoils M and q; M is named first.
    let model = SpringMass {
        mass: f64::NAN,
        stiffness: 100.0,
        damping: 1.0,
    };
    assert_non_finite(
        first_error(&model, &[0.1, 0.0], 1),
        "mass matrix",
        0,
        "entry (row `z`, column `z`)",
    );
}

#[test]
fn non_finite_closed_loop_outputs_are_named() {
    // The pendulum as a free body closed by two constraints: an infinite inertia makes the
    // rotational entry of M^b infinite (column-major index 8 of the 3 × 3 matrix).
    let model = AbsolutePendulum {
        inertia: f64::INFINITY,
        ..absolute_rod_pendulum()
    };
    assert_non_finite(
        first_error(&model, &[0.3, 0.0], 2),
        "mass matrix",
        8,
        "entry (row `phi`, column `phi`)",
    );
}
