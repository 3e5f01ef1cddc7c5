//! `plane = "xy"` in `[model]`: what it stores (the x–z form, counter-clockwise angles as
//! negated y rotations, torques negated) and the errors for axes an x–y model does not have.

use mbs_spec::{Axis, CoordinateId, Expr, Load, Symbol};

const XY: &str = r#"
[model]
name = "m"
dimension = "planar"
plane = "xy"
gravity = [0, -9.81]

[[joints]]
type = "revolute"
name = "arm"
at = [0.1, 0.2]
coordinate = "phi"

[[joints]]
type = "prismatic"
name = "slider"
parent = "arm"
axis = "y"
coordinate = "s"

[[bodies]]
name = "b"
frame = "slider"
mass = 1
cog = [0.3, 0.4]
inertia = 0.1

[[loads]]
type = "torque"
name = "drive"
frame = "arm"
components = "2 * t"
"#;

#[test]
fn an_xy_model_is_stored_in_the_xz_form() {
    let model = mbs_spec::parse_str(XY, "xy.toml").unwrap();
    let phi = Expr::Symbol(Symbol::Coordinate(CoordinateId(0)));
    let arm = &model.frames[1];
    assert_eq!(arm.rotations.len(), 1);
    assert_eq!(arm.rotations[0].axis, Axis::Y);
    // Counter-clockwise θ about z is −θ about the model's y.
    assert_eq!(arm.rotations[0].angle.eval(&|_| 0.3), -0.3);
    assert_ne!(arm.rotations[0].angle, phi);
    // [x, y] is stored as [x, 0, y].
    assert_eq!(arm.translation[0].eval(&|_| f64::NAN), 0.1);
    assert_eq!(arm.translation[2].eval(&|_| f64::NAN), 0.2);
    // A slide along the spec's y is along the model's z.
    let slider = &model.frames[2];
    assert_eq!(slider.translation[2].eval(&|_| 0.5), 0.5);
    assert_eq!(slider.translation[0].eval(&|_| 0.5), 0.0);
    assert_eq!(model.gravity[2].eval(&|_| f64::NAN), -9.81);
    // A counter-clockwise torque T is −T about y.
    let Load::Torque { components, .. } = &model.loads[0] else {
        panic!("a torque")
    };
    assert_eq!(components[1].eval(&|_| 1.5), -3.0);
}

fn error_of(text: &str) -> String {
    match mbs_spec::parse_str(text, "xy.toml") {
        Ok(_) => panic!("expected an error:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_xy_model_reports_the_axes_it_does_not_have() {
    let e = error_of(&XY.replace("coordinate = \"phi\"", "axis = \"x\"\ncoordinate = \"phi\""));
    assert!(
        e.contains("an x–y model rotates only about `z`, found `x`"),
        "{e}"
    );
    let e = error_of(&XY.replace("axis = \"y\"", "axis = \"z\""));
    assert!(e.contains("an x–y model has no motion along `z`"), "{e}");
    let e = error_of(&XY.replace("plane = \"xy\"", "plane = \"yz\""));
    assert!(e.contains("unknown plane `yz`"), "{e}");
    let spatial = r#"
[model]
name = "m"
dimension = "spatial"
plane = "xy"
gravity = [0, 0, -9.81]

[[frames]]
name = "f"

[[bodies]]
name = "b"
frame = "f"
mass = 1
inertia = [1, 1, 1, 0, 0, 0]
"#;
    let e = error_of(spatial);
    assert!(e.contains("`plane` is for planar models"), "{e}");
}
