//! The fixed-size loop closure of a generated model keeps its compile-time partition, so it
//! cannot continue where the dependent block `C_d` becomes singular; the error says so (issue
//! 14): that the partition degenerated, its dependent coordinates by name, the LU pivot ratio,
//! and what can continue (the run-time-sized closure with re-partitioning, the multipliers).

use mbs_runtime::{
    ClosureKind, ConstantInputs, FixedPartitioning, Method, Multibody, PartitionedSystem,
    RuntimeError, integrate_sampled,
};

#[allow(dead_code)]
mod slider_crank {
    include!(concat!(env!("OUT_DIR"), "/agree_slider_crank.rs"));
}

use slider_crank::AgreeSliderCrankModel;

/// The generated slider-crank (`tests/specs/slider_crank.toml`, crank `phi` minimal, `psi`
/// and `x_s` dependent) with the crank a hair longer than the rod: at `phi = 90°` the rod would
/// have to stand vertical, where `det C_d = L cos(phi + psi) = 0` (see
/// `mbs-runtime/tests/runtime_diagnoses.rs` for the run-time-sized closure).
fn degenerate_slider_crank() -> AgreeSliderCrankModel {
    let mut model = AgreeSliderCrankModel::new();
    model.set_parameter("r", 0.3 * (1.0 + 1e-9)).unwrap();
    model
}

fn assert_names_the_degenerated_partition(text: &str) {
    // One sentence, no runs of blanks from a broken line continuation.
    assert!(!text.contains("  "), "{text}");
    for part in [
        "the partition degenerated",
        "(`psi`, `x_s`)",
        "pivot ratio min|u_kk|/max|u_kk| = ",
        "fixed-size closure keeps its compile-time partition and cannot continue",
        "`Partitioning`",
        "integrate_repartitioned",
        "multiplier formulation",
    ] {
        assert!(text.contains(part), "no {part:?} in: {text}");
    }
}

#[test]
fn the_fixed_size_closure_says_its_partition_degenerated() {
    let model = degenerate_slider_crank();
    let mut closure = FixedPartitioning::<3, 1, 2, 1>::new(&model).unwrap();
    let err = closure
        .close_positions(&model, 0.0, &[std::f64::consts::FRAC_PI_2])
        .map_err(|e| e.named(&model))
        .unwrap_err();
    let text = err.to_string();
    let partition = match &err {
        RuntimeError::ClosureNotConverged { partition, .. }
        | RuntimeError::SingularClosingJacobian { partition, .. } => partition.clone(),
        other => panic!("{other}"),
    };
    let p = partition.unwrap_or_else(|| panic!("no degenerated partition in: {text}"));
    assert_eq!(p.closure, ClosureKind::FixedSize);
    assert_eq!(p.dependent, "`psi`, `x_s`");
    // Newton stalls about √(2 · 3e-10 / L) ≈ 4e-5 rad from the vertical rod: the second LU
    // pivot is about L cos(phi + psi) against the first, ~1e-4 at most.
    assert!(p.pivot_ratio < 1e-3, "{text}");
    assert_names_the_degenerated_partition(&text);
}

#[test]
fn a_run_of_the_fixed_size_closure_into_the_dead_centre_says_why_it_stops() {
    // Driven by a constant 2 kN m from rest at phi = 0 (3.1 kJ by 90°, against the 180 J the
    // slider spring takes): the crank turns towards 90°. Measured: DOPRI5's step collapses at
    // t = 0.0194 s on the error of `phi`'s velocity (the reduced accelerations grow without
    // bound towards the vertical rod); the run's error says that the partition degenerated.
    // Since the fixed-size closure starts from a predictor along X (issue 16), the trials
    // that shrink towards the dead centre close the loops across it, on the mirrored branch,
    // so the step collapses on that trial failure (also at t = 0.0194 s, measured), and the
    // figure at the last closure (1.8e-8) is what blames the partition.
    let model = degenerate_slider_crank();
    let closure = FixedPartitioning::<3, 1, 2, 1>::new(&model).unwrap();
    let mut system =
        PartitionedSystem::with_closure(&model, ConstantInputs(vec![2000.0]), closure).unwrap();
    let mut x = system.initial_state(&[0.0], &[0.0]).unwrap();
    let err = integrate_sampled(
        Method::DormandPrince,
        &mut system,
        0.0,
        &mut x,
        2.0,
        0.01,
        1e-8,
        1e-10,
        |_, _| Ok(()),
    )
    .unwrap_err();
    let text = err.to_string();
    eprintln!("{text}");
    match &err {
        RuntimeError::StalledAtDegeneratePartition { error, partition } => {
            let time = match **error {
                RuntimeError::StepSizeCollapsed { time, .. }
                | RuntimeError::ClosureBranchChanged { time } => time,
                ref other => panic!("{other}"),
            };
            assert!((0.019..0.020).contains(&time), "{text}");
            assert_eq!(partition.closure, ClosureKind::FixedSize);
        }
        other => panic!("{other}"),
    }
    assert_names_the_degenerated_partition(&text);
}

#[test]
fn the_fixed_size_closure_figure_is_the_dimensionless_one() {
    // The spec's slider-crank (r = 0.1 m, L = 0.3 m, ℓ = r + L = 0.4 m at the reference). With
    // the crank minimal, C_d = ∂c/∂(psi, x_s) = [[−L s, −1], [−L k, 0]] (s, k = sin, cos of
    // phi + psi); scaled (rows / ℓ, the x_s column · ℓ) its LU pivots are L k/ℓ and 1, with
    // k = √(1 − (r/L)² sin² phi) on the reference branch: the figure is L k / ℓ (< 1 here).
    // Unscaled it would be L k (m/rad against 1): the generated model's coordinate units
    // (`coordinate_unit`) must reach the fixed-size closure.
    let model = AgreeSliderCrankModel::new();
    let generic = mbs_runtime::GenericModel::new(
        &mbs_spec::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/slider_crank.toml"),
        )
        .unwrap(),
    )
    .unwrap();
    let (r, l, scale) = (0.1_f64, 0.3_f64, 0.4_f64);
    assert!((model.characteristic_length() - scale).abs() < 1e-15);
    for phi in [0.0_f64, 0.7, 2.0] {
        let mut fixed = FixedPartitioning::<3, 1, 2, 1>::new(&model).unwrap();
        fixed.close_positions(&model, 0.0, &[phi]).unwrap();
        let mut runtime = mbs_runtime::Partitioning::new(&generic).unwrap();
        runtime.close_positions(&generic, 0.0, &[phi]).unwrap();
        let k = (1.0 - (r / l * phi.sin()).powi(2)).sqrt();
        let hand = l * k / scale;
        // A few roundings in the entries and one division: 1e-14.
        assert!(
            (fixed.dependent_pivot_ratio() - hand).abs() < 1e-14,
            "phi = {phi}: fixed {} vs {hand}",
            fixed.dependent_pivot_ratio()
        );
        assert!(
            (runtime.dependent_pivot_ratio() - hand).abs() < 1e-14,
            "phi = {phi}: run-time-sized {} vs {hand}",
            runtime.dependent_pivot_ratio()
        );
    }
}
