//! `pts bench`: the pts2d figures of the generated code against the generic solver, side by side
//! in one process (interleaved batches, many rounds, medians), in well under a minute.
//!
//! # Contract with the CLI (`pts bench [--json]`)
//! ```ignore
//! let report = pts_model::bench::run_bench(&pts_model::bench::BenchOptions::default())?;
//! if json { println!("{}", serde_json::to_string_pretty(&report)?) } else { print!("{}", report.table()) }
//! ```
//! `run_bench(&BenchOptions) -> Result<BenchReport, BenchError>`; [`BenchReport`] serialises
//! with the fields `eval_ns_generated`, `eval_ns_generic`, `eval_ratio`, `rhs_ratio`,
//! `scenario_ratio` (and the details next to them).
//!
//! # What is measured
//! - Per evaluation at seeded states near the reference configuration: `M^b`, `k^b`, `q^b`,
//!   `c`, `C`, `γ` each, and all six together. Generated: the emitted fixed-size functions
//!   (`Pts2d::mass_matrix`, …, `Pts2d::evaluate`). Generic: `GenericModel` computes `M^b`,
//!   `k^b`, `q^b` and `γ` only all at once (`Multibody::evaluate`), so for those four the
//!   generic figure is its full evaluation; `c` and `C` have their own entry points
//!   (`closing_conditions`, `closing_jacobian`). The headline `eval_*` numbers are "all six".
//! - One closed-loop right-hand side in minimal coordinates (`PartitionedSystem::derivative`:
//!   Newton projection of the dependent coordinates, velocities, reduced equations, solve) at
//!   seeded states near the equilibrium.
//! - The whole 10 s scenario of `MODEL.md` (Dormand–Prince 5(4), tolerances 1e-8/1e-10,
//!   samples every 10 ms, from the static equilibrium for the held inputs): the same
//!   [`RailDisturbance`] that `pts simulate` runs.

use std::time::{Duration, Instant};

use mbs_runtime::{
    DormandPrince, DormandPrinceOptions, Evaluation, GenericModel, LoopClosure, Multibody,
    OdeSystem, PartitionedSystem, Partitioning, RuntimeError, StaticsOptions, equilibrium,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::error::PtsError;
use crate::model::{FixedClosure, Pts2d, Pts2dEvaluation, Pts2dModel, Pts2dPreparedParameters};
use crate::scenario::{RailDisturbance, eq4_inputs};

const SPEC: &str = include_str!("../specs/pts2d.toml");
const N: usize = Pts2d::OPEN_COORDINATES;
const NC: usize = Pts2d::CONSTRAINTS;
const NU: usize = Pts2d::INPUTS;

/// Settings of [`run_bench`].
#[derive(Clone, Debug, PartialEq)]
pub struct BenchOptions {
    /// Seed of the random states.
    pub seed: u64,
    /// Number of distinct states cycled through.
    pub states: usize,
    /// Interleaved rounds per comparison (the medians are over these).
    pub rounds: usize,
    /// Duration of one timed batch.
    pub batch: Duration,
    /// Runs of the whole scenario per side.
    pub scenario_runs: usize,
    /// Scenario length (s).
    pub duration: f64,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            seed: 0x7074_735f_6265_6e63,
            states: 64,
            rounds: 21,
            batch: Duration::from_millis(20),
            scenario_runs: 5,
            duration: 10.0,
        }
    }
}

/// Why the benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The shipped spec did not validate.
    #[error("pts2d spec: {0}")]
    Spec(String),
    /// The generic solver refused the model.
    #[error("generic solver: {0}")]
    Generic(#[from] mbs_runtime::GenericError),
    /// Simulation or statics failed.
    #[error("runtime: {0}")]
    Runtime(#[from] RuntimeError),
    /// The scenario could not be built for the model (missing input, bad filter).
    #[error("scenario: {0}")]
    Scenario(#[from] PtsError),
    /// A timed call failed (non-finite result).
    #[error("benchmark `{0}` produced a non-finite result")]
    NonFinite(String),
}

/// One quantity, generated vs generic.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuantityTiming {
    /// `M`, `k`, `q`, `c`, `C`, `gamma` or `all`.
    pub quantity: &'static str,
    /// Generated, ns per call (median).
    pub ns_generated: f64,
    /// Generic, ns per call (median).
    pub ns_generic: f64,
    /// `ns_generic / ns_generated`.
    pub ratio: f64,
    /// What the generic figure measures.
    pub generic_call: &'static str,
}

/// The report: medians and ratios (generic / generated, so > 1 means generated is faster).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchReport {
    /// Generated `Pts2d::evaluate` (all six quantities), ns per call.
    pub eval_ns_generated: f64,
    /// Generic `Multibody::evaluate`, ns per call.
    pub eval_ns_generic: f64,
    /// `eval_ns_generic / eval_ns_generated`.
    pub eval_ratio: f64,
    /// Generated through the `Multibody` trait (copies into `DMatrix` buffers), ns per call.
    pub eval_ns_generated_trait: f64,
    /// One closed-loop right-hand side, generated model with the fixed-size loop closure
    /// (`FixedPartitioning`), ns per call.
    pub rhs_ns_generated: f64,
    /// The same with the run-time-sized loop closure (`Partitioning`, as the generic model
    /// uses), ns per call.
    pub rhs_ns_generated_dynamic: f64,
    /// One closed-loop right-hand side, generic model, ns per call.
    pub rhs_ns_generic: f64,
    /// `rhs_ns_generic / rhs_ns_generated`.
    pub rhs_ratio: f64,
    /// The whole scenario, generated with the fixed-size loop closure (s, median).
    pub scenario_s_generated: f64,
    /// The whole scenario, generated with the run-time-sized loop closure (s, median).
    pub scenario_s_generated_dynamic: f64,
    /// The whole scenario, generic (s, median).
    pub scenario_s_generic: f64,
    /// `scenario_s_generic / scenario_s_generated`.
    pub scenario_ratio: f64,
    /// Accepted integrator steps of one scenario run (generated; generic in parentheses of the
    /// table).
    pub scenario_steps_generated: usize,
    /// Accepted integrator steps of one generic scenario run.
    pub scenario_steps_generic: usize,
    /// Right-hand-side evaluations of one scenario run (generated).
    pub scenario_rhs_calls: usize,
    /// Each quantity.
    pub quantities: Vec<QuantityTiming>,
    /// Rounds per median.
    pub rounds: usize,
    /// Seed of the states.
    pub seed: u64,
    /// Wall time of the whole benchmark (s).
    pub total_s: f64,
}

/// A timed call on state `i`, returning a checksum that must be finite.
pub type Candidate<'a> = Box<dyn FnMut(usize) -> f64 + 'a>;

// The interleaved-median timer below is the same method as `mbs-bench`'s `timing` module; it is
// repeated here (40 lines) so that `pts-model` does not depend on the benchmark crate and its
// heavy build script.
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    if values.is_empty() {
        f64::NAN
    } else if values.len() % 2 == 1 {
        values[mid]
    } else {
        0.5 * (values[mid - 1] + values[mid])
    }
}

fn calls_per_batch(candidate: &mut Candidate<'_>, target: Duration) -> usize {
    let mut calls = 1usize;
    loop {
        let t0 = Instant::now();
        for i in 0..calls {
            std::hint::black_box(candidate(i));
        }
        let elapsed = t0.elapsed();
        if elapsed >= target / 4 || calls >= 1 << 30 {
            let per_call = elapsed.as_secs_f64() / calls as f64;
            return ((target.as_secs_f64() / per_call.max(1e-12)) as usize).max(1);
        }
        calls *= 4;
    }
}

/// Median ns per call of each candidate, over `rounds` alternating batches (plus a warm-up).
fn interleaved(
    candidates: &mut [(&str, Candidate<'_>)],
    rounds: usize,
    batch: Duration,
) -> Result<Vec<f64>, BenchError> {
    let sizes: Vec<usize> = candidates
        .iter_mut()
        .map(|(_, c)| calls_per_batch(c, batch))
        .collect();
    let mut samples = vec![Vec::with_capacity(rounds); candidates.len()];
    for round in 0..=rounds {
        for (k, (name, candidate)) in candidates.iter_mut().enumerate() {
            let mut finite = true;
            let t0 = Instant::now();
            for i in round..round + sizes[k] {
                finite &= std::hint::black_box(candidate(i)).is_finite();
            }
            let ns = t0.elapsed().as_nanos() as f64 / sizes[k] as f64;
            if !finite {
                return Err(BenchError::NonFinite((*name).to_owned()));
            }
            if round > 0 {
                samples[k].push(ns);
            }
        }
    }
    Ok(samples.iter_mut().map(|s| median(s)).collect())
}

/// Open-loop states `(y^b, ẏ^b)` near the reference: `y^b = reference ± 0.05`, `ẏ^b ∈ ±0.5`.
pub fn open_states(seed: u64, count: usize) -> Vec<([f64; N], [f64; N])> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count.max(1))
        .map(|_| {
            let y = std::array::from_fn(|i| {
                Pts2d::REFERENCE_COORDINATES[i] + rng.random_range(-0.05..0.05)
            });
            let yd = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
            (y, yd)
        })
        .collect()
}

/// The held inputs of the scenario (Eq. 4 as the paper prints it, [`eq4_inputs`]), in the
/// spec's input order (N, N m).
pub fn held_inputs() -> Result<[f64; NU], BenchError> {
    let held = eq4_inputs(&Pts2dModel::new())?;
    <[f64; NU]>::try_from(held.as_slice())
        .map_err(|_| BenchError::Spec(format!("{} Eq. 4 inputs for {NU} inputs", held.len())))
}

/// The generic solver on the shipped spec.
pub fn generic_model() -> Result<GenericModel, BenchError> {
    let model = mbs_spec::parse_str(SPEC, "pts-model/specs/pts2d.toml")
        .map_err(|d| BenchError::Spec(d.one_line()))?;
    Ok(GenericModel::new(&model)?)
}

/// The scenario of MODEL.md on `model`, as `pts simulate` runs it: the Eq. 4 inputs held,
/// `F_dx = 3871 sin(2π t)` and `T_d = 517.8/(s+5)³ {17084 sin(2π t)}`.
pub fn scenario<M: Multibody + ?Sized>(model: &M) -> Result<RailDisturbance, BenchError> {
    Ok(RailDisturbance::paper(model)?)
}

/// Integrate the scenario once on `model` from its static equilibrium with the run-time-sized
/// loop closure; returns (wall time s, accepted steps, rhs calls).
pub fn run_scenario<M: Multibody>(
    model: &M,
    duration: f64,
) -> Result<(f64, usize, usize), BenchError> {
    run_scenario_with(model, || Partitioning::new(model), duration)
}

/// [`run_scenario`] on the generated model with the fixed-size loop closure
/// ([`FixedPartitioning`]).
pub fn run_scenario_fixed(
    model: &Pts2dModel,
    duration: f64,
) -> Result<(f64, usize, usize), BenchError> {
    run_scenario_with(model, || FixedClosure::new(model), duration)
}

/// [`run_scenario`] with the loop closure `closure()` builds (its construction is timed too).
pub fn run_scenario_with<M: Multibody, C: LoopClosure<M>>(
    model: &M,
    closure: impl FnOnce() -> Result<C, RuntimeError>,
    duration: f64,
) -> Result<(f64, usize, usize), BenchError> {
    let minimal: Vec<usize> = (0..N).filter(|&i| Pts2d::MINIMAL[i]).collect();
    let guess: Vec<f64> = minimal
        .iter()
        .map(|&i| Pts2d::REFERENCE_COORDINATES[i])
        .collect();
    let rest = equilibrium(model, &held_inputs()?, &guess, StaticsOptions::default())?;
    let started = Instant::now();
    let mut system = PartitionedSystem::with_closure(model, scenario(model)?, closure()?)?;
    let mut x = system.initial_state(&rest.minimal, &vec![0.0; rest.minimal.len()])?;
    let mut integrator = DormandPrince::new(x.len(), DormandPrinceOptions::default());
    let stats = integrator.integrate(&mut system, 0.0, &mut x, duration, 0.01, |_t, _x| Ok(()))?;
    Ok((
        started.elapsed().as_secs_f64(),
        stats.accepted,
        stats.evaluations,
    ))
}

/// Per quantity (`M`, `k`, `q`, `c`, `C`, `gamma`, `all`): its name, what the generic side
/// calls, the generated candidate and the generic candidate, on `states` at the held inputs.
///
/// # Errors
/// The Eq. 4 inputs do not fit the model.
#[allow(clippy::type_complexity)]
pub fn quantity_candidates<'a>(
    states: &'a [([f64; N], [f64; N])],
    generic: &'a GenericModel,
) -> Result<Vec<(&'static str, &'static str, Candidate<'a>, Candidate<'a>)>, BenchError> {
    let p = Pts2dPreparedParameters::default();
    let u = held_inputs()?;
    let generic_all = move || -> Candidate<'a> {
        let mut out = Evaluation::new(generic.dimensions());
        Box::new(move |i| {
            let (y, yd) = &states[i % states.len()];
            match generic.evaluate(y, yd, &u, 0.0, &mut out) {
                Ok(()) => out.mass_matrix[(0, 0)] + out.k[0] + out.gamma[0],
                Err(_) => f64::NAN,
            }
        })
    };
    let full = "Multibody::evaluate (all six)";
    let mut list: Vec<(&'static str, &'static str, Candidate<'a>, Candidate<'a>)> = Vec::new();
    let mut m = [[0.0; N]; N];
    list.push((
        "M",
        full,
        Box::new(move |i| {
            let (y, _) = &states[i % states.len()];
            Pts2d::mass_matrix(&p, y, &mut m);
            m[0][0]
        }),
        generic_all(),
    ));
    let mut k = [0.0; N];
    list.push((
        "k",
        full,
        Box::new(move |i| {
            let (y, yd) = &states[i % states.len()];
            Pts2d::k(&p, y, yd, &mut k);
            k[0]
        }),
        generic_all(),
    ));
    let mut q = [0.0; N];
    list.push((
        "q",
        full,
        Box::new(move |i| {
            let (y, yd) = &states[i % states.len()];
            Pts2d::q(&p, y, yd, &u, 0.0, &mut q);
            q[0]
        }),
        generic_all(),
    ));
    let mut c = [0.0; NC];
    let mut gc = vec![0.0; NC];
    list.push((
        "c",
        "Multibody::closing_conditions",
        Box::new(move |i| {
            let (y, _) = &states[i % states.len()];
            Pts2d::closing_conditions(&p, y, &mut c);
            c[0]
        }),
        Box::new(move |i| {
            let (y, _) = &states[i % states.len()];
            match generic.closing_conditions(y, &mut gc) {
                Ok(()) => gc[0],
                Err(_) => f64::NAN,
            }
        }),
    ));
    let mut cj = [[0.0; N]; NC];
    let mut gcj = mbs_runtime::nalgebra::DMatrix::zeros(NC, N);
    list.push((
        "C",
        "Multibody::closing_jacobian",
        Box::new(move |i| {
            let (y, _) = &states[i % states.len()];
            Pts2d::closing_jacobian(&p, y, &mut cj);
            cj[0][0]
        }),
        Box::new(move |i| {
            let (y, _) = &states[i % states.len()];
            match generic.closing_jacobian(y, &mut gcj) {
                Ok(()) => gcj[(0, 0)],
                Err(_) => f64::NAN,
            }
        }),
    ));
    let mut gamma = [0.0; NC];
    list.push((
        "gamma",
        full,
        Box::new(move |i| {
            let (y, yd) = &states[i % states.len()];
            Pts2d::gamma(&p, y, yd, &mut gamma);
            gamma[0]
        }),
        generic_all(),
    ));
    let mut out = Pts2dEvaluation::ZERO;
    list.push((
        "all",
        full,
        Box::new(move |i| {
            let (y, yd) = &states[i % states.len()];
            Pts2d::evaluate(&p, y, yd, &u, 0.0, &mut out);
            out.mass_matrix[0][0] + out.k[0] + out.gamma[0]
        }),
        generic_all(),
    ));
    Ok(list)
}

/// Seeded closed-loop states `(t, [y, ẏ, filter])` near the equilibrium `rest` (±1 mm / 1 mrad,
/// ±0.01 per second, filter states ±10).
pub fn closed_states(seed: u64, count: usize, rest: &[f64], extra: usize) -> Vec<(f64, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    (0..count.max(1))
        .map(|_| {
            let mut x: Vec<f64> = rest
                .iter()
                .map(|v| v + rng.random_range(-1e-3..1e-3))
                .collect();
            x.extend((0..rest.len()).map(|_| rng.random_range(-1e-2..1e-2)));
            x.extend((0..extra).map(|_| rng.random_range(-10.0..10.0)));
            (rng.random_range(0.0..10.0), x)
        })
        .collect()
}

/// One closed-loop right-hand side (`PartitionedSystem::derivative`) of `model` per call, on
/// `states` (time, `[y, ẏ, filter]`), with the run-time-sized loop closure.
pub fn rhs_candidate<'a, M: Multibody>(
    model: &'a M,
    states: &'a [(f64, Vec<f64>)],
) -> Result<Candidate<'a>, BenchError> {
    rhs_candidate_with(model, Partitioning::new(model)?, states)
}

/// [`rhs_candidate`] with the loop closure `closure`.
pub fn rhs_candidate_with<'a, M: Multibody, C: LoopClosure<M> + 'a>(
    model: &'a M,
    closure: C,
    states: &'a [(f64, Vec<f64>)],
) -> Result<Candidate<'a>, BenchError> {
    let mut system = PartitionedSystem::with_closure(model, scenario(model)?, closure)?;
    let mut dx = vec![0.0; system.dimension()];
    Ok(Box::new(move |i| {
        let (t, x) = &states[i % states.len()];
        match system.derivative(*t, x, &mut dx) {
            Ok(()) => dx[dx.len() / 2],
            Err(_) => f64::NAN,
        }
    }))
}

/// Run the whole benchmark (about 20–40 s on two cores with the default options).
pub fn run_bench(options: &BenchOptions) -> Result<BenchReport, BenchError> {
    let started = Instant::now();
    let generic = generic_model()?;
    let generated = Pts2dModel::new();
    let states = open_states(options.seed, options.states);

    let mut quantities = Vec::new();
    for (quantity, generic_call, a, b) in quantity_candidates(&states, &generic)? {
        let mut pair = [("generated", a), ("generic", b)];
        let medians = interleaved(&mut pair, options.rounds, options.batch)?;
        quantities.push(QuantityTiming {
            quantity,
            ns_generated: medians[0],
            ns_generic: medians[1],
            ratio: medians[1] / medians[0],
            generic_call,
        });
    }
    let all = quantities
        .iter()
        .find(|q| q.quantity == "all")
        .cloned()
        .ok_or_else(|| BenchError::NonFinite("all".to_owned()))?;

    // The generated model through the trait, for the record (what `PartitionedSystem` calls).
    let u = held_inputs()?;
    let mut trait_out = Evaluation::new(generated.dimensions());
    let mut through_trait: [(&str, Candidate<'_>); 1] = [(
        "generated (trait)",
        Box::new(|i| {
            let (y, yd) = &states[i % states.len()];
            match generated.evaluate(y, yd, &u, 0.0, &mut trait_out) {
                Ok(()) => trait_out.mass_matrix[(0, 0)],
                Err(_) => f64::NAN,
            }
        }),
    )];
    let trait_ns = interleaved(&mut through_trait, options.rounds, options.batch)?[0];

    // Closed-loop right-hand side near the equilibrium.
    let minimal: Vec<usize> = (0..N).filter(|&i| Pts2d::MINIMAL[i]).collect();
    let guess: Vec<f64> = minimal
        .iter()
        .map(|&i| Pts2d::REFERENCE_COORDINATES[i])
        .collect();
    let rest = equilibrium(
        &generated,
        &held_inputs()?,
        &guess,
        StaticsOptions::default(),
    )?;
    let closed = closed_states(options.seed, options.states, &rest.minimal, 3);
    let mut triple = [
        (
            "rhs generated (fixed-size closure)",
            rhs_candidate_with(&generated, FixedClosure::new(&generated)?, &closed)?,
        ),
        (
            "rhs generated (run-time-sized closure)",
            rhs_candidate(&generated, &closed)?,
        ),
        ("rhs generic", rhs_candidate(&generic, &closed)?),
    ];
    let rhs = interleaved(&mut triple, options.rounds, options.batch)?;

    // The whole scenario, alternating.
    let (mut times_fixed, mut times_dynamic, mut times_generic) =
        (Vec::new(), Vec::new(), Vec::new());
    let (mut steps, mut steps_generic, mut calls) = (0, 0, 0);
    for _ in 0..options.scenario_runs.max(1) {
        let (t, s, c) = run_scenario_fixed(&generated, options.duration)?;
        times_fixed.push(t);
        (steps, calls) = (s, c);
        let (t, _, _) = run_scenario(&generated, options.duration)?;
        times_dynamic.push(t);
        let (t, s, _) = run_scenario(&generic, options.duration)?;
        times_generic.push(t);
        steps_generic = s;
    }
    let scenario_generated = median(&mut times_fixed);
    let scenario_generated_dynamic = median(&mut times_dynamic);
    let scenario_generic = median(&mut times_generic);

    Ok(BenchReport {
        eval_ns_generated: all.ns_generated,
        eval_ns_generic: all.ns_generic,
        eval_ratio: all.ratio,
        eval_ns_generated_trait: trait_ns,
        rhs_ns_generated: rhs[0],
        rhs_ns_generated_dynamic: rhs[1],
        rhs_ns_generic: rhs[2],
        rhs_ratio: rhs[2] / rhs[0],
        scenario_s_generated: scenario_generated,
        scenario_s_generated_dynamic: scenario_generated_dynamic,
        scenario_s_generic: scenario_generic,
        scenario_ratio: scenario_generic / scenario_generated,
        scenario_steps_generated: steps,
        scenario_steps_generic: steps_generic,
        scenario_rhs_calls: calls,
        quantities,
        rounds: options.rounds,
        seed: options.seed,
        total_s: started.elapsed().as_secs_f64(),
    })
}

impl BenchReport {
    /// The report as a table of medians and ratios.
    pub fn table(&self) -> String {
        let mut s = format!(
            "pts2d: generated vs generic, medians of {} interleaved rounds (seed {:#x})\n\n",
            self.rounds, self.seed
        );
        s += &format!(
            "{:<28} {:>14} {:>14} {:>9}   generic call\n",
            "quantity", "generated", "generic", "ratio"
        );
        for q in &self.quantities {
            s += &format!(
                "{:<28} {:>11.1} ns {:>11.1} ns {:>8.1}x   {}\n",
                format!("evaluate {}", q.quantity),
                q.ns_generated,
                q.ns_generic,
                q.ratio,
                q.generic_call
            );
        }
        s += &format!(
            "{:<28} {:>11.1} ns {:>11.1} ns {:>8.1}x   (generated through Multibody::evaluate)\n",
            "evaluate all (trait)",
            self.eval_ns_generated_trait,
            self.eval_ns_generic,
            self.eval_ns_generic / self.eval_ns_generated_trait
        );
        s += &format!(
            "{:<28} {:>11.2} µs {:>11.2} µs {:>8.1}x   (fixed-size loop closure)\n",
            "closed-loop rhs",
            self.rhs_ns_generated / 1e3,
            self.rhs_ns_generic / 1e3,
            self.rhs_ratio
        );
        s += &format!(
            "{:<28} {:>11.2} µs {:>11.2} µs {:>8.1}x   (run-time-sized loop closure, as generic)\n",
            "closed-loop rhs",
            self.rhs_ns_generated_dynamic / 1e3,
            self.rhs_ns_generic / 1e3,
            self.rhs_ns_generic / self.rhs_ns_generated_dynamic
        );
        s += &format!(
            "{:<28} {:>12.3} s {:>12.3} s {:>8.1}x   (fixed-size; {} / {} steps, {} rhs calls)\n",
            "scenario 10 s",
            self.scenario_s_generated,
            self.scenario_s_generic,
            self.scenario_ratio,
            self.scenario_steps_generated,
            self.scenario_steps_generic,
            self.scenario_rhs_calls
        );
        s += &format!(
            "{:<28} {:>12.3} s {:>12.3} s {:>8.1}x   (run-time-sized loop closure)\n",
            "scenario 10 s",
            self.scenario_s_generated_dynamic,
            self.scenario_s_generic,
            self.scenario_s_generic / self.scenario_s_generated_dynamic
        );
        s += &format!("\ntotal {:.1} s\n", self.total_s);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_and_generic_candidates_compute_the_same_numbers() {
        let generic = generic_model().unwrap();
        let states = open_states(7, 3);
        for (quantity, _, mut a, mut b) in quantity_candidates(&states, &generic).unwrap() {
            if matches!(quantity, "all" | "c" | "C") {
                for i in 0..3 {
                    let (x, y) = (a(i), b(i));
                    assert!(
                        (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                        "{quantity}: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_short_run_reports_every_figure() {
        let options = BenchOptions {
            states: 4,
            rounds: 1,
            batch: Duration::from_micros(200),
            scenario_runs: 1,
            duration: 0.02,
            ..BenchOptions::default()
        };
        let report = run_bench(&options).unwrap();
        assert_eq!(report.quantities.len(), 7);
        for v in [report.eval_ratio, report.rhs_ratio, report.scenario_ratio] {
            assert!(v.is_finite() && v > 0.0);
        }
        assert!(report.scenario_steps_generated > 0);
        let json = serde_json::to_value(&report).unwrap();
        for field in [
            "eval_ns_generated",
            "eval_ns_generic",
            "eval_ratio",
            "rhs_ratio",
            "scenario_ratio",
        ] {
            assert!(json[field].is_number(), "{field}");
        }
        assert!(report.table().contains("scenario 10 s"));
    }
}
