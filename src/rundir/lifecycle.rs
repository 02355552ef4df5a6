//! The life of one run folder, the same for every engine: `status.json` says running while the
//! work runs, then finished (the work wrote summary.json and whatever else the folder holds),
//! interrupted (with how to continue) or failed (with the reason). Native runs, LAMMPS runs,
//! sweeps, cross-checks and modulus runs all go through [`run_in_folder`].

use super::status::{write_status, Status};
#[cfg(doc)]
use super::summary::Summary;
use super::CHECKPOINT_FILE;
use std::fmt::Display;
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// An error of a run folder's work that can tell an interruption (a stop request) from a
/// failure.
pub trait Interruption: Display {
    /// Whether the work stopped because it was asked to.
    fn is_interruption(&self) -> bool;
}

/// What an interrupted folder's status.json says.
#[derive(Clone, Debug, PartialEq)]
pub struct OnInterrupt {
    /// Why it stopped ("stopped by SIGINT").
    pub reason: String,
    /// How to continue ("springnet run --resume DIR", "run the same command again").
    pub resume: String,
    /// Whether checkpoint.bin stays for a resume (false: the run starts over and its checkpoint
    /// is removed).
    pub keep_checkpoint: bool,
}

/// A run folder that could not be kept up, or whose work failed.
#[derive(Debug, Error)]
pub enum FolderError<E: std::error::Error> {
    /// The folder cannot be created.
    #[error("creating {}: {source}", path.display())]
    Create {
        /// The folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
    /// Another process is running in it.
    #[error(
        "{}: another springnet process is running in this folder (it holds {}); wait for it or \
         stop it",
        path.display(),
        LOCK_FILE
    )]
    Busy {
        /// The folder.
        path: PathBuf,
    },
    /// Its status.json cannot be written.
    #[error("writing {}: {source}", path.display())]
    Status {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
    /// The work itself failed or was interrupted.
    #[error(transparent)]
    Work(E),
}

impl<E: std::error::Error + Interruption> FolderError<E> {
    /// Whether the work was interrupted.
    pub fn is_interruption(&self) -> bool {
        matches!(self, FolderError::Work(e) if e.is_interruption())
    }
}

/// Runs `work` for the folder `dir` (created if missing) and records how it ended in its
/// status.json: running before, then finished (checkpoint.bin removed) when `work` returns what
/// it wrote (a run's [`Summary`], a modulus point's report), interrupted as `on_interrupt` says
/// when it was stopped, failed with its message otherwise.
pub fn run_in_folder<T, E: std::error::Error + Interruption>(
    dir: &Path,
    on_interrupt: impl FnOnce() -> OnInterrupt,
    work: impl FnOnce() -> Result<T, E>,
) -> Result<T, FolderError<E>> {
    std::fs::create_dir_all(dir).map_err(|source| FolderError::Create {
        path: dir.to_path_buf(),
        source,
    })?;
    let status = |source| FolderError::Status {
        path: dir.join("status.json"),
        source,
    };
    let _lock = FolderLock::take(dir)?;
    write_status(dir, &Status::Running).map_err(status)?;
    match work() {
        Ok(done) => {
            write_status(dir, &Status::Finished).map_err(status)?;
            let _ = std::fs::remove_file(dir.join(CHECKPOINT_FILE));
            Ok(done)
        }
        Err(e) if e.is_interruption() => {
            let note = on_interrupt();
            if !note.keep_checkpoint {
                let _ = std::fs::remove_file(dir.join(CHECKPOINT_FILE));
            }
            let status = Status::Interrupted {
                reason: note.reason,
                resume: note.resume,
            };
            let _ = write_status(dir, &status);
            Err(FolderError::Work(e))
        }
        Err(e) => {
            let _ = write_status(
                dir,
                &Status::Failed {
                    reason: format!("{e:#}"),
                },
            );
            Err(FolderError::Work(e))
        }
    }
}

/// The file a running process holds locked in its run folder.
pub const LOCK_FILE: &str = ".springnet.lock";

/// An exclusive lock on a run folder for as long as it lives (released when dropped, and by the
/// system when the process dies, so a killed run leaves no stale lock). On a file system that
/// has no locks, the folder runs unguarded.
pub struct FolderLock {
    _file: std::fs::File,
}

impl FolderLock {
    /// Takes the folder's lock, or answers [`FolderError::Busy`] when another process holds it.
    pub fn take<E: std::error::Error>(dir: &Path) -> Result<FolderLock, FolderError<E>> {
        use std::os::unix::io::AsRawFd;
        let path = dir.join(LOCK_FILE);
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|source| FolderError::Status { path, source })?;
        // SAFETY: flock on a descriptor this function owns.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            // Held by another process. A file system without locks (some network mounts answer
            // ENOLCK) runs unguarded rather than refusing every run.
            if std::io::Error::last_os_error().raw_os_error() == Some(libc::EWOULDBLOCK) {
                return Err(FolderError::Busy {
                    path: dir.to_path_buf(),
                });
            }
        }
        Ok(FolderLock { _file: file })
    }
}

/// Whether another process holds the folder's lock (is running in it now).
pub fn folder_in_use(dir: &Path) -> bool {
    dir.join(LOCK_FILE).exists()
        && matches!(
            FolderLock::take::<std::io::Error>(dir),
            Err(FolderError::Busy { .. })
        )
}

impl Interruption for crate::protocol::outcome::RunError {
    fn is_interruption(&self) -> bool {
        use crate::protocol::outcome::RunError;
        matches!(
            self,
            RunError::Interrupted { .. } | RunError::StoppedQuasistatic { .. }
        )
    }
}
