//! Figures: the chart kit ([`chart`]: line charts with error bars and fits, network pictures,
//! colours) and every figure drawn from tables and runs: a comparison's charts and report
//! ([`comparison`]), the speed-accuracy chart ([`accuracy`]), a sweep's panels ([`sweep`]), its
//! stress-ratio panels ([`stress_ratio`]) and peak-stress ratio ([`peak_ratio`]), one run's network pictures ([`network`]), and the
//! paper's figures: figure 2 ([`linear`]), figure 7 ([`size`]), supplement S4 ([`driving`]) and
//! every figure of `springnet reproduce` from its part folders ([`paper`]). Figures read what the
//! studies wrote; they run no simulation, except a network picture's replay of its run to one
//! frame.

/// Returns a [`FigureError::Data`] with a formatted message.
macro_rules! bail {
    ($($arg:tt)*) => {
        return Err($crate::figures::FigureError::Data(format!($($arg)*)))
    };
}

pub mod accuracy;
pub mod chart;
pub mod comparison;
pub mod driving;
pub mod finished_runs;
pub mod linear;
pub mod network;
pub mod paper;
pub mod peak_ratio;
pub mod size;
pub mod stress_ratio;
pub mod sweep;

use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A figure or table that could not be drawn or written.
#[derive(Debug, Error)]
pub enum FigureError {
    /// A file or folder cannot be read, created or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
    /// A CSV table cannot be read or written.
    #[error("{}: {source}", path.display())]
    Csv {
        /// The table.
        path: PathBuf,
        /// What the CSV reader or writer said.
        source: csv::Error,
    },
    /// The inputs do not make this figure (no finished run, mixed sizes, a file that does not
    /// read).
    #[error("{0}")]
    Data(String),
    /// The replay of a run (for a network picture) failed.
    #[error(transparent)]
    Replay(#[from] crate::protocol::outcome::RunError),
    /// A network cannot be generated.
    #[error(transparent)]
    Network(#[from] crate::network::LatticeError),
    /// A sweep's plan or tables cannot be read.
    #[error(transparent)]
    Sweep(#[from] crate::study::sweep::SweepError),
    /// A modulus point cannot be read.
    #[error(transparent)]
    Modulus(#[from] crate::study::elasticity::ElasticityError),
}

/// Adds the path to an I/O or CSV error.
pub(crate) trait At<T> {
    /// The error, as a [`FigureError`] naming `path`.
    fn at(self, path: &Path) -> Result<T, FigureError>;
}

impl<T> At<T> for io::Result<T> {
    fn at(self, path: &Path) -> Result<T, FigureError> {
        self.map_err(|source| FigureError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

impl<T> At<T> for Result<T, csv::Error> {
    fn at(self, path: &Path) -> Result<T, FigureError> {
        self.map_err(|source| FigureError::Csv {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Creates `dir` (and its parents).
pub(crate) fn create_dir(dir: &Path) -> Result<(), FigureError> {
    std::fs::create_dir_all(dir).at(dir)
}

/// The legend text of a temperature: "T* = 1e-4".
pub fn label_tstar(t: f64) -> String {
    if t == 0.0 {
        "T* = 0".into()
    } else {
        format!("T* = {t:.0e}")
    }
}

/// The distinct values of `values`, sorted (a grid's p or T*).
pub(crate) fn distinct(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}
