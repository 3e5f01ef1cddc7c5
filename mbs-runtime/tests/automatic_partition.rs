//! Automatic coordinate partitioning (`Partitioning::automatic`): the minimal coordinates are
//! chosen from the closing Jacobian at the reference configuration. Physics does not depend on
//! the partition, so at one consistent state the automatic and the hand-flagged partitions
//! must give the same open-loop accelerations `ÿ^b`; and the chosen dependent block is
//! regular and not much worse conditioned than the hand-chosen one.

use mbs_runtime::nalgebra::DMatrix;
use mbs_runtime::{
    ClosureOptions, GenericModel, ModelNames, Multibody, Partitioning, choose_partition,
};

fn spec(relative: &str) -> mbs_spec::Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    mbs_spec::load(&path).unwrap_or_else(|e| panic!("{relative}: {e}"))
}

fn generic(relative: &str) -> GenericModel {
    GenericModel::new(&spec(relative)).unwrap()
}

/// `C` made dimensionless as the pivot figure makes it, from the spec itself: rows of length
/// conditions divided by the model's length ℓ (a rotation condition's component is named
/// `rotation about …`), columns of translational coordinates multiplied by ℓ.
fn scaled(relative: &str, model: &GenericModel, cj: &DMatrix<f64>) -> DMatrix<f64> {
    let l = model.characteristic_length();
    let kinds: Vec<_> = spec(relative).coordinates.iter().map(|c| c.kind).collect();
    DMatrix::from_fn(cj.nrows(), cj.ncols(), |r, j| {
        let row = if model.constraint_component(r).starts_with("rotation") {
            1.0
        } else {
            l
        };
        let column = match kinds[j] {
            mbs_spec::CoordinateKind::Translational => l,
            mbs_spec::CoordinateKind::Rotational => 1.0,
        };
        cj[(r, j)] * column / row
    })
}

/// `min |u_kk| / max |u_kk|` of nalgebra's LU (partial pivoting) of the dependent block.
fn lu_ratio(cj: &DMatrix<f64>, dependent: &[usize]) -> f64 {
    let q = cj.nrows();
    let u = DMatrix::from_fn(q, q, |r, k| cj[(r, dependent[k])])
        .lu()
        .u();
    let d: Vec<f64> = (0..q).map(|k| u[(k, k)].abs()).collect();
    d.iter().copied().fold(f64::INFINITY, f64::min) / d.iter().copied().fold(0.0, f64::max)
}

fn conditioning(cj: &DMatrix<f64>, dependent: &[usize]) -> f64 {
    let q = cj.nrows();
    let block = DMatrix::from_fn(q, q, |r, k| cj[(r, dependent[k])]);
    let sigma = block.singular_values();
    let (lo, hi) = sigma.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &s| {
        (lo.min(s), hi.max(s))
    });
    lo / hi
}

fn same_accelerations(spec: &str, minimal_values: &[f64], velocities: &[f64]) {
    let model = generic(spec);
    let dims = model.dimensions();
    let n = dims.open_coordinates;
    let u = vec![0.3; dims.inputs];
    let mut hand = Partitioning::new(&model).unwrap();
    let mut auto = Partitioning::automatic(&model, ClosureOptions::default()).unwrap();
    let f = dims.minimal_coordinates;
    let mut ydd = vec![0.0; f];
    hand.accelerations(&model, 0.0, minimal_values, velocities, &u, &mut ydd)
        .unwrap();
    let (yb, ydb, yddb) = (
        hand.open_coordinates().to_vec(),
        hand.open_velocities().to_vec(),
        hand.open_accelerations().to_vec(),
    );
    // The same state in the automatic partition's minimal coordinates.
    let pick = |v: &[f64]| -> Vec<f64> { auto.minimal_indices().iter().map(|&i| v[i]).collect() };
    let (y_auto, yd_auto) = (pick(&yb), pick(&ydb));
    auto.set_warm_start(&yb).unwrap();
    let mut ydd_auto = vec![0.0; f];
    auto.accelerations(&model, 0.0, &y_auto, &yd_auto, &u, &mut ydd_auto)
        .unwrap();
    let scale = yddb.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for i in 0..n {
        // Both solve the same well-conditioned linear systems at the same state: agreement to
        // rounding amplified by the conditioning (≤ 1e3 here), so 1e-9 relative to max |ÿ^b|.
        assert!(
            (auto.open_coordinates()[i] - yb[i]).abs() < 1e-11,
            "{spec}: y^b[{i}]"
        );
        assert!(
            (auto.open_accelerations()[i] - yddb[i]).abs() < 1e-9 * scale,
            "{spec}: ÿ^b[{i}] {} vs {}",
            auto.open_accelerations()[i],
            yddb[i]
        );
    }
    // Column-pivoted QR is a heuristic for the best-conditioned block (finding the best is a
    // subset search): measured, σ_min/σ_max of C_d at the reference is 0.108 automatic vs 0.300
    // by hand on pts2d, and at least the hand value on the slider-crank and the pendulum. A
    // factor 10 bounds what the heuristic may lose; a singular or near-singular pick fails.
    let mut reference = vec![0.0; n];
    model.reference_coordinates(&mut reference).unwrap();
    let mut cj = DMatrix::zeros(dims.constraints, n);
    model.closing_jacobian(&reference, &mut cj).unwrap();
    // The choice is made on the dimensionless C (`figure_scales`).
    let cj = scaled(spec, &model, &cj);
    let choice = choose_partition(&cj).unwrap();
    assert_eq!(choice.minimal, auto.minimal_indices());
    assert!(
        choice.conditioning >= 0.1 * conditioning(&cj, hand.dependent_indices()),
        "{spec}: automatic {} vs hand {}",
        choice.conditioning,
        conditioning(&cj, hand.dependent_indices())
    );
}

#[test]
fn slider_crank_automatic_partition_gives_the_same_accelerations() {
    same_accelerations("tests/specs/slider_crank.toml", &[0.7], &[2.0]);
}

#[test]
fn distance_pendulum_automatic_partition_gives_the_same_accelerations() {
    same_accelerations("tests/specs/distance_pendulum.toml", &[-0.3], &[0.9]);
}

#[test]
fn pts2d_automatic_partition_gives_the_same_accelerations() {
    let model = generic("pts-model/specs/pts2d.toml");
    let f = model.dimensions().minimal_coordinates;
    let mut reference = vec![0.0; model.dimensions().open_coordinates];
    model.reference_coordinates(&mut reference).unwrap();
    let y: Vec<f64> = (0..reference.len())
        .filter(|&i| model.is_minimal(i))
        .map(|i| reference[i] + 1e-3)
        .collect();
    assert_eq!(y.len(), f);
    same_accelerations("pts-model/specs/pts2d.toml", &y, &vec![0.01; f]);
}

/// The re-partitioning threshold against the shipped closed-loop specs: at their reference
/// configurations the spec's partition has a pivot figure (the LU pivot ratio of the
/// dimensionless `C_d`) well above `REPARTITION_THRESHOLD`, so `integrate_repartitioned` keeps
/// it there (the figure is computed independently here, from `C`, the spec's coordinate kinds
/// and flags, with nalgebra's LU).
#[test]
fn the_shipped_partitions_are_far_from_the_re_partitioning_threshold() {
    for spec in [
        "pts-model/specs/pts2d.toml",
        "tests/specs/slider_crank.toml",
        "tests/specs/distance_pendulum.toml",
    ] {
        let model = generic(spec);
        let dims = model.dimensions();
        let n = dims.open_coordinates;
        let mut reference = vec![0.0; n];
        model.reference_coordinates(&mut reference).unwrap();
        let mut cj = DMatrix::zeros(dims.constraints, n);
        model.closing_jacobian(&reference, &mut cj).unwrap();
        let dependent: Vec<usize> = (0..n).filter(|&i| !model.is_minimal(i)).collect();
        let figure = lu_ratio(&scaled(spec, &model, &cj), &dependent);
        let raw = lu_ratio(&cj, &dependent);
        let library = mbs_runtime::repartition::dependent_pivot_ratio(&model, &cj, &dependent);
        assert!(
            (library - figure).abs() <= 1e-12 * figure,
            "{library} vs {figure}"
        );
        // The closure's own figure at the reference is the same LU.
        let mut closure = Partitioning::new(&model).unwrap();
        let y: Vec<f64> = (0..n)
            .filter(|&i| model.is_minimal(i))
            .map(|i| reference[i])
            .collect();
        closure.close_positions(&model, 0.0, &y).unwrap();
        eprintln!(
            "{spec}: pivot figure {figure:.3e} (closure {:.3e}; unscaled {raw:.3e})",
            closure.dependent_pivot_ratio()
        );
        assert!(
            (closure.dependent_pivot_ratio() - figure).abs() <= 1e-12 * figure.max(1e-300) + 1e-15
        );
        assert!(
            figure > 10.0 * mbs_runtime::REPARTITION_THRESHOLD,
            "{spec}: {figure:e}"
        );
    }
}
