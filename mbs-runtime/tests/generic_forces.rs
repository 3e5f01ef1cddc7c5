//! Couplings, loads and potential energy: a point-to-point spring-damper and a bushing in
//! rotating axes against hand formulas, loads with reactions against virtual work from
//! finite-differenced positions, and `−∂V/∂y = q − k` at rest.

mod generic_support;

use generic_support::*;
use mbs_runtime::Multibody;
use mbs_spec::{
    Axis, CoordinateKind, Coupling, Dimension, Expr, FrameId, Function, Load, Output, Quantity,
};

const KS: f64 = 350.0;
const DS: f64 = 12.0;
const FREE: f64 = 0.4;
const ARM: f64 = 0.6;
const ANCHOR: [f64; 3] = [0.5, 0.0, 1.0];

/// One free planar body `(x, z, β)` with a spring-damper from the world point `ANCHOR` to its
/// point `[ARM, 0]`; no gravity.
fn sprung_body() -> Builder {
    let mut b = Builder::new(Dimension::Planar);
    b.model.gravity = zero3();
    b.coordinate("x", CoordinateKind::Translational, true);
    b.coordinate("z", CoordinateKind::Translational, true);
    b.coordinate("beta", CoordinateKind::Rotational, true);
    let body = b.frame(
        "body",
        FrameId::WORLD,
        [y(0), num(0.0), y(1)],
        vec![(Axis::Y, y(2))],
    );
    b.body("body", body, 2.0, [0.0; 3], [0.0, 0.5, 0.0, 0.0, 0.0, 0.0]);
    let anchor = b.point("anchor", FrameId::WORLD, v3(ANCHOR));
    let end = b.point("end", body, v3([ARM, 0.0, 0.0]));
    b.model.couplings.push(Coupling::PointToPoint {
        name: "spring".into(),
        a: anchor,
        b: end,
        stiffness: num(KS),
        damping: num(DS),
        free_length: num(FREE),
    });
    b
}

#[test]
fn point_to_point_spring_damper_matches_hand_force() {
    let model = sprung_body().build();
    let mut rng = Rng(21);
    for _ in 0..20 {
        let q = rng.vector(3, -1.5, 1.5);
        let w = rng.vector(3, -2.0, 2.0);
        let (s, c) = q[2].sin_cos();
        let d = [q[0] + ARM * c - ANCHOR[0], q[1] - ARM * s - ANCHOR[2]];
        let len = d[0].hypot(d[1]);
        let e = [d[0] / len, d[1] / len];
        // J_end = [[1, 0, −a sin β], [0, 1, −a cos β]]; gradient of δ = eᵀ J_end.
        let grad = [e[0], e[1], -ARM * (e[0] * s + e[1] * c)];
        let rate: f64 = grad.iter().zip(&w).map(|(g, v)| g * v).sum();
        let force = KS * (len - FREE) + DS * rate;
        let want = grad.map(|g| g * force);
        let ev = evaluate(&model, &q, &w, &[], 0.0);
        assert_close("k", ev.k.as_slice(), &want, 1e-13);
        let v = model.potential_energy(&q).unwrap();
        let v_hand = 0.5 * KS * (len - FREE).powi(2);
        assert!(
            (v - v_hand).abs() <= 1e-13 * v_hand.max(1.0),
            "V {v} vs {v_hand}"
        );
    }
}

#[test]
fn bushing_in_rotating_axes_matches_hand_force() {
    let mut b = sprung_body();
    b.model.couplings.clear();
    let (kx, kz, kr, dx, dz, dr) = (100.0, 250.0, 40.0, 3.0, 5.0, 0.7);
    b.model.couplings.push(Coupling::Bushing {
        name: "bush".into(),
        a: FrameId::WORLD,
        b: FrameId(1),
        axes: FrameId(1),
        translational_stiffness: v3([kx, 0.0, kz]),
        translational_damping: v3([dx, 0.0, dz]),
        rotational_stiffness: v3([0.0, kr, 0.0]),
        rotational_damping: v3([0.0, dr, 0.0]),
    });
    let model = b.build();
    let mut rng = Rng(22);
    for _ in 0..20 {
        let q = rng.vector(3, -1.5, 1.5);
        let w = rng.vector(3, -2.0, 2.0);
        let (x, z, beta) = (q[0], q[1], q[2]);
        let (s, c) = beta.sin_cos();
        // δ = R(β)ᵀ [x, z] with R = [[c, s], [−s, c]]; δ_r = β.
        let dlx = c * x - s * z;
        let dlz = s * x + c * z;
        let gx = [c, -s, -s * x - c * z];
        let gz = [s, c, c * x - s * z];
        let dot = |g: &[f64; 3]| g.iter().zip(&w).map(|(a, v)| a * v).sum::<f64>();
        let fx = kx * dlx + dx * dot(&gx);
        let fz = kz * dlz + dz * dot(&gz);
        let fr = kr * beta + dr * w[2];
        let want = [
            gx[0] * fx + gz[0] * fz,
            gx[1] * fx + gz[1] * fz,
            gx[2] * fx + gz[2] * fz + fr,
        ];
        let ev = evaluate(&model, &q, &w, &[], 0.0);
        assert_close("k", ev.k.as_slice(), &want, 1e-13);
        let v_hand = 0.5 * (kx * dlx * dlx + kz * dlz * dlz + kr * beta * beta);
        let v = model.potential_energy(&q).unwrap();
        assert!(
            (v - v_hand).abs() <= 1e-13 * v_hand.max(1.0),
            "V {v} vs {v_hand}"
        );
    }
}

/// Two planar bodies: body 1 free `(x, z, β1)`, body 2 on a telescopic arm of length `l` from
/// body 1 turning by β2. A force at P (body 2) in body-1 axes with its reaction at Q (body 1),
/// and a torque on body 2 in world axes with its reaction on body 1; both depend on inputs and
/// time. Outputs: the positions of P and Q.
fn loaded_pair() -> Builder {
    let mut b = Builder::new(Dimension::Planar);
    b.model.gravity = zero3();
    b.coordinate("x", CoordinateKind::Translational, true);
    b.coordinate("z", CoordinateKind::Translational, true);
    b.coordinate("beta1", CoordinateKind::Rotational, true);
    b.coordinate("l", CoordinateKind::Translational, true);
    b.coordinate("beta2", CoordinateKind::Rotational, true);
    for name in ["fx", "fz", "torque"] {
        b.input(name);
    }
    let one = b.frame(
        "one",
        FrameId::WORLD,
        [y(0), num(0.0), y(1)],
        vec![(Axis::Y, y(2))],
    );
    let two = b.frame(
        "two",
        one,
        [y(3), num(0.0), num(0.0)],
        vec![(Axis::Y, y(4))],
    );
    b.body(
        "one",
        one,
        3.0,
        [0.1, 0.0, 0.0],
        [0.0, 0.4, 0.0, 0.0, 0.0, 0.0],
    );
    b.body(
        "two",
        two,
        1.0,
        [0.2, 0.0, 0.0],
        [0.0, 0.1, 0.0, 0.0, 0.0, 0.0],
    );
    let p = b.point("p", two, v3([0.3, 0.0, 0.1]));
    let q = b.point("q", one, v3([-0.2, 0.0, 0.05]));
    let sin_t = Expr::Call(Function::Sin, vec![time()]);
    b.model.loads.push(Load::Force {
        name: "push".into(),
        point: p,
        components: [input(0), num(0.0), add(mul(input(1), sin_t), num(2.0))],
        axes: one,
        reaction: Some(q),
    });
    b.model.loads.push(Load::Torque {
        name: "twist".into(),
        frame: two,
        components: [num(0.0), mul(input(2), time()), num(0.0)],
        axes: FrameId::WORLD,
        reaction: Some(one),
    });
    for (name, point) in [("r_p", p), ("r_q", q)] {
        b.model.outputs.push(Output {
            name: name.into(),
            point,
            quantity: Quantity::Position,
        });
    }
    b
}

#[test]
fn loads_with_reactions_do_the_virtual_work_of_their_points() {
    let model = loaded_pair().build();
    let mut rng = Rng(23);
    for _ in 0..20 {
        let q = rng.vector(5, -1.5, 1.5);
        let u = rng.vector(3, -10.0, 10.0);
        let t = rng.uniform(0.0, 3.0);
        let ev = evaluate(&model, &q, &[0.0; 5], &u, t);
        let (s, c) = q[2].sin_cos();
        let (fx, fz) = (u[0], u[1] * t.sin() + 2.0);
        let force = [c * fx + s * fz, -s * fx + c * fz];
        let torque = u[2] * t;
        let positions = |p: &[f64]| {
            let mut out = vec![0.0; 4];
            model.outputs(p, &[0.0; 5], &[0.0; 5], &mut out).unwrap();
            out
        };
        for _ in 0..3 {
            let dy = rng.vector(5, -1.0, 1.0);
            let dr = central(positions, &q, &dy, 1e-6);
            // The torque acts on body 2 with its reaction on body 1: the relative angle is β2.
            let work = force[0] * (dr[0] - dr[2]) + force[1] * (dr[1] - dr[3]) + torque * dy[4];
            let qdy: f64 = ev.q.iter().zip(&dy).map(|(a, b)| a * b).sum();
            let scale = ev.q.amax().max(1.0) * 5.0;
            assert!((qdy - work).abs() <= 1e-8 * scale, "q·δy {qdy} vs {work}");
        }
    }
}

/// The kitchen-sink models without loads (which have no potential), the planar one also with
/// a changed literal parameter (its derived parameter follows).
fn potential_models() -> Vec<mbs_runtime::generic::GenericModel> {
    let mut models = vec![];
    for mut b in [planar_kitchen_sink(), spatial_kitchen_sink()] {
        b.model.loads.clear();
        models.push(b.build());
    }
    let mut b = planar_kitchen_sink();
    b.model.loads.clear();
    let mut changed = b.build();
    changed.set_parameter("stiff", 900.0).unwrap();
    models.push(changed);
    models
}

#[test]
fn potential_energy_gradient_is_weight_minus_spring_force_at_rest() {
    for model in potential_models() {
        let n = model.dimensions().open_coordinates;
        let u = vec![0.0; model.dimensions().inputs];
        let mut rng = Rng(24);
        for _ in 0..20 {
            let q = rng.vector(n, -1.5, 1.5);
            let ev = evaluate(&model, &q, &vec![0.0; n], &u, 0.0);
            let want: Vec<f64> = ev.q.iter().zip(ev.k.iter()).map(|(a, b)| a - b).collect();
            let energy = |p: &[f64]| vec![model.potential_energy(p).unwrap()];
            let grad: Vec<f64> = (0..n)
                .map(|i| -central(energy, &q, &unit(n, i), 1e-3)[0])
                .collect();
            // Five-point, h = 1e-3 on energies of O(100 J): rounding ~1e-11, truncation ~1e-12.
            assert_close("-dV/dy", &grad, &want, 1e-9);
        }
    }
}
