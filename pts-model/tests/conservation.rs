//! With every damper and every input off, pts2d conserves its total energy (kinetic, gravity,
//! springs) over 10 s to 1e-9 relative at tight tolerance.
//!
//! The damping constants `d_* = sqrt(k_*)` are derived parameters, which
//! `Multibody::set_parameter` rejects by design (they follow their stiffness), so the test
//! builds the model from the spec text with the five damping definitions replaced by 0.

use mbs_runtime::generic::GenericModel;
use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, Multibody, OdeSystem, PartitionedSystem,
};
use pts_model::simulation::reference_minimal;
use pts_model::solver::SPEC_SOURCE;

/// Horizon: 10 s in release builds, 1 s in debug builds (see `formulations.rs`).
const HORIZON_S: f64 = if cfg!(debug_assertions) { 1.0 } else { 10.0 };

fn undamped_model() -> GenericModel {
    let mut source = SPEC_SOURCE.to_string();
    for (name, stiffness) in [
        ("d_xB", "k_xB"),
        ("d_zB", "k_zB"),
        ("d_betaB", "k_betaB"),
        ("d_A", "k_A"),
        ("d_betaA", "k_betaA"),
    ] {
        let line = format!("{name} = \"sqrt({stiffness})\"");
        assert!(source.contains(&line), "{line} not in the spec");
        source = source.replace(&line, &format!("{name} = 0.0"));
    }
    let spec = mbs_spec::parse_str(&source, "undamped.toml").unwrap();
    GenericModel::new(&spec).unwrap()
}

#[test]
fn damping_cannot_be_set_at_run_time() {
    let mut model = pts_model::solver::generic_model().unwrap();
    let err = model.set_parameter("d_xB", 0.0).unwrap_err();
    assert!(err.to_string().contains("derived"), "{err}");
}

#[test]
fn undamped_unforced_pts2d_conserves_energy() {
    let model = undamped_model();
    assert_eq!(model.parameter("d_betaB"), Some(0.0));
    let inputs = vec![0.0; model.dimensions().inputs];
    let mut system = PartitionedSystem::new(&model, ConstantInputs(inputs)).unwrap();
    // From the reference configuration at rest, the unsupported weight (~1.2e4 N on the 1e6
    // N/m suspension, 9.5e3 N m on 7.74e6 N m/rad) sets everything swinging by ~1 cm / 1 mrad.
    let y0 = reference_minimal(&model).unwrap();
    let mut x = system.initial_state(&y0, &vec![0.0; y0.len()]).unwrap();
    let e0 = system.energy(0.0, &x).unwrap();
    let mut dopri = DormandPrince::new(
        system.dimension(),
        DormandPrinceOptions::with_tolerances(1e-10, 1e-12),
    );
    let mut states = Vec::new();
    dopri
        .integrate(&mut system, 0.0, &mut x, HORIZON_S, 0.01, |t, x| {
            states.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();
    let mut drift: f64 = 0.0;
    let mut kinetic_peak: f64 = 0.0;
    for (t, x) in &states {
        let e = system.energy(*t, x).unwrap();
        drift = drift.max((e - e0).abs());
        // V at rest position is e0; kinetic = E − V, the energy that the motion exchanges.
        let f = y0.len();
        let mut at_rest = x.clone();
        at_rest[f..2 * f].fill(0.0);
        kinetic_peak = kinetic_peak.max(e - system.energy(*t, &at_rest).unwrap());
    }
    // Relative to the larger of |E(0)| (≈ 275 J of gravity potential) and the peak kinetic
    // energy (the energy that sloshes between the forms).
    let scale = e0.abs().max(kinetic_peak);
    assert!(
        kinetic_peak > 10.0,
        "the model barely moves: {kinetic_peak} J"
    );
    assert!(drift <= 1e-9 * scale, "drift {drift:e} J of {scale} J");
    eprintln!("E0 = {e0} J, kinetic peak {kinetic_peak} J, drift {drift:e} J");
}
