//! The tables of a sweep, rebuilt from its run folders and written atomically: `results.csv`,
//! one row per finished run, and `summary.csv`, the mean and SEM of each grid point.

use super::{file_error, run_dir, Plan, SweepError, RESULTS_FILE, SUMMARY_FILE};
use crate::compare::stats::mean_sem;
use crate::observe::files::write_atomic;
use crate::rundir::{is_finished, Summary};
use crate::study::folder_analysis::{Analysis, ANALYSIS_FILE};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io;
use std::path::Path;

/// A row of `results.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Run folder name.
    pub name: String,
    /// "native" or "lammps".
    pub engine: String,
    /// L.
    pub size: usize,
    /// p.
    pub p: f64,
    /// T*.
    pub tstar: f64,
    /// lambda (empty when unbreakable).
    pub lambda: Option<f64>,
    /// Network seed.
    pub seed: u64,
    /// Bonds at the start of the deformation.
    pub n_bonds: usize,
    /// sigma_p.
    pub peak_stress: Option<f64>,
    /// epsilon_p.
    pub peak_strain: Option<f64>,
    /// Delta sigma_max.
    pub max_stress_drop: Option<f64>,
    /// phi_p.
    pub broken_fraction_at_peak: Option<f64>,
    /// Post-peak broken fraction.
    pub broken_fraction_post_peak: Option<f64>,
    /// Failure strain.
    pub failure_strain: Option<f64>,
    /// kappa_max.
    pub kappa_max: Option<f64>,
    /// kappa_min.
    pub kappa_min: Option<f64>,
    /// Wall seconds of the run.
    pub wall_seconds: f64,
}

impl ResultRow {
    fn new(name: &str, s: &Summary, a: Option<&Analysis>) -> Self {
        let d = &s.descriptors;
        ResultRow {
            name: name.into(),
            engine: s.engine.clone(),
            size: s.scene.size,
            p: s.scene.p,
            tstar: s.scene.tstar,
            lambda: s.scene.break_stretch,
            seed: s.scene.seed,
            n_bonds: s.n_bonds,
            peak_stress: d.peak_stress,
            peak_strain: d.peak_strain,
            max_stress_drop: d.max_stress_drop,
            broken_fraction_at_peak: d.broken_fraction_at_peak,
            broken_fraction_post_peak: d.broken_fraction_post_peak,
            failure_strain: s.failure_strain,
            kappa_max: a.and_then(|a| a.kappa_max),
            kappa_min: a.and_then(|a| a.kappa_min),
            wall_seconds: s.wall_seconds,
        }
    }
}

/// A row of `summary.csv`: mean and SEM of each descriptor at one grid point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointRow {
    /// L.
    pub size: usize,
    /// p.
    pub p: f64,
    /// T*.
    pub tstar: f64,
    /// lambda.
    pub lambda: Option<f64>,
    /// Finished runs at this point.
    pub n: usize,
    pub peak_stress: f64,
    pub peak_stress_sem: f64,
    pub peak_strain: f64,
    pub peak_strain_sem: f64,
    pub max_stress_drop: f64,
    pub max_stress_drop_sem: f64,
    pub broken_fraction_at_peak: f64,
    pub broken_fraction_at_peak_sem: f64,
    pub broken_fraction_post_peak: f64,
    pub broken_fraction_post_peak_sem: f64,
    pub failure_strain: f64,
    pub failure_strain_sem: f64,
    pub kappa_max: f64,
    pub kappa_max_sem: f64,
    pub kappa_min: f64,
    pub kappa_min_sem: f64,
}

/// Mean and SEM per grid point (values that are missing in a run are left out of that mean).
pub fn summarise_points(rows: &[ResultRow]) -> Vec<PointRow> {
    let mut groups: BTreeMap<String, Vec<&ResultRow>> = BTreeMap::new();
    for r in rows {
        groups
            .entry(format!(
                "{:08}_{}_{:e}_{:?}",
                r.size, r.p, r.tstar, r.lambda
            ))
            .or_default()
            .push(r);
    }
    groups
        .values()
        .map(|g| {
            let m = |f: fn(&ResultRow) -> Option<f64>| {
                let v: Vec<f64> = g.iter().filter_map(|r| f(r)).collect();
                let s = mean_sem(&v);
                (s.mean, s.sem)
            };
            let (peak_stress, peak_stress_sem) = m(|r| r.peak_stress);
            let (peak_strain, peak_strain_sem) = m(|r| r.peak_strain);
            let (max_stress_drop, max_stress_drop_sem) = m(|r| r.max_stress_drop);
            let (broken_fraction_at_peak, broken_fraction_at_peak_sem) =
                m(|r| r.broken_fraction_at_peak);
            let (broken_fraction_post_peak, broken_fraction_post_peak_sem) =
                m(|r| r.broken_fraction_post_peak);
            let (failure_strain, failure_strain_sem) = m(|r| r.failure_strain);
            let (kappa_max, kappa_max_sem) = m(|r| r.kappa_max);
            let (kappa_min, kappa_min_sem) = m(|r| r.kappa_min);
            PointRow {
                size: g[0].size,
                p: g[0].p,
                tstar: g[0].tstar,
                lambda: g[0].lambda,
                n: g.len(),
                peak_stress,
                peak_stress_sem,
                peak_strain,
                peak_strain_sem,
                max_stress_drop,
                max_stress_drop_sem,
                broken_fraction_at_peak,
                broken_fraction_at_peak_sem,
                broken_fraction_post_peak,
                broken_fraction_post_peak_sem,
                failure_strain,
                failure_strain_sem,
                kappa_max,
                kappa_max_sem,
                kappa_min,
                kappa_min_sem,
            }
        })
        .collect()
}

/// Reads the finished runs of `plan` in `dir` (in plan order). `analysis` is the folder's
/// analysis.json when it has one.
pub fn collect(dir: &Path, plan: &Plan) -> Vec<ResultRow> {
    plan.runs
        .iter()
        .filter_map(|run| {
            let folder = run_dir(dir, run);
            if !is_finished(&folder) {
                return None;
            }
            let summary = Summary::read(&folder).ok()?;
            let analysis: Option<Analysis> = std::fs::read_to_string(folder.join(ANALYSIS_FILE))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
            Some(ResultRow::new(&run.name, &summary, analysis.as_ref()))
        })
        .collect()
}

fn csv_bytes<T: Serialize>(rows: &[T], header: &str) -> io::Result<Vec<u8>> {
    if rows.is_empty() {
        return Ok(format!("{header}\n").into_bytes());
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(io::Error::other)?;
    }
    w.into_inner().map_err(|e| io::Error::other(e.to_string()))
}

/// Writes `results.csv` and `summary.csv` of the finished runs atomically; returns the rows.
pub fn write_tables(dir: &Path, plan: &Plan) -> Result<Vec<ResultRow>, SweepError> {
    let rows = collect(dir, plan);
    let results = csv_bytes(&rows, "name").map_err(|e| file_error(&dir.join(RESULTS_FILE), e))?;
    write_atomic(&dir.join(RESULTS_FILE), &results)
        .map_err(|e| file_error(&dir.join(RESULTS_FILE), e))?;
    let points = csv_bytes(&summarise_points(&rows), "size")
        .map_err(|e| file_error(&dir.join(SUMMARY_FILE), e))?;
    write_atomic(&dir.join(SUMMARY_FILE), &points)
        .map_err(|e| file_error(&dir.join(SUMMARY_FILE), e))?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_average_over_seeds() {
        let row = |seed: u64, peak: f64| ResultRow {
            name: format!("r{seed}"),
            engine: "native".into(),
            size: 8,
            p: 0.7,
            tstar: 1e-5,
            lambda: Some(0.03),
            seed,
            n_bonds: 100,
            peak_stress: Some(peak),
            peak_strain: Some(0.1),
            max_stress_drop: Some(0.01),
            broken_fraction_at_peak: Some(0.1),
            broken_fraction_post_peak: Some(0.2),
            failure_strain: None,
            kappa_max: None,
            kappa_min: None,
            wall_seconds: 1.0,
        };
        let points = summarise_points(&[row(1, 0.1), row(2, 0.2), row(3, 0.3)]);
        assert_eq!(points.len(), 1);
        assert_eq!(points[0].n, 3);
        assert!((points[0].peak_stress - 0.2).abs() < 1e-12);
        assert!((points[0].peak_stress_sem - 0.1 / 3f64.sqrt()).abs() < 1e-12);
        assert!(points[0].failure_strain.is_nan());
    }
}
