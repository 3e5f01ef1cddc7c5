//! Joint shorthands expand into exactly the frames and coordinates one would write by hand.

use std::path::PathBuf;

use mbs_spec::{Axis, CoordinateId, CoordinateKind, Expr, FrameId, Symbol};

fn load(relative: &str) -> mbs_spec::Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    mbs_spec::load(&path).unwrap_or_else(|e| panic!("{relative}:\n{e}"))
}

#[test]
fn pts2d_with_joints_equals_pts2d_with_explicit_frames() {
    let joints = load("pts-model/specs/pts2d.toml");
    let frames = load("tests/specs/pts2d_frames.toml");
    assert_eq!(joints, frames);
}

const SPATIAL: &str = r#"
[model]
name = "crane"
dimension = "spatial"
gravity = [0, 0, -9.81]

[parameters]
h = 2.0

[[joints]]
type = "spatial_free"
name = "hook"
coordinates = ["x_h", "y_h", "z_h", "a", "b", "c"]
reference = [0, 0, "h", 0, 0, 0]

[[joints]]
type = "clamp"
name = "boom"
at = [0, 0, "h"]
rotations = [{ axis = "z", angle = "pi / 2" }]

[[joints]]
type = "revolute"
name = "jib"
parent = "boom"
axis = "x"
coordinate = "phi"
minimal = true

[[joints]]
type = "prismatic"
name = "trolley"
parent = "jib"
at = [0.5, 0, 0]
axis = "x"
coordinate = "s"
reference = 1.0

[[bodies]]
name = "hook_body"
frame = "hook"
mass = 1
inertia = [1, 1, 1, 0, 0, 0]

[[bodies]]
name = "trolley_body"
frame = "trolley"
mass = 1
inertia = [1, 1, 1, 0, 0, 0]
"#;

fn q(i: usize) -> Expr {
    Expr::Symbol(Symbol::Coordinate(CoordinateId(i)))
}

#[test]
fn spatial_joints_declare_their_coordinates_in_file_order() {
    let model = mbs_spec::parse_str(SPATIAL, "crane.toml").unwrap();
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["x_h", "y_h", "z_h", "a", "b", "c", "phi", "s"]);
    let kinds: Vec<CoordinateKind> = model.coordinates.iter().map(|c| c.kind).collect();
    use CoordinateKind::{Rotational as R, Translational as T};
    assert_eq!(kinds, [T, T, T, R, R, R, R, T]);
    assert_eq!(model.coordinates[2].reference, 2.0);
    assert_eq!(model.coordinates[7].reference, 1.0);
    // hook: translation [x, y, z], rotations x(a) y(b) z(c).
    let hook = &model.frames[1];
    assert_eq!(hook.translation, [q(0), q(1), q(2)]);
    let axes: Vec<Axis> = hook.rotations.iter().map(|r| r.axis).collect();
    assert_eq!(axes, [Axis::X, Axis::Y, Axis::Z]);
    assert_eq!(hook.rotations[2].angle, q(5));
    // boom: fixed, no coordinate.
    let boom = &model.frames[2];
    assert_eq!(boom.rotations.len(), 1);
    let mut mentions = 0;
    boom.rotations[0]
        .angle
        .for_each_symbol(&mut |_| mentions += 1);
    assert_eq!(mentions, 0);
    // jib turns about x by phi; trolley slides by s along x from 0.5.
    assert_eq!(model.frames[3].parent, Some(FrameId(2)));
    assert_eq!(model.frames[3].rotations[0].angle, q(6));
    let trolley = &model.frames[4];
    let x = trolley.translation[0].eval(&|s| match s {
        Symbol::Coordinate(CoordinateId(7)) => 0.25,
        _ => f64::NAN,
    });
    assert_eq!(x, 0.75);
}
