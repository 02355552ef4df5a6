//! What reproducing a figure costs on this machine, before it runs: core-seconds from a
//! calibration ([`calibration`]: per lattice size and scheme, one core's wall seconds per
//! simulated tau and per run, measured by short runs here) and each run's simulated time.
//!
//! A run's simulated time is known in advance for modulus points (twice the equilibration and
//! the averaging) and unbreakable runs (the equilibration and the strain to 100 %). A fracture
//! run stops at failure, which is not known in advance. The rule, stated, first match wins:
//! 1. the mean simulated time of the pool's finished runs at the same point (L, p, T*, lambda);
//! 2. of the pool's finished runs at the same (p, T*, lambda) at the nearest other L;
//! 3. the mean failure strain of the committed study's runs ([`prior`]) at the same (p, T*,
//!    lambda, strain rate, friction), nearest L first, over the strain rate, plus the
//!    equilibration (a run that did not fail counts to the largest strain); not for another
//!    spring (`--bond-coeff`), which the committed study did not run;
//! 4. the time to the scene's largest strain: an upper bound, counted apart so that the
//!    estimate says how much of it is a bound.
//!
//! A quasi-static (AQS) run has no time step to calibrate: its cost, first match wins, is
//! 1. the mean wall seconds of the pool's finished AQS runs at the same point;
//! 2. of those at the same (p, lambda) at the nearest other L, times (L / L')^3 (the nodes,
//!    and FIRE's iterations, which grow about linearly with L);
//! 3. the committed study's AQS runs (docs/paper/aqs) at the same (p, lambda) and the nearest
//!    tolerance: seconds per strain step at the nearest L times (L / L')^3, times the steps to
//!    their mean failure strain (to the largest strain where none failed, counted as a bound);
//! 4. the largest seconds per strain step of any committed AQS run at the nearest tolerance,
//!    scaled to L the same way, times the steps to the largest strain, counted as a bound.
//!
//! The calibration times the native solver: LAMMPS runs are not estimated.

pub mod calibration;
mod prior;

pub use calibration::{Calibration, CalibrationError, Cost, CALIBRATION_FILE};

use super::jobs::{ModulusJob, PartJobs, SweepJob};
use super::layout::Layout;
use super::{Part, Protocol};
use crate::rundir::{is_finished, Summary};
use crate::scene::{RunConfig, Scene, SceneError, Scheme};
use crate::study::Solver;
use serde::Serialize;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use thiserror::Error;

/// An estimate that could not be made.
#[derive(Debug, Error)]
pub enum EstimateError {
    /// A part's scene is refused.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The calibration failed or was stopped.
    #[error(transparent)]
    Calibration(Box<CalibrationError>),
}

impl From<CalibrationError> for EstimateError {
    fn from(e: CalibrationError) -> Self {
        EstimateError::Calibration(Box::new(e))
    }
}

impl EstimateError {
    /// Whether a stop request ended it.
    pub fn is_stop(&self) -> bool {
        matches!(self, EstimateError::Calibration(e) if e.is_stop())
    }

    /// Whether a calibration run became unstable.
    pub fn is_numerical(&self) -> bool {
        matches!(self, EstimateError::Calibration(e) if e.is_numerical())
    }
}

/// What one part costs: its runs, those already finished, and the core-seconds of the rest.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PartEstimate {
    /// Runs in the part (a modulus point counts its networks).
    pub runs: u64,
    /// Of them, finished in the pool.
    pub finished: u64,
    /// Of them, counted already by an earlier part of the same estimate (figures that share
    /// runs): not counted again.
    pub shared: u64,
    /// Estimated core-seconds of the runs still to do.
    pub core_seconds: f64,
    /// Of the runs to do, those counted to their largest strain (no finished run to learn
    /// their failure strain from): their part of `core_seconds` is an upper bound.
    pub bounded: u64,
}

impl PartEstimate {
    /// Core-hours still to do.
    pub fn core_hours(&self) -> f64 {
        self.core_seconds / 3600.0
    }

    /// The sum of several.
    pub fn total<'a>(all: impl IntoIterator<Item = &'a PartEstimate>) -> PartEstimate {
        all.into_iter()
            .fold(PartEstimate::default(), |a, e| PartEstimate {
                runs: a.runs + e.runs,
                finished: a.finished + e.finished,
                shared: a.shared + e.shared,
                core_seconds: a.core_seconds + e.core_seconds,
                bounded: a.bounded + e.bounded,
            })
    }

    /// "N runs (M finished): H core-hours to go (B of them to their largest strain, a bound)".
    pub fn describe(&self) -> String {
        let bound = match self.bounded {
            0 => String::new(),
            b => format!(
                "; {b} of the runs to do counted to their largest strain (no finished run to \
                 learn their failure strain from), an upper bound"
            ),
        };
        let shared = match self.shared {
            0 => String::new(),
            s => format!(", {s} counted in an earlier part"),
        };
        format!(
            "{} runs ({} finished{shared}): {} core-hours to go{bound}",
            self.runs,
            self.finished,
            hours(self.core_hours())
        )
    }
}

/// Hours to three significant figures below 100 ("0.0123", "4.56", "123").
pub fn hours(h: f64) -> String {
    if !(h.is_finite() && h != 0.0) {
        return format!("{h}");
    }
    let decimals = (2 - h.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{h:.decimals$}")
}

/// A finished run of a pool: its point, its simulated time (tau) and its wall seconds.
struct Finished {
    size: usize,
    p: f64,
    tstar: f64,
    lambda: Option<f64>,
    seed: u64,
    tau: f64,
    wall: f64,
}

/// The finished runs in the pool of `part` on `scheme`.
fn finished_runs(layout: &Layout, part: &Part, scheme: Scheme) -> Vec<Finished> {
    let runs = layout.pool_dir(part, scheme).join("runs");
    let Ok(entries) = std::fs::read_dir(&runs) else {
        return Vec::new();
    };
    entries
        .flatten()
        .map(|e| e.path())
        .filter(|dir| is_finished(dir))
        .filter_map(|dir| Summary::read(&dir).ok())
        .map(|s| Finished {
            size: s.scene.size,
            p: s.scene.p,
            tstar: s.scene.tstar,
            lambda: s.scene.break_stretch,
            seed: s.scene.seed,
            tau: s.steps as f64 * s.scene.dt,
            wall: s.wall_seconds,
        })
        .collect()
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// The mean of `value` over the `runs` (each at its lattice size `size_of`) at the size nearest
/// `size`; `None` without runs.
fn mean_at_nearest_size<'r, R: 'r>(
    runs: impl Iterator<Item = &'r R> + Clone,
    size: usize,
    size_of: impl Fn(&R) -> usize,
    value: impl Fn(&R) -> f64,
) -> Option<f64> {
    let nearest = runs
        .clone()
        .map(&size_of)
        .min_by_key(|&l| l.abs_diff(size))?;
    mean(runs.filter(|r| size_of(r) == nearest).map(value))
}

/// An estimate over several parts: the machine's calibration (measuring the sizes and schemes
/// it lacks, cached in the output folder after each), and the runs counted so far (a run that
/// two parts or figures share, in one pool, is counted once).
pub struct Estimator<'a> {
    calibration: Calibration,
    /// Where the calibration is cached.
    out: PathBuf,
    /// Told before each measurement.
    note: &'a dyn Fn(&str),
    /// Ends a measurement.
    stop: Option<&'a AtomicBool>,
    /// The runs counted so far: a sweep's as "pool|L|p|T*|seed", a modulus point's as its
    /// folder.
    counted: HashSet<String>,
}

impl<'a> Estimator<'a> {
    /// An estimate with the calibration cached in `out` (if this binary on this CPU made it).
    pub fn new(out: &Path, note: &'a dyn Fn(&str), stop: Option<&'a AtomicBool>) -> Self {
        Estimator {
            calibration: Calibration::load(out),
            out: out.to_path_buf(),
            note,
            stop,
            counted: HashSet::new(),
        }
    }

    /// The calibration so far.
    pub fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// Forgets the runs counted so far (a figure estimated after the figures before it ran).
    pub fn forget_counted(&mut self) {
        self.counted.clear();
    }

    /// The cost at `size` on `scheme`, measured now (and cached) when the calibration lacks it.
    fn cost(&mut self, size: usize, scheme: Scheme) -> Result<Cost, CalibrationError> {
        if let Some(cost) = self.calibration.get(size, scheme) {
            return Ok(cost);
        }
        (self.note)(&format!(
            "calibrating: three pairs of short runs at L = {size} on the {} scheme",
            scheme.spec().name
        ));
        let cost = self.calibration.measure(size, scheme, self.stop)?;
        if let Err(e) = self.calibration.save(&self.out) {
            (self.note)(&format!(
                "springnet: warning: {}: the calibration is not cached: {e}",
                self.out.join(CALIBRATION_FILE).display()
            ));
        }
        Ok(cost)
    }

    /// The estimate of one part's jobs, from the pool in `layout`; `None` for LAMMPS runs,
    /// which the calibration (of the native solver) does not time.
    pub fn part(
        &mut self,
        layout: &Layout,
        jobs: &PartJobs,
    ) -> Result<Option<PartEstimate>, EstimateError> {
        if layout.solver == Solver::Lammps {
            return Ok(None);
        }
        Ok(Some(match jobs {
            PartJobs::Modulus(points) => self.modulus(points)?,
            PartJobs::Sweep(job) => self.sweep(layout, job)?,
        }))
    }

    fn modulus(&mut self, points: &[ModulusJob]) -> Result<PartEstimate, EstimateError> {
        let mut estimate = PartEstimate::default();
        for point in points {
            let networks = point.part.seeds;
            estimate.runs += networks;
            if point.is_measured(Solver::Native)? {
                estimate.finished += networks;
                continue;
            }
            if !self.counted.insert(point.out.display().to_string()) {
                estimate.shared += networks;
                continue;
            }
            let times = point.times();
            // At the rest box and at the strain: an equilibration and an averaging each.
            let tau = 2.0 * (times.equilibrate_tau + times.average_tau);
            estimate.core_seconds += self.cost(point.size, point.scheme)?.of(networks, tau);
        }
        Ok(estimate)
    }

    fn sweep(&mut self, layout: &Layout, job: &SweepJob) -> Result<PartEstimate, EstimateError> {
        let part = &job.part;
        let pool = layout.pool_dir(part, job.scheme);
        let finished = finished_runs(layout, part, job.scheme);
        let prior = match job.bond_coeff {
            None => prior::prior(),
            Some(_) => Vec::new(),
        };
        let prior_aqs = match part.protocol {
            Protocol::Aqs => prior::prior_quasistatic(),
            _ => Vec::new(),
        };
        let base = Scene::default_scene().overlay(&job.scene());
        let mut estimate = PartEstimate::default();
        for &size in &part.sizes {
            for &p in &part.p {
                for &tstar in &part.tstar {
                    let point = Scene {
                        size: Some(size),
                        p: Some(p),
                        tstar: Some(tstar),
                        lambda: part.lambda,
                        ..Default::default()
                    };
                    let cfg = base.clone().overlay(&point).validate()?;
                    let same = |f: &&Finished| {
                        f.p == p && f.tstar == tstar && f.lambda == cfg.break_stretch
                    };
                    let here: Vec<&Finished> = finished
                        .iter()
                        .filter(same)
                        .filter(|f| f.size == size)
                        .collect();
                    let mut to_do = 0;
                    for seed in cfg.seed..cfg.seed + part.seeds {
                        let key = format!("{}|{size}|{p}|{tstar}|{seed}", pool.display());
                        if here.iter().any(|f| f.seed == seed) {
                            estimate.finished += 1;
                        } else if !self.counted.insert(key) {
                            estimate.shared += 1;
                        } else {
                            to_do += 1;
                        }
                    }
                    estimate.runs += part.seeds;
                    if to_do == 0 {
                        continue;
                    }
                    if part.protocol == Protocol::Aqs {
                        let (seconds, bound) = quasistatic_seconds(&here, &finished, same, size)
                            .map(|s| (s, false))
                            .or_else(|| prior::prior_quasistatic_seconds(&cfg, &prior_aqs))
                            .unwrap_or_else(|| prior::slowest_quasistatic(&cfg, &prior_aqs));
                        if bound {
                            estimate.bounded += to_do;
                        }
                        estimate.core_seconds += seconds * to_do as f64;
                        continue;
                    }
                    let tau = match run_tau(part, &cfg, &here, &finished, same)
                        .or_else(|| prior::prior_tau(part, &cfg, &prior))
                    {
                        Some(tau) => tau,
                        None => {
                            estimate.bounded += to_do;
                            (cfg.equilibrate_steps + cfg.deform_steps) as f64 * cfg.dt
                        }
                    };
                    // Calibrated at the scheme's step at the paper's friction; a part whose
                    // friction takes a smaller step pays for its steps.
                    let steps_per_tau = job.scheme.spec().dt / cfg.dt;
                    estimate.core_seconds += self
                        .cost(size, job.scheme)?
                        .per_step_scaled(steps_per_tau)
                        .of(to_do, tau);
                }
            }
        }
        Ok(estimate)
    }
}

/// The wall seconds expected of one quasi-static run at `size` by the rule in the module's
/// documentation (its first two steps); `None`: no finished run to learn it from.
fn quasistatic_seconds(
    here: &[&Finished],
    finished: &[Finished],
    same: impl Fn(&&Finished) -> bool,
    size: usize,
) -> Option<f64> {
    if let Some(wall) = mean(here.iter().map(|f| f.wall)) {
        return Some(wall);
    }
    let near = finished
        .iter()
        .filter(&same)
        .map(|f| f.size)
        .min_by_key(|&l| l.abs_diff(size))?;
    let wall = mean_at_nearest_size(finished.iter().filter(&same), size, |f| f.size, |f| f.wall)?;
    Some(wall * (size as f64 / near as f64).powi(3))
}

/// The simulated time (tau) expected of one run of `cfg`'s point by the rule in the module's
/// documentation; `None`: no finished run to learn it from (a fracture run to failure).
fn run_tau(
    part: &Part,
    cfg: &RunConfig,
    here: &[&Finished],
    finished: &[Finished],
    same: impl Fn(&&Finished) -> bool,
) -> Option<f64> {
    if part.protocol == Protocol::Unbreakable || !cfg.until_failure {
        return Some((cfg.equilibrate_steps + cfg.deform_steps) as f64 * cfg.dt);
    }
    if let Some(tau) = mean(here.iter().map(|f| f.tau)) {
        return Some(tau);
    }
    mean_at_nearest_size(
        finished.iter().filter(&same),
        cfg.size,
        |f| f.size,
        |f| f.tau,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hours_keep_three_significant_figures() {
        assert_eq!(hours(0.012345), "0.0123");
        assert_eq!(hours(4.567), "4.57");
        assert_eq!(hours(255.4), "255");
        assert_eq!(hours(0.0), "0");
    }
}
