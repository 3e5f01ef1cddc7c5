//! `pts fmu [--out pts2d.fmu]`: the PTS model as an FMI 3.0 FMU (model exchange and
//! co-simulation) for Simulink, Modelica tools and FMPy, built by `mbs_fmu::build_fmu` from
//! `specs/pts2d.toml` with the chapter-5 scenario `specs/pts2d_chapter5.toml` inside: the FMU
//! starts from the static equilibrium of the Eq. 4 inputs, its rail disturbances `T_d`
//! (through `F(s)`) and `F_dx` run inside, and its inputs (`F_A1`, `F_A2`, …) add to the
//! scenario's, so an importer reproduces `pts simulate` without wiring anything and a
//! controller can act through the actuator forces.
//!
//! ```sh
//! cargo run --release -p pts-model -- fmu --out pts2d.fmu
//! python3 -c "import fmpy; print(fmpy.simulate_fmu('pts2d.fmu')[-1])"
//! ```

use std::path::{Path, PathBuf};

use clap::Args;

use crate::error::PtsError;

/// Options of `pts fmu`.
#[derive(Debug, Clone, Args)]
pub struct FmuArgs {
    /// The `.fmu` to write.
    #[arg(long, default_value = "pts2d.fmu", value_name = "FILE")]
    pub out: PathBuf,
    /// Where the FMU's crate is written and built (kept for faster rebuilds; default
    /// `<temp>/mbs-fmu-pts2d`). `CARGO_TARGET_DIR` is honoured.
    #[arg(long, value_name = "DIR")]
    pub build_dir: Option<PathBuf>,
    /// Cargo's target directory for the FMU's crate (default: `CARGO_TARGET_DIR`, else
    /// `target/` in the build directory).
    #[arg(long, value_name = "DIR")]
    pub target_dir: Option<PathBuf>,
    /// Build the shared library with Cargo's dev profile instead of release (faster to
    /// compile; the model and runtime are optimised in both).
    #[arg(long)]
    pub debug: bool,
    /// Build without network access (Cargo `--offline`).
    #[arg(long)]
    pub offline: bool,
}

/// Build the FMU; returns what was written.
pub fn build(args: &FmuArgs) -> Result<mbs_fmu::package::BuiltFmu, PtsError> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let workspace = manifest.join("..");
    // The workspace this `pts` was built from, for path dependencies and its lock file; an
    // installed `pts` without it takes the mbs crates from crates.io.
    let root = workspace
        .join("mbs-fmu/Cargo.toml")
        .is_file()
        .then(|| workspace.canonicalize().ok())
        .flatten();
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| PtsError::Io {
            path: parent.display().to_string(),
            source,
        })?;
    }
    mbs_fmu::build_fmu(&mbs_fmu::FmuOptions {
        spec: manifest.join("specs/pts2d.toml"),
        scenario: Some(manifest.join("specs/pts2d_chapter5.toml")),
        scenario_name: Some("chapter5".into()),
        out: args.out.clone(),
        dependencies: mbs_fmu::package::workspace_dependencies(root.as_deref()),
        lock_file: root
            .as_ref()
            .map(|r| r.join("Cargo.lock"))
            .filter(|l| l.is_file()),
        build_dir: args
            .build_dir
            .clone()
            .unwrap_or_else(|| std::env::temp_dir().join("mbs-fmu-pts2d")),
        target_dir: args.target_dir.clone(),
        release: !args.debug,
        offline: args.offline,
        generation_tool: format!("pts {}", env!("CARGO_PKG_VERSION")),
    })
    .map_err(PtsError::Usage)
}

/// `pts fmu`.
pub fn run(args: &FmuArgs) -> Result<(), PtsError> {
    let started = std::time::Instant::now();
    let built = build(args)?;
    super::print_stdout(&format!(
        "wrote {} (FMI 3.0 model exchange and co-simulation of pts2d with the chapter-5 \
         scenario; {} variables, {} continuous states) in {:.1} s\n",
        built.path.display(),
        built.variables,
        built.states,
        started.elapsed().as_secs_f64()
    ))
}
