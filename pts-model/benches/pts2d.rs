//! Criterion benches of pts2d, generated vs generic on the same seeded states: each of `M^b`,
//! `k^b`, `q^b`, `c`, `C`, `γ` and all six together; one closed-loop right-hand side (minimal
//! coordinates, Newton projection included); the whole 10 s scenario. The generated model runs
//! with its fixed-size loop closure (`generated`) and with the run-time-sized one the generic
//! model uses (`generated_runtime_sized`).
//! `cargo bench -p pts-model`.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use mbs_runtime::{StaticsOptions, equilibrium};
use pts_model::bench::{
    BenchOptions, closed_states, generic_model, open_states, quantity_candidates, rhs_candidate,
    rhs_candidate_with, run_scenario, run_scenario_fixed,
};
use pts_model::model::{FixedClosure, Pts2d, Pts2dModel};

fn evaluation(c: &mut Criterion) {
    let options = BenchOptions::default();
    let generic = generic_model().expect("the shipped pts2d spec validates");
    let states = open_states(options.seed, options.states);
    for (quantity, _, mut generated, mut generic) in
        quantity_candidates(&states, &generic).expect("Eq. 4 inputs")
    {
        let mut group = c.benchmark_group(format!("pts2d/evaluate/{quantity}"));
        let mut i = 0usize;
        group.bench_function("generated", |b| {
            b.iter(|| {
                i += 1;
                generated(i)
            })
        });
        group.bench_function("generic", |b| {
            b.iter(|| {
                i += 1;
                generic(i)
            })
        });
        group.finish();
    }
}

fn rhs(c: &mut Criterion) {
    let options = BenchOptions::default();
    let generic = generic_model().expect("the shipped pts2d spec validates");
    let generated = Pts2dModel::new();
    let guess: Vec<f64> = (0..Pts2d::OPEN_COORDINATES)
        .filter(|&i| Pts2d::MINIMAL[i])
        .map(|i| Pts2d::REFERENCE_COORDINATES[i])
        .collect();
    let held = pts_model::bench::held_inputs().expect("Eq. 4 inputs");
    let rest = equilibrium(&generated, &held, &guess, StaticsOptions::default())
        .expect("the held inputs have an equilibrium");
    let states = closed_states(options.seed, options.states, &rest.minimal, 3);
    let mut group = c.benchmark_group("pts2d/closed_loop_rhs");
    let closure = FixedClosure::new(&generated).expect("pts2d sizes");
    let mut a = rhs_candidate_with(&generated, closure, &states).expect("rhs, fixed-size");
    let mut a_dynamic = rhs_candidate(&generated, &states).expect("rhs of the generated model");
    let mut b = rhs_candidate(&generic, &states).expect("rhs of the generic model");
    let mut i = 0usize;
    group.bench_function("generated", |bench| {
        bench.iter(|| {
            i += 1;
            a(i)
        })
    });
    group.bench_function("generated_runtime_sized", |bench| {
        bench.iter(|| {
            i += 1;
            a_dynamic(i)
        })
    });
    group.bench_function("generic", |bench| {
        bench.iter(|| {
            i += 1;
            b(i)
        })
    });
    group.finish();
}

fn scenario(c: &mut Criterion) {
    let generic = generic_model().expect("the shipped pts2d spec validates");
    let generated = Pts2dModel::new();
    let mut group = c.benchmark_group("pts2d/scenario_10s");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("generated", |b| {
        b.iter(|| run_scenario_fixed(&generated, 10.0).expect("scenario runs"))
    });
    group.bench_function("generated_runtime_sized", |b| {
        b.iter(|| run_scenario(&generated, 10.0).expect("scenario runs"))
    });
    group.bench_function("generic", |b| {
        b.iter(|| run_scenario(&generic, 10.0).expect("scenario runs"))
    });
    group.finish();
}

criterion_group!(benches, evaluation, rhs, scenario);
criterion_main!(benches);
