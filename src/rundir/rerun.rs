//! A run command given again over a folder it wrote before: an interrupted run of the same
//! scene is resumed, one of another scene is refused naming the difference, and a finished or
//! failed run is kept unless the caller says to overwrite it. Work is never deleted without a
//! word.

use super::status::{read_status, Status};
use super::NETWORK_NOTE_FILE;
use super::{read_checkpoint, read_network_note, CHECKPOINT_FILE, NETWORK_DATA_FILE};
use crate::protocol::checkpoint::Checkpoint;
use crate::scene::RunConfig;
use std::path::{Path, PathBuf};

/// What to do with the run folder a command is about to write.
#[derive(Debug)]
pub enum Rerun {
    /// Nothing there to keep: run from the start.
    Fresh,
    /// An interrupted (or killed) run of the same scene: continue it from its checkpoint.
    Resume(Box<Checkpoint>),
}

/// Why a run folder is not written over.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RerunError {
    /// A process is running in it now.
    #[error(
        "{}: another springnet process is running in this folder; wait for it, stop it, or give \
         another --out",
        dir.display()
    )]
    InUse {
        /// The folder.
        dir: PathBuf,
    },
    /// It holds an interrupted native run, which a LAMMPS run would replace.
    #[error(
        "{}: holds an interrupted native run with its checkpoint (`springnet run --resume {}` \
         continues it); give --overwrite to replace it with this run, or another --out",
        dir.display(),
        dir.display()
    )]
    NativeCheckpoint {
        /// The folder.
        dir: PathBuf,
    },
    /// It holds a finished run.
    #[error(
        "{}: holds a finished run (status.json: finished); give --overwrite to run it again \
         from the start, or another --out",
        dir.display()
    )]
    Finished {
        /// The folder.
        dir: PathBuf,
    },
    /// It holds a run that failed.
    #[error(
        "{}: holds a run that failed ({reason}); its trace is kept: give --overwrite to run it \
         again from the start, or another --out",
        dir.display()
    )]
    Failed {
        /// The folder.
        dir: PathBuf,
        /// Its status's reason.
        reason: String,
    },
    /// It holds an interrupted run of another scene.
    #[error(
        "{}: holds an interrupted run of another scene ({key}: {was} there, {now} now); run the \
         same scene to resume it, `springnet run --resume {}`, or give --overwrite to replace it",
        dir.display(),
        dir.display()
    )]
    OtherScene {
        /// The folder.
        dir: PathBuf,
        /// The first scene key that differs.
        key: String,
        /// Its value in the folder's checkpoint.
        was: String,
        /// Its value now.
        now: String,
    },
    /// It holds an unfinished run without a checkpoint to continue from.
    #[error(
        "{}: holds an unfinished run without a usable checkpoint ({message}); give --overwrite \
         to run it again from the start, or another --out",
        dir.display()
    )]
    NoCheckpoint {
        /// The folder.
        dir: PathBuf,
        /// Why the checkpoint cannot be used.
        message: String,
    },
}

/// What a run of `cfg` (on the network whose file has SHA-256 `network_sha256`, `None` for the
/// generated lattice) into `dir` should do with what `dir` holds; `overwrite` replaces anything
/// (the earlier outputs are removed, so no stale file describes the new run).
pub fn rerun_of(
    dir: &Path,
    cfg: &RunConfig,
    network_sha256: Option<&str>,
    overwrite: bool,
) -> Result<Rerun, RerunError> {
    let dir_buf = dir.to_path_buf();
    if super::folder_in_use(dir) {
        return Err(RerunError::InUse { dir: dir_buf });
    }
    let status = read_status(dir);
    let has_checkpoint = dir.join(CHECKPOINT_FILE).exists();
    if overwrite {
        remove_outputs(dir);
        return Ok(Rerun::Fresh);
    }
    let status = match status {
        Some(status) => status,
        // No status but a checkpoint: a run killed before it could say so.
        None if has_checkpoint => Status::Running,
        None if ["trace.csv", "summary.json"]
            .iter()
            .any(|f| dir.join(f).exists()) =>
        {
            return Err(RerunError::NoCheckpoint {
                dir: dir_buf,
                message: "it holds a trace without a status.json".into(),
            })
        }
        None => return Ok(Rerun::Fresh),
    };
    match status {
        Status::Finished => Err(RerunError::Finished { dir: dir_buf }),
        Status::Failed { reason } => Err(RerunError::Failed {
            dir: dir_buf,
            reason,
        }),
        Status::Running | Status::Interrupted { .. } => {
            let checkpoint = read_checkpoint(dir).map_err(|message| RerunError::NoCheckpoint {
                dir: dir_buf.clone(),
                message,
            })?;
            if let Some((key, was, now)) = first_difference(&checkpoint.scene, cfg) {
                return Err(RerunError::OtherScene {
                    dir: dir_buf,
                    key,
                    was,
                    now,
                });
            }
            let was = read_network_note(dir).ok().flatten().map(|n| n.sha256);
            if was.as_deref() != network_sha256 {
                let name = |s: Option<&str>| {
                    s.map_or("the generated lattice".into(), |s| {
                        format!("the file of sha256 {s}")
                    })
                };
                return Err(RerunError::OtherScene {
                    dir: dir_buf,
                    key: "network".into(),
                    was: name(was.as_deref()),
                    now: name(network_sha256),
                });
            }
            Ok(Rerun::Resume(Box::new(checkpoint)))
        }
    }
}

/// For a run that cannot be resumed (a LAMMPS run, which starts anew): a folder that holds a
/// finished run is refused unless `overwrite`; anything else there is run again from the start
/// (its earlier outputs removed when `overwrite`).
pub fn start_anew_in(dir: &Path, overwrite: bool) -> Result<(), RerunError> {
    let dir_buf = dir.to_path_buf();
    if super::folder_in_use(dir) {
        return Err(RerunError::InUse { dir: dir_buf });
    }
    if overwrite {
        remove_outputs(dir);
        return Ok(());
    }
    match read_status(dir) {
        Some(Status::Finished) => Err(RerunError::Finished { dir: dir_buf }),
        _ if dir.join(CHECKPOINT_FILE).exists() => {
            Err(RerunError::NativeCheckpoint { dir: dir_buf })
        }
        _ => Ok(()),
    }
}

/// The first key (in the scene's own order) whose value differs, with both values; the worker
/// thread count is not the scene (traces are the same on any count).
fn first_difference(was: &RunConfig, now: &RunConfig) -> Option<(String, String, String)> {
    let (a, b) = (
        serde_json::to_value(was).ok()?,
        serde_json::to_value(now).ok()?,
    );
    let (a, b) = (a.as_object()?, b.as_object()?);
    a.iter()
        .filter(|(key, _)| key.as_str() != "threads")
        .find(|(key, value)| b.get(*key) != Some(value))
        .map(|(key, value)| {
            let now = b.get(key).map_or("absent".into(), |v| v.to_string());
            (key.clone(), value.to_string(), now)
        })
}

/// Removes what an earlier run wrote into `dir` (its outputs are rewritten by the new run).
fn remove_outputs(dir: &Path) {
    let files = [
        "summary.json",
        "status.json",
        CHECKPOINT_FILE,
        NETWORK_NOTE_FILE,
        NETWORK_DATA_FILE,
        super::FINAL_DATA_FILE,
        "trace.csv",
        "broken.csv",
        crate::observe::dump::DUMP_FILE,
        crate::observe::dump::EQUILIBRATE_DUMP_FILE,
        crate::observe::dump::BONDS_DUMP_FILE,
    ];
    for name in files {
        let _ = std::fs::remove_file(dir.join(name));
    }
}
