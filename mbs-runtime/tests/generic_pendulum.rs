//! Planar double pendulum in relative angles against its closed-form equations of motion,
//! plus names, parameters (literal and derived) and outputs.

mod generic_support;

use generic_support::*;
use mbs_runtime::{ModelError, ModelNames, Multibody};
use mbs_spec::{Axis, CoordinateKind, Dimension, FrameId, Output, Quantity};

const G: f64 = 9.81;
const M1: f64 = 2.0;
const M2: f64 = 1.5;
const I1: f64 = 0.3;
const I2: f64 = 0.2;
const C2: f64 = 0.35;
const L2: f64 = 0.9;

/// Link 1 (length `l1`, a parameter; CoG at `l1/2`, a derived parameter) turns by θ1 about the
/// world y axis, link 2 by θ2 relative to link 1 at distance `l1`. The links point along their
/// frame's +x, so `r = l [cos θ, −sin θ]` in (x, z).
fn double_pendulum() -> Builder {
    let mut b = Builder::new(Dimension::Planar);
    let l1 = b.literal("l1", 1.2);
    let c1 = b.derived("c1", div(par(l1), num(2.0)), 0.6);
    b.coordinate("theta1", CoordinateKind::Rotational, true);
    b.coordinate("theta2", CoordinateKind::Rotational, true);
    let link1 = b.frame("link1", FrameId::WORLD, zero3(), vec![(Axis::Y, y(0))]);
    let link2 = b.frame(
        "link2",
        link1,
        [par(l1), num(0.0), num(0.0)],
        vec![(Axis::Y, y(1))],
    );
    b.body_expr(
        "body1",
        link1,
        num(M1),
        [par(c1), num(0.0), num(0.0)],
        [0.0, I1, 0.0, 0.0, 0.0, 0.0].map(num),
    );
    b.body(
        "body2",
        link2,
        M2,
        [C2, 0.0, 0.0],
        [0.0, I2, 0.0, 0.0, 0.0, 0.0],
    );
    let tip = b.point("tip", link2, v3([L2, 0.0, 0.0]));
    for (name, quantity) in [
        ("p_tip", Quantity::Position),
        ("v_tip", Quantity::Velocity),
        ("a_tip", Quantity::Acceleration),
    ] {
        b.model.outputs.push(Output {
            name: name.into(),
            point: tip,
            quantity,
        });
    }
    b
}

/// The textbook double pendulum (Lagrange), written out by hand.
fn closed_form(l1: f64, c1: f64, th: [f64; 2], om: [f64; 2]) -> ([f64; 4], [f64; 2], [f64; 2]) {
    let (s2, c2) = th[1].sin_cos();
    let m11 = I1 + I2 + M1 * c1 * c1 + M2 * (l1 * l1 + C2 * C2 + 2.0 * l1 * C2 * c2);
    let m12 = I2 + M2 * (C2 * C2 + l1 * C2 * c2);
    let m22 = I2 + M2 * C2 * C2;
    let h = M2 * l1 * C2 * s2;
    let k = [-h * om[1] * (2.0 * om[0] + om[1]), h * om[0] * om[0]];
    let phi = th[0] + th[1];
    let q = [
        M1 * G * c1 * th[0].cos() + M2 * G * (l1 * th[0].cos() + C2 * phi.cos()),
        M2 * G * C2 * phi.cos(),
    ];
    ([m11, m12, m12, m22], k, q)
}

#[test]
fn mass_matrix_velocity_terms_and_gravity_match_closed_form() {
    let model = double_pendulum().build();
    let mut rng = Rng(1);
    for _ in 0..50 {
        let th = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let om = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
        let e = evaluate(&model, &th, &om, &[], 0.0);
        let (m, k, q) = closed_form(1.2, 0.6, th, om);
        // Sums of a few O(1) products: a few ulps.
        assert_close("M", e.mass_matrix.as_slice(), &m, 1e-14);
        assert_close("k", e.k.as_slice(), &k, 1e-13);
        assert_close("q", e.q.as_slice(), &q, 1e-14);
        assert!(e.c.is_empty() && e.gamma.is_empty());
    }
}

#[test]
fn derived_parameter_follows_its_literal() {
    let mut model = double_pendulum().build();
    assert_eq!(model.parameter("l1"), Some(1.2));
    assert_eq!(model.parameter("c1"), Some(0.6));
    model.set_parameter("l1", 2.0).unwrap();
    assert_eq!(model.parameter("c1"), Some(1.0));
    let (th, om) = ([0.4, -1.1], [0.7, 2.0]);
    let e = evaluate(&model, &th, &om, &[], 0.0);
    let (m, k, q) = closed_form(2.0, 1.0, th, om);
    assert_close("M", e.mass_matrix.as_slice(), &m, 1e-14);
    assert_close("k", e.k.as_slice(), &k, 1e-13);
    assert_close("q", e.q.as_slice(), &q, 1e-14);
    assert_eq!(
        model.set_parameter("c1", 3.0),
        Err(ModelError::DerivedParameter { name: "c1".into() })
    );
    assert_eq!(
        model.set_parameter("nope", 3.0),
        Err(ModelError::UnknownParameter {
            name: "nope".into()
        })
    );
    assert_eq!(model.parameter("nope"), None);
}

#[test]
fn tip_outputs_match_hand_kinematics() {
    let model = double_pendulum().build();
    let (th, om, al): ([f64; 2], [f64; 2], [f64; 2]) = ([0.3, 0.8], [1.3, -0.6], [2.5, 4.0]);
    let mut out = vec![0.0; 6];
    model.outputs(&th, &om, &al, &mut out).unwrap();
    let (l1, phi, dphi, ddphi) = (1.2, th[0] + th[1], om[0] + om[1], al[0] + al[1]);
    let (s1, c1, s, c) = (th[0].sin(), th[0].cos(), phi.sin(), phi.cos());
    let want = [
        l1 * c1 + L2 * c,
        -l1 * s1 - L2 * s,
        -l1 * s1 * om[0] - L2 * s * dphi,
        -l1 * c1 * om[0] - L2 * c * dphi,
        -l1 * (s1 * al[0] + c1 * om[0] * om[0]) - L2 * (s * ddphi + c * dphi * dphi),
        -l1 * (c1 * al[0] - s1 * om[0] * om[0]) - L2 * (c * ddphi - s * dphi * dphi),
    ];
    assert_close("outputs", &out, &want, 1e-14);
}

#[test]
fn names_dimensions_and_length_errors() {
    let model = double_pendulum().build();
    let d = model.dimensions();
    assert_eq!(
        (
            d.open_coordinates,
            d.minimal_coordinates,
            d.constraints,
            d.inputs,
            d.outputs
        ),
        (2, 2, 0, 0, 6)
    );
    let names: Vec<&str> = (0..6).map(|i| model.output_name(i)).collect();
    assert_eq!(
        names,
        [
            "p_tip_x", "p_tip_z", "v_tip_x", "v_tip_z", "a_tip_x", "a_tip_z"
        ]
    );
    assert_eq!(model.coordinate_name(1), "theta2");
    assert_eq!(model.parameter_count(), 2);
    assert_eq!(model.parameter_name(1), "c1");
    assert!(model.is_minimal(0));
    let mut e = mbs_runtime::Evaluation::new(d);
    assert_eq!(
        model.evaluate(&[0.0], &[0.0, 0.0], &[], 0.0, &mut e),
        Err(ModelError::Dimension {
            argument: "y",
            expected: 2,
            actual: 1
        })
    );
    let mut y = [9.0; 2];
    model.reference_coordinates(&mut y).unwrap();
    assert_eq!(y, [0.0, 0.0]);
}

#[test]
fn invalid_models_are_errors_not_panics() {
    let mut b = double_pendulum();
    b.model.bodies[0].mass = y(0);
    assert!(matches!(
        mbs_runtime::generic::GenericModel::new(&b.model),
        Err(mbs_runtime::generic::GenericError::UnexpectedSymbol { .. })
    ));
    let mut b = double_pendulum();
    b.model.frames[2].parent = Some(FrameId(5));
    assert!(mbs_runtime::generic::GenericModel::new(&b.model).is_err());
    let mut b = double_pendulum();
    b.model.frames[1].rotations[0].axis = Axis::X;
    assert!(matches!(
        mbs_runtime::generic::GenericModel::new(&b.model),
        Err(mbs_runtime::generic::GenericError::PlanarRotation { .. })
    ));
}
