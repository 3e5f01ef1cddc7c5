//! Table-driven diagnostics test: each malformed spec must produce exactly the listed errors
//! (`line:col: message`), no more and no fewer, so that follow-up errors are caught too.

/// A small valid planar spec that the cases modify. Line numbers matter to the table below.
const BASE: &str = r#"[model]
name = "m"
dimension = "planar"
gravity = [0, -9.81]
[parameters]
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
cog = [1, 0]
"#;

mod common;

use common::Edit::{self, Append, Replace};
use common::SPATIAL;

struct Case {
    name: &'static str,
    base: &'static str,
    edits: &'static [Edit],
    expected: &'static [&'static str],
}

const fn case(
    name: &'static str,
    edits: &'static [Edit],
    expected: &'static [&'static str],
) -> Case {
    Case {
        name,
        base: BASE,
        edits,
        expected,
    }
}

const fn spatial(
    name: &'static str,
    edits: &'static [Edit],
    expected: &'static [&'static str],
) -> Case {
    Case {
        name,
        base: SPATIAL,
        edits,
        expected,
    }
}

const CASES: &[Case] = &[
    case(
        "toml syntax error",
        &[Replace("mass = 1", "mass = ")],
        &["16:8: TOML syntax: string values must be quoted, expected literal string"],
    ),
    case(
        "unknown section",
        &[Append("[bodys]\n")],
        &["19:2: unknown section `bodys`"],
    ),
    case(
        "missing model",
        &[Replace(
            "[model]\nname = \"m\"\ndimension = \"planar\"\ngravity = [0, -9.81]\n",
            "",
        )],
        &["1:1: missing section `[model]`"],
    ),
    case(
        "unknown dimension",
        &[Replace("\"planar\"", "\"3d\"")],
        &["3:13: unknown dimension `3d`"],
    ),
    case(
        "model name is a keyword",
        &[Replace("name = \"m\"", "name = \"struct\"")],
        &["2:8: `struct` is a Rust keyword and cannot be used as a name"],
    ),
    case(
        "reserved keyword gen",
        &[Replace("name = \"b\"", "name = \"gen\"")],
        &["14:8: `gen` is a Rust keyword and cannot be used as a name"],
    ),
    case(
        "parameter name not an identifier",
        &[Replace("k = 10.0", "2k = 10.0")],
        &["6:1: `2k` is not a valid name"],
    ),
    case(
        "coordinate named t",
        &[
            Replace("name = \"q\"", "name = \"t\""),
            Replace("angle = \"q\"", "angle = \"0\""),
        ],
        &["8:8: `t` is reserved and cannot be used as a name"],
    ),
    case(
        "duplicate symbol across parameters and coordinates",
        &[Replace("k = 10.0", "q = 10.0")],
        &["8:8: duplicate symbol name `q`"],
    ),
    case(
        "duplicate frame",
        &[Append("[[frames]]\nname = \"f\"\n")],
        &["20:8: duplicate frame name `f`"],
    ),
    case(
        "unknown parent frame",
        &[Replace("name = \"f\"\n", "name = \"f\"\nparent = \"g\"\n")],
        &["12:10: unknown frame `g`"],
    ),
    case(
        "frame is its own parent",
        &[Replace("name = \"f\"\n", "name = \"f\"\nparent = \"f\"\n")],
        &["12:10: frame `f` is its own parent"],
    ),
    case(
        "cycle in the frame tree",
        &[
            Replace("name = \"f\"\n", "name = \"f\"\nparent = \"h\"\n"),
            Append("[[frames]]\nname = \"h\"\nparent = \"f\"\n"),
        ],
        &["12:10: frames form a cycle: `f` → `h` → `f` (each arrow points to the parent)"],
    ),
    case(
        "expression syntax error",
        &[Replace("mass = 1", "mass = \"1 +* 2\"")],
        &["16:12: in `mass`: expected a number, a name or `(`, found `*`"],
    ),
    case(
        "unbalanced parenthesis",
        &[Replace("mass = 1", "mass = \"(k + 1\"")],
        &["16:15: in `mass`: expected `)`, found the end of the expression"],
    ),
    case(
        "unknown symbol with suggestion",
        &[Replace("mass = 1", "mass = \"2 * kk\"")],
        &["16:13: unknown symbol `kk`"],
    ),
    case(
        "coordinate in a mass",
        &[Replace("mass = 1", "mass = \"q\"")],
        &["16:9: `q` is a coordinate, but `mass` may only depend on parameters"],
    ),
    case(
        "input in a frame translation",
        &[
            Replace("name = \"f\"\n", "name = \"f\"\ntranslation = [\"F\", 0]\n"),
            Append("[[inputs]]\nname = \"F\"\n"),
        ],
        &[
            "12:17: `F` is an input, but `translation` may only depend on parameters and coordinates",
        ],
    ),
    case(
        "time in a parameter",
        &[Replace("k = 10.0", "k = \"2*t\"")],
        &["6:8: `t` is time, but parameter `k` may only depend on parameters"],
    ),
    case(
        "parameter defined by itself",
        &[Replace("k = 10.0", "k = \"k + 1\"")],
        &["6:5: parameter `k` is defined in terms of itself"],
    ),
    case(
        "cycle of parameters",
        &[Replace("k = 10.0", "k = \"c\"\na = \"k\"\nc = \"2 * a\"")],
        &["6:5: parameters are defined in a cycle: `k` → `c` → `a` → `k`"],
    ),
    case(
        "parameter evaluates to NaN",
        &[Replace("k = 10.0", "k = \"sqrt(-1)\"")],
        &[
            "6:6: in parameter `k`: `sqrt(-1)` is not finite at the parameters' values: it evaluates to NaN (not a number)",
        ],
    ),
    case(
        "zero mass",
        &[Replace("mass = 1", "mass = \"k - 10\"")],
        &["16:8: the mass of body `b` must be positive, found 0"],
    ),
    case(
        "negative planar inertia",
        &[Replace("inertia = 1", "inertia = -0.5")],
        &["17:11: the inertia of body `b` must not be negative, found -0.5"],
    ),
    case(
        "planar inertia given as a tensor",
        &[Replace("inertia = 1", "inertia = [1, 1, 1, 0, 0, 0]")],
        &["17:11: a planar body's `inertia` is the single value I_yy, found an array"],
    ),
    case(
        "vector of the wrong length",
        &[Replace("cog = [1, 0]", "cog = [1, 0, 0]")],
        &["18:7: `cog` must have 2 components [x, z] in a planar model, found 3"],
    ),
    case(
        "vector given as a scalar",
        &[Replace("cog = [1, 0]", "cog = 1")],
        &["18:7: `cog` must be an array of 2 components [x, z], found a single value"],
    ),
    case(
        "rotation out of the plane",
        &[Replace("axis = \"y\"", "axis = \"z\"")],
        &["12:23: a planar model rotates only about `y`, found `z`"],
    ),
    case(
        "unknown axis",
        &[Replace("axis = \"y\"", "axis = \"w\"")],
        &["12:23: unknown axis `w`"],
    ),
    case(
        "loop count mismatch",
        &[Replace(
            "kind = \"rotational\"",
            "kind = \"rotational\"\nminimal = false",
        )],
        &[
            "7:1: loop count mismatch: f^b = 1 coordinates minus q = 0 closing conditions leaves f = 1, but 0 coordinates are minimal",
        ],
    ),
    case(
        "unknown coupling type",
        &[Append("[[couplings]]\ntype = \"spring\"\nname = \"s\"\n")],
        &["20:8: unknown coupling type `spring`"],
    ),
    case(
        "missing coupling type",
        &[Append("[[couplings]]\nname = \"s\"\n")],
        &["19:1: in coupling: missing field `type`"],
    ),
    case(
        "missing field",
        &[Replace("mass = 1\n", "")],
        &["13:1: in body: missing field `mass`"],
    ),
    case(
        "unknown field",
        &[Replace("cog = [1, 0]", "cogg = [1, 0]")],
        &[
            "18:1: in body: unknown field `cogg`, expected one of `name`, `frame`, `mass`, `inertia`, `cog`",
        ],
    ),
    case(
        "wrong value type",
        &[Replace("mass = 1", "mass = true")],
        &[
            "16:8: in body: invalid type: boolean `true`, expected a number, an expression string, or an array of them",
        ],
    ),
    case(
        "unknown function",
        &[Replace("angle = \"q\"", "angle = \"sinh(q)\"")],
        &["12:37: unknown function `sinh`"],
    ),
    case(
        "wrong number of arguments",
        &[Replace("mass = 1", "mass = \"atan2(k)\"")],
        &["16:9: `atan2` takes 2 arguments, found 1"],
    ),
    case(
        "function used as a value",
        &[Replace("mass = 1", "mass = \"sqrt\"")],
        &["16:9: `sqrt` is a function and needs arguments"],
    ),
    case(
        "unknown point in a closure",
        &[Append(
            "[[points]]\nname = \"P\"\nframe = \"f\"\n[[closures]]\ntype = \"point\"\nname = \"c\"\na = \"P\"\nb = \"Q\"\n",
        )],
        &["26:5: unknown point `Q`"],
    ),
    case(
        "unknown output quantity",
        &[Append(
            "[[points]]\nname = \"P\"\nframe = \"f\"\n[[outputs]]\nname = \"o\"\npoint = \"P\"\nquantity = \"jerk\"\n",
        )],
        &["25:12: unknown quantity `jerk`"],
    ),
    case(
        "coordinate that moves nothing",
        &[Append(
            "[[coordinates]]\nname = \"r\"\nkind = \"translational\"\n",
        )],
        &["20:8: coordinate `r` does not move any frame"],
    ),
    case(
        "negative stiffness",
        &[Append(
            "[[couplings]]\ntype = \"coordinate\"\nname = \"s\"\ncoordinate = \"q\"\nstiffness = \"-k\"\n",
        )],
        &["23:13: `stiffness` of `s` must not be negative, found -10"],
    ),
    case(
        "coordinate coupling on a parameter",
        &[Append(
            "[[couplings]]\ntype = \"coordinate\"\nname = \"s\"\ncoordinate = \"k\"\nstiffness = 1\n",
        )],
        &["22:14: `k` is not a coordinate"],
    ),
    case(
        "non-finite number",
        &[Replace("mass = 1", "mass = nan")],
        &["16:8: `mass` must be finite, found `NaN`"],
    ),
    case(
        "escaped string falls back to the whole value",
        &[Replace("mass = 1", "mass = \"\\u006b + x\"")],
        &["16:8: unknown symbol `x`"],
    ),
    case(
        "no bodies",
        &[Replace(
            "[[bodies]]\nname = \"b\"\nframe = \"f\"\nmass = 1\ninertia = 1\ncog = [1, 0]\n",
            "",
        )],
        &["2:8: the model has no bodies"],
    ),
    case(
        "several errors reported at once",
        &[
            Replace("mass = 1", "mass = \"m\""),
            Replace("cog = [1, 0]", "cog = [1]"),
        ],
        &[
            "16:9: unknown symbol `m`",
            "18:7: `cog` must have 2 components [x, z] in a planar model, found 1",
        ],
    ),
    case(
        "free joint of the wrong dimension",
        &[Replace(
            "[[frames]]\nname = \"f\"\nrotations = [{ axis = \"y\", angle = \"q\" }]\n",
            "[[joints]]\ntype = \"spatial_free\"\nname = \"f\"\ncoordinates = [\"q\"]\n",
        )],
        &["12:8: joint `f` is spatial_free, which does not exist in a planar model"],
    ),
    case(
        "free joint with too few coordinates",
        &[Replace(
            "[[frames]]\nname = \"f\"\nrotations = [{ axis = \"y\", angle = \"q\" }]\n",
            "[[joints]]\ntype = \"planar_free\"\nname = \"f\"\ncoordinates = [\"q\"]\n",
        )],
        &["13:15: a planar_free joint has 3 coordinates [x, z, β], found 1"],
    ),
    case(
        "joint coordinate of the wrong kind",
        &[Replace(
            "[[frames]]\nname = \"f\"\nrotations = [{ axis = \"y\", angle = \"q\" }]\n",
            "[[joints]]\ntype = \"prismatic\"\nname = \"f\"\naxis = \"x\"\ncoordinate = \"q\"\n",
        )],
        &["14:14: coordinate `q` is rotational, but this joint needs a translational one"],
    ),
    case(
        "prismatic joint along y in the plane",
        &[
            Replace(
                "[[frames]]\nname = \"f\"\nrotations = [{ axis = \"y\", angle = \"q\" }]\n",
                "[[joints]]\ntype = \"prismatic\"\nname = \"f\"\naxis = \"y\"\ncoordinate = \"q\"\n",
            ),
            Replace("kind = \"rotational\"", "kind = \"translational\""),
        ],
        &["13:8: a planar model has no motion along `y`"],
    ),
    case(
        "joint reference given twice",
        &[Replace(
            "[[frames]]\nname = \"f\"\nrotations = [{ axis = \"y\", angle = \"q\" }]\n",
            "[[joints]]\ntype = \"revolute\"\nname = \"f\"\ncoordinate = \"q\"\nreference = 0.1\n",
        )],
        &["14:13: coordinate `q` is declared in [[coordinates]]"],
    ),
    case(
        "unknown joint type",
        &[Append("[[joints]]\ntype = \"ball\"\nname = \"j\"\n")],
        &["20:8: unknown joint type `ball`"],
    ),
    case(
        "an unreadable frame causes no follow-up errors",
        &[Replace(
            "name = \"f\"\n",
            "name = \"f\"\nparnt = \"world\"\n",
        )],
        &[
            "12:1: in frame: unknown field `parnt`, expected one of `name`, `parent`, `translation`, `rotations`",
        ],
    ),
    case(
        "an unreadable coordinate causes no follow-up errors",
        &[Replace("kind = \"rotational\"\n", "")],
        &["7:1: in coordinate: missing field `kind`"],
    ),
    spatial(
        "spatial inertia not positive definite",
        &[Replace("[1, 1, 1, 0, 0, 0]", "[1, 1, 1, 2, 0, 0]")],
        &["15:11: the inertia of body `b` is not positive definite"],
    ),
    spatial(
        "asymmetric inertia matrix",
        &[Replace(
            "[1, 1, 1, 0, 0, 0]",
            "[[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]",
        )],
        &["15:26: the inertia matrix is not symmetric"],
    ),
    spatial(
        "rotation closure needs axes in space",
        &[Append(
            "[[closures]]\ntype = \"rotation\"\nname = \"c\"\na = \"world\"\nb = \"f\"\n",
        )],
        &["19:8: closure `c` needs `axes` in a spatial model"],
    ),
    spatial(
        "planar torque in space",
        &[Append(
            "[[loads]]\ntype = \"torque\"\nname = \"T\"\nframe = \"f\"\ncomponents = \"t\"\n",
        )],
        &["21:14: `components` must be an array of 3 components [x, y, z], found a single value"],
    ),
];

#[test]
fn every_malformed_spec_gives_exactly_its_diagnostics() {
    assert!(CASES.len() >= 25);
    let mut failures = Vec::new();
    for case in CASES {
        let text = common::apply(case.name, case.base, case.edits);
        let got: Vec<String> = match mbs_spec::parse_str(&text, "t.toml") {
            Ok(_) => vec!["(no error)".to_owned()],
            Err(diagnostics) => diagnostics
                .iter()
                .map(|d| format!("{}:{}: {}", d.line, d.column, d.message))
                .collect(),
        };
        if got != case.expected {
            failures.push(format!(
                "case `{}`:\n  expected {:?}\n  got      {:?}",
                case.name, case.expected, got
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_bases_are_valid() {
    mbs_spec::parse_str(BASE, "base.toml").unwrap();
    mbs_spec::parse_str(SPATIAL, "spatial.toml").unwrap();
}

#[test]
fn diagnostics_carry_snippet_hint_and_render_with_location() {
    let text = BASE.replacen("mass = 1", "mass = \"2 * kk\"", 1);
    let errors = mbs_spec::parse_str(&text, "t.toml").unwrap_err();
    let d = errors.iter().next().unwrap();
    assert_eq!(d.snippet, "kk");
    assert_eq!(d.hint.as_deref(), Some("did you mean `k`?"));
    assert_eq!(
        errors.one_line(),
        "t.toml:16:13: error: unknown symbol `kk`"
    );
    let rendered = errors.to_string();
    assert!(rendered.contains("t.toml:16:13"), "{rendered}");
    assert!(rendered.contains("mass = \"2 * kk\""), "{rendered}");
    assert!(rendered.contains("hint: did you mean `k`?"), "{rendered}");
    let source: &dyn std::error::Error = &errors;
    assert!(source.to_string().contains("unknown symbol"));
}
