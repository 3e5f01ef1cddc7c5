//! The spatial derivation (`tests/specs/spatial_double_pendulum.toml`, universal joints, full
//! inertia tensors) against an independent numeric model written here: kinetic energy from
//! finite-difference velocities and angular velocities, `q = −∂V/∂y`, and the power balance of
//! the gyroscopic/Coriolis terms `ẏᵀ k = ½ ẏᵀ Ṁ ẏ` (no dampers, no loads).

mod common;

use common::{derive, load, param, random_state, rng};

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn rx(t: f64) -> M3 {
    let (c, s) = (t.cos(), t.sin());
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

fn ry(t: f64) -> M3 {
    let (c, s) = (t.cos(), t.sin());
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// CoG positions and rotations of both rods.
fn kinematics(y: &[f64], l: f64) -> ([[f64; 3]; 2], [M3; 2]) {
    let r1 = mul(&rx(y[0]), &ry(y[1]));
    let c1 = apply(&r1, [0.0, 0.0, -l / 2.0]);
    let o2 = apply(&r1, [0.0, 0.0, -l]);
    let r2 = mul(&r1, &mul(&rx(y[2]), &ry(y[3])));
    let d2 = apply(&r2, [0.0, 0.0, -l / 2.0]);
    (
        [c1, [o2[0] + d2[0], o2[1] + d2[1], o2[2] + d2[2]]],
        [r1, r2],
    )
}

#[test]
fn spatial_double_pendulum_against_numeric_mechanics() {
    let model = load("tests/specs/spatial_double_pendulum.toml");
    let eq = derive(&model);
    let mut rng = rng(4);
    let h = 1e-6;
    for _ in 0..10 {
        let s = random_state(&model, &mut rng);
        let p = |n: &str| param(&model, &s, n);
        let (g, m, l, it, ia) = (p("g"), p("m"), p("L"), p("I_t"), p("I_a"));
        let shifted = |sign: f64| -> Vec<f64> {
            s.y.iter()
                .zip(&s.yd)
                .map(|(y, v)| y + sign * h * v)
                .collect()
        };
        let (cp, rp) = kinematics(&shifted(1.0), l);
        let (cm, rm) = kinematics(&shifted(-1.0), l);
        let (_, r0) = kinematics(&s.y, l);
        let mut kinetic = 0.0;
        for b in 0..2 {
            let v: Vec<f64> = (0..3).map(|i| (cp[b][i] - cm[b][i]) / (2.0 * h)).collect();
            kinetic += 0.5 * m * v.iter().map(|x| x * x).sum::<f64>();
            // Body angular velocity: vee(Rᵀ Ṙ).
            let mut rt_rdot = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    rt_rdot[i][j] = (0..3)
                        .map(|k| r0[b][k][i] * (rp[b][k][j] - rm[b][k][j]) / (2.0 * h))
                        .sum();
                }
            }
            let w = [rt_rdot[2][1], rt_rdot[0][2], rt_rdot[1][0]];
            kinetic += 0.5 * (it * w[0] * w[0] + it * w[1] * w[1] + ia * w[2] * w[2]);
        }
        let mass = eq.evaluate_matrix(&eq.mass_matrix.to_rows(), &s);
        let quadratic: f64 = (0..4)
            .map(|i| (0..4).map(|j| s.yd[i] * mass[i][j] * s.yd[j]).sum::<f64>())
            .sum();
        // Central differences: O(h²) truncation and 1e-16/h rounding, both below 1e-8 here.
        assert!(
            (0.5 * quadratic - kinetic).abs() < 1e-7 * kinetic.max(1e-3),
            "T: {} vs {kinetic}",
            0.5 * quadratic
        );

        // V independent: gravity only.
        let (c0, _) = kinematics(&s.y, l);
        let potential = m * g * (c0[0][2] + c0[1][2]);
        let v = eq.evaluate(&[eq.potential_energy], &s)[0];
        assert!((v - potential).abs() < 1e-12 * potential.abs().max(1.0));

        // q = −∂V/∂y, with V from the independent kinematics.
        let q = eq.evaluate(&eq.q, &s);
        for i in 0..4 {
            let mut yp = s.y.clone();
            let mut ym = s.y.clone();
            yp[i] += h;
            ym[i] -= h;
            let vp = m * g * kinematics(&yp, l).0.iter().map(|c| c[2]).sum::<f64>();
            let vm = m * g * kinematics(&ym, l).0.iter().map(|c| c[2]).sum::<f64>();
            assert!(
                (q[i] + (vp - vm) / (2.0 * h)).abs() < 1e-7 * m * g * l,
                "q[{i}]"
            );
        }

        // Power balance ẏᵀ k = ½ ẏᵀ Ṁ ẏ, Ṁ by central differences of M along ẏ.
        let k = eq.evaluate(&eq.k, &s);
        let at = |y: Vec<f64>| {
            let mut t = s.clone();
            t.y = y;
            eq.evaluate_matrix(&eq.mass_matrix.to_rows(), &t)
        };
        let (mp, mm) = (at(shifted(1.0)), at(shifted(-1.0)));
        let mdot_quadratic: f64 = (0..4)
            .map(|i| {
                (0..4)
                    .map(|j| s.yd[i] * (mp[i][j] - mm[i][j]) / (2.0 * h) * s.yd[j])
                    .sum::<f64>()
            })
            .sum();
        let power: f64 = (0..4).map(|i| s.yd[i] * k[i]).sum();
        assert!(
            (power - 0.5 * mdot_quadratic).abs() < 1e-6 * (power.abs() + 1.0),
            "ẏᵀk = {power}, ½ẏᵀṀẏ = {}",
            0.5 * mdot_quadratic
        );
    }
}
