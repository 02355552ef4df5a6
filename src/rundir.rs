//! A run folder, as `springnet run` and `springnet lammps` write it: `trace.csv`, `broken.csv`,
//! `summary.json` (written last, atomically) and `status.json` (running / finished / failed).

use crate::observe::files::{write_atomic, CsvLog};
use crate::observe::trace_descriptors::{describe, Descriptors};
use crate::observe::{BrokenRow, TraceRow};
use crate::protocol::checkpoint::{Checkpoint, OutputMarks};
use crate::protocol::sink::RunSink;
use crate::scene::RunConfig;
use serde::{Deserialize, Serialize};
use std::io;
use std::path::{Path, PathBuf};

/// `summary.json`: the scene, the network, the descriptors and the cost of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// "native" or "lammps".
    pub engine: String,
    /// The validated scene (intervals in tau and steps both).
    pub scene: RunConfig,
    /// How the run was stepped: the named scheme, integrator, dt and the intervals in tau and
    /// steps. Absent in summaries written before springnet recorded it.
    #[serde(default)]
    pub scheme: Option<SchemeNote>,
    /// Nodes.
    pub n_nodes: usize,
    /// Bonds at the start of the deformation.
    pub n_bonds: usize,
    /// Peak stress, drops, broken fractions.
    #[serde(flatten)]
    pub descriptors: Descriptors,
    /// Strain at which the network stopped percolating in y (null if it never did).
    pub failure_strain: Option<f64>,
    /// Wall-clock seconds of the simulation.
    pub wall_seconds: f64,
    /// Wall nanoseconds per node per step.
    pub ns_per_atom_step: f64,
    /// Steps simulated (equilibration plus deformation).
    pub steps: u64,
    /// springnet version that wrote this.
    pub springnet_version: String,
    /// The vector unit the native spring kernels ran on ("avx512", "avx2", "portable"): their
    /// last bits depend on it. Absent for LAMMPS runs and in older summaries.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vector_unit: Option<String>,
    /// The LAMMPS that ran, as its first output line says ("22 Jul 2025 - Update 4"). Absent
    /// for native runs and in older summaries.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_version: Option<String>,
}

/// The scheme a run used, spelled out for a reader of summary.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SchemeNote {
    /// "paper", "fast", or "custom" (an integrator and dt that no named scheme selects).
    pub name: String,
    /// Integrator.
    pub integrator: crate::integrate::IntegratorKind,
    /// Timestep (tau).
    pub dt: f64,
    /// Time between rupture checks (tau) and the same in steps.
    pub break_interval: f64,
    pub break_every: u64,
    /// Time between trace rows (tau) and the same in steps.
    pub thermo_interval: f64,
    pub thermo: u64,
    /// Whether this is the validated fast path: the fast scheme with rupture checks every
    /// 0.1 tau at mu = 1000 and a T* in its validated range, as validated.
    pub validated_fast_path: bool,
    /// What validated the scheme (or why it is the reference); empty for a custom one.
    pub validated_by: String,
}

impl SchemeNote {
    /// "gjf, dt = 0.02": for chart legends and titles.
    pub fn short(&self) -> String {
        format!(
            "{}, dt = {}",
            format!("{:?}", self.integrator).to_lowercase(),
            self.dt
        )
    }

    /// One line: scheme, integrator, dt and the rupture-check and trace intervals.
    pub fn describe(&self) -> String {
        format!(
            "scheme {} ({}), rupture checks every {} tau = {} steps, trace rows every {} tau = {} steps{}",
            self.name,
            self.short(),
            self.break_interval,
            self.break_every,
            self.thermo_interval,
            self.thermo,
            if self.validated_fast_path { "; the validated fast path" } else { "" }
        )
    }

    /// The note of a scene.
    pub fn of(cfg: &RunConfig) -> SchemeNote {
        use crate::scene::{RunKind, Scheme, DEFAULT_BREAK_INTERVAL, FAST_SCHEME_MU};
        let fast = cfg.scheme == Some(Scheme::Fast)
            && (cfg.break_interval / DEFAULT_BREAK_INTERVAL - 1.0).abs() < 1e-9
            && cfg.mu == FAST_SCHEME_MU
            && cfg.tstar
                <= Scheme::Fast.spec().validated_up_to(
                    cfg.break_stretch
                        .map_or(RunKind::Unbreakable, |lambda| RunKind::Fracture { lambda }),
                );
        SchemeNote {
            name: cfg.scheme.map_or("custom", |s| s.spec().name).to_string(),
            integrator: cfg.integrator,
            dt: cfg.dt,
            break_interval: cfg.break_interval,
            break_every: cfg.break_every,
            thermo_interval: cfg.thermo_interval,
            thermo: cfg.thermo,
            validated_fast_path: fast,
            validated_by: cfg.scheme.map_or("", |s| s.spec().validated_by).to_string(),
        }
    }
}

impl Summary {
    /// Reads `DIR/summary.json`.
    pub fn read(dir: &Path) -> Result<Summary, String> {
        let path = dir.join("summary.json");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let summary: Summary = serde_json::from_str(&text)
            .map_err(|e| format!("{}:{}: {e}", path.display(), e.line()))?;
        summary
            .scene
            .check()
            .map_err(|e| format!("{}: scene: {e}", path.display()))?;
        Ok(summary)
    }
}

/// Run status, for sweeps and cross-checks that must tell finished runs from dead ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Status {
    /// Started and not finished (or killed).
    Running,
    /// Finished; summary.json is complete.
    Finished,
    /// Stopped with an error.
    Failed {
        /// What went wrong.
        reason: String,
    },
    /// Stopped by a signal after writing a checkpoint; `resume` is the command that continues it.
    Interrupted {
        /// The signal (SIGINT, SIGTERM).
        reason: String,
        /// `springnet run --resume DIR`.
        resume: String,
    },
}

/// The checkpoint file of a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// Reads `DIR/checkpoint.bin`; errors name the file.
pub fn read_checkpoint(dir: &Path) -> Result<Checkpoint, String> {
    let path = dir.join(CHECKPOINT_FILE);
    let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Checkpoint::from_bytes(&bytes, &path.display().to_string()).map_err(|e| e.to_string())
}

/// Writes `DIR/status.json` atomically.
pub fn write_status(dir: &Path, status: &Status) -> io::Result<()> {
    write_atomic(
        &dir.join("status.json"),
        serde_json::to_string_pretty(status)
            .expect("status serialises")
            .as_bytes(),
    )
}

/// Reads `DIR/status.json`, if any.
pub fn read_status(dir: &Path) -> Option<Status> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("status.json")).ok()?).ok()
}

/// Writes `summary.json` atomically.
pub fn write_summary(dir: &Path, summary: &Summary) -> io::Result<()> {
    let text = serde_json::to_string_pretty(summary).expect("summary serialises") + "\n";
    write_atomic(&dir.join("summary.json"), text.as_bytes())
}

/// Builds the summary of a finished trace.
#[allow(clippy::too_many_arguments)]
pub fn summarise(
    engine: &str,
    scene: &RunConfig,
    n_nodes: usize,
    n_bonds: usize,
    rows: &[TraceRow],
    failure_strain: Option<f64>,
    wall_seconds: f64,
    steps: u64,
) -> Summary {
    Summary {
        engine: engine.into(),
        scene: scene.clone(),
        scheme: Some(SchemeNote::of(scene)),
        n_nodes,
        n_bonds,
        descriptors: describe(rows, n_bonds),
        failure_strain,
        wall_seconds,
        ns_per_atom_step: wall_seconds * 1e9 / (steps.max(1) as f64 * n_nodes.max(1) as f64),
        steps,
        springnet_version: env!("CARGO_PKG_VERSION").into(),
        vector_unit: (engine == "native").then(|| crate::simd::Isa::detect().name().to_string()),
        lammps_version: None,
    }
}

/// A sink that writes `trace.csv` and `broken.csv` as rows come, keeps the rows for the summary,
/// and drives an optional progress callback.
pub struct FolderSink {
    /// The run folder.
    pub dir: PathBuf,
    trace: CsvLog,
    broken: CsvLog,
    /// Every trace row so far.
    pub rows: Vec<TraceRow>,
    /// Rows in broken.csv so far.
    broken_rows: u64,
    /// Progress callback (done, total).
    pub on_progress: Option<Box<dyn FnMut(u64, u64)>>,
}

impl FolderSink {
    /// Creates the folder's trace and broken-bond files (headers are written with the first row;
    /// an empty broken.csv gets its header at [`FolderSink::finish`]).
    pub fn create(dir: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(FolderSink {
            dir: dir.to_path_buf(),
            trace: CsvLog::create(&dir.join("trace.csv"))?,
            broken: CsvLog::create(&dir.join("broken.csv"))?,
            rows: Vec::new(),
            broken_rows: 0,
            on_progress: None,
        })
    }

    /// Reopens the folder of an interrupted run: cuts trace.csv and broken.csv back to what
    /// `marks` covers (rows written after the checkpoint are dropped) and appends from there.
    pub fn resume(dir: &Path, marks: &OutputMarks) -> io::Result<Self> {
        let reopen = |name: &str, bytes: u64| -> io::Result<CsvLog> {
            let path = dir.join(name);
            let file = std::fs::OpenOptions::new().write(true).open(&path)?;
            let len = file.metadata()?.len();
            if len < bytes {
                return Err(io::Error::other(format!(
                    "{}: {len} bytes, fewer than the {bytes} the checkpoint covers; the run folder was changed after the checkpoint",
                    path.display()
                )));
            }
            file.set_len(bytes)?;
            file.sync_all()?;
            // An empty file still needs its header, which the CSV writer adds with the first row.
            if bytes == 0 {
                CsvLog::create(&path)
            } else {
                CsvLog::append(&path)
            }
        };
        let trace = reopen("trace.csv", marks.trace_bytes)?;
        let broken = reopen("broken.csv", marks.broken_bytes)?;
        let rows = if marks.trace_bytes == 0 {
            Vec::new()
        } else {
            crate::observe::files::read_trace(&dir.join("trace.csv")).map_err(io::Error::other)?
        };
        if rows.len() as u64 != marks.trace_rows {
            return Err(io::Error::other(format!(
                "{}: {} rows where the checkpoint recorded {}",
                dir.join("trace.csv").display(),
                rows.len(),
                marks.trace_rows
            )));
        }
        Ok(FolderSink {
            dir: dir.to_path_buf(),
            trace,
            broken,
            rows,
            broken_rows: marks.broken_rows,
            on_progress: None,
        })
    }

    /// Flushes both files; writes the broken.csv header if no bond broke.
    pub fn finish(&mut self, any_broken: bool) -> io::Result<()> {
        self.trace.flush()?;
        if !any_broken {
            std::fs::write(self.dir.join("broken.csv"), "step,strain,bond,i,j\n")?;
        } else {
            self.broken.flush()?;
        }
        Ok(())
    }
}

impl RunSink for FolderSink {
    fn row(&mut self, row: &TraceRow) -> io::Result<()> {
        self.trace.row(row)?;
        self.trace.flush()?;
        self.rows.push(row.clone());
        Ok(())
    }

    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()> {
        for r in rows {
            self.broken.row(r)?;
        }
        self.broken_rows += rows.len() as u64;
        self.broken.flush()
    }

    fn checkpoint(&mut self, checkpoint: &mut Checkpoint) -> io::Result<()> {
        self.trace.flush()?;
        self.broken.flush()?;
        let bytes = |name: &str| std::fs::metadata(self.dir.join(name)).map(|m| m.len());
        checkpoint.outputs = OutputMarks {
            trace_rows: self.rows.len() as u64,
            trace_bytes: bytes("trace.csv")?,
            broken_rows: self.broken_rows,
            broken_bytes: bytes("broken.csv")?,
        };
        write_atomic(&self.dir.join(CHECKPOINT_FILE), &checkpoint.to_bytes())
    }

    fn progress(&mut self, done: u64, total: u64) {
        if let Some(p) = self.on_progress.as_mut() {
            p(done, total);
        }
    }
}

/// Runs the native solver on `network` into the run folder `out`: trace.csv and broken.csv as it
/// goes, then summary.json and status.json. `wrong` is the true model
/// ([`crate::protocol::fracture::Perturbation::default`]) except in validation runs.
pub fn run_native_into(
    cfg: &RunConfig,
    network: &crate::network::Network,
    out: &Path,
    wrong: &crate::protocol::fracture::Perturbation,
    on_progress: Option<Box<dyn FnMut(u64, u64)>>,
) -> Result<Summary, crate::protocol::outcome::RunError> {
    let mut sink = FolderSink::create(out)?;
    sink.on_progress = on_progress;
    write_status(out, &Status::Running)?;
    let result = crate::protocol::fracture::run_perturbed(
        cfg,
        network,
        wrong,
        Default::default(),
        &mut sink,
    );
    let any_broken = sink.rows.last().is_some_and(|r| r.broken > 0);
    let _ = sink.finish(any_broken);
    match result {
        Ok(outcome) => {
            let summary = summarise(
                "native",
                cfg,
                outcome.n_nodes,
                outcome.n_bonds,
                &sink.rows,
                outcome.failure_strain,
                outcome.wall_seconds,
                outcome.steps,
            );
            write_summary(out, &summary)?;
            write_status(out, &Status::Finished)?;
            Ok(summary)
        }
        Err(e) => {
            let _ = write_status(
                out,
                &Status::Failed {
                    reason: e.to_string(),
                },
            );
            Err(e)
        }
    }
}
