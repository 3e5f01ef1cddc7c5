//! Golden files: the emitted code of small specs, compared byte for byte. Regenerate with
//! `MBS_BLESS=1 cargo test -p mbs-codegen --test golden` and review the diff.

mod common;

fn check(spec: &str, type_name: &str, golden: &str) {
    let model = common::load(spec);
    let code = mbs_codegen::generate(&model, type_name).unwrap_or_else(|e| panic!("{e}"));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(golden);
    if std::env::var_os("MBS_BLESS").is_some() {
        std::fs::write(&path, &code.source).expect("write golden file");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with MBS_BLESS=1 to create it)",
            path.display()
        )
    });
    if code.source != expected {
        let line = code
            .source
            .lines()
            .zip(expected.lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| "the length".to_owned(), |i| format!("line {}", i + 1));
        panic!(
            "{} differs from the generated code at {line}; rerun with MBS_BLESS=1 and review the diff",
            path.display()
        );
    }
}

#[test]
fn double_pendulum_golden() {
    check(
        "tests/specs/double_pendulum.toml",
        "DoublePendulum",
        "double_pendulum.rs",
    );
}

#[test]
fn slider_crank_golden() {
    check(
        "tests/specs/slider_crank.toml",
        "SliderCrank",
        "slider_crank.rs",
    );
}

#[test]
fn generation_is_deterministic_in_process() {
    let model = common::load("pts-model/specs/pts2d.toml");
    let a = mbs_codegen::generate(&model, "Pts2d").expect("generates");
    let b = mbs_codegen::generate(&model, "Pts2d").expect("generates");
    assert_eq!(a.source, b.source);
    assert_eq!(
        a.tokens().expect("lexes").to_string(),
        b.tokens().expect("lexes").to_string()
    );
    assert!(a.source.starts_with("// @generated"));
}
