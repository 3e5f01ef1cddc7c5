//! Named kinematic quantities in load components: `deflection(coupling)`,
//! `deflection_rate(coupling)`, `position_x(point)` ... `velocity_z(point)`. They resolve to
//! [`Symbol::Kinematic`]; misuse (unknown names, wrong arguments, outside load components, an
//! axis out of the plane, a coupling with several deflections) is a located error.

use mbs_spec::{CouplingId, Expr, Kinematic, Load, PointId, Symbol};

/// A planar (or, with `header`, other) model with two points on two frames, a point-to-point
/// coupling `s`, a coordinate coupling `c`, a bushing `b` and a rotational coupling `r`; the
/// load's z (or y) component is `law`, on line 47.
fn spec(header: &str, law: &str) -> String {
    format!(
        r#"[model]
name = "m"
{header}
[parameters]
k = 10.0
[[coordinates]]
name = "q"
kind = "translational"
[[coordinates]]
name = "phi"
kind = "rotational"
[[frames]]
name = "f"
translation = [0, "q"]
[[frames]]
name = "g"
parent = "f"
rotations = [{{ axis = "ROT", angle = "phi" }}]
[[bodies]]
name = "body"
frame = "g"
mass = 1
inertia = INERTIA
[[points]]
name = "top"
frame = "world"
[[points]]
name = "tip"
frame = "g"
position = [1, 0]
[[couplings]]
type = "point_to_point"
name = "s"
a = "top"
b = "tip"
stiffness = "k"
free_length = 0.5
[[loads]]
type = "force"
name = "law"
at = "tip"
components = [0, "{law}"]
[[couplings]]
type = "coordinate"
name = "c"
coordinate = "q"
stiffness = 1
[[couplings]]
type = "bushing"
name = "b"
a = "f"
b = "g"
translational_stiffness = [1, 1]
[[couplings]]
type = "rotational"
name = "r"
a = "f"
b = "g"
stiffness = 1
"#
    )
    .replace("ROT", if header.contains("xy") { "z" } else { "y" })
    .replace("INERTIA", "0.1")
}

const XZ: &str = "dimension = \"planar\"\ngravity = [0, -9.81]";
const XY: &str = "dimension = \"planar\"\nplane = \"xy\"\ngravity = [0, -9.81]";
const LOAD_LINE: usize = 43;

fn errors(source: &str) -> Vec<String> {
    match mbs_spec::parse_str(source, "m.toml") {
        Ok(_) => Vec::new(),
        Err(d) => d.one_line().lines().map(str::to_owned).collect(),
    }
}

fn law(header: &str, law: &str) -> Expr {
    let model =
        mbs_spec::parse_str(&spec(header, law), "m.toml").unwrap_or_else(|d| panic!("{law}: {d}"));
    let Load::Force { components, .. } = &model.loads[0] else {
        panic!("a force")
    };
    components[2].clone()
}

fn symbols(e: &Expr) -> Vec<Symbol> {
    let mut out = Vec::new();
    e.for_each_symbol(&mut |s| out.push(s));
    out
}

#[test]
fn every_quantity_resolves_to_its_symbol() {
    let e = law(
        XZ,
        "k * deflection(s) + deflection_rate(s) + deflection(c) + deflection_rate(r) \
         + position_x(tip) + position_z(tip) + velocity_x(top) + velocity_z(tip)",
    );
    let found = symbols(&e);
    let kinematic = |k| Symbol::Kinematic(k);
    for expected in [
        kinematic(Kinematic::Deflection(CouplingId(0))),
        kinematic(Kinematic::DeflectionRate(CouplingId(0))),
        kinematic(Kinematic::Deflection(CouplingId(1))),
        kinematic(Kinematic::DeflectionRate(CouplingId(3))),
        kinematic(Kinematic::Position(PointId(1), 0)),
        kinematic(Kinematic::Position(PointId(1), 2)),
        kinematic(Kinematic::Velocity(PointId(0), 0)),
        kinematic(Kinematic::Velocity(PointId(1), 2)),
    ] {
        assert!(found.contains(&expected), "{expected:?} in {found:?}");
    }
    // The loads that read them are force laws of the state.
    let model = mbs_spec::parse_str(&spec(XZ, "position_z(tip)"), "m.toml").unwrap();
    assert_eq!(model.state_dependent_loads().len(), 1);
}

#[test]
fn an_xy_model_names_its_plane_and_turns_counter_clockwise() {
    // The spec's y is the model's z.
    let e = law(XY, "position_y(tip) + velocity_y(tip)");
    assert!(symbols(&e).contains(&Symbol::Kinematic(Kinematic::Position(PointId(1), 2))));
    assert!(symbols(&e).contains(&Symbol::Kinematic(Kinematic::Velocity(PointId(1), 2))));
    // A rotational coupling's deflection is counter-clockwise in the spec: the negative of the
    // model's (x–z form) y-rotation.
    let e = law(XY, "deflection(r)");
    assert_eq!(
        e,
        Expr::Neg(Box::new(Expr::Symbol(Symbol::Kinematic(
            Kinematic::Deflection(CouplingId(3))
        ))))
    );
    // A point-to-point deflection is a length, the same in either plane.
    assert_eq!(
        law(XY, "deflection(s)"),
        Expr::Symbol(Symbol::Kinematic(Kinematic::Deflection(CouplingId(0))))
    );
}

#[test]
fn misuse_is_a_located_error() {
    let cases: &[(&str, &str, &str)] = &[
        (
            XZ,
            "deflection(ss)",
            "`deflection(ss)`: unknown coupling `ss`",
        ),
        (XZ, "deflection_rate(tip)", "unknown coupling `tip`"),
        (
            XZ,
            "position_x(tap)",
            "`position_x(tap)`: unknown point `tap`",
        ),
        (
            XZ,
            "deflection(s, c)",
            "`deflection` takes one argument, the name of a coupling",
        ),
        (
            XZ,
            "deflection(2 * k)",
            "`deflection` takes one argument, the name of a coupling",
        ),
        (
            XZ,
            "velocity_z(tip, top)",
            "`velocity_z` takes one argument, the name of a point",
        ),
        (
            XZ,
            "position_y(tip)",
            "a planar model in the x–z plane has no `y` component",
        ),
        (XZ, "velocity_y(tip)", "has no `y` component"),
        (
            XY,
            "position_z(tip)",
            "a planar model in the x–y plane has no `z` component",
        ),
        (
            XZ,
            "deflection(b)",
            "coupling `b` is a bushing, with a deflection per axis",
        ),
        (
            XZ,
            "deflection",
            "`deflection` is a function and needs arguments",
        ),
    ];
    for (header, law, message) in cases {
        let found = errors(&spec(header, law));
        assert_eq!(found.len(), 1, "{law}: {found:?}");
        let line = LOAD_LINE + usize::from(header.contains("xy"));
        assert!(
            found[0].starts_with(&format!("m.toml:{line}:")) && found[0].contains(message),
            "{law}: {found:?}"
        );
    }
    // The hint names the nearest coupling.
    let source = spec(XZ, "deflection(ss)");
    let diagnostics = mbs_spec::parse_str(&source, "m.toml").unwrap_err();
    assert!(
        diagnostics.to_string().contains("did you mean `s`?"),
        "{diagnostics}"
    );
    // The column is that of the name inside the call.
    let found = errors(&spec(XZ, "1 + deflection(ss)"));
    let column = "components = [0, \"1 + deflection(".len() + 1;
    assert!(
        found[0].starts_with(&format!("m.toml:{LOAD_LINE}:{column}:")),
        "{found:?}"
    );
}

#[test]
fn only_load_components_may_use_them() {
    // A frame placement (which would be circular: the point's position depends on the frame).
    let source = spec(XZ, "0").replace(
        "translation = [0, \"q\"]",
        "translation = [0, \"q + position_z(tip)\"]",
    );
    let found = errors(&source);
    assert!(
        found.len() == 1
            && found[0].contains(
                "`position_z(...)` is a kinematic quantity of the state, but `translation` may \
                 only depend on parameters and coordinates"
            ),
        "{found:?}"
    );
    // A stiffness.
    let source = spec(XZ, "0").replace("stiffness = \"k\"", "stiffness = \"k * deflection(c)\"");
    let found = errors(&source);
    assert!(
        found.len() == 1
            && found[0].contains("`stiffness` may only depend on parameters")
            && found[0].contains("`deflection(...)`"),
        "{found:?}"
    );
}

#[test]
fn a_spatial_model_has_three_components_and_no_scalar_rotational_deflection() {
    let header = "dimension = \"spatial\"\ngravity = [0, 0, -9.81]";
    let source = spec(header, "0")
        .replace("translation = [0, \"q\"]", "translation = [0, 0, \"q\"]")
        .replace("position = [1, 0]", "position = [1, 0, 0]")
        .replace(
            "translational_stiffness = [1, 1]",
            "translational_stiffness = [1, 1, 1]",
        )
        .replace("stiffness = 1\n\"#", "stiffness = [1, 1, 1]\n")
        .replace("inertia = 0.1", "inertia = [0.1, 0.1, 0.1, 0, 0, 0]");
    let source = source.replacen(
        "[[couplings]]\ntype = \"rotational\"\nname = \"r\"\na = \"f\"\nb = \"g\"\nstiffness = 1",
        "[[couplings]]\ntype = \"rotational\"\nname = \"r\"\na = \"f\"\nb = \"g\"\nstiffness = [1, 1, 1]",
        1,
    );
    let with = |law: &str| {
        source.replace(
            "components = [0, \"0\"]",
            &format!("components = [0, 0, \"{law}\"]"),
        )
    };
    let model = mbs_spec::parse_str(&with("position_y(tip) + velocity_y(tip)"), "m.toml")
        .unwrap_or_else(|d| panic!("{d}"));
    let Load::Force { components, .. } = &model.loads[0] else {
        panic!("a force")
    };
    let found = symbols(&components[2]);
    assert!(found.contains(&Symbol::Kinematic(Kinematic::Position(PointId(1), 1))));
    assert!(found.contains(&Symbol::Kinematic(Kinematic::Velocity(PointId(1), 1))));
    let found = errors(&with("deflection(r)"));
    assert!(
        found.len() == 1 && found[0].contains("coupling `r` is a spatial rotational coupling"),
        "{found:?}"
    );
}

/// The example of SPEC.md's "Named kinematic quantities" section is valid in a model that has
/// its elements.
#[test]
fn the_spec_format_example_is_valid() {
    let doc = include_str!("../SPEC.md");
    let section = &doc[doc
        .find("### Named kinematic quantities")
        .expect("the section")..];
    let start = section.find("```toml\n").expect("an example") + "```toml\n".len();
    let end = start + section[start..].find("```").unwrap();
    let example = &section[start..end];
    let model = format!(
        r#"[model]
name = "example"
dimension = "planar"
gravity = [0, -9.81]
[parameters]
k1 = 1.0
k3 = 1.0
d = 1.0
L0 = 0.3
c_x = 1.0
k_b = 1.0
z_stop = 0.0
k_r3 = 1.0
d_r = 1.0
[[coordinates]]
name = "x"
kind = "translational"
[[coordinates]]
name = "phi"
kind = "rotational"
[[frames]]
name = "cart"
translation = ["x", 0]
[[frames]]
name = "arm"
parent = "cart"
rotations = [{{ axis = "y", angle = "phi" }}]
[[bodies]]
name = "arm"
frame = "arm"
mass = 1
inertia = 0.1
[[bodies]]
name = "cart"
frame = "cart"
mass = 1
inertia = 0
[[points]]
name = "body_mount"
frame = "world"
[[points]]
name = "wheel_mount"
frame = "arm"
position = [0, -0.5]
[[points]]
name = "tip"
frame = "arm"
position = [0, -0.6]
[[couplings]]
type = "point_to_point"
name = "strut"
a = "body_mount"
b = "wheel_mount"
stiffness = 0
free_length = "L0"
[[couplings]]
type = "rotational"
name = "hinge"
a = "cart"
b = "arm"
stiffness = 0
{example}"#
    );
    let model = mbs_spec::parse_str(&model, "example.toml").unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(model.state_dependent_loads().len(), 3);
}
