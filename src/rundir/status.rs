//! `status.json`: where a run folder stands (running, finished, failed, interrupted), so that
//! sweeps and cross-checks tell finished runs from dead ones.

use crate::observe::files::write_atomic;
use serde::{Deserialize, Serialize};
use std::io;
use std::path::Path;

/// Run status, for sweeps and cross-checks that must tell finished runs from dead ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Status {
    /// Started and not finished (or killed).
    Running,
    /// Finished; summary.json is complete.
    Finished,
    /// Stopped with an error.
    Failed {
        /// What went wrong.
        reason: String,
    },
    /// Stopped by a signal (a native run after writing its checkpoint); `resume` says how to
    /// continue it.
    Interrupted {
        /// The signal (SIGINT, SIGTERM).
        reason: String,
        /// `springnet run --resume DIR`.
        resume: String,
    },
}

/// Writes `DIR/status.json` atomically.
pub fn write_status(dir: &Path, status: &Status) -> io::Result<()> {
    write_atomic(
        &dir.join("status.json"),
        serde_json::to_string_pretty(status)
            .expect("status serialises")
            .as_bytes(),
    )
}

/// Reads `DIR/status.json`, if any.
pub fn read_status(dir: &Path) -> Option<Status> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("status.json")).ok()?).ok()
}

/// Whether a run folder holds a finished run (status finished and its summary written).
pub fn is_finished(run_dir: &Path) -> bool {
    matches!(read_status(run_dir), Some(Status::Finished)) && run_dir.join("summary.json").exists()
}
