//! `mbs fmu SPEC [--scenario FILE [--scenario-name NAME]] --out model.fmu`: an FMI 3.0 FMU
//! (model exchange and co-simulation in one) of the model derived from a spec, for Simulink,
//! Modelica tools and FMPy. The spec and scenario are checked first (errors at file:line:col);
//! then `mbs_fmu::build_fmu` writes a `cdylib` crate (dependencies as `mbs new` chooses them,
//! `--source`, `--mbs`), builds it with Cargo (release by default) and zips the library,
//! `modelDescription.xml` and the spec into the `.fmu`, written under a temporary name and
//! renamed.
//!
//! ```sh
//! mbs fmu examples/quarter_car/quarter_car.toml --scenario examples/quarter_car/bump.toml \
//!     --scenario-name bump --out quarter_car.fmu
//! python3 -c "import fmpy; fmpy.dump('quarter_car.fmu')"
//! ```

use std::path::{Path, PathBuf};

use clap::Args;

use crate::new::{Source, dependencies};
use crate::output::{CliError, stdout};
use crate::scenarios::rendered;

/// Options of `mbs fmu`.
#[derive(Debug, Clone, Args)]
pub struct FmuArgs {
    /// The spec file (TOML).
    pub spec: PathBuf,
    /// A scenario file: its start, input signals (the FMU's inputs add to them), tolerances
    /// and end time become the FMU's; without one the FMU starts in the reference
    /// configuration and its inputs are the model's.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Which scenario of the file, if it has several.
    #[arg(long)]
    pub scenario_name: Option<String>,
    /// The `.fmu` to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Where the FMU's crate is written and built (kept for faster rebuilds; default
    /// `<temp>/mbs-fmu-<model>`). `CARGO_TARGET_DIR` is honoured.
    #[arg(long)]
    pub build_dir: Option<PathBuf>,
    /// Cargo's target directory for the FMU's crate (default: `CARGO_TARGET_DIR`, else
    /// `target/` in the build directory).
    #[arg(long, value_name = "DIR")]
    pub target_dir: Option<PathBuf>,
    /// Build the shared library with Cargo's dev profile (the model and runtime optimised,
    /// the rest not; compiles faster) instead of release.
    #[arg(long)]
    pub debug: bool,
    /// Build without network access (Cargo `--offline`).
    #[arg(long)]
    pub offline: bool,
    /// How the crate depends on the mbs crates, as for `mbs new`: `path`, `registry` or
    /// `auto`.
    #[arg(long, value_enum, default_value_t = Source::Auto)]
    pub source: Source,
    /// The mbs workspace the path dependencies point into (default: the one this `mbs` was
    /// built from).
    #[arg(long)]
    pub mbs: Option<PathBuf>,
}

/// `mbs fmu`.
pub fn fmu(args: &FmuArgs) -> Result<(), CliError> {
    let started = std::time::Instant::now();
    let model = mbs_spec::load(&args.spec).map_err(|d| rendered(&d))?;
    if let Some(file) = &args.scenario {
        mbs_spec::scenario::load_scenarios(file, &model).map_err(|d| rendered(&d))?;
    }
    let crates = ["mbs-runtime", "mbs-spec", "mbs-fmu"];
    let dependencies = dependencies(args.source, args.mbs.as_deref(), &crates)?;
    // Path dependencies: start from the workspace's lock file, so that an offline build
    // finds the versions already downloaded (Cargo drops what the crate does not need).
    let lock_file = dependencies
        .contains("path =")
        .then(|| {
            args.mbs
                .clone()
                .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
                .join("Cargo.lock")
        })
        .filter(|lock| lock.is_file());
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| CliError::Failed(format!("cannot create `{}`: {e}", parent.display())))?;
    }
    let build_dir = args
        .build_dir
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join(format!("mbs-fmu-{}", model.name)));
    let built = mbs_fmu::build_fmu(&mbs_fmu::FmuOptions {
        spec: args.spec.clone(),
        scenario: args.scenario.clone(),
        scenario_name: args.scenario_name.clone(),
        out: args.out.clone(),
        dependencies,
        lock_file,
        build_dir,
        target_dir: args.target_dir.clone(),
        release: !args.debug,
        offline: args.offline,
        generation_tool: format!("mbs {}", env!("CARGO_PKG_VERSION")),
    })
    .map_err(CliError::Failed)?;
    stdout(&format!(
        "wrote {} (FMI 3.0 model exchange and co-simulation, modelIdentifier {}; {} variables, \
         {} continuous states) in {:.1} s\n",
        built.path.display(),
        built.model_identifier,
        built.variables,
        built.states,
        started.elapsed().as_secs_f64()
    ))
}
