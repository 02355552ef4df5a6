//! A sweep's finished runs as its figures read them (summary, trace, descriptors, kurtosis
//! extremes), grouped by p and, within each p, by T*.

use super::{distinct, At, FigureError};
use crate::observe::descriptors::DescriptorRow;
use crate::observe::files::read_trace;
use crate::observe::TraceRow;
use crate::rundir::{is_finished, Summary};
use crate::study::folder_analysis::{Analysis, ANALYSIS_FILE, DESCRIPTORS_FILE};
use crate::study::sweep::{run_dir, Plan};
use std::path::Path;

/// One finished run of a sweep, as its figures read it.
pub struct FinishedRun {
    /// Bond probability.
    pub p: f64,
    /// Network seed.
    pub seed: u64,
    /// Reduced temperature.
    pub tstar: f64,
    /// Its summary.json.
    pub summary: Summary,
    /// Its trace.csv.
    pub trace: Vec<TraceRow>,
    /// Its descriptors.csv (empty when it has none).
    pub descriptors: Vec<DescriptorRow>,
    /// kappa_max and kappa_min of its analysis.json.
    pub kappa: (Option<f64>, Option<f64>),
}

/// Runs grouped by T*, in increasing T*.
pub type ByTstar<'a> = Vec<(f64, Vec<&'a FinishedRun>)>;

/// Runs grouped by p and, within each p, by T*, both increasing.
pub type ByP<'a> = Vec<(f64, ByTstar<'a>)>;

/// Groups `runs` by p, then by T* (both increasing; runs keep their order within a group).
pub fn group_by_p(runs: &[FinishedRun]) -> ByP<'_> {
    distinct(runs.iter().map(|r| r.p))
        .into_iter()
        .map(|p| {
            let here: Vec<&FinishedRun> = runs.iter().filter(|r| r.p == p).collect();
            let by_t = distinct(here.iter().map(|r| r.tstar))
                .into_iter()
                .map(|t| (t, here.iter().copied().filter(|r| r.tstar == t).collect()))
                .collect();
            (p, by_t)
        })
        .collect()
}

/// The finished runs of the sweep in `dir` at size `size` (default: its first) and its first
/// rupture stretch, with that size and stretch.
pub fn read_finished_runs(
    dir: &Path,
    size: Option<usize>,
) -> Result<(Vec<FinishedRun>, usize, Option<f64>), FigureError> {
    let plan = Plan::read(dir)?;
    let size = size.unwrap_or(plan.grid.sizes[0]);
    let lambda = plan.grid.lambda[0];
    let mut runs = Vec::new();
    for run in plan
        .runs
        .iter()
        .filter(|r| r.scene.size == size && r.scene.break_stretch == lambda)
    {
        let folder = run_dir(dir, run);
        if !is_finished(&folder) {
            continue;
        }
        let summary = Summary::read(&folder).map_err(FigureError::Data)?;
        let trace = read_trace(&folder.join("trace.csv")).map_err(FigureError::Data)?;
        let descriptors_file = folder.join(DESCRIPTORS_FILE);
        let descriptors: Vec<DescriptorRow> = match csv::Reader::from_path(&descriptors_file) {
            Ok(mut r) => r
                .deserialize()
                .collect::<Result<_, _>>()
                .at(&descriptors_file)?,
            Err(_) => Vec::new(),
        };
        let analysis: Option<Analysis> = std::fs::read_to_string(folder.join(ANALYSIS_FILE))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let kappa = analysis.map_or((None, None), |a| (a.kappa_max, a.kappa_min));
        runs.push(FinishedRun {
            p: run.scene.p,
            seed: run.scene.seed,
            tstar: run.scene.tstar,
            summary,
            trace,
            descriptors,
            kappa,
        });
    }
    if runs.is_empty() {
        bail!("{}: no finished runs at L = {size}", dir.display());
    }
    Ok((runs, size, lambda))
}
