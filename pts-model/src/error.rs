//! The error type of the `pts` library and CLI, and the exit code each error maps to.

use mbs_runtime::{ModelError, RuntimeError};

use crate::plot::PlotError;

/// Exit code of a usage error (malformed option, unknown parameter), as clap uses.
pub const EXIT_USAGE: u8 = 2;
/// Exit code of a failed run (solver, I/O).
pub const EXIT_FAILURE: u8 = 1;
/// Exit code when the reader of standard output went away: 128 + SIGPIPE, what a shell reports
/// for a program that a broken pipe ends, so `set -o pipefail` scripts see what they see for
/// `cat`. Nothing is printed.
pub const EXIT_BROKEN_PIPE: u8 = 141;

/// Everything that can go wrong in `pts`.
#[derive(Debug, thiserror::Error)]
pub enum PtsError {
    /// The user asked for something that cannot be done (bad value, unknown parameter).
    #[error("{0}")]
    Usage(String),
    /// The embedded spec does not check (a build defect, reported with its diagnostics).
    #[error("the embedded spec `specs/pts2d.toml` is invalid:\n{0}")]
    Spec(String),
    /// The model does not have something the PTS scenario needs (an input or output name).
    #[error("the model lacks {0}")]
    Missing(String),
    /// The benchmark report could not run.
    #[error("bench: {0}")]
    Bench(String),
    /// The runtime failed (loop closure, integration, statics, linearization).
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// Writing a result file failed.
    #[error("cannot write `{path}`: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Standard output could not be written (a full disk, a device error).
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    /// The reader of standard output closed it (`pts … | head -1`): the run ends quietly.
    #[error("standard output was closed by its reader")]
    BrokenPipe,
    /// Drawing a figure failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

impl From<ModelError> for PtsError {
    fn from(error: ModelError) -> Self {
        match error {
            ModelError::UnknownParameter { .. } | ModelError::InvalidParameter { .. } => {
                PtsError::Usage(error.to_string())
            }
            ModelError::Dimension { .. } | ModelError::NotGenerated { .. } => {
                PtsError::Runtime(RuntimeError::Model(error))
            }
        }
    }
}

impl PtsError {
    /// The process exit code for this error: 2 for usage errors, 141 for a closed standard
    /// output, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            PtsError::Usage(_) => EXIT_USAGE,
            PtsError::BrokenPipe => EXIT_BROKEN_PIPE,
            _ => EXIT_FAILURE,
        }
    }

    /// An error writing standard output: [`PtsError::BrokenPipe`] if its reader went away.
    pub fn stdout(source: std::io::Error) -> Self {
        if source.kind() == std::io::ErrorKind::BrokenPipe {
            PtsError::BrokenPipe
        } else {
            PtsError::Stdout(source)
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        PtsError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
