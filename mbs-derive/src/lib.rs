//! `#[derive(Multibody)] #[mbs(spec = "specs/model.toml")]`: the thin proc-macro front end of
//! `mbs-codegen`.
