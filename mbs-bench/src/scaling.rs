//! The scaling report: for every member of the family, codegen time (parse, derivation, CSE,
//! emission, in-process), operation count after CSE, emitted source size, compile time of
//! the generated code, and evaluation time generated vs generic vs phyz-rigid vs Pinocchio vs
//! MuJoCo (the last two timed by their compiled benchmark programs, see [`crate::external`],
//! whose values are checked against the generic solver first); with power-law fits (growth
//! exponents) of each against N.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::compile::CompileBench;
use crate::external::{
    ExternalPeer, PeerInstall, describe_differences, differences_from_generic, run_program,
};
use crate::family::{Family, SIZES};
use crate::fit::{PowerLaw, power_law};
use crate::generated::Generated;
use crate::peer_chain::PeerChainModel;
use crate::states::{DEFAULT_SEED, seeded_states};
use crate::timing::{Candidate, interleaved};

/// Settings of [`run_scaling`].
#[derive(Clone, Debug)]
pub struct ScalingOptions {
    /// Measure compile times (slow: one release build per member).
    pub compile: bool,
    /// Largest N whose compile time is measured.
    pub max_compile_links: usize,
    /// Largest generated source (bytes) whose compile time is measured.
    pub max_compile_bytes: usize,
    /// Skip the rest of a family once its next codegen is predicted (from the last two
    /// sizes) to take longer than this (s).
    pub codegen_budget: f64,
    /// Timing rounds per evaluation comparison.
    pub rounds: usize,
    /// Duration of one timing batch.
    pub batch: Duration,
    /// Where the temporary crates of the compile-time measurement (and the peers' programs
    /// and model files) live.
    pub work_dir: PathBuf,
    /// Time Pinocchio and MuJoCo too (their absence is then an error of the report).
    pub peers: bool,
    /// Largest N that is measured (all of [`SIZES`] by default).
    pub max_links: usize,
}

impl Default for ScalingOptions {
    fn default() -> Self {
        ScalingOptions {
            compile: true,
            max_compile_links: 50,
            max_compile_bytes: 3_000_000,
            codegen_budget: 60.0,
            rounds: 15,
            batch: Duration::from_millis(20),
            work_dir: std::env::temp_dir().join("mbs-bench-compile"),
            peers: true,
            max_links: usize::MAX,
        }
    }
}

/// One member's measurements; `None` where not measured (see `notes`).
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Family name.
    pub family: &'static str,
    /// N.
    pub links: usize,
    /// `f^b`.
    pub open_coordinates: usize,
    /// Parse + derive + CSE + emit (s).
    pub codegen_s: Option<f64>,
    /// Operations of the combined `evaluate` after CSE.
    pub ops_evaluate: Option<u64>,
    /// Operations of every emitted function after CSE.
    pub ops_all_functions: Option<u64>,
    /// Operations of `mass_matrix` after CSE.
    pub ops_mass_matrix: Option<u64>,
    /// Operations of `k` plus those of `q` after CSE (each function alone).
    pub ops_k_q: Option<u64>,
    /// Emitted source (bytes).
    pub source_bytes: Option<usize>,
    /// Emitted source (lines).
    pub source_lines: Option<usize>,
    /// Release build of the generated crate (s).
    pub compile_s: Option<f64>,
    /// Generated `evaluate` (ns per call, median).
    pub eval_ns_generated: Option<f64>,
    /// Generic solver `evaluate` (ns per call, median).
    pub eval_ns_generic: Option<f64>,
    /// phyz-rigid CRBA + RNEA (ns per call, median).
    pub eval_ns_peer: Option<f64>,
    /// Pinocchio `crba` + `nonLinearEffects`, C++ -O3 (ns per call, median).
    pub eval_ns_pinocchio: Option<f64>,
    /// MuJoCo kinematics, CRB (`qM`) and RNE (`qfrc_bias`), C API (ns per call, median).
    pub eval_ns_mujoco: Option<f64>,
    /// What was skipped and why.
    pub notes: Vec<String>,
}

/// Growth exponents of one family.
#[derive(Clone, Debug, Serialize)]
pub struct FamilyFits {
    /// Family name.
    pub family: &'static str,
    /// Codegen time.
    pub codegen: Option<PowerLaw>,
    /// Operations of `evaluate`.
    pub ops_evaluate: Option<PowerLaw>,
    /// Operations of every function.
    pub ops_all_functions: Option<PowerLaw>,
    /// Operations of `mass_matrix`.
    pub ops_mass_matrix: Option<PowerLaw>,
    /// Operations of `k` + `q`.
    pub ops_k_q: Option<PowerLaw>,
    /// Source bytes.
    pub source_bytes: Option<PowerLaw>,
    /// Compile time.
    pub compile: Option<PowerLaw>,
    /// Generated evaluation time.
    pub eval_generated: Option<PowerLaw>,
    /// Generic evaluation time.
    pub eval_generic: Option<PowerLaw>,
    /// phyz-rigid evaluation time.
    pub eval_peer: Option<PowerLaw>,
    /// Pinocchio evaluation time.
    pub eval_pinocchio: Option<PowerLaw>,
    /// MuJoCo evaluation time.
    pub eval_mujoco: Option<PowerLaw>,
}

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct ScalingReport {
    /// One row per member.
    pub rows: Vec<Row>,
    /// One fit set per family.
    pub fits: Vec<FamilyFits>,
    /// The peers' versions, e.g. `pinocchio 4.1.0 (C++ -O3), mujoco 4.1.0 (C API)`.
    pub peers: Option<String>,
}

/// The compiled benchmark programs of the external peers.
struct ExternalPrograms {
    pinocchio: PathBuf,
    mujoco: PathBuf,
    dir: PathBuf,
}

impl ExternalPrograms {
    fn build(
        options: &ScalingOptions,
        progress: &mut dyn FnMut(&str),
    ) -> Result<(ExternalPrograms, String), String> {
        let install = PeerInstall::locate().map_err(|e| e.to_string())?;
        let dir = options.work_dir.join("peers");
        let pinocchio = install
            .program(ExternalPeer::Pinocchio, &dir, progress)
            .map_err(|e| e.to_string())?;
        let mujoco = install
            .program(ExternalPeer::Mujoco, &dir, progress)
            .map_err(|e| e.to_string())?;
        let versions = format!(
            "pinocchio {} (C++ -O3), mujoco {} (C API)",
            install.pinocchio_version, install.mujoco_version
        );
        Ok((
            ExternalPrograms {
                pinocchio,
                mujoco,
                dir,
            },
            versions,
        ))
    }

    fn program(&self, peer: ExternalPeer) -> &PathBuf {
        match peer {
            ExternalPeer::Pinocchio => &self.pinocchio,
            ExternalPeer::Mujoco => &self.mujoco,
        }
    }
}

/// Relative agreement a peer's values must reach before its time is reported (see
/// `tests/external_peers.rs`: measured ≤ 2e-15).
const PEER_TOLERANCE: f64 = 1e-10;

fn codegen(family: Family, n: usize) -> Result<(f64, mbs_codegen::GeneratedCode), String> {
    let spec = family.spec(n);
    let started = Instant::now();
    let model = mbs_spec::parse_str(&spec, &format!("{}.toml", family.model_name(n)))
        .map_err(|d| d.one_line())?;
    // As the benchmark compiles the member.
    let mode = crate::family::jacobian_mode(n);
    let code = mbs_codegen::generate::generate_with(
        &model,
        &crate::family::type_name(family, n),
        Some(mode),
    )
    .map_err(|e| e.to_string())?;
    Ok((started.elapsed().as_secs_f64(), code))
}

fn evaluations(
    family: Family,
    n: usize,
    options: &ScalingOptions,
    external: Option<&ExternalPrograms>,
    row: &mut Row,
) -> Result<(), String> {
    let count = 64;
    let model = mbs_spec::parse_str(&family.spec(n), "family.toml").map_err(|d| d.one_line())?;
    let mut candidates: Vec<(&str, Candidate<'static>)> = Vec::new();
    let generated = Generated::find(family, n);
    if let Some(g) = generated {
        candidates.push(("generated", (g.evaluator)(DEFAULT_SEED, count)));
    } else {
        row.notes
            .push("generated code not compiled in (see family::compiled_sizes)".to_owned());
    }
    candidates.push((
        "generic",
        crate::generic_evaluator(&model, DEFAULT_SEED, count).map_err(|e| e.to_string())?,
    ));
    if family.is_open() {
        candidates.push((
            "peer",
            crate::peer_evaluator(family, n, DEFAULT_SEED, count).map_err(|e| e.to_string())?,
        ));
    }
    let medians =
        interleaved(&mut candidates, options.rounds, options.batch).map_err(|e| e.to_string())?;
    for ((name, _), ns) in candidates.iter().zip(medians) {
        match *name {
            "generated" => row.eval_ns_generated = Some(ns),
            "generic" => row.eval_ns_generic = Some(ns),
            _ => row.eval_ns_peer = Some(ns),
        }
    }
    // The compiled peers run right after, on the same states, with the same batch length
    // and number of rounds; their values at two states must equal the generic solver's.
    if let Some(external) = external.filter(|_| family.is_open()) {
        let chain = PeerChainModel::new(family, n).map_err(|e| e.to_string())?;
        let states = seeded_states(chain.dofs(), count, DEFAULT_SEED);
        for peer in ExternalPeer::ALL {
            let run = run_program(
                peer,
                external.program(peer),
                &chain,
                &states,
                &external.dir,
                options.rounds,
                options.batch.as_secs_f64() * 1e3,
                2,
            )
            .map_err(|e| e.to_string())?;
            let (dm, db) = differences_from_generic(&model, &states, &run.values)?;
            if run.values.is_empty() || dm > PEER_TOLERANCE || db > PEER_TOLERANCE {
                row.notes.push(format!(
                    "{} not reported: {}",
                    peer.name(),
                    describe_differences(peer, dm, db)
                ));
                continue;
            }
            match peer {
                ExternalPeer::Pinocchio => row.eval_ns_pinocchio = Some(run.ns_per_eval),
                ExternalPeer::Mujoco => row.eval_ns_mujoco = Some(run.ns_per_eval),
            }
        }
    }
    Ok(())
}

/// Run the scaling study; `progress` receives one line per step.
///
/// # Errors
/// With [`ScalingOptions::peers`], when Pinocchio or MuJoCo is not installed or their
/// benchmark programs do not compile (the message names the missing package).
pub fn run_scaling(
    options: &ScalingOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<ScalingReport, String> {
    let (external, peers) = if options.peers {
        let (programs, versions) = ExternalPrograms::build(options, progress)?;
        progress(&format!("peers: {versions}"));
        (Some(programs), Some(versions))
    } else {
        (None, None)
    };
    let compiler = CompileBench::new(&options.work_dir);
    let mut compile_ready = options.compile;
    if compile_ready {
        progress("building the compile-time workspace's dependencies (untimed)");
        if let Err(e) = compiler.warm_up() {
            progress(&format!("compile times disabled: {e}"));
            compile_ready = false;
        }
    }
    let mut rows = Vec::new();
    for family in Family::ALL {
        let mut history: Vec<(f64, f64)> = Vec::new();
        let mut stop: Option<String> = None;
        for n in SIZES.into_iter().filter(|&n| n <= options.max_links) {
            let (open, _, _) = family.dimensions(n);
            let mut row = Row {
                family: family.name(),
                links: n,
                open_coordinates: open,
                codegen_s: None,
                ops_evaluate: None,
                ops_all_functions: None,
                ops_mass_matrix: None,
                ops_k_q: None,
                source_bytes: None,
                source_lines: None,
                compile_s: None,
                eval_ns_generated: None,
                eval_ns_generic: None,
                eval_ns_peer: None,
                eval_ns_pinocchio: None,
                eval_ns_mujoco: None,
                notes: Vec::new(),
            };
            if stop.is_none()
                && let Some(fit) = power_law(&history)
                && history.len() >= 2
            {
                let predicted = fit.coefficient * (n as f64).powf(fit.exponent);
                if predicted > options.codegen_budget {
                    stop = Some(format!(
                        "codegen skipped from N = {n}: predicted {predicted:.0} s > budget {:.0} s",
                        options.codegen_budget
                    ));
                }
            }
            if let Some(why) = &stop {
                row.notes.push(why.clone());
            } else {
                progress(&format!("codegen {}", family.model_name(n)));
                match codegen(family, n) {
                    Ok((seconds, code)) => {
                        history.push((n as f64, seconds));
                        row.codegen_s = Some(seconds);
                        row.ops_evaluate = code
                            .functions
                            .iter()
                            .find(|f| f.name == "evaluate")
                            .map(|f| f.after.total());
                        row.ops_all_functions =
                            Some(code.functions.iter().map(|f| f.after.total()).sum());
                        let ops = |name: &str| {
                            code.functions
                                .iter()
                                .find(|f| f.name == name)
                                .map(|f| f.after.total())
                        };
                        row.ops_mass_matrix = ops("mass_matrix");
                        row.ops_k_q = ops("k").zip(ops("q")).map(|(k, q)| k + q);
                        row.source_bytes = Some(code.source.len());
                        row.source_lines = Some(code.source.lines().count());
                    }
                    Err(e) => row.notes.push(format!("codegen failed: {e}")),
                }
            }
            let compilable = row
                .source_bytes
                .is_some_and(|b| b <= options.max_compile_bytes)
                && n <= options.max_compile_links;
            if compile_ready && compilable {
                progress(&format!("compile {}", family.model_name(n)));
                match compiler.compile_time(family, n) {
                    Ok(t) => row.compile_s = Some(t.as_secs_f64()),
                    Err(e) => row.notes.push(format!("compile failed: {e}")),
                }
            } else if compile_ready && n <= options.max_compile_links {
                row.notes.push(format!(
                    "compile skipped: source larger than {} bytes (or not generated)",
                    options.max_compile_bytes
                ));
            }
            progress(&format!("evaluate {}", family.model_name(n)));
            if let Err(e) = evaluations(family, n, options, external.as_ref(), &mut row) {
                row.notes.push(format!("evaluation failed: {e}"));
            }
            rows.push(row);
        }
    }
    let fits = Family::ALL
        .iter()
        .map(|family| {
            let of = |value: &dyn Fn(&Row) -> Option<f64>| {
                let points: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.family == family.name())
                    .filter_map(|r| value(r).map(|v| (r.links as f64, v)))
                    .collect();
                power_law(&points)
            };
            FamilyFits {
                family: family.name(),
                codegen: of(&|r| r.codegen_s),
                ops_evaluate: of(&|r| r.ops_evaluate.map(|v| v as f64)),
                ops_all_functions: of(&|r| r.ops_all_functions.map(|v| v as f64)),
                ops_mass_matrix: of(&|r| r.ops_mass_matrix.map(|v| v as f64)),
                ops_k_q: of(&|r| r.ops_k_q.map(|v| v as f64)),
                source_bytes: of(&|r| r.source_bytes.map(|v| v as f64)),
                compile: of(&|r| r.compile_s),
                eval_generated: of(&|r| r.eval_ns_generated),
                eval_generic: of(&|r| r.eval_ns_generic),
                eval_peer: of(&|r| r.eval_ns_peer),
                eval_pinocchio: of(&|r| r.eval_ns_pinocchio),
                eval_mujoco: of(&|r| r.eval_ns_mujoco),
            }
        })
        .collect();
    Ok(ScalingReport { rows, fits, peers })
}

fn cell<T: std::fmt::Display>(value: Option<T>) -> String {
    value.map_or_else(|| "—".to_owned(), |v| v.to_string())
}

impl ScalingReport {
    /// The report as plain-text tables (sizes and times per member), the fits, and the notes.
    /// "vs best peer" is the faster of Pinocchio and MuJoCo divided by the generated time
    /// (above 1: the generated code is faster).
    pub fn table(&self) -> String {
        let mut s = String::from("code size and build\n");
        s += &format!(
            "{:<14} {:>3} {:>4} {:>9} {:>8} {:>8} {:>8} {:>9} {:>10} {:>8} {:>9}\n",
            "family",
            "N",
            "f^b",
            "codegen s",
            "ops eval",
            "ops M",
            "ops k+q",
            "ops all",
            "src bytes",
            "lines",
            "compile s",
        );
        for r in &self.rows {
            s += &format!(
                "{:<14} {:>3} {:>4} {:>9} {:>8} {:>8} {:>8} {:>9} {:>10} {:>8} {:>9}\n",
                r.family,
                r.links,
                r.open_coordinates,
                cell(r.codegen_s.map(|v| format!("{v:.3}"))),
                cell(r.ops_evaluate),
                cell(r.ops_mass_matrix),
                cell(r.ops_k_q),
                cell(r.ops_all_functions),
                cell(r.source_bytes),
                cell(r.source_lines),
                cell(r.compile_s.map(|v| format!("{v:.2}"))),
            );
        }
        s += &format!(
            "\nevaluation, ns per call (medians){}\n",
            self.peers
                .as_ref()
                .map_or_else(String::new, |p| format!("; peers: {p}"))
        );
        s += &format!(
            "{:<14} {:>3} {:>4} {:>9} {:>10} {:>9} {:>9} {:>9} {:>11} {:>12}\n",
            "family",
            "N",
            "f^b",
            "generated",
            "generic",
            "phyz",
            "pinocchio",
            "mujoco",
            "generic/gen",
            "best peer/gen",
        );
        let ns = |v: Option<f64>| cell(v.map(|v| format!("{v:.0}")));
        for r in &self.rows {
            let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (Some(a), Some(b)) if b > 0.0 => format!("{:.2}x", a / b),
                _ => "—".to_owned(),
            };
            let best = match (r.eval_ns_pinocchio, r.eval_ns_mujoco) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            s += &format!(
                "{:<14} {:>3} {:>4} {:>9} {:>10} {:>9} {:>9} {:>9} {:>11} {:>12}\n",
                r.family,
                r.links,
                r.open_coordinates,
                ns(r.eval_ns_generated),
                ns(r.eval_ns_generic),
                ns(r.eval_ns_peer),
                ns(r.eval_ns_pinocchio),
                ns(r.eval_ns_mujoco),
                ratio(r.eval_ns_generic, r.eval_ns_generated),
                ratio(best, r.eval_ns_generated),
            );
        }
        s += "\ngrowth exponents p of value ≈ c·N^p (least squares on log–log)\n";
        s += &format!(
            "{:<14} {:>7} {:>8} {:>6} {:>7} {:>7} {:>6} {:>7} {:>6} {:>7} {:>6} {:>6} {:>6}\n",
            "family",
            "codegen",
            "ops eval",
            "ops M",
            "ops k+q",
            "ops all",
            "bytes",
            "compile",
            "gen",
            "generic",
            "phyz",
            "pin",
            "mujoco"
        );
        let e = |f: &Option<PowerLaw>| cell(f.map(|f| format!("{:.2}", f.exponent)));
        for f in &self.fits {
            s += &format!(
                "{:<14} {:>7} {:>8} {:>6} {:>7} {:>7} {:>6} {:>7} {:>6} {:>7} {:>6} {:>6} {:>6}\n",
                f.family,
                e(&f.codegen),
                e(&f.ops_evaluate),
                e(&f.ops_mass_matrix),
                e(&f.ops_k_q),
                e(&f.ops_all_functions),
                e(&f.source_bytes),
                e(&f.compile),
                e(&f.eval_generated),
                e(&f.eval_generic),
                e(&f.eval_peer),
                e(&f.eval_pinocchio),
                e(&f.eval_mujoco),
            );
        }
        let notes: Vec<String> = self
            .rows
            .iter()
            .flat_map(|r| {
                r.notes
                    .iter()
                    .map(move |n| format!("{} N={}: {n}", r.family, r.links))
            })
            .collect();
        if !notes.is_empty() {
            s += "\nnotes\n";
            for n in notes {
                s += &n;
                s.push('\n');
            }
        }
        s
    }
}
