//! `springnet crosscheck`: the same networks natively and in LAMMPS with independent thermal
//! noise (`DIR/native/seed_NNNN`, `DIR/lammps/seed_NNNN`), `jobs` runs at once, then the
//! statistical comparison of the two sets with its report (report.md, comparison.csv, the
//! charts, crosscheck.json). Runs finished before with the same scene are kept, so a stopped
//! cross-check resumes by running it again.

use crate::compare::comparison::{CompareOptions, Comparison, Resolution};
use crate::compare::report::{compare_sets, quantity_label, CompareError};
use crate::figures::comparison::write_report;
use crate::figures::FigureError;
use crate::integrate::IntegratorKind;
use crate::lammps::run_folder::{run_lammps, LammpsRunError};
use crate::lammps::runner::Lammps;
use crate::network::{LatticeError, Network};
use crate::observe::files::write_atomic;
use crate::protocol::fracture::Perturbation;
use crate::rundir::{
    is_finished, run_native, run_native_perturbed, FolderError, NativeRun, NativeRunError,
    SchemeNote, StopSignal, Summary,
};
use crate::scene::{derived_noise_seed, RunConfig, SceneError};
use crate::study::Solver;
use rayon::prelude::*;
use serde::Serialize;
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Marks a native run made with a perturbed model (validation of the cross-check).
const PERTURBED_FILE: &str = "perturbed.txt";

/// A cross-check to run.
pub struct Crosscheck<'a> {
    /// The native side's validated scene (its seed is the first network's).
    pub native: RunConfig,
    /// The LAMMPS side's scene: the same one at the LAMMPS integrator and timestep
    /// ([`lammps_side`]).
    pub lammps_side: RunConfig,
    /// Networks: seeds seed, seed + 1, ..., each run once per engine.
    pub seeds: u64,
    /// The LAMMPS that runs the LAMMPS side.
    pub lammps: &'a Lammps,
    /// The native model's perturbation ([`Perturbation::NONE`]: the true model); a wrong
    /// model shows that the cross-check can fail.
    pub perturbation: Perturbation,
    /// Runs at once.
    pub jobs: usize,
    /// The comparison's error rate, margin and strain bins.
    pub options: CompareOptions,
    /// Stops the runs under way; no new one starts.
    pub stop: &'a StopSignal,
    /// Called as each run ends, for a progress bar.
    pub on_run_ended: Option<&'a (dyn Fn() + Sync)>,
    /// The cross-check's folder.
    pub out: PathBuf,
}

/// What a cross-check found.
pub struct CrosscheckOutcome {
    /// The comparison of the LAMMPS set (A) with the native set (B).
    pub comparison: Comparison,
    /// The scheme of each side.
    pub native: SchemeNote,
    pub lammps: SchemeNote,
    /// "ENGINE run of network seed S: what went wrong" of each run that failed (the others
    /// are compared).
    pub failures: Vec<String>,
    /// Runs in all (both engines).
    pub runs: usize,
}

/// A cross-check that could not be made.
#[derive(Debug, Error)]
pub enum CrosscheckError {
    /// LAMMPS has no deck for this integrator.
    #[error(
        "--lammps-integrator {0:?}: LAMMPS has decks for lammps (fix nve + fix langevin) and gjf \
         only; give --lammps-integrator lammps or gjf"
    )]
    NoDeck(IntegratorKind),
    /// The LAMMPS side's timestep does not fit the scene.
    #[error("{0}")]
    LammpsTimestep(String),
    /// Too few networks to compare.
    #[error("--seeds {0}: a statistical comparison needs at least 2 networks")]
    TooFewSeeds(u64),
    /// Stopped by a signal.
    #[error(
        "{finished} of {runs} runs finished and are kept, the ones under way say interrupted in \
         their status.json; run the same command again to finish the others and compare"
    )]
    Stopped {
        /// Runs finished.
        finished: usize,
        /// Runs in all.
        runs: usize,
    },
    /// The two sets cannot be compared.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// The report cannot be written.
    #[error(transparent)]
    Report(#[from] FigureError),
    /// A folder or file cannot be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

/// Why one run of a cross-check did not finish.
#[derive(Debug, Error)]
enum RunFailure {
    #[error(transparent)]
    Network(#[from] LatticeError),
    #[error(transparent)]
    Native(#[from] NativeRunError),
    #[error(transparent)]
    Lammps(#[from] FolderError<LammpsRunError>),
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
}

/// The LAMMPS side of the native scene `native`: the same scene at `integrator` and `dt` (both
/// default to the native side's), every time kept in tau.
pub fn lammps_side(
    native: &RunConfig,
    integrator: Option<IntegratorKind>,
    dt: Option<f64>,
) -> Result<RunConfig, CrosscheckError> {
    let integrator = integrator.unwrap_or(native.integrator);
    if !matches!(integrator, IntegratorKind::Lammps | IntegratorKind::Gjf) {
        return Err(CrosscheckError::NoDeck(integrator));
    }
    native
        .at_timestep(integrator, dt.unwrap_or(native.dt))
        .map_err(|e: SceneError| {
            CrosscheckError::LammpsTimestep(e.to_string().replace("--dt", "--lammps-dt"))
        })
}

/// The folders of a cross-check's two run sets.
struct SetFolders {
    native: PathBuf,
    lammps: PathBuf,
}

impl SetFolders {
    /// The folder of one run: `SET/seed_NNNN`.
    fn dir(&self, seed: u64, engine: Solver) -> PathBuf {
        let set = match engine {
            Solver::Native => &self.native,
            Solver::Lammps => &self.lammps,
        };
        set.join(format!("seed_{seed:04}"))
    }
}

/// Runs the cross-check: both sets, the comparison, and its report in `check.out`.
pub fn crosscheck(check: &Crosscheck) -> Result<CrosscheckOutcome, CrosscheckError> {
    if check.seeds < 2 {
        return Err(CrosscheckError::TooFewSeeds(check.seeds));
    }
    let sets = SetFolders {
        native: check.out.join("native"),
        lammps: check.out.join("lammps"),
    };
    for dir in [&sets.native, &sets.lammps] {
        std::fs::create_dir_all(dir).map_err(|source| CrosscheckError::Io {
            path: dir.clone(),
            source,
        })?;
    }
    let base = &check.native;
    let tasks: Vec<(u64, Solver)> = (0..check.seeds)
        .flat_map(|k| {
            [
                (base.seed + k, Solver::Lammps),
                (base.seed + k, Solver::Native),
            ]
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(check.jobs.max(1))
        .build()
        .map_err(|e| CrosscheckError::Io {
            path: check.out.clone(),
            source: io::Error::other(e),
        })?;
    let failures: Vec<String> = pool.install(|| {
        tasks
            .par_iter()
            .filter_map(|&(seed, engine)| {
                if check.stop.requested() {
                    return None;
                }
                let result = run_one(check, &sets, seed, engine);
                if let Some(ended) = check.on_run_ended {
                    ended();
                }
                result
                    .err()
                    .map(|e| format!("{engine:?} run of network seed {seed}: {e:#}"))
            })
            .collect()
    });
    if check.stop.requested() {
        let finished = tasks
            .iter()
            .filter(|&&(seed, engine)| is_finished(&sets.dir(seed, engine)))
            .count();
        return Err(CrosscheckError::Stopped {
            finished,
            runs: tasks.len(),
        });
    }
    let comparison = compare_sets(&sets.lammps, &sets.native, &check.options)?;
    let (native, lammps) = (SchemeNote::of(base), SchemeNote::of(&check.lammps_side));
    let lammps_name = format!("LAMMPS ({})", lammps.short());
    let native_name = format!("native ({})", native.short());
    write_report(&comparison, &lammps_name, &native_name, &check.out)?;
    let binary = LammpsBinary::of(&sets.lammps);
    write_schemes(&check.out, &native, &lammps, &binary, &comparison)?;
    Ok(CrosscheckOutcome {
        comparison,
        native,
        lammps,
        failures,
        runs: tasks.len(),
    })
}

/// The LAMMPS that ran the LAMMPS side, as its runs' summaries record it (runs kept from an
/// earlier cross-check keep the LAMMPS that made them): the distinct executables, rank counts and
/// printed versions.
#[derive(Serialize)]
struct LammpsBinary {
    /// The executables, as absolute paths ("not recorded" for runs of older versions).
    executables: Vec<String>,
    /// MPI rank counts (1: serial).
    ranks: Vec<usize>,
    /// The version lines the runs printed ("29 Sep 2021 - Update 2").
    versions: Vec<String>,
}

impl LammpsBinary {
    fn of(set: &Path) -> LammpsBinary {
        let summaries: Vec<Summary> = std::fs::read_dir(set)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|entry| Summary::read(&entry.path()).ok())
            .collect();
        fn distinct<T: Ord>(mut v: Vec<T>) -> Vec<T> {
            v.sort();
            v.dedup();
            v
        }
        LammpsBinary {
            executables: distinct(
                summaries
                    .iter()
                    .map(|s| {
                        s.lammps_executable
                            .clone()
                            .unwrap_or_else(|| "not recorded".into())
                    })
                    .collect(),
            ),
            ranks: distinct(summaries.iter().filter_map(|s| s.lammps_ranks).collect()),
            versions: distinct(
                summaries
                    .iter()
                    .filter_map(|s| s.lammps_version.clone())
                    .collect(),
            ),
        }
    }

    fn describe(&self) -> String {
        let list = |v: &[String]| {
            if v.is_empty() {
                "not recorded".to_string()
            } else {
                v.join(", ")
            }
        };
        let ranks: Vec<String> = self.ranks.iter().map(usize::to_string).collect();
        format!(
            "{} (ranks {}), version {}",
            list(&self.executables),
            list(&ranks),
            list(&self.versions)
        )
    }
}

/// crosscheck.json: each side's scheme, the LAMMPS that ran, the verdict and its resolution
/// (keys in alphabetical order).
#[derive(Serialize)]
struct Verdict<'a> {
    agree: bool,
    different_within_margin: Vec<String>,
    differing: Vec<String>,
    equivalent: bool,
    lammps: &'a SchemeNote,
    lammps_binary: &'a LammpsBinary,
    native: &'a SchemeNote,
    resolution: Vec<Resolution>,
    resolution_level: f64,
}

/// Adds the two schemes to report.md and writes crosscheck.json.
fn write_schemes(
    out: &Path,
    native: &SchemeNote,
    lammps: &SchemeNote,
    binary: &LammpsBinary,
    cmp: &Comparison,
) -> Result<(), CrosscheckError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CrosscheckError::Io { path, source }
    };
    let report = out.join("report.md");
    let mut md = std::fs::read_to_string(&report).map_err(io(&report))?;
    md += &format!(
        "## Schemes\n\n- native (B): {}\n- LAMMPS (A): {}\n- LAMMPS executable: {}\n",
        native.describe(),
        lammps.describe(),
        binary.describe()
    );
    write_atomic(&report, md.as_bytes()).map_err(io(&report))?;
    let verdict = Verdict {
        agree: cmp.agree(),
        different_within_margin: cmp.different_within_margin().map(quantity_label).collect(),
        differing: cmp.differing().map(quantity_label).collect(),
        equivalent: cmp.equivalent(),
        lammps,
        lammps_binary: binary,
        native,
        resolution: cmp.resolution(),
        resolution_level: cmp.strictest_level(),
    };
    let text = serde_json::to_string_pretty(&verdict).expect("the verdict serialises") + "\n";
    let path = out.join("crosscheck.json");
    write_atomic(&path, text.as_bytes()).map_err(io(&path))
}

/// One run into `SET/seed_NNNN`; the two engines get independent noise seeds. A run that
/// finished before (an interrupted cross-check run again) with the same scene is kept.
fn run_one(
    check: &Crosscheck,
    sets: &SetFolders,
    seed: u64,
    engine: Solver,
) -> Result<(), RunFailure> {
    let mut cfg = match engine {
        Solver::Native => check.native.clone(),
        Solver::Lammps => check.lammps_side.clone(),
    };
    cfg.seed = seed;
    cfg.noise_seed = match engine {
        Solver::Lammps => derived_noise_seed(seed),
        Solver::Native => derived_noise_seed(seed ^ 0x0005_eed0_0000_0000),
    };
    let dir = sets.dir(seed, engine);
    // A native run of a deliberately wrong model is marked, so that it is never kept for a
    // true one (its summary's scene is the true scene).
    let perturbed = matches!(engine, Solver::Native) && check.perturbation != Perturbation::NONE;
    let marker = dir.join(PERTURBED_FILE);
    let kept = !perturbed
        && !marker.exists()
        && is_finished(&dir)
        && Summary::read(&dir).is_ok_and(|s| s.scene == cfg);
    if kept {
        return Ok(());
    }
    let network = Network::triangular(cfg.size, cfg.p, seed)?;
    if perturbed {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| RunFailure::Io { path, source }
        };
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        std::fs::write(&marker, format!("{:?}\n", check.perturbation)).map_err(io(&marker))?;
    } else {
        let _ = std::fs::remove_file(&marker);
    }
    match engine {
        Solver::Lammps => {
            run_lammps(&cfg, &network, check.lammps, &dir, Some(check.stop))?;
        }
        Solver::Native => {
            let options = NativeRun {
                stop: Some(check.stop),
                ..Default::default()
            };
            if perturbed {
                run_native_perturbed(&cfg, &network, &check.perturbation, &dir, options)?;
            } else {
                run_native(&cfg, std::borrow::Cow::Borrowed(&network), &dir, options)?;
            }
        }
    }
    Ok(())
}
