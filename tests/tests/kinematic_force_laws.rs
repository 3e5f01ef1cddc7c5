//! Named kinematic quantities in force laws, against the same laws written by hand:
//! `specs/kinematic_force_laws.toml` reads `deflection(s)`, `deflection_rate(s)` (with the
//! prescribed base motion in the rate), `position_x/z(P)`, `velocity_x/z(P)` and the
//! deflections of a coordinate and a rotational coupling, and a ground contact on a point
//! that inputs move (so `∂r/∂u` passes through them); its twin
//! `specs/kinematic_force_laws_by_hand.toml` writes each of them out in the coordinates,
//! `der(q)`, `A sin(w t)` and the inputs. The two give the same `M^b`, `k^b`, `q^b`, outputs
//! and residual Jacobians at 1000 seeded states, in the generated code (its default tangent
//! Jacobians and symbolic ones) and in the generic solver. Two small twins written inline hold an x–y model
//! (its `position_y`, counter-clockwise rotational deflection) and a spatial one (all three
//! components) in the generic solver and the in-process symbolic derivation.

use mbs_runtime::{Evaluation, GenericModel, Multibody, ResidualJacobians};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[allow(dead_code)]
mod named {
    include!(concat!(env!("OUT_DIR"), "/agree_kinematic_force_laws.rs"));
}

#[allow(dead_code)]
mod by_hand {
    include!(concat!(
        env!("OUT_DIR"),
        "/agree_kinematic_force_laws_by_hand.rs"
    ));
}

#[allow(dead_code)]
mod symbolic {
    use mbs_runtime::Multibody;

    /// The named-quantity model with its residual Jacobians as symbolic matrices.
    #[derive(Debug, Multibody)]
    #[mbs(spec = "specs/kinematic_force_laws.toml", jacobians = "symbolic")]
    pub struct NamedSymbolic;
}

const STATES: usize = 1000;

fn generic(spec: &str) -> GenericModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
    let model = mbs_spec::load(&path).unwrap_or_else(|d| panic!("{spec}: {d}"));
    GenericModel::new(&model).unwrap()
}

/// `max |a − b| ≤ 1e-10 · max |a|, |b|` (relative in the max-norm of the quantity).
fn assert_close(what: &str, state: usize, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what} lengths");
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    let error = (a.iter().zip(b)).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        error <= 1e-10 * scale.max(1e-300),
        "state {state}: {what} differs by {error:e} (scale {scale:e})\n {a:?}\n {b:?}"
    );
}

/// Everything `a` and `b` evaluate at seeded states, compared; returns how many states had
/// the bump stop and the ground in contact (so that both branches of their `max` were seen).
fn same_equations(what: &str, a: &dyn Multibody, b: &dyn Multibody, seed: u64) -> (usize, usize) {
    let dims = a.dimensions();
    assert_eq!(dims, b.dimensions(), "{what}: dimensions");
    let n = dims.open_coordinates;
    let mut reference = vec![0.0; n];
    a.reference_coordinates(&mut reference).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut ea, mut eb) = (Evaluation::new(dims), Evaluation::new(dims));
    let (mut ja, mut jb) = (ResidualJacobians::new(dims), ResidualJacobians::new(dims));
    let (mut oa, mut ob) = (vec![0.0; dims.outputs], vec![0.0; dims.outputs]);
    let (mut contact, mut ground) = (0, 0);
    for state in 0..STATES {
        let y: Vec<f64> = (reference.iter())
            .map(|r| r + rng.random_range(-0.5..0.5))
            .collect();
        let yd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ydd: Vec<f64> = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
        let t = rng.random_range(0.0..10.0);
        // Ground height, rate, acceleration: the tip touches it part of the time.
        let u = [
            rng.random_range(-0.5..0.5),
            rng.random_range(-2.0..2.0),
            rng.random_range(-10.0..10.0),
        ];
        a.evaluate(&y, &yd, &u, t, &mut ea).unwrap();
        b.evaluate(&y, &yd, &u, t, &mut eb).unwrap();
        let tag = |q: &str| format!("{what}: {q}");
        assert_close(
            &tag("M"),
            state,
            ea.mass_matrix.as_slice(),
            eb.mass_matrix.as_slice(),
        );
        assert_close(&tag("k"), state, ea.k.as_slice(), eb.k.as_slice());
        assert_close(&tag("q"), state, ea.q.as_slice(), eb.q.as_slice());
        a.outputs_at(&y, &yd, &ydd, &u, t, &mut oa).unwrap();
        b.outputs_at(&y, &yd, &ydd, &u, t, &mut ob).unwrap();
        assert_close(&tag("outputs"), state, &oa, &ob);
        a.residual_jacobians(&y, &yd, &ydd, &u, t, &mut ja).unwrap();
        b.residual_jacobians(&y, &yd, &ydd, &u, t, &mut jb).unwrap();
        assert_close(
            &tag("dr/dy"),
            state,
            ja.d_coordinates.as_slice(),
            jb.d_coordinates.as_slice(),
        );
        assert_close(
            &tag("dr/dyd"),
            state,
            ja.d_velocities.as_slice(),
            jb.d_velocities.as_slice(),
        );
        assert_close(
            &tag("dr/du"),
            state,
            ja.d_inputs.as_slice(),
            jb.d_inputs.as_slice(),
        );
        // The ground 0.8 m below u_g.
        ground += usize::from(u[0] - 0.8 + 0.5 * y[1].cos() > 0.0);
        // The bump stop: the tip more than `gap` = 0.55 m below the anchor at h + A sin(w t).
        let penetration = 0.1 + 0.05 * (4.0 * t).sin() - 0.55 + 0.5 * y[1].cos();
        contact += usize::from(penetration > 0.0);
    }
    (contact, ground)
}

#[test]
fn generated_named_quantities_equal_the_hand_written_laws() {
    let (contact, ground) = same_equations(
        "generated",
        &named::AgreeKinematicForceLawsModel::new(),
        &by_hand::AgreeKinematicForceLawsByHandModel::new(),
        21,
    );
    // Both sides of the bump stop's kink are held.
    assert!(contact > 100 && contact < STATES - 100, "{contact}");
    assert!(ground > 100 && ground < STATES - 100, "{ground}");
}

#[test]
fn generic_named_quantities_equal_the_hand_written_laws() {
    same_equations(
        "generic",
        &generic("specs/kinematic_force_laws.toml"),
        &generic("specs/kinematic_force_laws_by_hand.toml"),
        22,
    );
}

#[test]
fn symbolic_jacobians_of_named_quantities_equal_the_hand_written_laws() {
    same_equations(
        "symbolic Jacobians",
        &symbolic::NamedSymbolicModel::new(),
        &generic("specs/kinematic_force_laws_by_hand.toml"),
        23,
    );
}

/// The laws really act: without them (every law's constant zero) `q^b` is gravity alone, and
/// it differs from the model's at a state where the spring is stretched and the stop touches.
#[test]
fn the_laws_contribute() {
    let mut model = generic("specs/kinematic_force_laws.toml");
    let dims = model.dimensions();
    let (y, yd, u, t) = ([0.05, 0.1], [0.3, -0.4], [0.4, 0.1, 0.0], 0.2);
    let mut with = Evaluation::new(dims);
    model.evaluate(&y, &yd, &u, t, &mut with).unwrap();
    for p in [
        "k1", "k3", "d", "k_b", "d_b", "c_x", "k_c3", "d_c", "k_r3", "d_r", "k_g", "d_g",
    ] {
        model.set_parameter(p, 0.0).unwrap();
    }
    let mut without = Evaluation::new(dims);
    model.evaluate(&y, &yd, &u, t, &mut without).unwrap();
    let difference = (with.q.iter().zip(without.q.iter()))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(difference > 1.0, "{difference}");
}

/// A named-quantity spec and its hand-written twin (both as text) give the same `M^b`, `k^b`,
/// `q^b` and residual Jacobians in the generic solver, and the same `k^b`, `q^b` in the
/// symbolic derivation (evaluated in process) at seeded states.
fn twins_agree(named: &str, by_hand: &str, seed: u64) {
    let parse =
        |text: &str| mbs_spec::parse_str(text, "twin.toml").unwrap_or_else(|d| panic!("{d}"));
    let (named, by_hand) = (parse(named), parse(by_hand));
    let (ga, gb) = (
        GenericModel::new(&named).unwrap(),
        GenericModel::new(&by_hand).unwrap(),
    );
    let derive = |m: &mbs_spec::Model| mbs_codegen::eom::Equations::derive(m).unwrap();
    let (sa, sb) = (derive(&named), derive(&by_hand));
    let literal = |m: &mbs_spec::Model| {
        mbs_codegen::eom::parameter_values(m, &|i| match &m.parameters[i].definition {
            mbs_spec::ParameterDefinition::Literal(v) => *v,
            mbs_spec::ParameterDefinition::Derived(_) => f64::NAN,
        })
    };
    let dims = ga.dimensions();
    let n = dims.open_coordinates;
    let mut reference = vec![0.0; n];
    ga.reference_coordinates(&mut reference).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut ea, mut eb) = (Evaluation::new(dims), Evaluation::new(dims));
    let (mut ja, mut jb) = (ResidualJacobians::new(dims), ResidualJacobians::new(dims));
    for state in 0..200 {
        let y: Vec<f64> = (reference.iter())
            .map(|r| r + rng.random_range(-0.5..0.5))
            .collect();
        let yd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ydd: Vec<f64> = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
        ga.evaluate(&y, &yd, &[], 0.0, &mut ea).unwrap();
        gb.evaluate(&y, &yd, &[], 0.0, &mut eb).unwrap();
        assert_close(
            "generic M",
            state,
            ea.mass_matrix.as_slice(),
            eb.mass_matrix.as_slice(),
        );
        assert_close("generic k", state, ea.k.as_slice(), eb.k.as_slice());
        assert_close("generic q", state, ea.q.as_slice(), eb.q.as_slice());
        ga.residual_jacobians(&y, &yd, &ydd, &[], 0.0, &mut ja)
            .unwrap();
        gb.residual_jacobians(&y, &yd, &ydd, &[], 0.0, &mut jb)
            .unwrap();
        assert_close(
            "generic dr/dy",
            state,
            ja.d_coordinates.as_slice(),
            jb.d_coordinates.as_slice(),
        );
        assert_close(
            "generic dr/dyd",
            state,
            ja.d_velocities.as_slice(),
            jb.d_velocities.as_slice(),
        );
        for (equations, model) in [(&sa, &named), (&sb, &by_hand)] {
            let at = mbs_codegen::eom::State {
                parameters: literal(model),
                y: y.clone(),
                yd: yd.clone(),
                ydd: ydd.clone(),
                u: Vec::new(),
                t: 0.0,
            };
            let q = equations.evaluate(&equations.q, &at);
            let k = equations.evaluate(&equations.k, &at);
            assert_close("symbolic q", state, &q, eb.q.as_slice());
            assert_close("symbolic k", state, &k, eb.k.as_slice());
        }
    }
}

/// An x–y model: `position_y`/`velocity_y` are the spec's (up) axis, a rotational coupling's
/// deflection is the counter-clockwise angle, a point-to-point one the stretch.
#[test]
fn an_xy_model_reads_its_own_axes_and_angles() {
    let base = r#"
[model]
name = "xy_laws"
dimension = "planar"
plane = "xy"
gravity = [0, -9.81]
[parameters]
k3 = 20.0
d = 0.5
kb = 100.0
[[coordinates]]
name = "s"
kind = "translational"
[[coordinates]]
name = "theta"
kind = "rotational"
reference = 0.2
[[frames]]
name = "carrier"
translation = [0, "s"]
[[frames]]
name = "arm"
parent = "carrier"
rotations = [{ axis = "z", angle = "theta" }]
[[bodies]]
name = "carrier"
frame = "carrier"
mass = 1
inertia = 0
[[bodies]]
name = "arm"
frame = "arm"
mass = 1
inertia = 0.1
cog = [0.25, 0]
[[points]]
name = "origin"
frame = "world"
[[points]]
name = "tip"
frame = "arm"
position = [0.5, 0]
[[couplings]]
type = "rotational"
name = "r"
a = "carrier"
b = "arm"
stiffness = 1
[[couplings]]
type = "point_to_point"
name = "sp"
a = "origin"
b = "tip"
stiffness = 0
free_length = 0.2
[[loads]]
type = "torque"
name = "hinge"
frame = "arm"
reaction = "carrier"
components = "TORQUE"
[[loads]]
type = "force"
name = "stop"
at = "tip"
components = ["STRETCH", "STOP"]
"#;
    let twin = |torque: &str, stretch: &str, stop: &str| {
        base.replace("TORQUE", torque)
            .replace("STRETCH", stretch)
            .replace("STOP", stop)
    };
    let named = twin(
        "-k3 * deflection(r)^3 - d * deflection_rate(r)",
        "-k3 * deflection(sp) * position_x(tip)",
        "kb * max(0, 0.1 - position_y(tip)) - d * velocity_y(tip)",
    );
    let by_hand = twin(
        "-k3 * theta^3 - d * der(theta)",
        "-k3 * (sqrt((0.5 * cos(theta))^2 + (s + 0.5 * sin(theta))^2) - 0.2) * 0.5 * cos(theta)",
        "kb * max(0, 0.1 - (s + 0.5 * sin(theta))) - d * (der(s) + 0.5 * cos(theta) * der(theta))",
    );
    twins_agree(&named, &by_hand, 31);
}

/// A spatial model: all three components, through two turns of one frame.
#[test]
fn a_spatial_model_reads_all_three_components() {
    let base = r#"
[model]
name = "spatial_laws"
dimension = "spatial"
gravity = [0, 0, -9.81]
[parameters]
k = 30.0
d = 0.7
kb = 200.0
[[coordinates]]
name = "al"
kind = "rotational"
reference = 0.2
[[coordinates]]
name = "ga"
kind = "rotational"
reference = 0.3
[[frames]]
name = "arm"
rotations = [{ axis = "x", angle = "al" }, { axis = "z", angle = "ga" }]
[[bodies]]
name = "arm"
frame = "arm"
mass = 1
inertia = [0.01, 0.02, 0.025, 0, 0, 0]
cog = [0.25, 0, 0]
[[points]]
name = "tip"
frame = "arm"
position = [0.5, 0, 0]
[[couplings]]
type = "coordinate"
name = "c"
coordinate = "al"
stiffness = 1
free_value = 0.1
[[loads]]
type = "force"
name = "law"
at = "tip"
components = ["FX", "FY", "FZ"]
"#;
    let twin =
        |fx: &str, fy: &str, fz: &str| base.replace("FX", fx).replace("FY", fy).replace("FZ", fz);
    let named = twin(
        "-k * position_x(tip) * deflection(c)^2",
        "-d * velocity_y(tip) - k * deflection_rate(c)",
        "kb * max(0, position_z(tip) - 0.05) - d * velocity_z(tip) * velocity_x(tip)",
    );
    // tip = R_x(al) R_z(ga) [0.5, 0, 0] = 0.5 [cos ga, sin ga cos al, sin ga sin al].
    let by_hand = twin(
        "-k * 0.5 * cos(ga) * (al - 0.1)^2",
        "-d * 0.5 * (cos(ga) * der(ga) * cos(al) - sin(ga) * sin(al) * der(al)) - k * der(al)",
        "kb * max(0, 0.5 * sin(ga) * sin(al) - 0.05) \
         - d * 0.5 * (cos(ga) * der(ga) * sin(al) + sin(ga) * cos(al) * der(al)) \
         * (-0.5 * sin(ga) * der(ga))",
    );
    twins_agree(&named, &by_hand, 32);
}

/// A model built in code (not through validation) whose load reads the deflection of a
/// spatial bushing, which has one per axis: both models refuse it with an error naming the
/// coupling, neither panics.
#[test]
fn a_spatial_bushings_deflection_is_an_error_not_a_panic() {
    let text = r#"
[model]
name = "bushed"
dimension = "spatial"
gravity = [0, 0, -9.81]
[[coordinates]]
name = "z"
kind = "translational"
[[frames]]
name = "f"
translation = [0, 0, "z"]
[[bodies]]
name = "b"
frame = "f"
mass = 1
inertia = [0.1, 0.1, 0.1, 0, 0, 0]
[[points]]
name = "c"
frame = "f"
[[couplings]]
type = "bushing"
name = "mount"
a = "world"
b = "f"
translational_stiffness = [1, 1, 1]
[[loads]]
type = "force"
name = "law"
at = "c"
components = [0, 0, "-z"]
"#;
    let mut model = mbs_spec::parse_str(text, "bushed.toml").unwrap();
    let mbs_spec::Load::Force { components, .. } = &mut model.loads[0] else {
        panic!("a force")
    };
    components[2] = mbs_spec::Expr::Symbol(mbs_spec::Symbol::Kinematic(
        mbs_spec::Kinematic::Deflection(mbs_spec::CouplingId(0)),
    ));
    let generic = GenericModel::new(&model).unwrap_err().to_string();
    assert!(generic.contains("mount"), "{generic}");
    let derived = mbs_codegen::eom::Equations::derive(&model)
        .unwrap_err()
        .to_string();
    assert!(derived.contains("mount"), "{derived}");
}

/// Both formulations of the derivation substitute the quantities (the projection's loads and
/// the recursive one's subtree wrenches): `k^b`, `q^b` of each, evaluated in process, equal the
/// generic solver's.
#[test]
fn both_formulations_substitute_the_quantities() {
    use mbs_codegen::eom::{Equations, Formulation, State, parameter_values};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/kinematic_force_laws.toml");
    let model = mbs_spec::load(&path).unwrap();
    let generic = GenericModel::new(&model).unwrap();
    let parameters = parameter_values(&model, &|i| match &model.parameters[i].definition {
        mbs_spec::ParameterDefinition::Literal(v) => *v,
        mbs_spec::ParameterDefinition::Derived(_) => f64::NAN,
    });
    let mut evaluation = Evaluation::new(generic.dimensions());
    for formulation in [Formulation::Projection, Formulation::Recursive] {
        let equations = Equations::derive_in(&model, None, Some(formulation)).unwrap();
        assert_eq!(equations.formulation, formulation);
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for state in 0..200 {
            let y = vec![
                rng.random_range(-0.5..0.5),
                0.3 + rng.random_range(-0.5..0.5),
            ];
            let yd = vec![rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
            let u = vec![
                rng.random_range(-0.5..0.5),
                rng.random_range(-2.0..2.0),
                rng.random_range(-10.0..10.0),
            ];
            let t = rng.random_range(0.0..10.0);
            generic.evaluate(&y, &yd, &u, t, &mut evaluation).unwrap();
            let at = State {
                parameters: parameters.clone(),
                y,
                yd,
                ydd: vec![0.0; 2],
                u,
                t,
            };
            let name = formulation.name();
            let q = equations.evaluate(&equations.q, &at);
            let k = equations.evaluate(&equations.k, &at);
            assert_close(&format!("{name} q"), state, &q, evaluation.q.as_slice());
            assert_close(&format!("{name} k"), state, &k, evaluation.k.as_slice());
        }
    }
}
