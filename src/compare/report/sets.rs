//! Sets of run folders: a set is a folder whose subfolders are run folders (`trace.csv`,
//! `broken.csv`, `summary.json`, `status.json`). Runs that did not finish are left out by name.

use crate::compare::comparison::{self, CompareOptions, Comparison, RunData, StatsError};
use crate::observe::files::{read_broken, read_trace};
use crate::rundir::{read_status, Status, Summary};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A comparison that could not be made from the folders given.
#[derive(Debug, Error)]
pub enum CompareError {
    #[error("{}: not a folder of run folders ({why})", path.display())]
    NotASet { path: PathBuf, why: String },
    #[error("{0}")]
    BadRun(String),
    #[error("{}: {source}", set.display())]
    Stats {
        set: PathBuf,
        #[source]
        source: StatsError,
    },
}

/// The usable runs of a set and the runs left out, with the reason.
#[derive(Clone, Debug)]
pub struct LoadedSet {
    /// Runs that finished, in folder-name order.
    pub runs: Vec<RunData>,
    /// "name: reason" of every run folder left out.
    pub excluded: Vec<String>,
}

/// Reads every finished run folder below `set`. A run whose status is not `finished` is left
/// out (and named); a finished run with unreadable files is an error.
pub fn load_set(set: &Path) -> Result<LoadedSet, CompareError> {
    let not_a_set = |why: String| CompareError::NotASet {
        path: set.to_path_buf(),
        why,
    };
    let entries = std::fs::read_dir(set).map_err(|e| not_a_set(e.to_string()))?;
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    if dirs.is_empty() {
        return Err(not_a_set("it has no subfolders".into()));
    }
    let mut loaded = LoadedSet {
        runs: Vec::new(),
        excluded: Vec::new(),
    };
    for dir in dirs {
        let name = dir.display().to_string();
        match read_status(&dir) {
            Some(Status::Finished) => {}
            Some(Status::Running) => {
                loaded
                    .excluded
                    .push(format!("{name}: still running (or killed)"));
                continue;
            }
            Some(Status::Failed { reason }) => {
                loaded.excluded.push(format!("{name}: failed: {reason}"));
                continue;
            }
            Some(Status::Interrupted { resume, .. }) => {
                loaded
                    .excluded
                    .push(format!("{name}: interrupted; continue with `{resume}`"));
                continue;
            }
            None => {
                loaded
                    .excluded
                    .push(format!("{name}: no readable status.json"));
                continue;
            }
        }
        let summary = Summary::read(&dir).map_err(CompareError::BadRun)?;
        let trace = read_trace(&dir.join("trace.csv")).map_err(CompareError::BadRun)?;
        if trace.is_empty() {
            return Err(CompareError::BadRun(format!("{name}/trace.csv: no rows")));
        }
        let broken = read_broken(&dir.join("broken.csv")).map_err(CompareError::BadRun)?;
        loaded.runs.push(RunData {
            name,
            seed: summary.scene.seed,
            n_bonds: summary.n_bonds,
            trace,
            broken,
            failure_strain: summary.failure_strain,
        });
    }
    Ok(loaded)
}

/// Compares the finished runs of set `b` with those of set `a` (differences are B - A).
pub fn compare_sets(
    a: &Path,
    b: &Path,
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    let (la, lb) = (load_set(a)?, load_set(b)?);
    let too_few = |set: &Path, loaded: &LoadedSet, label: &'static str| {
        (loaded.runs.len() < 2).then(|| CompareError::Stats {
            set: set.to_path_buf(),
            source: StatsError::TooFewRuns {
                set: label,
                n: loaded.runs.len(),
            },
        })
    };
    if let Some(e) = too_few(a, &la, "A").or_else(|| too_few(b, &lb, "B")) {
        let excluded: Vec<String> = la.excluded.iter().chain(&lb.excluded).cloned().collect();
        return Err(match (e, excluded.is_empty()) {
            (e, true) => e,
            (CompareError::Stats { set, source }, false) => CompareError::NotASet {
                path: set,
                why: format!("{source}; left out: {}", excluded.join("; ")),
            },
            (e, false) => e,
        });
    }
    let mut cmp =
        comparison::compare(la.runs, lb.runs, options).map_err(|source| CompareError::Stats {
            set: a.to_path_buf(),
            source,
        })?;
    cmp.excluded = la.excluded.into_iter().chain(lb.excluded).collect();
    Ok(cmp)
}
