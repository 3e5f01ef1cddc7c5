//! Spatial kinematics and inertia: a body with a full inertia tensor turning about three axes
//! (gyroscopic `ω × I ω` against a hand formula built with nalgebra's rotations), and a
//! two-body spatial chain whose `M^b` reproduces the kinetic energy from finite-differenced
//! positions and whose `k^b` satisfies Lagrange's identity `k = Ṁ ẏ − ½ ∂(ẏᵀ M ẏ)/∂y`.

mod generic_support;

use generic_support::*;
use mbs_runtime::Multibody;
use mbs_runtime::generic::GenericModel;
use mbs_spec::{Axis, CoordinateKind, Dimension, FrameId, Output, Quantity};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

const INERTIA_A: [f64; 6] = [0.9, 1.3, 0.7, 0.12, -0.08, 0.05];
const INERTIA_B: [f64; 6] = [0.2, 0.3, 0.25, -0.03, 0.02, 0.04];

fn tensor(i: [f64; 6]) -> Matrix3<f64> {
    Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2])
}

/// Frame A turns by Z(ψ) X(θ) Y(φ); `cog` is its body's CoG. Optionally a second frame B at
/// `[s, 0.1, 0]` in A turning by X(χ).
fn spinning(cog: [f64; 3], translation: [f64; 3], chain: bool) -> Builder {
    let mut b = Builder::new(Dimension::Spatial);
    for name in ["psi", "theta", "phi"] {
        b.coordinate(name, CoordinateKind::Rotational, true);
    }
    let a = b.frame(
        "a",
        FrameId::WORLD,
        v3(translation),
        vec![(Axis::Z, y(0)), (Axis::X, y(1)), (Axis::Y, y(2))],
    );
    b.body("a", a, 4.0, cog, INERTIA_A);
    let pa = b.point("cog_a", a, v3(cog));
    b.model.outputs.push(Output {
        name: "r_a".into(),
        point: pa,
        quantity: Quantity::Position,
    });
    if chain {
        b.coordinate("s", CoordinateKind::Translational, true);
        b.coordinate("chi", CoordinateKind::Rotational, true);
        let f = b.frame("b", a, [y(3), num(0.1), num(0.0)], vec![(Axis::X, y(4))]);
        b.body("b", f, 1.5, [0.0, 0.3, 0.1], INERTIA_B);
        let pb = b.point("cog_b", f, v3([0.0, 0.3, 0.1]));
        b.model.outputs.push(Output {
            name: "r_b".into(),
            point: pb,
            quantity: Quantity::Position,
        });
    }
    b
}

fn rot(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
}

#[test]
fn gyroscopic_terms_of_a_spinning_body_match_hand_formula() {
    let model = spinning([0.0; 3], [0.0; 3], false).build();
    let mut rng = Rng(3);
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    for _ in 0..20 {
        let q = rng.vector(3, -3.0, 3.0);
        let w = rng.vector(3, -6.0, 6.0);
        let (rz, rx, ry) = (rot(ez, q[0]), rot(ex, q[1]), rot(ey, q[2]));
        let r = rz * rx * ry;
        // World directions of the three joint axes, and ω.
        let u = [ez, rz * ex, rz * rx * ey];
        let omega = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
        let iw = r * tensor(INERTIA_A) * r.transpose();
        // J̇_R ẏ: each axis turns with the rotations before it.
        let alpha = (ez * w[0]).cross(&u[1]) * w[1] + (ez * w[0] + u[1] * w[1]).cross(&u[2]) * w[2];
        let torque = iw * alpha + omega.cross(&(iw * omega));
        let jr = Matrix3::from_columns(&u);
        let m_hand = jr.transpose() * iw * jr;
        let k_hand = jr.transpose() * torque;
        let e = evaluate(&model, &q, &w, &[], 0.0);
        assert_close("M", e.mass_matrix.as_slice(), m_hand.as_slice(), 1e-14);
        assert_close("k", e.k.as_slice(), k_hand.as_slice(), 1e-13);
        // CoG at the fixed origin: no weight acts on the coordinates.
        assert_close("q", e.q.as_slice(), &[0.0; 3], 1e-15);
    }
}

fn mass_matrix(model: &GenericModel, q: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    evaluate(model, q, &vec![0.0; n], &[], 0.0).mass_matrix
}

#[test]
fn chain_mass_matrix_reproduces_kinetic_energy() {
    let model = spinning([0.2, 0.1, -0.05], [0.1, -0.2, 0.3], true).build();
    let mut rng = Rng(9);
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    for _ in 0..10 {
        let q = rng.vector(5, -2.0, 2.0);
        let w = rng.vector(5, -3.0, 3.0);
        let positions = |p: &[f64]| {
            let mut out = vec![0.0; 6];
            model.outputs(p, &[0.0; 5], &[0.0; 5], &mut out).unwrap();
            out
        };
        // CoG velocities by central differences of positions (five-point, h = 1e-5: rounding ~1e-11).
        let v = central(positions, &q, &w, 1e-5);
        let (rz, rx, ry) = (rot(ez, q[0]), rot(ex, q[1]), rot(ey, q[2]));
        let ra = rz * rx * ry;
        let rb = ra * rot(ex, q[4]);
        let omega_a = ez * w[0] + rz * ex * w[1] + rz * rx * ey * w[2];
        let omega_b = omega_a + ra * ex * w[4];
        let ia = ra * tensor(INERTIA_A) * ra.transpose();
        let ib = rb * tensor(INERTIA_B) * rb.transpose();
        let va = Vector3::new(v[0], v[1], v[2]);
        let vb = Vector3::new(v[3], v[4], v[5]);
        let t_hand = 0.5 * (4.0 * va.norm_squared() + 1.5 * vb.norm_squared())
            + 0.5 * (omega_a.dot(&(ia * omega_a)) + omega_b.dot(&(ib * omega_b)));
        let wv = DVector::from_column_slice(&w);
        let t = 0.5 * (wv.transpose() * mass_matrix(&model, &q) * &wv)[0];
        assert!(
            (t - t_hand).abs() <= 1e-8 * t_hand,
            "T = {t}, hand {t_hand}"
        );
    }
}

#[test]
fn chain_velocity_terms_satisfy_lagranges_identity() {
    let mut b = spinning([0.2, 0.1, -0.05], [0.1, -0.2, 0.3], true);
    b.model.gravity = zero3();
    let model = b.build();
    let mut rng = Rng(13);
    for _ in 0..10 {
        let q = rng.vector(5, -2.0, 2.0);
        let w = rng.vector(5, -3.0, 3.0);
        let wv = DVector::from_column_slice(&w);
        let h = 1e-5;
        // Ṁ ẏ by a central difference of M along ẏ.
        let m_dot = (mass_matrix(&model, &shifted(&q, &w, h))
            - mass_matrix(&model, &shifted(&q, &w, -h)))
            / (2.0 * h);
        let mut want = m_dot * &wv;
        for i in 0..5 {
            let d = unit(5, i);
            let dm = (mass_matrix(&model, &shifted(&q, &d, h))
                - mass_matrix(&model, &shifted(&q, &d, -h)))
                / (2.0 * h);
            want[i] -= 0.5 * (wv.transpose() * dm * &wv)[0];
        }
        let e = evaluate(&model, &q, &w, &[], 0.0);
        assert_close("k vs Lagrange", e.k.as_slice(), want.as_slice(), 1e-8);
    }
}
