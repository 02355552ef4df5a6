//! `springnet sweep`: a grid of runs in parallel (native or LAMMPS), resumable, with
//! `results.csv` and `summary.csv`; or the same plan as a Slurm job array (`--emit slurm`), one
//! of its tasks (`--task K`), and the gathering of finished runs (`--collect`).

use super::args::{ProtocolFlag, SceneArgs};
use super::{progress_bar, Failure};
use clap::Args;
use springnet::lammps::runner::Lammps;
use springnet::rundir::{is_finished, StopSignal};
use springnet::scene::ProtocolKind;
use springnet::study::sweep::run::{run_plan, run_task, SweepRun, TaskRun};
use springnet::study::sweep::{
    run_dir, slurm, write_tables, Grid, Plan, RESULTS_FILE, SUMMARY_FILE,
};
use springnet::study::Solver;
use std::path::PathBuf;

/// What `--emit` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    /// A Slurm job-array script (`DIR/sweep.slurm`) and the plan.
    Slurm,
}

/// Flags of `springnet sweep`. The scene flags give the base scene; the list flags override its
/// values with a grid (comma-separated).
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub protocol: ProtocolFlag,
    /// Lattice sizes L, e.g. 16,32 [default: the scene's].
    #[arg(long, value_delimiter = ',', value_name = "L,...")]
    pub sizes: Vec<usize>,
    /// Bond probabilities p, e.g. 0.55,0.7 [default: the scene's].
    #[arg(long, value_delimiter = ',', value_name = "P,...")]
    pub p_values: Vec<f64>,
    /// Reduced temperatures T*, e.g. 1e-6,1e-5,1e-4 [default: the scene's].
    #[arg(long, value_delimiter = ',', value_name = "T,...")]
    pub tstars: Vec<f64>,
    /// Rupture stretches lambda [default: the scene's].
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "X,...",
        conflicts_with = "unbreakable"
    )]
    pub lambdas: Vec<f64>,
    /// Networks per grid point (seeds --seed, --seed + 1, ...).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub seeds: u64,
    /// Solver.
    #[arg(long, value_enum, default_value = "native")]
    pub engine: Solver,
    /// Runs at once [default: the number of cores].
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// The LAMMPS executable [default: lmp on the PATH]; recorded in the plan, so that every
    /// task (and a Slurm array) runs the same one.
    #[arg(long, value_name = "PATH")]
    pub lmp: Option<PathBuf>,
    /// MPI ranks of each LAMMPS run (--engine lammps; mpirun beside lmp or on the PATH). A Slurm
    /// array asks for this many tasks per run.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub np: usize,
    /// Write the plan and a job script instead of running.
    #[arg(long, value_enum, conflicts_with_all = ["task", "collect"])]
    pub emit: Option<Emit>,
    /// Run task K of the plan in DIR (what each Slurm array task does).
    #[arg(long, value_name = "K", conflicts_with = "collect")]
    pub task: Option<usize>,
    /// Gather the finished runs of the plan in DIR into results.csv and summary.csv.
    #[arg(long)]
    pub collect: bool,
    /// No progress bar or messages.
    #[arg(long)]
    pub quiet: bool,
    /// The sweep folder (plan.json, runs/, results.csv, summary.csv).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The sweep folder, as a positional argument (for --emit, --task, --collect).
    #[arg(value_name = "DIR", conflicts_with = "out")]
    pub dir: Option<PathBuf>,
}

/// `springnet sweep`.
pub fn main(args: SweepArgs) -> Result<(), Failure> {
    let dir = args.dir.clone().or(args.out.clone()).ok_or_else(|| {
        Failure::input(anyhow::anyhow!("give the sweep folder: --out DIR (or DIR)"))
    })?;
    let note = |message: String| {
        if !args.quiet {
            eprintln!("{message}");
        }
    };
    if args.collect {
        let plan = Plan::read(&dir).map_err(Failure::input)?;
        let rows = write_tables(&dir, &plan).map_err(Failure::input)?;
        note(format!(
            "{} of {} runs finished; tables in {}",
            rows.len(),
            plan.runs.len(),
            dir.display()
        ));
        return Ok(());
    }
    if let Some(task) = args.task {
        let plan = Plan::read(&dir).map_err(Failure::input)?;
        let run = plan.task(task).map_err(Failure::input)?;
        let lammps = locate(&plan, &args)?;
        let stop = StopSignal::install().map_err(Failure::input)?;
        let result = run_task(&dir, &plan, task, lammps.as_ref(), &stop);
        if let Ok(TaskRun::AlreadyFinished) = result {
            note(format!("task {task} ({}) is already finished", run.name));
            return Ok(());
        }
        if stop.requested() {
            return Err(Failure::stopped(
                &stop,
                anyhow::anyhow!(
                    "task {task} ({}) stopped by {}; its status.json says interrupted; run the \
                     task again to redo it",
                    run.name,
                    stop.name()
                ),
            ));
        }
        return result.map(|_| ()).map_err(|e| {
            Failure::numerical(anyhow::Error::new(e).context(format!("task {task} ({})", run.name)))
        });
    }
    let mut plan = plan_from_flags(&args)?;
    if plan.solver == Solver::Lammps {
        // Checked now, not in the first task: the executable and mpirun must exist.
        let lammps = Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?;
        plan.use_lammps(&lammps, args.lmp.is_some());
    } else if args.np > 1 {
        return Err(Failure::input(anyhow::anyhow!(
            "--np {}: MPI ranks are for --engine lammps; native runs take --threads",
            args.np
        )));
    }
    plan.write(&dir).map_err(Failure::input)?;
    if args.emit == Some(Emit::Slurm) {
        let exe = std::env::current_exe().map_err(Failure::input)?;
        let path = slurm::write_array(&plan, &exe, &dir).map_err(Failure::input)?;
        note(format!(
            "{} tasks; submit with: sbatch {}; then: springnet sweep --collect {}",
            plan.runs.len(),
            path.display(),
            dir.display()
        ));
        return Ok(());
    }
    run_all(&dir, &plan, &args)
}

fn plan_from_flags(args: &SweepArgs) -> Result<Plan, Failure> {
    let mut scene = args
        .scene
        .with(&args.protocol)
        .scene()
        .map_err(Failure::input)?;
    // The grid's T* replace the scene's; the quasi-static protocol checks each of them (at 0).
    if scene.protocol == Some(ProtocolKind::Aqs) && !args.tstars.is_empty() {
        scene.tstar = Some(0.0);
    }
    scene.refuse_noise_seed("sweep").map_err(Failure::input)?;
    let base = scene.validate().map_err(Failure::input)?;
    let grid = Grid::around(
        &base,
        &args.sizes,
        &args.p_values,
        &args.tstars,
        &args.lambdas,
        args.seeds,
    );
    Plan::new(&base, &grid, args.engine).map_err(Failure::input)
}

fn locate(plan: &Plan, args: &SweepArgs) -> Result<Option<Lammps>, Failure> {
    match plan.solver {
        Solver::Native => Ok(None),
        Solver::Lammps => Lammps::locate(args.lmp.as_deref().or(plan.lmp.as_deref()), plan.np)
            .map(Some)
            .map_err(Failure::input),
    }
}

fn run_all(dir: &std::path::Path, plan: &Plan, args: &SweepArgs) -> Result<(), Failure> {
    let lammps = locate(plan, args)?;
    let unfinished = plan
        .runs
        .iter()
        .filter(|r| !is_finished(&run_dir(dir, r)))
        .count();
    let done_before = plan.runs.len() - unfinished;
    if done_before > 0 && !args.quiet {
        eprintln!(
            "{done_before} of {} runs already finished; running the other {unfinished}",
            plan.runs.len()
        );
    }
    let cores = springnet::study::machine::cores();
    let jobs = args.jobs.unwrap_or(cores).max(1);
    if let Some(warning) = plan.oversubscription(jobs, cores) {
        eprintln!("springnet: warning: {warning}");
    }
    // SIGINT / SIGTERM: the runs under way stop (LAMMPS with its ranks) and say interrupted,
    // no new run starts, and the tables keep every finished run; a rerun does the others.
    let stop = StopSignal::install().map_err(Failure::input)?;
    let bar = progress_bar(args.quiet, unfinished as u64, "sweep");
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let options = SweepRun {
        jobs,
        lammps: lammps.as_ref(),
        stop: &stop,
        on_run_ended: Some(&tick),
    };
    let outcome = run_plan(dir, plan, &options).map_err(Failure::input)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    for warning in &outcome.warnings {
        eprintln!("springnet: warning: {warning}");
    }
    if !args.quiet {
        eprintln!(
            "{} of {} runs finished; {RESULTS_FILE} and {SUMMARY_FILE} in {}",
            outcome.rows.len(),
            outcome.runs,
            dir.display()
        );
    }
    if outcome.stopped {
        return Err(Failure::stopped(
            &stop,
            anyhow::anyhow!(
                "stopped by {}: the runs under way say interrupted in their status.json; run the \
                 same sweep again to do the other {} runs",
                stop.name(),
                outcome.runs - outcome.rows.len()
            ),
        ));
    }
    if outcome.failures.is_empty() {
        return Ok(());
    }
    for f in &outcome.failures {
        eprintln!("springnet: failed: {f}");
    }
    Err(Failure::numerical(anyhow::anyhow!(
        "{} of {} runs failed (the others are kept; run the sweep again to retry)",
        outcome.failures.len(),
        outcome.attempted
    )))
}
