//! Helpers shared by the table-driven diagnostic tests (`malformed.rs`, `hardening.rs`): a case
//! derives its spec from a valid base by a few text edits.
#![allow(dead_code)]

/// How a case derives its text from a base spec.
pub enum Edit {
    /// Replace the first occurrence of `.0` by `.1` (which must exist).
    Replace(&'static str, &'static str),
    /// Append text at the end.
    Append(&'static str),
}

/// `base` with `edits` applied in order; panics (naming `case`) if a text to replace is not
/// there, so that a stale case cannot pass by testing the unedited base.
pub fn apply<'a>(case: &str, base: &str, edits: impl IntoIterator<Item = &'a Edit>) -> String {
    let mut text = base.to_owned();
    for edit in edits {
        match edit {
            Edit::Replace(from, to) => {
                assert!(
                    text.contains(from),
                    "case `{case}`: `{from}` not in the base"
                );
                text = text.replacen(from, to, 1);
            }
            Edit::Append(extra) => text.push_str(extra),
        }
    }
    text
}

/// A small valid spatial spec (one pendulum about x), the base of the spatial cases.
pub const SPATIAL: &str = r#"[model]
name = "s"
dimension = "spatial"
gravity = [0, 0, -9.81]
[[coordinates]]
name = "q"
kind = "rotational"
[[frames]]
name = "f"
rotations = [{ axis = "x", angle = "q" }]
[[bodies]]
name = "b"
frame = "f"
mass = 1
inertia = [1, 1, 1, 0, 0, 0]
cog = [0, 0, -1]
"#;
