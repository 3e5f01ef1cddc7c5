//! Where the command's text and files go: standard output that tolerates a closed pipe
//! (`mbs emit spec | head -1` ends quietly) and reports a full disk as one line, the error type
//! of the commands, and files written complete or not at all (a temporary name in the target
//! directory, then a rename).

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What a command can fail with; each maps to one line on stderr and an exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The spec or scenario has errors (already rendered), exit 1.
    #[error("{0}")]
    Rendered(String),
    /// A run, analysis or file failed, exit 1.
    #[error("error: {0}")]
    Failed(String),
    /// A bad option, exit 2.
    #[error("error: {0}")]
    Usage(String),
    /// Standard output was closed by the reader: stop quietly, exit 0.
    #[error("")]
    BrokenPipe,
}

impl CliError {
    /// Report the error on stderr and give the exit code.
    pub fn report(self) -> ExitCode {
        match self {
            CliError::BrokenPipe => ExitCode::SUCCESS,
            CliError::Rendered(text) => {
                eprint!("{text}");
                ExitCode::from(1)
            }
            e @ CliError::Failed(_) => {
                eprintln!("{e}");
                ExitCode::from(1)
            }
            e @ CliError::Usage(_) => {
                eprintln!("{e}");
                ExitCode::from(2)
            }
        }
    }
}

impl From<mbs_runtime::RuntimeError> for CliError {
    fn from(e: mbs_runtime::RuntimeError) -> Self {
        CliError::Failed(e.to_string())
    }
}

/// Write `text` to standard output and flush it. A reader that went away (`EPIPE`) is
/// [`CliError::BrokenPipe`]; any other failure (e.g. `ENOSPC` on `> /dev/full`) is one line.
pub fn stdout(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            ErrorKind::BrokenPipe => CliError::BrokenPipe,
            _ => CliError::Failed(format!("cannot write to standard output: {e}")),
        })
}

/// `result` as the process's exit code.
pub fn finish(result: Result<(), CliError>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}

/// A temporary name beside `path` that keeps its extension (the PNG encoder picks the format
/// from it): `dir/.name.tmp-PID.ext`.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let (stem, ext) = match name.rsplit_once('.') {
        Some((stem, ext)) => (stem.to_owned(), format!(".{ext}")),
        None => (name.clone(), String::new()),
    };
    path.with_file_name(format!(".{stem}.tmp-{}{ext}", std::process::id()))
}

/// Move a finished temporary file into place.
pub fn commit(temporary: &Path, path: &Path) -> Result<(), CliError> {
    std::fs::rename(temporary, path).map_err(|e| {
        std::fs::remove_file(temporary).ok();
        CliError::Failed(format!("cannot write `{}`: {e}", path.display()))
    })
}

/// Write `bytes` to `path`, complete or not at all.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let temporary = temporary_path(path);
    std::fs::write(&temporary, bytes).map_err(|e| {
        std::fs::remove_file(&temporary).ok();
        CliError::Failed(format!("cannot write `{}`: {e}", path.display()))
    })?;
    commit(&temporary, path)
}

/// Create the output directory.
pub fn create_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Failed(format!("cannot create `{}`: {e}", dir.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_keep_the_extension_and_the_directory() {
        let t = temporary_path(Path::new("out/run.png"));
        assert_eq!(t.parent(), Some(Path::new("out")));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(".run.tmp-") && name.ends_with(".png"),
            "{name}"
        );
    }
}
