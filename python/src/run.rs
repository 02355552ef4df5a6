//! `springnet.run`, `springnet.load`, `springnet.deck`, `springnet.lammps` and `springnet.Run`:
//! one run into a folder (a temporary one when none is asked for), read back as numpy arrays.

use crate::errors::{bad_input, failed, NumericalError};
use crate::interrupt::{abandonable, interruptible};
use crate::network::{bonds_array, positions_array, Network};
use crate::scene::Scene;
use crate::tables::{read_json, read_table, Numbers};
use pyo3::exceptions::{PyKeyboardInterrupt, PyUserWarning};
use pyo3::prelude::*;
use springnet::lammps::data::read_data_file;
use springnet::lammps::runner::Lammps;
use springnet::protocol::outcome::RunError;
use springnet::rundir::{read_status, FolderError, Status, StopSignal, FINAL_DATA_FILE};
use springnet::workflow::deck::{
    run_scene_in_lammps, write_scene_deck, DeckProtocol, LammpsFailure,
};
use springnet::workflow::front_end::{progress_bar, progress_callback};
use springnet::workflow::run::{
    prepare, run_into, NetworkSource, Prepared, RunFailure, RunOptions,
};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A run folder read back: its trace, its broken bonds, its summary and its network at the end.
///
/// Attributes: trace (trace.csv as a dict of float64 arrays: step, time in tau, strain
/// (Ly - Ly0) / Ly0, stress -P_yy / mu with the kinetic part, temperature kT in energy units,
/// broken, stress_virial, ly in l0, bonds), broken (broken.csv: step, strain, bond id, atom ids
/// i and j), summary (summary.json as a dict), positions, bonds and box (the network at the
/// end: (N, 2) float64 in l0 wrapped into the final box, (M, 2) int64 0-based indices of the
/// intact bonds, ((xlo, xhi), (ylo, yhi)); None without final.data), out (the folder, or None)
/// and status ("finished", "running", "failed", "interrupted" or "none").
#[pyclass(module = "springnet", frozen, get_all)]
pub struct Run {
    /// trace.csv as {column: float64 array}: step, time (tau), strain ((Ly - Ly0) / Ly0),
    /// stress (-P_yy / mu, kinetic part included), temperature (kT = T* mu, energy), broken (bonds broken so
    /// far), stress_virial (the stress without the kinetic part), ly (l0), bonds (intact).
    pub trace: Py<PyAny>,
    /// broken.csv as {column: array}: step, strain, bond (the bond's id), i, j (atom ids).
    pub broken: Py<PyAny>,
    /// summary.json as a dict (None while the run is not finished).
    pub summary: Py<PyAny>,
    /// The network at the end of the run, (N, 2) float64 wrapped into the final box (None when
    /// the folder has no final.data: a LAMMPS run, or a command-line run without --write-final).
    pub positions: Py<PyAny>,
    /// The intact bonds at the end, (M, 2) int64 of 0-based indices into positions (or None).
    pub bonds: Py<PyAny>,
    /// The final box ((xlo, xhi), (ylo, yhi)) (or None).
    pub r#box: Py<PyAny>,
    /// The run folder (None when the run was given no `out`).
    pub out: Py<PyAny>,
    /// status.json's status: "finished", "running", "failed", "interrupted" (or "none").
    pub status: String,
}

#[pymethods]
impl Run {
    fn __repr__(&self, py: Python<'_>) -> String {
        let rows = self
            .trace
            .bind(py)
            .get_item("step")
            .and_then(|c| c.len())
            .unwrap_or(0);
        format!(
            "springnet.Run({} trace rows, status {}, out {})",
            rows,
            self.status,
            self.out.bind(py)
        )
    }
}

/// Reads the run folder `dir`; `out` is what Run.out says.
pub fn load_run(py: Python<'_>, dir: &Path, out: Option<&Path>) -> PyResult<Run> {
    if !dir.join("trace.csv").exists() {
        return Err(bad_input(anyhow::anyhow!(
            "{}: not a run folder (no trace.csv)",
            dir.display()
        )));
    }
    let trace = read_table(py, &dir.join("trace.csv"), Numbers::Float)?;
    let broken = read_table(
        py,
        &dir.join("broken.csv"),
        Numbers::Integers(&["step", "bond", "i", "j"]),
    )?;
    let summary_path = dir.join("summary.json");
    let summary = match summary_path.exists() {
        true => read_json(py, &summary_path)?.unbind(),
        false => py.None(),
    };
    let (positions, bonds, cell) = match dir.join(FINAL_DATA_FILE) {
        path if path.exists() => {
            let file = read_data_file(&path).map_err(failed)?;
            let net = &file.network;
            let c = &net.cell;
            (
                positions_array(py, &net.x, &net.y).into_any().unbind(),
                bonds_array(py, &net.bonds).into_any().unbind(),
                ((c.lo[0], c.hi[0]), (c.lo[1], c.hi[1]))
                    .into_pyobject(py)?
                    .into_any()
                    .unbind(),
            )
        }
        _ => (py.None(), py.None(), py.None()),
    };
    let status = match read_status(dir) {
        Some(Status::Finished) => "finished",
        Some(Status::Running) => "running",
        Some(Status::Failed { .. }) => "failed",
        Some(Status::Interrupted { .. }) => "interrupted",
        None => "none",
    };
    Ok(Run {
        trace: trace.into_any().unbind(),
        broken: broken.into_any().unbind(),
        summary,
        positions,
        bonds,
        r#box: cell,
        out: match out {
            Some(p) => p
                .display()
                .to_string()
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            None => py.None(),
        },
        status: status.to_string(),
    })
}

/// The folder a call writes: `out`, or `name` in a temporary folder, removed when the returned
/// guard drops.
pub fn folder_or_temporary(
    out: Option<&Path>,
    name: &str,
) -> PyResult<(PathBuf, Option<tempfile::TempDir>)> {
    match out {
        Some(out) => Ok((out.to_path_buf(), None)),
        None => {
            let temporary = tempfile::tempdir().map_err(failed)?;
            Ok((temporary.path().join(name), Some(temporary)))
        }
    }
}

/// Where a run's network comes from: None (the scene's lattice), a data-file path, or a
/// springnet.Network.
fn source_of(network: Option<&Bound<'_, PyAny>>) -> PyResult<NetworkSource> {
    match network {
        None => Ok(NetworkSource::Lattice),
        Some(n) if n.is_none() => Ok(NetworkSource::Lattice),
        Some(n) => match n.cast::<Network>() {
            Ok(net) => Ok(net.get().source()),
            Err(_) => Ok(NetworkSource::File(n.extract::<PathBuf>().map_err(
                |_| {
                    bad_input(anyhow::anyhow!(
                        "network: give a data-file path or a springnet.Network"
                    ))
                },
            )?)),
        },
    }
}

/// The scene (with `threads` over it) validated and its network made or read, the warnings
/// shown as Python warnings.
pub fn prepared(
    py: Python<'_>,
    scene: &Scene,
    network: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
    force: bool,
) -> PyResult<Prepared> {
    let mut scene = scene.inner.clone();
    if threads.is_some() {
        scene.threads = threads;
    }
    let source = source_of(network)?;
    // A large lattice takes seconds to make; Ctrl-C meanwhile drops it unfinished.
    let prepared = abandonable(py, move || prepare(&scene, &source, force))?.map_err(bad_input)?;
    for warning in &prepared.warnings {
        warn(py, warning)?;
    }
    Ok(prepared)
}

pub fn warn(py: Python<'_>, message: &str) -> PyResult<()> {
    PyErr::warn(
        py,
        &py.get_type::<PyUserWarning>(),
        &std::ffi::CString::new(message)?,
        1,
    )
}

/// Runs the native solver on a scene and returns the run.
///
/// scene: a springnet.Scene. network: None (the scene's generated lattice), the path of a
/// LAMMPS data file (atom_style bond), or a springnet.Network. out: the run folder to write
/// (trace.csv, broken.csv, summary.json, status.json, final.data; an interrupted run of the
/// same scene there is resumed, anything else refused unless overwrite); None runs in a
/// temporary folder and keeps nothing on disk. threads: worker threads for this run (overrides
/// the scene's; the trace does not depend on it). progress: a progress bar on stderr.
/// overwrite: replace what `out` holds. force: run even with a timestep far above the stability
/// limit. checkpoint_every: simulated time between checkpoints, tau (default: 50 for runs
/// longer than 200 tau, else only when interrupted).
///
/// The GIL is released while the run computes. Ctrl-C raises KeyboardInterrupt within a
/// fraction of a second; with `out`, the folder then says interrupted and the same call
/// resumes it. Bad input raises ValueError with the command line's message; an unstable
/// integration NumericalError. The trace is bit-identical to `springnet run` on the same
/// scene.
#[pyfunction]
#[pyo3(signature = (scene, network=None, out=None, threads=None, progress=false, overwrite=false, force=false, checkpoint_every=None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scene: &Scene,
    network: Option<&Bound<'_, PyAny>>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    progress: bool,
    overwrite: bool,
    force: bool,
    checkpoint_every: Option<f64>,
) -> PyResult<Run> {
    let prepared = prepared(py, scene, network, threads, force)?;
    let (dir, _temporary) = folder_or_temporary(out.as_deref(), "run")?;
    let stop = StopSignal::new();
    let notices = Mutex::new(Vec::<String>::new());
    let label = prepared.label();
    let total = prepared.cfg.total_steps();
    let result = interruptible(py, &stop, || {
        let notice = |m: &str| notices.lock().expect("notices").push(m.to_string());
        let options = RunOptions {
            checkpoint_every,
            write_final: true,
            overwrite,
            progress: progress.then(|| progress_callback(progress_bar(total, &label))),
            stop: Some(&stop),
            notice: Some(&notice),
            ..RunOptions::default()
        };
        run_into(prepared, &dir, options)
    });
    // What the run said before it ended or was stopped.
    for n in notices.into_inner().expect("notices") {
        warn(py, &n)?;
    }
    match result? {
        Ok(_) => load_run(py, &dir, out.as_deref()),
        Err(e) => Err(run_error(e, out.as_deref())),
    }
}

fn run_error(e: RunFailure, out: Option<&Path>) -> PyErr {
    match e {
        RunFailure::Input(e) => bad_input(e),
        RunFailure::Run(FolderError::Work(
            e @ (RunError::Unstable { .. } | RunError::Minimisation { .. }),
        )) => NumericalError::new_err(match out {
            Some(dir) => format!("{e}: trace so far kept in {}", dir.display()),
            None => e.to_string(),
        }),
        RunFailure::Run(FolderError::Work(
            e @ (RunError::Interrupted { .. } | RunError::StoppedQuasistatic { .. }),
        )) => PyKeyboardInterrupt::new_err(e.to_string()),
        RunFailure::Run(e) => failed(anyhow::Error::new(e)),
    }
}

/// Reads the run folder `run_dir` written by `springnet run`, `springnet lammps`, `springnet import`, a
/// sweep or a cluster job, into a Run.
#[pyfunction]
pub fn load(py: Python<'_>, run_dir: PathBuf) -> PyResult<Run> {
    load_run(py, &run_dir, Some(&run_dir))
}

/// Writes the LAMMPS deck of a scene into `out`: network.data and in.springnet, run by
/// `lmp -in in.springnet` unchanged; returns `out`.
///
/// network: as for run. protocol: "fracture" or "unbreakable" (default: as the scene says) or
/// "modulus" (the linear protocol on the pruned network, `equilibrate` tau of equilibration,
/// default 100). force: write a deck even for a timestep far above the stability limit.
#[pyfunction]
#[pyo3(signature = (scene, out, network=None, protocol=None, force=false, equilibrate=None))]
pub fn deck(
    py: Python<'_>,
    scene: &Scene,
    out: PathBuf,
    network: Option<&Bound<'_, PyAny>>,
    protocol: Option<String>,
    force: bool,
    equilibrate: Option<f64>,
) -> PyResult<String> {
    let protocol = match protocol.as_deref() {
        None => None,
        Some("fracture") => Some(DeckProtocol::Fracture),
        Some("unbreakable") => Some(DeckProtocol::Unbreakable),
        Some("modulus") => Some(DeckProtocol::Modulus),
        Some(other) => {
            return Err(bad_input(anyhow::anyhow!(
                "protocol {other:?}: give \"fracture\", \"unbreakable\" or \"modulus\""
            )))
        }
    };
    let prepared = prepared(py, scene, network, None, force)?;
    let lambda = scene.inner.lambda;
    py.detach(|| write_scene_deck(prepared, protocol, lambda, equilibrate, &out))
        .map_err(bad_input)?;
    Ok(out.display().to_string())
}

/// Writes the deck of a scene into `out`, runs LAMMPS on it and returns the run, in the same
/// files a native run writes.
///
/// network: as for run. lmp: the LAMMPS executable (default: lmp on the PATH). np: MPI ranks
/// (1: serial lmp; more run under mpirun). overwrite: replace a finished run in `out`. force:
/// write the deck even for a timestep far above the stability limit. Ctrl-C
/// stops LAMMPS and raises KeyboardInterrupt, the folder saying interrupted.
#[pyfunction]
#[pyo3(signature = (scene, out, lmp=None, np=1, network=None, overwrite=false, force=false))]
#[allow(clippy::too_many_arguments)]
pub fn lammps(
    py: Python<'_>,
    scene: &Scene,
    out: PathBuf,
    lmp: Option<PathBuf>,
    np: usize,
    network: Option<&Bound<'_, PyAny>>,
    overwrite: bool,
    force: bool,
) -> PyResult<Run> {
    let prepared = prepared(py, scene, network, None, force)?;
    let lammps = Lammps::locate(lmp.as_deref(), np).map_err(bad_input)?;
    let stop = StopSignal::new();
    let result = interruptible(py, &stop, || {
        run_scene_in_lammps(&prepared, &lammps, &out, overwrite, Some(&stop))
    })?;
    match result {
        Ok(_) => load_run(py, &out, Some(&out)),
        Err(LammpsFailure::Input(e)) => Err(bad_input(e)),
        Err(LammpsFailure::Run(e)) => Err(failed(e)),
    }
}
