//! The declarative multibody-system spec: TOML in, a checked [`Model`] out, or diagnostics that
//! point at file:line:col.
//!
//! Units are SI throughout: metres, radians, kilograms, seconds, newtons. The format is
//! documented field by field in [`spec_format`] (the crate's `SPEC.md`).
//!
//! The pipeline of this crate: `document` reads the TOML (syntax, sections, field types),
//! `joints` expands joint shorthands into frames and coordinates, `validate` and `elements`
//! check names, expressions (parsed by `expr_parse`), the frame tree and the physics, and build
//! the [`Model`]; [`diagnostic`] renders what went wrong.
//!
//! ```
//! let spec = r#"
//! [model]
//! name = "pendulum"
//! dimension = "planar"
//! gravity = [0, "-g"]
//!
//! [parameters]
//! g = 9.81
//! m = 1.0
//! l = 0.5
//!
//! [[coordinates]]
//! name = "phi"
//! kind = "rotational"
//!
//! [[frames]]
//! name = "link"
//! rotations = [{ axis = "y", angle = "phi" }]
//!
//! [[bodies]]
//! name = "bob"
//! frame = "link"
//! mass = "m"
//! inertia = 0
//! cog = ["l", 0]
//! "#;
//! let model = mbs_spec::parse_str(spec, "pendulum.toml").unwrap();
//! assert_eq!((model.open_dofs(), model.constraint_count(), model.minimal_dofs()), (1, 0, 1));
//! assert_eq!(model.parameters[0].value, 9.81);
//!
//! // Every problem is reported with its location; here an unknown symbol in the mass.
//! let broken = spec.replace("mass = \"m\"", "mass = \"2*mm\"");
//! let errors = mbs_spec::parse_str(&broken, "pendulum.toml").unwrap_err();
//! assert_eq!(
//!     errors.one_line(),
//!     "pendulum.toml:23:11: error: unknown symbol `mm`"
//! );
//! ```
#![warn(missing_docs)]

mod check;
mod closures;
pub mod diagnostic;
mod document;
mod elements;
pub mod expr;
mod expr_parse;
mod inertia;
mod joints;
pub mod model;
pub mod names;
pub mod physical;
pub mod piecewise;
mod plane;
mod prescribed;
mod raw;
pub mod scenario;
mod usage;
mod validate;

/// The spec format, every section and field with its unit (the crate's `SPEC.md`).
#[doc = include_str!("../SPEC.md")]
pub mod spec_format {}

use std::path::Path;

pub use check::MAGNITUDE_LIMIT;
pub use diagnostic::{Diagnostic, Diagnostics, Severity};
pub use expr::{
    BinaryOp, CoordinateId, CouplingId, Expr, Function, InputId, Kinematic, ParameterId,
    PrescribedId, Symbol,
};
pub use expr_parse::MAX_HEIGHT;
pub use model::*;
pub use physical::{Bound, ParameterRange, SignConstraint};

/// Parse and validate a spec given as text; `file_name` is used in the diagnostics.
/// Warnings are dropped; [`check_str`] returns them as well.
pub fn parse_str(source: &str, file_name: &str) -> Result<Model, Diagnostics> {
    check_str(source, file_name).model
}

/// Read, parse and validate a spec file (warnings dropped, see [`check_file`]).
pub fn load(path: &Path) -> Result<Model, Diagnostics> {
    check_file(path).model
}

/// The outcome of checking a spec: the model or its errors, and the warnings (located
/// problems that do not stop the model from being built, e.g. an unused parameter).
#[derive(Clone, Debug)]
pub struct Checked {
    /// The checked model, or every error found.
    pub model: Result<Model, Diagnostics>,
    /// The warnings, in source order (possibly empty).
    pub warnings: Diagnostics,
}

/// Parse and validate a spec given as text, with its warnings.
///
/// ```
/// let spec = r#"
/// [model]
/// name = "bob"
/// dimension = "planar"
/// gravity = [0, -9.81]
///
/// [parameters]
/// m = 1.0
/// unused = 2.0
///
/// [[coordinates]]
/// name = "z"
/// kind = "translational"
///
/// [[frames]]
/// name = "f"
/// translation = [0, "z"]
///
/// [[bodies]]
/// name = "b"
/// frame = "f"
/// mass = "m"
/// inertia = 0
/// "#;
/// let checked = mbs_spec::check_str(spec, "bob.toml");
/// assert!(checked.model.is_ok());
/// assert_eq!(
///     checked.warnings.one_line(),
///     "bob.toml:9:1: warning: parameter `unused` is not used"
/// );
/// ```
pub fn check_str(source: &str, file_name: &str) -> Checked {
    let mut checker = check::Checker::new(source, file_name);
    let model = document::read(&mut checker).and_then(|mut raw| {
        let xy = plane::is_xy(&mut checker, &raw);
        checker.xy = xy;
        joints::expand(&mut checker, &mut raw, xy);
        if xy {
            plane::to_xz(&mut checker, &mut raw);
        }
        prescribed::split(&mut raw);
        validate::validate(&mut checker, &raw)
    });
    let warnings = Diagnostics::new(file_name, source, std::mem::take(&mut checker.warnings));
    let model = match model {
        Some(model) if checker.diagnostics.is_empty() => Ok(model),
        _ => {
            if checker.diagnostics.is_empty() {
                // Validation returns no model only after reporting why; keep that promise
                // visible rather than return an empty error list.
                checker.error(0..0, "the spec could not be checked", None);
            }
            Err(Diagnostics::new(file_name, source, checker.diagnostics))
        }
    };
    Checked { model, warnings }
}

/// Read, parse and validate a spec file, with its warnings.
pub fn check_file(path: &Path) -> Checked {
    let file_name = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(source) => check_str(&source, &file_name),
        Err(e) => Checked {
            model: Err(Diagnostics::without_source(
                &file_name,
                format!("cannot read `{file_name}`: {e}"),
            )),
            warnings: Diagnostics::new(&file_name, "", Vec::new()),
        },
    }
}
