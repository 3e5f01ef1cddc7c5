//! Building a `.fmu`: the `cdylib` crate around the derived model (the same layout and dev
//! profile as the crate `mbs new` scaffolds, so both share their compiled dependencies in one
//! target directory), `cargo build`, and the archive:
//!
//! ```text
//! model.fmu
//! ├── modelDescription.xml
//! ├── binaries/<arch>-<os>/<modelIdentifier>.<so|dylib|dll>
//! └── resources/<spec>.toml, resources/scenario.toml (the inputs it was built from)
//! ```
//!
//! The archive is written under a temporary name next to `--out` and renamed when complete,
//! so the `.fmu` is complete or absent.

use std::io::Write;
use std::path::{Path, PathBuf};

use mbs_runtime::GenericModel;

use crate::description::{Header, model_description};
use crate::instance::{Instance, Interface, scenario_of};

/// What to build.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuOptions {
    /// The spec file (TOML).
    pub spec: PathBuf,
    /// A scenario file (start, signals, tolerances), or none.
    pub scenario: Option<PathBuf>,
    /// Which scenario of the file (needed when it has several).
    pub scenario_name: Option<String>,
    /// The `.fmu` to write.
    pub out: PathBuf,
    /// The `[dependencies]` lines for `mbs-runtime`, `mbs-spec` and `mbs-fmu` (by path into
    /// an mbs workspace, or by version).
    pub dependencies: String,
    /// A `Cargo.lock` to start the crate from (the workspace's, for offline builds against
    /// the versions already downloaded), if any.
    pub lock_file: Option<PathBuf>,
    /// Where the crate is written and built (kept, so that a second build is incremental).
    pub build_dir: PathBuf,
    /// Cargo's target directory (`--target-dir`); `None`: Cargo's default (`CARGO_TARGET_DIR`
    /// or `target/` in the build directory). One shared with other builds of the same
    /// dependencies (e.g. the crates of `mbs new`) compiles them once.
    pub target_dir: Option<PathBuf>,
    /// Build with Cargo's release profile (the default for users) or the dev profile (which
    /// the crate optimises for the model and the runtime; faster to compile, for tests).
    pub release: bool,
    /// Pass `--offline` to Cargo.
    pub offline: bool,
    /// `generationTool` of the XML.
    pub generation_tool: String,
}

/// What was built.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltFmu {
    /// The `.fmu` written.
    pub path: PathBuf,
    /// Its `modelIdentifier`.
    pub model_identifier: String,
    /// Number of variables (with `time`) and of continuous states.
    pub variables: usize,
    /// Number of continuous states.
    pub states: usize,
}

/// The `[dependencies]` lines of the FMU crate for an mbs workspace at `root` (by path), or
/// by this crate's version from crates.io without one.
pub fn workspace_dependencies(root: Option<&Path>) -> String {
    let crates = ["mbs-runtime", "mbs-spec", "mbs-fmu"];
    match root {
        Some(root) => crates
            .iter()
            .map(|c| {
                format!(
                    "{c} = {{ path = {:?} }}\n",
                    root.join(c).display().to_string()
                )
            })
            .collect(),
        None => crates
            .iter()
            .map(|c| format!("{c} = \"{}\"\n", env!("CARGO_PKG_VERSION")))
            .collect(),
    }
}

/// An instantiation token from the inputs: two FNV-1a hashes of the spec and scenario text
/// (64 bits each, different offsets), written as a GUID. The same inputs give the same token.
pub fn token(spec: &str, scenario: Option<&str>) -> String {
    let hash = |offset: u64| {
        let mut h = offset;
        let text = spec
            .bytes()
            .chain([0])
            .chain(scenario.unwrap_or("").bytes());
        for b in text {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    };
    let (a, b) = (hash(0xcbf2_9ce4_8422_2325), hash(0x6c62_272e_07bb_0142));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// The FMI platform tuple of this machine (`x86_64-linux`, `aarch64-darwin`, …) and the
/// shared library extension.
pub fn platform() -> (String, &'static str) {
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        os => os,
    };
    (
        format!("{}-{os}", std::env::consts::ARCH),
        std::env::consts::DLL_EXTENSION,
    )
}

/// The files of the FMU crate `(relative path, contents)`.
pub fn crate_files(
    crate_name: &str,
    type_name: &str,
    spec_file: &str,
    scenario: Option<&str>,
    token: &str,
    dependencies: &str,
) -> Vec<(String, String)> {
    let cargo = format!(
        "[package]\nname = \"{crate_name}\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\
         publish = false\n\n\
         [lib]\n# The FMU's shared library (FMI 3.0 C API).\ncrate-type = [\"cdylib\"]\n\n\
         [dependencies]\n{dependencies}\n\
         # A crate of its own, also when created inside another workspace.\n[workspace]\n\n\
         # As the crate of `mbs new`: the model, the closure and integrators and the linear\n\
         # algebra optimised also in the dev profile, the rest unoptimised.\n\
         [profile.dev]\nopt-level = 2\n\n\
         [profile.dev.package.\"*\"]\nopt-level = 0\n\n\
         [profile.dev.package.mbs-runtime]\nopt-level = 2\n\n\
         [profile.dev.package.nalgebra]\nopt-level = 2\n\n\
         # The FMU layer instantiates the closure and the integrator over the model.\n\
         [profile.dev.package.mbs-fmu]\nopt-level = 2\n"
    );
    let (scenario, scenario_name) = match scenario {
        Some(name) => (
            "Some(include_str!(\"../scenario.toml\"))".to_owned(),
            format!("Some({name:?})"),
        ),
        None => ("None".to_owned(), "None".to_owned()),
    };
    let lib = format!(
        "//! The FMI 3.0 FMU of `specs/{spec_file}` (written by `mbs fmu`): the model derived at\n\
         //! compile time and the FMI C API of `mbs_fmu` over it.\n\n\
         /// The model of `specs/{spec_file}`.\n\
         #[derive(Clone, Copy, Debug, Default, mbs_runtime::Multibody)]\n\
         #[mbs(spec = \"specs/{spec_file}\")]\n\
         pub struct {type_name};\n\n\
         mbs_fmu::export_fmi3!(mbs_fmu::Definition {{\n\
         \x20   spec: include_str!(\"../specs/{spec_file}\"),\n\
         \x20   spec_file: \"{spec_file}\",\n\
         \x20   scenario: {scenario},\n\
         \x20   scenario_name: {scenario_name},\n\
         \x20   token: \"{token}\",\n\
         \x20   model: || Box::new({type_name}Model::new()),\n\
         }});\n"
    );
    vec![
        ("Cargo.toml".to_owned(), cargo),
        ("src/lib.rs".to_owned(), lib),
    ]
}

fn io(what: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("cannot write `{}`: {e}", what.display())
}

/// Write `text` to `path` unless it already holds exactly that (so that Cargo sees no change
/// and a second build is a no-op).
fn write_if_changed(path: &Path, text: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return Ok(());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io(parent))?;
    }
    std::fs::write(path, text).map_err(io(path))
}

/// Build the FMU of `options`.
pub fn build_fmu(options: &FmuOptions) -> Result<BuiltFmu, String> {
    let read = |path: &Path| {
        std::fs::read_to_string(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))
    };
    let spec_source = read(&options.spec)?;
    let spec_file = options
        .spec
        .file_name()
        .map_or_else(|| "model.toml".into(), |n| n.to_string_lossy().into_owned());
    let spec = mbs_spec::parse_str(&spec_source, &options.spec.display().to_string())
        .map_err(|d| d.to_string())?;
    let scenario_source = options.scenario.as_deref().map(read).transpose()?;
    let scenario = scenario_of(
        &spec,
        scenario_source.as_deref(),
        options.scenario_name.as_deref(),
    )
    .map_err(|e| match &options.scenario {
        Some(path) => format!("{}: {e}", path.display()),
        None => e,
    })?;
    // The variables and start values, from the generic solver over the same spec (the
    // generated model computes the same start when instantiated).
    let generic = GenericModel::new(&spec).map_err(|e| e.to_string())?;
    let instance = Instance::with_model(
        &spec,
        &spec_source,
        &scenario,
        Box::new(generic),
        Interface::CoSimulation,
    )?;
    let model_identifier = format!("{}_fmu", spec.name);
    let token = token(&spec_source, scenario_source.as_deref());
    let header = Header {
        model_name: spec.name.clone(),
        model_identifier: model_identifier.clone(),
        token: token.clone(),
        description: match &options.scenario {
            Some(_) => format!(
                "{} (scenario `{}`: its signals drive the inputs, the FMU inputs add to them)",
                spec.name, scenario.name
            ),
            None => format!("{} in minimal coordinates", spec.name),
        },
        generation_tool: options.generation_tool.clone(),
        experiment: options.scenario.as_ref().map(|_| {
            (
                scenario.t_end,
                scenario.relative_tolerance,
                1.0 / scenario.rate_hz,
            )
        }),
    };
    let xml = model_description(&header, instance.variables());

    // The crate.
    let root = &options.build_dir;
    let type_name = mbs_spec::names::upper_camel_case(&spec.name);
    let mut files = crate_files(
        &model_identifier,
        &type_name,
        &spec_file,
        scenario_source.as_ref().map(|_| scenario.name.as_str()),
        &token,
        &options.dependencies,
    );
    files.push((format!("specs/{spec_file}"), spec_source.clone()));
    if let Some(text) = &scenario_source {
        files.push(("scenario.toml".into(), text.clone()));
    }
    for (relative, text) in &files {
        write_if_changed(&root.join(relative), text)?;
    }
    if let Some(lock) = &options.lock_file
        && !root.join("Cargo.lock").exists()
    {
        std::fs::copy(lock, root.join("Cargo.lock")).map_err(io(&root.join("Cargo.lock")))?;
    }
    let library = cargo_build(root, options)?;

    // The archive, complete or absent.
    let (platform, extension) = platform();
    let binary =
        std::fs::read(&library).map_err(|e| format!("cannot read `{}`: {e}", library.display()))?;
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (
            format!("binaries/{platform}/{model_identifier}.{extension}"),
            binary,
        ),
        (format!("resources/{spec_file}"), spec_source.into_bytes()),
    ];
    if let Some(text) = scenario_source {
        entries.push(("resources/scenario.toml".into(), text.into_bytes()));
    }
    write_archive(&options.out, &entries)?;
    Ok(BuiltFmu {
        path: options.out.clone(),
        model_identifier,
        variables: instance.variables().list.len(),
        states: instance.variables().states,
    })
}

/// `cargo build --lib` in `root`; the path of the `cdylib` it reports.
fn cargo_build(root: &Path, options: &FmuOptions) -> Result<PathBuf, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = std::process::Command::new(cargo);
    command
        .args(["build", "--lib", "--message-format=json-render-diagnostics"])
        .current_dir(root)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::inherit());
    if options.release {
        command.arg("--release");
    }
    if options.offline {
        command.arg("--offline");
    }
    if let Some(target) = &options.target_dir {
        command.arg("--target-dir").arg(target);
    }
    let output = command
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !output.status.success() {
        return Err(format!(
            "cargo build of the FMU crate in `{}` failed ({})",
            root.display(),
            output.status
        ));
    }
    // The last compiler artifact of the crate with a shared library among its files.
    let mut library = None;
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let Ok(message) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if message["reason"] != "compiler-artifact" {
            continue;
        }
        let kinds = message["target"]["crate_types"].as_array();
        if !kinds.is_some_and(|k| k.iter().any(|k| k == "cdylib")) {
            continue;
        }
        if let Some(files) = message["filenames"].as_array() {
            library = files
                .iter()
                .filter_map(|f| f.as_str())
                .find(|f| f.ends_with(std::env::consts::DLL_SUFFIX))
                .map(PathBuf::from)
                .or(library);
        }
    }
    library.ok_or_else(|| "cargo built no shared library for the FMU crate".into())
}

/// Write the zip archive `entries` to `out` through a temporary file in the same directory.
fn write_archive(out: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    let name = out
        .file_name()
        .map_or_else(|| "model.fmu".into(), |n| n.to_string_lossy().into_owned());
    let temporary = out.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let file = std::fs::File::create(&temporary).map_err(io(&temporary))?;
        let mut zip = zip::ZipWriter::new(std::io::BufWriter::new(file));
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        for (path, data) in entries {
            zip.start_file(path.as_str(), options)
                .map_err(|e| format!("cannot write `{}`: {e}", temporary.display()))?;
            zip.write_all(data).map_err(io(&temporary))?;
        }
        let mut writer = zip
            .finish()
            .map_err(|e| format!("cannot write `{}`: {e}", temporary.display()))?;
        writer.flush().map_err(io(&temporary))?;
        drop(writer);
        std::fs::rename(&temporary, out).map_err(io(out))
    })();
    if result.is_err() {
        std::fs::remove_file(&temporary).ok();
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_token_is_a_guid_that_depends_on_both_inputs() {
        let t = token("a", None);
        assert_eq!(t.len(), 38, "{t}");
        assert!(t.starts_with('{') && t.ends_with('}'));
        assert_eq!(t, token("a", None));
        assert_ne!(token("a", Some("b")), token("ab", None));
        assert_ne!(token("a", None), token("b", None));
    }
}
