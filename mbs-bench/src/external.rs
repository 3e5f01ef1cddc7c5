//! The external peers Pinocchio (PyPI `pin`) and MuJoCo (PyPI `mujoco`): where their
//! installed libraries and headers are, the C / C++ benchmark programs of
//! `mbs-bench/peers/` compiled against them (g++/gcc `-O3`, cached by source and flags),
//! their runs on seeded states, the Python identity script `mbs-bench/python/peer_identity.py`,
//! and the check of a peer's `M` and bias forces against the generic solver.
//!
//! Both peers are timed in compiled code, without the Python call overhead: MuJoCo through its
//! C API (`libmujoco.so` and headers from the `mujoco` wheel), Pinocchio's C++ templates
//! compiled here with the headers of the `pin` wheel's cmeel prefix (and `cmeel-eigen`).

use std::fmt::Write as _;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;

use mbs_runtime::{Evaluation, GenericModel, Multibody};

use crate::peer_chain::PeerChainModel;
use crate::states::State;

/// The benchmark programs' sources, compiled in so that the cache key is their text.
const COMMON_H: &str = include_str!("../peers/bench_common.h");
const MUJOCO_C: &str = include_str!("../peers/mujoco_bench.c");
const PINOCCHIO_CPP: &str = include_str!("../peers/pinocchio_bench.cpp");
/// The identity script (run from its file so that its tracebacks name it).
pub const IDENTITY_SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/python/peer_identity.py");

/// The two external peers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExternalPeer {
    /// Pinocchio: `crba` + `nonLinearEffects`.
    Pinocchio,
    /// MuJoCo: `qM` (CRB) + `qfrc_bias` (RNE at zero acceleration).
    Mujoco,
}

impl ExternalPeer {
    /// Both, in report order.
    pub const ALL: [ExternalPeer; 2] = [ExternalPeer::Pinocchio, ExternalPeer::Mujoco];

    /// `pinocchio` or `mujoco` (as the identity script names them).
    pub fn name(self) -> &'static str {
        match self {
            ExternalPeer::Pinocchio => "pinocchio",
            ExternalPeer::Mujoco => "mujoco",
        }
    }
}

/// Why an external peer cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ExternalError {
    /// A Python package (or Python itself) is missing.
    #[error(
        "{0} (the scaling report needs the Python packages `pin` and `mujoco`: \
         python3 -m pip install -r .ci/requirements.txt, or run with --no-peers)"
    )]
    Missing(String),
    /// A file could not be written or read.
    #[error("`{path}`: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A compiler or program failed.
    #[error("{what} failed: {message}")]
    Failed {
        /// What ran.
        what: String,
        /// Its stderr (tail) or the spawn error.
        message: String,
    },
    /// A program's output could not be understood.
    #[error("cannot read the output of {what}: {message}")]
    Output {
        /// What ran.
        what: String,
        /// What was wrong.
        message: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExternalError + '_ {
    move |source| ExternalError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Write `content` to `path` through a temporary name, so the file is complete or absent.
pub fn write_atomically(path: &Path, content: &[u8]) -> Result<(), ExternalError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let temporary = path.with_extension("partial");
    std::fs::write(&temporary, content).map_err(io(&temporary))?;
    std::fs::rename(&temporary, path).map_err(io(path))
}

fn run(command: &mut Command, what: &str) -> Result<String, ExternalError> {
    let output = command.output().map_err(|e| ExternalError::Failed {
        what: what.to_owned(),
        message: e.to_string(),
    })?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(15).collect();
        let message = tail.into_iter().rev().collect::<Vec<_>>().join("\n");
        return Err(
            if output.status.code() == Some(3) || message.contains("No module named") {
                ExternalError::Missing(message)
            } else {
                ExternalError::Failed {
                    what: what.to_owned(),
                    message,
                }
            },
        );
    }
    Ok(String::from_utf8_lossy(&output.stdout).into_owned())
}

/// Where the installed peers are (found through `python3`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PeerInstall {
    /// The `mujoco` package directory (holds `libmujoco.so.*` and `include/`).
    pub mujoco_dir: PathBuf,
    /// The shared library file in it.
    pub mujoco_library: PathBuf,
    /// MuJoCo's version.
    pub mujoco_version: String,
    /// cmeel's prefix (`include/pinocchio`, `include/eigen3`, `lib/`).
    pub cmeel_prefix: PathBuf,
    /// Pinocchio's version.
    pub pinocchio_version: String,
}

const LOCATE: &str = "import os, sys\n\
missing = []\n\
try:\n    import mujoco\nexcept ImportError:\n    missing.append('mujoco')\n\
try:\n    import pinocchio\nexcept ImportError:\n    missing.append('pin')\n\
try:\n    import cmeel\nexcept ImportError:\n    missing.append('cmeel')\n\
if missing:\n    print('missing Python package(s): ' + ', '.join(missing), file=sys.stderr)\n    sys.exit(3)\n\
from pathlib import Path\n\
prefix = Path(pinocchio.__file__).resolve().parents[4]\n\
print(os.path.dirname(mujoco.__file__))\nprint(mujoco.__version__)\nprint(prefix)\nprint(pinocchio.__version__)\n";

impl PeerInstall {
    /// Ask `python3` where `mujoco` and `pinocchio` (cmeel prefix) are installed.
    pub fn locate() -> Result<PeerInstall, ExternalError> {
        let out = run(
            Command::new("python3").args(["-c", LOCATE]),
            "python3 (locating mujoco and pin)",
        )
        .map_err(|e| match e {
            ExternalError::Failed { message, .. } => ExternalError::Missing(message),
            other => other,
        })?;
        let lines: Vec<&str> = out.lines().collect();
        let [mujoco_dir, mujoco_version, prefix, pinocchio_version] = lines[..] else {
            return Err(ExternalError::Output {
                what: "python3 (locating the peers)".to_owned(),
                message: out.clone(),
            });
        };
        let mujoco_dir = PathBuf::from(mujoco_dir);
        let library = std::fs::read_dir(&mujoco_dir)
            .map_err(io(&mujoco_dir))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("libmujoco.so"))
            })
            .ok_or_else(|| {
                ExternalError::Missing(format!(
                    "no libmujoco.so in {} (the `mujoco` wheel ships it)",
                    mujoco_dir.display()
                ))
            })?;
        let cmeel_prefix = PathBuf::from(prefix);
        for needed in [
            "include/pinocchio/multibody.hpp",
            "include/eigen3/Eigen/Core",
        ] {
            if !cmeel_prefix.join(needed).exists() {
                return Err(ExternalError::Missing(format!(
                    "{} not found (Pinocchio's headers come with `pin`, Eigen's with `cmeel-eigen`)",
                    cmeel_prefix.join(needed).display()
                )));
            }
        }
        Ok(PeerInstall {
            mujoco_dir,
            mujoco_library: library,
            mujoco_version: mujoco_version.to_owned(),
            cmeel_prefix,
            pinocchio_version: pinocchio_version.to_owned(),
        })
    }

    fn compile_command(&self, peer: ExternalPeer, source: &Path, binary: &Path) -> Command {
        let mut c;
        match peer {
            ExternalPeer::Mujoco => {
                c = Command::new("gcc");
                c.arg("-O3")
                    .arg("-o")
                    .arg(binary)
                    .arg(source)
                    .arg(format!("-I{}", self.mujoco_dir.join("include").display()))
                    .arg(&self.mujoco_library)
                    .arg(format!("-Wl,-rpath,{}", self.mujoco_dir.display()));
            }
            ExternalPeer::Pinocchio => {
                let prefix = &self.cmeel_prefix;
                c = Command::new("g++");
                // The compile definitions of Pinocchio's CMake target (pinocchioTargets.cmake).
                c.args([
                    "-O3",
                    "-DNDEBUG",
                    "-std=c++17",
                    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
                    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
                    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
                ])
                .arg(format!("-I{}", prefix.join("include").display()))
                .arg(format!("-I{}", prefix.join("include/eigen3").display()))
                .arg("-o")
                .arg(binary)
                .arg(source)
                .arg(format!("-L{}", prefix.join("lib").display()))
                .arg("-lpinocchio_default")
                .arg(format!("-Wl,-rpath,{}", prefix.join("lib").display()));
            }
        }
        c
    }

    /// The benchmark program of `peer`, compiled into `cache` unless a binary of the same
    /// sources, flags and peer version is already there (Pinocchio's templates take minutes
    /// to compile on a loaded machine). `progress` hears about a compilation.
    pub fn program(
        &self,
        peer: ExternalPeer,
        cache: &Path,
        progress: &mut dyn FnMut(&str),
    ) -> Result<PathBuf, ExternalError> {
        let (file, text, version) = match peer {
            ExternalPeer::Mujoco => ("mujoco_bench.c", MUJOCO_C, &self.mujoco_version),
            ExternalPeer::Pinocchio => (
                "pinocchio_bench.cpp",
                PINOCCHIO_CPP,
                &self.pinocchio_version,
            ),
        };
        let source = cache.join(file);
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        (COMMON_H, text, version, format!("{self:?}")).hash(&mut hasher);
        let binary = cache.join(format!("{}_{:016x}", peer.name(), hasher.finish()));
        if binary.exists() {
            return Ok(binary);
        }
        write_atomically(&cache.join("bench_common.h"), COMMON_H.as_bytes())?;
        write_atomically(&source, text.as_bytes())?;
        let partial = binary.with_extension("partial");
        let mut command = self.compile_command(peer, &source, &partial);
        progress(&format!(
            "compiling the {} benchmark program ({file}, -O3; cached afterwards)",
            peer.name()
        ));
        run(&mut command, &format!("compiling {file}"))?;
        std::fs::rename(&partial, &binary).map_err(io(&binary))?;
        Ok(binary)
    }
}

/// The states file of the benchmark programs and the identity script.
pub fn states_file(states: &[State]) -> String {
    let dofs = states.first().map_or(0, |s| s.y.len());
    let mut s = format!("{dofs} {}\n", states.len());
    for state in states {
        let values: Vec<String> = state
            .y
            .iter()
            .chain(&state.yd)
            .map(|v| format!("{v:?}"))
            .collect();
        s += &values.join(" ");
        s.push('\n');
    }
    s
}

/// `M` (row-major) and bias forces `k − q` of one peer at one state.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerValues {
    /// Which peer.
    pub peer: ExternalPeer,
    /// Index of the state.
    pub state: usize,
    /// Mass matrix, row-major (kg m², …).
    pub mass_matrix: Vec<f64>,
    /// Bias forces (N m).
    pub bias: Vec<f64>,
}

/// One run of a benchmark program.
#[derive(Clone, Debug, PartialEq)]
pub struct ProgramRun {
    /// Median ns per evaluation of `M` + bias.
    pub ns_per_eval: f64,
    /// Its values at the first checked states.
    pub values: Vec<PeerValues>,
}

fn numbers(fields: &[&str], what: &str) -> Result<Vec<f64>, ExternalError> {
    fields
        .iter()
        .map(|f| {
            f.parse::<f64>().map_err(|e| ExternalError::Output {
                what: what.to_owned(),
                message: format!("`{f}`: {e}"),
            })
        })
        .collect()
}

fn parse_program(peer: ExternalPeer, out: &str) -> Result<ProgramRun, ExternalError> {
    let what = format!("the {} benchmark program", peer.name());
    let bad = |message: String| ExternalError::Output {
        what: what.clone(),
        message,
    };
    let mut values: Vec<PeerValues> = Vec::new();
    let mut ns = None;
    for line in out.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        match fields.as_slice() {
            ["M" | "bias", state, rest @ ..] => {
                let state: usize = state.parse().map_err(|_| bad(line.to_owned()))?;
                let v = numbers(rest, &what)?;
                if fields[0] == "M" {
                    values.push(PeerValues {
                        peer,
                        state,
                        mass_matrix: v,
                        bias: Vec::new(),
                    });
                } else {
                    match values.last_mut() {
                        Some(last) if last.state == state => last.bias = v,
                        _ => return Err(bad(format!("bias before M: {line}"))),
                    }
                }
            }
            ["ns_per_eval", v] => ns = Some(numbers(&[v], &what)?[0]),
            _ => {}
        }
    }
    let ns_per_eval = ns.ok_or_else(|| bad("no `ns_per_eval` line".to_owned()))?;
    Ok(ProgramRun {
        ns_per_eval,
        values,
    })
}

/// Run the benchmark `program` of `peer` on `chain` at `states` in `dir`: medians of `rounds`
/// batches of about `batch_ms` ms; returns the time and the values at the first `check`
/// states.
#[allow(clippy::too_many_arguments)]
pub fn run_program(
    peer: ExternalPeer,
    program: &Path,
    chain: &PeerChainModel,
    states: &[State],
    dir: &Path,
    rounds: usize,
    batch_ms: f64,
    check: usize,
) -> Result<ProgramRun, ExternalError> {
    let model = match peer {
        ExternalPeer::Mujoco => {
            let path = dir.join(format!("{}.xml", chain.name));
            write_atomically(&path, chain.mjcf().as_bytes())?;
            path
        }
        ExternalPeer::Pinocchio => {
            let path = dir.join(format!("{}.chain", chain.name));
            write_atomically(&path, chain.chain_file().as_bytes())?;
            path
        }
    };
    let states_path = dir.join(format!("{}.states", chain.name));
    write_atomically(&states_path, states_file(states).as_bytes())?;
    let out = run(
        Command::new(program)
            .arg(&model)
            .arg(&states_path)
            .arg(rounds.to_string())
            .arg(format!("{batch_ms}"))
            .arg(check.to_string()),
        &format!("{} ({})", program.display(), chain.name),
    )?;
    parse_program(peer, &out)
}

/// Run `python3 mbs-bench/python/peer_identity.py` on each `(chain, states)` (files in `dir`),
/// in one Python process: Pinocchio's and MuJoCo's `M` and bias forces through their Python
/// bindings, one list per model.
pub fn python_identity(
    models: &[(&PeerChainModel, &[State])],
    dir: &Path,
) -> Result<Vec<Vec<PeerValues>>, ExternalError> {
    let mut command = Command::new("python3");
    command.arg(IDENTITY_SCRIPT);
    for (chain, states) in models {
        let chain_path = dir.join(format!("{}.chain", chain.name));
        let mjcf_path = dir.join(format!("{}.xml", chain.name));
        let states_path = dir.join(format!("{}.states", chain.name));
        write_atomically(&chain_path, chain.chain_file().as_bytes())?;
        write_atomically(&mjcf_path, chain.mjcf().as_bytes())?;
        write_atomically(&states_path, states_file(states).as_bytes())?;
        command.arg(&chain_path).arg(&mjcf_path).arg(&states_path);
    }
    let out = run(&mut command, "python3 peer_identity.py")?;
    let what = "peer_identity.py".to_owned();
    let mut all = vec![Vec::new(); models.len()];
    for line in out.lines() {
        let v: serde_json::Value =
            serde_json::from_str(line).map_err(|e| ExternalError::Output {
                what: what.clone(),
                message: format!("{e}: {line}"),
            })?;
        let list = |key: &str| -> Vec<f64> {
            v[key]
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                .unwrap_or_default()
        };
        let peer = match v["peer"].as_str() {
            Some("pinocchio") => ExternalPeer::Pinocchio,
            Some("mujoco") => ExternalPeer::Mujoco,
            other => {
                return Err(ExternalError::Output {
                    what: what.clone(),
                    message: format!("unknown peer {other:?}"),
                });
            }
        };
        let model = v["model"]
            .as_u64()
            .and_then(|m| all.get_mut(m as usize))
            .ok_or_else(|| ExternalError::Output {
                what: what.clone(),
                message: format!("no such model: {line}"),
            })?;
        model.push(PeerValues {
            peer,
            state: v["state"].as_u64().unwrap_or(u64::MAX) as usize,
            mass_matrix: list("M"),
            bias: list("bias"),
        });
    }
    Ok(all)
}

/// The largest relative differences `(M, bias)` of `values` from the generic solver's `M^b`
/// and `k^b − q^b` at the same states: `|Δ| / max|M|` and `|Δ| / max(max|k|, max|q|)`. An
/// error if a state is unknown or a size differs.
pub fn differences_from_generic(
    model: &mbs_spec::Model,
    states: &[State],
    values: &[PeerValues],
) -> Result<(f64, f64), String> {
    let generic = GenericModel::new(model).map_err(|e| e.to_string())?;
    let dims = generic.dimensions();
    let n = dims.open_coordinates;
    let mut out = Evaluation::new(dims);
    let (mut worst_m, mut worst_bias) = (0.0_f64, 0.0_f64);
    for v in values {
        let s = states
            .get(v.state)
            .ok_or_else(|| format!("{}: no state {}", v.peer.name(), v.state))?;
        if v.mass_matrix.len() != n * n || v.bias.len() != n {
            return Err(format!(
                "{} at state {}: {} mass-matrix entries and {} bias forces for {n} coordinates",
                v.peer.name(),
                v.state,
                v.mass_matrix.len(),
                v.bias.len()
            ));
        }
        generic
            .evaluate(&s.y, &s.yd, &[], 0.0, &mut out)
            .map_err(|e| e.to_string())?;
        let scale_m = out.mass_matrix.amax();
        let scale_f = out.k.amax().max(out.q.amax());
        for i in 0..n {
            for j in 0..n {
                let d = (out.mass_matrix[(i, j)] - v.mass_matrix[i * n + j]).abs();
                worst_m = worst_m.max(d / scale_m);
            }
            let d = (out.k[i] - out.q[i] - v.bias[i]).abs();
            worst_bias = worst_bias.max(d / scale_f);
        }
    }
    Ok((worst_m, worst_bias))
}

/// A one-line summary of [`differences_from_generic`] for notes.
pub fn describe_differences(peer: ExternalPeer, m: f64, bias: f64) -> String {
    let mut s = String::new();
    write!(
        s,
        "{} vs generic solver: max relative difference M {m:.1e}, bias {bias:.1e}",
        peer.name()
    )
    .unwrap();
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn program_output_is_parsed_into_values_and_time() {
        let out = "dofs 2\nM 0 1 2 2 5\nbias 0 0.5 -1\nM 1 1 0 0 1\nbias 1 0 0\n\
                   ns_per_eval 123.5\nchecksum 3\n";
        let run = parse_program(ExternalPeer::Mujoco, out).unwrap();
        assert_eq!(run.ns_per_eval, 123.5);
        assert_eq!(run.values.len(), 2);
        assert_eq!(run.values[0].mass_matrix, [1.0, 2.0, 2.0, 5.0]);
        assert_eq!(run.values[0].bias, [0.5, -1.0]);
        assert!(parse_program(ExternalPeer::Mujoco, "dofs 1\n").is_err());
        assert!(parse_program(ExternalPeer::Mujoco, "bias 0 1\nns_per_eval 1\n").is_err());
    }

    #[test]
    fn states_file_round_trips_every_digit() {
        let states = vec![State {
            y: vec![0.1, -std::f64::consts::PI],
            yd: vec![1.0 / 3.0, 2e-300],
        }];
        let text = states_file(&states);
        let mut fields = text.split_whitespace();
        assert_eq!(fields.next(), Some("2"));
        assert_eq!(fields.next(), Some("1"));
        let back: Vec<f64> = fields.map(|f| f.parse().unwrap()).collect();
        assert_eq!(back, [0.1, -std::f64::consts::PI, 1.0 / 3.0, 2e-300]);
    }
}
