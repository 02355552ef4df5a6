//! What reproducing a figure costs on this machine, before it runs: core-seconds from a
//! calibration (per lattice size and scheme, one core's wall seconds per simulated tau and per
//! run, measured by two short runs here) and each run's simulated time.
//!
//! A run's simulated time is known in advance for modulus points (twice the equilibration and
//! the averaging) and unbreakable runs (the equilibration and the strain to 100 %). A fracture
//! run stops at failure, which is not known in advance. The rule, stated, first match wins:
//! 1. the mean simulated time of the pool's finished runs at the same point (L, p, T*, lambda);
//! 2. of the pool's finished runs at the same (p, T*, lambda) at the nearest other L;
//! 3. the mean failure strain of the committed study's runs (docs/paper/: figures 4, 7, 8 and
//!    S4 at reduced counts, L = 8 ... 256, embedded in the binary) at the same (p, T*, lambda,
//!    strain rate, friction), nearest L first, over the strain rate, plus the equilibration
//!    (a run that did not fail counts to the largest strain);
//! 4. the time to the scene's largest strain: an upper bound, counted apart so that the
//!    estimate says how much of it is a bound.

use super::jobs::{ModulusJob, PartJobs, SweepJob};
use super::layout::Layout;
use super::{Part, Protocol};
use crate::network::{LatticeError, Network};
use crate::observe::files::write_atomic;
use crate::protocol::fracture;
use crate::protocol::outcome::RunError;
use crate::protocol::sink::MemorySink;
use crate::rundir::{is_finished, Summary};
use crate::scene::{RunConfig, Scene, SceneError, Scheme};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashSet};
use std::path::Path;
use thiserror::Error;

/// The calibration's file in the output folder.
pub const CALIBRATION_FILE: &str = "calibration.json";

/// The network a calibration runs on: p = 0.65, lambda = 0.03, T* = 1e-5 (a fracture scene
/// with noise and rupture checks). The cost of a step grows with the bonds: at p = 0.90 a
/// network has 1.4 times as many, at 0.50 0.8 times.
const CALIBRATION_P: f64 = 0.65;

/// A calibration could not be made.
#[derive(Debug, Error)]
pub enum EstimateError {
    /// The calibration's scene is refused (a size the machine cannot hold, say).
    #[error("calibration at L = {size}: {source}")]
    Scene {
        /// The lattice size.
        size: usize,
        /// Why.
        source: SceneError,
    },
    /// Its network cannot be built.
    #[error("calibration at L = {size}: {source}")]
    Lattice {
        /// The lattice size.
        size: usize,
        /// Why.
        source: LatticeError,
    },
    /// Its run failed.
    #[error("calibration at L = {size}: {source}")]
    Run {
        /// The lattice size.
        size: usize,
        /// Why.
        source: RunError,
    },
}

/// One core's wall seconds per simulated tau on this machine, by lattice size and scheme, and
/// what measured them. Cached in the output folder; another binary or CPU measures again.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Calibration {
    /// The binary that measured: springnet's version, the executable's size and its
    /// modification time (seconds since 1970).
    pub binary: String,
    /// The CPU model and the cores available.
    pub cpu: String,
    /// Wall seconds per simulated tau on one core, keyed "L<size> <scheme>".
    pub seconds_per_tau: BTreeMap<String, f64>,
    /// Wall seconds of a run besides its steps (its setup), keyed as `seconds_per_tau`.
    #[serde(default)]
    pub seconds_per_run: BTreeMap<String, f64>,
    /// Told before each measurement.
    #[serde(skip, default = "silent")]
    pub note: fn(&str),
}

fn silent() -> fn(&str) {
    |_| {}
}

impl Calibration {
    /// The calibration cached in `out`, when this binary on this CPU made it; else an empty
    /// one for this binary and CPU.
    pub fn load(out: &Path) -> Calibration {
        let fresh = Calibration {
            binary: this_binary(),
            cpu: this_cpu(),
            seconds_per_tau: BTreeMap::new(),
            seconds_per_run: BTreeMap::new(),
            note: silent(),
        };
        std::fs::read_to_string(out.join(CALIBRATION_FILE))
            .ok()
            .and_then(|text| serde_json::from_str::<Calibration>(&text).ok())
            .filter(|c| c.binary == fresh.binary && c.cpu == fresh.cpu)
            .unwrap_or(fresh)
    }

    /// Writes it to `out` (made when missing).
    pub fn save(&self, out: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(out)?;
        let text = serde_json::to_string_pretty(self).expect("a calibration serialises") + "\n";
        write_atomic(&out.join(CALIBRATION_FILE), text.as_bytes())
    }

    /// One core's cost of a run at `size` on `scheme`: wall seconds per simulated tau and per
    /// run, measured now when this calibration does not hold them yet.
    pub fn cost(&mut self, size: usize, scheme: Scheme) -> Result<Cost, EstimateError> {
        let key = format!("L{size} {}", scheme.spec().name);
        if let (Some(&per_tau), Some(&per_run)) = (
            self.seconds_per_tau.get(&key),
            self.seconds_per_run.get(&key),
        ) {
            return Ok(Cost { per_tau, per_run });
        }
        (self.note)(&format!(
            "calibrating: two short runs at L = {size} on the {} scheme",
            scheme.spec().name
        ));
        let cost = measure(size, scheme)?;
        self.seconds_per_tau.insert(key.clone(), cost.per_tau);
        self.seconds_per_run.insert(key, cost.per_run);
        Ok(cost)
    }
}

/// One core's wall seconds of a run: `per_run + per_tau x` its simulated tau.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// Seconds per simulated tau.
    pub per_tau: f64,
    /// Seconds of a run besides its steps.
    pub per_run: f64,
}

impl Cost {
    /// Core-seconds of `runs` runs of `tau` each.
    fn of(self, runs: u64, tau: f64) -> f64 {
        runs as f64 * (self.per_run + tau * self.per_tau)
    }
}

/// "springnet VERSION (N bytes, modified T)" of the running executable.
fn this_binary() -> String {
    let meta = std::env::current_exe()
        .ok()
        .and_then(|exe| std::fs::metadata(exe).ok());
    let (bytes, modified) = meta.map_or((0, 0), |m| {
        let modified = m
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_secs());
        (m.len(), modified)
    });
    format!(
        "springnet {} ({bytes} bytes, modified {modified})",
        env!("CARGO_PKG_VERSION")
    )
}

fn this_cpu() -> String {
    format!(
        "{} ({} cores)",
        crate::study::machine::cpu_model(),
        crate::study::machine::cores()
    )
}

/// Times pairs of short fracture runs at `size` on `scheme`, of n and 2n steps (n about 1e7
/// node-steps, at least 50 steps): a pair's difference is the cost of n steps, and what the
/// shorter run took beyond that its cost besides the steps. The median of three pairs: one
/// run's time varies by about 20 % on a shared machine.
fn measure(size: usize, scheme: Scheme) -> Result<Cost, EstimateError> {
    let n = (1e7 / (size * size) as f64).clamp(50.0, 50_000.0).round();
    let tau = n * scheme.spec().dt;
    let mut per_tau = Vec::new();
    let mut per_run = Vec::new();
    for _ in 0..3 {
        let (short, long) = (
            timed_run(size, scheme, n)?,
            timed_run(size, scheme, 2.0 * n)?,
        );
        let marginal = ((long - short) / tau).max(0.0);
        per_tau.push(marginal);
        per_run.push((short - marginal * tau).max(0.0));
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    Ok(Cost {
        per_tau: median(per_tau),
        per_run: median(per_run),
    })
}

/// Wall seconds of a fracture run of `steps` steps at `size` on `scheme`.
fn timed_run(size: usize, scheme: Scheme, steps: f64) -> Result<f64, EstimateError> {
    let dt = scheme.spec().dt;
    let scene = Scene {
        size: Some(size),
        p: Some(CALIBRATION_P),
        tstar: Some(1e-5),
        lambda: Some(0.03),
        erate: Some(super::RATE),
        max_strain: Some(steps * dt * super::RATE),
        equilibrate: Some(0.0),
        until_failure: Some(false),
        scheme: Some(scheme),
        seed: Some(1),
        ..Default::default()
    };
    let cfg = Scene::default_scene()
        .overlay(&scene)
        .validate()
        .map_err(|source| EstimateError::Scene { size, source })?;
    let network = Network::triangular(size, CALIBRATION_P, cfg.seed)
        .map_err(|source| EstimateError::Lattice { size, source })?;
    let outcome = fracture::run(&cfg, &network, &mut MemorySink::default())
        .map_err(|source| EstimateError::Run { size, source })?;
    Ok(outcome.wall_seconds)
}

/// A fracture run of the committed study: its point and driving, and where it failed.
struct PriorRun {
    size: usize,
    p: f64,
    tstar: f64,
    lambda: f64,
    strain_rate: f64,
    damp: f64,
    /// `None`: it never failed (it ran to its largest strain).
    failure_strain: Option<f64>,
}

/// The committed study's fracture tables at the paper's rate and friction.
const PRIOR_AT_PAPER_DRIVING: [&str; 6] = [
    include_str!("../../../docs/paper/macro/tables/part1_results.csv"),
    include_str!("../../../docs/paper/heterogeneity/tables/part1_results.csv"),
    include_str!("../../../docs/paper/size/tables/part1_results.csv"),
    include_str!("../../../docs/paper/size/tables/part2_results.csv"),
    include_str!("../../../docs/paper/size/tables/part3_results.csv"),
    include_str!("../../../docs/paper/size/tables/part4_results.csv"),
];

/// Figure S4's tables, one per part of [`super::Figure::Driving`] in its order (each its own
/// strain rate or friction).
const PRIOR_DRIVING: [&str; 9] = [
    include_str!("../../../docs/paper/driving/tables/part1_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part2_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part3_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part4_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part5_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part6_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part7_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part8_results.csv"),
    include_str!("../../../docs/paper/driving/tables/part9_results.csv"),
];

/// The rows of one results table (a sweep's results.csv) driven at `strain_rate` and `damp`.
fn prior_rows(table: &str, strain_rate: f64, damp: f64) -> Vec<PriorRun> {
    #[derive(Deserialize)]
    struct Row {
        size: usize,
        p: f64,
        tstar: f64,
        lambda: Option<f64>,
        failure_strain: Option<f64>,
    }
    csv::Reader::from_reader(table.as_bytes())
        .deserialize::<Row>()
        .filter_map(Result::ok)
        .filter_map(|r| {
            Some(PriorRun {
                size: r.size,
                p: r.p,
                tstar: r.tstar,
                lambda: r.lambda?,
                strain_rate,
                damp,
                failure_strain: r.failure_strain,
            })
        })
        .collect()
}

/// Every run of the committed study's fracture tables.
fn prior() -> Vec<PriorRun> {
    let paper = PRIOR_AT_PAPER_DRIVING
        .iter()
        .flat_map(|t| prior_rows(t, super::RATE, super::DAMP));
    let driving = super::Figure::Driving
        .parts()
        .into_iter()
        .zip(PRIOR_DRIVING)
        .flat_map(|(part, t)| prior_rows(t, part.strain_rate, part.damp));
    paper.chain(driving).collect()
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

/// A finished run of a pool: its point and its simulated time (tau).
struct Finished {
    size: usize,
    p: f64,
    tstar: f64,
    lambda: Option<f64>,
    seed: u64,
    tau: f64,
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
        })
        .collect()
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// An estimate over several parts: the calibration, and the runs counted so far (a run that
/// two figures share, in one pool, is counted once).
pub struct Estimator<'a> {
    /// The machine's calibration (it measures the sizes and schemes it lacks).
    pub calibration: &'a mut Calibration,
    /// The runs counted so far: a sweep's as "pool|L|p|T*|seed", a modulus point's as its
    /// folder.
    pub counted: HashSet<String>,
}

impl<'a> Estimator<'a> {
    /// An estimate that has counted nothing yet.
    pub fn new(calibration: &'a mut Calibration) -> Self {
        Estimator {
            calibration,
            counted: HashSet::new(),
        }
    }

    /// The estimate of one part's jobs, from the pool in `layout`.
    pub fn part(
        &mut self,
        layout: &Layout,
        jobs: &PartJobs,
    ) -> Result<PartEstimate, EstimateError> {
        match jobs {
            PartJobs::Modulus(points) => self.modulus(points),
            PartJobs::Sweep(job) => self.sweep(layout, job),
        }
    }

    fn modulus(&mut self, points: &[ModulusJob]) -> Result<PartEstimate, EstimateError> {
        let calibration = &mut *self.calibration;
        let mut estimate = PartEstimate::default();
        for point in points {
            let networks = point.part.seeds;
            estimate.runs += networks;
            if point.out.join("modulus.json").exists() {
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
            let cost = calibration.cost(point.size, point.scheme)?;
            estimate.core_seconds += cost.of(networks, tau);
        }
        Ok(estimate)
    }

    fn sweep(&mut self, layout: &Layout, job: &SweepJob) -> Result<PartEstimate, EstimateError> {
        let calibration = &mut *self.calibration;
        let part = &job.part;
        let pool = layout.pool_dir(part, job.scheme);
        let finished = finished_runs(layout, part, job.scheme);
        let prior = prior();
        let base = Scene::default_scene().overlay(&job.scene());
        let mut estimate = PartEstimate::default();
        for &size in &part.sizes {
            let cost = calibration.cost(size, job.scheme)?;
            for &p in &part.p {
                for &tstar in &part.tstar {
                    let point = Scene {
                        size: Some(size),
                        p: Some(p),
                        tstar: Some(tstar),
                        lambda: part.lambda,
                        ..Default::default()
                    };
                    let cfg = base
                        .clone()
                        .overlay(&point)
                        .validate()
                        .map_err(|source| EstimateError::Scene { size, source })?;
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
                    let tau = match run_tau(part, &cfg, &here, &finished, same)
                        .or_else(|| prior_tau(part, &cfg, &prior))
                    {
                        Some(tau) => tau,
                        None => {
                            estimate.bounded += to_do;
                            (cfg.equilibrate_steps + cfg.deform_steps) as f64 * cfg.dt
                        }
                    };
                    estimate.core_seconds += cost.of(to_do, tau);
                }
            }
        }
        Ok(estimate)
    }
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
    let nearest = finished
        .iter()
        .filter(&same)
        .map(|f| f.size)
        .min_by_key(|&l| l.abs_diff(cfg.size))?;
    mean(
        finished
            .iter()
            .filter(&same)
            .filter(|f| f.size == nearest)
            .map(|f| f.tau),
    )
}

/// Rule 3: the simulated time of a run of `cfg`'s point from the committed study's runs at the
/// same (p, T*, lambda, driving), nearest L first.
fn prior_tau(part: &Part, cfg: &RunConfig, prior: &[PriorRun]) -> Option<f64> {
    let lambda = cfg.break_stretch?;
    let same = |r: &&PriorRun| {
        r.p == cfg.p
            && r.tstar == cfg.tstar
            && r.lambda == lambda
            && r.strain_rate == part.strain_rate
            && r.damp == part.damp
    };
    let nearest = prior
        .iter()
        .filter(same)
        .map(|r| r.size)
        .min_by_key(|&l| l.abs_diff(cfg.size))?;
    let equilibration = cfg.equilibrate_steps as f64 * cfg.dt;
    let deformation = cfg.deform_steps as f64 * cfg.dt;
    mean(
        prior
            .iter()
            .filter(same)
            .filter(|r| r.size == nearest)
            .map(|r| {
                let strain = r
                    .failure_strain
                    .map_or(cfg.max_strain, |s| s.min(cfg.max_strain));
                equilibration + (strain / cfg.strain_rate).min(deformation)
            }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_tables_are_read_and_each_driving_table_is_its_parts_grid() {
        for table in PRIOR_AT_PAPER_DRIVING {
            assert!(!prior_rows(table, 0.001, 0.1).is_empty());
        }
        for (part, table) in super::super::Figure::Driving
            .parts()
            .iter()
            .zip(PRIOR_DRIVING)
        {
            let rows = prior_rows(table, part.strain_rate, part.damp);
            assert!(!rows.is_empty());
            assert!(rows
                .iter()
                .all(|r| part.p.contains(&r.p) && part.tstar.contains(&r.tstar)));
        }
    }

    #[test]
    fn hours_keep_three_significant_figures() {
        assert_eq!(hours(0.012345), "0.0123");
        assert_eq!(hours(4.567), "4.57");
        assert_eq!(hours(255.4), "255");
        assert_eq!(hours(0.0), "0");
    }
}
