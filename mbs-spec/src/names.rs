//! Which names a spec may use. Spec names become identifiers in generated Rust code, so they
//! must be plain ASCII identifiers, not Rust keywords, and must not collide with the names the
//! generated code and the expression language use themselves.

/// Every Rust keyword: strict (all editions), reserved for future use, and the edition-2018+
/// and 2024 additions. A name in this list cannot be an identifier in generated code.
pub const RUST_KEYWORDS: &[&str] = &[
    // strict
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", // reserved
    "abstract", "become", "box", "do", "final", "gen", "macro", "override", "priv", "try",
    "typeof", "unsized", "virtual", "yield",
];

/// Names the expression language or the generated code gives a meaning of its own: time `t`,
/// the constant `pi`, the world frame, and the state/input/parameter slices of generated
/// functions (`y`, `yd`, `ydd`, `u`, `p`). Names starting with `__` are reserved as well.
pub const RESERVED_NAMES: &[&str] = &[
    "t",
    "pi",
    "world",
    "y",
    "yd",
    "ydd",
    "u",
    "p",
    "overridden",
    "der",
];

/// Why a name is not acceptable, or `None` if it is. The message names the offending text.
pub fn name_problem(name: &str) -> Option<(String, String)> {
    let mut chars = name.chars();
    let valid_start = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    let valid_rest = chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid_start || !valid_rest || name == "_" {
        return Some((
            format!("`{name}` is not a valid name"),
            "names must be ASCII identifiers: a letter or `_` followed by letters, digits or `_`"
                .to_owned(),
        ));
    }
    if RUST_KEYWORDS.contains(&name) {
        return Some((
            format!("`{name}` is a Rust keyword and cannot be used as a name"),
            format!("rename it, e.g. `{name}_`"),
        ));
    }
    if RESERVED_NAMES.contains(&name) || crate::Function::from_name(name).is_some() {
        return Some((
            format!("`{name}` is reserved and cannot be used as a name"),
            format!(
                "reserved names are {}, the function names, and names starting with `__`",
                RESERVED_NAMES
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    if name.starts_with("__") {
        return Some((
            format!("`{name}` starts with `__`, which is reserved for generated code"),
            "drop the leading underscores".to_owned(),
        ));
    }
    None
}

/// The Rust type name of a model (`double_pendulum` → `DoublePendulum`): the parts between
/// underscores, each with its first letter upper-cased. `mbs emit` and the Builder name the
/// generated types after it unless told otherwise.
pub fn upper_camel_case(name: &str) -> String {
    name.split('_')
        .filter(|part| !part.is_empty())
        .map(|part| {
            let mut chars = part.chars();
            chars.next().map_or_else(String::new, |first| {
                first.to_uppercase().chain(chars).collect::<String>()
            })
        })
        .collect()
}

/// Why a model name gives no usable type name (`self_` → `Self`, `_2d` → `2d`), or `None`.
pub fn model_name_problem(name: &str) -> Option<(String, String)> {
    let type_name = upper_camel_case(name);
    let valid = type_name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic());
    if !valid || RUST_KEYWORDS.contains(&type_name.as_str()) {
        return Some((
            format!(
                "model name `{name}` gives the type name `{type_name}`, which is not a usable \
                 Rust type name"
            ),
            "the generated types are named after the model in UpperCamelCase; start the name \
             with a letter and avoid keywords"
                .to_owned(),
        ));
    }
    None
}

/// The Levenshtein distance between two short names (for "did you mean" hints).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = previous + usize::from(ca != cb);
            previous = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// The candidate closest to `name`, if it is close enough to be a plausible typo.
pub(crate) fn closest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (name.chars().count().div_ceil(3)).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, c)| (d, c))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_identifiers_and_rejects_the_rest() {
        for ok in ["m_b", "x", "_x", "F_A1", "beta2", "union", "x_"] {
            assert_eq!(name_problem(ok), None, "{ok}");
        }
        for bad in [
            "", "_", "1x", "a-b", "a b", "é", "fn", "gen", "Self", "t", "pi", "sin", "__x",
        ] {
            assert!(name_problem(bad).is_some(), "{bad}");
        }
    }

    #[test]
    fn edit_distance_counts_single_edits() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "ab"), 2);
        assert_eq!(edit_distance("m_b", "m_b"), 0);
        assert_eq!(closest("m_bb", ["m_b", "m_c", "zzz"]), Some("m_b"));
        assert_eq!(closest("q", ["zzz"]), None);
    }
}
