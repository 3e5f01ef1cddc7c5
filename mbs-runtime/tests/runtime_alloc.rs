//! One integration step allocates nothing: RK4, Dormand–Prince 5(4), DOP853 and SDIRK3 steps on the
//! closed-loop partitioned system and on the multiplier system, counted by a global allocator.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use mbs_runtime::{
    Dop853, Dop853Options, DormandPrince, DormandPrinceOptions, LinearFilter, MultiplierSystem,
    OdeSystem, PartitionedSystem, Rk4, Scenario, Sdirk3, SdirkOptions,
};

// dhat's allocator counts every block; the workspace forbids `unsafe`, so no hand-written
// `GlobalAlloc` here.
#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

/// Blocks allocated while `f` runs, the fewest of three runs. The counter is process-wide, so
/// an allocation by another thread (the test harness's) counts too: this test failed once on
/// a loaded machine and never reproduced. A one-off foreign allocation spoils at most one
/// run, while an allocation of the step itself shows in all three.
fn allocations(mut f: impl FnMut()) -> u64 {
    (0..3)
        .map(|_| {
            let before = dhat::HeapStats::get().total_blocks;
            f();
            dhat::HeapStats::get().total_blocks - before
        })
        .min()
        .unwrap_or(0)
}

fn scenario() -> Scenario {
    let filter = LinearFilter::from_transfer_function(&[517.8], &[1.0, 15.0, 75.0, 125.0]).unwrap();
    Scenario::new(vec![0.0])
        .with_filtered_signal(0, filter, |t| 0.05 * (2.0 * std::f64::consts::PI * t).sin())
        .unwrap()
}

#[test]
fn integration_steps_do_not_allocate() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let model = SliderCrank::standard();
    let mut sys = PartitionedSystem::new(&model, scenario()).unwrap();
    let mut x = sys.initial_state(&[0.3], &[2.0]).unwrap();
    let n = x.len();

    let mut rk4 = Rk4::new(n);
    rk4.step(&mut sys, 0.0, &mut x, 1e-3).unwrap(); // warm-up (nothing lazily allocated)
    let count = allocations(|| rk4.step(&mut sys, 1e-3, &mut x, 1e-3).unwrap());
    assert_eq!(count, 0, "RK4 step on the partitioned system allocated");

    let mut dp = DormandPrince::new(n, DormandPrinceOptions::with_tolerances(1e-10, 1e-12));
    dp.start(&mut sys, 0.0, &x).unwrap();
    let mut dense = vec![0.0; n];
    let count = allocations(|| {
        let t = dp.step(&mut sys, 1.0).unwrap();
        dp.dense_output(0.5 * t, &mut dense);
    });
    assert_eq!(
        count, 0,
        "Dormand–Prince step on the partitioned system allocated"
    );
    assert!(dp.time() > 0.0);

    let mut dop = Dop853::new(n, Dop853Options::with_tolerances(1e-10, 1e-12));
    dop.start(&mut sys, 0.0, &x).unwrap();
    let count = allocations(|| {
        let t = dop.step(&mut sys, 1.0).unwrap();
        dop.dense_output(0.5 * t, &mut dense);
    });
    assert_eq!(count, 0, "DOP853 step on the partitioned system allocated");
    assert!(dop.time() > 0.0);

    let mut sdirk = Sdirk3::new(n, SdirkOptions::default());
    let count = allocations(|| sdirk.step(&mut sys, 0.0, &mut x, 1e-3).unwrap());
    assert_eq!(count, 0, "SDIRK3 step allocated");

    // The multiplier formulation, with projection after the step.
    let yb = sys.closure().open_coordinates().to_vec();
    let ydb = sys.closure().open_velocities().to_vec();
    let mut mult = MultiplierSystem::new(&model, scenario()).unwrap();
    let mut xm = mult.initial_state(&yb, &ydb).unwrap();
    let mut rk4m = Rk4::new(xm.len());
    let count = allocations(|| rk4m.step(&mut mult, 0.0, &mut xm, 1e-3).unwrap());
    assert_eq!(count, 0, "RK4 step on the multiplier system allocated");
    let mut dpm = DormandPrince::new(xm.len(), DormandPrinceOptions::default());
    dpm.start(&mut mult, 0.0, &xm).unwrap();
    let count = allocations(|| {
        dpm.step(&mut mult, 1.0).unwrap();
    });
    assert_eq!(
        count, 0,
        "Dormand–Prince step on the multiplier system allocated"
    );
    // DOP853 with the projection of the multiplier formulation after the step.
    let mut dopm = Dop853::new(xm.len(), Dop853Options::default());
    dopm.start(&mut mult, 0.0, &xm).unwrap();
    let count = allocations(|| {
        dopm.step(&mut mult, 1.0).unwrap();
    });
    assert_eq!(count, 0, "DOP853 step on the multiplier system allocated");

    // The counter works: an allocation is seen.
    assert!(allocations(|| drop(std::hint::black_box(vec![1.0_f64; 8]))) >= 1);
    let mut dx = vec![0.0; n];
    assert!(sys.derivative(0.0, &x, &mut dx).is_ok());
}
