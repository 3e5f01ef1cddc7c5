//! Loop closure: a pendulum in absolute coordinates pinned to the world, and a slider-crank,
//! against hand formulas for `c`, `C`, `γ`, and `γ` against finite differences of `C ẏ`.

mod generic_support;

use generic_support::*;
use mbs_runtime::Multibody;
use mbs_spec::{Axis, Closure, CoordinateKind, Dimension, FrameId};
use nalgebra::DMatrix;

const M: f64 = 3.0;
const I: f64 = 0.4;
const H: f64 = 0.7;

/// A free rod `(x, z, β)` whose point at `[−H, 0]` (body axes) is pinned to the world origin.
fn absolute_pendulum() -> Builder {
    let mut b = Builder::new(Dimension::Planar);
    b.coordinate("x", CoordinateKind::Translational, false);
    b.coordinate("z", CoordinateKind::Translational, false);
    b.coordinate("beta", CoordinateKind::Rotational, true);
    let rod = b.frame(
        "rod",
        FrameId::WORLD,
        [y(0), num(0.0), y(1)],
        vec![(Axis::Y, y(2))],
    );
    b.body("rod", rod, M, [0.0; 3], [0.0, I, 0.0, 0.0, 0.0, 0.0]);
    let origin = b.point("origin", FrameId::WORLD, zero3());
    let pin = b.point("pin", rod, v3([-H, 0.0, 0.0]));
    b.model.closures.push(Closure::Point {
        name: "pin".into(),
        a: origin,
        b: pin,
    });
    b
}

#[test]
fn absolute_pendulum_matches_hand_formulas() {
    let model = absolute_pendulum().build();
    let mut rng = Rng(7);
    for _ in 0..20 {
        let yv = rng.vector(3, -2.0, 2.0);
        let yd = rng.vector(3, -3.0, 3.0);
        let e = evaluate(&model, &yv, &yd, &[], 0.0);
        let (x, z, beta) = (yv[0], yv[1], yv[2]);
        let (s, c) = beta.sin_cos();
        let m = [M, 0.0, 0.0, 0.0, M, 0.0, 0.0, 0.0, I];
        assert_close("M", e.mass_matrix.as_slice(), &m, 1e-15);
        assert_close("k", e.k.as_slice(), &[0.0; 3], 1e-15);
        assert_close("q", e.q.as_slice(), &[0.0, -M * 9.81, 0.0], 1e-15);
        // r_pin = [x − H cos β, z + H sin β].
        assert_close("c", e.c.as_slice(), &[x - H * c, z + H * s], 1e-15);
        let cj = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, H * s, 0.0, 1.0, H * c]);
        assert_close("C", e.closing_jacobian.as_slice(), cj.as_slice(), 1e-15);
        let w2 = yd[2] * yd[2];
        assert_close(
            "gamma",
            e.gamma.as_slice(),
            &[H * c * w2, -H * s * w2],
            1e-15,
        );
    }
}

const R: f64 = 0.25;
const L: f64 = 0.8;

/// Crank φ about the world origin, conrod ψ relative to it at the crank pin, slider `s` along
/// world x; the conrod end `[L, 0]` coincides with the slider. `y^b = [φ, ψ, s]`.
fn slider_crank() -> Builder {
    let mut b = Builder::new(Dimension::Planar);
    b.coordinate("phi", CoordinateKind::Rotational, true);
    b.coordinate("psi", CoordinateKind::Rotational, false);
    b.coordinate("s", CoordinateKind::Translational, false);
    let crank = b.frame("crank", FrameId::WORLD, zero3(), vec![(Axis::Y, y(0))]);
    let rod = b.frame("rod", crank, v3([R, 0.0, 0.0]), vec![(Axis::Y, y(1))]);
    let slider = b.frame("slider", FrameId::WORLD, [y(2), num(0.0), num(0.0)], vec![]);
    b.body(
        "crank",
        crank,
        1.0,
        [R / 2.0, 0.0, 0.0],
        [0.0, 0.01, 0.0, 0.0, 0.0, 0.0],
    );
    b.body(
        "rod",
        rod,
        2.0,
        [L / 2.0, 0.0, 0.0],
        [0.0, 0.1, 0.0, 0.0, 0.0, 0.0],
    );
    b.body(
        "slider",
        slider,
        5.0,
        [0.0; 3],
        [0.0, 0.1, 0.0, 0.0, 0.0, 0.0],
    );
    let end = b.point("end", rod, v3([L, 0.0, 0.0]));
    let guide = b.point("guide", slider, zero3());
    b.model.closures.push(Closure::Point {
        name: "wrist".into(),
        a: guide,
        b: end,
    });
    b
}

#[test]
fn slider_crank_closure_matches_hand_formulas() {
    let model = slider_crank().build();
    assert_eq!(model.dimensions().minimal_coordinates, 1);
    let mut rng = Rng(11);
    for _ in 0..20 {
        let yv = rng.vector(3, -3.0, 3.0);
        let yd = rng.vector(3, -4.0, 4.0);
        let e = evaluate(&model, &yv, &yd, &[], 0.0);
        let (phi, s) = (yv[0], yv[2]);
        let th = yv[0] + yv[1];
        let (dphi, dth) = (yd[0], yd[0] + yd[1]);
        let c = [
            R * phi.cos() + L * th.cos() - s,
            -R * phi.sin() - L * th.sin(),
        ];
        assert_close("c", e.c.as_slice(), &c, 1e-15);
        let cj = DMatrix::from_row_slice(
            2,
            3,
            &[
                -R * phi.sin() - L * th.sin(),
                -L * th.sin(),
                -1.0,
                -R * phi.cos() - L * th.cos(),
                -L * th.cos(),
                0.0,
            ],
        );
        assert_close("C", e.closing_jacobian.as_slice(), cj.as_slice(), 1e-15);
        let gamma = [
            -R * phi.cos() * dphi * dphi - L * th.cos() * dth * dth,
            R * phi.sin() * dphi * dphi + L * th.sin() * dth * dth,
        ];
        assert_close("gamma", e.gamma.as_slice(), &gamma, 1e-14);
    }
}

/// `γ = (∂(C ẏ)/∂y) ẏ`: the derivative of `C(y) ẏ` along `ẏ` with `ẏ` held fixed.
#[test]
fn gamma_is_the_directional_derivative_of_c_ydot() {
    for model in [absolute_pendulum().build(), slider_crank().build()] {
        let mut rng = Rng(5);
        let dims = model.dimensions();
        for _ in 0..10 {
            let yv = rng.vector(3, -2.0, 2.0);
            let yd = rng.vector(3, -2.0, 2.0);
            let c_ydot = |q: &[f64]| {
                let mut cj = DMatrix::zeros(dims.constraints, dims.open_coordinates);
                model.closing_jacobian(q, &mut cj).unwrap();
                (cj * nalgebra::DVector::from_column_slice(&yd))
                    .as_slice()
                    .to_vec()
            };
            // Five-point differences, h = 1e-5: truncation O(h⁴) negligible, rounding ~1e-11.
            let fd = central(c_ydot, &yv, &yd, 1e-5);
            let e = evaluate(&model, &yv, &yd, &[], 0.0);
            assert_close("gamma vs FD", e.gamma.as_slice(), &fd, 1e-8);
            // And C against finite differences of c, and the stand-alone methods agree.
            let c_of = |q: &[f64]| {
                let mut c = vec![0.0; dims.constraints];
                model.closing_conditions(q, &mut c).unwrap();
                c
            };
            for i in 0..3 {
                let fd = central(c_of, &yv, &unit(3, i), 1e-6);
                let col = e.closing_jacobian.column(i);
                assert_close("C vs FD", col.as_slice(), &fd, 1e-8);
            }
            assert_close("c alone", &c_of(&yv), e.c.as_slice(), 0.0);
        }
    }
}
