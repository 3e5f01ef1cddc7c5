//! The distance closure and the point closure along chosen axes of a (moving) frame in the
//! generic solver: `c`, `C`, `γ` against hand formulas and finite differences, and a pendulum
//! written as a point mass with a distance closure against the revolute-joint pendulum (same
//! motion to integration tolerance).

mod generic_support;

use generic_support::*;
use mbs_runtime::{ConstantInputs, DormandPrince, DormandPrinceOptions, GenericModel};
use mbs_runtime::{Multibody, PartitionedSystem};
use nalgebra::DMatrix;

fn generic(text: &str) -> GenericModel {
    let model = mbs_spec::parse_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    GenericModel::new(&model).unwrap()
}

const L: f64 = 0.8;
const MASS: f64 = 2.0;
const G: f64 = 9.81;

/// The bob moves freely in the plane (`[x, z]`); a distance closure keeps it at L from the
/// pivot. x is independent.
const DISTANCE_PENDULUM: &str = r#"
[model]
name = "distance_pendulum"
dimension = "planar"
gravity = [0, -9.81]

[parameters]
L = 0.8

[[coordinates]]
name = "x"
kind = "translational"
reference = -0.45
[[coordinates]]
name = "z"
kind = "translational"
reference = -0.66
minimal = false

[[joints]]
type = "translation"
name = "bob"
coordinates = ["x", "z"]

[[bodies]]
name = "bob"
frame = "bob"
mass = 2.0
inertia = 0

[[points]]
name = "pivot"
frame = "world"
[[points]]
name = "centre"
frame = "bob"

[[closures]]
type = "distance"
name = "rod"
a = "pivot"
b = "centre"
length = "L"
"#;

/// The same point mass on a revolute joint: `r = [−L sin φ, −L cos φ]`.
const REVOLUTE_PENDULUM: &str = r#"
[model]
name = "revolute_pendulum"
dimension = "planar"
gravity = [0, -9.81]

[[joints]]
type = "revolute"
name = "arm"
coordinate = "phi"

[[bodies]]
name = "bob"
frame = "arm"
mass = 2.0
cog = [0, -0.8]
inertia = 0
"#;

#[test]
fn distance_closure_matches_hand_formulas() {
    let model = generic(DISTANCE_PENDULUM);
    let mut rng = Rng(3);
    for _ in 0..20 {
        let yv = rng.vector(2, -1.0, 1.0);
        let yd = rng.vector(2, -2.0, 2.0);
        let e = evaluate(&model, &yv, &yd, &[], 0.0);
        let (x, z) = (yv[0], yv[1]);
        // c = (x² + z² − L²) / (2L), C = [x, z] / L, γ = (ẋ² + ż²) / L (no local acceleration).
        let c = (x * x + z * z - L * L) / (2.0 * L);
        assert_close("c", e.c.as_slice(), &[c], 1e-15);
        assert_close("C", e.closing_jacobian.as_slice(), &[x / L, z / L], 1e-15);
        let gamma = (yd[0] * yd[0] + yd[1] * yd[1]) / L;
        assert_close("gamma", e.gamma.as_slice(), &[gamma], 1e-15);
        assert_close(
            "M",
            e.mass_matrix.as_slice(),
            &[MASS, 0.0, 0.0, MASS],
            1e-15,
        );
        assert_close("q", e.q.as_slice(), &[0.0, -MASS * G], 1e-15);
    }
}

/// A spatial rig: a rod on a spherical joint, a slider on a translation joint, a sleeve on a
/// cylindrical joint of an arm on a universal joint; a distance closure (rod tip – slider) and
/// a point closure along the arm's x and y axes (sleeve pin – slider).
const SPATIAL: &str = r#"
[model]
name = "rig"
dimension = "spatial"
gravity = [0, 0, -9.81]

[[joints]]
type = "spherical"
name = "rod"
coordinates = ["a1", "a2", "a3"]

[[joints]]
type = "universal"
name = "arm"
at = [1, 0, 0]
axes = ["z", "x"]
coordinates = ["u1", "u2"]

[[joints]]
type = "cylindrical"
name = "sleeve"
parent = "arm"
at = [0, 0, -0.3]
coordinates = ["th", "s"]

[[joints]]
type = "translation"
name = "slider"
at = [0, 1, 0]
coordinates = ["sx", "sy", "sz"]

[[bodies]]
name = "rod"
frame = "rod"
mass = 1
cog = [0, 0, -0.3]
inertia = [0.05, 0.05, 0.01, 0, 0, 0]
[[bodies]]
name = "arm"
frame = "arm"
mass = 1
inertia = [0.05, 0.05, 0.01, 0, 0, 0]
[[bodies]]
name = "sleeve"
frame = "sleeve"
mass = 1
inertia = [0.05, 0.05, 0.01, 0, 0, 0]
[[bodies]]
name = "slider"
frame = "slider"
mass = 1
inertia = [0.05, 0.05, 0.01, 0, 0, 0]

[[points]]
name = "tip"
frame = "rod"
position = [0.1, 0, -0.6]
[[points]]
name = "pin"
frame = "sleeve"
position = [0.1, 0.05, 0.02]
[[points]]
name = "centre"
frame = "slider"
position = [0, 0.02, 0]

[[closures]]
type = "distance"
name = "link"
a = "tip"
b = "centre"
length = 1.2

[[closures]]
type = "point"
name = "guide"
a = "pin"
b = "centre"
frame = "arm"
axes = ["x", "y"]
"#;

/// `C` against finite differences of `c`, `γ` against the derivative of `C(y) ẏ` along `ẏ`.
#[test]
fn spatial_closures_agree_with_finite_differences() {
    let text = SPATIAL.replace(
        "[[closures]]\ntype = \"distance\"",
        "[[coordinates]]\nname = \"s\"\nkind = \"translational\"\nminimal = false\n\
         [[coordinates]]\nname = \"sy\"\nkind = \"translational\"\nminimal = false\n\
         [[coordinates]]\nname = \"sz\"\nkind = \"translational\"\nminimal = false\n\
         [[closures]]\ntype = \"distance\"",
    );
    let model = generic(&text);
    let dims = model.dimensions();
    assert_eq!((dims.open_coordinates, dims.constraints), (10, 3));
    let n = dims.open_coordinates;
    let mut rng = Rng(17);
    for _ in 0..10 {
        let yv = rng.vector(n, -1.0, 1.0);
        let yd = rng.vector(n, -2.0, 2.0);
        let e = evaluate(&model, &yv, &yd, &[], 0.0);
        let c_of = |q: &[f64]| {
            let mut c = vec![0.0; dims.constraints];
            model.closing_conditions(q, &mut c).unwrap();
            c
        };
        // Five-point differences: truncation O(h⁴) ≈ 1e-20 at h = 1e-5 (third derivatives of
        // order one), rounding ≈ ε |c| / h ≈ 1e-11; 1e-8 leaves a margin and still fails for
        // any wrong term (of order one).
        for i in 0..n {
            let fd = central(c_of, &yv, &unit(n, i), 1e-5);
            let column = e.closing_jacobian.column(i);
            assert_close("C vs FD", column.as_slice(), &fd, 1e-8);
        }
        let c_ydot = |q: &[f64]| {
            let mut cj = DMatrix::zeros(dims.constraints, n);
            model.closing_jacobian(q, &mut cj).unwrap();
            (cj * nalgebra::DVector::from_column_slice(&yd))
                .as_slice()
                .to_vec()
        };
        let fd = central(c_ydot, &yv, &yd, 1e-5);
        assert_close("gamma vs FD", e.gamma.as_slice(), &fd, 1e-8);
    }
}

/// The point mass on a distance closure moves as the revolute pendulum: `x = −L sin φ`,
/// `z = −L cos φ` at every sample over 4 s (about two periods), within the integrators'
/// tolerance (both at rtol = atol = 1e-12; the difference stays below 1e-8 m).
#[test]
fn distance_closure_pendulum_moves_as_the_revolute_pendulum() {
    let (closed, open) = (generic(DISTANCE_PENDULUM), generic(REVOLUTE_PENDULUM));
    let (phi0, w0) = (0.6_f64, 0.5_f64);
    let tight = || DormandPrinceOptions::with_tolerances(1e-12, 1e-12);

    let mut part = PartitionedSystem::new(&closed, ConstantInputs(vec![])).unwrap();
    let x0 = -L * phi0.sin();
    let xd0 = -L * phi0.cos() * w0;
    let mut xp = part.initial_state(&[x0], &[xd0]).unwrap();
    let mut traj_p = Vec::new();
    DormandPrince::new(2, tight())
        .integrate(&mut part, 0.0, &mut xp, 4.0, 0.05, |t, x| {
            traj_p.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();

    let mut chain = PartitionedSystem::new(&open, ConstantInputs(vec![])).unwrap();
    let mut xo = chain.initial_state(&[phi0], &[w0]).unwrap();
    let mut traj_o = Vec::new();
    DormandPrince::new(2, tight())
        .integrate(&mut chain, 0.0, &mut xo, 4.0, 0.05, |t, x| {
            traj_o.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();

    assert_eq!(traj_p.len(), 81);
    assert_eq!(traj_o.len(), traj_p.len());
    let mut swing: f64 = 0.0;
    for (p, o) in traj_p.iter().zip(&traj_o) {
        let (phi, w) = (o.1[0], o.1[1]);
        swing = swing.max(phi.abs());
        let (x, xd) = (p.1[0], p.1[1]);
        // Closing the loop at the sample gives the dependent z of the revolute pendulum.
        part.energy(p.0, &p.1).unwrap();
        let z = part.closure().open_coordinates()[1];
        assert!(
            (z + L * phi.cos()).abs() < 1e-8,
            "z at t = {}: {z} vs {}",
            p.0,
            -L * phi.cos()
        );
        assert!(
            (x + L * phi.sin()).abs() < 1e-8,
            "x at t = {}: {x} vs {}",
            p.0,
            -L * phi.sin()
        );
        assert!(
            (xd + L * phi.cos() * w).abs() < 1e-7,
            "x' at t = {}: {xd} vs {}",
            p.0,
            -L * phi.cos() * w
        );
    }
    // It swung through the nonlinear range, not near the hanging position only.
    assert!(swing > 0.6, "amplitude {swing}");
}
