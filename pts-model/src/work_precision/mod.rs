//! Work–precision of the chapter-5 scenario (issue 16): the error of the state at the end of
//! the run against a tight reference, against the wall time of the run, for each integrator
//! and both loop-closure formulations, over a ladder of tolerances.
//!
//! The error of a run is the max-norm over the ten open-loop coordinates `y^b(t_end)` (m and
//! rad: the cabin and frame translations are millimetre-scale, the angles milliradian-scale,
//! so neither unit dominates) of the difference to the reference. The reference is
//! Dormand–Prince on the partitioned formulation at `rtol = 1e-13`; a second reference with
//! Radau IIA 5 at the same tolerance bounds its own error (reported beside the points: no
//! point is more accurate than that difference says). The wall time is the whole simulation
//! (starting equilibrium, integration, the comfort figures over every step, the sampled
//! outputs) at a 10 Hz output rate, one run per point, as [`crate::simulation::Trajectory`]
//! measures it; timings are only comparable within one invocation.

mod figure;

pub use figure::write as write_figure;

use mbs_runtime::Method;
use serde::Serialize;

use crate::error::PtsError;
use crate::model::Pts2dModel;
use crate::simulation::{Formulation, SimulationOptions, Trajectory, simulate_fixed};

/// Relative tolerance of the references.
pub const REFERENCE_RTOL: f64 = 1e-13;

/// Absolute tolerance as a fraction of the relative one (state units: the coordinates are
/// ~1e-3 m, so `atol = 1e-2 · rtol` keeps the absolute part from dominating).
const ATOL_PER_RTOL: f64 = 1e-2;

/// One run of the ladder.
#[derive(Clone, Debug, Serialize)]
pub struct WorkPrecisionPoint {
    /// `dopri5`, `dop853` or `radau5`.
    pub integrator: &'static str,
    /// `partitioned` or `multipliers`.
    pub formulation: &'static str,
    /// Relative tolerance asked for (the absolute one is `1e-2 ·` this).
    pub rtol: f64,
    /// Max-norm of `y^b(t_end) − y^b_ref(t_end)` (m or rad); `None` if the run failed.
    pub error: Option<f64>,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// Why the run failed, if it did.
    pub failure: Option<String>,
}

/// The ladder and its references.
#[derive(Clone, Debug, Serialize)]
pub struct WorkPrecision {
    /// End time of every run (s).
    pub t_end: f64,
    /// Max-norm difference of the Dormand–Prince and Radau5 references (m or rad): the
    /// resolution of the error axis.
    pub reference_spread: f64,
    /// Wall time of the Dormand–Prince reference (s).
    pub reference_wall_s: f64,
    /// The points, curve by curve, loosest tolerance first.
    pub points: Vec<WorkPrecisionPoint>,
}

fn options(
    t_end: f64,
    rtol: f64,
    integrator: Method,
    formulation: Formulation,
) -> SimulationOptions {
    SimulationOptions {
        t_end,
        rate_hz: 10.0,
        formulation,
        relative_tolerance: rtol,
        absolute_tolerance: ATOL_PER_RTOL * rtol,
        integrator,
    }
}

fn final_coordinates(trajectory: &Trajectory) -> Result<&[f64], PtsError> {
    trajectory
        .samples
        .last()
        .map(|s| s.coordinates.as_slice())
        .ok_or_else(|| PtsError::Usage("the run wrote no samples".into()))
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Run the ladder `tolerances` (relative) for {dopri5, dop853, radau5} × {partitioned, multipliers}
/// on `model` to `t_end`, calling `progress(label)` before each run.
///
/// # Errors
/// A failed reference run (a failed ladder point is recorded, not an error).
pub fn measure(
    model: &Pts2dModel,
    t_end: f64,
    tolerances: &[f64],
    mut progress: impl FnMut(&str),
) -> Result<WorkPrecision, PtsError> {
    progress("reference: dopri5, partitioned, rtol 1e-13");
    let reference = simulate_fixed(
        model,
        &options(
            t_end,
            REFERENCE_RTOL,
            Method::DormandPrince,
            Formulation::Partitioned,
        ),
        |_| {},
    )?;
    progress("reference: radau5, partitioned, rtol 1e-13");
    let check = simulate_fixed(
        model,
        &options(
            t_end,
            REFERENCE_RTOL,
            Method::Radau5,
            Formulation::Partitioned,
        ),
        |_| {},
    )?;
    let y_ref = final_coordinates(&reference)?;
    let reference_spread = max_difference(y_ref, final_coordinates(&check)?);
    let mut points = Vec::new();
    for formulation in [Formulation::Partitioned, Formulation::Multipliers] {
        for integrator in [Method::DormandPrince, Method::Dop853, Method::Radau5] {
            for &rtol in tolerances {
                let formulation_name = match formulation {
                    Formulation::Partitioned => "partitioned",
                    Formulation::Multipliers => "multipliers",
                };
                progress(&format!(
                    "{}, {formulation_name}, rtol {rtol:.0e}",
                    integrator.name()
                ));
                let run = simulate_fixed(
                    model,
                    &options(t_end, rtol, integrator, formulation),
                    |_| {},
                );
                points.push(match run {
                    Ok(trajectory) => WorkPrecisionPoint {
                        integrator: integrator.name(),
                        formulation: formulation_name,
                        rtol,
                        error: Some(max_difference(y_ref, final_coordinates(&trajectory)?)),
                        wall_s: trajectory.wall_s,
                        steps: trajectory.statistics.accepted,
                        evaluations: trajectory.statistics.evaluations,
                        failure: None,
                    },
                    Err(e) => WorkPrecisionPoint {
                        integrator: integrator.name(),
                        formulation: formulation_name,
                        rtol,
                        error: None,
                        wall_s: f64::NAN,
                        steps: 0,
                        evaluations: 0,
                        failure: Some(e.to_string()),
                    },
                });
            }
        }
    }
    Ok(WorkPrecision {
        t_end,
        reference_spread,
        reference_wall_s: reference.wall_s,
        points,
    })
}

impl WorkPrecision {
    /// The points as a table (one line each).
    pub fn table(&self) -> String {
        let mut out = format!(
            "work–precision of the chapter-5 scenario, 0–{} s: error = max |y^b(t_end) − \
             y^b_ref| (m or rad)\nreference: dopri5 partitioned rtol 1e-13 ({:.3} s); its \
             difference to radau5 at 1e-13: {:.2e}\n\n",
            self.t_end, self.reference_wall_s, self.reference_spread
        );
        out.push_str("integrator  formulation   rtol     error      wall (s)  steps    RHS\n");
        for p in &self.points {
            match (&p.error, &p.failure) {
                (Some(error), _) => out.push_str(&format!(
                    "{:<11} {:<13} {:<8.0e} {:<10.2e} {:<9.4} {:<8} {}\n",
                    p.integrator, p.formulation, p.rtol, error, p.wall_s, p.steps, p.evaluations
                )),
                (None, failure) => out.push_str(&format!(
                    "{:<11} {:<13} {:<8.0e} failed: {}\n",
                    p.integrator,
                    p.formulation,
                    p.rtol,
                    failure.as_deref().unwrap_or("?")
                )),
            }
        }
        out
    }

    /// The points as CSV (header with units).
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "integrator,formulation,rtol,error [m or rad],wall [s],steps,right-hand sides\n",
        );
        for p in &self.points {
            let error = p.error.map_or(String::new(), |e| format!("{e:e}"));
            let wall = if p.wall_s.is_finite() {
                format!("{:e}", p.wall_s)
            } else {
                String::new()
            };
            out.push_str(&format!(
                "{},{},{:e},{error},{wall},{},{}\n",
                p.integrator, p.formulation, p.rtol, p.steps, p.evaluations
            ));
        }
        out
    }

    /// The curves for a figure: `(label, [(wall_s, error)])`, failed and zero-error points
    /// left out (a log axis cannot show them).
    pub fn curves(&self) -> Vec<(String, Vec<(f64, f64)>)> {
        let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        for p in &self.points {
            let label = format!("{} / {}", p.integrator, p.formulation);
            let point = p
                .error
                .filter(|e| *e > 0.0 && p.wall_s > 0.0)
                .map(|e| (p.wall_s, e));
            match curves.iter_mut().find(|(l, _)| *l == label) {
                Some((_, pts)) => pts.extend(point),
                None => curves.push((label, point.into_iter().collect())),
            }
        }
        curves
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_the_max_norm_of_the_difference() {
        assert_eq!(max_difference(&[1.0, -2.0, 3.0], &[1.5, -2.0, 2.0]), 1.0);
    }

    #[test]
    fn curves_group_by_integrator_and_formulation_and_drop_unplottable_points() {
        let point = |integrator, error: Option<f64>, wall_s| WorkPrecisionPoint {
            integrator,
            formulation: "partitioned",
            rtol: 1e-6,
            error,
            wall_s,
            steps: 1,
            evaluations: 1,
            failure: None,
        };
        let wp = WorkPrecision {
            t_end: 1.0,
            reference_spread: 0.0,
            reference_wall_s: 0.0,
            points: vec![
                point("dopri5", Some(1e-6), 0.1),
                point("dopri5", None, f64::NAN),
                point("radau5", Some(0.0), 0.2),
                point("dopri5", Some(1e-8), 0.3),
            ],
        };
        let curves = wp.curves();
        assert_eq!(curves.len(), 2);
        assert_eq!(curves[0].1, vec![(0.1, 1e-6), (0.3, 1e-8)]);
        assert!(curves[1].1.is_empty());
        assert!(wp.csv().lines().nth(2).unwrap().contains(",,,"));
    }
}
