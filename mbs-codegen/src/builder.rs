//! [`Builder`]: generate a model's code from a build script, prost-build style.
//!
//! ```no_run
//! // build.rs, in `fn main()`:
//! mbs_codegen::Builder::new()
//!     .spec("specs/pts2d.toml")
//!     .type_name("Pts2d")
//!     .generate()
//!     .expect("generating the PTS model");
//! ```
//! and in the crate, next to nothing else of that name:
//! ```ignore
//! include!(concat!(env!("OUT_DIR"), "/pts2d.rs"));
//! ```
//! The file declares `pub struct Pts2d;` (unless [`Builder::declare_type`] is `false`) and
//! everything `#[derive(Multibody)]` would generate for it.

use crate::eom::JacobianMode;
use std::path::{Path, PathBuf};

use crate::CodegenError;

/// Why [`Builder::generate`] failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// No spec was given.
    #[error("no spec given: call `Builder::spec`")]
    NoSpec,
    /// No output directory was given and `OUT_DIR` is not set (not in a build script).
    #[error("no output directory: call `Builder::out_dir` or run from a build script")]
    NoOutDir,
    /// The spec has errors.
    #[error("{0}")]
    Spec(String),
    /// [`Builder::jacobians`] was given an unknown mode name.
    #[error("{0}")]
    JacobianMode(String),
    /// Code generation failed.
    #[error("{path}: {source}")]
    Codegen {
        /// The spec.
        path: PathBuf,
        /// The error.
        source: CodegenError,
    },
    /// The output could not be written.
    #[error("cannot write `{path}`: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Configure and run code generation for one spec.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    spec: Option<PathBuf>,
    type_name: Option<String>,
    out_dir: Option<PathBuf>,
    file_name: Option<String>,
    declare_type: Option<bool>,
    jacobian_mode: Option<JacobianMode>,
    quiet: bool,
}

impl Builder {
    /// A builder with defaults: output into `OUT_DIR`, file `<model name>.rs`, type name the
    /// model name in upper camel case, type declared.
    pub fn new() -> Self {
        Self::default()
    }

    /// The spec file (relative to the current directory, which is the package root in a build
    /// script).
    pub fn spec(&mut self, path: impl AsRef<Path>) -> &mut Self {
        self.spec = Some(path.as_ref().to_owned());
        self
    }

    /// The name of the user-facing type (default: the model name in upper camel case).
    pub fn type_name(&mut self, name: &str) -> &mut Self {
        self.type_name = Some(name.to_owned());
        self
    }

    /// Where to write (default: `OUT_DIR`).
    pub fn out_dir(&mut self, dir: impl AsRef<Path>) -> &mut Self {
        self.out_dir = Some(dir.as_ref().to_owned());
        self
    }

    /// The output file name (default: `<model name>.rs`).
    pub fn file_name(&mut self, name: &str) -> &mut Self {
        self.file_name = Some(name.to_owned());
        self
    }

    /// Whether the file declares `pub struct <Type>;` itself (default `true`).
    pub fn declare_type(&mut self, declare: bool) -> &mut Self {
        self.declare_type = Some(declare);
        self
    }

    /// How to emit the residual Jacobians (default [`JacobianMode::ByTangents`]: code the
    /// size of the residual; see [`JacobianMode`]). The same as [`Builder::jacobians`].
    pub fn jacobian_mode(&mut self, mode: JacobianMode) -> &mut Self {
        self.jacobian_mode = Some(mode);
        self
    }

    /// How to emit the residual Jacobians, by name: `"symbolic"`, `"tangents"` (the
    /// default) or `"none"` (see [`JacobianMode`]).
    ///
    /// ```
    /// let mut builder = mbs_codegen::Builder::new();
    /// builder.spec("model.toml").jacobians("none").unwrap();
    /// assert!(builder.jacobians("fast").is_err());
    /// ```
    ///
    /// # Errors
    /// [`BuildError::JacobianMode`] for any other name.
    pub fn jacobians(&mut self, name: &str) -> Result<&mut Self, BuildError> {
        let mode = name.parse().map_err(BuildError::JacobianMode)?;
        Ok(self.jacobian_mode(mode))
    }

    /// Do not print `cargo:rerun-if-changed` (for use outside build scripts).
    pub fn quiet(&mut self, quiet: bool) -> &mut Self {
        self.quiet = quiet;
        self
    }

    /// Generate, write the file if its content changed, and return its path.
    pub fn generate(&self) -> Result<PathBuf, BuildError> {
        let spec = self.spec.as_ref().ok_or(BuildError::NoSpec)?;
        if !self.quiet {
            println!("cargo:rerun-if-changed={}", spec.display());
        }
        let model = mbs_spec::load(spec).map_err(|d| BuildError::Spec(d.one_line()))?;
        let type_name = self
            .type_name
            .clone()
            .unwrap_or_else(|| upper_camel_case(&model.name));
        let code = crate::generate::generate_with(&model, &type_name, self.jacobian_mode).map_err(
            |source| BuildError::Codegen {
                path: spec.clone(),
                source,
            },
        )?;
        let source = if self.declare_type.unwrap_or(true) {
            declare(&code.source, &model.name, &type_name)
        } else {
            code.source
        };
        let dir = match &self.out_dir {
            Some(dir) => dir.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(BuildError::NoOutDir)?,
        };
        let file = dir.join(
            self.file_name
                .clone()
                .unwrap_or_else(|| format!("{}.rs", model.name)),
        );
        write_if_changed(&file, &source)?;
        Ok(file)
    }
}

/// Insert the type declaration after the `// @generated` header (the first blank line).
fn declare(source: &str, model_name: &str, type_name: &str) -> String {
    let declaration = format!(
        "/// Model `{model_name}`: the generated equations of motion are its associated \
         functions.\n#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]\npub struct {type_name};\n\n"
    );
    match source.find("\n\n") {
        Some(i) => format!("{}{declaration}{}", &source[..i + 2], &source[i + 2..]),
        None => format!("{declaration}{source}"),
    }
}

/// Write `content` to `path` unless it already holds exactly that (keeps mtimes, and so
/// downstream rebuilds, stable).
pub(crate) fn write_if_changed(path: &Path, content: &str) -> Result<(), BuildError> {
    if std::fs::read(path).is_ok_and(|old| old == content.as_bytes()) {
        return Ok(());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|source| BuildError::Io {
            path: parent.to_owned(),
            source,
        })?;
    }
    std::fs::write(path, content).map_err(|source| BuildError::Io {
        path: path.to_owned(),
        source,
    })
}

/// `pts2d` → `Pts2d`, `double_pendulum` → `DoublePendulum`.
pub fn upper_camel_case(name: &str) -> String {
    // One definition, shared with the spec checker, which rejects names without a usable one.
    mbs_spec::names::upper_camel_case(name)
}

#[cfg(test)]
mod tests {
    use super::upper_camel_case;

    #[test]
    fn camel_case_of_model_names() {
        assert_eq!(upper_camel_case("pts2d"), "Pts2d");
        assert_eq!(upper_camel_case("double_pendulum"), "DoublePendulum");
        assert_eq!(upper_camel_case("_a__b_"), "AB");
    }
}
