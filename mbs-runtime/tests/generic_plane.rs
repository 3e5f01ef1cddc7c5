//! `plane = "xy"`: a textbook x–y slider-crank (y up, counter-clockwise angles, a
//! counter-clockwise torque) written directly, against the same mechanism mirrored by hand
//! into the x–z form (every y offset negated, gravity pointing along +z, angles and torques
//! unchanged, which is what users had to write before). Mirroring changes no coordinate, so
//! `M^b`, `k^b`, `q^b` must be equal, the closure rows along the mirrored axis change sign,
//! and both move the same way.

mod generic_support;

use generic_support::*;
use mbs_runtime::{ConstantInputs, DormandPrince, DormandPrinceOptions, GenericModel};
use mbs_runtime::{Multibody, PartitionedSystem};

/// `{up}` is the sign of the spec's vertical offsets, `{plane}` the plane line, `{g}` gravity.
const SLIDER_CRANK: &str = r#"
[model]
name = "slider_crank"
dimension = "planar"
{plane}
gravity = [0, "{g}"]

[parameters]
g = 9.81
r = 0.2
l = 0.6

[[coordinates]]
name = "phi"
kind = "rotational"
reference = 0.5
[[coordinates]]
name = "psi"
kind = "rotational"
reference = -0.49
minimal = false
[[coordinates]]
name = "s"
kind = "translational"
reference = 0.78
minimal = false

[[joints]]
type = "revolute"
name = "crank"
{crank_axis}
coordinate = "phi"

[[joints]]
type = "revolute"
name = "rod"
parent = "crank"
at = ["r", 0]
{rod_axis}
coordinate = "psi"

[[joints]]
type = "prismatic"
name = "slider"
at = [0, "{up}0.05"]
axis = "x"
coordinate = "s"

[[bodies]]
name = "crank"
frame = "crank"
mass = 1
cog = ["r / 2", "{up}0.01"]
inertia = 0.01
[[bodies]]
name = "rod"
frame = "rod"
mass = 2
cog = ["l / 2", "{up}0.02"]
inertia = 0.06
[[bodies]]
name = "slider"
frame = "slider"
mass = 3
inertia = 0

[[points]]
name = "rod_end"
frame = "rod"
position = ["l", "{up}0.05"]
[[points]]
name = "pin"
frame = "slider"
position = [0, "{up}0.1"]

[[loads]]
type = "torque"
name = "drive"
frame = "crank"
components = 2.0

[[loads]]
type = "force"
name = "push"
at = "pin"
components = [-5.0, "{up}3.0"]

[[closures]]
type = "point"
name = "wrist"
a = "pin"
b = "rod_end"

[[outputs]]
name = "rod_end"
point = "rod_end"
quantity = "velocity"
"#;

fn spec(xy: bool) -> GenericModel {
    let text = if xy {
        SLIDER_CRANK
            .replace("{plane}", "plane = \"xy\"")
            .replace("{g}", "-g")
            .replace("{up}", "")
            .replace("{crank_axis}", "")
            .replace("{rod_axis}", "axis = \"z\"")
    } else {
        SLIDER_CRANK
            .replace("{plane}", "")
            .replace("{g}", "g")
            .replace("{up}", "-")
            .replace("{crank_axis}", "axis = \"y\"")
            .replace("{rod_axis}", "")
    };
    let model = mbs_spec::parse_str(&text, "slider_crank.toml").unwrap_or_else(|e| panic!("{e}"));
    GenericModel::new(&model).unwrap()
}

#[test]
fn xy_model_equals_its_mirrored_xz_form() {
    let (xy, xz) = (spec(true), spec(false));
    let mut rng = Rng(23);
    let mirror = |v: &[f64]| -> Vec<f64> {
        // Rows/components along the mirrored axis (the second of each pair) change sign.
        v.iter()
            .enumerate()
            .map(|(i, x)| if i % 2 == 1 { -x } else { *x })
            .collect()
    };
    for _ in 0..200 {
        let y = rng.vector(3, -1.5, 1.5);
        let yd = rng.vector(3, -3.0, 3.0);
        let ydd = rng.vector(3, -10.0, 10.0);
        let (a, b) = (
            evaluate(&xy, &y, &yd, &[], 0.0),
            evaluate(&xz, &y, &yd, &[], 0.0),
        );
        // Equal up to rounding: the two derivations take differently signed but equal paths.
        let tol = 1e-13;
        assert_close("M", a.mass_matrix.as_slice(), b.mass_matrix.as_slice(), tol);
        assert_close("k", a.k.as_slice(), b.k.as_slice(), tol);
        assert_close("q", a.q.as_slice(), b.q.as_slice(), tol);
        assert_close("c", a.c.as_slice(), &mirror(b.c.as_slice()), tol);
        assert_close(
            "gamma",
            a.gamma.as_slice(),
            &mirror(b.gamma.as_slice()),
            tol,
        );
        for i in 0..3 {
            let column = b.closing_jacobian.column(i);
            let ca = a.closing_jacobian.column(i);
            assert_close("C", ca.as_slice(), &mirror(column.as_slice()), tol);
        }
        let (mut oa, mut ob) = (vec![0.0; 2], vec![0.0; 2]);
        xy.outputs(&y, &yd, &ydd, &mut oa).unwrap();
        xz.outputs(&y, &yd, &ydd, &mut ob).unwrap();
        assert_close("outputs", &oa, &mirror(&ob), tol);
    }
    // An independent anchor for the convention, by hand: at φ = π/2, ψ = −π/2 the crank pin
    // is straight above the pivot at (0, r) (counter-clockwise from +x) and the rod is level,
    // so its end is at p = (l, r + 0.05) = (0.6, 0.25). With φ̇ = 1, ψ̇ = 0 everything turns
    // counter-clockwise about the origin: v = ω × p = (−p_y, p_x) = (−0.25, 0.6).
    let mut out = vec![0.0; 2];
    let q = [
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    xy.outputs(&q, &[1.0, 0.0, 0.0], &[0.0; 3], &mut out)
        .unwrap();
    assert_close("rod end velocity", &out, &[-0.25, 0.6], 1e-14);
}

#[test]
fn xy_model_moves_as_its_mirrored_xz_form() {
    let (xy, xz) = (spec(true), spec(false));
    let tight = || DormandPrinceOptions::with_tolerances(1e-11, 1e-11);
    let run = |model: &GenericModel| {
        let mut sys = PartitionedSystem::new(model, ConstantInputs(vec![])).unwrap();
        let mut x = sys.initial_state(&[0.5], &[1.0]).unwrap();
        let mut samples = Vec::new();
        DormandPrince::new(2, tight())
            .integrate(&mut sys, 0.0, &mut x, 1.0, 0.05, |_, x| {
                samples.push(x[0]);
                Ok(())
            })
            .unwrap();
        samples
    };
    let (a, b) = (run(&xy), run(&xz));
    assert_eq!(a.len(), 21);
    // Same equations, same steps: equal to rounding.
    for (i, (p, q)) in a.iter().zip(&b).enumerate() {
        assert!((p - q).abs() < 1e-12, "phi at sample {i}: {p} vs {q}");
    }
    // The drive torque of 2 N m turned the crank well beyond its start.
    assert!(
        a.last().unwrap() - a[0] > 0.5,
        "crank moved {}",
        a.last().unwrap() - a[0]
    );
}
