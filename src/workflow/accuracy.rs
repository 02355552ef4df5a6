//! `springnet accuracy`: the four studies of [`crate::study::accuracy`] run and written into
//! their folder with their charts: the timestep ladder (accuracy.csv, accuracy.svg), the scan of
//! where the protocol fails (scan.csv, scan.svg), the stability limits (stability.csv) and a
//! scheme's grid against the paper's (grid.csv, grid.md).

use crate::figures::accuracy::{write_accuracy_chart, write_scan_chart};
use crate::integrate::IntegratorKind;
use crate::observe::files::write_atomic;
use crate::scene::{RunConfig, SceneError};
use crate::study::accuracy::{
    accuracy_rows, grid_markdown, judge_grid, network_peak_rows, run_ladder, run_scan,
    run_scheme_grid, stability_limits, AccuracyRow, GridOptions, GridRow, GridVerdict,
    LadderOptions, ScanParameter, ScanRow, StabilityRow,
};
use serde::Serialize;
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// An accuracy study that could not be run or written.
#[derive(Debug, Error)]
pub enum AccuracyError {
    /// A file or folder cannot be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
    /// accuracy.csv does not read as the ladder's table.
    #[error("{}:{line}: not an accuracy.csv row: {message}", path.display())]
    Table {
        /// The table.
        path: PathBuf,
        /// The line (1-based, the header is line 1).
        line: usize,
        /// What the CSV reader said.
        message: String,
    },
    /// The grid's scheme has no paper-scheme counterpart at these intervals.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

fn io_at(path: &Path) -> impl FnOnce(io::Error) -> AccuracyError + '_ {
    move |source| AccuracyError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Rows as CSV text.
fn csv_bytes<T: Serialize>(rows: &[T]) -> io::Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for r in rows {
        writer.serialize(r).map_err(io::Error::other)?;
    }
    writer
        .into_inner()
        .map_err(|e| io::Error::other(e.to_string()))
}

/// Writes `rows` as the CSV table `out/name`, atomically; returns its path.
fn write_table<T: Serialize>(out: &Path, name: &str, rows: &[T]) -> Result<PathBuf, AccuracyError> {
    std::fs::create_dir_all(out).map_err(io_at(out))?;
    let path = out.join(name);
    let bytes = csv_bytes(rows).map_err(io_at(&path))?;
    write_atomic(&path, &bytes).map_err(io_at(&path))?;
    Ok(path)
}

/// The timestep ladder of `opts` on `base` into `out`: accuracy.csv, accuracy_networks.csv
/// (every network's peak stress at every point) and accuracy.svg.
pub fn ladder(
    base: &RunConfig,
    opts: &LadderOptions,
    out: &Path,
) -> Result<Vec<AccuracyRow>, AccuracyError> {
    let points = run_ladder(base, opts);
    let rows = accuracy_rows(&points);
    write_table(out, "accuracy.csv", &rows)?;
    write_table(
        out,
        "accuracy_networks.csv",
        &network_peak_rows(&points, base.seed),
    )?;
    let svg = out.join("accuracy.svg");
    write_accuracy_chart(&rows, &svg).map_err(io_at(&svg))?;
    Ok(rows)
}

/// Redraws `out/accuracy.svg` from the ladder's `out/accuracy.csv`; returns the chart's path.
pub fn replot(out: &Path) -> Result<PathBuf, AccuracyError> {
    let csv_path = out.join("accuracy.csv");
    let mut reader = csv::Reader::from_path(&csv_path).map_err(|e| AccuracyError::Table {
        path: csv_path.clone(),
        line: 0,
        message: e.to_string(),
    })?;
    let rows: Vec<AccuracyRow> = reader
        .deserialize()
        .enumerate()
        .map(|(k, r)| {
            r.map_err(|e| AccuracyError::Table {
                path: csv_path.clone(),
                line: k + 2,
                message: e.to_string(),
            })
        })
        .collect::<Result<_, _>>()?;
    let svg = out.join("accuracy.svg");
    write_accuracy_chart(&rows, &svg).map_err(io_at(&svg))?;
    Ok(svg)
}

/// The scan of `parameter` over `values` and `tstars` into `out`: scan.csv and scan.svg.
pub fn scan(
    base: &RunConfig,
    parameter: ScanParameter,
    values: &[f64],
    tstars: &[f64],
    seeds: u64,
    out: &Path,
) -> Result<Vec<ScanRow>, AccuracyError> {
    let rows = run_scan(base, parameter, values, tstars, seeds);
    write_table(out, "scan.csv", &rows)?;
    let xlabel = match parameter {
        ScanParameter::BreakEvery => "steps between rupture checks",
        ScanParameter::Erate => "strain rate (1/tau)",
    };
    let svg = out.join("scan.svg");
    write_scan_chart(&rows, xlabel, &svg).map_err(io_at(&svg))?;
    Ok(rows)
}

/// Each integrator's largest stable timestep into `out/stability.csv`.
pub fn stability(
    base: &RunConfig,
    integrators: &[IntegratorKind],
    rest_tau: f64,
    out: &Path,
) -> Result<Vec<StabilityRow>, AccuracyError> {
    let rows = stability_limits(base, integrators, rest_tau);
    write_table(out, "stability.csv", &rows)?;
    Ok(rows)
}

/// A scheme's grid against the paper's.
pub struct GridReport {
    /// One row per grid point and observable, with its test.
    pub rows: Vec<GridRow>,
    /// The grid's verdict.
    pub verdict: GridVerdict,
    /// grid.md's text.
    pub markdown: String,
}

/// The scheme `scheme` (named `name` in the report) against the paper's over the grid of `opts`
/// into `out`: grid.csv and grid.md, judged at family-wise error `alpha` with an equivalence
/// margin of `margin_sd` ensemble standard deviations.
pub fn grid(
    scheme: &RunConfig,
    opts: &GridOptions,
    alpha: f64,
    margin_sd: f64,
    name: &str,
    out: &Path,
) -> Result<GridReport, AccuracyError> {
    let mut rows = run_scheme_grid(scheme, opts)?;
    std::fs::create_dir_all(out).map_err(io_at(out))?;
    let verdict = judge_grid(&mut rows, alpha, margin_sd);
    let markdown = grid_markdown(&rows, name, &verdict);
    write_table(out, "grid.csv", &rows)?;
    let md = out.join("grid.md");
    write_atomic(&md, markdown.as_bytes()).map_err(io_at(&md))?;
    Ok(GridReport {
        rows,
        verdict,
        markdown,
    })
}
