//! Profiling aid (benchmark only): the phases of one closed-loop right-hand side on the
//! generated pts2d model at a fixed state (loop closure, velocities, reduced equations, solve,
//! and the model calls they make) with the run-time-sized and the fixed-size loop closure, then
//! the 10 s scenario (fixed-size closure), repeated, so that `perf record` sees mostly the
//! right-hand side.
//!
//! `cargo run --release -p pts-model --example rhs_profile [repeats]`

use pts_model::bench::run_scenario_fixed;
use pts_model::model::Pts2dModel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeats: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(20);
    let model = Pts2dModel::new();
    {
        use mbs_runtime::{Multibody, Partitioning};
        let dims = model.dimensions();
        let mut part = Partitioning::new(&model)?;
        let f = dims.minimal_coordinates;
        let minimal = part.minimal_indices().to_vec();
        let yb0 = part.open_coordinates().to_vec();
        let y: Vec<f64> = minimal.iter().map(|&i| yb0[i]).collect();
        let yd = vec![0.01; f];
        let u = vec![0.0; dims.inputs];
        let mut ydd = vec![0.0; f];
        part.accelerations(&model, 0.0, &y, &yd, &u, &mut ydd)?;
        let reps = 200_000;
        let time = |label: &str, g: &mut dyn FnMut()| {
            let start = std::time::Instant::now();
            for _ in 0..reps {
                g();
            }
            println!(
                "{label:<20} {:.1} ns",
                start.elapsed().as_secs_f64() / reps as f64 * 1e9
            );
        };
        time("close_positions", &mut || {
            part.close_positions(&model, 0.0, std::hint::black_box(&y))
                .unwrap()
        });
        time("close_velocities", &mut || {
            part.close_velocities(std::hint::black_box(&yd)).unwrap()
        });
        time("evaluate_reduced", &mut || {
            part.evaluate_reduced(&model, 0.0, std::hint::black_box(&u))
                .unwrap()
        });
        time("solve_accelerations", &mut || {
            part.solve_accelerations(0.0, std::hint::black_box(&mut ydd))
                .unwrap()
        });
        let mut c = vec![0.0; dims.constraints];
        let mut cj = nalgebra::DMatrix::zeros(dims.constraints, dims.open_coordinates);
        let mut ev = mbs_runtime::Evaluation::new(dims);
        let mut fixed = pts_model::model::FixedClosure::new(&model)?;
        fixed.accelerations(&model, 0.0, &y, &yd, &u, &mut ydd)?;
        time("fixed close_positions", &mut || {
            fixed
                .close_positions(&model, 0.0, std::hint::black_box(&y))
                .unwrap()
        });
        time("fixed close_velocities", &mut || {
            fixed.close_velocities(std::hint::black_box(&yd)).unwrap()
        });
        time("fixed evaluate_reduced", &mut || {
            fixed
                .evaluate_reduced(&model, 0.0, std::hint::black_box(&u))
                .unwrap()
        });
        time("fixed solve_accelerations", &mut || {
            fixed
                .solve_accelerations(0.0, std::hint::black_box(&mut ydd))
                .unwrap()
        });
        time("model c", &mut || {
            model
                .closing_conditions(std::hint::black_box(&yb0), &mut c)
                .unwrap()
        });
        time("model C", &mut || {
            model
                .closing_jacobian(std::hint::black_box(&yb0), &mut cj)
                .unwrap()
        });
        time("model evaluate", &mut || {
            model
                .evaluate(std::hint::black_box(&yb0), &yb0, &u, 0.0, &mut ev)
                .unwrap()
        });
    }
    let mut best = f64::INFINITY;
    let mut calls = 0;
    for _ in 0..repeats {
        let (seconds, _steps, evaluations) = run_scenario_fixed(&model, 10.0)?;
        best = best.min(seconds);
        calls = evaluations;
    }
    println!(
        "scenario 10 s: best {best:.4} s over {repeats} runs, {calls} rhs calls, {:.0} ns per call",
        best / calls as f64 * 1e9
    );
    Ok(())
}
