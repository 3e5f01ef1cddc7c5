//! With every damper and every input off, pts2d conserves its total energy (kinetic, gravity,
//! springs) over 10 s to 1e-9 relative at tight tolerance.
//!
//! The damping constants `d_* = sqrt(k_*)` are derived parameters; setting them overrides their
//! definitions, on the generated and on the generic model alike.

use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, Multibody, OdeSystem, PartitionedSystem,
};
use pts_model::simulation::reference_minimal;

/// The paper's horizon (s).
const HORIZON_S: f64 = 10.0;

const DAMPERS: [&str; 5] = ["d_xB", "d_zB", "d_betaB", "d_A", "d_betaA"];

fn switch_dampers_off<M: Multibody>(model: &mut M) {
    for name in DAMPERS {
        assert!(model.parameter(name).unwrap() > 0.0, "{name} is a damper");
        model.set_parameter(name, 0.0).unwrap();
        assert_eq!(model.parameter(name), Some(0.0));
    }
}

#[test]
fn undamped_unforced_pts2d_conserves_energy_generated() {
    let mut model = pts_model::solver::generated_model();
    switch_dampers_off(&mut model);
    conserves_energy(&model);
}

#[test]
fn undamped_unforced_pts2d_conserves_energy_generic() {
    let mut model = pts_model::solver::generic_model().unwrap();
    switch_dampers_off(&mut model);
    conserves_energy(&model);
}

fn conserves_energy<M: Multibody>(model: &M) {
    let inputs = vec![0.0; model.dimensions().inputs];
    let mut system = PartitionedSystem::new(model, ConstantInputs(inputs)).unwrap();
    // From the reference configuration at rest, the unsupported weight (~1.2e4 N on the 1e6
    // N/m suspension, 9.5e3 N m on 7.74e6 N m/rad) sets everything swinging by ~1 cm / 1 mrad.
    let y0 = reference_minimal(model).unwrap();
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
