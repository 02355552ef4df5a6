//! [`Tap`]: puts a snapshot observer in front of a run sink. The observer sees the snapshots it
//! asks for; everything (rows, broken bonds, progress, checkpoints, the inner sink's own
//! snapshots) passes on.

use super::checkpoint::Checkpoint;
use super::phase::Phase;
use super::sink::{RunSink, Snapshot};
use crate::observe::{BrokenRow, TraceRow};
use std::io;

/// Something that reads snapshots of a run and never changes it.
pub trait SnapshotObserver {
    /// Whether it wants the snapshot at `step` of `phase` (asked on trace-row steps only).
    fn wants(&self, phase: Phase, step: u64) -> bool;
    /// Reads one snapshot.
    fn observe(&mut self, snapshot: &Snapshot) -> io::Result<()>;
    /// Whether it has what it needs (the run may end at this trace row). Default: never.
    fn done(&self) -> bool {
        false
    }
}

/// A sink that shows snapshots to `observer` and forwards everything to `inner`.
pub struct Tap<'a, O: SnapshotObserver> {
    inner: &'a mut dyn RunSink,
    /// The observer (read its results after the run).
    pub observer: O,
}

impl<'a, O: SnapshotObserver> Tap<'a, O> {
    /// `observer` in front of `inner`.
    pub fn new(inner: &'a mut dyn RunSink, observer: O) -> Self {
        Tap { inner, observer }
    }
}

impl<O: SnapshotObserver> RunSink for Tap<'_, O> {
    fn row(&mut self, row: &TraceRow) -> io::Result<()> {
        self.inner.row(row)
    }
    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()> {
        self.inner.broken(rows)
    }
    fn progress(&mut self, done: u64, total: u64) {
        self.inner.progress(done, total)
    }
    fn wants_snapshot(&self, phase: Phase, step: u64) -> bool {
        self.observer.wants(phase, step) || self.inner.wants_snapshot(phase, step)
    }
    fn snapshot(&mut self, s: &Snapshot) -> io::Result<()> {
        if self.observer.wants(s.phase, s.step) {
            self.observer.observe(s)?;
        }
        if self.inner.wants_snapshot(s.phase, s.step) {
            self.inner.snapshot(s)?;
        }
        Ok(())
    }
    fn done(&self) -> bool {
        self.observer.done() || self.inner.done()
    }
    fn checkpoint(&mut self, checkpoint: &mut Checkpoint) -> io::Result<()> {
        self.inner.checkpoint(checkpoint)
    }
    fn finished(&mut self, end: &Snapshot) -> io::Result<()> {
        self.inner.finished(end)
    }
}
