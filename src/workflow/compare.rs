//! `springnet compare`: the statistical comparison of two sets of run folders, with its report
//! (report.md, comparison.csv and the charts).

use crate::compare::comparison::{CompareOptions, Comparison};
use crate::compare::report::{compare_sets, CompareError};
use crate::figures::comparison::write_report;
use crate::figures::FigureError;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A comparison that could not be made or reported.
#[derive(Debug, Error)]
pub enum CompareSetsError {
    /// The sets cannot be read or compared.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// The report cannot be written.
    #[error(transparent)]
    Report(#[from] FigureError),
}

/// The name a set is shown with: its folder name.
pub fn set_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// Where the report goes by default: `compare-A-vs-B` beside set A, A and B the sets' names.
pub fn default_report_dir(set_a: &Path, set_b: &Path) -> PathBuf {
    let parent = set_a
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!(
        "compare-{}-vs-{}",
        set_name(set_a),
        set_name(set_b)
    ))
}

/// Compares set B with set A (the reference: differences are B - A; runs paired by network
/// seed when both sets hold the same seeds) and writes the report into `out`.
pub fn compare_folders(
    set_a: &Path,
    set_b: &Path,
    options: &CompareOptions,
    out: &Path,
) -> Result<Comparison, CompareSetsError> {
    let cmp = compare_sets(set_a, set_b, options)?;
    report_comparison(&cmp, set_a, set_b, out)?;
    Ok(cmp)
}

/// Writes the report of `cmp`, the comparison of set B with set A, into `out`: the second half
/// of [`compare_folders`], for a front end that reads the sets apart from writing (the
/// reading can be dropped unfinished, the writing is not).
pub fn report_comparison(
    cmp: &Comparison,
    set_a: &Path,
    set_b: &Path,
    out: &Path,
) -> Result<(), CompareSetsError> {
    write_report(cmp, &set_name(set_a), &set_name(set_b), out)?;
    Ok(())
}
