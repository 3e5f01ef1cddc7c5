//! The periodic functions `floor` and `mod` against hand values and finite differences: the
//! jointed rail of `specs/periodic_rail.toml` (a step smoothed by `smoothstep` and a kink at
//! every joint, `mod` in the kinematics), a sawtooth spring `−k_x mod(x, L)` and a time
//! staircase `F_t floor(t / T_t)` in a load, on the generated model and the generic solver.
//!
//! Hand derivation (the spec's header): with `s = mod(x − x_J, L)`, `u = s/L`, `σ = s/w`,
//! the rail height is `r = h_S (S(σ) − u − ½) + κ L (u (1 − u)/2 − 1/12)`, `S` the cubic step,
//! so `r′ = h_S (S′(σ)/w − 1/L) + κ (½ − u)`, `r″ = h_S S″(σ)/w² − κ/L` with `S′ = 6σ(1 − σ)`,
//! `S″ = 6 − 12σ` for `σ < 1` and both 0 beyond. The follower at `[x, r(x)]` then has
//! `M = m (1 + r′²)`, `k = m r′ r″ ẋ²`, `q = −k_x mod(x, L) + F_t floor(t/T_t) − m g r′`.

use mbs_runtime::{Evaluation, GenericModel, Multibody, ResidualJacobians};

#[allow(dead_code)]
mod periodic_rail {
    include!(concat!(env!("OUT_DIR"), "/agree_periodic_rail.rs"));
}

const G: f64 = 9.81;
const M: f64 = 2.0;
const L: f64 = 5.0;
const X_J: f64 = 2.5;
const H_S: f64 = 0.01;
const W: f64 = 0.2;
const KAPPA: f64 = 0.004;
const K_X: f64 = 100.0;
const F_T: f64 = 3.0;
const T_T: f64 = 0.5;

fn both() -> (periodic_rail::AgreePeriodicRailModel, GenericModel) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/periodic_rail.toml");
    let spec = mbs_spec::load(&path).unwrap();
    (
        periodic_rail::AgreePeriodicRailModel::new(),
        GenericModel::new(&spec).unwrap(),
    )
}

/// The floored remainder by hand, for the hand values only: `rem_euclid` (a different
/// formula than the spec's `x − p floor(x/p)`, equal to it away from rounding at the jumps).
fn hand_mod(x: f64, p: f64) -> f64 {
    x.rem_euclid(p)
}

/// `(r, r′, r″)` of the rail at `x`, by hand.
fn rail(x: f64) -> (f64, f64, f64) {
    let s = hand_mod(x - X_J, L);
    let (u, sigma) = (s / L, s / W);
    let (step, slope, curvature) = if sigma < 1.0 {
        (
            sigma * sigma * (3.0 - 2.0 * sigma),
            6.0 * sigma * (1.0 - sigma),
            6.0 - 12.0 * sigma,
        )
    } else {
        (1.0, 0.0, 0.0)
    };
    (
        H_S * (step - u - 0.5) + KAPPA * L * (u * (1.0 - u) / 2.0 - 1.0 / 12.0),
        H_S * (slope / W - 1.0 / L) + KAPPA * (0.5 - u),
        H_S * curvature / (W * W) - KAPPA / L,
    )
}

/// Points on both sides of joints, on straight parts and inside the smoothing of a step, for
/// negative and positive travel; none within 1e-3 m of a joint or of the end of a smoothing.
const XS: [f64; 8] = [-1.0, 2.55, 2.6, 2.75, 4.0, 7.45, 11.75, 23.0];

#[test]
fn equations_match_the_hand_derivation() {
    let (generated, generic) = both();
    let models: [(&str, &dyn Multibody); 2] = [("generated", &generated), ("generic", &generic)];
    for (name, model) in models {
        let mut e = Evaluation::new(model.dimensions());
        for &x in &XS {
            for (xd, t) in [(0.0, 0.0), (1.7, 0.74), (-3.0, 2.6)] {
                model.evaluate(&[x], &[xd], &[], t, &mut e).unwrap();
                let (_, r1, r2) = rail(x);
                let mass = M * (1.0 + r1 * r1);
                let k = M * r1 * r2 * xd * xd;
                let q = -K_X * hand_mod(x, L) + F_T * (t / T_T).floor() - M * G * r1;
                // Rounding only: a few ulps of the terms (q up to ~1e3 N).
                let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
                assert!(
                    close(e.mass_matrix[(0, 0)], mass, mass),
                    "{name}: M at x = {x}: {} vs {mass}",
                    e.mass_matrix[(0, 0)]
                );
                assert!(
                    close(e.k[0], k, 1.0),
                    "{name}: k at x = {x}, ẋ = {xd}: {} vs {k}",
                    e.k[0]
                );
                assert!(
                    close(e.q[0], q, 1e3),
                    "{name}: q at x = {x}, t = {t}: {} vs {q}",
                    e.q[0]
                );
            }
        }
    }
}

/// The rail is continuous across every joint (the value at `mod → L` equals the value at
/// `mod = 0`), rises by the hand value over the smoothing of a step, and the sawtooth spring
/// drops by `k_x L` at its own jumps: `mod` folds the period as the spec says, on both sides.
#[test]
fn the_rail_is_continuous_at_the_joints_and_the_step_has_its_size() {
    let (generated, generic) = both();
    let models: [(&str, &dyn Multibody); 2] = [("generated", &generated), ("generic", &generic)];
    for (name, model) in models {
        let height = |x: f64| {
            let mut out = [0.0; 2];
            model.outputs(&[x], &[0.0], &[0.0], &mut out).unwrap();
            out[1]
        };
        for joint in [X_J - L, X_J, X_J + 3.0 * L] {
            let (before, after) = (height(joint - 1e-9), height(joint + 1e-9));
            // r′ ≤ 0.1: 2e-9 m of travel moves the rail by less than 1e-9 m.
            assert!(
                (before - after).abs() < 1e-9,
                "{name}: a jump of {:e} m at the joint x = {joint}",
                after - before
            );
            // Over the smoothing: h_S (1 − w/L) + κ L (w/L)(1 − w/L)/2, by hand.
            let u = W / L;
            let rise = H_S * (1.0 - u) + KAPPA * L * u * (1.0 - u) / 2.0;
            let measured = height(joint + W) - height(joint);
            assert!(
                (measured - rise).abs() < 1e-12,
                "{name}: the step at x = {joint} rises {measured} m, by hand {rise} m"
            );
        }
        let mut e = Evaluation::new(model.dimensions());
        let mut spring = |x: f64| {
            model.evaluate(&[x], &[0.0], &[], 0.0, &mut e).unwrap();
            let (_, r1, _) = rail(x);
            e.q[0] + M * G * r1
        };
        let drop = spring(L + 1e-9) - spring(L - 1e-9);
        assert!(
            (drop - K_X * L).abs() < 1e-6,
            "{name}: the sawtooth spring jumps by {drop} N at x = L, by hand {} N",
            K_X * L
        );
    }
}

/// The residual Jacobian (tangents in the generated code, dual numbers in the generic solver:
/// the derivative of `floor` is 0, of `mod` 1 in its first argument) against central finite
/// differences of the residual away from the jumps.
#[test]
fn residual_jacobians_match_finite_differences() {
    let (generated, generic) = both();
    let models: [(&str, &dyn Multibody); 2] = [("generated", &generated), ("generic", &generic)];
    for (name, model) in models {
        let dims = model.dimensions();
        let mut e = Evaluation::new(dims);
        let mut jac = ResidualJacobians::new(dims);
        for &x in &XS {
            let (xd, xdd, t) = (1.3, -0.4, 1.1);
            let mut residual = |x: f64, xd: f64| {
                model.evaluate(&[x], &[xd], &[], t, &mut e).unwrap();
                e.mass_matrix[(0, 0)] * xdd + e.k[0] - e.q[0]
            };
            // h = 1e-6 m: truncation h² r‴ ~ 1e-12 · 1e4, rounding 1e-16 · 1e3 / h ~ 1e-7.
            let h = 1e-6;
            let by_x = (residual(x + h, xd) - residual(x - h, xd)) / (2.0 * h);
            let by_xd = (residual(x, xd + h) - residual(x, xd - h)) / (2.0 * h);
            model
                .residual_jacobians(&[x], &[xd], &[xdd], &[], t, &mut jac)
                .unwrap();
            let (dx, dxd) = (jac.d_coordinates[(0, 0)], jac.d_velocities[(0, 0)]);
            assert!(
                (dx - by_x).abs() <= 1e-6 * by_x.abs().max(1.0),
                "{name}: dr/dx at x = {x}: {dx} vs finite differences {by_x}"
            );
            assert!(
                (dxd - by_xd).abs() <= 1e-6 * by_xd.abs().max(1.0),
                "{name}: dr/dẋ at x = {x}: {dxd} vs finite differences {by_xd}"
            );
            // By hand, on a straight part: dr/dx = k_x + m g r″ + …; at least the sawtooth's
            // k_x must be there (the derivative of mod is 1, not 0).
            if hand_mod(x - X_J, L) > W {
                let (_, r1, r2) = rail(x);
                let hand = K_X + M * G * r2 + 2.0 * M * r1 * r2 * xdd;
                // r‴ = 0 there, so k contributes m r″² ẋ² as well.
                let hand = hand + M * r2 * r2 * xd * xd;
                assert!(
                    (dx - hand).abs() <= 1e-9 * hand.abs(),
                    "{name}: dr/dx at x = {x}: {dx} vs by hand {hand}"
                );
            }
        }
    }
}
