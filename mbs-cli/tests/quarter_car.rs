//! The quarter-car example (`examples/quarter_car/`) end to end through the `mbs` binary:
//! `mbs linearize` against the closed-form road-to-body transmissibility, `mbs modes` against
//! the eigenvalues of the closed-form characteristic polynomial's matrix, and `mbs simulate`'s
//! CSV against the library run of the same scenario.

mod common;

use common::{fresh_dir, mbs_ok, read_csv, workspace};
use nalgebra::{Complex, DMatrix, DVector};

/// The example's parameters (`quarter_car.toml`).
const M_S: f64 = 400.0;
const M_U: f64 = 40.0;
const K_S: f64 = 20000.0;
const D_S: f64 = 1500.0;
const K_T: f64 = 200000.0;

/// `|z_s / z_r|(jω)` by hand: `k_t b / (a c − b²)` with `a = m_s s² + d_s s + k_s`,
/// `b = d_s s + k_s`, `c = m_u s² + d_s s + k_s + k_t`.
fn closed_form(omega: f64) -> f64 {
    let s = Complex::new(0.0, omega);
    let a = s * s * M_S + s * D_S + K_S;
    let b = s * D_S + K_S;
    let c = s * s * M_U + s * D_S + K_S + K_T;
    (b * K_T / (a * c - b * b)).norm()
}

/// The largest value of `h` over 0.1–100 rad/s: a log grid of 2000 points, then golden-section
/// search in the bracket around the best grid point down to 1e-12 rad/s.
fn peak(h: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let grid: Vec<f64> = (0..2000)
        .map(|i| 0.1 * 1000f64.powf(f64::from(i) / 1999.0))
        .collect();
    let best = (1..grid.len() - 1)
        .max_by(|&i, &j| h(grid[i]).total_cmp(&h(grid[j])))
        .unwrap();
    let (mut lo, mut hi) = (grid[best - 1], grid[best + 1]);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    while hi - lo > 1e-12 {
        let (x1, x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if h(x1) < h(x2) {
            lo = x1;
        } else {
            hi = x2;
        }
    }
    let w = 0.5 * (lo + hi);
    (w, h(w))
}

fn matrix(json: &serde_json::Value, key: &str) -> DMatrix<f64> {
    let rows = json[key].as_array().unwrap();
    let cols = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j].as_f64().unwrap())
}

#[test]
fn linearized_transmissibility_peaks_as_the_closed_form() {
    let dir = fresh_dir("quarter_car_linearize");
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let text = mbs_ok(&[
        "linearize".as_ref(),
        spec.as_os_str(),
        "--json".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["states"][0], "z_s [m]");
    assert_eq!(json["inputs"][0], "F_road [N]");
    for file in ["A", "B", "C", "D"] {
        assert!(dir.join(format!("quarter_car_{file}.csv")).is_file());
    }
    assert!(dir.join("quarter_car_linear.m").is_file());
    let (a, b) = (matrix(&json, "a"), matrix(&json, "b"));
    // z_s / z_r = k_t · z_s / F_road, z_s the first state.
    let linear = |omega: f64| {
        let n = a.nrows();
        let m = DMatrix::from_fn(n, n, |i, j| {
            // jω I − A
            Complex::new(-a[(i, j)], if i == j { omega } else { 0.0 })
        });
        let rhs = DVector::from_fn(n, |i, _| Complex::new(b[(i, 0)], 0.0));
        let x = m.lu().solve(&rhs).unwrap();
        (x[0] * K_T).norm()
    };
    let (w_ref, h_ref) = peak(&closed_form);
    let (w_lin, h_lin) = peak(&linear);
    // The peak is near the body resonance √(k_s k_t/(k_s + k_t)/m_s) ≈ 6.7 rad/s.
    assert!((5.0..9.0).contains(&w_ref), "{w_ref}");
    // A, B come from the exact residual Jacobians (no differences): agreement to rounding, so
    // 1e-6 (the target) leaves room only for the eigen-free complex solve.
    assert!(
        (h_lin - h_ref).abs() < 1e-6 * h_ref,
        "peak {h_lin} at {w_lin} rad/s vs closed form {h_ref} at {w_ref} rad/s"
    );
    assert!((w_lin - w_ref).abs() < 1e-4 * w_ref, "{w_lin} vs {w_ref}");
}

#[test]
fn modes_are_the_roots_of_the_characteristic_polynomial() {
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let text = mbs_ok(&["modes".as_ref(), spec.as_os_str(), "--json".as_ref()]);
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["stable"], true);
    // det [[m_s s² + d s + k_s, −(d s + k_s)], [−(d s + k_s), m_u s² + d s + k_s + k_t]] = 0:
    // the roots as eigenvalues of the companion matrix of the quartic, by hand.
    let c4 = M_S * M_U;
    let c3 = D_S * (M_S + M_U);
    let c2 = M_S * (K_S + K_T) + M_U * K_S;
    let c1 = D_S * K_T;
    let c0 = K_S * K_T;
    let companion = DMatrix::from_row_slice(
        4,
        4,
        &[
            -c3 / c4,
            -c2 / c4,
            -c1 / c4,
            -c0 / c4,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
        ],
    );
    let mut expected: Vec<f64> = companion
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.norm() / (2.0 * std::f64::consts::PI))
        .collect();
    expected.sort_by(f64::total_cmp);
    let modes = json["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 2);
    for (mode, f) in modes.iter().zip(&expected) {
        let got = mode["frequency_hz"].as_f64().unwrap();
        assert!((got - f).abs() < 1e-9 * f, "{got} vs {f}");
        let shares: f64 = mode["shape"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["energy_share"].as_f64().unwrap())
            .sum();
        assert!((shares - 1.0).abs() < 1e-12, "{shares}");
    }
    // The body mode is mostly the body, the wheel-hop mode mostly the wheel.
    let share = |m: usize, c: usize| modes[m]["shape"][c]["energy_share"].as_f64().unwrap();
    assert!(share(0, 0) > 0.9 && share(1, 1) > 0.9, "{modes:?}");
}

#[test]
fn simulate_csv_holds_the_library_numbers() {
    let dir = fresh_dir("quarter_car_simulate");
    let spec_path = workspace("examples/quarter_car/quarter_car.toml");
    let scenarios = workspace("examples/quarter_car/bump.toml");
    mbs_ok(&[
        "simulate".as_ref(),
        spec_path.as_os_str(),
        "--scenario".as_ref(),
        scenarios.as_os_str(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    for file in [
        "bump.csv",
        "bump_summary.json",
        "bump_body_acceleration.png",
        "bump_body_acceleration.svg",
        "undulation.csv",
    ] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    let (header, rows) = read_csv(&dir.join("bump.csv"));
    assert_eq!(
        header,
        [
            "t [s]",
            "z_s [m]",
            "z_u [m]",
            "z_s_dot [m/s]",
            "z_u_dot [m/s]",
            "F_road [N]",
            "body_acceleration_x [m/s^2]",
            "body_acceleration_z [m/s^2]",
            "wheel_position_x [m]",
            "wheel_position_z [m]",
        ]
    );
    // The same scenario through the library.
    let spec = mbs_spec::load(&spec_path).unwrap();
    let scenario = mbs_spec::scenario::load_scenarios(&scenarios, &spec)
        .unwrap()
        .remove(0);
    let mut model = mbs_runtime::GenericModel::new(&spec).unwrap();
    mbs_runtime::apply_parameters(&mut model, &scenario).unwrap();
    let run = mbs_runtime::simulate_scenario(&model, &scenario, |_| {}).unwrap();
    assert_eq!(rows.len(), run.len());
    assert_eq!(rows.len(), 4001);
    for (i, row) in rows.iter().enumerate() {
        let expected: Vec<f64> = std::iter::once(run.times[i])
            .chain(run.coordinates[2 * i..2 * i + 2].iter().copied())
            .chain(run.velocities[2 * i..2 * i + 2].iter().copied())
            .chain(std::iter::once(run.inputs[i]))
            .chain(run.outputs[4 * i..4 * i + 4].iter().copied())
            .collect();
        // Same code, same inputs, round-trip number format: identical bits.
        assert_eq!(row, &expected, "row {i}");
    }
    // The bump's tyre force: 10 kN at its top (t = 0.25 s and, delayed, 1.75 s).
    assert!((rows[250][5] - 10000.0).abs() < 1e-9);
    assert!((rows[1750][5] - 10000.0).abs() < 1e-9);
    // The summary's body-acceleration peak is the largest |a_z| of the CSV.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bump_summary.json")).unwrap())
            .unwrap();
    let az = summary["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == "body_acceleration_z")
        .unwrap();
    let peak = rows.iter().map(|r| r[7].abs()).fold(0.0, f64::max);
    // serde_json's default float parser may be one ulp off; 1e-15 relative is that ulp.
    let summarised = az["run"]["peak"].as_f64().unwrap();
    assert!(
        (summarised - peak).abs() <= 1e-15 * peak,
        "{summarised} vs {peak}"
    );
    assert_eq!(az["unit"], "m/s^2");
}
