//! Parameter sweeps: a grid over (L, p, T*, lambda) x seeds laid out as a plan of independent
//! runs, each in its own run folder `DIR/runs/NAME`. A run is finished when its `status.json`
//! says so and its `summary.json` exists; everything else is (re)done, so a sweep resumes after a
//! kill by running it again, and any run can be done on its own (a Slurm array task). The tables
//! `results.csv` (one row per finished run) and `summary.csv` (mean and SEM per grid point) are
//! rebuilt from the folders and written atomically ([`tables`]). [`run`] runs a plan on this
//! machine, [`slurm`] writes it as a Slurm job array.

pub mod run;
pub mod slurm;
pub mod tables;

pub use tables::{write_tables, PointRow, ResultRow};

use crate::observe::files::write_atomic;
use crate::scene::{derived_noise_seed, RunConfig};
use crate::study::Solver;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The plan file inside a sweep folder.
pub const PLAN_FILE: &str = "plan.json";
/// One row per finished run.
pub const RESULTS_FILE: &str = "results.csv";
/// Mean and SEM per grid point.
pub const SUMMARY_FILE: &str = "summary.csv";
/// The Slurm job-array script.
pub const SLURM_FILE: &str = "sweep.slurm";

/// The grid: every combination of the lists, each with `seeds` networks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Lattice sizes L.
    pub sizes: Vec<usize>,
    /// Bond probabilities p.
    pub p: Vec<f64>,
    /// Reduced temperatures T*.
    pub tstar: Vec<f64>,
    /// Rupture stretches lambda (`None`: unbreakable).
    pub lambda: Vec<Option<f64>>,
    /// Networks per grid point: seeds first_seed, first_seed + 1, ...
    pub seeds: u64,
    /// The first network seed.
    pub first_seed: u64,
}

impl Grid {
    /// The grid around `base`: each list that is empty takes the base scene's one value
    /// (`lambdas` empty: the base's rupture stretch, or unbreakable), with `seeds` networks
    /// from the base's seed.
    pub fn around(
        base: &RunConfig,
        sizes: &[usize],
        p: &[f64],
        tstar: &[f64],
        lambdas: &[f64],
        seeds: u64,
    ) -> Grid {
        let or_base = |v: &[f64], b: f64| if v.is_empty() { vec![b] } else { v.to_vec() };
        Grid {
            sizes: if sizes.is_empty() {
                vec![base.size]
            } else {
                sizes.to_vec()
            },
            p: or_base(p, base.p),
            tstar: or_base(tstar, base.tstar),
            lambda: if lambdas.is_empty() {
                vec![base.break_stretch]
            } else {
                lambdas.iter().map(|&l| Some(l)).collect()
            },
            seeds,
            first_seed: base.seed,
        }
    }
}

/// One run of the plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    /// Folder name under `runs/`.
    pub name: String,
    /// Its full scene.
    pub scene: RunConfig,
}

/// `plan.json`: everything a task needs to run one entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The solver of its runs ("engine" in plan.json).
    #[serde(rename = "engine")]
    pub solver: Solver,
    /// The grid it was made from.
    pub grid: Grid,
    /// The runs, in task order.
    pub runs: Vec<PlannedRun>,
    /// The LAMMPS executable of a LAMMPS sweep, as given when the plan was made (absolute;
    /// `None`: `lmp` on the PATH of whoever runs a task).
    #[serde(default)]
    pub lmp: Option<PathBuf>,
    /// MPI ranks of each LAMMPS run (1: serial `lmp`).
    #[serde(default = "one_rank")]
    pub np: usize,
}

fn one_rank() -> usize {
    1
}

/// Sweep errors.
#[derive(Debug, Error)]
pub enum SweepError {
    #[error(
        "the grid is empty: give at least one value for each of --sizes, --p-values, \
        --tstars, --lambdas and --seeds >= 1"
    )]
    EmptyGrid,
    #[error("{file}: {message}")]
    File { file: String, message: String },
    #[error("task {task} is out of range: the plan has {runs} runs (tasks 0..{runs})")]
    NoSuchTask { task: usize, runs: usize },
    #[error("grid point L = {size}, p = {p}, T* = {tstar}, lambda = {lambda:?}: {message}")]
    BadPoint {
        size: usize,
        p: f64,
        tstar: f64,
        lambda: Option<f64>,
        message: String,
    },
}

pub(crate) fn file_error(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::File {
        file: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Folder name of a run: its grid point and seed.
pub fn run_name(cfg: &RunConfig) -> String {
    let lambda = cfg
        .break_stretch
        .map_or("unbreakable".to_string(), |l| format!("lam{l}"));
    format!(
        "L{}_p{}_T{:e}_{}_s{:04}",
        cfg.size, cfg.p, cfg.tstar, lambda, cfg.seed
    )
}

impl Plan {
    /// Runs the plan on `lammps`: its MPI ranks, and its executable when one was given
    /// explicitly (`explicit_lmp`; otherwise each task takes lmp from its PATH).
    pub fn use_lammps(&mut self, lammps: &crate::lammps::runner::Lammps, explicit_lmp: bool) {
        self.lmp = explicit_lmp.then(|| lammps.lmp.clone());
        self.np = lammps.np;
    }

    /// The warning when `jobs` runs at once, each on its threads (native) or MPI ranks
    /// (LAMMPS), need more than `cores`: they share cores and each run slows down.
    pub fn oversubscription(&self, jobs: usize, cores: usize) -> Option<String> {
        let per_run = self.runs.first().map_or(1, |r| {
            if self.solver == Solver::Lammps {
                self.np
            } else {
                r.scene.threads
            }
        });
        (jobs * per_run > cores).then(|| {
            format!(
                "--jobs {jobs} runs of {per_run} thread(s) or rank(s) each on {cores} cores: they \
                 will share cores and each run slows down; --jobs {} fits",
                (cores / per_run).max(1)
            )
        })
    }

    /// The plan of `grid` around the validated base scene: each run gets its grid values, its
    /// seed and the noise seed derived from it. Every point is validated again.
    pub fn new(base: &RunConfig, grid: &Grid, solver: Solver) -> Result<Plan, SweepError> {
        if grid.sizes.is_empty()
            || grid.p.is_empty()
            || grid.tstar.is_empty()
            || grid.lambda.is_empty()
            || grid.seeds == 0
        {
            return Err(SweepError::EmptyGrid);
        }
        let mut runs = Vec::new();
        for &size in &grid.sizes {
            for &p in &grid.p {
                for &tstar in &grid.tstar {
                    for &lambda in &grid.lambda {
                        let bad = |message: String| SweepError::BadPoint {
                            size,
                            p,
                            tstar,
                            lambda,
                            message,
                        };
                        if size < 4 || size % 2 != 0 {
                            return Err(bad("L must be even and at least 4".into()));
                        }
                        let in_range =
                            (0.0..=1.0).contains(&p) && tstar >= 0.0 && tstar.is_finite();
                        if !in_range || lambda.is_some_and(|l| l.is_nan() || l <= 0.0) {
                            return Err(bad(
                                "p in [0, 1], T* >= 0 and lambda > 0 are required".into()
                            ));
                        }
                        if base.aqs.is_some() && tstar != 0.0 {
                            return Err(bad(
                                "the quasi-static protocol (--protocol aqs) is athermal: give \
                                 --tstars 0"
                                    .into(),
                            ));
                        }
                        for k in 0..grid.seeds {
                            let mut scene = base.clone();
                            scene.size = size;
                            scene.p = p;
                            scene.tstar = tstar;
                            scene.break_stretch = lambda;
                            scene.seed = grid.first_seed + k;
                            scene.noise_seed = derived_noise_seed(scene.seed);
                            runs.push(PlannedRun {
                                name: run_name(&scene),
                                scene,
                            });
                        }
                    }
                }
            }
        }
        Ok(Plan {
            solver,
            grid: grid.clone(),
            runs,
            lmp: None,
            np: 1,
        })
    }

    /// Reads `DIR/plan.json`.
    pub fn read(dir: &Path) -> Result<Plan, SweepError> {
        let path = dir.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| file_error(&path, format!("{e}; is this a sweep folder?")))?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| file_error(&path, e))?;
        // An edited plan is checked as a new one would be: no empty grid, no run whose scene
        // would divide by zero.
        let g = &plan.grid;
        if g.sizes.is_empty()
            || g.p.is_empty()
            || g.tstar.is_empty()
            || g.lambda.is_empty()
            || g.seeds == 0
            || plan.runs.is_empty()
        {
            return Err(file_error(&path, SweepError::EmptyGrid));
        }
        for run in &plan.runs {
            run.scene
                .check()
                .map_err(|e| file_error(&path, format!("run {}: {e}", run.name)))?;
        }
        Ok(plan)
    }

    /// Writes `DIR/plan.json` atomically (creating DIR and DIR/runs).
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        std::fs::create_dir_all(dir.join("runs")).map_err(|e| file_error(dir, e))?;
        let text = serde_json::to_string_pretty(self).expect("plan serialises") + "\n";
        write_atomic(&dir.join(PLAN_FILE), text.as_bytes())
            .map_err(|e| file_error(&dir.join(PLAN_FILE), e))
    }

    /// The run of task `task`.
    pub fn task(&self, task: usize) -> Result<&PlannedRun, SweepError> {
        self.runs.get(task).ok_or(SweepError::NoSuchTask {
            task,
            runs: self.runs.len(),
        })
    }
}

/// The folder of a planned run.
pub fn run_dir(dir: &Path, run: &PlannedRun) -> PathBuf {
    dir.join("runs").join(&run.name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn base() -> RunConfig {
        Scene::default_scene().validate().unwrap()
    }

    #[test]
    fn plan_covers_the_grid_with_unique_names() {
        let grid = Grid {
            sizes: vec![8, 16],
            p: vec![0.6, 0.7],
            tstar: vec![0.0, 1e-5],
            lambda: vec![Some(0.03), None],
            seeds: 3,
            first_seed: 5,
        };
        let plan = Plan::new(&base(), &grid, Solver::Native).unwrap();
        assert_eq!(plan.runs.len(), 2 * 2 * 2 * 2 * 3);
        let names: std::collections::HashSet<_> =
            plan.runs.iter().map(|r| r.name.clone()).collect();
        assert_eq!(names.len(), plan.runs.len());
        assert_eq!(plan.runs[0].scene.seed, 5);
        assert_eq!(plan.runs[0].name, "L8_p0.6_T0e0_lam0.03_s0005");
        let empty = Grid {
            seeds: 0,
            ..grid.clone()
        };
        assert!(matches!(
            Plan::new(&base(), &empty, Solver::Native),
            Err(SweepError::EmptyGrid)
        ));
        let odd = Grid {
            sizes: vec![7],
            ..grid
        };
        assert!(matches!(
            Plan::new(&base(), &odd, Solver::Native),
            Err(SweepError::BadPoint { .. })
        ));
    }
}
