//! `springnet.compare`, `springnet.crosscheck`, `springnet.sweep`, `springnet.load_sweep` and
//! what they return: the statistical comparison of two sets of run folders, the same networks
//! natively and in LAMMPS compared, and a grid of runs with its tables.

use crate::errors::{bad_input, failed, NumericalError};
use crate::interrupt::{abandonable, interruptible};
use crate::run::load_run;
use crate::scene::Scene;
use crate::tables::{read_table, Numbers};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use serde::Deserialize;
use springnet::compare::comparison::{CompareOptions, Comparison as CoreComparison};
use springnet::compare::report::compare_sets;
use springnet::compare::report::{quantity_label, verdict_text};
use springnet::integrate::IntegratorKind;
use springnet::lammps::runner::Lammps;
use springnet::protocol::fracture::Perturbation;
use springnet::rundir::{is_finished, StopSignal};
use springnet::study::sweep::run::{run_plan, SweepRun};
use springnet::study::sweep::{run_dir, Grid, Plan, RESULTS_FILE, SUMMARY_FILE};
use springnet::study::Solver;
use springnet::workflow::compare::{default_report_dir, report_comparison};
use springnet::workflow::crosscheck::{
    crosscheck as core_crosscheck, lammps_side, Crosscheck, CrosscheckError,
};
use std::path::{Path, PathBuf};

/// A statistical comparison of two sets of runs (set A the reference: differences are B - A).
#[pyclass(module = "springnet", frozen, get_all)]
pub struct Comparison {
    /// True when no quantity differs after the Holm correction.
    pub agree: bool,
    /// The verdict, as the command line prints it.
    pub verdict: String,
    /// The quantities that differ.
    pub differing: Vec<String>,
    /// comparison.csv as {column: array or list of str}: every quantity tested, its means,
    /// difference, confidence interval, p-value and verdict.
    pub table: Py<PyAny>,
    /// The report (report.md).
    pub report: String,
    /// The report's folder (report.md, comparison.csv, the SVG charts).
    pub out: String,
}

#[pymethods]
impl Comparison {
    fn __repr__(&self) -> String {
        format!(
            "springnet.Comparison(agree={}, report={:?})",
            if self.agree { "True" } else { "False" },
            self.report
        )
    }
    fn __bool__(&self) -> bool {
        self.agree
    }
}

fn comparison(py: Python<'_>, cmp: &CoreComparison, out: &Path) -> PyResult<Comparison> {
    Ok(Comparison {
        agree: cmp.agree(),
        verdict: verdict_text(cmp).trim_end().to_string(),
        differing: cmp.differing().map(quantity_label).collect(),
        table: read_table(py, &out.join("comparison.csv"), Numbers::Typed)?
            .into_any()
            .unbind(),
        report: out.join("report.md").display().to_string(),
        out: out.display().to_string(),
    })
}

fn options(alpha: f64, margin: f64, bin: f64) -> CompareOptions {
    CompareOptions {
        alpha,
        margin,
        bin,
        resolve: None,
    }
}

/// Compares two folders of run folders statistically (as `springnet compare SET_A SET_B`):
/// set_a is the reference (differences are set_b - set_a); runs are paired by network seed
/// when both sets hold the same seeds. out: the report's
/// folder (default compare-A-vs-B beside set_a). alpha: family-wise error rate over all tests
/// (Holm). margin: equivalence margin, a fraction of each quantity's scale. bin: strain bin
/// width of the stress curve.
#[pyfunction]
#[pyo3(signature = (set_a, set_b, out=None, alpha=0.05, margin=0.05, bin=0.01))]
pub fn compare(
    py: Python<'_>,
    set_a: PathBuf,
    set_b: PathBuf,
    out: Option<PathBuf>,
    alpha: f64,
    margin: f64,
    bin: f64,
) -> PyResult<Comparison> {
    let out = out.unwrap_or_else(|| default_report_dir(&set_a, &set_b));
    let options = options(alpha, margin, bin);
    // Reading the sets can take a while; Ctrl-C drops what was read, before anything is
    // written.
    let (a, b) = (set_a.clone(), set_b.clone());
    let cmp = abandonable(py, move || compare_sets(&a, &b, &options))?.map_err(bad_input)?;
    py.detach(|| report_comparison(&cmp, &set_a, &set_b, &out))
        .map_err(bad_input)?;
    comparison(py, &cmp, &out)
}

fn integrator(name: Option<String>) -> PyResult<Option<IntegratorKind>> {
    name.map(|n| {
        IntegratorKind::deserialize(toml::Value::String(n.clone())).map_err(|_| {
            bad_input(anyhow::anyhow!(
                "lammps_integrator {n:?}: give \"lammps\" or \"gjf\""
            ))
        })
    })
    .transpose()
}

/// The same networks natively and in LAMMPS (independent noise), compared statistically (as
/// `springnet crosscheck`): `seeds` networks (at least 2) from the scene's seed, each run once
/// per engine, into `out` (native/, lammps/, report.md). lmp, np: the LAMMPS executable and its
/// MPI ranks. jobs: runs at once (default: the cores). lammps_integrator ("lammps" or "gjf")
/// and lammps_dt (tau): the LAMMPS side's scheme (default the scene's). alpha, margin, bin: as for compare. Finished runs in
/// `out` are kept and reused; Ctrl-C stops the runs under way and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (scene, seeds, out, lmp=None, np=1, jobs=None, alpha=0.05, margin=0.05, bin=0.01, lammps_integrator=None, lammps_dt=None))]
#[allow(clippy::too_many_arguments)]
pub fn crosscheck(
    py: Python<'_>,
    scene: &Scene,
    seeds: u64,
    out: PathBuf,
    lmp: Option<PathBuf>,
    np: usize,
    jobs: Option<usize>,
    alpha: f64,
    margin: f64,
    bin: f64,
    lammps_integrator: Option<String>,
    lammps_dt: Option<f64>,
) -> PyResult<Comparison> {
    scene
        .inner
        .refuse_noise_seed("crosscheck")
        .and_then(|()| scene.inner.refuse_quasistatic("crosscheck"))
        .map_err(bad_input)?;
    let native = scene.validated()?;
    let lammps_scene =
        lammps_side(&native, integrator(lammps_integrator)?, lammps_dt).map_err(bad_input)?;
    if seeds < 2 {
        return Err(bad_input(CrosscheckError::TooFewSeeds(seeds)));
    }
    let lammps = Lammps::locate(lmp.as_deref(), np).map_err(bad_input)?;
    let stop = StopSignal::new();
    let result = interruptible(py, &stop, || {
        let check = Crosscheck {
            native,
            lammps_side: lammps_scene,
            seeds,
            lammps: &lammps,
            perturbation: Perturbation::NONE,
            jobs: jobs.unwrap_or_else(cores).max(1),
            options: options(alpha, margin, bin),
            stop: &stop,
            on_run_ended: None,
            out: out.clone(),
        };
        core_crosscheck(&check)
    })?;
    let outcome = match result {
        Ok(outcome) => outcome,
        Err(e @ CrosscheckError::Stopped { .. }) => {
            return Err(PyKeyboardInterrupt::new_err(e.to_string()))
        }
        Err(e) => return Err(bad_input(e)),
    };
    if !outcome.failures.is_empty() {
        return Err(failed(anyhow::anyhow!(
            "{} of {} runs failed (kept the others): {}",
            outcome.failures.len(),
            outcome.runs,
            outcome.failures.join("; ")
        )));
    }
    comparison(py, &outcome.comparison, &out)
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A sweep: its tables and its finished runs.
#[pyclass(module = "springnet", frozen, get_all)]
pub struct Sweep {
    /// summary.csv: one row per grid point (means and standard errors over its networks).
    pub table: Py<PyAny>,
    /// results.csv: one row per finished run.
    pub results: Py<PyAny>,
    /// The finished runs, in the plan's order.
    pub runs: Vec<Py<crate::run::Run>>,
    /// The sweep folder.
    pub out: String,
}

/// Runs a grid of scenes (as `springnet sweep`) into `out` and returns its summary table
/// (summary.csv as {column: array or list of str}). Every combination of sizes (L), p, tstar
/// (T*) and lambda_ (rupture stretch, l0), each with `seeds` networks from the scene's seed; a
/// list left None takes the scene's one value. engine: "native" or "lammps" (lmp, np). jobs:
/// runs at once (default: the cores). Resumable: finished runs in `out` are kept. Ctrl-C stops
/// the runs under way and raises KeyboardInterrupt; runs that fail raise NumericalError after
/// the tables of the others are written.
#[pyfunction]
#[pyo3(signature = (scene, out, sizes=None, p=None, tstar=None, lambda_=None, seeds=1, engine="native", jobs=None, lmp=None, np=1))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    scene: &Scene,
    out: PathBuf,
    sizes: Option<Vec<usize>>,
    p: Option<Vec<f64>>,
    tstar: Option<Vec<f64>>,
    lambda_: Option<Vec<f64>>,
    seeds: u64,
    engine: &str,
    jobs: Option<usize>,
    lmp: Option<PathBuf>,
    np: usize,
) -> PyResult<Py<PyAny>> {
    scene.inner.refuse_noise_seed("sweep").map_err(bad_input)?;
    let base = scene.validated()?;
    let solver = solver_of(engine)?;
    let grid = Grid::around(
        &base,
        &sizes.unwrap_or_default(),
        &p.unwrap_or_default(),
        &tstar.unwrap_or_default(),
        &lambda_.unwrap_or_default(),
        seeds,
    );
    let mut plan = Plan::new(&base, &grid, solver).map_err(bad_input)?;
    let lammps = match solver {
        Solver::Lammps => {
            let lammps = Lammps::locate(lmp.as_deref(), np).map_err(bad_input)?;
            plan.use_lammps(&lammps, lmp.is_some());
            Some(lammps)
        }
        Solver::Native if np > 1 => {
            return Err(bad_input(anyhow::anyhow!(
                "np {np}: MPI ranks are for engine=\"lammps\"; native runs take the scene's threads"
            )))
        }
        Solver::Native => None,
    };
    plan.write(&out).map_err(bad_input)?;
    let stop = StopSignal::new();
    let outcome = interruptible(py, &stop, || {
        let options = SweepRun {
            jobs: jobs.unwrap_or_else(cores).max(1),
            lammps: lammps.as_ref(),
            stop: &stop,
            on_run_ended: None,
        };
        run_plan(&out, &plan, &options)
    })?
    .map_err(bad_input)?;
    for warning in &outcome.warnings {
        crate::run::warn(py, warning)?;
    }
    if outcome.stopped {
        return Err(PyKeyboardInterrupt::new_err(
            "stopped: the runs under way say interrupted; run the same sweep again to do the others",
        ));
    }
    if !outcome.failures.is_empty() {
        return Err(NumericalError::new_err(format!(
            "{} of {} runs failed (the others are kept; run the sweep again to retry): {}",
            outcome.failures.len(),
            outcome.attempted,
            outcome.failures.join("; ")
        )));
    }
    Ok(read_table(py, &out.join(SUMMARY_FILE), Numbers::Typed)?
        .into_any()
        .unbind())
}

/// Reads the sweep folder `dir`, made by `springnet sweep`, `springnet.sweep` or a Slurm
/// array: its tables and each finished run.
#[pyfunction]
pub fn load_sweep(py: Python<'_>, dir: PathBuf) -> PyResult<Sweep> {
    let plan = Plan::read(&dir).map_err(bad_input)?;
    let table = |name: &str| -> PyResult<Py<PyAny>> {
        let path = dir.join(name);
        Ok(match path.exists() {
            true => read_table(py, &path, Numbers::Typed)?.into_any().unbind(),
            false => pyo3::types::PyDict::new(py).into_any().unbind(),
        })
    };
    let mut runs = Vec::new();
    for planned in &plan.runs {
        let folder = run_dir(&dir, planned);
        if is_finished(&folder) {
            runs.push(Py::new(py, load_run(py, &folder, Some(&folder))?)?);
        }
    }
    Ok(Sweep {
        table: table(SUMMARY_FILE)?,
        results: table(RESULTS_FILE)?,
        runs,
        out: dir.display().to_string(),
    })
}

/// The linear modulus protocol of `scene` over `seeds` networks (as `springnet modulus`): each
/// network pruned to its cluster that percolates in y, equilibrated `equilibrate` tau (default 100) and
/// averaged `average` tau at strain 0 and at `strain`, sampled every `sample_interval` tau;
/// nothing breaks. network: a data-file path or a springnet.Network (then seeds = 1). engine:
/// "native" or "lammps" (lmp, np). jobs: networks at once (default: the cores). out: the folder
/// for modulus.json and each network's result (None: a temporary one). reuse: keep a
/// modulus.json of this very point and run nothing. Returns modulus.json as a dict:
/// youngs_modulus and its sem (units of mu), gamma_mech, dr_fluc (l0), n_seeds, runs, ...
/// force: run even with a timestep far above the stability limit.
#[pyfunction]
#[pyo3(signature = (scene, seeds=1, out=None, engine="native", jobs=None, equilibrate=None, average=1900.0, strain=0.015, sample_interval=0.1, network=None, lmp=None, np=1, reuse=false, force=false))]
#[allow(clippy::too_many_arguments)]
pub fn modulus(
    py: Python<'_>,
    scene: &Scene,
    seeds: u64,
    out: Option<PathBuf>,
    engine: &str,
    jobs: Option<usize>,
    equilibrate: Option<f64>,
    average: f64,
    strain: f64,
    sample_interval: f64,
    network: Option<&Bound<'_, PyAny>>,
    lmp: Option<PathBuf>,
    np: usize,
    reuse: bool,
    force: bool,
) -> PyResult<Py<PyAny>> {
    use springnet::protocol::modulus::ModulusTimes;
    use springnet::study::modulus_point::{is_measured, measure_point, ModulusPoint, REPORT_FILE};
    use springnet::workflow::modulus::modulus_spec;
    let solver = solver_of(engine)?;
    scene
        .inner
        .refuse_quasistatic("modulus")
        .map_err(bad_input)?;
    if seeds > 1 {
        scene
            .inner
            .refuse_noise_seed("modulus over several networks")
            .map_err(bad_input)?;
    }
    // Nothing breaks in the linear protocol, whatever the scene says.
    let unbreakable = Scene {
        inner: springnet::scene::Scene {
            unbreakable: Some(true),
            ..scene.inner.clone()
        },
    };
    let prepared = crate::run::prepared(py, &unbreakable, network, None, force)?;
    let times = ModulusTimes {
        equilibrate_tau: equilibrate.unwrap_or(100.0),
        average_tau: average,
        strain,
        sample_interval_tau: sample_interval,
    };
    let spec = modulus_spec(prepared, &times, None, seeds).map_err(bad_input)?;
    let (dir, _temporary) = crate::run::folder_or_temporary(out.as_deref(), "modulus")?;
    let report = dir.join(REPORT_FILE);
    if reuse && is_measured(&dir, &spec.base, &spec.protocol, solver, seeds) {
        return Ok(crate::tables::read_json(py, &report)?.unbind());
    }
    let lammps = match solver {
        Solver::Lammps => Some(Lammps::locate(lmp.as_deref(), np).map_err(bad_input)?),
        Solver::Native if np > 1 || lmp.is_some() => {
            return Err(bad_input(anyhow::anyhow!(
                "np and lmp are for engine=\"lammps\""
            )))
        }
        Solver::Native => None,
    };
    let stop = StopSignal::new();
    let result = interruptible(py, &stop, || {
        let point = ModulusPoint {
            keep_noise_seed: scene.inner.noise_seed.is_some() && seeds == 1,
            network_file: spec.network_file,
            base: spec.base,
            protocol: spec.protocol,
            seeds,
            solver,
            lammps: lammps.as_ref(),
            jobs: jobs
                .unwrap_or_else(|| cores() / lammps.as_ref().map_or(1, |l| l.np))
                .max(1),
            reuse,
            stop: Some(&stop),
            on_network_done: None,
        };
        measure_point(&point, &dir)
    })?;
    match result {
        Ok(_) => Ok(crate::tables::read_json(py, &report)?.unbind()),
        Err(e) if e.is_interruption() => Err(PyKeyboardInterrupt::new_err(e.to_string())),
        Err(springnet::rundir::FolderError::Work(
            e @ springnet::study::modulus_point::ModulusPointError::Protocol(
                springnet::protocol::modulus::ModulusError::Unstable { .. },
            ),
        )) => Err(NumericalError::new_err(e.to_string())),
        Err(e) => Err(failed(anyhow::Error::new(e))),
    }
}

fn solver_of(engine: &str) -> PyResult<Solver> {
    match engine {
        "native" => Ok(Solver::Native),
        "lammps" => Ok(Solver::Lammps),
        other => Err(bad_input(anyhow::anyhow!(
            "engine {other:?}: give \"native\" or \"lammps\""
        ))),
    }
}
