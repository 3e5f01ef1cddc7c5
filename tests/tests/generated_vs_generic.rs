//! Issue 6's oracle check: for every spec in the repository, the generated model (emitted by
//! `mbs_codegen::Builder` in `build.rs`) and the generic solver (`GenericModel`, numeric
//! kinematics with forward jets, no shared derivation code) agree on `M^b`, `k^b`, `q^b`, `c`,
//! `C`, `γ` and the outputs at 1000 seeded random states each, to 1e-10 relative in the
//! max-norm of each quantity, and on the characteristic length; for closures that move with
//! time also `c(y^b, t)`, `C(y^b, t)` and `c_t` on their own (`c(y^b, u, t)` through the
//! input-taking methods where a motion given by inputs moves them), and the outputs at
//! `(u, t)`.

use mbs_runtime::nalgebra::DMatrix;
use mbs_runtime::{Evaluation, GenericModel, Multibody};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

macro_rules! generated {
    ($module:ident, $file:literal) => {
        #[allow(dead_code)]
        mod $module {
            include!(concat!(env!("OUT_DIR"), "/", $file));
        }
    };
}

generated!(pts2d, "agree_pts2d.rs");
generated!(pts2d_frames, "agree_pts2d_frames.rs");
generated!(double_pendulum, "agree_double_pendulum.rs");
generated!(slider_crank, "agree_slider_crank.rs");
generated!(spatial_double_pendulum, "agree_spatial_double_pendulum.rs");
generated!(spring_mass, "agree_spring_mass.rs");
generated!(spatial_bushings, "agree_spatial_bushings.rs");
generated!(distance_pendulum, "agree_distance_pendulum.rs");
generated!(spatial_joints, "agree_spatial_joints.rs");
generated!(force_laws, "agree_force_laws.rs");
generated!(prescribed_motion, "agree_prescribed_motion.rs");
generated!(periodic_rail, "agree_periodic_rail.rs");
generated!(driven_slider_crank, "agree_driven_slider_crank.rs");
generated!(driven_guides, "agree_driven_guides.rs");
generated!(
    input_driven_slider_crank,
    "agree_input_driven_slider_crank.rs"
);
generated!(combined_features, "agree_combined_features.rs");
generated!(kinematic_force_laws, "agree_kinematic_force_laws.rs");
generated!(
    kinematic_force_laws_by_hand,
    "agree_kinematic_force_laws_by_hand.rs"
);

const STATES: usize = 1000;

fn generic(spec: &str) -> GenericModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
    let model = mbs_spec::load(&path).unwrap_or_else(|d| panic!("{spec}: {d}"));
    GenericModel::new(&model).unwrap()
}

/// `max |a − b| ≤ 1e-10 · max(max |a|, 1e-300)`: relative in the max-norm of the quantity
/// (entries of one quantity span several orders of magnitude, e.g. 1e6 N/m stiffnesses beside
/// lever arms of 0.1 m, so an entry-wise relative test would measure rounding of the small
/// entries against nothing).
fn assert_close(spec: &str, what: &str, state: usize, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{spec}: {what} lengths");
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    let error = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        error <= 1e-10 * scale.max(1e-300),
        "{spec}, state {state}: {what} differs by {error:e} (scale {scale:e})\n generated {a:?}\n generic   {b:?}"
    );
}

fn matrix(m: &DMatrix<f64>) -> &[f64] {
    m.as_slice()
}

/// Random states around the reference configuration: coordinates within ±0.5 (m or rad) of
/// it, velocities ±2, accelerations ±10, inputs ±1e3, t in [0, 10).
fn agree(spec: &str, generated: &dyn Multibody, seed: u64) {
    let generic = generic(spec);
    let dims = generated.dimensions();
    assert_eq!(dims, generic.dimensions(), "{spec}: dimensions");
    let (n, nu, no) = (dims.open_coordinates, dims.inputs, dims.outputs);
    let mut reference = vec![0.0; n];
    generated.reference_coordinates(&mut reference).unwrap();
    assert_close(
        spec,
        "characteristic length",
        0,
        &[generated.characteristic_length()],
        &[generic.characteristic_length()],
    );
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut a, mut b) = (Evaluation::new(dims), Evaluation::new(dims));
    let (mut out_a, mut out_b) = (vec![0.0; no], vec![0.0; no]);
    for state in 0..STATES {
        let y: Vec<f64> = reference
            .iter()
            .map(|r| r + rng.random_range(-0.5..0.5))
            .collect();
        let yd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ydd: Vec<f64> = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
        let u: Vec<f64> = (0..nu).map(|_| rng.random_range(-1e3..1e3)).collect();
        let t = rng.random_range(0.0..10.0);
        generated.evaluate(&y, &yd, &u, t, &mut a).unwrap();
        generic.evaluate(&y, &yd, &u, t, &mut b).unwrap();
        assert_close(
            spec,
            "M",
            state,
            matrix(&a.mass_matrix),
            matrix(&b.mass_matrix),
        );
        assert_close(spec, "k", state, a.k.as_slice(), b.k.as_slice());
        assert_close(spec, "q", state, a.q.as_slice(), b.q.as_slice());
        assert_close(spec, "c", state, a.c.as_slice(), b.c.as_slice());
        assert_close(
            spec,
            "C",
            state,
            matrix(&a.closing_jacobian),
            matrix(&b.closing_jacobian),
        );
        assert_close(spec, "gamma", state, a.gamma.as_slice(), b.gamma.as_slice());
        generated
            .outputs_at(&y, &yd, &ydd, &u, t, &mut out_a)
            .unwrap();
        generic
            .outputs_at(&y, &yd, &ydd, &u, t, &mut out_b)
            .unwrap();
        assert_close(spec, "outputs", state, &out_a, &out_b);
        assert_eq!(
            generated.closures_depend_on_time(),
            generic.closures_depend_on_time(),
            "{spec}: closures_depend_on_time"
        );
        assert_eq!(
            generated.closures_depend_on_inputs(),
            generic.closures_depend_on_inputs(),
            "{spec}: closures_depend_on_inputs"
        );
        if generated.closures_depend_on_time() {
            // Closures that inputs move through the input-taking methods, the others through
            // the time-only ones.
            let by_inputs = generated.closures_depend_on_inputs();
            let conditions = |model: &dyn Multibody, c: &mut [f64]| {
                if by_inputs {
                    model.closing_conditions_with_inputs(&y, &u, t, c)
                } else {
                    model.closing_conditions_at(&y, t, c)
                }
                .unwrap()
            };
            let jacobian = |model: &dyn Multibody, cj: &mut DMatrix<f64>| {
                if by_inputs {
                    model.closing_jacobian_with_inputs(&y, &u, t, cj)
                } else {
                    model.closing_jacobian_at(&y, t, cj)
                }
                .unwrap()
            };
            let rate = |model: &dyn Multibody, c_t: &mut [f64]| {
                if by_inputs {
                    model.closing_rate_with_inputs(&y, &u, t, c_t)
                } else {
                    model.closing_rate(&y, t, c_t)
                }
                .unwrap()
            };
            let (mut c_a, mut c_b) = (vec![0.0; dims.constraints], vec![0.0; dims.constraints]);
            conditions(generated, &mut c_a);
            conditions(&generic, &mut c_b);
            assert_close(spec, "c(y, t)", state, &c_a, a.c.as_slice());
            assert_close(spec, "c(y, t) generic", state, &c_b, b.c.as_slice());
            let mut cj = DMatrix::zeros(dims.constraints, n);
            jacobian(generated, &mut cj);
            assert_close(
                spec,
                "C(y, t)",
                state,
                matrix(&cj),
                matrix(&a.closing_jacobian),
            );
            jacobian(&generic, &mut cj);
            assert_close(
                spec,
                "C(y, t) generic",
                state,
                matrix(&cj),
                matrix(&b.closing_jacobian),
            );
            rate(generated, &mut c_a);
            rate(&generic, &mut c_b);
            assert_close(spec, "c_t", state, &c_a, &c_b);
        }
    }
}

#[test]
fn pts2d_agrees() {
    agree(
        "../pts-model/specs/pts2d.toml",
        &pts2d::AgreePts2dModel::new(),
        1,
    );
}

#[test]
fn pts2d_with_explicit_frames_agrees() {
    agree(
        "specs/pts2d_frames.toml",
        &pts2d_frames::AgreePts2dFramesModel::new(),
        2,
    );
}

#[test]
fn double_pendulum_agrees() {
    agree(
        "specs/double_pendulum.toml",
        &double_pendulum::AgreeDoublePendulumModel::new(),
        3,
    );
}

#[test]
fn slider_crank_agrees() {
    agree(
        "specs/slider_crank.toml",
        &slider_crank::AgreeSliderCrankModel::new(),
        4,
    );
}

#[test]
fn spatial_double_pendulum_agrees() {
    agree(
        "specs/spatial_double_pendulum.toml",
        &spatial_double_pendulum::AgreeSpatialDoublePendulumModel::new(),
        5,
    );
}

#[test]
fn spring_mass_agrees() {
    agree(
        "specs/spring_mass.toml",
        &spring_mass::AgreeSpringMassModel::new(),
        6,
    );
}

/// Rotating-axes bushing, spatial rotational spring, follower force with a reaction, torque in
/// another frame's axes with a reaction, and a spatial rotation closure.
#[test]
fn spatial_bushings_agree() {
    agree(
        "specs/spatial_bushings.toml",
        &spatial_bushings::AgreeSpatialBushingsModel::new(),
        7,
    );
}

/// A point mass kept at a distance from a pivot (translation joint, distance closure).
#[test]
fn distance_pendulum_agrees() {
    agree(
        "specs/distance_pendulum.toml",
        &distance_pendulum::AgreeDistancePendulumModel::new(),
        8,
    );
}

/// Spherical, universal, cylindrical and translation joints; a distance closure and a point
/// closure along one axis of a moving frame.
#[test]
fn spatial_joints_agree() {
    agree(
        "specs/spatial_joints.toml",
        &spatial_joints::AgreeSpatialJointsModel::new(),
        9,
    );
}

/// Force laws of the state (loads in coordinates and `der(...)` velocities, with `min`, `max`,
/// `abs`, `sign`, `smoothstep`): the equations, and also the residual Jacobians, which here
/// carry the laws' derivatives (symbolic in the generated code, dual numbers in the generic
/// solver). Random states never sit on a kink (a set of measure zero), where the two
/// conventions agree anyway (the mean of the one-sided derivatives).
#[test]
fn force_laws_agree_with_their_jacobians() {
    let spec = "specs/force_laws.toml";
    let generated = force_laws::AgreeForceLawsModel::new();
    agree(spec, &generated, 8);
    let generic = generic(spec);
    let dims = generated.dimensions();
    let (n, nu) = (dims.open_coordinates, dims.inputs);
    let mut reference = vec![0.0; n];
    generated.reference_coordinates(&mut reference).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut a = mbs_runtime::ResidualJacobians::new(dims);
    let mut b = mbs_runtime::ResidualJacobians::new(dims);
    // Inputs: road heights within ±0.5 m of the wheel (so the tyre is in contact about half the
    // time) and drive targets within ±0.5 rad (so the torque saturates part of the time).
    for state in 0..STATES {
        let y: Vec<f64> = reference
            .iter()
            .map(|r| r + rng.random_range(-0.5..0.5))
            .collect();
        let yd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ydd: Vec<f64> = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
        let u: Vec<f64> = (0..nu)
            .map(|_| reference[1] + rng.random_range(-0.5..0.5))
            .collect();
        let t = rng.random_range(0.0..10.0);
        generated
            .residual_jacobians(&y, &yd, &ydd, &u, t, &mut a)
            .unwrap();
        generic
            .residual_jacobians(&y, &yd, &ydd, &u, t, &mut b)
            .unwrap();
        assert_close(
            spec,
            "dr/dy",
            state,
            a.d_coordinates.as_slice(),
            b.d_coordinates.as_slice(),
        );
        assert_close(
            spec,
            "dr/dyd",
            state,
            a.d_velocities.as_slice(),
            b.d_velocities.as_slice(),
        );
        assert_close(
            spec,
            "dr/du",
            state,
            a.d_inputs.as_slice(),
            b.d_inputs.as_slice(),
        );
    }
}

/// Prescribed coordinates (a base moving as `A sin(2π f t)`, a turntable at
/// `Ω t + B sin(3 t)`, a road given by inputs with its derivatives): the motion's terms are
/// derived symbolically (`diff` by `t`) in the generated code and by jets along `t` in the
/// generic solver, so this compares two derivations of `M_fp ÿ_p`, the velocity products with
/// `ẏ_p` and the damper rates; the residual Jacobians too (`∂r/∂u` through the road input).
#[test]
fn prescribed_motion_agrees_with_its_jacobians() {
    let spec = "specs/prescribed_motion.toml";
    let generated = prescribed_motion::AgreePrescribedMotionModel::new();
    agree(spec, &generated, 10);
    jacobians_agree(spec, &generated, 11, 1.0);
}

/// `floor` and `mod` (a jointed rail in the kinematics, a sawtooth spring and a time
/// staircase in a load): the equations and the residual Jacobians. The random travel
/// `x ∈ reference ± 0.5 m` is widened to ±40 m here so that the states cross many joints
/// (eight rail pieces each way); a state exactly on a jump has probability zero.
#[test]
fn periodic_functions_agree_with_their_jacobians() {
    let spec = "specs/periodic_rail.toml";
    let generated = periodic_rail::AgreePeriodicRailModel::new();
    agree(spec, &generated, 12);
    let generic = generic(spec);
    let dims = generated.dimensions();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let (mut a, mut b) = (Evaluation::new(dims), Evaluation::new(dims));
    let mut ja = mbs_runtime::ResidualJacobians::new(dims);
    let mut jb = mbs_runtime::ResidualJacobians::new(dims);
    for state in 0..STATES {
        let y = [rng.random_range(-40.0..40.0)];
        let yd = [rng.random_range(-5.0..5.0)];
        let ydd = [rng.random_range(-10.0..10.0)];
        let t = rng.random_range(0.0..10.0);
        generated.evaluate(&y, &yd, &[], t, &mut a).unwrap();
        generic.evaluate(&y, &yd, &[], t, &mut b).unwrap();
        assert_close(
            spec,
            "M",
            state,
            matrix(&a.mass_matrix),
            matrix(&b.mass_matrix),
        );
        assert_close(spec, "k", state, a.k.as_slice(), b.k.as_slice());
        assert_close(spec, "q", state, a.q.as_slice(), b.q.as_slice());
        generated
            .residual_jacobians(&y, &yd, &ydd, &[], t, &mut ja)
            .unwrap();
        generic
            .residual_jacobians(&y, &yd, &ydd, &[], t, &mut jb)
            .unwrap();
        assert_close(
            spec,
            "dr/dy",
            state,
            ja.d_coordinates.as_slice(),
            jb.d_coordinates.as_slice(),
        );
        assert_close(
            spec,
            "dr/dyd",
            state,
            ja.d_velocities.as_slice(),
            jb.d_velocities.as_slice(),
        );
    }
}

/// A slider-crank whose crank angle is prescribed (`φ = ω t + B sin(ν t)`): the closure
/// moves with time, so `c`, `C`, `γ` (with the time terms), `c_t` and the outputs on the crank
/// are compared at `t` (the generated `c_t = Σ ∂c/∂y_p ẏ_p` symbolically, the generic one from
/// the point velocities at `ẏ^b = 0`).
#[test]
fn driven_slider_crank_agrees() {
    let generated = driven_slider_crank::AgreeDrivenSliderCrankModel::new();
    assert!(generated.closures_depend_on_time());
    assert!(generated.outputs_depend_on_time());
    agree("specs/driven_slider_crank.toml", &generated, 12);
}

/// A rotation closure and a point closure along the axes of a frame that a prescribed
/// coordinate turns (`specs/driven_guides.toml`): their `γ` and `c_t` are differentiated
/// symbolically along the prescribed chain in the generated code, and come from the frames'
/// angular velocities and accelerations in the generic solver.
#[test]
fn driven_guides_agree() {
    let generated = driven_guides::AgreeDrivenGuidesModel::new();
    assert!(generated.closures_depend_on_time());
    agree("specs/driven_guides.toml", &generated, 13);
}

/// The slider-crank whose crank angle is given by inputs (`prescribed = "u_phi"` with
/// `prescribed_velocity = "u_phid"`, `prescribed_acceleration = "u_phidd"`): the closure
/// depends on the inputs, so `c(y^b, u, t)`, `C`, `γ` (with the given acceleration) and `c_t`
/// (with the given velocity) are compared at random states and inputs through the
/// input-taking methods.
#[test]
fn input_driven_slider_crank_agrees() {
    let generated = input_driven_slider_crank::AgreeInputDrivenSliderCrankModel::new();
    assert!(generated.closures_depend_on_time());
    assert!(generated.closures_depend_on_inputs());
    agree("specs/input_driven_slider_crank.toml", &generated, 14);
}

/// The residual Jacobians of both models at `STATES` seeded states (coordinates ±0.5 of the
/// reference, velocities ±2, accelerations ±10, inputs ±`inputs`, t in [0, 10)).
fn jacobians_agree(spec: &str, generated: &dyn Multibody, seed: u64, inputs: f64) {
    let generic = generic(spec);
    let dims = generated.dimensions();
    let (n, nu) = (dims.open_coordinates, dims.inputs);
    let mut reference = vec![0.0; n];
    generated.reference_coordinates(&mut reference).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut a = mbs_runtime::ResidualJacobians::new(dims);
    let mut b = mbs_runtime::ResidualJacobians::new(dims);
    for state in 0..STATES {
        let y: Vec<f64> = reference
            .iter()
            .map(|r| r + rng.random_range(-0.5..0.5))
            .collect();
        let yd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ydd: Vec<f64> = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
        let u: Vec<f64> = (0..nu).map(|_| rng.random_range(-inputs..inputs)).collect();
        let t = rng.random_range(0.0..10.0);
        generated
            .residual_jacobians(&y, &yd, &ydd, &u, t, &mut a)
            .unwrap();
        generic
            .residual_jacobians(&y, &yd, &ydd, &u, t, &mut b)
            .unwrap();
        for (what, ja, jb) in [
            ("dr/dy", &a.d_coordinates, &b.d_coordinates),
            ("dr/dyd", &a.d_velocities, &b.d_velocities),
            ("dr/du", &a.d_inputs, &b.d_inputs),
        ] {
            assert_close(spec, what, state, ja.as_slice(), jb.as_slice());
        }
    }
}

/// Force laws on named kinematic quantities (`deflection(s)`, `deflection_rate(s)` of a
/// point-to-point, a coordinate and a rotational coupling, `position_x/z` and `velocity_x/z`
/// of points, one on a base the prescribed `A sin(w t)` moves): the generated code substitutes
/// the derivation's own `δ`, `δ̇` and point kinematics, the generic solver reads them from its
/// numeric kinematics on the load tape; equations and residual Jacobians agree. So does the
/// twin with every quantity written out by hand.
#[test]
fn kinematic_force_laws_agree_with_their_jacobians() {
    let spec = "specs/kinematic_force_laws.toml";
    let generated = kinematic_force_laws::AgreeKinematicForceLawsModel::new();
    agree(spec, &generated, 12);
    jacobians_agree(spec, &generated, 13, 1e3);
    let spec = "specs/kinematic_force_laws_by_hand.toml";
    let generated = kinematic_force_laws_by_hand::AgreeKinematicForceLawsByHandModel::new();
    agree(spec, &generated, 12);
    jacobians_agree(spec, &generated, 13, 1e3);
}

/// Issue 14's additions in one model (`specs/combined_features.toml`): spherical, universal,
/// cylindrical and translation joints, a distance closure and an axis-restricted point closure,
/// on a table moved by a prescribed motion of `t` and by commanded inputs (so a closure
/// depends on both), with force laws of the state (`max`, `abs`, `sign`, `smoothstep`, `min`,
/// `der`). The equations, closures and outputs at 1000 states (`agree`), then the residual
/// Jacobians (the laws' derivatives, and `∂r/∂u` through the commanded table) at 1000 more.
#[test]
fn combined_features_agree_with_their_jacobians() {
    let spec = "specs/combined_features.toml";
    let generated = combined_features::AgreeCombinedFeaturesModel::new();
    assert!(generated.closures_depend_on_time());
    assert!(generated.closures_depend_on_inputs());
    agree(spec, &generated, 15);
    // The table's commanded position, velocity and acceleration within ±0.5 (m, m/s, m/s²).
    jacobians_agree(spec, &generated, 16, 0.5);
}
