//! trybuild UI tests: every kind of bad spec or attribute a user can hit, with the compile
//! error it produces (`tests/ui/*.stderr`). Regenerate with `TRYBUILD=overwrite`.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
