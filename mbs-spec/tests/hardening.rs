//! The classes of bad input of issue 13, one case (or more) per class: each spec must give
//! exactly the listed diagnostics, each pointing at the listed text (its snippet) with a
//! message containing the listed words. Errors and warnings are listed separately.
//!
//! Classes: non-finite values (anywhere, also inside an expression whose value is finite,
//! or in a field that also depends on coordinates or inputs); model names without a usable
//! type name; expressions too deep for the recursive consumers; inertia tensors no rigid body
//! has; coordinates that move no mass; unused parameters and inputs; zero-length springs;
//! a section's key written under `[parameters]`.

mod common;

use common::{Edit, SPATIAL};

/// A valid planar pendulum; the cases edit it.
const BASE: &str = r#"[model]
name = "m"
dimension = "planar"
gravity = [0, "-g"]
[parameters]
g = 9.81
l = 0.5
k = 10.0
[[coordinates]]
name = "q"
kind = "rotational"
[[frames]]
name = "f"
rotations = [{ axis = "y", angle = "q" }]
[[bodies]]
name = "b"
frame = "f"
mass = 1
inertia = 1
cog = ["l", 0]
[[points]]
name = "tip"
frame = "f"
position = ["l", 0]
[[points]]
name = "anchor"
frame = "world"
position = [0, 1]
[[couplings]]
type = "point_to_point"
name = "spring"
a = "anchor"
b = "tip"
stiffness = "k"
free_length = 0.5
"#;

/// `(snippet, words in the message)`.
type Expected = &'static [(&'static str, &'static str)];

struct Case {
    name: &'static str,
    base: &'static str,
    /// `(from, to)`: the first `from` replaced by `to`; an empty `from` appends `to`.
    edits: &'static [(&'static str, &'static str)],
    errors: Expected,
    warnings: Expected,
}

const CASES: &[Case] = &[
    Case {
        name: "the base is clean",
        base: BASE,
        edits: &[],
        errors: &[],
        warnings: &[],
    },
    Case {
        name: "NaN inside gravity (was emitted as -9.81)",
        base: BASE,
        edits: &[("\"-g\"", "\"-g + 0/0\"")],
        errors: &[("0/0", "in `gravity`: `0/0` is not finite")],
        warnings: &[],
    },
    Case {
        name: "infinite mass",
        base: BASE,
        edits: &[("mass = 1", "mass = \"1/0\"")],
        errors: &[("1/0", "it evaluates to +∞")],
        warnings: &[],
    },
    Case {
        name: "a number beyond f64",
        base: BASE,
        edits: &[("stiffness = \"k\"", "stiffness = \"1e999\"")],
        errors: &[("1e999", "in `stiffness`: `1e999` is not finite")],
        warnings: &[],
    },
    Case {
        name: "0*(1/0) and 0/0 in cog (0*(1/0) was emitted as 0.0)",
        base: BASE,
        edits: &[("cog = [\"l\", 0]", "cog = [\"0*(1/0)\", \"0/0\"]")],
        errors: &[("(1/0)", "is not finite"), ("0/0", "NaN")],
        warnings: &[],
    },
    Case {
        name: "1/0 - 1/0 in a parameter: the innermost non-finite operation",
        base: BASE,
        edits: &[("k = 10.0", "k = \"1/0 - 1/0\"")],
        errors: &[("1/0", "in parameter `k`")],
        warnings: &[],
    },
    Case {
        name: "a finite value with a non-finite part",
        base: BASE,
        edits: &[("l = 0.5", "l = \"0.5 + exp(-1/0)\"")],
        // `-1/0` is `(-1)/0`: unary minus binds tighter than `/`.
        errors: &[("-1/0", "`-1/0` is not finite")],
        warnings: &[],
    },
    Case {
        name: "a number beyond the magnitude limit (its weight overflowed in the generic solver)",
        base: BASE,
        edits: &[("k = 10.0", "k = 1e308")],
        errors: &[(
            "1e308",
            "parameter `k` is 1.000e308 at the parameters' values, beyond ±1e100",
        )],
        warnings: &[],
    },
    Case {
        name: "a derived parameter beyond the limit: one error, at its definition",
        base: BASE,
        edits: &[("k = 10.0", "k = \"1e60 * 1e60\"")],
        errors: &[("\"1e60 * 1e60\"", "parameter `k` is 1.000e120")],
        warnings: &[],
    },
    Case {
        name: "a literal beyond the limit in a field, as a number and inside an expression",
        base: BASE,
        edits: &[
            ("mass = 1", "mass = 2e100"),
            ("angle = \"q\"", "angle = \"q + 1e101\""),
        ],
        errors: &[
            ("1e101", "in `angle`: `1e101` is 1.000e101"),
            ("2e100", "`mass` is 2.000e100"),
        ],
        warnings: &[],
    },
    Case {
        name: "a derived parameter of a non-finite one: one error, no cascade",
        base: BASE,
        edits: &[("k = 10.0", "k = \"sqrt(-1)\"\nk2 = \"2*k\"")],
        errors: &[("sqrt(-1)", "NaN")],
        // Usage warnings are made on a built model only.
        warnings: &[],
    },
    Case {
        name: "a coordinate reference",
        base: BASE,
        edits: &[(
            "kind = \"rotational\"",
            "kind = \"rotational\"\nreference = \"0/0\"",
        )],
        errors: &[("0/0", "in `reference`")],
        warnings: &[],
    },
    Case {
        name: "the parameter part of a kinematic field",
        base: BASE,
        edits: &[("angle = \"q\"", "angle = \"q + ln(0)\"")],
        errors: &[("ln(0)", "in `angle`: `ln(0)` is not finite")],
        warnings: &[],
    },
    Case {
        name: "a model name whose type name is a keyword (passed check, failed emit)",
        base: BASE,
        edits: &[("name = \"m\"", "name = \"self_\"")],
        errors: &[("\"self_\"", "gives the type name `Self`")],
        warnings: &[],
    },
    Case {
        name: "a model name whose type name starts with a digit",
        base: BASE,
        edits: &[("name = \"m\"", "name = \"_2d\"")],
        errors: &[("\"_2d\"", "gives the type name `2d`")],
        warnings: &[],
    },
    Case {
        name: "a point mass turning about itself: M singular",
        base: BASE,
        edits: &[
            ("inertia = 1", "inertia = 0"),
            ("cog = [\"l\", 0]", "cog = [0, 0]"),
        ],
        errors: &[("\"q\"", "coordinate `q` moves no mass")],
        warnings: &[],
    },
    Case {
        name: "a point mass off the axis is fine",
        base: BASE,
        edits: &[("inertia = 1", "inertia = 0")],
        errors: &[],
        warnings: &[],
    },
    Case {
        name: "unused parameter and input",
        base: BASE,
        edits: &[
            ("k = 10.0", "k = 10.0\nspare = 3"),
            ("", "[[inputs]]\nname = \"F\"\n"),
        ],
        errors: &[],
        warnings: &[
            ("spare", "parameter `spare` is not used"),
            ("\"F\"", "input `F` is not used by any load"),
        ],
    },
    Case {
        name: "zero free length",
        base: BASE,
        edits: &[("free_length = 0.5", "free_length = 0")],
        errors: &[],
        warnings: &[("0", "has free length 0")],
    },
    Case {
        name: "a spring between two points of one frame",
        base: BASE,
        edits: &[
            ("a = \"anchor\"", "a = \"tip2\""),
            (
                "",
                "[[points]]\nname = \"tip2\"\nframe = \"f\"\nposition = [\"2*l\", 0]\n",
            ),
        ],
        errors: &[],
        warnings: &[("\"tip\"", "never deforms")],
    },
    Case {
        name: "a spring of length zero on one frame",
        base: BASE,
        edits: &[
            ("a = \"anchor\"", "a = \"tip2\""),
            (
                "",
                "[[points]]\nname = \"tip2\"\nframe = \"f\"\nposition = [\"l\", 0]\n",
            ),
        ],
        errors: &[("\"tip\"", "length is always zero")],
        warnings: &[],
    },
    Case {
        name: "inputs written under [parameters]",
        base: BASE,
        edits: &[
            ("k = 10.0", "k = 10.0\ninputs = [\"F\"]"),
            (
                "",
                "[[loads]]\ntype = \"force\"\nname = \"push\"\nat = \"tip\"\ncomponents = [\"F\", 0]\n",
            ),
        ],
        errors: &[("inputs", "`inputs` is written inside `[parameters]`")],
        warnings: &[],
    },
    Case {
        name: "a tensor violating the triangle inequality (A + B < C)",
        base: SPATIAL,
        edits: &[(
            "inertia = [1, 1, 1, 0, 0, 0]",
            "inertia = [1, 1, 2.1, 0, 0, 0]",
        )],
        errors: &[("[1, 1, 2.1, 0, 0, 0]", "violates the triangle inequality")],
        warnings: &[],
    },
    Case {
        name: "rotated: principal moments 1, 1, 2.1 from a full tensor",
        base: SPATIAL,
        // diag(1, 1, 2.1) turned by 45° about x: Iyy = Izz = 1.55, Iyz = ±0.55.
        edits: &[(
            "inertia = [1, 1, 1, 0, 0, 0]",
            "inertia = [1, 1.55, 1.55, 0, 0, 0.55]",
        )],
        errors: &[(
            "[1, 1.55, 1.55, 0, 0, 0.55]",
            "violates the triangle inequality",
        )],
        warnings: &[],
    },
    Case {
        name: "a thin plate (A + B = C) is a rigid body",
        base: SPATIAL,
        edits: &[(
            "inertia = [1, 1, 1, 0, 0, 0]",
            "inertia = [1, 2, 3, 0, 0, 0]",
        )],
        errors: &[],
        warnings: &[],
    },
    Case {
        name: "a parameter outside its stated range (L_A = -0.3 was accepted)",
        base: BASE,
        edits: &[(
            "l = 0.5",
            "l = { value = -0.5, min_exclusive = 0, unit = \"m\" }",
        )],
        errors: &[(
            "-0.5",
            "parameter `l` = -0.5 m is outside its range: it must be positive",
        )],
        warnings: &[],
    },
    Case {
        name: "a derived parameter outside its stated range",
        base: BASE,
        edits: &[("k = 10.0", "k = { value = \"20 * l\", max_exclusive = 10 }")],
        errors: &[(
            "\"20 * l\"",
            "parameter `k` = 10 is outside its range: it must be less than 10",
        )],
        warnings: &[],
    },
    Case {
        name: "a parameter inside its closed range",
        base: BASE,
        edits: &[(
            "l = 0.5",
            "l = { value = 0.5, min = 0.5, max = 0.5, unit = \"m\" }",
        )],
        errors: &[],
        warnings: &[],
    },
    Case {
        name: "both an inclusive and an exclusive lower bound",
        base: BASE,
        edits: &[(
            "l = 0.5",
            "l = { value = 0.5, min = 0, min_exclusive = 0.1 }",
        )],
        errors: &[("0.1", "parameter `l` has both `min` and `min_exclusive`")],
        warnings: &[],
    },
    Case {
        name: "a bound that is not finite",
        base: BASE,
        edits: &[("k = 10.0", "k = { value = 10.0, max = inf }")],
        errors: &[(
            "inf",
            "`max` of parameter `k` is inf: a bound must be finite",
        )],
        warnings: &[],
    },
    Case {
        name: "an empty range",
        base: BASE,
        edits: &[(
            "k = 10.0",
            "k = { value = 10.0, min = 20, max_exclusive = 20 }",
        )],
        errors: &[("20", "the range of parameter `k` is empty")],
        warnings: &[],
    },
];

/// A misspelt range key is an error naming the keys there are, and the parameter's uses cause
/// no follow-up errors.
#[test]
fn an_unknown_range_key_is_one_error_listing_the_keys() {
    let text = BASE.replacen("k = 10.0", "k = { value = 10.0, minimum = 0 }", 1);
    let errors = mbs_spec::check_str(&text, "t.toml").model.unwrap_err();
    let messages: Vec<&str> = errors.iter().map(|d| d.message.as_str()).collect();
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert!(
        messages[0].contains("unknown field `minimum`") && messages[0].contains("min_exclusive"),
        "{messages:?}"
    );
}

/// The stated range travels with the model: it is the last of the constraints that
/// `set_parameter` of both models checks, with its unit.
#[test]
fn a_stated_range_is_a_constraint_of_the_model() {
    let text = BASE.replacen(
        "l = 0.5",
        "l = { value = 0.5, min_exclusive = 0, max = 2, unit = \"m\" }",
        1,
    );
    let model = mbs_spec::parse_str(&text, "t.toml").unwrap();
    let l = model.parameters.iter().find(|p| p.name == "l").unwrap();
    assert_eq!(l.value, 0.5);
    let last = model.sign_constraints().pop().unwrap();
    assert_eq!(last.quantity, "parameter `l`");
    assert_eq!(last.unit, "m");
    assert_eq!(last.rule(), "must lie in (0, 2]");
    for (value, violated) in [
        (0.0, true),
        (1e-300, false),
        (2.0, false),
        (2.0 + 1e-15, true),
    ] {
        assert_eq!(last.is_violated_by(value), violated, "{value}");
    }
    assert!(last.is_violated_by(f64::NAN));
}

/// The case's text: `(from, to)` edits as [`common::Edit`]s (an empty `from` appends).
fn apply(case: &Case) -> String {
    let edits: Vec<Edit> = case
        .edits
        .iter()
        .map(|&(from, to)| {
            if from.is_empty() {
                Edit::Append(to)
            } else {
                Edit::Replace(from, to)
            }
        })
        .collect();
    common::apply(case.name, case.base, &edits)
}

fn compare(
    case: &str,
    kind: &str,
    got: &mbs_spec::Diagnostics,
    expected: Expected,
    failures: &mut Vec<String>,
) {
    let got: Vec<(String, String)> = got
        .iter()
        .map(|d| (d.snippet.clone(), d.message.clone()))
        .collect();
    let matches = got.len() == expected.len()
        && got
            .iter()
            .zip(expected)
            .all(|((snippet, message), (s, words))| snippet == s && message.contains(words));
    if !matches {
        failures.push(format!(
            "case `{case}`, {kind}:\n  expected {expected:?}\n  got      {got:?}"
        ));
    }
}

#[test]
fn every_class_gives_exactly_its_diagnostics() {
    let mut failures = Vec::new();
    for case in CASES {
        let text = apply(case);
        let checked = mbs_spec::check_str(&text, "t.toml");
        let no_errors = mbs_spec::Diagnostics::new("t.toml", &text, Vec::new());
        let errors = checked.model.as_ref().err().unwrap_or(&no_errors);
        compare(case.name, "errors", errors, case.errors, &mut failures);
        compare(
            case.name,
            "warnings",
            &checked.warnings,
            case.warnings,
            &mut failures,
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Warnings are located and labelled as warnings, and do not stop the model: `parse_str`
/// (what the derive and `emit` use) accepts a spec whose only findings are warnings.
#[test]
fn warnings_render_as_warnings_and_do_not_fail() {
    let text = BASE.replacen("k = 10.0", "k = 10.0\nspare = 3", 1);
    let checked = mbs_spec::check_str(&text, "t.toml");
    assert!(checked.model.is_ok());
    assert_eq!(
        checked.warnings.one_line(),
        "t.toml:9:1: warning: parameter `spare` is not used"
    );
    assert!(
        checked
            .warnings
            .render(false)
            .starts_with("warning: parameter `spare`")
    );
    assert!(mbs_spec::parse_str(&text, "t.toml").is_ok());
}

/// 12 000 terms, nested calls, a long product: a located error, never a stack overflow, on a
/// thread with half the default 2 MiB stack (the largest accepted expression, too, in a
/// debug build).
#[test]
fn huge_expressions_are_located_errors_not_stack_overflows() {
    let run = || {
        let sum = vec!["1"; 12_000].join("+");
        let text = BASE.replacen("k = 10.0", &format!("k = \"{sum}\""), 1);
        let errors = mbs_spec::parse_str(&text, "t.toml").unwrap_err();
        assert_eq!(errors.len(), 1, "{}", errors.one_line());
        let d = errors.iter().next().unwrap();
        assert!(d.message.contains("256 operations deep"), "{}", d.message);
        assert_eq!(d.line, 8);
        let product = vec!["g"; 12_000].join("*");
        let text = BASE.replacen("\"-g\"", &format!("\"{product}\""), 1);
        assert!(mbs_spec::parse_str(&text, "t.toml").is_err());
        // The largest accepted expression evaluates and checks normally.
        let sum = vec!["1"; mbs_spec::MAX_HEIGHT].join("+");
        let text = BASE.replacen("k = 10.0", &format!("k = \"{sum}\""), 1);
        let model = mbs_spec::parse_str(&text, "t.toml").unwrap();
        let k = model.parameters.iter().find(|p| p.name == "k").unwrap();
        assert_eq!(k.value, mbs_spec::MAX_HEIGHT as f64);
    };
    std::thread::Builder::new()
        .stack_size(1024 * 1024)
        .spawn(run)
        .unwrap()
        .join()
        .unwrap();
}
