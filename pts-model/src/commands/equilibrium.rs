//! `pts equilibrium [--json]`.

use super::{build_model, print_stdout, to_json};
use crate::cli::AnalysisArgs;
use crate::error::PtsError;
use crate::statics::{equilibrium_report, render};

/// Solve and print.
pub fn run(args: &AnalysisArgs) -> Result<(), PtsError> {
    if args.variant == crate::cli::ModelVariant::Spatial {
        return super::spatial::equilibrium(args);
    }
    let model = build_model(&args.model)?;
    let report = equilibrium_report(model.as_ref())?;
    if args.json {
        print_stdout(&to_json(&report))?;
    } else {
        print_stdout(&render(&report))?;
    }
    Ok(())
}
