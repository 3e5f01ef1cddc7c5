//! The compound joints (translation, spherical, universal, cylindrical) expand into exactly
//! the frames and coordinates one would write by hand: the checked models are equal, so the
//! derived `M`, `k`, `q` (a deterministic function of the model) are identical too.

const HEADER_SPATIAL: &str = r#"
[model]
name = "m"
dimension = "spatial"
gravity = [0, 0, -9.81]

[parameters]
l = 0.4
"#;

const BODY: &str = r#"
[[bodies]]
name = "b"
frame = "f"
mass = 2
cog = [0.1, 0.05, "-l"]
inertia = [0.3, 0.25, 0.2, 0.01, 0.0, 0.02]
"#;

const BODY_PLANAR: &str = r#"
[[bodies]]
name = "b"
frame = "f"
mass = 2
cog = [0.1, "-l"]
inertia = 0.3
"#;

fn model(text: &str) -> mbs_spec::Model {
    mbs_spec::parse_str(text, "joint.toml").unwrap_or_else(|e| panic!("{text}\n{e}"))
}

fn same(joint: &str, by_hand: &str, header: &str, body: &str) {
    let a = model(&format!("{header}{joint}{body}"));
    let b = model(&format!("{header}{by_hand}{body}"));
    assert_eq!(a, b, "joint:\n{joint}\nby hand:\n{by_hand}");
}

#[test]
fn spatial_translation_is_three_slides_along_the_parent_axes() {
    same(
        r#"
[[joints]]
type = "translation"
name = "f"
at = [1, 0, "l"]
coordinates = ["x_s", "y_s", "z_s"]
reference = [0.5, 0, 0]
minimal = true
"#,
        r#"
[[coordinates]]
name = "x_s"
kind = "translational"
reference = 0.5
minimal = true
[[coordinates]]
name = "y_s"
kind = "translational"
minimal = true
[[coordinates]]
name = "z_s"
kind = "translational"
minimal = true

[[frames]]
name = "f"
translation = ["1 + x_s", "y_s", "l + z_s"]
"#,
        HEADER_SPATIAL,
        BODY,
    );
}

#[test]
fn planar_translation_is_two_slides_in_the_plane() {
    let header = r#"
[model]
name = "m"
dimension = "planar"
gravity = [0, -9.81]

[parameters]
l = 0.4
"#;
    same(
        r#"
[[joints]]
type = "translation"
name = "f"
coordinates = ["x", "z"]
"#,
        r#"
[[coordinates]]
name = "x"
kind = "translational"
[[coordinates]]
name = "z"
kind = "translational"

[[frames]]
name = "f"
translation = ["x", "z"]
"#,
        header,
        BODY_PLANAR,
    );
}

#[test]
fn spherical_is_cardan_x_then_y_then_z() {
    same(
        r#"
[[joints]]
type = "spherical"
name = "f"
at = [0, 0, "l"]
coordinates = ["a", "b", "c"]
reference = [0.1, 0.2, 0.3]
"#,
        r#"
[[coordinates]]
name = "a"
kind = "rotational"
reference = 0.1
[[coordinates]]
name = "b"
kind = "rotational"
reference = 0.2
[[coordinates]]
name = "c"
kind = "rotational"
reference = 0.3

[[frames]]
name = "f"
translation = [0, 0, "l"]
rotations = [{ axis = "x", angle = "a" }, { axis = "y", angle = "b" }, { axis = "z", angle = "c" }]
"#,
        HEADER_SPATIAL,
        BODY,
    );
}

#[test]
fn universal_turns_about_its_two_axes_in_order() {
    let by_hand = |first: &str, second: &str| {
        format!(
            r#"
[[coordinates]]
name = "t1"
kind = "rotational"
minimal = true
[[coordinates]]
name = "t2"
kind = "rotational"
minimal = true

[[frames]]
name = "f"
translation = [0, "l", 0]
rotations = [{{ axis = "{first}", angle = "t1" }}, {{ axis = "{second}", angle = "t2" }}]
"#
        )
    };
    same(
        r#"
[[joints]]
type = "universal"
name = "f"
at = [0, "l", 0]
axes = ["z", "x"]
coordinates = ["t1", "t2"]
minimal = true
"#,
        &by_hand("z", "x"),
        HEADER_SPATIAL,
        BODY,
    );
    // The default axes are x, then y.
    same(
        r#"
[[joints]]
type = "universal"
name = "f"
at = [0, "l", 0]
coordinates = ["t1", "t2"]
minimal = true
"#,
        &by_hand("x", "y"),
        HEADER_SPATIAL,
        BODY,
    );
}

#[test]
fn cylindrical_turns_about_and_slides_along_one_axis() {
    let by_hand = |axis: &str, translation: &str| {
        format!(
            r#"
[[coordinates]]
name = "phi"
kind = "rotational"
reference = 0.5
[[coordinates]]
name = "s"
kind = "translational"
reference = 0.25

[[frames]]
name = "f"
translation = {translation}
rotations = [{{ axis = "{axis}", angle = "phi" }}]
"#
        )
    };
    same(
        r#"
[[joints]]
type = "cylindrical"
name = "f"
at = [0.2, 0, 0]
axis = "x"
coordinates = ["phi", "s"]
reference = [0.5, 0.25]
"#,
        &by_hand("x", r#"["0.2 + s", 0, 0]"#),
        HEADER_SPATIAL,
        BODY,
    );
    same(
        r#"
[[joints]]
type = "cylindrical"
name = "f"
coordinates = ["phi", "s"]
reference = [0.5, 0.25]
"#,
        &by_hand("z", r#"[0, 0, "s"]"#),
        HEADER_SPATIAL,
        BODY,
    );
}

fn errors(text: &str) -> String {
    match mbs_spec::parse_str(text, "joint.toml") {
        Ok(_) => panic!("expected an error:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn compound_joints_report_misuse_at_the_joint() {
    let planar = r#"
[model]
name = "m"
dimension = "planar"
gravity = [0, -9.81]

[[joints]]
type = "spherical"
name = "f"
coordinates = ["a", "b", "c"]
"#;
    let e = errors(&format!("{planar}{BODY_PLANAR}").replace("\"-l\"", "0"));
    assert!(
        e.contains("joint `f` is spherical, which does not exist in a planar model"),
        "{e}"
    );
    let e = errors(&format!(
        "{HEADER_SPATIAL}{}{BODY}",
        r#"
[[joints]]
type = "universal"
name = "f"
axes = ["y", "y"]
coordinates = ["t1", "t2"]
"#
    ));
    assert!(
        e.contains("the two axes of universal joint `f` must differ"),
        "{e}"
    );
    let e = errors(&format!(
        "{HEADER_SPATIAL}{}{BODY}",
        r#"
[[joints]]
type = "cylindrical"
name = "f"
coordinates = ["phi"]
"#
    ));
    assert!(
        e.contains("a cylindrical joint has 2 coordinates [θ, s], found 1"),
        "{e}"
    );
    let e = errors(&format!(
        "{HEADER_SPATIAL}{}{BODY}",
        r#"
[[joints]]
type = "translation"
name = "f"
coordinates = ["x_s", "y_s", "z_s"]
reference = [1, 2]
"#
    ));
    assert!(
        e.contains("`reference` of a translation joint must be an array of 3 values"),
        "{e}"
    );
}
