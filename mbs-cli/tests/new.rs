//! `mbs new`: the scaffolded crate for the quarter-car has every file, its Rust parses (syn),
//! its manifest is a standalone crate depending on this workspace by path, the spec and the
//! scenarios are copied verbatim, and an existing directory is never overwritten. Building the
//! crate takes minutes (it compiles the derive and the runtime), so the test does not; the
//! manual step is `cd DIR && cargo test` (README, CLI section).

mod common;

use common::{fresh_dir, mbs, mbs_ok, workspace};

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
