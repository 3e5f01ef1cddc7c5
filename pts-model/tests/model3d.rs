//! Checks of the spatial model pts3d (MODEL3D.md): the generated code against the generic
//! solver, the statics against Eq. 4 and the total weight, energy conservation with the
//! dampers off and the loop residual along that run.

use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, Evaluation, Multibody, OdeSystem,
    PartitionedSystem,
};
use pts_model::model3d::statics::{holding_inputs, total_weight};
use pts_model::model3d::{Pts3dModel, generic_model};
use pts_model::simulation::reference_minimal;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `max_i |a_i − b_i| / max(1, max_i |b_i|)`: the error relative to the quantity's scale.
fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn generated_matches_generic_at_1000_seeded_states() {
    let generated = Pts3dModel::new();
    let generic = generic_model().unwrap();
    let dims = generated.dimensions();
    assert_eq!(dims, generic.dimensions());
    assert_eq!(
        (
            dims.open_coordinates,
            dims.minimal_coordinates,
            dims.constraints,
            dims.inputs
        ),
        (30, 18, 12, 18)
    );
    let mut reference = vec![0.0; dims.open_coordinates];
    generated.reference_coordinates(&mut reference).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let (mut a, mut b) = (Evaluation::new(dims), Evaluation::new(dims));
    let mut worst = [0.0_f64; 6];
    for _ in 0..1000 {
        // States around the reference: ±0.05 m / rad (the sledge's travel anywhere in ±50 m),
        // velocities ±0.5, inputs of the size of the Eq. 4 ones.
        let y: Vec<f64> = reference
            .iter()
            .enumerate()
            .map(|(i, r)| {
                r + if i == 2 {
                    rng.random_range(-50.0..50.0)
                } else {
                    rng.random_range(-0.05..0.05)
                }
            })
            .collect();
        let yd: Vec<f64> = (0..dims.open_coordinates)
            .map(|_| rng.random_range(-0.5..0.5))
            .collect();
        let u: Vec<f64> = (0..dims.inputs)
            .map(|_| rng.random_range(-1e4..1e4))
            .collect();
        let t = rng.random_range(0.0..10.0);
        generated.evaluate(&y, &yd, &u, t, &mut a).unwrap();
        generic.evaluate(&y, &yd, &u, t, &mut b).unwrap();
        let errors = [
            relative_error(a.mass_matrix.as_slice(), b.mass_matrix.as_slice()),
            relative_error(a.k.as_slice(), b.k.as_slice()),
            relative_error(a.q.as_slice(), b.q.as_slice()),
            relative_error(a.c.as_slice(), b.c.as_slice()),
            relative_error(a.closing_jacobian.as_slice(), b.closing_jacobian.as_slice()),
            relative_error(a.gamma.as_slice(), b.gamma.as_slice()),
        ];
        for (w, e) in worst.iter_mut().zip(errors) {
            *w = w.max(e);
        }
    }
    // Two evaluations of the same formulas in different orders (symbolic CSE vs numeric
    // assembly): rounding of terms up to ~1e6 × 0.05 (spring forces), i.e. ~1e-13 of the
    // largest entry; 1e-10 leaves three digits of margin and catches any wrong term.
    eprintln!("worst relative errors M, k, q, c, C, γ: {worst:?}");
    for (name, e) in ["M", "k", "q", "c", "C", "gamma"].iter().zip(worst) {
        assert!(e <= 1e-10, "{name}: generated vs generic {e:e}");
    }
}

#[test]
fn statics_reduce_to_eq4_and_the_motor_holds_the_total_weight() {
    for model in [
        Box::new(Pts3dModel::new()) as Box<dyn Multibody>,
        Box::new(generic_model().unwrap()),
    ] {
        let p = |n: &str| model.parameter(n).unwrap();
        let held = holding_inputs(model.as_ref()).unwrap();
        let (g, m_b, m_c, m_a) = (p("g"), p("m_b"), p("m_c"), p("m_A"));
        // Eq. 4 (MODEL.md) in the symmetric spec; each planar actuator is a pair.
        let pair = (m_c / 2.0 + m_a) * g;
        let f_bz = (m_c + m_b + 2.0 * m_a) * g;
        let t_b = -g * (m_b * p("x_Cb") + (m_c + 2.0 * m_a) * p("x_B0"));
        let weight = (p("m_s") + m_b + m_c + 2.0 * m_a) * g;
        assert!((pair - 5003.1).abs() < 1e-9 && (t_b + 9479.403).abs() < 1e-6);
        let expected = [
            ("F_A1a", pair / 2.0),
            ("F_A1b", pair / 2.0),
            ("F_A2a", pair / 2.0),
            ("F_A2b", pair / 2.0),
            ("F_bx", 0.0),
            ("F_by", 0.0),
            ("F_bz", f_bz),
            ("T_bx", 0.0),
            ("T_b", t_b),
            ("T_bz", 0.0),
            ("F_m", weight),
        ];
        assert_eq!(total_weight(model.as_ref()).unwrap(), weight);
        // Least squares on a 13 × 11 system with entries ≤ ~1 m lever arms: rounding ~1e-12 of
        // the largest input (1.4e4 N); 1e-8 N m is far below any wrong lever arm or sign.
        for (name, value) in expected {
            let got = held.get(name).unwrap();
            assert!(
                (got - value).abs() <= 1e-8 * weight,
                "{name}: {got} vs {value}"
            );
        }
        assert!(held.residual <= 1e-9 * weight, "residual {}", held.residual);
    }
}

/// The dampers of pts3d (all derived `d = √k`).
const DAMPERS: [&str; 11] = [
    "d_Gx",
    "d_Gy",
    "d_xB",
    "d_yB",
    "d_zB",
    "d_alphaB",
    "d_betaB",
    "d_gammaB",
    "d_Ai",
    "d_betaAi",
    "d_alphaAi",
];

fn conserves_energy_with_closed_loops<M: Multibody>(model: &M) {
    let dims = model.dimensions();
    // All inputs off (the sledge falls freely along its guides: gravity does work, the
    // potential energy accounts for it).
    let mut system = PartitionedSystem::new(model, ConstantInputs(vec![0.0; dims.inputs])).unwrap();
    let y0 = reference_minimal(model).unwrap();
    // A spatial push: every minimal velocity seeded in ±0.05 (m/s, rad/s).
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let v0: Vec<f64> = (0..y0.len())
        .map(|_| rng.random_range(-0.05..0.05))
        .collect();
    let mut x = system.initial_state(&y0, &v0).unwrap();
    let e0 = system.energy(0.0, &x).unwrap();
    let mut dopri = DormandPrince::new(
        system.dimension(),
        DormandPrinceOptions::with_tolerances(1e-10, 1e-12),
    );
    let mut states = Vec::new();
    dopri
        .integrate(&mut system, 0.0, &mut x, 1.0, 0.01, |t, x| {
            states.push((t, x.to_vec()));
            Ok(())
        })
        .unwrap();
    let (mut drift, mut residual, mut kinetic_peak) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut outputs = vec![0.0; dims.outputs];
    let mut c = vec![0.0; dims.constraints];
    let f = y0.len();
    for (t, x) in &states {
        let e = system.energy(*t, x).unwrap();
        drift = drift.max((e - e0).abs());
        let mut at_rest = x.clone();
        at_rest[f..2 * f].fill(0.0);
        kinetic_peak = kinetic_peak.max(e - system.energy(*t, &at_rest).unwrap());
        system.outputs(*t, x, &mut outputs).unwrap();
        let open = system.closure().open_coordinates().to_vec();
        model.closing_conditions(&open, &mut c).unwrap();
        residual = c.iter().fold(residual, |m, v| m.max(v.abs()));
    }
    // 1 s of free fall: ½ m v² ≈ 7e4 J of kinetic energy exchanged with gravity. At rtol 1e-10
    // the drift stays below 1e-9 of it; a missing or wrong force term (a coupling's energy, a
    // load that does work) would show as a drift of its whole work.
    let scale = e0.abs().max(kinetic_peak);
    assert!(
        kinetic_peak > 1e4,
        "the model barely moves: {kinetic_peak} J"
    );
    assert!(drift <= 1e-9 * scale, "drift {drift:e} J of {scale} J");
    // Loop closure by Newton to its tolerance at every sample: ≤ 1e-10 m.
    assert!(residual <= 1e-10, "closing residual {residual:e} m");
    eprintln!(
        "E0 = {e0} J, kinetic peak {kinetic_peak} J, drift {drift:e} J, residual {residual:e} m"
    );
}

#[test]
fn undamped_unforced_pts3d_conserves_energy_and_keeps_its_loops_closed() {
    let mut model = Pts3dModel::new();
    for name in DAMPERS {
        assert!(model.parameter(name).unwrap() > 0.0, "{name} is a damper");
        model.set_parameter(name, 0.0).unwrap();
    }
    // The travel loop is a load (it does work, it is not in the potential energy): off.
    model.set_parameter("k_m", 0.0).unwrap();
    model.set_parameter("d_m", 0.0).unwrap();
    conserves_energy_with_closed_loops(&model);
}
