//! This machine's cost of a native run: one core's wall seconds per simulated tau and per run,
//! by lattice size and scheme, measured by short runs and cached in the output folder.

use crate::network::{LatticeError, Network};
use crate::observe::files::write_atomic;
use crate::protocol::fracture::{self, Control};
use crate::protocol::outcome::RunError;
use crate::protocol::sink::MemorySink;
use crate::scene::{Scene, SceneError, Scheme};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use thiserror::Error;

/// The calibration's file in the output folder.
pub const CALIBRATION_FILE: &str = "calibration.json";

/// The network a calibration runs on: p = 0.65, lambda = 0.03, T* = 1e-5, pulled with rupture
/// checks as a fracture run is, but slowly enough ([`CALIBRATION_RATE`]) to stay far from
/// failure. The cost of a step grows with the bonds: at p = 0.90 a network has 1.4 times as
/// many, at 0.50 0.8 times.
const CALIBRATION_P: f64 = 0.65;

/// The calibration's strain rate (1 / tau): its longest run (1e5 steps at dt = 0.02) ends at
/// 2 % strain, before any network it runs fails.
const CALIBRATION_RATE: f64 = 1e-5;

/// A calibration could not be made.
#[derive(Debug, Error)]
pub enum CalibrationError {
    /// The calibration's scene is refused (a size the machine cannot hold, say).
    #[error("calibration at L = {size}: {source}")]
    Scene {
        /// The lattice size.
        size: usize,
        /// Why.
        source: SceneError,
    },
    /// Its network cannot be built.
    #[error("calibration at L = {size}: {source}")]
    Lattice {
        /// The lattice size.
        size: usize,
        /// Why.
        source: LatticeError,
    },
    /// Its run failed or was stopped.
    #[error("calibration at L = {size}: {source}")]
    Run {
        /// The lattice size.
        size: usize,
        /// Why.
        source: RunError,
    },
}

impl CalibrationError {
    /// Whether a stop request ended it.
    pub fn is_stop(&self) -> bool {
        matches!(
            self,
            CalibrationError::Run {
                source: RunError::Interrupted { .. },
                ..
            }
        )
    }

    /// Whether its run became unstable.
    pub fn is_numerical(&self) -> bool {
        matches!(
            self,
            CalibrationError::Run {
                source: RunError::Unstable { .. },
                ..
            }
        )
    }
}

/// One core's wall seconds of a native run: `per_run + per_tau x` its simulated tau.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// Seconds per simulated tau.
    pub per_tau: f64,
    /// Seconds of a run besides its steps.
    pub per_run: f64,
}

impl Cost {
    /// Core-seconds of `runs` runs of `tau` each.
    pub fn of(self, runs: u64, tau: f64) -> f64 {
        runs as f64 * (self.per_run + tau * self.per_tau)
    }

    /// The cost of a run that takes `factor` times as many steps per tau.
    pub fn per_step_scaled(self, factor: f64) -> Cost {
        Cost {
            per_tau: self.per_tau * factor,
            ..self
        }
    }
}

/// One core's cost of a native run on this machine, by lattice size and scheme, and what
/// measured it. Cached in the output folder; another binary or CPU measures again.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The binary that measured: springnet's version, the executable's size and its
    /// modification time (seconds since 1970).
    pub binary: String,
    /// The CPU model and the cores available.
    pub cpu: String,
    /// Wall seconds per simulated tau on one core, keyed "L<size> <scheme>".
    pub seconds_per_tau: BTreeMap<String, f64>,
    /// Wall seconds of a run besides its steps (its setup), keyed as `seconds_per_tau`.
    #[serde(default)]
    pub seconds_per_run: BTreeMap<String, f64>,
}

impl Calibration {
    /// The calibration cached in `out`, when this binary on this CPU made it; else an empty
    /// one for this binary and CPU.
    pub fn load(out: &Path) -> Calibration {
        let fresh = Calibration {
            binary: this_binary(),
            cpu: this_cpu(),
            seconds_per_tau: BTreeMap::new(),
            seconds_per_run: BTreeMap::new(),
        };
        std::fs::read_to_string(out.join(CALIBRATION_FILE))
            .ok()
            .and_then(|text| serde_json::from_str::<Calibration>(&text).ok())
            .filter(|c| c.binary == fresh.binary && c.cpu == fresh.cpu)
            .unwrap_or(fresh)
    }

    /// Writes it to `out` (made when missing).
    pub fn save(&self, out: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(out)?;
        let text = serde_json::to_string_pretty(self).expect("a calibration serialises") + "\n";
        write_atomic(&out.join(CALIBRATION_FILE), text.as_bytes())
    }

    /// The cost at `size` on `scheme`, if measured.
    pub fn get(&self, size: usize, scheme: Scheme) -> Option<Cost> {
        let key = key(size, scheme);
        Some(Cost {
            per_tau: *self.seconds_per_tau.get(&key)?,
            per_run: *self.seconds_per_run.get(&key)?,
        })
    }

    /// Measures the cost at `size` on `scheme` and keeps it (`stop` ends the measurement).
    pub fn measure(
        &mut self,
        size: usize,
        scheme: Scheme,
        stop: Option<&AtomicBool>,
    ) -> Result<Cost, CalibrationError> {
        let cost = measure(size, scheme, stop)?;
        let key = key(size, scheme);
        self.seconds_per_tau.insert(key.clone(), cost.per_tau);
        self.seconds_per_run.insert(key, cost.per_run);
        Ok(cost)
    }
}

fn key(size: usize, scheme: Scheme) -> String {
    format!("L{size} {}", scheme.spec().name)
}

/// "springnet VERSION (N bytes, modified T)" of the running executable.
fn this_binary() -> String {
    let meta = std::env::current_exe()
        .ok()
        .and_then(|exe| std::fs::metadata(exe).ok());
    let (bytes, modified) = meta.map_or((0, 0), |m| {
        let modified = m
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_secs());
        (m.len(), modified)
    });
    format!(
        "springnet {} ({bytes} bytes, modified {modified})",
        env!("CARGO_PKG_VERSION")
    )
}

fn this_cpu() -> String {
    format!(
        "{} ({} cores)",
        crate::study::machine::cpu_model(),
        crate::study::machine::cores()
    )
}

/// Pairs of short runs at `size` on `scheme`, of n and 2n steps (n about 1e7 node-steps, at
/// least 50 steps, a whole number of trace intervals): a pair's difference is the cost of n
/// steps, and what the shorter run took beyond that its cost besides the steps. The median of
/// three pairs: one run's time varies by about 20 % on a shared machine. A difference that
/// noise makes smaller than half the longer run's mean rate is taken at that floor.
fn measure(
    size: usize,
    scheme: Scheme,
    stop: Option<&AtomicBool>,
) -> Result<Cost, CalibrationError> {
    let base = calibration_scene(size, scheme, 0.0).validate();
    let every = base
        .map_err(|source| CalibrationError::Scene { size, source })?
        .thermo as f64;
    let n = ((1e7 / (size * size) as f64).clamp(50.0, 50_000.0) / every).ceil() * every;
    let tau = n * scheme.spec().dt;
    let mut per_tau = Vec::new();
    let mut per_run = Vec::new();
    for _ in 0..3 {
        let short = timed_run(size, scheme, n, stop)?;
        let long = timed_run(size, scheme, 2.0 * n, stop)?;
        let marginal = ((long - short) / tau).max(0.5 * long / (2.0 * tau));
        per_tau.push(marginal);
        per_run.push((short - marginal * tau).max(0.0));
    }
    let median = |v: Vec<f64>| {
        use statrs::statistics::{Data, OrderStatistics};
        Data::new(v).median()
    };
    Ok(Cost {
        per_tau: median(per_tau),
        per_run: median(per_run),
    })
}

/// The calibration's scene: `steps` steps of slow extension with rupture checks, no
/// equilibration.
fn calibration_scene(size: usize, scheme: Scheme, steps: f64) -> Scene {
    let dt = scheme.spec().dt;
    Scene::default_scene().overlay(&Scene {
        size: Some(size),
        p: Some(CALIBRATION_P),
        tstar: Some(1e-5),
        lambda: Some(0.03),
        erate: Some(CALIBRATION_RATE),
        max_strain: Some(steps.max(1.0) * dt * CALIBRATION_RATE),
        equilibrate: Some(0.0),
        until_failure: Some(false),
        scheme: Some(scheme),
        seed: Some(1),
        ..Default::default()
    })
}

/// Wall seconds of the calibration's run of `steps` steps at `size` on `scheme`.
fn timed_run(
    size: usize,
    scheme: Scheme,
    steps: f64,
    stop: Option<&AtomicBool>,
) -> Result<f64, CalibrationError> {
    let cfg = calibration_scene(size, scheme, steps)
        .validate()
        .map_err(|source| CalibrationError::Scene { size, source })?;
    let network = Network::triangular(size, CALIBRATION_P, cfg.seed)
        .map_err(|source| CalibrationError::Lattice { size, source })?;
    let control = Control {
        checkpoint_every: None,
        stop,
    };
    let outcome = fracture::run_controlled(
        &cfg,
        std::borrow::Cow::Owned(network),
        control,
        &mut MemorySink::default(),
    )
    .map_err(|source| CalibrationError::Run { size, source })?;
    Ok(outcome.wall_seconds)
}
