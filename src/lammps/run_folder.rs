//! A LAMMPS run into a run folder: the deck written there, `lmp` run on it (serial, or under
//! mpirun), and its output turned into the files a native run writes (trace.csv, broken.csv,
//! summary.json), through the run folder's lifecycle ([`run_in_folder`]).

use super::deck::{write_deck, WriteDeckError, TRACE_FILE};
use super::output::{read_trace_txt, to_run_files, BondFrames, OutputError};
use super::runner::{Lammps, LammpsTiming, RunnerError};
use crate::network::Network;
use crate::observe::files::CsvLog;
use crate::rundir::{
    run_in_folder, summarise, write_summary, FolderError, Interruption, OnInterrupt, RunTotals,
    StopSignal, Summary,
};
use crate::scene::RunConfig;
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A LAMMPS run that could not be made, run or read back.
#[derive(Debug, Error)]
pub enum LammpsRunError {
    /// The deck cannot be made or written.
    #[error(transparent)]
    Deck(#[from] WriteDeckError),
    /// LAMMPS cannot be started, failed, or was stopped.
    #[error(transparent)]
    Runner(#[from] RunnerError),
    /// Its trace cannot be read.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Its trace and broken-bond frames do not fit the network.
    #[error("{0}")]
    Frames(String),
    /// The run files cannot be written.
    #[error("writing the run files in {}: {source}", dir.display())]
    Write {
        /// The run folder.
        dir: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

impl Interruption for LammpsRunError {
    fn is_interruption(&self) -> bool {
        matches!(
            self,
            LammpsRunError::Runner(RunnerError::Interrupted { .. })
        )
    }
}

/// What an interrupted LAMMPS run's status.json says: LAMMPS was stopped with it, and the run
/// starts anew when the command is given again.
pub fn interrupted_note(stop: Option<&StopSignal>) -> OnInterrupt {
    OnInterrupt {
        reason: format!(
            "stopped by {}; LAMMPS was stopped too",
            stop.map_or("a signal", StopSignal::name)
        ),
        resume: "run the same command again".into(),
        keep_checkpoint: false,
    }
}

/// Runs the scene `cfg` on `network` in LAMMPS in the folder `out`, stopping LAMMPS (with its
/// MPI ranks) when `stop` is requested: status.json then says interrupted, and running the same
/// command again starts the LAMMPS run anew.
pub fn run_lammps(
    cfg: &RunConfig,
    network: &Network,
    lammps: &Lammps,
    out: &Path,
    stop: Option<&StopSignal>,
) -> Result<Summary, FolderError<LammpsRunError>> {
    run_in_folder(
        out,
        || interrupted_note(stop),
        || record_lammps_run(cfg, network, lammps, out, stop),
    )
}

/// The work of a LAMMPS run folder: the deck written, LAMMPS run on it, its trace and
/// broken-bond frames turned into trace.csv, broken.csv and summary.json.
pub fn record_lammps_run(
    cfg: &RunConfig,
    network: &Network,
    lammps: &Lammps,
    out: &Path,
    stop: Option<&StopSignal>,
) -> Result<Summary, LammpsRunError> {
    write_deck(cfg, network, out)?;
    let (timing, frames) = lammps.run_until(out, stop.map(StopSignal::flag))?;
    let executable = std::fs::canonicalize(&lammps.lmp).unwrap_or_else(|_| lammps.lmp.clone());
    let ran = LammpsRan {
        executable: Some(executable.display().to_string()),
        ranks: Some(lammps.np),
    };
    write_run_files(cfg, network, out, &timing, &frames, &ran)
}

/// Which LAMMPS ran a deck, for summary.json (unknown for a deck run by hand).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LammpsRan {
    /// The executable, as an absolute path where it resolves.
    pub executable: Option<String>,
    /// MPI ranks.
    pub ranks: Option<usize>,
}

/// Turns the output of a deck's LAMMPS run in `out` (its trace.txt, the broken-bond `frames`,
/// its `timing`) into trace.csv, broken.csv and summary.json, as a native run writes them.
pub fn write_run_files(
    cfg: &RunConfig,
    network: &Network,
    out: &Path,
    timing: &LammpsTiming,
    frames: &BondFrames,
    ran: &LammpsRan,
) -> Result<Summary, LammpsRunError> {
    let rows = read_trace_txt(&out.join(TRACE_FILE), cfg)?;
    let (rows, broken, failure_strain) =
        to_run_files(cfg, network, rows, frames).map_err(LammpsRunError::Frames)?;
    let write = || -> io::Result<()> {
        let mut trace = CsvLog::create(&out.join("trace.csv"))?;
        for r in &rows {
            trace.row(r)?;
        }
        trace.flush()?;
        if broken.is_empty() {
            std::fs::write(out.join("broken.csv"), "step,strain,bond,i,j\n")?;
        } else {
            let mut b = CsvLog::create(&out.join("broken.csv"))?;
            for r in &broken {
                b.row(r)?;
            }
            b.flush()?;
        }
        Ok(())
    };
    write().map_err(|source| LammpsRunError::Write {
        dir: out.to_path_buf(),
        source,
    })?;
    let totals = RunTotals {
        n_nodes: network.n_nodes(),
        n_bonds: network.bonds.len(),
        failure_strain,
        wall_seconds: timing.loop_seconds,
        steps: cfg.equilibrate_steps + cfg.deform_steps,
    };
    let mut summary = summarise("lammps", cfg, totals, &rows);
    summary.lammps_version = timing.version.clone();
    summary.lammps_executable = ran.executable.clone();
    summary.lammps_ranks = ran.ranks;
    summary.network = crate::rundir::read_network_note(out).map_err(|e| LammpsRunError::Write {
        dir: out.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    write_summary(out, &summary).map_err(|source| LammpsRunError::Write {
        dir: out.to_path_buf(),
        source,
    })?;
    Ok(summary)
}
