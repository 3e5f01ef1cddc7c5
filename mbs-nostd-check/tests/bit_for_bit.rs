//! The `#![no_std]` build of pts2d computes exactly the bits of the std build (`pts_model`, what
//! `pts simulate` runs): both call the same `mbs_runtime::math` functions, so no `sin` of glibc
//! against musl's can differ in the last bit. Also: the core crate's dependency graph has no
//! `std` in it, and the core parameter errors say what is wrong.

use mbs_nostd_check as core_build;
use pts_model::model as std_build;

/// Deterministic states around the reference configuration (splitmix64; no RNG crate needed).
/// `(y^b, ẏ^b, ÿ^b, u)` of pts2d.
type State = ([f64; 10], [f64; 10], [f64; 10], [f64; 7]);

fn states(count: usize) -> Vec<State> {
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    let mut next = move || {
        seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // In [-1, 1).
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    (0..count)
        .map(|_| {
            let mut y = std_build::Pts2d::REFERENCE_COORDINATES;
            // Angles up to ±0.6 rad, lengths and positions ±0.05 m: many argument reductions.
            for (i, v) in y.iter_mut().enumerate() {
                *v += if matches!(i, 2 | 5 | 7 | 9) {
                    0.6
                } else {
                    0.05
                } * next();
            }
            let yd = [(); 10].map(|()| 2.0 * next());
            let ydd = [(); 10].map(|()| 20.0 * next());
            let u = [(); 7].map(|()| 500.0 * next());
            (y, yd, ydd, u)
        })
        .collect()
}

/// The bit patterns (so that `-0.0 ≠ 0.0` and NaN payloads count).
fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_no_std_model_computes_the_bits_of_the_std_model() {
    let core_model = core_build::Pts2dModel::new();
    let std_model = std_build::Pts2dModel::new();
    for (y, yd, ydd, u) in states(200) {
        let t = 0.37;
        let core = core_build::open_loop(&core_model, &y, &yd, &u, t);
        let mut std = std_build::Pts2dEvaluation::ZERO;
        std_build::Pts2d::evaluate(std_model.prepared(), &y, &yd, &u, t, &mut std);
        assert_eq!(
            bits(core.mass_matrix.as_flattened()),
            bits(std.mass_matrix.as_flattened()),
            "M at {y:?}"
        );
        assert_eq!(bits(&core.k), bits(&std.k), "k at {y:?}");
        assert_eq!(bits(&core.q), bits(&std.q), "q at {y:?}");
        assert_eq!(bits(&core.c), bits(&std.c), "c");
        assert_eq!(bits(&core.gamma), bits(&std.gamma), "γ");
        assert_eq!(
            bits(core.closing_jacobian.as_flattened()),
            bits(std.closing_jacobian.as_flattened()),
            "C"
        );

        let core_out = core_build::cabin_outputs(&core_model, &y, &yd, &ydd);
        let mut std_out = [0.0; 6];
        std_build::Pts2d::outputs(std_model.prepared(), &y, &yd, &ydd, &mut std_out);
        assert_eq!(bits(&core_out), bits(&std_out), "outputs");

        let (core_jac, core_energy) =
            core_build::jacobians_and_energy(&core_model, &y, &yd, &ydd, &u);
        let mut std_jac = std_build::Pts2dResidualJacobians::ZERO;
        std_build::Pts2d::residual_jacobians(
            std_model.prepared(),
            &y,
            &yd,
            &ydd,
            &u,
            0.0,
            &mut std_jac,
        );
        for (core_part, std_part) in [
            (
                core_jac.d_coordinates.as_flattened(),
                std_jac.d_coordinates.as_flattened(),
            ),
            (
                core_jac.d_velocities.as_flattened(),
                std_jac.d_velocities.as_flattened(),
            ),
            (
                core_jac.d_inputs.as_flattened(),
                std_jac.d_inputs.as_flattened(),
            ),
        ] {
            assert_eq!(bits(core_part), bits(std_part), "residual Jacobians");
        }
        let std_energy = std_build::Pts2d::potential_energy(std_model.prepared(), &y);
        assert_eq!(core_energy.to_bits(), std_energy.to_bits(), "V");
    }
}

#[test]
fn derived_parameters_follow_in_both_builds_and_errors_need_no_allocation() {
    let mut core_model = core_build::Pts2dModel::new();
    let mut std_model = std_build::Pts2dModel::new();
    // d_A = sqrt(k_A): the derived value goes through `mbs_runtime::math::sqrt` in both.
    core_build::set_parameter(&mut core_model, "k_A", 2.0e6).unwrap();
    std_model
        .update_parameters(|p| p.set("k_A", 2.0e6))
        .unwrap();
    assert_eq!(
        core_model.parameters().d_A.to_bits(),
        std_model.parameters().d_A.to_bits()
    );
    // Hand value: √(2·10⁶) = 1414.213562373095… (correctly rounded, Python's math.sqrt).
    assert_eq!(core_model.parameters().d_A, 1_414.213_562_373_095);

    let before = core_model;
    assert_eq!(
        core_build::set_parameter(&mut core_model, "no_such", 1.0),
        Err(mbs_runtime::ParameterError::Unknown)
    );
    let error = core_build::set_parameter(&mut core_model, "k_A", -1.0).unwrap_err();
    assert_eq!(core_model, before, "a rejected value changes nothing");
    // k_A < 0 makes d_A = sqrt(k_A) NaN: reported as derived from k_A, with the std texts.
    let std_error = std_model
        .update_parameters(|p| p.set("k_A", -1.0))
        .unwrap_err();
    match std_error {
        mbs_runtime::ModelError::InvalidParameter { reason, .. } => {
            assert_eq!(error.to_string(), reason);
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// The crate's dependency graph (normal edges, the derive's host-side proc macro excluded)
/// holds only `no_std` crates, and neither mbs-runtime nor nalgebra has its `std` feature. With
/// `#![no_std]` in each (mbs-runtime's is `cfg_attr(not(feature = "std"))`), `cargo build -p
/// mbs-nostd-check` then proves the whole graph builds without std.
#[test]
fn the_dependency_graph_has_no_std() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let output = std::process::Command::new(cargo)
        .args([
            "tree",
            "-p",
            "mbs-nostd-check",
            "-e",
            "normal,no-proc-macro",
        ])
        .args(["-f", "{p} [{f}]", "--prefix", "none", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let tree = String::from_utf8(output.stdout).unwrap();
    // Each of these is `#![no_std]` (`libm`, nalgebra and its numeric crates without `std`).
    let allowed = [
        "mbs-nostd-check",
        "mbs-runtime",
        "libm",
        "nalgebra",
        "simba",
        "approx",
        "num-complex",
        "num-integer",
        "num-rational",
        "num-traits",
        "typenum",
        "paste",
        "wide",
        "safe_arch",
        "bytemuck",
    ];
    for line in tree.lines().filter(|l| !l.trim().is_empty()) {
        let name = line.split_whitespace().next().unwrap_or("");
        assert!(
            allowed.contains(&name),
            "`{name}` in the no_std graph: {line}"
        );
        let features = line.rsplit_once('[').map_or("", |(_, f)| f);
        if matches!(name, "mbs-runtime" | "nalgebra") {
            assert!(!features.split([',', ']']).any(|f| f == "std"), "{line}");
        }
    }
    assert!(
        tree.contains("mbs-runtime") && tree.contains("nalgebra"),
        "{tree}"
    );
}
