//! `summary.json`: what a finished run was (its scene, its scheme spelled out, its network) and
//! what it gave (the descriptors of its trace, its failure strain, its cost).

use crate::observe::files::write_atomic;
use crate::observe::trace_descriptors::{describe, Descriptors};
use crate::observe::TraceRow;
use crate::scene::RunConfig;
use serde::{Deserialize, Serialize};
use std::io;
use std::path::Path;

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
    /// The network's bonds at the start of the run (before the equilibration).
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
    /// The LAMMPS executable that ran (an absolute path where it resolved) and its MPI ranks.
    /// Absent for native runs, imported hand runs and older summaries.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_executable: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_ranks: Option<usize>,
    /// The network when it was read from a file (`--network`): the file, its SHA-256, counts,
    /// box and springs; the scene's size, p and seed then do not describe it. Absent for the
    /// generated lattice the scene describes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<super::NetworkNote>,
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
        format!("{}, dt = {}", self.integrator.name(), self.dt)
    }

    /// One line: scheme, integrator, dt and the rupture-check and trace intervals.
    pub fn describe(&self) -> String {
        format!(
            "scheme {} ({}), rupture checks every {} tau = {} steps, trace rows every {} tau = {} \
                steps{}",
            self.name,
            self.short(),
            self.break_interval,
            self.break_every,
            self.thermo_interval,
            self.thermo,
            if self.validated_fast_path {
                "; the validated fast path"
            } else {
                ""
            }
        )
    }

    /// The note of a scene.
    pub fn of(cfg: &RunConfig) -> SchemeNote {
        use crate::scene::{RunKind, Scheme, DEFAULT_BREAK_INTERVAL, FAST_SCHEME_MU};
        let fast = cfg.scheme == Some(Scheme::Fast)
            && (cfg.break_interval / DEFAULT_BREAK_INTERVAL - 1.0).abs() < 1e-9
            && cfg.mu == FAST_SCHEME_MU
            && Scheme::Fast
                .spec()
                .validated_at_force_constant(cfg.force_constant(), cfg.mu)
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
        let mut value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| format!("{}:{}: {e}", path.display(), e.line()))?;
        restore_lattice_keys(&mut value);
        let summary: Summary =
            serde_json::from_value(value).map_err(|e| format!("{}: {e}", path.display()))?;
        summary
            .scene
            .check()
            .map_err(|e| format!("{}: scene: {e}", path.display()))?;
        Ok(summary)
    }
}

/// The generated lattice's keys of a scene: a run on a data file writes none of them.
const LATTICE_KEYS: [&str; 2] = ["size", "p"];

/// Writes `summary.json` atomically. A run on a data file records its network under `network`
/// and no lattice size or bond probability in its scene (the seed stays: the noise seed derives
/// from it).
pub fn write_summary(dir: &Path, summary: &Summary) -> io::Result<()> {
    let mut value = serde_json::to_value(summary).expect("summary serialises");
    if summary.network.is_some() {
        if let Some(scene) = value["scene"].as_object_mut() {
            for key in LATTICE_KEYS {
                scene.remove(key);
            }
        }
    }
    let text = serde_json::to_string_pretty(&value).expect("summary serialises") + "\n";
    write_atomic(&dir.join("summary.json"), text.as_bytes())
}

/// A file run's summary read back: its scene gets the lattice keys it has no use for, at the
/// built-in defaults (L = 128, p = 0.65), so that it reads as every scene does; its `network`
/// says what ran.
fn restore_lattice_keys(value: &mut serde_json::Value) {
    if value.get("network").is_none_or(|n| n.is_null()) {
        return;
    }
    if let Some(scene) = value["scene"].as_object_mut() {
        scene.entry("size").or_insert(128.into());
        scene.entry("p").or_insert(0.65.into());
    }
}

/// The totals of a finished run that its summary records besides its trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunTotals {
    /// Nodes simulated.
    pub n_nodes: usize,
    /// The network's bonds at the start of the run (before the equilibration).
    pub n_bonds: usize,
    /// Strain at which the network stopped percolating in y, if it did.
    pub failure_strain: Option<f64>,
    /// Wall-clock seconds of the time stepping (LAMMPS: its Loop time).
    pub wall_seconds: f64,
    /// Steps simulated (equilibration plus deformation).
    pub steps: u64,
}

impl From<&crate::protocol::outcome::RunOutcome> for RunTotals {
    fn from(o: &crate::protocol::outcome::RunOutcome) -> Self {
        RunTotals {
            n_nodes: o.n_nodes,
            n_bonds: o.n_bonds,
            failure_strain: o.failure_strain,
            wall_seconds: o.wall_seconds,
            steps: o.steps,
        }
    }
}

/// The summary of a finished run of `engine` ("native" or "lammps") from its trace `rows`.
pub fn summarise(engine: &str, scene: &RunConfig, totals: RunTotals, rows: &[TraceRow]) -> Summary {
    let RunTotals {
        n_nodes,
        n_bonds,
        failure_strain,
        wall_seconds,
        steps,
    } = totals;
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
        lammps_executable: None,
        lammps_ranks: None,
        network: None,
    }
}
