//! Run-folder files: a trace and broken-bond CSV flushed as rows arrive, and atomic writes
//! (write to a temporary file, fsync, rename) for files that must never be seen half-written.

use super::{BrokenRow, TraceRow};
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically: a crash leaves either the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)?;
    if let Some(dir) = path.parent() {
        if let Ok(d) = File::open(if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        }) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// A CSV file that is flushed after every batch of rows, so a killed run keeps what it wrote.
pub struct CsvLog {
    writer: csv::Writer<BufWriter<File>>,
    path: PathBuf,
}

impl CsvLog {
    /// Creates (truncates) `path` and writes nothing until the first row.
    pub fn create(path: &Path) -> io::Result<Self> {
        let file = File::create(path)?;
        Ok(CsvLog {
            writer: csv::Writer::from_writer(BufWriter::new(file)),
            path: path.to_path_buf(),
        })
    }

    /// Appends to an existing file (for resumed runs) without writing the header again.
    pub fn append(path: &Path) -> io::Result<Self> {
        let file = fs::OpenOptions::new().append(true).open(path)?;
        let writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(BufWriter::new(file));
        Ok(CsvLog {
            writer,
            path: path.to_path_buf(),
        })
    }

    /// Appends one serialisable row.
    pub fn row<T: serde::Serialize>(&mut self, row: &T) -> io::Result<()> {
        self.writer
            .serialize(row)
            .map_err(|e| io::Error::other(format!("{}: {e}", self.path.display())))
    }

    /// Flushes to the operating system.
    pub fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

/// Reads a `trace.csv`.
pub fn read_trace(path: &Path) -> Result<Vec<TraceRow>, String> {
    read_csv(path)
}

/// Reads a `broken.csv`.
pub fn read_broken(path: &Path) -> Result<Vec<BrokenRow>, String> {
    read_csv(path)
}

fn read_csv<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>, String> {
    let mut reader =
        csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    reader
        .deserialize()
        .enumerate()
        .map(|(k, r)| r.map_err(|e| format!("{}:{}: {e}", path.display(), k + 2)))
        .collect()
}
