//! Cross-crate integration tests live in `tests/tests/`; textbook specs in `tests/specs/`.
#![warn(missing_docs)]

/// Path of a textbook spec shipped in this crate, e.g. `spec_path("double_pendulum.toml")`.
pub fn spec_path(file: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specs")
        .join(file)
}
