//! `springnet sweep`: a grid of runs in parallel (native or LAMMPS), resumable, with
//! `results.csv` and `summary.csv`; or the same plan as a Slurm job array (`--emit slurm`), one
//! of its tasks (`--task K`), and the gathering of finished runs (`--collect`).

use super::args::SceneArgs;
use super::lammps::run_lammps_until;
use super::signals::Signals;
use super::{progress_bar, Failure};
use anyhow::Context;
use clap::Args;
use rayon::prelude::*;
use springnet::lammps::runner::Lammps;
use springnet::network::Network;
use springnet::observe::descriptors::{sample_steps, DescriptorSampler};
use springnet::observe::tap::Tap;
use springnet::protocol::fracture;
use springnet::rundir::{self, FolderSink, Status};
use springnet::study::folder_analysis::{
    analyze_folder, write_csv_atomic, AnalyzeOptions, DESCRIPTORS_FILE,
};
use springnet::study::sweep::{
    is_finished, run_dir, slurm_script, write_tables, Grid, Plan, PlannedRun, SweepEngine,
    SLURM_FILE,
};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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
    pub engine: SweepEngine,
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
    if args.collect {
        let plan = Plan::read(&dir).map_err(Failure::input)?;
        let rows = write_tables(&dir, &plan).map_err(Failure::input)?;
        say(
            args.quiet,
            &format!(
                "{} of {} runs finished; tables in {}",
                rows.len(),
                plan.runs.len(),
                dir.display()
            ),
        );
        return Ok(());
    }
    if let Some(task) = args.task {
        let plan = Plan::read(&dir).map_err(Failure::input)?;
        let run = plan.task(task).map_err(Failure::input)?;
        let lammps = locate(&plan, &args)?;
        if is_finished(&run_dir(&dir, run)) {
            say(
                args.quiet,
                &format!("task {task} ({}) is already finished", run.name),
            );
            return Ok(());
        }
        let signals = Signals::install().map_err(Failure::input)?;
        let result = run_one(&dir, &plan, run, lammps.as_ref(), &signals);
        if stopped(&signals) {
            return Err(Failure { exit: signals.exit(), error: anyhow::anyhow!("task {task} ({}) stopped by {}; its status.json says interrupted; run the task again to redo it", run.name, signals.name()) });
        }
        return result
            .map_err(|e| Failure::numerical(e.context(format!("task {task} ({})", run.name))));
    }
    let mut plan = plan_from_flags(&args)?;
    if plan.engine == SweepEngine::Lammps {
        // Checked now, not in the first task: the executable and mpirun must exist.
        let lammps = Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?;
        plan.lmp = args.lmp.is_some().then_some(lammps.lmp);
        plan.np = lammps.np;
    } else if args.np > 1 {
        return Err(Failure::input(anyhow::anyhow!(
            "--np {}: MPI ranks are for --engine lammps; native runs take --threads",
            args.np
        )));
    }
    plan.write(&dir).map_err(Failure::input)?;
    if args.emit == Some(Emit::Slurm) {
        let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let exe = std::env::current_exe().map_err(Failure::input)?;
        let script = slurm_script(&plan, &absolute(&exe), &absolute(&dir));
        // Slurm opens each task's --output file before the script runs: its folder must exist
        // when the array is submitted, not only once a task's own mkdir has run.
        let logs = dir.join("slurm");
        std::fs::create_dir_all(&logs)
            .with_context(|| format!("creating {}", logs.display()))
            .map_err(Failure::input)?;
        let path = dir.join(SLURM_FILE);
        springnet::observe::files::write_atomic(&path, script.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
            .map_err(Failure::input)?;
        set_executable(&path);
        say(
            args.quiet,
            &format!(
                "{} tasks; submit with: sbatch {}; then: springnet sweep --collect {}",
                plan.runs.len(),
                path.display(),
                dir.display()
            ),
        );
        return Ok(());
    }
    run_all(&dir, &plan, &args)
}

fn say(quiet: bool, message: &str) {
    if !quiet {
        eprintln!("{message}");
    }
}

#[cfg(unix)]
fn set_executable(path: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755));
}

#[cfg(not(unix))]
fn set_executable(_path: &Path) {}

fn plan_from_flags(args: &SweepArgs) -> Result<Plan, Failure> {
    let base = args
        .scene
        .scene()
        .map_err(Failure::input)?
        .validate()
        .map_err(Failure::input)?;
    let or_base = |v: &Vec<f64>, b: f64| if v.is_empty() { vec![b] } else { v.clone() };
    let grid = Grid {
        sizes: if args.sizes.is_empty() {
            vec![base.size]
        } else {
            args.sizes.clone()
        },
        p: or_base(&args.p_values, base.p),
        tstar: or_base(&args.tstars, base.tstar),
        lambda: if args.lambdas.is_empty() {
            vec![base.break_stretch]
        } else {
            args.lambdas.iter().map(|&l| Some(l)).collect()
        },
        seeds: args.seeds,
        first_seed: base.seed,
    };
    Plan::new(&base, &grid, args.engine).map_err(Failure::input)
}

fn locate(plan: &Plan, args: &SweepArgs) -> Result<Option<Lammps>, Failure> {
    match plan.engine {
        SweepEngine::Native => Ok(None),
        SweepEngine::Lammps => Lammps::locate(args.lmp.as_deref().or(plan.lmp.as_deref()), plan.np)
            .map(Some)
            .map_err(Failure::input),
    }
}

fn run_all(dir: &Path, plan: &Plan, args: &SweepArgs) -> Result<(), Failure> {
    let lammps = locate(plan, args)?;
    let todo: Vec<&PlannedRun> = plan
        .runs
        .iter()
        .filter(|r| !is_finished(&run_dir(dir, r)))
        .collect();
    let done_before = plan.runs.len() - todo.len();
    if done_before > 0 {
        say(
            args.quiet,
            &format!(
                "{done_before} of {} runs already finished; running the other {}",
                plan.runs.len(),
                todo.len()
            ),
        );
    }
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let jobs = args.jobs.unwrap_or(cores).max(1);
    let per_run = plan.runs.first().map_or(1, |r| {
        if plan.engine == SweepEngine::Lammps {
            plan.np
        } else {
            r.scene.threads
        }
    });
    if jobs * per_run > cores {
        eprintln!("springnet: warning: --jobs {jobs} runs of {per_run} thread(s) or rank(s) each on {cores} cores: they will share cores and each run slows down; --jobs {} fits", (cores / per_run).max(1));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(Failure::input)?;
    // SIGINT / SIGTERM: the runs under way stop (LAMMPS with its ranks) and say interrupted,
    // no new run starts, and the tables keep every finished run; a rerun does the others.
    let signals = Signals::install().map_err(Failure::input)?;
    let bar = progress_bar(args.quiet, todo.len() as u64, "sweep");
    // One writer of the tables at a time; each finished run is in them at once.
    let tables = Mutex::new(());
    let failures: Vec<String> = pool.install(|| {
        todo.par_iter()
            .filter_map(|run| {
                if stopped(&signals) {
                    return None;
                }
                let result = run_one(dir, plan, run, lammps.as_ref(), &signals);
                {
                    let _guard = tables.lock().unwrap_or_else(|e| e.into_inner());
                    if let Err(e) = write_tables(dir, plan) {
                        eprintln!("springnet: warning: {e}");
                    }
                }
                if let Some(b) = &bar {
                    b.inc(1);
                }
                result.err().map(|e| format!("{}: {e:#}", run.name))
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let rows = write_tables(dir, plan).map_err(Failure::input)?;
    say(
        args.quiet,
        &format!(
            "{} of {} runs finished; {} and {} in {}",
            rows.len(),
            plan.runs.len(),
            springnet::study::sweep::RESULTS_FILE,
            springnet::study::sweep::SUMMARY_FILE,
            dir.display()
        ),
    );
    if stopped(&signals) {
        return Err(Failure {
            exit: signals.exit(),
            error: anyhow::anyhow!("stopped by {}: the runs under way say interrupted in their status.json; run the same sweep again to do the other {} runs", signals.name(), plan.runs.len() - rows.len()),
        });
    }
    if failures.is_empty() {
        Ok(())
    } else {
        for f in &failures {
            eprintln!("springnet: failed: {f}");
        }
        Err(Failure::numerical(anyhow::anyhow!(
            "{} of {} runs failed (the others are kept; run the sweep again to retry)",
            failures.len(),
            todo.len()
        )))
    }
}

fn stopped(signals: &Signals) -> bool {
    signals.stop().load(std::sync::atomic::Ordering::Relaxed)
}

/// One planned run into its folder, then its analysis.json; stops early when `signals` asks.
fn run_one(
    dir: &Path,
    plan: &Plan,
    run: &PlannedRun,
    lammps: Option<&Lammps>,
    signals: &Signals,
) -> anyhow::Result<()> {
    let cfg = &run.scene;
    let out = run_dir(dir, run);
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed)?;
    match (plan.engine, lammps) {
        (SweepEngine::Lammps, Some(lammps)) => {
            run_lammps_until(cfg, &network, lammps, &out, Some(signals)).map_err(|f| f.error)?;
            analyze_folder(&out, Some(&network), None, &AnalyzeOptions::default())?;
        }
        _ => run_native_with_descriptors(cfg, &network, &out, signals)?,
    }
    Ok(())
}

/// A native run that also samples the kurtosis and non-affinity series (every 1 % of strain;
/// rest positions averaged over the equilibration), so the folder gets descriptors.csv and
/// analysis.json before it is marked finished.
fn run_native_with_descriptors(
    cfg: &springnet::scene::RunConfig,
    network: &Network,
    out: &Path,
    signals: &Signals,
) -> anyhow::Result<()> {
    let mut folder =
        FolderSink::create(out).with_context(|| format!("creating {}", out.display()))?;
    rundir::write_status(out, &Status::Running)?;
    let every = sample_steps(0.01, cfg.strain_rate, cfg.dt, cfg.thermo);
    let (result, series) = {
        let mut tap = Tap::new(&mut folder, DescriptorSampler::new(cfg.thermo, every));
        let result = fracture::run_perturbed(
            cfg,
            network,
            &fracture::Perturbation::default(),
            signals.control(None),
            &mut tap,
        );
        (result, tap.observer.series.rows)
    };
    let any_broken = folder.rows.last().is_some_and(|r| r.broken > 0);
    folder.finish(any_broken)?;
    let outcome = match result {
        Ok(o) => o,
        Err(e @ fracture::RunError::Interrupted { .. }) => {
            // The sweep starts this run over when run again (its descriptor series are not in
            // the checkpoint).
            let _ = std::fs::remove_file(out.join(rundir::CHECKPOINT_FILE));
            let _ = rundir::write_status(
                out,
                &Status::Interrupted {
                    reason: format!("stopped by {}", signals.name()),
                    resume: "run the sweep again (this run starts over)".into(),
                },
            );
            return Err(e.into());
        }
        Err(e) => {
            let _ = rundir::write_status(
                out,
                &Status::Failed {
                    reason: e.to_string(),
                },
            );
            return Err(e.into());
        }
    };
    let summary = rundir::summarise(
        "native",
        cfg,
        outcome.n_nodes,
        outcome.n_bonds,
        &folder.rows,
        outcome.failure_strain,
        outcome.wall_seconds,
        outcome.steps,
    );
    rundir::write_summary(out, &summary)?;
    write_csv_atomic(&out.join(DESCRIPTORS_FILE), &series)?;
    analyze_folder(out, Some(network), None, &AnalyzeOptions::default())?;
    rundir::write_status(out, &Status::Finished)?;
    Ok(())
}
