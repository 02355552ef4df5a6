//! `springnet crosscheck`: the same networks natively and in LAMMPS with independent thermal
//! noise, then the statistical comparison of the two sets (`DIR/native/`, `DIR/lammps/`).

use super::args::SceneArgs;
use super::{progress_bar, Exit, Failure};
use anyhow::Context;
use clap::Args;
use rayon::prelude::*;
use springnet::compare::report;
use springnet::compare::stats::CompareOptions;
use springnet::integrate::IntegratorKind;
use springnet::lammps::run_folder::run_lammps;
use springnet::lammps::runner::Lammps;
use springnet::network::Network;
use springnet::protocol::fracture::Perturbation;
use springnet::rundir::SchemeNote;
use springnet::rundir::{run_native, run_native_perturbed, NativeRun, StopSignal};
use springnet::scene::{derived_noise_seed, RunConfig};
use std::path::{Path, PathBuf};

/// Flags of `springnet crosscheck`.
#[derive(Args, Debug)]
pub struct CrosscheckArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Number of networks (seeds --seed, --seed + 1, ...), each run once per engine.
    #[arg(long, default_value_t = 16, value_name = "N")]
    pub seeds: u64,
    /// MPI ranks of each LAMMPS run.
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub np: usize,
    /// Runs at once [default: the number of cores].
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// The LAMMPS executable [default: lmp on the PATH].
    #[arg(long, value_name = "PATH")]
    pub lmp: Option<PathBuf>,
    /// Family-wise error rate over all tests (Holm).
    #[arg(long, default_value_t = 0.05, value_name = "A")]
    pub alpha: f64,
    /// Equivalence margin, as a fraction of each quantity's scale.
    #[arg(long, default_value_t = 0.05, value_name = "F")]
    pub margin: f64,
    /// Strain bin width.
    #[arg(long, default_value_t = 0.01, value_name = "S")]
    pub bin: f64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Integrator of the LAMMPS side: lammps (fix nve + fix langevin) or gjf (fix langevin ...
    /// gjf vhalf) [default: the native side's, --integrator or the --scheme's].
    #[arg(long, value_enum, value_name = "INTEGRATOR")]
    pub lammps_integrator: Option<IntegratorKind>,
    /// Timestep of the LAMMPS side, tau [default: the native side's]. Both sides keep the
    /// scene's times in tau (rupture checks and trace rows every --break-interval and
    /// --thermo-interval), so e.g. native `--scheme fast` against `--lammps-integrator lammps
    /// --lammps-dt 0.001` tests the fast path against the paper's LAMMPS.
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub lammps_dt: Option<f64>,
    /// Validation only: multiply the native spring constant (the stress unit stays the scene's mu).
    #[arg(long, hide = true, default_value_t = 1.0)]
    pub perturb_spring: f64,
    /// Validation only: native rupture stretch lambda instead of the scene's.
    #[arg(long, hide = true)]
    pub perturb_lambda: Option<f64>,
    /// Validation only: multiply the native damping time (0.5 = twice the friction).
    #[arg(long, hide = true, default_value_t = 1.0)]
    pub perturb_damp: f64,
    /// Validation only: native steps between rupture checks.
    #[arg(long, hide = true)]
    pub perturb_break_every: Option<u64>,
    /// Output folder: native/ and lammps/ run sets, report.md, comparison.csv, charts.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Clone, Copy, Debug)]
enum Engine {
    Native,
    Lammps,
}

/// `springnet crosscheck`.
pub fn main(args: CrosscheckArgs) -> Result<(), Failure> {
    let base = args
        .scene
        .scene()
        .map_err(Failure::input)?
        .validate()
        .map_err(Failure::input)?;
    let lammps_integrator = args.lammps_integrator.unwrap_or(base.integrator);
    if !matches!(
        lammps_integrator,
        IntegratorKind::Lammps | IntegratorKind::Gjf
    ) {
        return Err(Failure::input(anyhow::anyhow!(
            "--lammps-integrator {lammps_integrator:?}: LAMMPS has decks for lammps (fix nve + fix langevin) and gjf only; give --lammps-integrator lammps or gjf"
        )));
    }
    let lammps_dt = args.lammps_dt.unwrap_or(base.dt);
    let lammps_base = base
        .at_timestep(lammps_integrator, lammps_dt)
        .map_err(|e| {
            Failure::input(anyhow::anyhow!(
                "{}",
                e.to_string().replace("--dt", "--lammps-dt")
            ))
        })?;
    let sides = Sides {
        native: SchemeNote::of(&base),
        lammps: SchemeNote::of(&lammps_base),
    };
    if args.seeds < 2 {
        return Err(Failure::input(anyhow::anyhow!(
            "--seeds {}: a statistical comparison needs at least 2 networks",
            args.seeds
        )));
    }
    let lammps = Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?;
    let wrong = Perturbation {
        spring_factor: args.perturb_spring,
        break_stretch: args.perturb_lambda,
        damp_factor: args.perturb_damp,
        break_every: args.perturb_break_every,
    };
    let jobs = args
        .jobs
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let (native_set, lammps_set) = (args.out.join("native"), args.out.join("lammps"));
    for dir in [&native_set, &lammps_set] {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating {}", dir.display()))
            .map_err(Failure::input)?;
    }
    let tasks: Vec<(u64, Engine)> = (0..args.seeds)
        .flat_map(|k| {
            [
                (base.seed + k, Engine::Lammps),
                (base.seed + k, Engine::Native),
            ]
        })
        .collect();
    // SIGINT / SIGTERM: the runs under way stop (LAMMPS with its ranks), say interrupted in
    // their status.json, and no new run starts; a rerun keeps the finished runs.
    let signals = StopSignal::install().map_err(Failure::input)?;
    let sets = Sets {
        native: &native_set,
        lammps: &lammps_set,
    };
    let bar = progress_bar(args.quiet, tasks.len() as u64, "runs");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(Failure::input)?;
    let failures: Vec<String> = pool.install(|| {
        tasks
            .par_iter()
            .filter_map(|&(seed, engine)| {
                let side = match engine {
                    Engine::Native => &base,
                    Engine::Lammps => &lammps_base,
                };
                if signals.requested() {
                    return None;
                }
                let result = run_one(side, seed, engine, &lammps, &wrong, &sets, &signals);
                if let Some(b) = &bar {
                    b.inc(1);
                }
                result
                    .err()
                    .map(|e| format!("{engine:?} run of network seed {seed}: {e:#}"))
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if signals.requested() {
        let finished = tasks
            .iter()
            .filter(|&&(seed, engine)| springnet::rundir::is_finished(&sets.dir(seed, engine)))
            .count();
        return Err(Failure::stopped(
            &signals,
            anyhow::anyhow!(
                "stopped by {}: {finished} of {} runs finished and are kept, the ones under way say interrupted in their status.json; run the same command again to finish the others and compare",
                signals.name(),
                tasks.len()
            ),
        ));
    }
    for f in &failures {
        eprintln!("springnet: failed: {f}");
    }
    let options = CompareOptions {
        alpha: args.alpha,
        margin: args.margin,
        bin: args.bin,
    };
    let cmp = report::compare_sets(&lammps_set, &native_set, &options).map_err(Failure::input)?;
    print!("{}", report::text_table(&cmp));
    print!("{}", report::verdict_text(&cmp));
    println!(
        "native: {}\nLAMMPS: {}",
        sides.native.describe(),
        sides.lammps.describe()
    );
    let (lammps_name, native_name) = (
        format!("LAMMPS ({})", sides.lammps.short()),
        format!("native ({})", sides.native.short()),
    );
    report::write_report(&cmp, &lammps_name, &native_name, &args.out).map_err(Failure::input)?;
    sides.write(&args.out, &cmp).map_err(Failure::input)?;
    println!("report: {}", args.out.join("report.md").display());
    if !failures.is_empty() {
        return Err(Failure::input(anyhow::anyhow!(
            "{} of {} runs failed (kept the others): {}",
            failures.len(),
            tasks.len(),
            failures.join("; ")
        )));
    }
    if cmp.agree() {
        Ok(())
    } else {
        let names: Vec<String> = cmp.differing().map(report::quantity_label).collect();
        Err(Failure {
            exit: Exit::Differs,
            error: anyhow::anyhow!("native and LAMMPS differ in {}", names.join(", ")),
        })
    }
}

/// The scheme each side of a cross-check ran.
#[derive(serde::Serialize)]
struct Sides {
    native: SchemeNote,
    lammps: SchemeNote,
}

impl Sides {
    /// Adds the two schemes to report.md and writes crosscheck.json (schemes and verdict).
    fn write(&self, out: &Path, cmp: &springnet::compare::stats::Comparison) -> anyhow::Result<()> {
        let report = out.join("report.md");
        let mut md = std::fs::read_to_string(&report)
            .with_context(|| format!("reading {}", report.display()))?;
        md += &format!(
            "## Schemes\n\n- native (B): {}\n- LAMMPS (A): {}\n",
            self.native.describe(),
            self.lammps.describe()
        );
        springnet::observe::files::write_atomic(&report, md.as_bytes())?;
        let summary = serde_json::json!({
            "native": self.native,
            "lammps": self.lammps,
            "agree": cmp.agree(),
            "equivalent": cmp.equivalent(),
            "differing": cmp.differing().map(report::quantity_label).collect::<Vec<_>>(),
            "different_within_margin": cmp.different_within_margin().map(report::quantity_label).collect::<Vec<_>>(),
        });
        let text = serde_json::to_string_pretty(&summary)? + "\n";
        springnet::observe::files::write_atomic(&out.join("crosscheck.json"), text.as_bytes())?;
        Ok(())
    }
}

/// Marks a native run made with a perturbed model (validation of the cross-check).
const PERTURBED_FILE: &str = "perturbed.txt";

/// The two run sets of a cross-check.
struct Sets<'a> {
    native: &'a Path,
    lammps: &'a Path,
}

impl Sets<'_> {
    /// The folder of one run: `SET/seed_NNNN`.
    fn dir(&self, seed: u64, engine: Engine) -> PathBuf {
        let set = match engine {
            Engine::Native => self.native,
            Engine::Lammps => self.lammps,
        };
        set.join(format!("seed_{seed:04}"))
    }
}

/// One run into `SET/seed_NNNN`; the two engines get independent noise seeds. A run that
/// finished before (an interrupted cross-check run again) with the same scene is kept.
fn run_one(
    base: &RunConfig,
    seed: u64,
    engine: Engine,
    lammps: &Lammps,
    wrong: &Perturbation,
    sets: &Sets,
    signals: &StopSignal,
) -> anyhow::Result<()> {
    let mut cfg = base.clone();
    cfg.seed = seed;
    cfg.noise_seed = match engine {
        Engine::Lammps => derived_noise_seed(seed),
        Engine::Native => derived_noise_seed(seed ^ 0x0005_eed0_0000_0000),
    };
    let dir = sets.dir(seed, engine);
    // A native run of a deliberately wrong model is marked, so that it is never kept for a
    // true one (its summary's scene is the true scene).
    let perturbed = matches!(engine, Engine::Native) && *wrong != Perturbation::default();
    let marker = dir.join(PERTURBED_FILE);
    let kept = !perturbed
        && !marker.exists()
        && springnet::rundir::is_finished(&dir)
        && springnet::rundir::Summary::read(&dir).is_ok_and(|s| s.scene == cfg);
    if kept {
        return Ok(());
    }
    let network = Network::triangular(cfg.size, cfg.p, seed)?;
    if perturbed {
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        std::fs::write(&marker, format!("{wrong:?}\n"))
            .with_context(|| format!("writing {}", marker.display()))?;
    } else {
        let _ = std::fs::remove_file(&marker);
    }
    match engine {
        Engine::Lammps => run_lammps(&cfg, &network, lammps, &dir, Some(signals))?,
        Engine::Native => {
            let options = NativeRun {
                stop: Some(signals),
                ..Default::default()
            };
            if perturbed {
                run_native_perturbed(&cfg, &network, wrong, &dir, options)?
            } else {
                run_native(&cfg, std::borrow::Cow::Borrowed(&network), &dir, options)?
            }
        }
    };
    Ok(())
}
