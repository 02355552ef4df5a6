//! Where a run sends what it measures: the [`RunSink`] a protocol writes trace rows, broken bonds,
//! progress, snapshots and checkpoints into, and [`MemorySink`], which keeps them in memory.

use super::checkpoint::Checkpoint;
use super::phase::Phase;
use crate::observe::{BrokenRow, TraceRow};
use std::io;

/// Where a run sends what it measures.
pub trait RunSink {
    /// A trace row (every `thermo` steps of the deformation, step 0 included).
    fn row(&mut self, row: &TraceRow) -> io::Result<()>;
    /// Bonds that broke at one check.
    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()>;
    /// Progress: steps done out of the total (equilibration included).
    fn progress(&mut self, _done: u64, _total: u64) {}
    /// Whether this sink wants a [`Snapshot`] at `step` of `phase`. Asked only on trace-row
    /// steps (multiples of `thermo`, and step 0 of the deformation). Default: never.
    fn wants_snapshot(&self, _phase: Phase, _step: u64) -> bool {
        false
    }
    /// A read-only view of the state (observers that need positions: kurtosis, non-affinity,
    /// dumps).
    fn snapshot(&mut self, _snapshot: &Snapshot) -> io::Result<()> {
        Ok(())
    }
    /// Whether the sink has what it needs: the deformation then ends at this trace row, as a
    /// run that stops at failure does (a replay to one frame). Asked on trace-row steps of the
    /// deformation. Default: never.
    fn done(&self) -> bool {
        false
    }
    /// Stores a checkpoint, after flushing the outputs and recording in
    /// [`Checkpoint::outputs`] how much of them it covers. Default: a sink that cannot resume
    /// drops it.
    fn checkpoint(&mut self, _checkpoint: &mut Checkpoint) -> io::Result<()> {
        Ok(())
    }
    /// The state at the end of the run (the last step simulated, trace row or not), once, after
    /// the last row. Default: ignored.
    fn finished(&mut self, _end: &Snapshot) -> io::Result<()> {
        Ok(())
    }
}

/// The state at one step, borrowed from the engine: observers read it and never mutate it.
pub struct Snapshot<'a> {
    /// Which run.
    pub phase: Phase,
    /// Step within that run.
    pub step: u64,
    /// Strain (Ly - Ly0) / Ly0 (0 during the equilibration).
    pub strain: f64,
    /// The box.
    pub cell: &'a crate::cell::Cell,
    /// Positions (length), wrapped only at rebuilds as in LAMMPS.
    pub x: &'a [f64],
    /// Positions (length).
    pub y: &'a [f64],
    /// Velocities (length / tau).
    pub vx: &'a [f64],
    /// Velocities (length / tau).
    pub vy: &'a [f64],
    /// Intact bonds.
    pub bonds: &'a crate::forces::BondList,
    /// Atom ids (1-based) of the nodes.
    pub tags: &'a [u64],
}

/// A sink that keeps everything in memory (tests, ensembles).
#[derive(Default, Debug, Clone)]
pub struct MemorySink {
    /// Trace rows.
    pub rows: Vec<TraceRow>,
    /// Broken bonds.
    pub broken: Vec<BrokenRow>,
}

impl RunSink for MemorySink {
    fn row(&mut self, row: &TraceRow) -> io::Result<()> {
        self.rows.push(row.clone());
        Ok(())
    }
    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()> {
        self.broken.extend_from_slice(rows);
        Ok(())
    }
}
