//! Running a reproduced figure's parts here, in this process: each sweep through
//! [`crate::study::sweep::run`], each modulus point through [`crate::study::modulus_point`],
//! resumable (finished runs and points are kept); or writing them as Slurm arrays with a
//! `submit.sh`; and what the figure's finished runs cost.

use super::jobs::{ModulusJob, PartJobs, Settings, SweepJob};
use super::layout::Layout;
use super::{Figure, Part, Protocol};
use crate::compare::report::sig;
use crate::lammps::runner::{Lammps, RunnerError};
use crate::observe::files::write_atomic;
use crate::protocol::modulus::ModulusError;
use crate::rundir::{is_finished, FolderError, StopSignal, Summary};
use crate::scene::{Scene, SceneError, Scheme};
use crate::study::elasticity::ModulusRow;
use crate::study::modulus_point::{measure_point, ModulusPoint, ModulusPointError, ModulusReport};
use crate::study::sweep::run::{run_plan, SweepRun};
use crate::study::sweep::slurm::{sbatch_output, shell_quote, write_array};
use crate::study::sweep::{run_dir, Plan, SweepError, SLURM_FILE};
use crate::study::Solver;
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The Slurm array of a modulus part, in its part folder.
pub const MODULUS_SLURM_FILE: &str = "modulus.slurm";

/// A figure's part that could not be run or written.
#[derive(Debug, Error)]
pub enum PaperRunError {
    /// A job's scene is refused.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// LAMMPS cannot be found.
    #[error(transparent)]
    Lammps(#[from] RunnerError),
    /// A sweep's plan or tables cannot be written.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// Some runs of a sweep failed (the others are kept).
    #[error("{}: {} of {} runs failed (the others are kept; run reproduce again to retry): {}", dir.display(), failures.len(), attempted, failures.join("; "))]
    RunsFailed {
        /// The part's folder.
        dir: PathBuf,
        /// "NAME: what went wrong" of each failed run.
        failures: Vec<String>,
        /// Runs tried.
        attempted: usize,
    },
    /// A modulus point could not be measured.
    #[error("{}: {source}", dir.display())]
    Modulus {
        /// The point's folder.
        dir: PathBuf,
        /// Why.
        source: FolderError<ModulusPointError>,
    },
    /// Stopped by a signal: the runs under way say interrupted; running reproduce again
    /// resumes.
    #[error("stopped; run the same command again to resume")]
    Stopped,
    /// MPI ranks asked for native runs.
    #[error("--np {0}: MPI ranks are for --engine lammps; native runs take --threads")]
    NativeRanks(usize),
    /// A LAMMPS executable given for native runs.
    #[error("--lmp is for --engine lammps")]
    NativeLmp,
    /// A folder or script cannot be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

impl PaperRunError {
    /// Whether the failure is numerical (a run failed: a sweep run, or a modulus point that
    /// became unstable) rather than bad input or a failed LAMMPS run.
    pub fn is_numerical(&self) -> bool {
        match self {
            PaperRunError::RunsFailed { .. } => true,
            PaperRunError::Modulus { source, .. } => matches!(
                source,
                FolderError::Work(ModulusPointError::Protocol(ModulusError::Unstable { .. }))
            ),
            _ => false,
        }
    }

    /// Whether a stop request ended it.
    pub fn is_stop(&self) -> bool {
        matches!(self, PaperRunError::Stopped)
            || matches!(self, PaperRunError::Modulus { source, .. } if source.is_interruption())
    }
}

fn io_at(path: &Path) -> impl FnOnce(io::Error) -> PaperRunError + '_ {
    move |source| PaperRunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// How the parts are run here.
pub struct PartRun<'a> {
    /// The figure's settings (jobs, engine, emit).
    pub settings: &'a Settings,
    /// Stops the runs under way.
    pub stop: &'a StopSignal,
    /// The springnet binary the Slurm scripts run.
    pub exe: &'a Path,
    /// Progress lines for a log (each part as it starts, each modulus point as it starts and
    /// ends).
    pub note: &'a dyn Fn(&str),
    /// Warnings (always shown).
    pub warn: &'a dyn Fn(&str),
}

/// Runs (or, with `settings.emit`, writes as Slurm arrays) every part of the figure in
/// `fig_dir`, each part's folder linked into its pool first. With `emit`, writes
/// FIGURE/submit.sh and returns its path.
pub fn run_parts(
    figure: Figure,
    layout: &Layout,
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
    jobs: &[PartJobs],
    run: &PartRun,
) -> Result<Option<PathBuf>, PaperRunError> {
    for (k, ((part, scheme), part_jobs)) in parts.iter().zip(jobs).enumerate() {
        let dir = Layout::part_dir(fig_dir, k);
        layout.link_pool(part, *scheme, &dir).map_err(io_at(&dir))?;
        if let (true, PartJobs::Modulus(points)) = (run.settings.emit, part_jobs) {
            write_modulus_array(figure, &dir, points, run.settings, run.exe)?;
            continue;
        }
        (run.note)(&format!(
            "part {} of {}: {}",
            k + 1,
            parts.len(),
            part.source
        ));
        match part_jobs {
            PartJobs::Sweep(job) => run_sweep_job(job, run)?,
            PartJobs::Modulus(points) => {
                for (i, point) in points.iter().enumerate() {
                    let name = point
                        .out
                        .file_name()
                        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
                    (run.note)(&format!("  point {} of {}: {name}", i + 1, points.len()));
                    let began = std::time::Instant::now();
                    run_modulus_job(point, run)?;
                    (run.note)(&point_summary(&point.out, began.elapsed()));
                }
            }
        }
    }
    if run.settings.emit {
        return write_submit(fig_dir, parts).map(Some);
    }
    Ok(None)
}

/// The LAMMPS of the settings (located now: the executable and mpirun must exist), or none
/// for native runs (which take no MPI ranks).
fn lammps_of(settings: &Settings) -> Result<Option<Lammps>, PaperRunError> {
    match settings.solver {
        Solver::Lammps => Ok(Some(Lammps::locate(settings.lmp.as_deref(), settings.np)?)),
        Solver::Native if settings.np > 1 => Err(PaperRunError::NativeRanks(settings.np)),
        Solver::Native if settings.lmp.is_some() => Err(PaperRunError::NativeLmp),
        Solver::Native => Ok(None),
    }
}

/// One sweep of a part: its plan written, then its runs (or its Slurm array).
fn run_sweep_job(job: &SweepJob, run: &PartRun) -> Result<(), PaperRunError> {
    let settings = run.settings;
    let base = Scene::default_scene().overlay(&job.scene()).validate()?;
    let mut plan = Plan::new(&base, &job.grid(&base), settings.solver)?;
    let lammps = lammps_of(settings)?;
    if let Some(lammps) = &lammps {
        plan.use_lammps(lammps, settings.lmp.is_some());
    }
    plan.write(&job.out)?;
    if settings.emit {
        write_array(&plan, run.exe, &job.out)?;
        return Ok(());
    }
    let jobs = settings
        .jobs
        .unwrap_or(crate::study::machine::cores())
        .max(1);
    if let Some(warning) = plan.oversubscription(jobs, crate::study::machine::cores()) {
        (run.warn)(&warning);
    }
    let options = SweepRun {
        jobs,
        lammps: lammps.as_ref(),
        stop: run.stop,
        on_run_ended: None,
    };
    let outcome = run_plan(&job.out, &plan, &options)?;
    for warning in &outcome.warnings {
        (run.warn)(warning);
    }
    if outcome.stopped {
        return Err(PaperRunError::Stopped);
    }
    if !outcome.failures.is_empty() {
        return Err(PaperRunError::RunsFailed {
            dir: job.out.clone(),
            failures: outcome.failures,
            attempted: outcome.attempted,
        });
    }
    Ok(())
}

/// One modulus point, kept when its modulus.json already holds it.
fn run_modulus_job(job: &ModulusJob, run: &PartRun) -> Result<(), PaperRunError> {
    let settings = run.settings;
    let (base, protocol) = job.base_and_protocol()?;
    if job.is_measured(settings.solver)? {
        return Ok(());
    }
    let lammps = lammps_of(settings)?;
    let per_network = lammps.as_ref().map_or(1, |l| l.np);
    let point = ModulusPoint {
        base,
        protocol,
        seeds: job.part.seeds,
        network_file: None,
        keep_noise_seed: false,
        solver: settings.solver,
        lammps: lammps.as_ref(),
        jobs: settings
            .jobs
            .unwrap_or(crate::study::machine::cores() / per_network)
            .max(1),
        reuse: true,
        stop: Some(run.stop),
        on_network_done: None,
    };
    measure_point(&point, &job.out).map_err(|source| PaperRunError::Modulus {
        dir: job.out.clone(),
        source,
    })?;
    Ok(())
}

/// One line on a finished modulus point, for a log that has no progress bar (a batch job's):
/// E, Gamma_mech, its networks and the wall time it took here (near zero when kept from before).
fn point_summary(dir: &Path, wall: std::time::Duration) -> String {
    match ModulusRow::read(dir) {
        Ok(q) => format!(
            "    E / mu = {} ± {}, Gamma_mech = {} ± {}, {} networks ({} percolating), {:.0} s",
            sig(q.youngs_modulus),
            sig(q.youngs_modulus_sem),
            sig(q.gamma_mech),
            sig(q.gamma_mech_sem),
            q.networks,
            q.percolating,
            wall.as_secs_f64()
        ),
        Err(e) => format!("    {e}"),
    }
}

/// A Slurm job array with one task per modulus point of a part (`springnet modulus` over the
/// point's networks), run from the folder `reproduce` was started in so the pool paths hold.
/// A finished point is kept (`modulus --reuse`).
fn write_modulus_array(
    figure: Figure,
    dir: &Path,
    points: &[ModulusJob],
    settings: &Settings,
    exe: &Path,
) -> Result<PathBuf, PaperRunError> {
    let absolute = |p: &Path| std::path::absolute(p).map_err(io_at(p));
    let exe = absolute(exe)?;
    let cwd = std::env::current_dir().map_err(io_at(Path::new(".")))?;
    let logs = absolute(&dir.join("slurm"))?;
    // Slurm opens each task's --output file before the script runs.
    std::fs::create_dir_all(&logs).map_err(io_at(&logs))?;
    // Each task runs --jobs networks at once (one without --jobs: the task's single CPU); in
    // LAMMPS each of them takes --np ranks, one Slurm task per rank.
    let jobs = settings.jobs.unwrap_or(1).max(1);
    let (ranks, cpus) = if settings.solver == Solver::Lammps {
        (settings.np.max(1) * jobs, 1)
    } else {
        (1, jobs)
    };
    let mut script = format!(
        "#!/bin/bash\n\
         # springnet reproduce {figure}: {n} linear-modulus points as a Slurm job array (one task per\n\
         # point, its networks in turn). Submit with: sbatch {this}\n\
         # A finished point is kept (modulus --reuse); draw afterwards with reproduce --plot-only.\n\
         #SBATCH --job-name=springnet-modulus\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks={ranks}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={output}\n\
         set -euo pipefail\n\
         cd {cwd}\n\
         case \"${{SLURM_ARRAY_TASK_ID:?run under sbatch or set SLURM_ARRAY_TASK_ID}}\" in\n",
        figure = figure.name(),
        n = points.len(),
        this = shell_quote(&absolute(&dir.join(MODULUS_SLURM_FILE))?),
        last = points.len().saturating_sub(1),
        output = sbatch_output(&logs, "task_%a.out"),
        cwd = shell_quote(&cwd),
    );
    for (k, point) in points.iter().enumerate() {
        let quoted = |w: &String| shell_quote(Path::new(w));
        let command = point
            .command(settings)
            .iter()
            .map(quoted)
            .collect::<Vec<_>>()
            .join(" ");
        script += &format!("  {k}) exec {} {command} ;;\n", shell_quote(&exe));
    }
    script += "  *) echo \"no task $SLURM_ARRAY_TASK_ID in this array\" >&2; exit 2 ;;\nesac\n";
    let path = dir.join(MODULUS_SLURM_FILE);
    write_atomic(&path, script.as_bytes()).map_err(io_at(&path))?;
    Ok(path)
}

/// FIGURE/submit.sh: sbatch of every part's array (a sweep's, or a modulus part's).
fn write_submit(fig_dir: &Path, parts: &[(Part, Scheme)]) -> Result<PathBuf, PaperRunError> {
    let mut script = String::from(
        "#!/bin/bash\n# Submits every Slurm array of this figure; afterwards draw it with \
         reproduce --plot-only.\nset -euo pipefail\n",
    );
    for (k, (part, _)) in parts.iter().enumerate() {
        let dir = Layout::part_dir(fig_dir, k);
        let array = if part.protocol == Protocol::Modulus {
            MODULUS_SLURM_FILE
        } else {
            SLURM_FILE
        };
        let script_path = dir.join(array);
        let absolute = std::path::absolute(&script_path).map_err(io_at(&script_path))?;
        script += &format!("sbatch {}\n", shell_quote(&absolute));
    }
    let path = fig_dir.join("submit.sh");
    write_atomic(&path, script.as_bytes()).map_err(io_at(&path))?;
    Ok(path)
}

/// What the figure's finished runs cost: the summed wall seconds of its sweep parts' finished
/// runs (each run on one core; a run two parts share counts once) and of its modulus points'
/// network core-seconds, and how many runs (a modulus point: its percolating networks) that
/// sum counts.
pub fn run_cost(
    layout: &Layout,
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
) -> Result<(f64, usize), PaperRunError> {
    // A modulus point counts its percolating networks and their core-seconds (0 in reports
    // older than the field); a report that cannot be read counts nothing here (drawing names
    // it).
    let (mut modulus_seconds, mut modulus_networks) = (0.0, 0);
    for (part, scheme) in parts
        .iter()
        .filter(|(p, _)| p.protocol == Protocol::Modulus)
    {
        for point in layout.finished_modulus_points(part, *scheme) {
            if let Ok(report) = ModulusReport::read(&point) {
                modulus_networks += report.runs.len();
                modulus_seconds += report.network_seconds;
            }
        }
    }
    let mut seen = std::collections::BTreeMap::new();
    for (k, _) in parts
        .iter()
        .enumerate()
        .filter(|(_, (p, _))| p.protocol != Protocol::Modulus)
    {
        let dir = Layout::part_dir(fig_dir, k);
        for run in Plan::read(&dir)?.runs {
            let folder = run_dir(&dir, &run);
            if is_finished(&folder) {
                let cost = Summary::read(&folder)
                    .map(|s| s.wall_seconds)
                    .unwrap_or(0.0);
                seen.insert(std::fs::canonicalize(&folder).unwrap_or(folder), cost);
            }
        }
    }
    Ok((
        modulus_seconds + seen.values().sum::<f64>(),
        modulus_networks + seen.len(),
    ))
}
