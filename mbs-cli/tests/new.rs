//! `mbs new`: the scaffolded crate for the quarter-car has every file, its Rust parses (syn),
//! its manifest is a standalone crate depending on this workspace by path, the spec and the
//! scenarios are copied verbatim, and an existing directory is never overwritten; and the crate
//! really builds (offline, path dependencies on this workspace, into a persistent target
//! directory under `target/tmp` so that its dependencies are compiled once), its `main` writes
//! the CSV `mbs simulate` writes from the generic solver (to 1e-8), and its own test passes.

mod common;

use common::{fresh_dir, mbs, mbs_ok, read_csv, workspace};

#[test]
fn scaffolds_a_crate_that_parses() {
    let dir = fresh_dir("new_crate");
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let scenario = workspace("examples/quarter_car/bump.toml");
    let args = [
        "new".as_ref(),
        "qc_fast".as_ref(),
        "--spec".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario.as_os_str(),
        "--dir".as_ref(),
        dir.as_os_str(),
    ];
    let text = mbs_ok(&args);
    assert!(text.contains("QuarterCarModel"), "{text}");
    let root = dir.join("qc_fast");
    for file in ["src/lib.rs", "src/main.rs", "tests/generated_vs_generic.rs"] {
        let source = std::fs::read_to_string(root.join(file)).unwrap();
        syn::parse_file(&source).unwrap_or_else(|e| panic!("{file}: {e}\n{source}"));
    }
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    assert!(lib.contains("#[mbs(spec = \"specs/quarter_car.toml\")]\npub struct QuarterCar;"));
    let main = std::fs::read_to_string(root.join("src/main.rs")).unwrap();
    assert!(main.contains("simulate_scenario") && main.contains("write_csv"));
    let manifest: toml::Table =
        toml::from_str(&std::fs::read_to_string(root.join("Cargo.toml")).unwrap()).unwrap();
    assert!(manifest.contains_key("workspace"), "standalone crate");
    let runtime = manifest["dependencies"]["mbs-runtime"]["path"]
        .as_str()
        .unwrap();
    assert!(
        std::path::Path::new(runtime).join("Cargo.toml").is_file(),
        "{runtime}"
    );
    assert_eq!(
        std::fs::read(root.join("specs/quarter_car.toml")).unwrap(),
        std::fs::read(&spec).unwrap()
    );
    assert_eq!(
        std::fs::read(root.join("scenarios/bump.toml")).unwrap(),
        std::fs::read(&scenario).unwrap()
    );
    // Again: refused, the crate untouched, no temporary directory left.
    let out = mbs(&args);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("exists already"));
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["qc_fast"]);
}

/// Run `cargo ARGS --offline` in the scaffolded crate `root`, into the persistent target
/// directory `target` (under this workspace's `target/`, so that the crate's dependencies are
/// compiled once, not on every test run).
fn cargo(root: &std::path::Path, target: &std::path::Path, args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO"))
        .args(args)
        .arg("--offline")
        .current_dir(root)
        .env("CARGO_TARGET_DIR", target)
        .output()
        .expect("run cargo");
    assert!(
        out.status.success(),
        "cargo {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn the_scaffolded_crate_builds_runs_and_writes_the_csv_of_mbs_simulate() {
    let dir = fresh_dir("new_crate_build");
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    // The example's scenarios at tight tolerances: the generated and the generic model agree
    // to rounding, but the adaptive step sequence reacts to that rounding, so two runs differ
    // by up to the integrator's global error (measured at the example's rtol 1e-9: 4.2e-8 of
    // the wheel velocity's scale); at rtol 1e-11 that is far below the 1e-8 compared here.
    let scenario = dir.join("tight.toml");
    let example = std::fs::read_to_string(workspace("examples/quarter_car/bump.toml")).unwrap();
    let tight = example.replace("rtol = 1e-9\natol = 1e-12\n", "").replace(
        "start = \"equilibrium\"\n",
        "start = \"equilibrium\"\nrtol = 1e-11\natol = 1e-13\n",
    );
    assert_eq!(tight.matches("rtol = 1e-11").count(), 2, "{tight}");
    std::fs::write(&scenario, tight).unwrap();
    let root_of_workspace = workspace("");
    mbs_ok(&[
        "new".as_ref(),
        "qc_build".as_ref(),
        "--spec".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario.as_os_str(),
        "--dir".as_ref(),
        dir.as_os_str(),
        "--source".as_ref(),
        "path".as_ref(),
        "--mbs".as_ref(),
        root_of_workspace.as_os_str(),
    ]);
    let root = dir.join("qc_build");
    // The workspace's lock file pins the crate's dependencies to the versions already in the
    // local registry cache (the build is offline); Cargo drops the entries it does not need.
    std::fs::copy(workspace("Cargo.lock"), root.join("Cargo.lock")).unwrap();
    let target = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mbs-new-target");
    let ran = cargo(&root, &target, &["run", "--quiet"]);
    assert!(
        ran.contains("bump: 4001 samples") && ran.contains("undulation: 2001 samples"),
        "{ran}"
    );
    // The crate's own test: generated against generic on both scenarios.
    cargo(&root, &target, &["test", "--quiet"]);

    let generic = dir.join("generic");
    mbs_ok(&[
        "simulate".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        generic.as_os_str(),
        "--no-plots".as_ref(),
    ]);
    for name in ["bump", "undulation"] {
        let (header, generated) = read_csv(&root.join(format!("results/{name}.csv")));
        let (generic_header, generic) = read_csv(&generic.join(format!("{name}.csv")));
        assert_eq!(header, generic_header);
        assert_eq!(generated.len(), generic.len(), "{name}: samples");
        // 1e-8 of each column's largest magnitude (at least 1, for columns near zero).
        for c in 0..header.len() {
            let scale = generic.iter().fold(1.0f64, |m, r| m.max(r[c].abs()));
            let worst = generated
                .iter()
                .zip(&generic)
                .fold(0.0f64, |m, (a, b)| m.max((a[c] - b[c]).abs()));
            assert!(
                worst <= 1e-8 * scale,
                "{name}, column {}: {worst} (scale {scale})",
                header[c]
            );
        }
    }
}

#[test]
fn the_dependency_form_is_chosen_by_source() {
    let dir = fresh_dir("new_crate_source");
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let new = |name: &str, extra: &[&str]| {
        let mut args: Vec<std::ffi::OsString> = vec![
            "new".into(),
            name.into(),
            "--spec".into(),
            spec.clone().into(),
            "--dir".into(),
            dir.clone().into(),
        ];
        args.extend(extra.iter().map(Into::into));
        mbs(&args)
    };
    let manifest = |name: &str| -> toml::Table {
        toml::from_str(&std::fs::read_to_string(dir.join(name).join("Cargo.toml")).unwrap())
            .unwrap()
    };
    // For a user without a checkout: versions from crates.io, this mbs's version.
    assert!(
        new("by_version", &["--source", "registry"])
            .status
            .success()
    );
    let deps = &manifest("by_version")["dependencies"];
    let version = env!("CARGO_PKG_VERSION");
    assert_eq!(deps["mbs-runtime"].as_str(), Some(version));
    assert_eq!(deps["mbs-spec"].as_str(), Some(version));
    // The default inside this checkout: by path.
    assert!(new("by_default", &[]).status.success());
    let spec_path = manifest("by_default")["dependencies"]["mbs-spec"]["path"]
        .as_str()
        .unwrap()
        .to_owned();
    assert!(
        std::path::Path::new(&spec_path)
            .join("Cargo.toml")
            .is_file()
    );
    // A path that is no mbs workspace: a usage error, nothing created.
    let out = new(
        "by_bad_path",
        &["--source", "path", "--mbs", "/nonexistent"],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("is not an mbs workspace"), "{stderr}");
    assert!(!dir.join("by_bad_path").exists());
    let out = new("by_typo", &["--source", "git"]);
    assert_eq!(out.status.code(), Some(2));
}
