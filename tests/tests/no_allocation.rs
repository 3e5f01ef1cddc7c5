//! A counting global allocator (dhat's, in testing mode: the workspace forbids the `unsafe impl
//! GlobalAlloc` a hand-written one needs) proves that evaluating every generated function — the
//! fixed-size associated functions and the `Multibody` methods into buffers allocated
//! beforehand — allocates nothing. Its own file: the allocator is global to the test binary.

use mbs_runtime::{Evaluation, Multibody, ResidualJacobians};

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

// The test calls a part of the API per function; the rest is compiled all the same.
#[allow(dead_code)]
mod pts {
    include!(concat!(env!("OUT_DIR"), "/pts2d.rs"));
}

use pts::{Pts2d, Pts2dEvaluation, Pts2dModel, Pts2dPreparedParameters, Pts2dResidualJacobians};

#[test]
fn evaluating_every_generated_function_allocates_nothing() {
    let _profiler = dhat::Profiler::builder().testing().build();

    // Buffers first: these allocate (the trait's buffers are nalgebra matrices).
    let model = Pts2dModel::new();
    let dims = model.dimensions();
    let mut evaluation = Evaluation::new(dims);
    let mut jacobians = ResidualJacobians::new(dims);
    let mut closing_jacobian =
        mbs_runtime::nalgebra::DMatrix::zeros(dims.constraints, dims.open_coordinates);
    let mut c = vec![0.0; dims.constraints];
    let mut out = vec![0.0; dims.outputs];
    let p = Pts2dPreparedParameters::default();
    let mut y = Pts2d::REFERENCE_COORDINATES;
    y[2] = 0.01;
    y[7] = -0.02;
    let yd = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1, 0.02, 0.3, -0.01, 0.2];
    let ydd = [0.5; 10];
    let u = [5003.0, 5003.0, 0.0, 1.2e4, -9479.0, 100.0, 10.0];

    // The fewest blocks of three rounds: the counter is process-wide, so a one-off allocation
    // of another thread (the harness's "running for over 60 seconds" under load) spoils at
    // most one round, while the generated code's own would show in all three.
    let mut fewest = u64::MAX;
    let mut sink = 0.0;
    for _ in 0..3 {
        let before = dhat::HeapStats::get().total_blocks;
        let mut m = [[0.0; 10]; 10];
        Pts2d::mass_matrix(&p, &y, &mut m);
        let mut k = [0.0; 10];
        Pts2d::k(&p, &y, &yd, &mut k);
        let mut q = [0.0; 10];
        Pts2d::q(&p, &y, &yd, &u, 0.5, &mut q);
        let mut cc = [0.0; 4];
        Pts2d::closing_conditions(&p, &y, &mut cc);
        let mut cj = [[0.0; 10]; 4];
        Pts2d::closing_jacobian(&p, &y, &mut cj);
        let mut gamma = [0.0; 4];
        Pts2d::gamma(&p, &y, &yd, &mut gamma);
        let mut e = Pts2dEvaluation::ZERO;
        Pts2d::evaluate(&p, &y, &yd, &u, 0.5, &mut e);
        let mut o = [0.0; 6];
        Pts2d::outputs(&p, &y, &yd, &ydd, &mut o);
        sink += Pts2d::potential_energy(&p, &y);
        let mut r = Pts2dResidualJacobians::ZERO;
        Pts2d::residual_jacobians(&p, &y, &yd, &ydd, &u, 0.5, &mut r);
        sink += m[0][0] + k[0] + q[0] + cc[0] + cj[0][0] + gamma[0] + e.k[0] + o[0];
        sink += r.d_coordinates[0][0];

        model
            .evaluate(&y, &yd, &u, 0.5, &mut evaluation)
            .expect("sizes match");
        model.closing_conditions(&y, &mut c).expect("sizes match");
        model
            .closing_jacobian(&y, &mut closing_jacobian)
            .expect("sizes match");
        model.outputs(&y, &yd, &ydd, &mut out).expect("sizes match");
        sink += model.potential_energy(&y).expect("sizes match");
        model
            .residual_jacobians(&y, &yd, &ydd, &u, 0.5, &mut jacobians)
            .expect("sizes match");
        sink += model.parameter("I_A").expect("derived parameter exists");
        fewest = fewest.min(dhat::HeapStats::get().total_blocks - before);
    }
    let after = dhat::HeapStats::get();
    assert_eq!(
        fewest, 0,
        "generated code allocated {fewest} blocks in each of three rounds"
    );
    assert!(sink.is_finite());
    // Sanity: the counter does count.
    let v = vec![1u8; 16];
    assert_eq!(dhat::HeapStats::get().total_blocks, after.total_blocks + 1);
    drop(v);
}
