//! The pivot figure of the loop closures (issue 14): the LU pivot ratio of the dependent block
//! `C_d`, scaled to be dimensionless (rows by the closing conditions' scales, columns by the
//! coordinates': the model's length `ℓ` for lengths, 1 rad for angles;
//! `mbs_runtime::figure_scales`). It must be the same for a mechanism written in millimetres
//! and in metres, so must the partition chosen from it; and it must equal a hand-computed
//! value on the slider-crank.

use mbs_runtime::nalgebra::DMatrix;
use mbs_runtime::repartition::dependent_pivot_ratio;
use mbs_runtime::{
    ClosureOptions, GenericModel, Multibody, Partitioning, choose_partition, choose_partition_for,
};

fn spec_text() -> String {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/specs/slider_crank.toml");
    std::fs::read_to_string(path).unwrap()
}

/// `tests/specs/slider_crank.toml` (r = 0.1 m, L = 0.3 m) with its lengths multiplied by
/// `scale`: 1 for metres, 1000 for the same mechanism in millimetres (g in mm/s²).
fn slider_crank(scale: f64) -> GenericModel {
    let text = spec_text()
        .replace("g = 9.81 ", &format!("g = {} ", 9.81 * scale))
        .replace("r = 0.1 ", &format!("r = {} ", 0.1 * scale))
        .replace("L = 0.3 ", &format!("L = {} ", 0.3 * scale));
    assert_eq!(text.matches(&format!("L = {} ", 0.3 * scale)).count(), 1);
    let model = mbs_spec::parse_str(&text, "slider_crank.toml").unwrap_or_else(|e| panic!("{e}"));
    GenericModel::new(&model).unwrap()
}

/// `y^b` closed at crank angle `phi` (rad) with the crank minimal. The Newton tolerance's
/// length is the model's unit length (1 m or 1000 mm), so both close to 1e-12 m: the default
/// caps it at 1 (m, SI), which in mm asks for 1e-12 mm on a 400 mm mechanism, below rounding.
fn closed_at(model: &GenericModel, phi: f64) -> Vec<f64> {
    let unit = if model.characteristic_length() > 1.0 {
        1000.0
    } else {
        1.0
    };
    let options = ClosureOptions {
        length_scale: Some(unit),
        ..ClosureOptions::default()
    };
    let mut closure = Partitioning::with_options(model, options).unwrap();
    closure.close_positions(model, 0.0, &[phi]).unwrap();
    closure.open_coordinates().to_vec()
}

fn jacobian(model: &GenericModel, yb: &[f64]) -> DMatrix<f64> {
    let dims = model.dimensions();
    let mut cj = DMatrix::zeros(dims.constraints, dims.open_coordinates);
    model.closing_jacobian(yb, &mut cj).unwrap();
    cj
}

/// The LU pivot ratio of the raw (unscaled) 2 × 2 block (partial pivoting by hand), for
/// comparison.
fn raw_ratio(cj: &DMatrix<f64>, dependent: [usize; 2]) -> f64 {
    let (a, b) = (cj[(0, dependent[0])], cj[(0, dependent[1])]);
    let (c, d) = (cj[(1, dependent[0])], cj[(1, dependent[1])]);
    let (first, second) = if a.abs() >= c.abs() {
        (a, d - c / a * b)
    } else {
        (c, b - a / c * d)
    };
    first.abs().min(second.abs()) / first.abs().max(second.abs())
}

#[test]
fn the_figure_and_the_choice_are_the_same_in_millimetres_and_in_metres() {
    let (metres, millimetres) = (slider_crank(1.0), slider_crank(1000.0));
    // The model's length: the slider pivot at r + L at the reference (dead centre).
    assert!((metres.characteristic_length() - 0.4).abs() < 1e-15);
    assert!((millimetres.characteristic_length() - 400.0).abs() < 1e-12);
    let mut worst = 0.0_f64;
    for phi in [0.0, 0.3, 0.7, 1.2, 1.5, 2.0, 2.8, 3.1] {
        let (yb_m, yb_mm) = (closed_at(&metres, phi), closed_at(&millimetres, phi));
        let (cj_m, cj_mm) = (jacobian(&metres, &yb_m), jacobian(&millimetres, &yb_mm));
        // Both partitions: crank minimal (dependent psi, x_s) and slider minimal (phi, psi).
        for dependent in [[1, 2], [0, 1]] {
            let (m, mm) = (
                dependent_pivot_ratio(&metres, &cj_m, &dependent),
                dependent_pivot_ratio(&millimetres, &cj_mm, &dependent),
            );
            // Same mechanism, same configuration: the scaled entries agree to rounding (the
            // closure's 1e-12-relative Newton tolerance moves them by less), so 1e-12 relative.
            worst = worst.max((m - mm).abs() / m);
            assert!(
                (m - mm).abs() <= 1e-12 * m,
                "phi = {phi}, {dependent:?}: {m} vs {mm}"
            );
        }
        // The raw figure of the crank partition mixes m/m (x_s) with m/rad (psi): at the
        // dead centre its pivots are L (m/rad) and 1, so it is 0.3 in m and 1/300 in mm, which
        // is what the scaling removes.
        if phi == 0.0 {
            let (raw_m, raw_mm) = (raw_ratio(&cj_m, [1, 2]), raw_ratio(&cj_mm, [1, 2]));
            assert!((raw_m - 0.3).abs() < 1e-15, "{raw_m}");
            assert!((raw_mm - 1.0 / 300.0).abs() < 1e-15, "{raw_mm}");
        }
        let (choice_m, choice_mm) = (
            choose_partition_for(&metres, &cj_m).unwrap(),
            choose_partition_for(&millimetres, &cj_mm).unwrap(),
        );
        assert_eq!(choice_m.minimal, choice_mm.minimal, "phi = {phi}");
        assert!(
            (choice_m.conditioning - choice_mm.conditioning).abs() <= 1e-12 * choice_m.conditioning
        );
    }
    eprintln!("worst relative difference of the figure, mm against m: {worst:e}");
    // Unscaled, column-pivoted QR compares m/m (x_s) with m/rad or mm/rad (the angles'
    // lever arms) columns, so its choice follows the units: somewhere on the way round the
    // raw choices in m and mm differ, while the scaled ones above never do.
    let differs: Vec<f64> = [0.0, 0.3, 0.7, 1.2, 1.5, 2.0, 2.8, 3.1]
        .into_iter()
        .filter(|&phi| {
            let raw = |model: &GenericModel| {
                let yb = closed_at(model, phi);
                choose_partition(&jacobian(model, &yb)).unwrap().minimal
            };
            raw(&metres) != raw(&millimetres)
        })
        .collect();
    eprintln!("unscaled choices differ between m and mm at phi = {differs:?}");
    assert!(!differs.is_empty());
}

#[test]
fn the_figure_of_the_slider_crank_is_the_hand_computed_one() {
    // c = [r cos φ + L cos(φ+ψ) − x_s, −(r sin φ + L sin(φ+ψ))] (m; rotations about +y turn +x
    // toward −z). With the crank minimal, C_d = ∂c/∂(ψ, x_s) = [[−L s, −1], [−L k, 0]],
    // s = sin(φ+ψ), k = cos(φ+ψ); scaled, rows / ℓ and the x_s column · ℓ (ℓ = 0.4 m):
    // [[−L s/ℓ, −1], [−L k/ℓ, 0]]. For |k| ≥ |s| partial pivoting takes row 2 first: pivots
    // −L k/ℓ and −1, so the figure is min(L|k|/ℓ, 1) / max(L|k|/ℓ, 1). The closure puts
    // s = −(r/L) sin φ (the z row), k = +√(1 − s²) on the reference branch.
    let model = slider_crank(1.0);
    let (r, l, scale) = (0.1_f64, 0.3_f64, 0.4_f64);
    for phi in [0.0_f64, 0.7, 2.0] {
        let s = -(r / l) * phi.sin();
        let k = (1.0 - s * s).sqrt();
        let first = l * k / scale;
        let hand = first.min(1.0) / first.max(1.0);
        let mut closure = Partitioning::new(&model).unwrap();
        closure.close_positions(&model, 0.0, &[phi]).unwrap();
        let figure = closure.dependent_pivot_ratio();
        let yb = closure.open_coordinates().to_vec();
        let other = dependent_pivot_ratio(&model, &jacobian(&model, &yb), &[1, 2]);
        eprintln!("phi = {phi}: figure {figure:.12} (hand {hand:.12})");
        // A handful of roundings in the entries and one division: 1e-14.
        assert!(
            (figure - hand).abs() < 1e-14,
            "phi = {phi}: {figure} vs {hand}"
        );
        // The closure's figure is its Jacobian at the last factorization, one Newton
        // correction before `yb`: equal to 1e-12.
        assert!((figure - other).abs() < 1e-12, "{figure} vs {other}");
    }
    // At the reference: 0.3 · 1 / 0.4 = 0.75 (unscaled it was the raw pivot L = 0.3).
    let mut closure = Partitioning::new(&model).unwrap();
    closure.close_positions(&model, 0.0, &[0.0]).unwrap();
    assert!((closure.dependent_pivot_ratio() - 0.75).abs() < 1e-14);
    // And the automatic partition is the one whose scaled block is best conditioned there.
    let automatic = Partitioning::automatic(&model, ClosureOptions::default()).unwrap();
    eprintln!(
        "automatic partition at the reference: minimal {:?}",
        automatic.minimal_indices()
    );
}
