//! The result directory of `pts simulate`: every file is written under a temporary name in the
//! same directory and renamed into place when complete, so each file is either complete or
//! absent (a signal or a full disk mid-write leaves at most a hidden `.pts-tmp-…` file), and
//! `manifest.json`, written last, lists what this run wrote, so files an earlier run left
//! beside them are recognisable.
//!
//! Written by hand rather than with the `tempfile` crate: the figures are drawn by plotters,
//! which takes a path (and picks the PNG encoder from its extension), so the temporary file
//! must be a plain path with the final extension; what remains is a name and one rename.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::PtsError;

/// The manifest's file name.
pub const MANIFEST_NAME: &str = "manifest.json";

/// Prefix of the temporary names (hidden; the process id follows, then the final name).
pub const TEMPORARY_PREFIX: &str = ".pts-tmp-";

/// One file this run wrote.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct WrittenFile {
    /// File name inside the directory.
    pub name: String,
    /// Size (bytes).
    pub bytes: u64,
}

/// `manifest.json`: what produced the files beside it and which they are.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Manifest<T: Serialize> {
    /// `pts`.
    pub program: &'static str,
    /// The version of `pts` (`CARGO_PKG_VERSION`).
    pub version: &'static str,
    /// The command line, program name first.
    pub command: Vec<String>,
    /// The command's settings and results (options, every parameter value, the summary).
    pub run: T,
    /// The files this run wrote, in the order written.
    pub files: Vec<WrittenFile>,
}

/// A directory being filled with the files of one run.
#[derive(Debug)]
pub struct ResultDir {
    dir: PathBuf,
    written: Vec<WrittenFile>,
}

impl ResultDir {
    /// Check `dir` before any work is done: create it if missing, refuse a path that exists
    /// and is not a directory, check that a file can be created in it, and remove an earlier
    /// run's manifest (so that a run that fails leaves no manifest claiming the files).
    ///
    /// # Errors
    /// [`PtsError::Usage`] if `dir` names something other than a directory; [`PtsError::Io`]
    /// if it cannot be created or written to.
    pub fn prepare(dir: &Path) -> Result<Self, PtsError> {
        match std::fs::metadata(dir) {
            Ok(meta) if !meta.is_dir() => {
                return Err(PtsError::Usage(format!(
                    "--out `{}` exists and is not a directory",
                    dir.display()
                )));
            }
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir_all(dir).map_err(|e| PtsError::io(dir, e))?;
            }
            Err(e) => return Err(PtsError::io(dir, e)),
        }
        let results = ResultDir {
            dir: dir.to_path_buf(),
            written: Vec::new(),
        };
        let probe = results.temporary("probe");
        std::fs::File::create(&probe).map_err(|e| PtsError::io(dir, e))?;
        std::fs::remove_file(&probe).map_err(|e| PtsError::io(&probe, e))?;
        let manifest = dir.join(MANIFEST_NAME);
        match std::fs::remove_file(&manifest) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(PtsError::io(&manifest, e)),
        }
        Ok(results)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The temporary name of `name`: same directory, same extension.
    fn temporary(&self, name: &str) -> PathBuf {
        self.dir
            .join(format!("{TEMPORARY_PREFIX}{}-{name}", std::process::id()))
    }

    /// Write file `name`: `write(path)` writes it at a temporary path, which is then synced
    /// and renamed to `name`. On an error the temporary file is removed and `name` is left as
    /// it was. Returns the final path.
    ///
    /// # Errors
    /// The error of `write`, or [`PtsError::Io`] from syncing or renaming.
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&Path) -> Result<(), PtsError>,
    ) -> Result<PathBuf, PtsError> {
        let temporary = self.temporary(name);
        let target = self.dir.join(name);
        let result = write(&temporary).and_then(|()| {
            let file = std::fs::File::open(&temporary).map_err(|e| PtsError::io(&target, e))?;
            file.sync_all().map_err(|e| PtsError::io(&target, e))?;
            let bytes = file.metadata().map_err(|e| PtsError::io(&target, e))?.len();
            std::fs::rename(&temporary, &target).map_err(|e| PtsError::io(&target, e))?;
            Ok(bytes)
        });
        match result {
            Ok(bytes) => {
                self.written.push(WrittenFile {
                    name: name.to_owned(),
                    bytes,
                });
                Ok(target)
            }
            Err(e) => {
                // Best effort: the temporary file may not exist (the writer failed to create it).
                let _ = std::fs::remove_file(&temporary);
                Err(e)
            }
        }
    }

    /// Write file `name` with a buffered writer, as [`ResultDir::write`] does.
    ///
    /// # Errors
    /// As [`ResultDir::write`].
    pub fn write_with(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<PathBuf, PtsError> {
        let target = self.dir.join(name);
        self.write(name, |path| {
            let file = std::fs::File::create(path).map_err(|e| PtsError::io(&target, e))?;
            let mut writer = std::io::BufWriter::new(file);
            write(&mut writer)
                .and_then(|()| writer.flush())
                .map_err(|e| PtsError::io(&target, e))
        })
    }

    /// The files written so far.
    pub fn written(&self) -> &[WrittenFile] {
        &self.written
    }

    /// Write `manifest.json` last (atomically too), listing the files written before it.
    /// Returns the paths of all files of the run, the manifest last.
    ///
    /// # Errors
    /// [`PtsError::Io`] if the manifest cannot be written.
    pub fn finish<T: Serialize>(
        mut self,
        command: Vec<String>,
        run: T,
    ) -> Result<Vec<PathBuf>, PtsError> {
        let manifest = Manifest {
            program: "pts",
            version: env!("CARGO_PKG_VERSION"),
            command,
            run,
            files: self.written.clone(),
        };
        let text = serde_json::to_string_pretty(&manifest)
            .map_err(|e| PtsError::io(&self.dir.join(MANIFEST_NAME), std::io::Error::other(e)))?;
        self.write_with(MANIFEST_NAME, |w| {
            w.write_all(text.as_bytes())?;
            w.write_all(b"\n")
        })?;
        Ok(self
            .written
            .iter()
            .map(|f| self.dir.join(&f.name))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("pts-results-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn files_appear_complete_and_the_manifest_lists_them() {
        let dir = fresh("ok");
        let mut results = ResultDir::prepare(&dir).unwrap();
        results
            .write_with("a.csv", |w| w.write_all(b"t,x\n0,1\n"))
            .unwrap();
        let paths = results.finish(vec!["pts".into()], 42).unwrap();
        assert_eq!(paths, vec![dir.join("a.csv"), dir.join(MANIFEST_NAME)]);
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join(MANIFEST_NAME)).unwrap()).unwrap();
        assert_eq!(manifest["files"][0]["name"], "a.csv");
        assert_eq!(manifest["files"][0]["bytes"], 8);
        assert_eq!(manifest["run"], 42);
        // Nothing temporary is left.
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(
            names.iter().all(|n| !n.starts_with(TEMPORARY_PREFIX)),
            "{names:?}"
        );
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = fresh("fail");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.csv"), b"old").unwrap();
        std::fs::write(dir.join(MANIFEST_NAME), b"{}").unwrap();
        let mut results = ResultDir::prepare(&dir).unwrap();
        // The earlier run's manifest is gone as soon as a new run starts.
        assert!(!dir.join(MANIFEST_NAME).exists());
        let err = results
            .write_with("a.csv", |w| {
                w.write_all(b"half a row")?;
                Err(std::io::Error::other("disk full"))
            })
            .unwrap_err();
        assert!(err.to_string().contains("disk full"), "{err}");
        assert_eq!(std::fs::read(dir.join("a.csv")).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        assert!(results.written().is_empty());
    }

    #[test]
    fn a_regular_file_is_not_an_output_directory() {
        let dir = fresh("file");
        std::fs::write(&dir, b"x").unwrap();
        let err = ResultDir::prepare(&dir).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("is not a directory"), "{err}");
        std::fs::remove_file(&dir).unwrap();
    }
}
