//! The fixed-size loop closure allocates nothing per call: a closed-loop right-hand side of
//! the generated pts2d through `FixedPartitioning` and through `PartitionedSystem` with it
//! (dhat's counting allocator in testing mode; its own binary, the allocator is global).

use mbs_runtime::{ConstantInputs, FixedPartitioning, OdeSystem, PartitionedSystem};

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

#[allow(dead_code)]
mod pts2d {
    include!(concat!(env!("OUT_DIR"), "/agree_pts2d.rs"));
}
use pts2d::{AgreePts2d, AgreePts2dModel};

#[test]
fn a_fixed_size_right_hand_side_allocates_nothing() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let model = AgreePts2dModel::new();
    let minimal: Vec<usize> = (0..10).filter(|&i| AgreePts2d::MINIMAL[i]).collect();
    let y: [f64; 6] = std::array::from_fn(|k| AgreePts2d::REFERENCE_COORDINATES[minimal[k]] + 1e-3);
    let yd = [0.01, -0.02, 0.003, 0.0, 0.01, -0.01];
    let u = [5003.0, 5003.0, 0.0, 1.2e4, -9479.0, 10.0, -5.0];
    let mut closure = FixedPartitioning::<10, 6, 4, 7>::new(&model).expect("sizes fit");
    let mut system = PartitionedSystem::with_closure(
        &model,
        ConstantInputs(u.to_vec()),
        FixedPartitioning::<10, 6, 4, 7>::new(&model).expect("sizes fit"),
    )
    .expect("sizes fit");
    let x: Vec<f64> = y.iter().chain(&yd).copied().collect();
    let mut dx = vec![0.0; 12];
    let mut ydd = [0.0; 6];

    let before = dhat::HeapStats::get();
    let mut sink = 0.0;
    for step in 0..3 {
        let mut moved = y;
        moved[0] += 1e-4 * f64::from(step);
        closure
            .accelerations(&model, 0.1, &moved, &yd, &u, &mut ydd)
            .expect("closes");
        system.derivative(0.1, &x, &mut dx).expect("closes");
        sink += ydd[0] + dx[6];
    }
    let after = dhat::HeapStats::get();
    assert!(sink.is_finite());
    assert_eq!(
        after.total_blocks - before.total_blocks,
        0,
        "the fixed-size closure allocated"
    );
}
