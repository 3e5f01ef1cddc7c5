//! The derived `M`, `k`, `q`, `c`, `C`, `γ`, outputs and potential energy of the textbook specs
//! against closed forms derived by hand (Lagrange), at seeded random states and parameters, to
//! 1e-12 relative. Evaluated in-process through the same CSE programs the emitted code runs.

mod common;

use common::{assert_close, derive, flat, load, param, random_state, rng};

/// Double pendulum (`tests/specs/double_pendulum.toml`): point masses at the tips of links
/// hanging along −z, `r1 = −l1 [sin φ1, cos φ1]`, `r2 = r1 − l2 [sin θ, cos θ]`, `θ = φ1 + φ2`.
/// `T = ½ (m1+m2) l1² φ̇1² + ½ m2 (l2² θ̇² + 2 l1 l2 φ̇1 θ̇ cos φ2)`, `V = −g (m1 l1 c1 + m2 (l1 c1 + l2 c12))`.
#[test]
fn double_pendulum_matches_the_lagrange_equations() {
    let model = load("tests/specs/double_pendulum.toml");
    let eq = derive(&model);
    let mut rng = rng(1);
    for _ in 0..20 {
        let s = random_state(&model, &mut rng);
        let p = |n: &str| param(&model, &s, n);
        let (g, m1, m2, l1, l2) = (p("g"), p("m1"), p("m2"), p("l1"), p("l2"));
        let (p1, p2) = (s.y[0], s.y[1]);
        let (w1, w2) = (s.yd[0], s.yd[1]);
        let (c2, s2) = (p2.cos(), p2.sin());
        let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
        let m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
        let m22 = m2 * l2 * l2;
        let h = m2 * l1 * l2 * s2;
        let k = [-h * (2.0 * w1 * w2 + w2 * w2), h * w1 * w1];
        let q = [
            -(m1 + m2) * g * l1 * p1.sin() - m2 * g * l2 * (p1 + p2).sin(),
            -m2 * g * l2 * (p1 + p2).sin(),
        ];
        let energy = -g * (m1 * l1 * p1.cos() + m2 * (l1 * p1.cos() + l2 * (p1 + p2).cos()));
        let tip = [
            -l1 * p1.sin() - l2 * (p1 + p2).sin(),
            -l1 * p1.cos() - l2 * (p1 + p2).cos(),
        ];

        assert_close(
            "M",
            &flat(&eq.evaluate_matrix(&eq.mass_matrix.to_rows(), &s)),
            &[m11, m12, m12, m22],
        );
        assert_close("k", &eq.evaluate(&eq.k, &s), &k);
        assert_close("q", &eq.evaluate(&eq.q, &s), &q);
        assert_close("V", &eq.evaluate(&[eq.potential_energy], &s), &[energy]);
        assert_close("tip", &eq.evaluate(&eq.outputs, &s), &tip);
        assert!(eq.c.is_empty() && eq.gamma.is_empty());
    }
}

/// Slider–crank (`tests/specs/slider_crank.toml`): crank `r` at angle φ, rod `L` at `θ = φ + ψ`,
/// slider at `[x_s, 0]`; `c = r_slider − r_rod_end = [x_s − r cφ − L cθ, r sφ + L sθ]`.
#[test]
fn slider_crank_matches_the_hand_derivation() {
    let model = load("tests/specs/slider_crank.toml");
    let eq = derive(&model);
    let mut rng = rng(2);
    for _ in 0..20 {
        let s = random_state(&model, &mut rng);
        let p = |n: &str| param(&model, &s, n);
        let (g, r, l) = (p("g"), p("r"), p("L"));
        let (mc, mr, ms) = (p("m_crank"), p("m_rod"), p("m_slider"));
        let (ic, ir) = (mc * r * r / 12.0, mr * l * l / 12.0);
        let (ks, ds, x0) = (p("k_s"), p("d_s"), r + l);
        let (phi, psi, x) = (s.y[0], s.y[1], s.y[2]);
        let (wp, ws, vx) = (s.yd[0], s.yd[1], s.yd[2]);
        let theta = phi + psi;
        let wt = wp + ws;
        let (cp, sp, ct, st) = (phi.cos(), phi.sin(), theta.cos(), theta.sin());
        let torque = s.u[0];

        let mpp = mc * r * r / 4.0 + ic + mr * (r * r + l * l / 4.0 + r * l * psi.cos()) + ir;
        let mps = mr * (l * l / 4.0 + r * l / 2.0 * psi.cos()) + ir;
        let mss = mr * l * l / 4.0 + ir;
        let mass = [mpp, mps, 0.0, mps, mss, 0.0, 0.0, 0.0, ms];
        let h = mr * r * l / 2.0 * psi.sin();
        let k = [
            -h * (2.0 * wp * ws + ws * ws),
            h * wp * wp,
            ks * (x - x0) + ds * vx,
        ];
        let q = [
            mc * g * r / 2.0 * cp + mr * g * (r * cp + l / 2.0 * ct) + torque,
            mr * g * l / 2.0 * ct,
            0.0,
        ];
        let c = [x - r * cp - l * ct, r * sp + l * st];
        let cj = [r * sp + l * st, l * st, 1.0, r * cp + l * ct, l * ct, 0.0];
        let gamma = [
            r * cp * wp * wp + l * ct * wt * wt,
            -r * sp * wp * wp - l * st * wt * wt,
        ];
        let energy =
            -mc * g * r / 2.0 * sp - mr * g * (r * sp + l / 2.0 * st) + 0.5 * ks * (x - x0).powi(2);
        let outputs = [x, 0.0, vx, 0.0];

        assert_close(
            "M",
            &flat(&eq.evaluate_matrix(&eq.mass_matrix.to_rows(), &s)),
            &mass,
        );
        assert_close("k", &eq.evaluate(&eq.k, &s), &k);
        assert_close("q", &eq.evaluate(&eq.q, &s), &q);
        assert_close("c", &eq.evaluate(&eq.c, &s), &c);
        assert_close(
            "C",
            &flat(&eq.evaluate_matrix(&eq.closing_jacobian, &s)),
            &cj,
        );
        assert_close("gamma", &eq.evaluate(&eq.gamma, &s), &gamma);
        assert_close("V", &eq.evaluate(&[eq.potential_energy], &s), &[energy]);
        assert_close("outputs", &eq.evaluate(&eq.outputs, &s), &outputs);
    }
}

/// Spring–mass (`tests/specs/spring_mass.toml`): a point-to-point spring from `[0, h]` to the
/// mass at `[0, z]` with free length `h`: `δ = |z − h| − h`, force along the spring.
#[test]
fn spring_mass_point_to_point_spring_and_force() {
    let model = load("tests/specs/spring_mass.toml");
    let eq = derive(&model);
    let mut rng = rng(3);
    for _ in 0..20 {
        let s = random_state(&model, &mut rng);
        let p = |n: &str| param(&model, &s, n);
        let (g, m, k, d, h) = (p("g"), p("m"), p("k"), p("d"), p("h"));
        let (z, v, f) = (s.y[0], s.yd[0], s.u[0]);
        let length = (z - h).abs();
        let grad = (z - h) / length;
        let delta = length - h;
        assert_close(
            "M",
            &flat(&eq.evaluate_matrix(&eq.mass_matrix.to_rows(), &s)),
            &[m],
        );
        assert_close(
            "k",
            &eq.evaluate(&eq.k, &s),
            &[grad * (k * delta + d * grad * v)],
        );
        assert_close("q", &eq.evaluate(&eq.q, &s), &[-m * g + f]);
        let energy = m * g * z + 0.5 * k * delta * delta;
        assert_close("V", &eq.evaluate(&[eq.potential_energy], &s), &[energy]);
    }
}
