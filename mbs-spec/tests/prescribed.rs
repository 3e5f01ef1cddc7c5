//! Prescribed (rheonomic) coordinates in the spec: what the checked model holds, and every
//! located error for a misuse (each case a small edit of one valid base).

use mbs_spec::{Expr, Symbol};

mod common;
use common::{Edit, apply};

/// A mass hung on a spring from a base moving as `A sin(2π f t)`.
const BASE: &str = r#"[model]
name = "shaker"
dimension = "planar"
gravity = [0, -9.81]
[parameters]
A = 0.01
f = 2.0
[[coordinates]]
name = "z_b"
kind = "translational"
prescribed = "A*sin(2*pi*f*t)"
[[coordinates]]
name = "z"
kind = "translational"
reference = -0.5
[[inputs]]
name = "F"
[[frames]]
name = "base"
translation = [0, "z_b"]
[[frames]]
name = "bob"
translation = [0, "z"]
[[bodies]]
name = "mass"
frame = "bob"
mass = 1
inertia = 0
[[points]]
name = "anchor"
frame = "base"
[[points]]
name = "top"
frame = "bob"
[[couplings]]
type = "point_to_point"
name = "spring"
a = "anchor"
b = "top"
stiffness = 100
damping = 1
free_length = 0.5
[[loads]]
type = "force"
name = "push"
at = "top"
components = [0, "F"]
"#;

#[test]
fn a_prescribed_coordinate_is_not_a_state() {
    let model = mbs_spec::parse_str(BASE, "shaker.toml").unwrap();
    assert_eq!(model.coordinates.len(), 1, "only z is a state");
    assert_eq!(model.coordinates[0].name, "z");
    assert_eq!(model.prescribed.len(), 1);
    let p = &model.prescribed[0];
    assert_eq!(p.name, "z_b");
    assert!(p.derivatives.is_none(), "derived, not given");
    let mut symbols = Vec::new();
    p.position.for_each_symbol(&mut |s| symbols.push(s));
    assert!(symbols.contains(&Symbol::Time));
    // The base frame's translation refers to it, not to a coordinate.
    let base = &model.frames[1];
    assert_eq!(
        base.translation[2],
        Expr::Symbol(Symbol::Prescribed(mbs_spec::PrescribedId(0)))
    );
    assert_eq!(model.frames_moved_by_prescribed(), vec![false, true, false]);
    // Its value: A sin(2π f t) at t = 0.1 s.
    let value = p.position.eval(&|s| match s {
        Symbol::Parameter(i) => model.parameters[i.0].value,
        Symbol::Time => 0.1,
        _ => f64::NAN,
    });
    assert!((value - 0.01 * (2.0 * std::f64::consts::PI * 2.0 * 0.1).sin()).abs() < 1e-15);
}

#[test]
fn given_derivatives_may_use_inputs() {
    let text = apply(
        "inputs",
        BASE,
        &[
            Edit::Replace(
                "prescribed = \"A*sin(2*pi*f*t)\"",
                "prescribed = \"u_z\"\nprescribed_velocity = \"u_zd\"\nprescribed_acceleration = \"0\"",
            ),
            Edit::Replace(
                "[[inputs]]\nname = \"F\"",
                "[[inputs]]\nname = \"F\"\n[[inputs]]\nname = \"u_z\"\n[[inputs]]\nname = \"u_zd\"",
            ),
        ],
    );
    let model = mbs_spec::parse_str(&text, "shaker.toml").unwrap();
    assert!(model.prescribed[0].derivatives.is_some());
}

/// `(case, edits, the one-line diagnostics expected)`.
type Case = (&'static str, &'static [Edit], &'static str);

const CASES: &[Case] = &[
    (
        "minimal",
        &[Edit::Replace(
            "prescribed = \"A*sin(2*pi*f*t)\"",
            "prescribed = \"A*sin(2*pi*f*t)\"\nminimal = true",
        )],
        "shaker.toml:12:11: error: prescribed coordinate `z_b` cannot be `minimal`",
    ),
    (
        "reference",
        &[Edit::Replace(
            "prescribed = \"A*sin(2*pi*f*t)\"",
            "prescribed = \"A*sin(2*pi*f*t)\"\nreference = 0.1",
        )],
        "shaker.toml:12:13: error: prescribed coordinate `z_b` takes no `reference`",
    ),
    (
        "unknown name",
        &[Edit::Replace("A*sin(2*pi*f*t)", "B*sin(2*pi*f*t)")],
        "shaker.toml:11:15: error: unknown symbol `B`",
    ),
    (
        "input without derivatives",
        &[Edit::Replace("A*sin(2*pi*f*t)", "A*F")],
        "shaker.toml:11:14: error: prescribed coordinate `z_b` uses an input, whose derivative is not known",
    ),
    (
        "a coordinate in the motion",
        &[Edit::Replace("A*sin(2*pi*f*t)", "A*z")],
        "shaker.toml:11:17: error: `z` is a coordinate, but `prescribed` may only depend on parameters, inputs and `t`",
    ),
    (
        "only one derivative",
        &[Edit::Replace(
            "prescribed = \"A*sin(2*pi*f*t)\"",
            "prescribed = \"A*sin(2*pi*f*t)\"\nprescribed_velocity = \"0\"",
        )],
        "shaker.toml:12:23: error: prescribed coordinate `z_b` needs both `prescribed_velocity` and `prescribed_acceleration`, or neither",
    ),
    (
        "in a load",
        &[Edit::Replace(
            "components = [0, \"F\"]",
            "components = [0, \"F*z_b\"]",
        )],
        "shaker.toml:47:21: error: `z_b` is a prescribed coordinate, but `components` may only depend on parameters, inputs, `t`, coordinates, `der(coordinate)` and the named kinematic quantities (`deflection(coupling)`, `position_x(point)`, ...)",
    ),
    (
        "moves nothing",
        &[Edit::Replace(
            "translation = [0, \"z_b\"]",
            "translation = [0, 0]",
        )],
        "shaker.toml:9:8: error: prescribed coordinate `z_b` does not move any frame",
    ),
];

/// A distance closure from the base-moved anchor to a point on the bob, and an output on the
/// anchor.
const CLOSURE_ON_BASE: &str = "[[coordinates]]\nname = \"x\"\nkind = \"translational\"\nminimal = false\n\
     [[frames]]\nname = \"side\"\nparent = \"bob\"\ntranslation = [\"x\", 0]\n\
     [[points]]\nname = \"tip\"\nframe = \"side\"\n\
     [[closures]]\ntype = \"distance\"\nname = \"rod\"\na = \"anchor\"\nb = \"tip\"\n\
     length = 0.5\n";

/// A closure and an output on a frame that a motion of `t` moves are accepted, and the model
/// says that its closures and outputs depend on time; without them it says they do not.
#[test]
fn closures_and_outputs_may_move_with_time() {
    let plain = mbs_spec::parse_str(BASE, "shaker.toml").expect("the base spec is valid");
    assert!(!plain.closures_depend_on_time());
    assert!(!plain.outputs_depend_on_time());
    let output =
        "[[outputs]]\nname = \"base_height\"\npoint = \"anchor\"\nquantity = \"position\"\n";
    let text = apply(
        "closure on a moving frame",
        BASE,
        [Edit::Append(CLOSURE_ON_BASE), Edit::Append(output)].iter(),
    );
    let model = mbs_spec::parse_str(&text, "shaker.toml")
        .unwrap_or_else(|e| panic!("rejected: {}", e.one_line()));
    assert!(model.closures_depend_on_time());
    assert!(model.outputs_depend_on_time());
}

/// A closure on a frame that a motion given by inputs moves is accepted (it was an error
/// before closures took inputs): the model says that its closures depend on the inputs and on
/// time, and names the closure; a motion of `t` on the same closure depends on time only.
#[test]
fn closures_may_move_with_inputs() {
    let by_time = apply(
        "closure on a moving frame",
        BASE,
        [Edit::Append(CLOSURE_ON_BASE)].iter(),
    );
    let model = mbs_spec::parse_str(&by_time, "shaker.toml")
        .unwrap_or_else(|e| panic!("rejected: {}", e.one_line()));
    assert!(model.closures_depend_on_time());
    assert!(!model.closures_depend_on_inputs());
    assert_eq!(model.closures_driven_by_inputs(), [false]);
    let by_inputs = apply(
        "closure on a frame a motion of inputs moves",
        BASE,
        [
            Edit::Replace(
                "prescribed = \"A*sin(2*pi*f*t)\"",
                "prescribed = \"F\"\nprescribed_velocity = \"0\"\nprescribed_acceleration = \"0\"",
            ),
            Edit::Append(CLOSURE_ON_BASE),
        ]
        .iter(),
    );
    let model = mbs_spec::parse_str(&by_inputs, "shaker.toml")
        .unwrap_or_else(|e| panic!("rejected: {}", e.one_line()));
    assert!(model.closures_depend_on_time());
    assert!(model.closures_depend_on_inputs());
    assert_eq!(model.closures_driven_by_inputs(), [true]);
    assert_eq!(model.prescribed_by_inputs(), [true]);
}

#[test]
fn every_misuse_is_located() {
    for (case, edits, expected) in CASES {
        let text = apply(case, BASE, edits.iter());
        let errors = mbs_spec::parse_str(&text, "shaker.toml")
            .err()
            .unwrap_or_else(|| panic!("case `{case}` was accepted"));
        let got = errors.one_line();
        assert!(
            got.lines().any(|l| l == *expected),
            "case `{case}`:\n expected {expected}\n got      {got}"
        );
    }
}
