//! A run folder, as `springnet run` and `springnet lammps` write it: `trace.csv` and
//! `broken.csv` as the run goes, `summary.json` (written last, atomically), `status.json`
//! (running / finished / failed / interrupted) and, while a native run may be resumed,
//! `checkpoint.bin`. One lifecycle ([`run_in_folder`]) keeps status.json for every engine;
//! [`run_native`] and [`resume_native`] are the native run into a folder.

mod folder_sink;
mod lifecycle;
mod native;
mod network_note;
mod rerun;
mod status;
mod stop;
mod summary;

pub use folder_sink::{EndHook, FolderSink};
pub use lifecycle::{
    folder_in_use, run_in_folder, FolderError, FolderLock, Interruption, OnInterrupt, LOCK_FILE,
};
pub use native::{
    checkpoint_to_resume, record_native_run, resume_native, run_native, run_native_perturbed,
    vector_unit_warning, NativeRun, NativeRunError, ResumeError,
};
pub use network_note::{
    read_network_note, write_network_note, BondType, NetworkNote, NETWORK_DATA_FILE,
    NETWORK_NOTE_FILE,
};
pub use rerun::{rerun_of, start_anew_in, Rerun, RerunError};
pub use status::{is_finished, read_status, write_status, Status};
pub use stop::StopSignal;
pub use summary::{summarise, write_summary, RunTotals, SchemeNote, Summary};

use crate::protocol::checkpoint::Checkpoint;
use std::path::Path;

/// The data file in which a run folder keeps its network at the end of the run
/// (`springnet run --write-final`; written by [`crate::lammps::data::final_network_hook`]).
pub const FINAL_DATA_FILE: &str = "final.data";

/// The checkpoint file of a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// Reads `DIR/checkpoint.bin`; errors name the file.
pub fn read_checkpoint(dir: &Path) -> Result<Checkpoint, String> {
    let path = dir.join(CHECKPOINT_FILE);
    let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Checkpoint::from_bytes(&bytes, &path.display().to_string()).map_err(|e| e.to_string())
}
