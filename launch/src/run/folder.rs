//! Owning a run folder: one run at a time holds its lock (the OS releases it however the run
//! ends), a folder that holds another run's files is refused unless the user asks to start
//! afresh, and then none of those files survives.

use std::fs::{File, TryLockError};
use std::io::Write;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

/// The files and folders a run writes into its folder (`interface.md`, "The run folder
/// holds"); anything else there (an experiment's `config-in.toml`, a user's notes) is not the
/// run's and is left alone.
pub const RUN_FILES: &[&str] = &[
    "config.toml",
    "episodes.csv",
    "episodes.kwy",
    "summary.json",
    "logs",
    aarl_protocol::checkpoint::DIR,
    aarl_server::run::replay::DIR,
];
/// The lock file (kept after the run: removing it could race a run that is taking it).
pub const LOCK: &str = ".lock";

/// A run folder held by this process until the value is dropped.
#[derive(Debug)]
pub struct RunFolder {
    _lock: File,
}

#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("{path} is in use by another run{holder}")]
    Busy { path: String, holder: String },
    #[error(
        "{path} already holds a run ({files}); use --force to start afresh there (its files are \
         removed), or another --out"
    )]
    Used { path: String, files: String },
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> FolderError + '_ {
    move |source| FolderError::Io {
        path: path.display().to_string(),
        source,
    }
}

impl RunFolder {
    /// Creates `path` if needed and takes it: fails if another run holds it (its lock, or its
    /// processes still running there) or if it holds a run's files, unless `force`, which
    /// removes them.
    pub fn acquire(path: &Path, force: bool) -> Result<RunFolder, FolderError> {
        RunFolder::take(path, if force { Use::Force } else { Use::Fresh })
    }

    /// Takes the folder of an earlier run to go on with it (`aarl run --resume`): its files
    /// stay.
    pub fn resume(path: &Path) -> Result<RunFolder, FolderError> {
        RunFolder::take(path, Use::Resume)
    }

    fn take(path: &Path, how: Use) -> Result<RunFolder, FolderError> {
        std::fs::create_dir_all(path).map_err(io(path))?;
        let lock_path = path.join(LOCK);
        let lock = File::options()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&lock_path)
            .map_err(io(&lock_path))?;
        let busy = |holder: String| FolderError::Busy {
            path: path.display().to_string(),
            holder,
        };
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let pid = std::fs::read_to_string(&lock_path).unwrap_or_default();
                let pid = pid.trim();
                return Err(busy(if pid.is_empty() {
                    String::new()
                } else {
                    format!(" (pid {pid})")
                }));
            }
            Err(TryLockError::Error(e)) => return Err(io(&lock_path)(e)),
        }
        // A run whose launcher was killed: its processes end within moments
        // (`follow_launcher`), but until they do they may still write here.
        if let Some(pid) = process_writing_to(path) {
            return Err(busy(format!(" (its process {pid} is still ending)")));
        }
        let found: Vec<&str> = RUN_FILES
            .iter()
            .copied()
            .filter(|f| path.join(f).exists())
            .collect();
        if !found.is_empty() && how != Use::Resume {
            if how == Use::Fresh {
                return Err(FolderError::Used {
                    path: path.display().to_string(),
                    files: found.join(", "),
                });
            }
            remove_run_files(path, &[])?;
        }
        // Who holds it, for the message another run prints (through the locked handle: a
        // second handle's close must not touch the lock).
        let mut lock = lock;
        lock.set_len(0).map_err(io(&lock_path))?;
        writeln!(lock, "{}", std::process::id()).map_err(io(&lock_path))?;
        Ok(RunFolder { _lock: lock })
    }
}

/// Removes the run files in `path` (those of [`RUN_FILES`] not in `keep`).
pub fn remove_run_files(path: &Path, keep: &[&str]) -> Result<(), FolderError> {
    for f in RUN_FILES.iter().filter(|f| !keep.contains(f)) {
        let p = path.join(f);
        let removed = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else if p.exists() {
            std::fs::remove_file(&p)
        } else {
            continue;
        };
        removed.map_err(io(&p))?;
    }
    Ok(())
}

/// What the run taking a folder does with an earlier run's files there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Use {
    /// Refuse them.
    Fresh,
    /// Remove them.
    Force,
    /// Go on with them.
    Resume,
}

/// An aarl process other than this one started with `--out` naming `folder`. Only aarl's own
/// programs count: a wrapper such as `time` or `timeout` repeats its child's arguments.
fn process_writing_to(folder: &Path) -> Option<u32> {
    let want: PathBuf = folder.canonicalize().ok()?;
    aarl_protocol::procfs::processes().find_map(|(pid, args)| {
        let program = args
            .first()
            .map(|a| Path::new(std::ffi::OsStr::from_bytes(a)))?;
        let name = program.file_name()?.to_str()?;
        if !["aarl", "aarl-server", "aarl-taker"].contains(&name) {
            return None;
        }
        let cwd = std::fs::read_link(format!("/proc/{pid}/cwd")).ok()?;
        args.windows(2)
            .filter(|w| w[0] == b"--out")
            .any(|w| {
                let out = Path::new(std::ffi::OsStr::from_bytes(&w[1]));
                cwd.join(out).canonicalize().ok().as_deref() == Some(&want)
            })
            .then_some(pid)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `acquire`, retried for a moment while it is busy: other tests of this binary fork
    /// processes, and a child shares the lock until its `exec` closes the handle.
    fn acquire_soon(run: &Path, force: bool) -> Result<RunFolder, FolderError> {
        let until = std::time::Instant::now() + std::time::Duration::from_secs(2);
        loop {
            match RunFolder::acquire(run, force) {
                Err(FolderError::Busy { .. }) if std::time::Instant::now() < until => {
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                other => return other,
            }
        }
    }

    #[test]
    fn a_folder_is_held_by_one_run_and_a_used_one_needs_force() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("run");
        let held = RunFolder::acquire(&run, false).unwrap();
        let e = RunFolder::acquire(&run, false).unwrap_err();
        assert!(matches!(e, FolderError::Busy { .. }), "{e}");
        assert!(
            e.to_string()
                .contains(&format!("pid {}", std::process::id())),
            "{e}"
        );
        drop(held);
        // The run's files mean the folder is used; other files do not.
        std::fs::write(run.join("notes.txt"), "mine").unwrap();
        drop(acquire_soon(&run, false).unwrap());
        std::fs::create_dir_all(run.join("logs")).unwrap();
        std::fs::write(run.join("logs/server.log"), "old").unwrap();
        std::fs::write(run.join("episodes.csv"), "old").unwrap();
        let e = acquire_soon(&run, false).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{} already holds a run (episodes.csv, logs); use --force to start afresh there \
                 (its files are removed), or another --out",
                run.display()
            )
        );
        drop(acquire_soon(&run, true).unwrap());
        assert!(!run.join("episodes.csv").exists() && !run.join("logs").exists());
        assert!(run.join("notes.txt").exists());
    }
}
