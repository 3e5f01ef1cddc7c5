//! Compile time of generated code: each member is written into its own temporary crate that
//! depends on `mbs-runtime` by path, and built with `cargo build --release` into one shared
//! target directory, so that the dependencies are built once (untimed warm-up) and the timed
//! build compiles only the generated crate.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::family::Family;

/// Why a compile-time measurement failed.
#[derive(Debug, thiserror::Error)]
pub enum CompileError {
    /// A file could not be written.
    #[error("cannot write `{path}`: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Code generation failed.
    #[error("generating `{name}`: {message}")]
    Generate {
        /// The member.
        name: String,
        /// Why.
        message: String,
    },
    /// `cargo build` could not run or failed.
    #[error("`cargo build` of `{name}` failed: {message}")]
    Build {
        /// The crate.
        name: String,
        /// Its stderr (tail) or the spawn error.
        message: String,
    },
}

/// A workspace of temporary crates with a shared target directory.
#[derive(Debug, Clone)]
pub struct CompileBench {
    root: PathBuf,
    runtime: PathBuf,
    cargo: String,
}

fn write(path: &Path, content: &str) -> Result<(), CompileError> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|source| CompileError::Io {
            path: parent.to_owned(),
            source,
        })?;
    }
    std::fs::write(path, content).map_err(|source| CompileError::Io {
        path: path.to_owned(),
        source,
    })
}

impl CompileBench {
    /// Crates under `root` (created if missing), depending on the `mbs-runtime` of this
    /// workspace. Uses `$CARGO` (set by `cargo run`) or `cargo`.
    pub fn new(root: &Path) -> CompileBench {
        CompileBench {
            root: root.to_owned(),
            runtime: Path::new(env!("CARGO_MANIFEST_DIR")).join("../mbs-runtime"),
            cargo: std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned()),
        }
    }

    /// The crate's manifest: `mbs-runtime` with `std` (what a user's crate gets by default,
    /// so the generated `Multibody` impl is compiled and timed too), without the derive macro
    /// (the generated source is included, not derived).
    fn manifest(&self, name: &str) -> String {
        format!(
            "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
             [dependencies]\nmbs-runtime = {{ path = {:?}, default-features = false, features = [\"std\"] }}\n\n\
             [workspace]\n",
            self.runtime.display().to_string()
        )
    }

    fn build(&self, name: &str) -> Result<Duration, CompileError> {
        let dir = self.root.join(name);
        let target = self.root.join("target");
        let run = |args: &[&str]| {
            Command::new(&self.cargo)
                .args(args)
                .current_dir(&dir)
                .env("CARGO_TARGET_DIR", &target)
                .output()
                .map_err(|e| CompileError::Build {
                    name: name.to_owned(),
                    message: e.to_string(),
                })
        };
        // Remove this crate's artifacts (not the dependencies') so the timed build compiles it.
        run(&["clean", "--release", "-p", name, "--quiet"])?;
        let started = Instant::now();
        let output = run(&["build", "--release", "--quiet"])?;
        let elapsed = started.elapsed();
        if !output.status.success() {
            let stderr = String::from_utf8_lossy(&output.stderr);
            let tail: Vec<&str> = stderr.lines().rev().take(20).collect();
            return Err(CompileError::Build {
                name: name.to_owned(),
                message: tail.into_iter().rev().collect::<Vec<_>>().join("\n"),
            });
        }
        Ok(elapsed)
    }

    /// Build the dependencies once (untimed) through a minimal crate.
    pub fn warm_up(&self) -> Result<(), CompileError> {
        let name = "mbs_compile_warmup";
        let dir = self.root.join(name);
        write(&dir.join("Cargo.toml"), &self.manifest(name))?;
        write(
            &dir.join("src/lib.rs"),
            "pub use mbs_runtime::Dimensions;\n",
        )?;
        self.build(name).map(|_| ())
    }

    /// Generate member `(family, n)` into its crate (with the Jacobian mode the benchmark
    /// compiles it with, `family::jacobian_mode`) and time its release build (wall clock,
    /// including cargo's own start-up, about 0.1–0.3 s).
    pub fn compile_time(&self, family: Family, n: usize) -> Result<Duration, CompileError> {
        self.compile_time_of(
            &family.model_name(n),
            &family.spec(n),
            &crate::family::type_name(family, n),
            crate::family::jacobian_mode(n),
        )
    }

    /// Generate the model of `spec` (TOML text) as type `type_name`, residual Jacobians as
    /// `jacobians` says, into the crate
    /// `mbs_compile_{model_name}` and time its release build, as [`Self::compile_time`].
    pub fn compile_time_of(
        &self,
        model_name: &str,
        spec_text: &str,
        type_name: &str,
        jacobians: mbs_codegen::JacobianMode,
    ) -> Result<Duration, CompileError> {
        let name = format!("mbs_compile_{model_name}");
        let dir = self.root.join(&name);
        let spec = dir.join("spec.toml");
        write(&dir.join("Cargo.toml"), &self.manifest(&name))?;
        write(&spec, spec_text)?;
        mbs_codegen::Builder::new()
            .spec(&spec)
            .type_name(type_name)
            .jacobian_mode(jacobians)
            .out_dir(dir.join("src"))
            .file_name("model.rs")
            .quiet(true)
            .generate()
            .map_err(|e| CompileError::Generate {
                name: name.clone(),
                message: e.to_string(),
            })?;
        write(
            &dir.join("src/lib.rs"),
            "#![allow(clippy::all)]\ninclude!(\"model.rs\");\n",
        )?;
        self.build(&name)
    }
}
