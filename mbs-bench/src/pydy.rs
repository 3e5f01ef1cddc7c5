//! PyDy as a peer on its classic example, the n-link pendulum on a cart
//! ([`crate::cart_pendulum`]): runs `mbs-bench/python/pydy_cart.py` (Kane's method in
//! `sympy.physics.mechanics`, PyDy's Cython right-hand side), compares its `M` and forcing
//! with ours, and (the `mbs-bench pydy` command) times one right-hand side of each side by
//! side.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use mbs_runtime::{Evaluation, GenericModel, Multibody};
use serde::Serialize;

use crate::cart_pendulum;
use crate::external::{ExternalError, states_file, write_atomically};
use crate::generated::CartGenerated;
use crate::states::{DEFAULT_SEED, State, seeded_states};
use crate::timing::{Candidate, interleaved};

/// The script (run from its file so that its tracebacks name it).
pub const PYDY_SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/python/pydy_cart.py");

/// PyDy's `M` and forcing (`M u̇ = forcing`, which is `q − k` in our `M ÿ + k = q`) at one
/// state.
#[derive(Clone, Debug, PartialEq)]
pub struct PydyValues {
    /// Index of the state.
    pub state: usize,
    /// Kane's mass matrix, row-major.
    pub mass_matrix: Vec<f64>,
    /// Kane's forcing vector.
    pub forcing: Vec<f64>,
}

/// One run of the script.
#[derive(Clone, Debug, PartialEq)]
pub struct PydyRun {
    /// Values at every state.
    pub values: Vec<PydyValues>,
    /// Kane's method in sympy (s).
    pub derivation_s: f64,
    /// With timing: median ns of one right-hand side call, and the generator's time (s).
    pub rhs: Option<(f64, f64)>,
}

/// Run PyDy's model of `n` links at `states` (files in `dir`); with `timing = Some((rounds,
/// batch))` also generate its right-hand side with `generator` (`cython` or `lambdify`) and
/// time it.
pub fn run_pydy(
    n: usize,
    states: &[State],
    dir: &Path,
    timing: Option<(usize, Duration)>,
    generator: &str,
) -> Result<PydyRun, ExternalError> {
    let params = dir.join(format!("{}.json", cart_pendulum::model_name(n)));
    let states_path = dir.join(format!("{}.states", cart_pendulum::model_name(n)));
    write_atomically(&params, cart_pendulum::parameters_json(n).as_bytes())?;
    write_atomically(&states_path, states_file(states).as_bytes())?;
    let mut command = Command::new("python3");
    command.arg(PYDY_SCRIPT).arg(&params).arg(&states_path);
    if let Some((rounds, batch)) = timing {
        command
            .arg("--time")
            .arg(rounds.to_string())
            .arg(format!("{}", batch.as_secs_f64() * 1e3))
            .arg("--generator")
            .arg(generator);
    }
    let what = "python3 pydy_cart.py".to_owned();
    let output = command.output().map_err(|e| ExternalError::Failed {
        what: what.clone(),
        message: e.to_string(),
    })?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(15).collect();
        let message = tail.into_iter().rev().collect::<Vec<_>>().join("\n");
        return Err(if output.status.code() == Some(3) {
            ExternalError::Missing(message)
        } else {
            ExternalError::Failed { what, message }
        });
    }
    let bad = |message: String| ExternalError::Output {
        what: what.clone(),
        message,
    };
    let mut run = PydyRun {
        values: Vec::new(),
        derivation_s: f64::NAN,
        rhs: None,
    };
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| bad(format!("{e}: {line}")))?;
        let list = |key: &str| -> Vec<f64> {
            v[key]
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default()
        };
        if let Some(state) = v["state"].as_u64() {
            run.values.push(PydyValues {
                state: state as usize,
                mass_matrix: list("M"),
                forcing: list("forcing"),
            });
        } else if let Some(s) = v["derivation_s"].as_f64() {
            run.derivation_s = s;
        } else if let (Some(ns), Some(s)) = (v["rhs_ns"].as_f64(), v["codegen_s"].as_f64()) {
            run.rhs = Some((ns, s));
        }
    }
    if run.values.len() != states.len() {
        return Err(bad(format!(
            "{} states in, {} out",
            states.len(),
            run.values.len()
        )));
    }
    Ok(run)
}

/// The largest relative differences `(M, forcing)` of PyDy's values from `model`'s `M^b` and
/// `q^b − k^b` at the same states (relative to `max|M|` and `max(max|k|, max|q|)`).
pub fn differences(
    model: &dyn Multibody,
    states: &[State],
    values: &[PydyValues],
) -> Result<(f64, f64), String> {
    let dims = model.dimensions();
    let n = dims.open_coordinates;
    let mut out = Evaluation::new(dims);
    let inputs = vec![0.0; dims.inputs];
    let (mut worst_m, mut worst_f) = (0.0_f64, 0.0_f64);
    for v in values {
        let s = states
            .get(v.state)
            .ok_or_else(|| format!("no state {}", v.state))?;
        if v.mass_matrix.len() != n * n || v.forcing.len() != n {
            return Err(format!(
                "state {}: {} mass-matrix entries and {} forces for {n} coordinates",
                v.state,
                v.mass_matrix.len(),
                v.forcing.len()
            ));
        }
        model
            .evaluate(&s.y, &s.yd, &inputs, 0.0, &mut out)
            .map_err(|e| e.to_string())?;
        let scale_m = out.mass_matrix.amax();
        let scale_f = out.k.amax().max(out.q.amax());
        for i in 0..n {
            for j in 0..n {
                let d = (out.mass_matrix[(i, j)] - v.mass_matrix[i * n + j]).abs();
                worst_m = worst_m.max(d / scale_m);
            }
            worst_f = worst_f.max((out.q[i] - out.k[i] - v.forcing[i]).abs() / scale_f);
        }
    }
    Ok((worst_m, worst_f))
}

/// The compiled pendulum on a cart of `n` links, or why there is none.
fn compiled(n: usize) -> Result<&'static CartGenerated, String> {
    CartGenerated::find(n).ok_or_else(|| {
        format!(
            "cart_pendulum_{n} is not compiled in (sizes {:?}; the `full-scaling` feature adds 10 and 20)",
            cart_pendulum::compiled_sizes(cfg!(feature = "full-scaling"))
        )
    })
}

/// Medians (ns) of the generated right-hand side, the generated `evaluate` and the generic
/// `evaluate` at `states`, interleaved (`rounds` batches of `batch`).
fn time_ours(
    generated: &CartGenerated,
    generic: GenericModel,
    states: &[State],
    rounds: usize,
    batch: Duration,
) -> Result<Vec<f64>, String> {
    let count = states.len();
    let generic_states = states.to_vec();
    let mut generic_out = Evaluation::new(generic.dimensions());
    let generic_candidate: Candidate<'_> = Box::new(move |i| {
        let s = &generic_states[i % generic_states.len()];
        match generic.evaluate(&s.y, &s.yd, &[], 0.0, &mut generic_out) {
            Ok(()) => generic_out.mass_matrix[(0, 0)],
            Err(_) => f64::NAN,
        }
    });
    let mut candidates: Vec<(&str, Candidate<'_>)> = vec![
        ("generated rhs", (generated.rhs)(DEFAULT_SEED, count)),
        (
            "generated evaluate",
            (generated.evaluator)(DEFAULT_SEED, count),
        ),
        ("generic evaluate", generic_candidate),
    ];
    interleaved(&mut candidates, rounds, batch).map_err(|e| e.to_string())
}

/// The `mbs-bench pydy` report.
#[derive(Clone, Debug, Serialize)]
pub struct PydyReport {
    /// n.
    pub links: usize,
    /// PyDy's right-hand side generator.
    pub generator: String,
    /// Kane's method in sympy (s).
    pub pydy_derivation_s: f64,
    /// PyDy's code generation and compilation (s).
    pub pydy_codegen_s: f64,
    /// Our codegen (parse, derivation, CSE, emission; s).
    pub ours_codegen_s: f64,
    /// PyDy's right-hand side called from Python (ns, median).
    pub rhs_ns_pydy: f64,
    /// Our generated right-hand side: `evaluate` + LDLᵀ of `M` (ns, median).
    pub rhs_ns_generated: f64,
    /// Our generated `evaluate` alone (ns, median).
    pub eval_ns_generated: f64,
    /// The generic solver's right-hand side (`evaluate` of all quantities + LDLᵀ; ns, median).
    pub eval_ns_generic: f64,
    /// `rhs_ns_pydy / rhs_ns_generated`.
    pub rhs_ratio: f64,
    /// Largest relative differences of PyDy's `M` and forcing from the generated model's.
    pub max_relative_difference: (f64, f64),
}

/// Run the comparison at `n` links: PyDy's values are checked against the generated model
/// (to 1e-10 relative, else an error), then PyDy's right-hand side is timed (in its own
/// process, `rounds` batches of `batch`) and ours (generated rhs, generated `evaluate`, generic
/// `evaluate`, interleaved) right after on the same states.
pub fn run_pydy_report(
    n: usize,
    generator: &str,
    rounds: usize,
    batch: Duration,
    dir: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<PydyReport, String> {
    let generated = compiled(n)?;
    let started = std::time::Instant::now();
    let spec =
        mbs_spec::parse_str(&cart_pendulum::spec(n), "cart.toml").map_err(|d| d.one_line())?;
    mbs_codegen::generate(&spec, &cart_pendulum::type_name(n)).map_err(|e| e.to_string())?;
    let ours_codegen_s = started.elapsed().as_secs_f64();
    let count = 64;
    let states = seeded_states(n + 1, count, DEFAULT_SEED);
    progress(&format!(
        "PyDy: Kane's method, {generator} code generation and timing at n = {n}"
    ));
    let run =
        run_pydy(n, &states, dir, Some((rounds, batch)), generator).map_err(|e| e.to_string())?;
    let model = (generated.model)();
    let (dm, df) = differences(model.as_ref(), &states, &run.values)?;
    // Two exact derivations of one model in double precision: ~1e-15 apart.
    if dm > 1e-10 || df > 1e-10 {
        return Err(format!(
            "PyDy's model differs from ours: M {dm:.1e}, forcing {df:.1e} (relative)"
        ));
    }
    let (rhs_ns_pydy, pydy_codegen_s) = run.rhs.ok_or("PyDy reported no timing")?;
    progress("ours: generated rhs, generated evaluate, generic evaluate (interleaved)");
    let generic = GenericModel::new(&spec).map_err(|e| e.to_string())?;
    let medians = time_ours(generated, generic, &states, rounds, batch)?;
    Ok(PydyReport {
        links: n,
        generator: generator.to_owned(),
        pydy_derivation_s: run.derivation_s,
        pydy_codegen_s,
        ours_codegen_s,
        rhs_ns_pydy,
        rhs_ns_generated: medians[0],
        eval_ns_generated: medians[1],
        eval_ns_generic: medians[2],
        rhs_ratio: rhs_ns_pydy / medians[0],
        max_relative_difference: (dm, df),
    })
}

impl PydyReport {
    /// The report as a small table.
    pub fn table(&self) -> String {
        let pydy_rhs = format!("PyDy rhs ({}, called from Python)", self.generator);
        let pydy_codegen = format!("PyDy: {} code generation (s)", self.generator);
        table(
            &format!(
                "n-link pendulum on a cart, relative angles, n = {} (f = {})",
                self.links,
                self.links + 1
            ),
            &[
                ("", "ns per call".to_owned()),
                (&pydy_rhs, format!("{:.0}", self.rhs_ns_pydy)),
                (
                    "generated rhs (evaluate + LDLᵀ)",
                    format!("{:.0}", self.rhs_ns_generated),
                ),
                (
                    "generated evaluate (M, k, q, …)",
                    format!("{:.0}", self.eval_ns_generated),
                ),
                (
                    "generic solver evaluate",
                    format!("{:.0}", self.eval_ns_generic),
                ),
                (
                    "PyDy rhs / generated rhs",
                    format!("{:.1}x", self.rhs_ratio),
                ),
                (
                    "PyDy: Kane's method (s)",
                    format!("{:.2}", self.pydy_derivation_s),
                ),
                (&pydy_codegen, format!("{:.2}", self.pydy_codegen_s)),
                ("ours: codegen (s)", format!("{:.3}", self.ours_codegen_s)),
                (
                    "max relative difference of M",
                    format!("{:.1e}", self.max_relative_difference.0),
                ),
                (
                    "max relative difference of forcing",
                    format!("{:.1e}", self.max_relative_difference.1),
                ),
            ],
        )
    }
}

/// A title line, then one line per row: the label left-aligned in 44 columns, the value
/// right-aligned in 12 (the tables of [`PydyReport`] and [`OursReport`]).
fn table(title: &str, rows: &[(&str, String)]) -> String {
    let mut out = format!("{title}\n");
    for (label, value) in rows {
        out.push_str(&format!("{label:<44} {value:>12}\n"));
    }
    out
}

/// The `mbs-bench pydy --ours-only` report: our side of [`PydyReport`] without running PyDy
/// (whose Kane derivation does not finish at n = 20 here, README), the generated model checked
/// against the generic solver instead, and optionally the release compile time of the
/// generated crate.
#[derive(Clone, Debug, Serialize)]
pub struct OursReport {
    /// n.
    pub links: usize,
    /// Our codegen (parse, derivation, CSE, emission; s).
    pub ours_codegen_s: f64,
    /// Our generated right-hand side: `evaluate` + LDLᵀ of `M` (ns, median).
    pub rhs_ns_generated: f64,
    /// Our generated `evaluate` alone (ns, median).
    pub eval_ns_generated: f64,
    /// The generic solver's `evaluate` of all quantities (ns, median).
    pub eval_ns_generic: f64,
    /// Largest relative differences of the generic solver's `M` and `q − k` from the
    /// generated model's at the timed states.
    pub max_relative_difference: (f64, f64),
    /// Release build of the generated crate alone, dependencies prebuilt (s), if measured.
    pub compile_s: Option<f64>,
}

/// Our side of [`run_pydy_report`] at `n` links: the generated model against the generic
/// solver (1e-10 relative, else an error), the interleaved timing of the generated right-hand
/// side, the generated `evaluate` and the generic `evaluate`; with `compile_root`, the release
/// compile time of the generated crate built there ([`crate::compile::CompileBench`]).
pub fn run_ours_report(
    n: usize,
    rounds: usize,
    batch: Duration,
    compile_root: Option<&Path>,
    progress: &mut dyn FnMut(&str),
) -> Result<OursReport, String> {
    let generated = compiled(n)?;
    let started = std::time::Instant::now();
    let spec_text = cart_pendulum::spec(n);
    let spec = mbs_spec::parse_str(&spec_text, "cart.toml").map_err(|d| d.one_line())?;
    mbs_codegen::generate(&spec, &cart_pendulum::type_name(n)).map_err(|e| e.to_string())?;
    let ours_codegen_s = started.elapsed().as_secs_f64();
    let count = 64;
    let states = seeded_states(n + 1, count, DEFAULT_SEED);
    let generic = GenericModel::new(&spec).map_err(|e| e.to_string())?;
    // The generic solver's values in PyDy's form (`M`, forcing `q − k`).
    let mut out = Evaluation::new(generic.dimensions());
    let mut values = Vec::with_capacity(states.len());
    for (index, s) in states.iter().enumerate() {
        generic
            .evaluate(&s.y, &s.yd, &[], 0.0, &mut out)
            .map_err(|e| e.to_string())?;
        let f = n + 1;
        values.push(PydyValues {
            state: index,
            mass_matrix: (0..f * f)
                .map(|k| out.mass_matrix[(k / f, k % f)])
                .collect(),
            forcing: (0..f).map(|i| out.q[i] - out.k[i]).collect(),
        });
    }
    let model = (generated.model)();
    let (dm, df) = differences(model.as_ref(), &states, &values)?;
    if dm > 1e-10 || df > 1e-10 {
        return Err(format!(
            "the generated model differs from the generic solver: M {dm:.1e}, forcing {df:.1e} (relative)"
        ));
    }
    progress("ours: generated rhs, generated evaluate, generic evaluate (interleaved)");
    let medians = time_ours(generated, generic, &states, rounds, batch)?;
    let compile_s = match compile_root {
        Some(root) => {
            progress("release build of the generated crate (dependencies first, untimed)");
            let bench = crate::compile::CompileBench::new(root);
            bench.warm_up().map_err(|e| e.to_string())?;
            let time = bench
                .compile_time_of(
                    &cart_pendulum::model_name(n),
                    &spec_text,
                    &cart_pendulum::type_name(n),
                    mbs_codegen::JacobianMode::ByTangents,
                )
                .map_err(|e| e.to_string())?;
            Some(time.as_secs_f64())
        }
        None => None,
    };
    Ok(OursReport {
        links: n,
        ours_codegen_s,
        rhs_ns_generated: medians[0],
        eval_ns_generated: medians[1],
        eval_ns_generic: medians[2],
        max_relative_difference: (dm, df),
        compile_s,
    })
}

impl OursReport {
    /// The report as a small table.
    pub fn table(&self) -> String {
        let compile = self
            .compile_s
            .map_or_else(|| "not measured".to_owned(), |s| format!("{s:.2}"));
        table(
            &format!(
                "n-link pendulum on a cart, relative angles, n = {} (f = {}); PyDy not run",
                self.links,
                self.links + 1
            ),
            &[
                ("", "ns per call".to_owned()),
                (
                    "generated rhs (evaluate + LDLᵀ)",
                    format!("{:.0}", self.rhs_ns_generated),
                ),
                (
                    "generated evaluate (M, k, q, …)",
                    format!("{:.0}", self.eval_ns_generated),
                ),
                (
                    "generic solver evaluate",
                    format!("{:.0}", self.eval_ns_generic),
                ),
                ("ours: codegen (s)", format!("{:.3}", self.ours_codegen_s)),
                ("ours: release compile of the crate (s)", compile),
                (
                    "generic vs generated: max relative diff. of M",
                    format!("{:.1e}", self.max_relative_difference.0),
                ),
                (
                    "generic vs generated: max relative diff. of forcing",
                    format!("{:.1e}", self.max_relative_difference.1),
                ),
            ],
        )
    }
}
