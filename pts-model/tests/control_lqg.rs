//! The LQG controller with the 1 Hz internal model (issue 18): its closed loop on the design
//! model (poles against the separation principle, margins at each actuator input), the
//! chapter-5 targets on the nonlinear planar model, the robustness corners and the actuator
//! bandwidth. Each target is asserted at its stated value, so a design that misses one fails.

use mbs_runtime::Multibody;
use nalgebra::DMatrix;
use pts_model::control::actuator::ActuatorParameters;
use pts_model::control::analysis::{bandwidth_stability_limit, closed_loop_poles, margins};
use pts_model::control::cancellation::cancellation_amplitudes_n;
use pts_model::control::design::DesignModel;
use pts_model::control::eigen::eigenvalues;
use pts_model::control::lqg::{Lqg, LqgWeights, design_lqg, regulator_problem};
use pts_model::control::robustness::{CABIN_MASS, Grid, STIFFNESSES, grid_factors, run_points};
use pts_model::control::simulation::{ControlOptions, simulate_controlled};
use pts_model::scenario::{eq4_inputs, input_index};
use pts_model::solver::apply_settings;
use pts_model::solver::generated_model;

/// The paper's passive RMS over 5–10 s (mg, README) and the 5× target.
const PASSIVE_RMS_MG: f64 = 14.115;
const COMFORT_LIMIT_MG: f64 = 10.0;

fn design() -> (DesignModel, Lqg) {
    let d = DesignModel::new(&generated_model(), ActuatorParameters::default(), 1e-3).unwrap();
    let l = design_lqg(&d, &LqgWeights::default()).unwrap();
    (d, l)
}

fn sorted(mut v: Vec<nalgebra::Complex<f64>>) -> Vec<nalgebra::Complex<f64>> {
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

#[test]
fn closed_loop_poles_are_the_regulator_and_filter_poles() {
    // Separation principle: the closed loop of plant and LQG has the eigenvalues of
    // Φ_a − Γ_a K (regulator, with resonators) and of Φ − L C (filter). Computed here from
    // those two small matrices and compared with the poles of the assembled closed loop, this
    // checks the controller's assembly and the eigenvalue solver at once.
    let (d, l) = design();
    let reg = regulator_problem(&d, &l.weights).unwrap();
    let regulator = &reg.a - &reg.b * &l.regulator.gain;
    let filter = &d.phi - &l.estimator_gain * &d.c;
    let mut expected = eigenvalues(&regulator).unwrap();
    expected.extend(eigenvalues(&filter).unwrap());
    let n = d.phi.nrows();
    let m = l.controller.a.nrows();
    let k = &l.controller;
    let mut a = DMatrix::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n)).copy_from(&d.phi);
    a.view_mut((0, n), (n, m)).copy_from(&(&d.gamma * &k.c));
    a.view_mut((n, 0), (m, n)).copy_from(&(&k.b * &d.c));
    a.view_mut((n, n), (m, m)).copy_from(&k.a);
    let got = sorted(eigenvalues(&a).unwrap());
    let expected = sorted(expected);
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        // Eigenvalues of a 34×34 closed loop with entries over 16 decades, against those of
        // two smaller blocks: 1e-6 absolute on |z| ≈ 1 (a pole at 1 kHz moves by 1e-6 for a
        // 0.16 mHz frequency change); measured agreement ~1e-9.
        assert!((g - e).norm() < 1e-6, "{g} vs {e}");
    }
    assert!(got.iter().all(|z| z.norm() < 1.0));
    // The controller contains the internal model: two pole pairs at e^{±j 2π 1 Hz · 1 ms}.
    let z1 = nalgebra::Complex::from_polar(1.0, 2.0 * std::f64::consts::PI * 1e-3);
    let at_1hz = eigenvalues(&k.a)
        .unwrap()
        .iter()
        .filter(|z| (*z - z1).norm() < 1e-9)
        .count();
    assert_eq!(at_1hz, 2);
}

#[test]
fn margins_meet_the_targets_at_both_actuator_inputs() {
    let (d, l) = design();
    assert!(
        closed_loop_poles(&d, &l.controller)
            .unwrap()
            .iter()
            .all(|p| p.magnitude < 1.0)
    );
    for m in margins(&d, &l.controller).unwrap() {
        // Issue 18: GM ≥ 6 dB, PM ≥ 45° (None is infinite, which also meets them).
        assert!(m.gain_margin_db.is_none_or(|g| g >= 6.0), "{m:?}");
        assert!(m.phase_margin_deg.is_none_or(|p| p >= 45.0), "{m:?}");
        // The loop is closed somewhere: a finite phase margin at a gain crossover.
        assert!(m.phase_margin_deg.is_some(), "{m:?}");
    }
}

#[test]
fn chapter5_targets_hold_on_the_nonlinear_model() {
    let (_, l) = design();
    let model = generated_model();
    let run = simulate_controlled(&model, Some(l.controller), &ControlOptions::default()).unwrap();
    let c = run.comfort();
    let peak = c.peak_abs_acc_mg_5_10.unwrap();
    let rms = c.rms_abs_acc_mg_5_10.unwrap();
    assert!(peak < COMFORT_LIMIT_MG, "peak {peak} mg");
    assert!(rms <= PASSIVE_RMS_MG / 5.0, "RMS {rms} mg");
    let limits = ActuatorParameters::default();
    let [lo, hi] = run.force_range_n();
    assert!(
        lo >= limits.force_min_n && hi <= limits.force_max_n,
        "{lo}…{hi} N"
    );
    // The actuators work: the 1 Hz cancellation needs kN-sized excursions (issue 18: about
    // 4.0 kN and 1.0 kN) — a controller that did nothing could not pass the peak test, but
    // this also catches a run that was silently passive.
    assert!(hi - lo > 1000.0, "{lo}…{hi} N");
    assert!(run.max_force_rate_n_per_s() <= limits.rate_limit_n_per_s * (1.0 + 1e-9));
}

#[test]
fn half_actuator_bandwidth_stays_stable_and_the_limit_is_where_it_fails() {
    let (d, l) = design();
    let stable_at = |b: f64| {
        let mut a = d.actuator;
        a.bandwidth_hz = b;
        closed_loop_poles(&d.with_actuator(a).unwrap(), &l.controller)
            .unwrap()
            .iter()
            .all(|p| p.magnitude < 1.0)
    };
    assert!(stable_at(10.0));
    let limit = bandwidth_stability_limit(&d, &l.controller)
        .unwrap()
        .expect("the LQG fails at some bandwidth");
    // Unstable at the reported value, stable 1 % above (the bisection stops at 0.1 %).
    assert!(!stable_at(limit), "{limit}");
    assert!(stable_at(limit * 1.01), "{limit}");
    assert!(limit < 10.0);
    // On the nonlinear model with 10 Hz actuators the cabin stays below 10 mg.
    let options = ControlOptions {
        actuator: ActuatorParameters {
            bandwidth_hz: 10.0,
            ..ActuatorParameters::default()
        },
        ..ControlOptions::default()
    };
    let run = simulate_controlled(&generated_model(), Some(l.controller), &options).unwrap();
    let peak = run.comfort().peak_abs_acc_mg_5_10.unwrap();
    assert!(peak < COMFORT_LIMIT_MG, "peak {peak} mg at 10 Hz");
}

#[test]
fn mass_and_stiffness_corners_stay_below_10_mg() {
    // The four corners of the common grid (cabin mass × one factor on all five stiffnesses,
    // each 0.8 or 1.2; the nominal is above). The full 3×3 grid and the 2⁶ independent
    // corners run in `pts control robustness [--corners]` (README); four runs keep the test
    // time down.
    let (_, l) = design();
    let build = || -> Result<Box<dyn mbs_runtime::Multibody>, pts_model::error::PtsError> {
        Ok(Box::new(generated_model()))
    };
    let corners: Vec<(f64, [f64; 5])> = grid_factors(Grid::Common)
        .into_iter()
        .filter(|(m, k)| *m != 1.0 && k[0] != 1.0)
        .collect();
    assert_eq!(corners.len(), 4);
    let points = run_points(&build, &l.controller, &corners, &ControlOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    for p in &points {
        assert!(p.peak_mg < COMFORT_LIMIT_MG, "{p:?}");
        assert!(
            p.force_range_n[0] >= 0.0 && p.force_range_n[1] <= 12_000.0,
            "{p:?}"
        );
    }
}

#[test]
fn the_cancellation_amplitudes_are_those_of_the_nonlinear_run() {
    // The linear prediction of `cancellation` against the forces the LQG (whose internal
    // model cancels the 1 Hz acceleration) really settles at on the nonlinear nominal model,
    // half the peak-to-peak over 8–10 s (11 slowest-pole time constants after the start). The
    // run cancels all but 0.22 mg of ≈ 17 mg (1.3 %), and the actuators are 20 Hz lags at
    // 1 kHz: 2 % tolerance.
    let (_, l) = design();
    let model = generated_model();
    let predicted = cancellation_amplitudes_n(&model).unwrap();
    let run = simulate_controlled(&model, Some(l.controller), &ControlOptions::default()).unwrap();
    for (i, &expected) in predicted.iter().enumerate() {
        let (lo, hi) = run
            .samples
            .iter()
            .filter(|s| s.t >= 8.0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s.forces[i]), hi.max(s.forces[i]))
            });
        let measured = 0.5 * (hi - lo);
        assert!(
            (measured / expected - 1.0).abs() < 0.02,
            "F_A{}: {measured} N in the run, {expected} N predicted",
            i + 1
        );
    }
    // Issue 18's estimate: about 4.0 kN and 1.0 kN.
    assert!((3500.0..4500.0).contains(&predicted[0]), "{predicted:?}");
    assert!((700.0..1500.0).contains(&predicted[1]), "{predicted:?}");
}

#[test]
fn corners_that_need_more_force_than_the_actuators_have_stay_below_10_mg() {
    // The corners whose complete 1 Hz cancellation needs a larger amplitude than the room
    // between the static share and 0 N, from each corner's own linearization. Without the
    // headroom governor the eight largest demands ended in a force clipped every cycle
    // (17.6…19.9 mg); with it they must stay below 10 mg inside the force limits. The four largest demands
    // run here (≈ 4 s each in the dev profile); all 64 corners run in
    // `pts control robustness --corners` (README).
    let (_, l) = design();
    let nominal = generated_model();
    let room = eq4_inputs(&nominal).unwrap()[input_index(&nominal, "F_A1").unwrap()]
        - ActuatorParameters::default().force_min_n;
    let value = |n: &str| nominal.parameter(n).unwrap();
    let mut over: Vec<(f64, (f64, [f64; 5]))> = Vec::new();
    for (mf, kf) in grid_factors(Grid::Corners) {
        let mut model = generated_model();
        let mut settings = vec![(CABIN_MASS.to_owned(), value(CABIN_MASS) * mf)];
        for (i, n) in STIFFNESSES.iter().enumerate() {
            settings.push(((*n).to_owned(), value(n) * kf[i]));
        }
        apply_settings(&mut model, &settings).unwrap();
        let need = cancellation_amplitudes_n(&model).unwrap();
        let worst = need[0].max(need[1]);
        if worst > room {
            over.push((worst, (mf, kf)));
        }
    }
    // 16 corners: all with k_xB × 0.8 and k_A × 1.2. The eight that also have k_βB × 0.8 need
    // ≈ 6.05 kN (the ones that missed); with k_βB × 1.2, ≈ 5.19 kN (they passed before, with a
    // short clamp).
    assert_eq!(over.len(), 16, "{over:?}");
    assert!(
        over.iter().all(|(_, (_, k))| k[0] == 0.8 && k[3] == 1.2),
        "{over:?}"
    );
    let large = over.iter().filter(|(need, _)| *need > 6000.0);
    assert!(large.clone().count() == 8, "{over:?}");
    assert!(large.clone().all(|(_, (_, k))| k[2] == 0.8), "{over:?}");
    over.sort_by(|a, b| b.0.total_cmp(&a.0));
    let worst: Vec<(f64, [f64; 5])> = over.iter().take(4).map(|(_, c)| *c).collect();
    let build = || -> Result<Box<dyn mbs_runtime::Multibody>, pts_model::error::PtsError> {
        Ok(Box::new(generated_model()))
    };
    let points = run_points(&build, &l.controller, &worst, &ControlOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    for p in &points {
        assert!(p.cancellation_amplitude_n[0] > room, "{p:?}");
        assert!(p.peak_mg < COMFORT_LIMIT_MG, "{p:?}");
        assert!(
            p.force_range_n[0] >= 0.0 && p.force_range_n[1] <= 12_000.0,
            "{p:?}"
        );
    }
}

#[test]
fn within_the_headroom_the_governor_leaves_the_law_alone() {
    // The nominal run never comes near the force limits (≥ 948 N of 0…12 kN), so the law
    // with the governor and the same law without it give the same run, bit for bit.
    let (_, l) = design();
    assert!(l.controller.headroom.is_some());
    let mut plain = l.controller.clone();
    plain.headroom = None;
    let model = generated_model();
    let options = ControlOptions {
        t_end: 6.0,
        ..ControlOptions::default()
    };
    let with = simulate_controlled(&model, Some(l.controller), &options).unwrap();
    let without = simulate_controlled(&model, Some(plain), &options).unwrap();
    assert_eq!(with.samples, without.samples);
}
