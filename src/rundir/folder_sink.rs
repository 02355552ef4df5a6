//! [`FolderSink`]: the run sink that writes a folder's trace.csv and broken.csv as rows come,
//! its checkpoint.bin when the run takes one, and reopens them to resume.

use super::CHECKPOINT_FILE;
use crate::observe::files::{write_atomic, CsvLog};
use crate::observe::{BrokenRow, TraceRow};
use crate::protocol::checkpoint::{Checkpoint, OutputMarks};
use crate::protocol::sink::{RunSink, Snapshot};
use std::io;
use std::path::{Path, PathBuf};

/// A sink that writes `trace.csv` and `broken.csv` as rows come, keeps the rows for the summary,
/// and drives an optional progress callback.
pub struct FolderSink {
    /// The run folder.
    pub dir: PathBuf,
    trace: CsvLog,
    broken: CsvLog,
    /// Every trace row so far.
    pub rows: Vec<TraceRow>,
    /// Rows in broken.csv so far.
    broken_rows: u64,
    /// Progress callback (done, total).
    pub on_progress: Option<Box<dyn FnMut(u64, u64)>>,
    /// Called with the state at the end of the run (e.g. to write it as a data file).
    pub on_finished: Option<EndHook>,
}

/// What a run folder does with the state at the end of its run.
pub type EndHook = Box<dyn FnMut(&Snapshot) -> io::Result<()>>;

impl FolderSink {
    /// Creates the folder's trace and broken-bond files (headers are written with the first row;
    /// an empty broken.csv gets its header at [`FolderSink::finish`]).
    pub fn create(dir: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(FolderSink {
            dir: dir.to_path_buf(),
            trace: CsvLog::create(&dir.join("trace.csv"))?,
            broken: CsvLog::create(&dir.join("broken.csv"))?,
            rows: Vec::new(),
            broken_rows: 0,
            on_progress: None,
            on_finished: None,
        })
    }

    /// Reopens the folder of an interrupted run: cuts trace.csv and broken.csv back to what
    /// `marks` covers (rows written after the checkpoint are dropped) and appends from there.
    pub fn resume(dir: &Path, marks: &OutputMarks) -> io::Result<Self> {
        let reopen = |name: &str, bytes: u64| -> io::Result<CsvLog> {
            let path = dir.join(name);
            let file = std::fs::OpenOptions::new().write(true).open(&path)?;
            let len = file.metadata()?.len();
            if len < bytes {
                return Err(io::Error::other(format!(
                    "{}: {len} bytes, fewer than the {bytes} the checkpoint covers; the run \
                        folder was changed after the checkpoint",
                    path.display()
                )));
            }
            file.set_len(bytes)?;
            file.sync_all()?;
            // An empty file still needs its header, which the CSV writer adds with the first row.
            if bytes == 0 {
                CsvLog::create(&path)
            } else {
                CsvLog::append(&path)
            }
        };
        let trace = reopen("trace.csv", marks.trace_bytes)?;
        let broken = reopen("broken.csv", marks.broken_bytes)?;
        let rows = if marks.trace_bytes == 0 {
            Vec::new()
        } else {
            crate::observe::files::read_trace(&dir.join("trace.csv")).map_err(io::Error::other)?
        };
        if rows.len() as u64 != marks.trace_rows {
            return Err(io::Error::other(format!(
                "{}: {} rows where the checkpoint recorded {}",
                dir.join("trace.csv").display(),
                rows.len(),
                marks.trace_rows
            )));
        }
        Ok(FolderSink {
            dir: dir.to_path_buf(),
            trace,
            broken,
            rows,
            broken_rows: marks.broken_rows,
            on_progress: None,
            on_finished: None,
        })
    }

    /// Flushes both files; writes the broken.csv header if no bond broke.
    pub fn finish(&mut self, any_broken: bool) -> io::Result<()> {
        self.trace.flush()?;
        if !any_broken {
            std::fs::write(self.dir.join("broken.csv"), "step,strain,bond,i,j\n")?;
        } else {
            self.broken.flush()?;
        }
        Ok(())
    }
}

impl RunSink for FolderSink {
    fn row(&mut self, row: &TraceRow) -> io::Result<()> {
        self.trace.row(row)?;
        self.trace.flush()?;
        self.rows.push(row.clone());
        Ok(())
    }

    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()> {
        for r in rows {
            self.broken.row(r)?;
        }
        self.broken_rows += rows.len() as u64;
        self.broken.flush()
    }

    fn checkpoint(&mut self, checkpoint: &mut Checkpoint) -> io::Result<()> {
        self.trace.flush()?;
        self.broken.flush()?;
        let bytes = |name: &str| std::fs::metadata(self.dir.join(name)).map(|m| m.len());
        checkpoint.outputs = OutputMarks {
            trace_rows: self.rows.len() as u64,
            trace_bytes: bytes("trace.csv")?,
            broken_rows: self.broken_rows,
            broken_bytes: bytes("broken.csv")?,
        };
        write_atomic(&self.dir.join(CHECKPOINT_FILE), &checkpoint.to_bytes())
    }

    fn progress(&mut self, done: u64, total: u64) {
        if let Some(p) = self.on_progress.as_mut() {
            p(done, total);
        }
    }

    fn finished(&mut self, end: &Snapshot) -> io::Result<()> {
        match self.on_finished.as_mut() {
            Some(hook) => hook(end),
            None => Ok(()),
        }
    }
}
