//! One modulus point: the linear protocol ([`crate::protocol::modulus`]) over a scene's networks
//! (seeds seed, seed + 1, ...), natively or in LAMMPS, into `DIR/modulus.json` (E, Gamma_mech,
//! dr_fluc and their SEMs over the networks). Each generated network's native result is kept in
//! `DIR/native/seed_NNNN.json` as soon as it is measured, and each LAMMPS network's run in
//! `DIR/lammps/seed_NNNN/`, so that a point stopped part-way loses no finished network; with
//! `reuse`, a point whose modulus.json already holds the same scene, protocol (and its revision),
//! engine and network count is kept as it is.

use super::Solver;
use crate::compare::stats::mean_sem;
use crate::lammps::deck::WriteDeckError;
use crate::lammps::modulus_deck::render_modulus;
use crate::lammps::modulus_output::{read_modulus_run, ModulusOutputError};
use crate::lammps::runner::{version_of_output, Lammps, RunnerError};
use crate::network::{LatticeError, Network};
use crate::observe::files::write_atomic;
use crate::protocol::modulus::{
    measure_until, pruned_network, ModulusError, ModulusProtocol, ModulusRun, MODULUS_REVISION,
};
use crate::rundir::{run_in_folder, FolderError, Interruption, OnInterrupt, StopSignal};
use crate::scene::{derived_noise_seed, RunConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The report of a modulus point.
pub const REPORT_FILE: &str = "modulus.json";

/// `modulus.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModulusReport {
    /// The scene of the first network (the others differ in their seeds).
    pub scene: RunConfig,
    /// The protocol's lengths in steps.
    pub protocol: ModulusProtocol,
    /// [`MODULUS_REVISION`] of the code that measured it (1 in reports older than the field).
    #[serde(default = "first_revision")]
    pub revision: u32,
    /// The solver that ran the protocol ("engine" in modulus.json).
    #[serde(rename = "engine")]
    pub solver: Solver,
    /// LAMMPS's version line (--engine lammps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_version: Option<String>,
    /// Networks asked for.
    pub n_seeds: usize,
    /// Mean E over all seeds (a network with nothing percolating counts as E = 0), in mu.
    #[serde(deserialize_with = "f64_or_nan")]
    pub youngs_modulus: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub youngs_modulus_sem: f64,
    /// The other averages are over the networks that percolate. Gamma_mech in l0^2 per
    /// strain^2.
    #[serde(deserialize_with = "f64_or_nan")]
    pub gamma_mech: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub gamma_mech_sem: f64,
    /// Thermal fluctuation size at rest (l0).
    #[serde(deserialize_with = "f64_or_nan")]
    pub dr_fluc: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub dr_fluc_sem: f64,
    /// Mean displacement of the rest positions from the lattice (l0).
    #[serde(default, deserialize_with = "f64_or_nan")]
    pub rest_displacement: f64,
    #[serde(default, deserialize_with = "f64_or_nan")]
    pub rest_displacement_sem: f64,
    #[serde(default, deserialize_with = "f64_or_nan")]
    pub n_nodes_pruned: f64,
    #[serde(default, deserialize_with = "f64_or_nan")]
    pub n_bonds_pruned: f64,
    /// Seeds whose pruned network has nothing percolating.
    #[serde(default)]
    pub non_percolating_seeds: Vec<u64>,
    /// Gamma_mech and dr_fluc of the same trajectories from sparser samples
    /// ([`crate::protocol::modulus::Thinned`]), means and SEMs over the networks that percolate,
    /// at the intervals every one of them has.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub thinned: Vec<ThinnedMean>,
    /// Core-seconds of the networks' measurements: each network's wall seconds times the
    /// cores it used (its threads, or LAMMPS's MPI ranks), summed. A native network read back
    /// from native/ counts the core-seconds it was measured in; a LAMMPS network whose outputs
    /// were reused counts only the reading. 0 in reports older than the field.
    #[serde(default, deserialize_with = "f64_or_nan")]
    pub network_seconds: f64,
    /// The vector unit of the native spring kernels ("avx2", ...; --engine native). Their last
    /// bits depend on it, so the same seeds on another one give other draws of the same
    /// ensemble: at T* >= 1e-4 figure 2's points then differ within their SEMs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vector_unit: Option<String>,
    /// Each percolating network's result.
    pub runs: Vec<ModulusRun>,
    /// springnet version that wrote it.
    #[serde(default)]
    pub springnet_version: String,
}

/// Gamma_mech and dr_fluc from every k-th sample, over the networks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThinnedMean {
    /// Time between the samples used (tau).
    pub interval_tau: f64,
    /// Samples in each held strain's average.
    pub samples: u64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub gamma_mech: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub gamma_mech_sem: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub dr_fluc: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub dr_fluc_sem: f64,
}

/// The thinned means at each interval that every run of `runs` has (none when there are no runs).
fn thinned_means(runs: &[ModulusRun]) -> Vec<ThinnedMean> {
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    first
        .thinned
        .iter()
        .filter_map(|t| {
            let of_runs: Option<Vec<_>> = runs
                .iter()
                .map(|r| r.thinned.iter().find(|u| u.interval_tau == t.interval_tau))
                .collect();
            let of_runs = of_runs?;
            let g = mean_sem(&of_runs.iter().map(|u| u.gamma_mech).collect::<Vec<_>>());
            let d = mean_sem(&of_runs.iter().map(|u| u.dr_fluc).collect::<Vec<_>>());
            Some(ThinnedMean {
                interval_tau: t.interval_tau,
                samples: t.samples,
                gamma_mech: g.mean,
                gamma_mech_sem: g.sem,
                dr_fluc: d.mean,
                dr_fluc_sem: d.sem,
            })
        })
        .collect()
}

fn first_revision() -> u32 {
    1
}

/// A number of the report, or NaN where it was not defined (JSON has no NaN: it was written as
/// null, say the SEM of Gamma_mech when no network percolates).
fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Whether `out/modulus.json` already holds this measurement: this scene, protocol (and its
/// revision), solver and network count.
pub fn is_measured(
    out: &Path,
    scene: &RunConfig,
    protocol: &ModulusProtocol,
    solver: Solver,
    seeds: u64,
) -> bool {
    ModulusReport::read(out).is_ok_and(|r| r.describes(scene, protocol, solver, seeds))
}

impl ModulusReport {
    /// Reads `DIR/modulus.json`.
    pub fn read(dir: &Path) -> Result<ModulusReport, String> {
        let path = dir.join(REPORT_FILE);
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Whether it describes exactly this measurement: this scene, protocol, protocol revision,
    /// solver and network count (what `--reuse` keeps).
    pub fn describes(
        &self,
        scene: &RunConfig,
        protocol: &ModulusProtocol,
        solver: Solver,
        seeds: u64,
    ) -> bool {
        self.scene == *scene
            && self.revision == MODULUS_REVISION
            && self.protocol == *protocol
            && self.solver == solver
            && self.n_seeds as u64 == seeds
    }
}

/// What a modulus point measures, and how.
pub struct ModulusPoint<'a> {
    /// The validated, unbreakable scene of the first network, its equilibration the
    /// protocol's.
    pub base: RunConfig,
    /// The protocol's lengths.
    pub protocol: ModulusProtocol,
    /// Networks: seeds base.seed, base.seed + 1, ...
    pub seeds: u64,
    /// A network read from a data file, measured instead of the first generated one (one
    /// network only; its result is not kept, since its contents are not compared).
    pub network_file: Option<Network>,
    /// Keep the scene's noise seed (one network with an explicit noise seed); otherwise each
    /// network's is derived from its seed.
    pub keep_noise_seed: bool,
    /// The solver.
    pub solver: Solver,
    /// The LAMMPS of `Solver::Lammps`.
    pub lammps: Option<&'a Lammps>,
    /// Networks at once.
    pub jobs: usize,
    /// Read back the networks already kept (native) and a modulus.json that holds this point.
    pub reuse: bool,
    /// Stops the networks under way (native at their next step, LAMMPS with its MPI ranks)
    /// when requested.
    pub stop: Option<&'a StopSignal>,
    /// Called once each network is done, for a progress bar.
    pub on_network_done: Option<&'a (dyn Fn() + Sync)>,
}

/// A modulus point that could not be measured.
#[derive(Debug, Error)]
pub enum ModulusPointError {
    /// The protocol refused or failed on a network.
    #[error(transparent)]
    Protocol(#[from] ModulusError),
    /// A network cannot be generated.
    #[error(transparent)]
    Lattice(#[from] LatticeError),
    /// The scene has no LAMMPS deck, or a deck cannot be written.
    #[error(transparent)]
    Deck(#[from] WriteDeckError),
    /// LAMMPS failed on a network's deck.
    #[error("{context}: {source}")]
    Lammps {
        /// Which network, where.
        context: String,
        /// What LAMMPS said.
        source: RunnerError,
    },
    /// A LAMMPS run's output cannot be read.
    #[error("{context}: {source}")]
    LammpsOutput {
        /// Which network, where.
        context: String,
        /// What is wrong with it.
        source: ModulusOutputError,
    },
    /// Stopped by a signal, LAMMPS (and its MPI ranks) with it.
    #[error(
        "{0}: stopped before it finished; run the same command again with --reuse (the finished \
         networks are kept)"
    )]
    Interrupted(String),
    /// A file of the point cannot be written.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

impl Interruption for ModulusPointError {
    fn is_interruption(&self) -> bool {
        matches!(self, ModulusPointError::Interrupted(_))
    }
}

impl<'a> ModulusPoint<'a> {
    /// The point of one network, `network`, for writing its deck ([`write_decks`]).
    pub fn deck_of(base: RunConfig, protocol: ModulusProtocol, network: Network) -> Self {
        ModulusPoint {
            base,
            protocol,
            seeds: 1,
            network_file: Some(network),
            keep_noise_seed: true,
            solver: Solver::Lammps,
            lammps: None,
            jobs: 1,
            reuse: false,
            stop: None,
            on_network_done: None,
        }
    }

    /// Whether `out/modulus.json` already holds this point ([`is_measured`]).
    pub fn is_measured_in(&self, out: &Path) -> bool {
        is_measured(out, &self.base, &self.protocol, self.solver, self.seeds)
    }
}

/// Measures the point's networks (`jobs` at a time) and writes `out/modulus.json`, through the
/// run-folder lifecycle (out/status.json).
pub fn measure_point(
    point: &ModulusPoint,
    out: &Path,
) -> Result<ModulusReport, FolderError<ModulusPointError>> {
    let on_interrupt = || OnInterrupt {
        reason: format!(
            "stopped by {}{}",
            point.stop.map_or("a signal", StopSignal::name),
            if point.lammps.is_some() {
                "; LAMMPS was stopped too"
            } else {
                ""
            }
        ),
        resume: "run the same command again with --reuse (the finished networks are kept)".into(),
        keep_checkpoint: false,
    };
    run_in_folder(out, on_interrupt, || measure_networks(point, out))
}

fn measure_networks(point: &ModulusPoint, out: &Path) -> Result<ModulusReport, ModulusPointError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(point.jobs.max(1))
        .build()
        .map_err(|e| ModulusPointError::Write {
            path: out.to_path_buf(),
            source: io::Error::other(e),
        })?;
    let results: Vec<Result<(ModulusRun, f64), ModulusPointError>> = pool.install(|| {
        (0..point.seeds)
            .into_par_iter()
            .map(|k| {
                if point.stop.is_some_and(StopSignal::requested) {
                    let context = format!("network seed {}", point.base.seed + k);
                    return Err(ModulusPointError::Interrupted(context));
                }
                let result = measure_network(point, k, out);
                if let Some(done) = point.on_network_done {
                    done();
                }
                result
            })
            .collect()
    });
    let mut runs = Vec::new();
    let mut non_percolating = Vec::new();
    let mut network_seconds = 0.0;
    for r in results {
        match r {
            Ok((run, seconds)) => {
                runs.push(run);
                network_seconds += seconds;
            }
            Err(ModulusPointError::Protocol(ModulusError::NothingPercolates { seed, .. })) => {
                non_percolating.push(seed)
            }
            Err(e) => return Err(e),
        }
    }
    let mut moduli: Vec<f64> = runs.iter().map(|r| r.youngs_modulus).collect();
    moduli.extend(non_percolating.iter().map(|_| 0.0));
    let of = |f: fn(&ModulusRun) -> f64| mean_sem(&runs.iter().map(f).collect::<Vec<_>>());
    let e = mean_sem(&moduli);
    let (g, d, u) = (
        of(|r| r.gamma_mech),
        of(|r| r.dr_fluc),
        of(|r| r.rest_displacement),
    );
    let report = ModulusReport {
        scene: point.base.clone(),
        protocol: point.protocol,
        revision: MODULUS_REVISION,
        solver: point.solver,
        lammps_version: point
            .lammps
            .and(runs.first())
            .and_then(|r| lammps_version_in(&lammps_folder(out, r.seed))),
        n_seeds: point.seeds as usize,
        youngs_modulus: e.mean,
        youngs_modulus_sem: e.sem,
        gamma_mech: g.mean,
        gamma_mech_sem: g.sem,
        dr_fluc: d.mean,
        dr_fluc_sem: d.sem,
        rest_displacement: u.mean,
        rest_displacement_sem: u.sem,
        n_nodes_pruned: of(|r| r.n_nodes_pruned as f64).mean,
        n_bonds_pruned: of(|r| r.n_bonds_pruned as f64).mean,
        non_percolating_seeds: non_percolating,
        thinned: thinned_means(&runs),
        network_seconds,
        vector_unit: (point.solver == Solver::Native)
            .then(|| crate::simd::Isa::detect().name().to_string()),
        runs,
        springnet_version: env!("CARGO_PKG_VERSION").into(),
    };
    let path = out.join(REPORT_FILE);
    let text = serde_json::to_string_pretty(&report).expect("report serialises") + "\n";
    write_atomic(&path, text.as_bytes())
        .map_err(|source| ModulusPointError::Write { path, source })?;
    Ok(report)
}

/// Network `k` of the point: its result and the core-seconds it took.
fn measure_network(
    point: &ModulusPoint,
    k: u64,
    out: &Path,
) -> Result<(ModulusRun, f64), ModulusPointError> {
    let cfg = network_scene(&point.base, k, point.keep_noise_seed);
    let network = match (&point.network_file, k) {
        (Some(net), 0) => net.clone(),
        _ => Network::triangular(cfg.size, cfg.p, cfg.seed)?,
    };
    match point.lammps {
        Some(lammps) => timed(lammps.np, || {
            measure_in_lammps(&cfg, &network, &point.protocol, lammps, out, point.stop)
        }),
        // A data file's contents are not compared, so its network is not kept.
        None if point.network_file.is_some() => timed(cfg.threads.max(1), || {
            measure_native(&cfg, &network, &point.protocol, point.stop)
        }),
        None => measure_kept(
            &cfg,
            &network,
            &point.protocol,
            out,
            point.reuse,
            point.stop,
        ),
    }
}

/// The scene of network `k` of a point: its seed and (unless kept) its noise seed.
fn network_scene(base: &RunConfig, k: u64, keep_noise_seed: bool) -> RunConfig {
    let mut cfg = base.clone();
    cfg.seed = base.seed + k;
    if !keep_noise_seed {
        cfg.noise_seed = derived_noise_seed(cfg.seed);
    }
    cfg
}

/// `f`'s result with its core-seconds: wall seconds times `cores`.
fn timed(
    cores: usize,
    f: impl FnOnce() -> Result<ModulusRun, ModulusPointError>,
) -> Result<(ModulusRun, f64), ModulusPointError> {
    let started = std::time::Instant::now();
    f().map(|run| (run, started.elapsed().as_secs_f64() * cores as f64))
}

/// Where the native protocol keeps network `seed`'s result.
fn native_file(out: &Path, seed: u64) -> PathBuf {
    out.join("native").join(format!("seed_{seed:04}.json"))
}

/// `DIR/native/seed_NNNN.json`: one generated network's result, written as soon as it is
/// measured, so that a run stopped part-way loses no finished network.
#[derive(Serialize, Deserialize)]
struct KeptNetwork {
    /// The network's own scene (its seed and noise seed).
    scene: RunConfig,
    protocol: ModulusProtocol,
    revision: u32,
    /// The measurement's core-seconds.
    core_seconds: f64,
    /// None: nothing percolates after pruning (E = 0).
    run: Option<ModulusRun>,
}

/// The native protocol on generated network `cfg.seed`, kept in [`native_file`]; under `reuse`
/// a kept result of the same scene, protocol and revision is read back instead of measured
/// again (with its core-seconds, the cost of the answer).
fn measure_kept(
    cfg: &RunConfig,
    network: &Network,
    protocol: &ModulusProtocol,
    out: &Path,
    reuse: bool,
    stop: Option<&StopSignal>,
) -> Result<(ModulusRun, f64), ModulusPointError> {
    let path = native_file(out, cfg.seed);
    let percolates = |run: Option<ModulusRun>| {
        run.ok_or(ModulusPointError::Protocol(
            ModulusError::NothingPercolates {
                seed: cfg.seed,
                p: cfg.p,
            },
        ))
    };
    if reuse {
        if let Some(kept) = read_kept(&path).filter(|k| {
            k.scene == *cfg && k.protocol == *protocol && k.revision == MODULUS_REVISION
        }) {
            return percolates(kept.run).map(|run| (run, kept.core_seconds));
        }
    }
    let started = std::time::Instant::now();
    let run = match measure_native(cfg, network, protocol, stop) {
        Ok(run) => Some(run),
        Err(ModulusPointError::Protocol(ModulusError::NothingPercolates { .. })) => None,
        Err(e) => return Err(e),
    };
    let core_seconds = started.elapsed().as_secs_f64() * cfg.threads.max(1) as f64;
    let record = KeptNetwork {
        scene: cfg.clone(),
        protocol: *protocol,
        revision: MODULUS_REVISION,
        core_seconds,
        run,
    };
    let text = serde_json::to_string_pretty(&record).expect("a kept network serialises") + "\n";
    std::fs::create_dir_all(path.parent().expect("under out"))
        .and_then(|_| write_atomic(&path, text.as_bytes()))
        .map_err(|source| ModulusPointError::Write {
            path: path.clone(),
            source,
        })?;
    percolates(record.run).map(|run| (run, core_seconds))
}

/// The native protocol on one network, stopped when `stop` is requested.
fn measure_native(
    cfg: &RunConfig,
    network: &Network,
    protocol: &ModulusProtocol,
    stop: Option<&StopSignal>,
) -> Result<ModulusRun, ModulusPointError> {
    measure_until(cfg, network, protocol, stop.map(StopSignal::flag)).map_err(|e| match e {
        ModulusError::Interrupted { seed } => {
            ModulusPointError::Interrupted(format!("network seed {seed} (native)"))
        }
        other => other.into(),
    })
}

/// The network kept at `path`, if there is one that reads.
fn read_kept(path: &Path) -> Option<KeptNetwork> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// The protocol of `cfg` on `network` run by LAMMPS: the deck of the pruned network in
/// `out/lammps/seed_NNNN`, run there unless that folder already holds the outputs of the same
/// deck, then read back.
fn measure_in_lammps(
    cfg: &RunConfig,
    network: &Network,
    protocol: &ModulusProtocol,
    lammps: &Lammps,
    out: &Path,
    stop: Option<&StopSignal>,
) -> Result<ModulusRun, ModulusPointError> {
    let pruned = pruned_network(network);
    if pruned.bonds.is_empty() {
        return Err(ModulusError::NothingPercolates {
            seed: cfg.seed,
            p: cfg.p,
        }
        .into());
    }
    let deck = render_modulus(cfg, &pruned, protocol).map_err(WriteDeckError::from)?;
    let folder = lammps_folder(out, cfg.seed);
    let context = format!("network seed {} (LAMMPS in {})", cfg.seed, folder.display());
    let read_back = || {
        read_modulus_run(&folder, cfg.seed, &pruned, protocol, cfg.mu).map_err(|source| {
            ModulusPointError::LammpsOutput {
                context: context.clone(),
                source,
            }
        })
    };
    // LAMMPS writes its total wall time last: without it the run did not finish.
    let finished = std::fs::read_to_string(folder.join("log.lammps"))
        .is_ok_and(|log| log.contains("Total wall time"));
    if deck.is_in(&folder) && finished {
        if let Ok(run) = read_back() {
            return Ok(run);
        }
    }
    if stop.is_some_and(StopSignal::requested) {
        return Err(ModulusPointError::Interrupted(context));
    }
    let _ = std::fs::remove_dir_all(&folder);
    deck.write(&folder)?;
    match lammps.run_deck(&folder, stop.map(StopSignal::flag)) {
        Ok(_) => read_back(),
        Err(RunnerError::Interrupted { .. }) => Err(ModulusPointError::Interrupted(context)),
        Err(source) => Err(ModulusPointError::Lammps { context, source }),
    }
}

/// Where `--engine lammps` runs the deck of network `seed`.
fn lammps_folder(out: &Path, seed: u64) -> PathBuf {
    out.join("lammps").join(format!("seed_{seed:04}"))
}

/// The version LAMMPS printed when it ran the deck in `folder` ("29 Sep 2021 - Update 2").
fn lammps_version_in(folder: &Path) -> Option<String> {
    version_of_output(&std::fs::read_to_string(folder.join("lmp.out")).ok()?)
}

/// Writes the LAMMPS decks of the point, one per network on its pruned network: into `dir` for
/// one network, into `dir/seed_NNNN` for several. Returns how many were written.
pub fn write_decks(point: &ModulusPoint, dir: &Path) -> Result<u64, ModulusPointError> {
    for k in 0..point.seeds {
        let cfg = network_scene(&point.base, k, point.seeds == 1);
        let network = match (&point.network_file, k) {
            (Some(net), 0) => net.clone(),
            _ => Network::triangular(cfg.size, cfg.p, cfg.seed)?,
        };
        let pruned = pruned_network(&network);
        if pruned.bonds.is_empty() {
            return Err(ModulusError::NothingPercolates {
                seed: cfg.seed,
                p: cfg.p,
            }
            .into());
        }
        let folder = if point.seeds > 1 {
            dir.join(format!("seed_{:04}", cfg.seed))
        } else {
            dir.to_path_buf()
        };
        render_modulus(&cfg, &pruned, &point.protocol)
            .map_err(WriteDeckError::from)?
            .write(&folder)?;
    }
    Ok(point.seeds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::modulus::ModulusTimes;
    use crate::scene::Scene;

    #[test]
    fn a_report_whose_means_are_undefined_reads_back_and_describes_its_measurement() {
        // Nothing percolates: Gamma_mech's and dr_fluc's means are NaN, written as null.
        let scene = Scene::default_scene().validate().unwrap();
        let protocol = ModulusTimes::PAPER.protocol(scene.dt);
        let report = ModulusReport {
            scene: scene.clone(),
            protocol,
            revision: MODULUS_REVISION,
            solver: Solver::Native,
            lammps_version: None,
            n_seeds: 1,
            youngs_modulus: 0.0,
            youngs_modulus_sem: 0.0,
            gamma_mech: f64::NAN,
            gamma_mech_sem: f64::NAN,
            dr_fluc: f64::NAN,
            dr_fluc_sem: f64::NAN,
            rest_displacement: f64::NAN,
            rest_displacement_sem: f64::NAN,
            n_nodes_pruned: f64::NAN,
            n_bonds_pruned: f64::NAN,
            non_percolating_seeds: vec![1],
            thinned: Vec::new(),
            network_seconds: 0.5,
            vector_unit: Some("portable".into()),
            runs: Vec::new(),
            springnet_version: "test".into(),
        };
        let text = serde_json::to_string_pretty(&report).unwrap();
        assert!(text.contains("\"gamma_mech\": null") && text.contains("\"engine\": \"native\""));
        let back: ModulusReport = serde_json::from_str(&text).unwrap();
        assert!(back.gamma_mech.is_nan() && back.dr_fluc_sem.is_nan());
        assert!(back.describes(&scene, &protocol, Solver::Native, 1));
        assert!(!back.describes(&scene, &protocol, Solver::Lammps, 1));
        assert!(!back.describes(&scene, &protocol, Solver::Native, 2));
    }
}
