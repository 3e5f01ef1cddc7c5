//! `pts modes [--json]`.

use mbs_runtime::{ModeKind, Multibody, eigenvalue_scale, mode_kind, require_stable};

use super::{build_model, print_stdout, to_json, warn};
use crate::cli::AnalysisArgs;
use crate::error::PtsError;
use crate::modes::{closed_loop_modes, modes_report, render};

/// Linearize, solve the eigenproblem and print. An unstable equilibrium (an eigenvalue with a
/// positive real part) is an error naming the growing eigenvalues and the coordinates they
/// move, not a list of modes; overdamped (real) and neutral eigenvalues are listed with a
/// warning on stderr saying what they are.
pub fn run(args: &AnalysisArgs) -> Result<(), PtsError> {
    if args.variant == crate::cli::ModelVariant::Spatial {
        return super::spatial::modes(args);
    }
    let model = build_model(&args.model)?;
    let all = closed_loop_modes(model.as_ref())?;
    let names = minimal_names(model.as_ref());
    require_stable(&all, &names)?;
    let scale = eigenvalue_scale(&all);
    for (i, mode) in all.iter().enumerate() {
        let what = match mode_kind(mode, scale) {
            ModeKind::Overdamped => format!(
                "is overdamped (real λ = {:.4e} 1/s, time constant {:.3e} s): no oscillation",
                mode.eigenvalue.re,
                -1.0 / mode.eigenvalue.re
            ),
            ModeKind::Neutral => format!(
                "is neutral (λ ≈ 0, |λ| = {:.3e} 1/s): no restoring force",
                mode.eigenvalue.norm()
            ),
            ModeKind::Oscillatory | ModeKind::Unstable => continue,
        };
        warn(&format!(
            "mode {} {what}; it moves {}",
            i + 1,
            mbs_runtime::describe_shape(mode, &names)
        ));
    }
    let report = modes_report(model.as_ref())?;
    if args.json {
        print_stdout(&to_json(&report))
    } else {
        print_stdout(&render(&report))
    }
}

/// Names of the minimal coordinates, in the order of the mode shapes.
fn minimal_names(model: &dyn Multibody) -> Vec<&str> {
    (0..model.dimensions().open_coordinates)
        .filter(|&i| model.is_minimal(i))
        .map(|i| model.coordinate_name(i))
        .collect()
}
