//! The generic solver is a fair baseline: once built, its calls allocate nothing. The heap is
//! counted by dhat's global allocator. The file runs without the libtest harness
//! (`harness = false`), so no other thread allocates while the heap is counted.

mod generic_support;

use generic_support::*;
use mbs_runtime::{Evaluation, Multibody, ResidualJacobians};
use nalgebra::DMatrix;

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

fn main() {
    let _profiler = dhat::Profiler::builder().testing().build();
    // The kitchen sinks, and a model whose loads read named kinematic quantities (deflections
    // and their rates, point positions and velocities; a prescribed base).
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/specs/kinematic_force_laws.toml"
    );
    let kinematic =
        mbs_runtime::GenericModel::new(&mbs_spec::load(std::path::Path::new(spec)).unwrap())
            .unwrap();
    let models = [
        planar_kitchen_sink().build(),
        spatial_kitchen_sink().build(),
        kinematic,
    ];
    for mut model in models {
        let d = model.dimensions();
        let n = d.open_coordinates;
        let mut rng = Rng(41);
        let (y, yd, ydd) = (
            rng.vector(n, -1.0, 1.0),
            rng.vector(n, -1.0, 1.0),
            rng.vector(n, -1.0, 1.0),
        );
        let u = rng.vector(d.inputs, -1.0, 1.0);
        let mut eval = Evaluation::new(d);
        let mut jac = ResidualJacobians::new(d);
        let mut out = vec![0.0; d.outputs];
        let mut c = vec![0.0; d.constraints];
        let mut cj = DMatrix::zeros(d.constraints, n);

        let before = dhat::HeapStats::get();
        for _ in 0..10 {
            model.evaluate(&y, &yd, &u, 0.5, &mut eval).unwrap();
        }
        let after_evaluate = dhat::HeapStats::get();
        model.outputs(&y, &yd, &ydd, &mut out).unwrap();
        model.closing_conditions(&y, &mut c).unwrap();
        model.closing_jacobian(&y, &mut cj).unwrap();
        let energy = model.potential_energy(&y).unwrap();
        model
            .residual_jacobians(&y, &yd, &ydd, &u, 0.5, &mut jac)
            .unwrap();
        let after_all = dhat::HeapStats::get();

        assert_eq!(
            after_evaluate.total_blocks, before.total_blocks,
            "evaluate allocated"
        );
        assert_eq!(
            after_all.total_blocks, before.total_blocks,
            "a call allocated"
        );
        // The calls did real work.
        assert!(eval.mass_matrix[(0, 0)] > 0.0 && energy.is_finite());
        assert!(jac.d_coordinates.iter().any(|&x| x != 0.0));
        if model.parameter("stiff").is_some() {
            let before = dhat::HeapStats::get();
            model.set_parameter("stiff", 700.0).unwrap();
            assert_eq!(
                dhat::HeapStats::get().total_blocks,
                before.total_blocks,
                "set_parameter allocated"
            );
        }
    }
    println!(
        "generic_allocations: evaluate, outputs, closing_*, potential_energy, residual_jacobians and set_parameter allocate nothing"
    );
}
