//! `mbs new NAME --spec SPEC [--scenario FILE …] [--dir PARENT] [--source auto|path|registry]
//! [--mbs PATH]`: scaffold a Cargo
//! crate around the model derived from a spec, for speed once the generic solver's answers are
//! right. The crate holds `specs/` (the spec, copied), `scenarios/` (the scenario files,
//! copied), `src/lib.rs` (`#[derive(Multibody)]`), `src/main.rs` (every scenario of the spec and
//! of `scenarios/` run on the generated model through `mbs_runtime::simulate_scenario` and
//! `write_csv`, the library code of `mbs simulate`, into `results/<scenario>.csv`) and
//! `tests/generated_vs_generic.rs` (the generated model against the generic solver on every
//! scenario). The directory is written under a temporary name and renamed when complete.
//!
//! How the crate depends on `mbs-runtime` and `mbs-spec` (`--source`):
//! - `path`: by path into an mbs workspace (`--mbs PATH`, by default the one this `mbs` was
//!   built from), for a checkout of the repository: the crate builds offline against exactly
//!   that code;
//! - `registry`: by version from crates.io (`mbs-runtime = "0.1.0"`, this `mbs`'s version), for
//!   a user with an installed `mbs` and no checkout;
//! - `auto` (the default): `path` when `--mbs` is given or the workspace this `mbs` was built
//!   from still exists, else `registry`.
//!
//! ```sh
//! mbs new quarter_car_fast --spec examples/quarter_car/quarter_car.toml \
//!     --scenario examples/quarter_car/bump.toml
//! cd quarter_car_fast && cargo run --release && cargo test
//! ```

use std::path::{Path, PathBuf};

use clap::Args;

use crate::output::{CliError, stdout};
use crate::scenarios::rendered;

/// Options of `mbs new`.
#[derive(Debug, Clone, Args)]
pub struct NewArgs {
    /// Crate name (lower case letters, digits, `_`, `-`).
    pub name: String,
    /// The spec file (TOML).
    #[arg(long)]
    pub spec: PathBuf,
    /// Scenario files to copy into `scenarios/`; repeatable.
    #[arg(long)]
    pub scenario: Vec<PathBuf>,
    /// Where to create the crate directory.
    #[arg(long, default_value = ".")]
    pub dir: PathBuf,
    /// How the crate depends on `mbs-runtime` and `mbs-spec`: `path` (into an mbs workspace),
    /// `registry` (crates.io, this `mbs`'s version) or `auto` (`path` if `--mbs` is given or the
    /// workspace this `mbs` was built from exists, else `registry`).
    #[arg(long, value_enum, default_value_t = Source::Auto)]
    pub source: Source,
    /// The mbs workspace the path dependencies point into (default: the one this `mbs` was
    /// built from).
    #[arg(long)]
    pub mbs: Option<PathBuf>,
}

/// Where the scaffolded crate takes `mbs-runtime` and `mbs-spec` from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Source {
    /// `path` when a workspace is known, else `registry`.
    Auto,
    /// By path into an mbs workspace.
    Path,
    /// By version from crates.io.
    Registry,
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-')
}

/// The dependency lines of the scaffolded `Cargo.toml` (see the module docs for `source`) on
/// `crates` of the mbs workspace (`mbs-runtime`, `mbs-spec`; `mbs fmu` adds `mbs-fmu`).
pub fn dependencies(
    source: Source,
    mbs: Option<&Path>,
    crates: &[&str],
) -> Result<String, CliError> {
    let registry = || {
        let version = env!("CARGO_PKG_VERSION");
        crates
            .iter()
            .map(|c| format!("{c} = \"{version}\"\n"))
            .collect::<String>()
    };
    if source == Source::Registry {
        return Ok(registry());
    }
    let built_from = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let root = match mbs {
        Some(root) => Some(root.to_path_buf()),
        None => built_from
            .join("mbs-runtime/Cargo.toml")
            .is_file()
            .then_some(built_from),
    };
    let root = match root {
        Some(root) => root,
        None if source == Source::Auto => return Ok(registry()),
        None => {
            return Err(CliError::Usage(
                "--source path needs an mbs workspace: the one this `mbs` was built from is gone; \
                 give --mbs PATH"
                    .into(),
            ));
        }
    };
    let found = root.canonicalize().ok().filter(|r| {
        crates
            .iter()
            .all(|c| r.join(c).join("Cargo.toml").is_file())
    });
    let Some(root) = found else {
        return Err(CliError::Usage(format!(
            "`{}` is not an mbs workspace (no {} in it)",
            root.display(),
            crates
                .iter()
                .map(|c| format!("{c}/Cargo.toml"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };
    // TOML basic strings: Rust's `{:?}` escapes `\` and `"` the same way.
    Ok(crates
        .iter()
        .map(|c| {
            format!(
                "{c} = {{ path = {:?} }}\n",
                root.join(c).display().to_string()
            )
        })
        .collect())
}

/// The files of the crate, `(relative path, contents)`.
pub fn files(
    name: &str,
    spec_file: &str,
    type_name: &str,
    dependencies: &str,
) -> Vec<(String, String)> {
    let lib = name.replace('-', "_");
    let model = format!("{type_name}Model");
    let cargo = format!(
        "[package]\nname = \"{name}\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n\
         [dependencies]\n{dependencies}\n\
         # A crate of its own, also when created inside another workspace.\n[workspace]\n\n\
         # The generated model (this crate), the closure and integrators (mbs-runtime) and the\n\
         # linear algebra are the hot path, optimised also in the dev profile (`cargo test`);\n\
         # the rest (spec reader, derive) builds unoptimised, which compiles faster.\n\
         [profile.dev]\nopt-level = 2\n\n\
         [profile.dev.package.\"*\"]\nopt-level = 0\n\n\
         [profile.dev.package.mbs-runtime]\nopt-level = 2\n\n\
         [profile.dev.package.nalgebra]\nopt-level = 2\n"
    );
    let lib_rs = format!(
        "//! The model of `specs/{spec_file}`, derived at compile time: `{type_name}` (fixed-size\n\
         //! functions, taking `{type_name}PreparedParameters`), `{type_name}Parameters` (the\n\
         //! spec's values as `Default`) and `{model}`, which implements `mbs_runtime::Multibody`\n\
         //! (parameters: `parameters()`, `set_parameters`, `update_parameters`).\n\n\
         use mbs_runtime::Multibody;\n\n\
         /// The model of `specs/{spec_file}`.\n\
         #[derive(Clone, Copy, Debug, Default, Multibody)]\n\
         #[mbs(spec = \"specs/{spec_file}\")]\n\
         pub struct {type_name};\n"
    );
    let common = format!(
        "/// The spec and every scenario: the spec's `[[scenarios]]`, then each file of\n\
         /// `scenarios/` in name order.\n\
         pub fn scenarios() -> Result<(mbs_spec::Model, Vec<mbs_spec::scenario::Scenario>), Box<dyn std::error::Error>> {{\n\
         \x20   let root = std::path::Path::new(env!(\"CARGO_MANIFEST_DIR\"));\n\
         \x20   let spec_path = root.join(\"specs/{spec_file}\");\n\
         \x20   let spec = mbs_spec::load(&spec_path)?;\n\
         \x20   let mut scenarios = mbs_spec::scenario::load_spec_scenarios(&spec_path, &spec)?;\n\
         \x20   let mut files: Vec<_> = std::fs::read_dir(root.join(\"scenarios\"))?\n\
         \x20       .map(|e| e.map(|e| e.path()))\n\
         \x20       .collect::<Result<_, _>>()?;\n\
         \x20   files.sort();\n\
         \x20   for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == \"toml\")) {{\n\
         \x20       scenarios.extend(mbs_spec::scenario::load_scenarios(file, &spec)?);\n\
         \x20   }}\n\
         \x20   Ok((spec, scenarios))\n\
         }}\n"
    );
    let main_rs = format!(
        "//! Run every scenario (see `{lib}::scenarios`) on the generated model and write\n\
         //! `results/<scenario>.csv`, the same table `mbs simulate` writes from the generic solver.\n\n\
         use std::io::Write;\n\n\
         use mbs_runtime::{{Units, apply_parameters, simulate_scenario, write_csv}};\n\
         use {lib}::{model};\n\n\
         fn main() -> Result<(), Box<dyn std::error::Error>> {{\n\
         \x20   let (spec, scenarios) = {lib}::scenarios()?;\n\
         \x20   let units = Units::of(&spec);\n\
         \x20   let out = std::path::Path::new(\"results\");\n\
         \x20   std::fs::create_dir_all(out)?;\n\
         \x20   for scenario in &scenarios {{\n\
         \x20       let mut model = {model}::new();\n\
         \x20       apply_parameters(&mut model, scenario)?;\n\
         \x20       let started = std::time::Instant::now();\n\
         \x20       let run = simulate_scenario(&model, scenario, |_| {{}})?;\n\
         \x20       let wall = started.elapsed().as_secs_f64();\n\
         \x20       let path = out.join(format!(\"{{}}.csv\", scenario.name));\n\
         \x20       let temporary = out.join(format!(\".{{}}.csv.tmp\", scenario.name));\n\
         \x20       let mut file = std::io::BufWriter::new(std::fs::File::create(&temporary)?);\n\
         \x20       write_csv(&model, &units, &run, &mut file)?;\n\
         \x20       file.flush()?;\n\
         \x20       drop(file);\n\
         \x20       std::fs::rename(&temporary, &path)?;\n\
         \x20       println!(\"{{}}: {{}} samples in {{wall:.3}} s -> {{}}\", scenario.name, run.len(), path.display());\n\
         \x20   }}\n\
         \x20   Ok(())\n\
         }}\n"
    );
    let test_rs = format!(
        "//! The generated model against the generic solver (`mbs simulate`'s) on every scenario:\n\
         //! the recorded coordinates, velocities and outputs agree to 1e-8 (relative to each\n\
         //! column's largest magnitude, at least 1). Both evaluate the same equations to\n\
         //! rounding, but the adaptive step sequence reacts to that rounding, so two runs differ\n\
         //! by up to the integrator's global error (tens of rtol on a sharp bump): the comparison\n\
         //! runs each scenario at rtol 1e-11, atol 1e-13 (or tighter if the scenario asks).\n\n\
         use mbs_runtime::{{GenericModel, apply_parameters, simulate_scenario}};\n\
         use {lib}::{model};\n\n\
         fn close(a: &[f64], b: &[f64], width: usize, bound: f64, what: &str) {{\n\
         \x20   for c in 0..width {{\n\
         \x20       let column = |x: &[f64]| x.iter().skip(c).step_by(width).copied().collect::<Vec<f64>>();\n\
         \x20       let (x, y) = (column(a), column(b));\n\
         \x20       let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));\n\
         \x20       let worst = x.iter().zip(&y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));\n\
         \x20       assert!(worst <= bound * scale, \"{{what}} column {{c}}: {{worst}} (scale {{scale}}, bound {{bound}})\");\n\
         \x20   }}\n\
         }}\n\n\
         #[test]\n\
         fn generated_matches_generic_on_every_scenario() {{\n\
         \x20   let (spec, scenarios) = {lib}::scenarios().unwrap();\n\
         \x20   for scenario in &scenarios {{\n\
         \x20       let mut scenario = scenario.clone();\n\
         \x20       scenario.relative_tolerance = scenario.relative_tolerance.min(1e-11);\n\
         \x20       scenario.absolute_tolerance = scenario.absolute_tolerance.min(1e-13);\n\
         \x20       let scenario = &scenario;\n\
         \x20       let mut generated = {model}::new();\n\
         \x20       apply_parameters(&mut generated, scenario).unwrap();\n\
         \x20       let mut generic = GenericModel::new(&spec).unwrap();\n\
         \x20       apply_parameters(&mut generic, scenario).unwrap();\n\
         \x20       let a = simulate_scenario(&generated, scenario, |_| {{}}).unwrap();\n\
         \x20       let b = simulate_scenario(&generic, scenario, |_| {{}}).unwrap();\n\
         \x20       assert_eq!(a.times, b.times);\n\
         \x20       let bound = 1e-8;\n\
         \x20       let what = |w: &str| format!(\"{{}}: {{w}}\", scenario.name);\n\
         \x20       close(&a.coordinates, &b.coordinates, a.minimal, bound, &what(\"coordinates\"));\n\
         \x20       close(&a.velocities, &b.velocities, a.minimal, bound, &what(\"velocities\"));\n\
         \x20       close(&a.outputs, &b.outputs, a.output_count, bound, &what(\"outputs\"));\n\
         \x20   }}\n\
         }}\n"
    );
    vec![
        ("Cargo.toml".to_owned(), cargo),
        ("src/lib.rs".to_owned(), format!("{lib_rs}\n{common}")),
        ("src/main.rs".to_owned(), main_rs),
        ("tests/generated_vs_generic.rs".to_owned(), test_rs),
        (
            "README.md".to_owned(),
            format!(
                "# {name}\n\nThe model of `specs/{spec_file}`, generated by `#[derive(Multibody)]`.\n\n\
                 ```sh\ncargo run --release   # every scenario -> results/<scenario>.csv\n\
                 cargo test            # generated vs generic solver on every scenario\n```\n\n\
                 Scenarios: the spec's `[[scenarios]]` and the files in `scenarios/` (format:\n\
                 `mbs_spec::scenario`). The CSV is the one `mbs simulate` writes from the generic solver.\n"
            ),
        ),
    ]
}

/// `mbs new`.
pub fn new(args: &NewArgs) -> Result<(), CliError> {
    if !valid_name(&args.name) {
        return Err(CliError::Usage(format!(
            "`{}` is not a crate name: start with a lower-case letter, then letters, digits, `_`, `-`",
            args.name
        )));
    }
    let model = mbs_spec::load(&args.spec).map_err(|d| rendered(&d))?;
    for file in &args.scenario {
        mbs_spec::scenario::load_scenarios(file, &model).map_err(|d| rendered(&d))?;
    }
    let target = args.dir.join(&args.name);
    if target.exists() {
        return Err(CliError::Failed(format!(
            "`{}` exists already; choose another name or --dir",
            target.display()
        )));
    }
    let spec_file = args
        .spec
        .file_name()
        .map_or_else(|| "model.toml".into(), |n| n.to_string_lossy().into_owned());
    let type_name = mbs_codegen::upper_camel_case(&model.name);
    let temporary = args
        .dir
        .join(format!(".{}.tmp-{}", args.name, std::process::id()));
    let fail = |e: std::io::Error, what: &Path| {
        std::fs::remove_dir_all(&temporary).ok();
        CliError::Failed(format!("cannot write `{}`: {e}", what.display()))
    };
    let mut all = files(
        &args.name,
        &spec_file,
        &type_name,
        &dependencies(
            args.source,
            args.mbs.as_deref(),
            &["mbs-runtime", "mbs-spec"],
        )?,
    );
    let spec_text = std::fs::read_to_string(&args.spec)
        .map_err(|e| CliError::Failed(format!("cannot read `{}`: {e}", args.spec.display())))?;
    all.push((format!("specs/{spec_file}"), spec_text));
    for file in &args.scenario {
        let text = std::fs::read_to_string(file)
            .map_err(|e| CliError::Failed(format!("cannot read `{}`: {e}", file.display())))?;
        let name = file
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        all.push((format!("scenarios/{name}"), text));
    }
    std::fs::create_dir_all(temporary.join("scenarios")).map_err(|e| fail(e, &temporary))?;
    for (relative, text) in &all {
        let path = temporary.join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| fail(e, parent))?;
        }
        std::fs::write(&path, text).map_err(|e| fail(e, &path))?;
    }
    std::fs::rename(&temporary, &target).map_err(|e| fail(e, &target))?;
    stdout(&format!(
        "created {} ({type_name}Model from {}); then: cd {} && cargo run --release && cargo test\n",
        target.display(),
        args.spec.display(),
        target.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crate_names_are_checked() {
        assert!(valid_name("quarter_car-fast2"));
        for bad in ["", "Quarter", "2car", "a b", "a/b"] {
            assert!(!valid_name(bad), "{bad}");
        }
    }
}
