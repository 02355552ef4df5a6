//! Parameter sweeps: a grid over (L, p, T*, lambda) x seeds laid out as a plan of independent
//! runs, each in its own run folder `DIR/runs/NAME`. A run is finished when its `status.json`
//! says so and its `summary.json` exists; everything else is (re)done, so a sweep resumes after a
//! kill by running it again, and any run can be done on its own (a Slurm array task). The tables
//! `results.csv` (one row per finished run) and `summary.csv` (mean and SEM per grid point) are
//! rebuilt from the folders and written atomically.

use crate::compare::stats::mean_sem;
use crate::observe::files::write_atomic;
use crate::rundir::{read_status, Status, Summary};
use crate::scene::{derived_noise_seed, RunConfig};
use crate::study::folder_analysis::{Analysis, ANALYSIS_FILE};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io;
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

/// Which solver runs the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SweepEngine {
    /// The native solver.
    Native,
    /// LAMMPS on the generated deck.
    Lammps,
}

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
    /// Solver.
    pub engine: SweepEngine,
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
    #[error("the grid is empty: give at least one value for each of --sizes, --p-values, --tstars, --lambdas and --seeds >= 1")]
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

fn file_error(path: &Path, e: impl std::fmt::Display) -> SweepError {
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
    /// The plan of `grid` around the validated base scene: each run gets its grid values, its
    /// seed and the noise seed derived from it. Every point is validated again.
    pub fn new(base: &RunConfig, grid: &Grid, engine: SweepEngine) -> Result<Plan, SweepError> {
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
            engine,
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

/// Whether a run folder holds a finished run.
pub fn is_finished(run_dir: &Path) -> bool {
    matches!(read_status(run_dir), Some(Status::Finished)) && run_dir.join("summary.json").exists()
}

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

/// The Slurm job-array script: one array task per run of the plan, each running
/// `springnet sweep --task $SLURM_ARRAY_TASK_ID DIR` (a finished run is skipped, so resubmitting
/// the array is safe). `exe` and `dir` should be absolute.
pub fn slurm_script(plan: &Plan, exe: &Path, dir: &Path) -> String {
    let n = plan.runs.len();
    let engine = match plan.engine {
        SweepEngine::Native => "native",
        SweepEngine::Lammps => "lammps",
    };
    format!(
        "#!/bin/bash\n\
         # springnet sweep: {n} {engine} runs as a Slurm job array (one task per run).\n\
         # Submit with: sbatch {script}\n\
         # Each task is idempotent: a finished run folder is skipped. Afterwards gather the\n\
         # tables with: {exe} sweep --collect {dir}\n\
         #SBATCH --job-name=springnet-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks={ranks}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={output}\n\
         set -euo pipefail\n\
         mkdir -p {dir}/slurm\n\
         exec {exe} sweep --quiet --task \"${{SLURM_ARRAY_TASK_ID:?run under sbatch or set SLURM_ARRAY_TASK_ID}}\" {dir}\n",
        script = dir.join(SLURM_FILE).display(),
        exe = shell_quote(exe),
        dir = shell_quote(dir),
        output = sbatch_output(&dir.join("slurm"), "task_%a.out"),
        last = n.saturating_sub(1),
        // A LAMMPS run under mpirun takes one Slurm task per rank.
        ranks = if plan.engine == SweepEngine::Lammps { plan.np.max(1) } else { 1 },
    )
}

/// The `#SBATCH --output` value for files `pattern` (a Slurm filename pattern such as
/// `task_%a.out`) in folder `dir`: a `%` in the folder's name is doubled so that Slurm takes it
/// literally, and a name with spaces or other shell characters is double-quoted, the only quoting
/// Slurm reads on `#SBATCH` lines.
pub fn sbatch_output(dir: &Path, pattern: &str) -> String {
    let s = format!("{}/{pattern}", dir.display().to_string().replace('%', "%%"));
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+=%".contains(c))
    {
        s
    } else {
        format!("\"{s}\"")
    }
}

/// `p` as one shell word.
pub fn shell_quote(p: &Path) -> String {
    let s = p.display().to_string();
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+=".contains(c))
    {
        s
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn base() -> RunConfig {
        Scene::default_scene().validate().unwrap()
    }

    #[test]
    fn sbatch_output_quotes_spaces_and_keeps_only_the_pattern_percent() {
        assert_eq!(
            sbatch_output(Path::new("/a/b"), "task_%a.out"),
            "/a/b/task_%a.out"
        );
        assert_eq!(
            sbatch_output(Path::new("/my runs/50%"), "task_%a.out"),
            "\"/my runs/50%%/task_%a.out\""
        );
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
        let plan = Plan::new(&base(), &grid, SweepEngine::Native).unwrap();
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
            Plan::new(&base(), &empty, SweepEngine::Native),
            Err(SweepError::EmptyGrid)
        ));
        let odd = Grid {
            sizes: vec![7],
            ..grid
        };
        assert!(matches!(
            Plan::new(&base(), &odd, SweepEngine::Native),
            Err(SweepError::BadPoint { .. })
        ));
    }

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
