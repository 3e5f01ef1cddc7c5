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
mod raw;
mod validate;

/// The spec format, every section and field with its unit (the crate's `SPEC.md`).
#[doc = include_str!("../SPEC.md")]
pub mod spec_format {}

use std::path::Path;

pub use diagnostic::{Diagnostic, Diagnostics};
pub use expr::{BinaryOp, CoordinateId, Expr, Function, InputId, ParameterId, Symbol};
pub use model::*;
pub use physical::SignConstraint;

/// Parse and validate a spec given as text; `file_name` is used in the diagnostics.
pub fn parse_str(source: &str, file_name: &str) -> Result<Model, Diagnostics> {
    let mut checker = check::Checker::new(source, file_name);
    let model = document::read(&mut checker).and_then(|mut raw| {
        joints::expand(&mut checker, &mut raw);
        validate::validate(&mut checker, &raw)
    });
    match model {
        Some(model) if checker.diagnostics.is_empty() => Ok(model),
        _ => {
            if checker.diagnostics.is_empty() {
                // Validation returns no model only after reporting why; keep that promise
                // visible rather than return an empty error list.
                checker.error(0..0, "the spec could not be checked", None);
            }
            Err(Diagnostics::new(file_name, source, checker.diagnostics))
        }
    }
}

/// Read, parse and validate a spec file.
pub fn load(path: &Path) -> Result<Model, Diagnostics> {
    let file_name = path.display().to_string();
    let source = std::fs::read_to_string(path).map_err(|e| {
        Diagnostics::without_source(&file_name, format!("cannot read `{file_name}`: {e}"))
    })?;
    parse_str(&source, &file_name)
}
