//! Running a sweep's plan on this machine: every run not yet finished, `jobs` at a time, each
//! into its own run folder through the run-folder lifecycle, the tables rewritten as each run
//! finishes; or one run of the plan (a Slurm array task). A stop request ends the runs under way
//! (their folders say interrupted) and starts no new one; running the plan again does the rest.

use super::{run_dir, write_tables, Plan, PlannedRun, ResultRow, Solver, SweepError};
use crate::lammps::run_folder::{interrupted_note, record_lammps_run, LammpsRunError};
use crate::lammps::runner::Lammps;
use crate::network::{LatticeError, Network};
use crate::observe::descriptors::sample_steps;
use crate::protocol::fracture;
use crate::protocol::observers::DescriptorSampler;
use crate::protocol::outcome::RunError;
use crate::protocol::tap::Tap;
use crate::rundir::{
    is_finished, record_native_run, run_in_folder, FolderError, FolderSink, Interruption,
    OnInterrupt, StopSignal,
};
use crate::study::folder_analysis::{
    analyze_folder, write_csv_atomic, AnalyzeError, AnalyzeOptions, DESCRIPTORS_FILE,
};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use thiserror::Error;

/// How a plan is run here.
pub struct SweepRun<'a> {
    /// Runs at once.
    pub jobs: usize,
    /// The LAMMPS of a LAMMPS sweep.
    pub lammps: Option<&'a Lammps>,
    /// Stops the runs under way and starts no new one.
    pub stop: &'a StopSignal,
    /// Called once each run ends (finished, failed or stopped), for a progress bar.
    pub on_run_ended: Option<&'a (dyn Fn() + Sync)>,
}

/// What running a plan did.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOutcome {
    /// Runs of the plan.
    pub runs: usize,
    /// Runs that had finished before this call.
    pub finished_before: usize,
    /// The rows of the tables, one per finished run, after this call.
    pub rows: Vec<ResultRow>,
    /// "NAME: what went wrong" of each run that failed in this call.
    pub failures: Vec<String>,
    /// Runs this call tried (not finished before it).
    pub attempted: usize,
    /// Whether a stop request ended it.
    pub stopped: bool,
    /// What went wrong on the way without failing a run (a table that could not be rewritten
    /// while the runs went on; the tables are rewritten at the end).
    pub warnings: Vec<String>,
}

/// What one task of a plan did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskRun {
    /// The run had finished before.
    AlreadyFinished,
    /// The run was made.
    Ran,
}

/// Why one run of a sweep did not finish.
#[derive(Debug, Error)]
pub enum SweepRunError {
    /// Its network cannot be built.
    #[error(transparent)]
    Network(#[from] LatticeError),
    /// The task is not in the plan.
    #[error(transparent)]
    Plan(#[from] SweepError),
    /// The native run failed or was stopped.
    #[error(transparent)]
    Native(#[from] FolderError<NativeSweepError>),
    /// The LAMMPS run (or its analysis) failed or was stopped.
    #[error(transparent)]
    Lammps(#[from] FolderError<LammpsSweepError>),
    /// A LAMMPS plan given no LAMMPS to run it.
    #[error("the plan runs on LAMMPS and no LAMMPS was given")]
    NoLammps,
}

/// Why a LAMMPS run of a sweep (the run and its analysis) did not finish.
#[derive(Debug, Error)]
pub enum LammpsSweepError {
    /// The run failed or was stopped.
    #[error(transparent)]
    Run(#[from] LammpsRunError),
    /// Its analysis cannot be written.
    #[error(transparent)]
    Analysis(#[from] AnalyzeError),
}

impl Interruption for LammpsSweepError {
    fn is_interruption(&self) -> bool {
        matches!(self, LammpsSweepError::Run(e) if e.is_interruption())
    }
}

impl SweepRunError {
    /// Whether a stop request ended the run.
    pub fn is_interruption(&self) -> bool {
        match self {
            SweepRunError::Native(e) => e.is_interruption(),
            SweepRunError::Lammps(e) => e.is_interruption(),
            _ => false,
        }
    }
}

/// Why a native run of a sweep (the run and its descriptors) did not finish.
#[derive(Debug, Error)]
pub enum NativeSweepError {
    /// The run failed or was stopped.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Its descriptors or analysis cannot be written.
    #[error(transparent)]
    Analysis(#[from] AnalyzeError),
}

impl Interruption for NativeSweepError {
    fn is_interruption(&self) -> bool {
        matches!(self, NativeSweepError::Run(e) if e.is_interruption())
    }
}

/// The work of one run, for ordering only: nodes times steps (the deformation's steps are
/// those to the final strain, an upper bound for a run that stops at failure).
fn expected_work(run: &PlannedRun) -> f64 {
    let nodes = (run.scene.size * run.scene.size) as f64;
    nodes * (run.scene.equilibrate_steps + run.scene.deform_steps) as f64
}

/// Runs every unfinished run of `plan` in the sweep folder `dir`, `options.jobs` at a time,
/// the largest first (so that the workers finish together rather than one of them running the
/// largest run alone at the end), ties in the plan's order; the tables are rewritten as each
/// run ends and once more at the end.
pub fn run_plan(dir: &Path, plan: &Plan, options: &SweepRun) -> Result<SweepOutcome, SweepError> {
    let mut todo: Vec<&PlannedRun> = plan
        .runs
        .iter()
        .filter(|r| !is_finished(&run_dir(dir, r)))
        .collect();
    todo.sort_by(|a, b| expected_work(b).total_cmp(&expected_work(a)));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| SweepError::File {
            file: dir.display().to_string(),
            message: format!("starting {} worker threads: {e}", options.jobs),
        })?;
    // One writer of the tables at a time; each finished run is in them at once.
    let tables = Mutex::new(Vec::new());
    // Each worker takes the next run of the ordered list when its last one ends.
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let worker = || {
        while let Some(run) = todo.get(next.fetch_add(1, Ordering::Relaxed)) {
            if options.stop.requested() {
                return;
            }
            let result = run_one(dir, plan, run, options.lammps, options.stop);
            {
                let mut warnings = tables.lock().unwrap_or_else(|e| e.into_inner());
                if let Err(e) = write_tables(dir, plan) {
                    warnings.push(e.to_string());
                }
            }
            if let Some(ended) = options.on_run_ended {
                ended();
            }
            if let Err(e) = result {
                let mut failures = failures.lock().unwrap_or_else(|e| e.into_inner());
                failures.push(format!("{}: {e:#}", run.name));
            }
        }
    };
    pool.scope(|s| {
        for _ in 0..options.jobs.max(1) {
            s.spawn(|_| worker());
        }
    });
    let failures = failures.into_inner().unwrap_or_else(|e| e.into_inner());
    let rows = write_tables(dir, plan)?;
    Ok(SweepOutcome {
        runs: plan.runs.len(),
        finished_before: plan.runs.len() - todo.len(),
        rows,
        failures,
        attempted: todo.len(),
        stopped: options.stop.requested(),
        warnings: tables.into_inner().unwrap_or_else(|e| e.into_inner()),
    })
}

/// Task `task` of `plan` in the sweep folder `dir` (what one Slurm array task does): nothing
/// when its run has finished before.
pub fn run_task(
    dir: &Path,
    plan: &Plan,
    task: usize,
    lammps: Option<&Lammps>,
    stop: &StopSignal,
) -> Result<TaskRun, SweepRunError> {
    let run = plan.task(task)?;
    if is_finished(&run_dir(dir, run)) {
        return Ok(TaskRun::AlreadyFinished);
    }
    run_one(dir, plan, run, lammps, stop)?;
    Ok(TaskRun::Ran)
}

/// One planned run into its folder, then its analysis.json; stops early when `stop` asks.
pub fn run_one(
    dir: &Path,
    plan: &Plan,
    run: &PlannedRun,
    lammps: Option<&Lammps>,
    stop: &StopSignal,
) -> Result<(), SweepRunError> {
    let cfg = &run.scene;
    let out = run_dir(dir, run);
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed)?;
    match (plan.solver, lammps) {
        (Solver::Lammps, Some(lammps)) => {
            run_in_folder(
                &out,
                || interrupted_note(Some(stop)),
                || {
                    let summary = record_lammps_run(cfg, &network, lammps, &out, Some(stop))?;
                    analyze_folder(&out, Some(&network), None, &AnalyzeOptions::default())?;
                    Ok::<_, LammpsSweepError>(summary)
                },
            )?;
        }
        (Solver::Lammps, None) => return Err(SweepRunError::NoLammps),
        (Solver::Native, _) => run_native_with_descriptors(cfg, &network, &out, stop)?,
    }
    Ok(())
}

/// A native run that also samples the kurtosis and non-affinity series (every 1 % of strain;
/// rest positions averaged over the equilibration), so the folder gets descriptors.csv and
/// analysis.json before it is marked finished. A stopped run starts over when the sweep runs
/// again (its descriptor series are not in the checkpoint).
fn run_native_with_descriptors(
    cfg: &crate::scene::RunConfig,
    network: &Network,
    out: &Path,
    stop: &StopSignal,
) -> Result<(), FolderError<NativeSweepError>> {
    let on_interrupt = || OnInterrupt {
        reason: format!("stopped by {}", stop.name()),
        resume: "run the sweep again (this run starts over)".into(),
        keep_checkpoint: false,
    };
    run_in_folder(out, on_interrupt, || {
        let every = sample_steps(0.01, cfg.strain_rate, cfg.dt, cfg.thermo);
        let folder = FolderSink::create(out).map_err(RunError::from)?;
        let mut series = Vec::new();
        let summary = record_native_run(cfg, out, folder, |folder| {
            let mut tap = Tap::new(folder, DescriptorSampler::new(cfg.thermo, every));
            let result = fracture::run_controlled(
                cfg,
                std::borrow::Cow::Borrowed(network),
                stop.control(None),
                &mut tap,
            );
            series = tap.observer.series.rows;
            result
        })?;
        write_csv_atomic(&out.join(DESCRIPTORS_FILE), &series)?;
        analyze_folder(out, Some(network), None, &AnalyzeOptions::default())?;
        Ok(summary)
    })
    .map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;
    use crate::study::sweep::Grid;

    #[test]
    fn the_largest_runs_go_first_ties_in_the_plans_order() {
        let base = Scene::default_scene()
            .overlay(&Scene {
                tstar: Some(0.0),
                erate: Some(0.01),
                max_strain: Some(0.002),
                equilibrate: Some(0.0),
                until_failure: Some(false),
                ..Default::default()
            })
            .validate()
            .unwrap();
        let grid = Grid {
            sizes: vec![8, 12, 16],
            p: vec![0.9],
            tstar: vec![0.0],
            lambda: vec![Some(0.03)],
            seeds: 2,
            first_seed: 1,
        };
        let plan = Plan::new(&base, &grid, Solver::Native).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let order = Mutex::new(Vec::new());
        let ended = || {
            // The run that just ended is the one finished folder not yet seen.
            let mut order = order.lock().unwrap();
            let newly = plan
                .runs
                .iter()
                .find(|r| is_finished(&run_dir(dir.path(), r)) && !order.contains(&r.name));
            order.push(newly.map(|r| r.name.clone()).unwrap_or_default());
        };
        let stop = StopSignal::new();
        let options = SweepRun {
            jobs: 1,
            lammps: None,
            stop: &stop,
            on_run_ended: Some(&ended),
        };
        let outcome = run_plan(dir.path(), &plan, &options).unwrap();
        assert!(outcome.failures.is_empty(), "{:?}", outcome.failures);
        let order = order.into_inner().unwrap();
        let sizes: Vec<&str> = order.iter().map(|n| &n[..n.find('_').unwrap()]).collect();
        assert_eq!(sizes, ["L16", "L16", "L12", "L12", "L8", "L8"], "{order:?}");
        assert!(order[0].ends_with("s0001") && order[1].ends_with("s0002"));
    }
}
