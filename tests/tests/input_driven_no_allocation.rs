//! A closed loop that inputs drive allocates nothing per right-hand side: the generated
//! input-driven slider-crank (`specs/input_driven_slider_crank.toml`) through the input-taking
//! closure methods, `FixedPartitioning::accelerations` and `PartitionedSystem` with either
//! closure (the inputs asked before and after the loops close) (dhat's counting allocator in
//! testing mode; its own binary, the allocator is global).

use mbs_runtime::nalgebra::DMatrix;
use mbs_runtime::{ConstantInputs, FixedPartitioning, Multibody, OdeSystem, PartitionedSystem};

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

#[allow(dead_code)]
mod crank {
    include!(concat!(
        env!("OUT_DIR"),
        "/agree_input_driven_slider_crank.rs"
    ));
}
use crank::AgreeInputDrivenSliderCrankModel as Crank;

#[test]
fn an_input_driven_closed_loop_allocates_nothing() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let model = Crank::new();
    // The crank commanded at 0.3 rad, turning at 12 rad/s and accelerating at 5 rad/s².
    let u = [0.1, 0.3, 12.0, 5.0];
    let mut closure = FixedPartitioning::<3, 1, 2, 4>::new(&model).expect("sizes fit");
    let mut fixed_system = PartitionedSystem::with_closure(
        &model,
        ConstantInputs(u.to_vec()),
        FixedPartitioning::<3, 1, 2, 4>::new(&model).expect("sizes fit"),
    )
    .expect("sizes fit");
    let mut system = PartitionedSystem::new(&model, ConstantInputs(u.to_vec())).expect("fits");
    let (mut c, mut cj) = ([0.0; 2], DMatrix::zeros(2, 3));
    let x = [0.2, -0.5];
    let mut dx = [0.0; 2];
    let mut ydd = [0.0];

    let before = dhat::HeapStats::get();
    let mut sink = 0.0;
    for step in 0..3 {
        let theta = 0.2 + 1e-3 * f64::from(step);
        let yb = [-0.5, 0.38, theta];
        model
            .closing_conditions_with_inputs(&yb, &u, 0.1, &mut c)
            .expect("sizes");
        model
            .closing_jacobian_with_inputs(&yb, &u, 0.1, &mut cj)
            .expect("sizes");
        model
            .closing_rate_with_inputs(&yb, &u, 0.1, &mut c)
            .expect("sizes");
        closure
            .accelerations(&model, 0.1, &[theta], &[-0.5], &u, &mut ydd)
            .expect("closes");
        fixed_system.derivative(0.1, &x, &mut dx).expect("closes");
        sink += ydd[0] + dx[1];
        system.derivative(0.1, &x, &mut dx).expect("closes");
        sink += dx[1] + c[0] + cj[(0, 0)];
    }
    let after = dhat::HeapStats::get();
    assert!(sink.is_finite());
    assert_eq!(
        after.total_blocks - before.total_blocks,
        0,
        "the input-driven closed loop allocated"
    );
}
