//! The double pendulum of `tests/specs` run through the scenario library (the code behind
//! `mbs simulate`): without damping its energy, computed by hand from the recorded angles and
//! rates, stays constant.

use mbs_spec::scenario::parse_scenarios;

fn workspace(relative: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

/// `T + V` by hand: absolute link angles `θ1 = φ1`, `θ2 = φ1 + φ2` (φ2 is relative), point
/// masses `m1`, `m2` at the link ends, g = 9.81, all lengths and masses 1 (the spec's values).
fn energy(phi1: f64, phi2: f64, w1: f64, w2: f64) -> f64 {
    let (m1, m2, l1, l2, g) = (1.0, 1.0, 1.0, 1.0, 9.81);
    let (t1, t2) = (phi1, phi1 + phi2);
    let (d1, d2) = (w1, w1 + w2);
    let kinetic = 0.5 * m1 * l1 * l1 * d1 * d1
        + 0.5
            * m2
            * (l1 * l1 * d1 * d1 + l2 * l2 * d2 * d2 + 2.0 * l1 * l2 * d1 * d2 * (t1 - t2).cos());
    let potential = -m1 * g * l1 * t1.cos() - m2 * g * (l1 * t1.cos() + l2 * t2.cos());
    kinetic + potential
}

#[test]
fn energy_is_conserved_along_the_recorded_run() {
    let spec = mbs_spec::load(&workspace("tests/specs/double_pendulum.toml")).unwrap();
    let text = r#"
[[scenarios]]
name = "swing"
t_end = 5.0
rate = 100.0
rtol = 1e-11
atol = 1e-12
initial = { phi1 = 1.2, phi2 = -0.7 }
initial_velocity = { phi2 = 0.5 }
"#;
    let scenario = parse_scenarios(text, "swing.toml", std::path::Path::new("."), &spec, true)
        .unwrap()
        .remove(0);
    let model = mbs_runtime::GenericModel::new(&spec).unwrap();
    let run = mbs_runtime::simulate_scenario(&model, &scenario, |_| {}).unwrap();
    assert_eq!(run.len(), 501);
    let e = |i: usize| {
        let (y, v) = (&run.coordinates[2 * i..], &run.velocities[2 * i..]);
        energy(y[0], y[1], v[0], v[1])
    };
    assert_eq!(
        (run.coordinates[0], run.coordinates[1], run.velocities[1]),
        (1.2, -0.7, 0.5)
    );
    let e0 = e(0);
    let drift = (0..run.len())
        .map(|i| (e(i) - e0).abs())
        .fold(0.0, f64::max);
    // At rtol 1e-11 the chaotic motion keeps |ΔE| near 1e-9 of the ~10 J scale over 5 s; 1e-7 J
    // would catch any wrong term of M, k or q (those change E by O(1) J within a swing).
    assert!(drift < 1e-7, "energy drift {drift} J from {e0} J");
}
