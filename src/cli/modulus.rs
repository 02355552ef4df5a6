//! `springnet modulus`: the linear protocol (Young's modulus, Gamma_mech, dr_fluc) on the pruned
//! network, over one or more network seeds, into `DIR/modulus.json`, natively or in LAMMPS.

use super::args::SceneArgs;
use super::run::prepare;
use super::{progress_bar, Failure};
use anyhow::Context;
use clap::Args;
use rayon::prelude::*;
use serde::Serialize;
use springnet::compare::stats::mean_sem;
use springnet::lammps::deck::{DATA_FILE, INPUT_FILE};
use springnet::lammps::modulus_deck::render_modulus;
use springnet::lammps::modulus_output::read_modulus_run;
use springnet::lammps::runner::{version_of_output, Lammps, RunnerError};
use springnet::network::Network;
use springnet::observe::files::write_atomic;
use springnet::protocol::modulus::{
    measure, pruned_network, ModulusError, ModulusProtocol, ModulusRun, MODULUS_REVISION,
};
use springnet::rundir::StopSignal;
use springnet::scene::{derived_noise_seed, RunConfig};
use springnet::study::sweep::SweepEngine;
use std::path::{Path, PathBuf};

/// Flags of `springnet modulus`. `--equilibrate` (a scene flag) here means the equilibration at
/// each strain, default 100 tau.
#[derive(Args, Debug)]
pub struct ModulusArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Use this LAMMPS data file instead of a generated lattice (one network only).
    #[arg(long, value_name = "FILE")]
    pub network: Option<PathBuf>,
    /// Averaging time at each strain, tau.
    #[arg(long, default_value_t = 1900.0, value_name = "TAU")]
    pub average: f64,
    /// The applied strain.
    #[arg(
        long,
        default_value_t = 0.015,
        value_name = "S",
        allow_hyphen_values = true
    )]
    pub strain: f64,
    /// Number of networks (seeds --seed, --seed + 1, ...).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub seeds: u64,
    /// Time between samples of stress and positions, tau (the step count, rounded, follows --dt).
    #[arg(long, default_value_t = springnet::protocol::modulus::SAMPLE_INTERVAL_TAU, value_name = "TAU", conflicts_with = "sample_every")]
    pub sample_interval: f64,
    /// Steps between samples: an explicit override of --sample-interval that does not follow --dt.
    #[arg(long, value_name = "N")]
    pub sample_every: Option<u64>,
    /// Networks at once [default: the number of cores, divided by --np with --engine lammps].
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Solver: the native protocol, or LAMMPS on the protocol's deck (one deck per network
    /// under DIR/lammps/seed_NNNN, kept with LAMMPS's outputs and reused when run again).
    #[arg(long, value_enum, default_value = "native")]
    pub engine: SweepEngine,
    /// The LAMMPS executable (--engine lammps) [default: lmp on the PATH].
    #[arg(long, value_name = "PATH")]
    pub lmp: Option<PathBuf>,
    /// MPI ranks of each LAMMPS run (--engine lammps).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub np: usize,
    /// Run even with a timestep far above the stability limit.
    #[arg(long)]
    pub force: bool,
    /// No progress bar or summary line.
    #[arg(long)]
    pub quiet: bool,
    /// Keep DIR/modulus.json and run nothing if it already holds this scene, protocol (and its
    /// revision), engine and number of networks (how `reproduce` resumes a figure); else reuse
    /// the networks of this scene and protocol already finished (native: DIR/native/seed_NNNN.json,
    /// written as each network finishes; LAMMPS: its outputs, reused with or without this flag).
    /// Generated networks only: a data file's contents are not compared.
    #[arg(long, conflicts_with = "network")]
    pub reuse: bool,
    /// Write the LAMMPS deck of the protocol (pruned network.data + in.springnet) into DIR
    /// instead of running (one deck per seed, in DIR/seed_NNNN, with --seeds above 1).
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub deck: Option<PathBuf>,
    /// Output folder: modulus.json, and each generated network's result in native/seed_NNNN.json
    /// (--engine native) or its LAMMPS run in lammps/seed_NNNN/.
    #[arg(long, value_name = "DIR", required_unless_present = "deck")]
    pub out: Option<PathBuf>,
}

/// `modulus.json`.
#[derive(Serialize)]
struct ModulusReport {
    scene: RunConfig,
    protocol: ModulusProtocol,
    /// [`MODULUS_REVISION`] of the code that measured it.
    revision: u32,
    /// The solver that ran the protocol.
    engine: SweepEngine,
    /// LAMMPS's version line (--engine lammps).
    #[serde(skip_serializing_if = "Option::is_none")]
    lammps_version: Option<String>,
    n_seeds: usize,
    /// Mean E over all seeds (a network with nothing percolating counts as E = 0).
    youngs_modulus: f64,
    youngs_modulus_sem: f64,
    /// The other averages are over the networks that percolate.
    gamma_mech: f64,
    gamma_mech_sem: f64,
    dr_fluc: f64,
    dr_fluc_sem: f64,
    rest_displacement: f64,
    rest_displacement_sem: f64,
    n_nodes_pruned: f64,
    n_bonds_pruned: f64,
    non_percolating_seeds: Vec<u64>,
    /// Core-seconds of the networks' measurements: each network's wall seconds times the
    /// cores it used (its threads, or LAMMPS's MPI ranks), summed. A native network read back
    /// from native/ counts the core-seconds it was measured in; a LAMMPS network whose outputs
    /// were reused counts only the reading.
    network_seconds: f64,
    /// The vector unit of the native spring kernels ("avx2", ...; --engine native). Their last
    /// bits depend on it, so the same seeds on another one give other draws of the same
    /// ensemble: at T* >= 1e-4 figure 2's points then differ within their SEMs.
    #[serde(skip_serializing_if = "Option::is_none")]
    vector_unit: Option<&'static str>,
    runs: Vec<ModulusRun>,
    springnet_version: &'static str,
}

/// `springnet modulus`.
pub fn main(args: ModulusArgs) -> Result<(), Failure> {
    if let Some(lambda) = args.scene.lambda {
        return Err(Failure::input(anyhow::anyhow!(
            "--lambda {lambda}: the linear protocol breaks no bond (its scene is unbreakable)"
        )));
    }
    // Nothing breaks here, whatever the scene file says: no melting warning, no break checks.
    let scene = SceneArgs {
        unbreakable: true,
        ..args.scene.clone()
    };
    let (mut base, file_network) = prepare(&scene, args.network.as_deref(), args.force)?;
    if args.seeds == 0 || (args.network.is_some() && args.seeds > 1) {
        return Err(Failure::input(anyhow::anyhow!(
            "--seeds {}: give at least 1, and only 1 with --network (a data file is one network)",
            args.seeds
        )));
    }
    if !(args.strain.is_finite() && args.strain != 0.0 && args.strain.abs() < 0.5) {
        return Err(Failure::input(anyhow::anyhow!(
            "--strain {}: give a small non-zero strain such as 0.015",
            args.strain
        )));
    }
    if !(args.sample_interval > 0.0 && args.sample_interval.is_finite()) {
        return Err(Failure::input(anyhow::anyhow!(
            "--sample-interval {}: give a positive time in tau",
            args.sample_interval
        )));
    }
    if !(args.average > 0.0 && args.average.is_finite()) {
        return Err(Failure::input(anyhow::anyhow!(
            "--average {}: give a positive averaging time in tau",
            args.average
        )));
    }
    let equilibrate = args.scene.equilibrate.unwrap_or(100.0);
    let steps = |tau: f64| (tau / base.dt).round() as u64;
    let protocol = ModulusProtocol {
        equilibrate_steps: steps(equilibrate),
        average_steps: steps(args.average).max(1),
        strain: args.strain,
        sample_every: args
            .sample_every
            .unwrap_or_else(|| springnet::scene::steps_of(args.sample_interval, base.dt))
            .max(1),
    };
    if protocol.average_steps < protocol.sample_every {
        return Err(Failure::input(anyhow::anyhow!(
            "--average {} tau is shorter than one sample interval ({} steps of dt = {}): nothing would be averaged; give a longer --average or a shorter --sample-interval",
            args.average, protocol.sample_every, base.dt
        )));
    }
    base.equilibrate_steps = protocol.equilibrate_steps;
    if let Some(dir) = &args.deck {
        return write_decks(&base, file_network, args.seeds, &protocol, dir, args.quiet);
    }
    let out = args
        .out
        .clone()
        .expect("clap requires --out without --deck");
    if args.reuse
        && holds(
            &out.join("modulus.json"),
            &base,
            &protocol,
            args.engine,
            args.seeds,
        )
    {
        if !args.quiet {
            eprintln!(
                "{} already holds this protocol over {} network(s): kept (--reuse)",
                out.join("modulus.json").display(),
                args.seeds
            );
        }
        return Ok(());
    }
    let lammps = match args.engine {
        SweepEngine::Lammps => {
            Some(Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?)
        }
        SweepEngine::Native if args.np > 1 || args.lmp.is_some() => {
            return Err(Failure::input(anyhow::anyhow!(
                "--np and --lmp are for --engine lammps"
            )));
        }
        SweepEngine::Native => None,
    };
    // LAMMPS runs are stopped with their MPI ranks on SIGINT / SIGTERM; a native run just ends.
    let signals = lammps
        .as_ref()
        .map(|_| StopSignal::install())
        .transpose()
        .map_err(Failure::input)?;
    let explicit_noise_seed = args.scene.noise_seed.is_some() && args.seeds == 1;
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let jobs = args
        .jobs
        .unwrap_or(cores / lammps.as_ref().map_or(1, |l| l.np))
        .max(1);
    let bar = progress_bar(args.quiet, args.seeds, "networks");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(Failure::input)?;
    let results: Vec<Result<(ModulusRun, f64), SeedFailure>> = pool.install(|| {
        (0..args.seeds)
            .into_par_iter()
            .map(|k| {
                let mut cfg = base.clone();
                cfg.seed = base.seed + k;
                if !explicit_noise_seed {
                    cfg.noise_seed = derived_noise_seed(cfg.seed);
                }
                let network = match (&file_network, k) {
                    (net, 0) => net.clone(),
                    _ => Network::triangular(cfg.size, cfg.p, cfg.seed).expect("validated lattice"),
                };
                let r = match &lammps {
                    Some(lammps) => timed(lammps.np, || {
                        measure_in_lammps(
                            &cfg,
                            &network,
                            &protocol,
                            lammps,
                            &out,
                            signals.as_ref().expect("installed with --engine lammps"),
                        )
                    }),
                    // A data file's contents are not compared, so its network is not kept.
                    None if args.network.is_some() => timed(cfg.threads.max(1), || {
                        measure(&cfg, &network, &protocol).map_err(SeedFailure::Protocol)
                    }),
                    None => measure_kept(&cfg, &network, &protocol, &out, args.reuse),
                };
                if let Some(b) = &bar {
                    b.inc(1);
                }
                r
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut runs = Vec::new();
    let mut non_percolating = Vec::new();
    let mut network_seconds = 0.0;
    for r in results {
        match r {
            Ok((run, seconds)) => {
                runs.push(run);
                network_seconds += seconds;
            }
            Err(SeedFailure::Protocol(ModulusError::NothingPercolates { seed, .. })) => {
                non_percolating.push(seed)
            }
            Err(SeedFailure::Protocol(e @ ModulusError::Unstable { .. })) => {
                return Err(Failure::numerical(e))
            }
            Err(SeedFailure::Protocol(e)) => return Err(Failure::input(e)),
            Err(SeedFailure::Lammps(e)) => return Err(Failure::numerical(e)),
            Err(SeedFailure::Input(e)) => return Err(Failure::input(e)),
            Err(SeedFailure::Interrupted(what)) => {
                let signals = signals.as_ref().expect("only LAMMPS runs are interrupted");
                return Err(Failure::stopped(signals, anyhow::anyhow!("{what}: stopped by {}; LAMMPS was stopped too; run the same command again (finished networks are reused)", signals.name())));
            }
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
        scene: base.clone(),
        protocol,
        revision: MODULUS_REVISION,
        engine: args.engine,
        lammps_version: lammps
            .as_ref()
            .and(runs.first())
            .and_then(|r| lammps_version_in(&lammps_folder(&out, r.seed))),
        n_seeds: args.seeds as usize,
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
        network_seconds,
        vector_unit: (args.engine == SweepEngine::Native)
            .then(|| springnet::simd::Isa::detect().name()),
        runs,
        springnet_version: env!("CARGO_PKG_VERSION"),
    };
    std::fs::create_dir_all(&out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(Failure::input)?;
    let path = out.join("modulus.json");
    let text = serde_json::to_string_pretty(&report).expect("report serialises") + "\n";
    write_atomic(&path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
        .map_err(Failure::input)?;
    if !args.quiet {
        eprintln!(
            "E = {:.5} +- {:.5} (mu), Gamma_mech = {:.4}, dr_fluc = {:.3e} over {} network(s); {}",
            report.youngs_modulus,
            report.youngs_modulus_sem,
            report.gamma_mech,
            report.dr_fluc,
            report.n_seeds,
            path.display()
        );
    }
    Ok(())
}

/// Whether the report at `path` is of exactly this scene, protocol, revision, engine and seed
/// count.
fn holds(
    path: &Path,
    scene: &RunConfig,
    protocol: &ModulusProtocol,
    engine: SweepEngine,
    seeds: u64,
) -> bool {
    let Some(v) = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
    else {
        return false;
    };
    let same = |key: &str, value: serde_json::Result<serde_json::Value>| {
        value.is_ok_and(|x| v.get(key) == Some(&x))
    };
    same("scene", serde_json::to_value(scene))
        && same("revision", serde_json::to_value(MODULUS_REVISION))
        && same("protocol", serde_json::to_value(protocol))
        && same("engine", serde_json::to_value(engine))
        && v.get("n_seeds").and_then(|n| n.as_u64()) == Some(seeds)
}

/// `f`'s result with its core-seconds: wall seconds times `cores`.
fn timed(
    cores: usize,
    f: impl FnOnce() -> Result<ModulusRun, SeedFailure>,
) -> Result<(ModulusRun, f64), SeedFailure> {
    let started = std::time::Instant::now();
    f().map(|run| (run, started.elapsed().as_secs_f64() * cores as f64))
}

/// Where the native protocol keeps network `seed`'s result.
fn native_file(out: &Path, seed: u64) -> PathBuf {
    out.join("native").join(format!("seed_{seed:04}.json"))
}

/// `DIR/native/seed_NNNN.json`: one generated network's result, written as soon as it is
/// measured, so that a run stopped part-way loses no finished network.
#[derive(Serialize)]
struct KeptNetwork<'a> {
    /// The network's own scene (its seed and noise seed).
    scene: &'a RunConfig,
    protocol: &'a ModulusProtocol,
    revision: u32,
    /// The measurement's core-seconds.
    core_seconds: f64,
    /// None: nothing percolates after pruning (E = 0).
    run: Option<&'a ModulusRun>,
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
) -> Result<(ModulusRun, f64), SeedFailure> {
    let path = native_file(out, cfg.seed);
    let percolates = |run: Option<ModulusRun>| {
        run.ok_or(SeedFailure::Protocol(ModulusError::NothingPercolates {
            seed: cfg.seed,
            p: cfg.p,
        }))
    };
    if reuse {
        if let Some((run, seconds)) = kept(&path, cfg, protocol) {
            return percolates(run).map(|run| (run, seconds));
        }
    }
    let started = std::time::Instant::now();
    let run = match measure(cfg, network, protocol) {
        Ok(run) => Some(run),
        Err(ModulusError::NothingPercolates { .. }) => None,
        Err(e) => return Err(SeedFailure::Protocol(e)),
    };
    let core_seconds = started.elapsed().as_secs_f64() * cfg.threads.max(1) as f64;
    let record = KeptNetwork {
        scene: cfg,
        protocol,
        revision: MODULUS_REVISION,
        core_seconds,
        run: run.as_ref(),
    };
    let text = serde_json::to_string_pretty(&record).expect("a kept network serialises") + "\n";
    std::fs::create_dir_all(path.parent().expect("under out"))
        .and_then(|_| write_atomic(&path, text.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))
        .map_err(SeedFailure::Input)?;
    percolates(run).map(|run| (run, core_seconds))
}

/// The result and core-seconds kept at `path` if it is of exactly this scene, protocol and
/// revision (None: anything else, or no such file).
fn kept(
    path: &Path,
    cfg: &RunConfig,
    protocol: &ModulusProtocol,
) -> Option<(Option<ModulusRun>, f64)> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let same = |key: &str, value: serde_json::Value| v.get(key) == Some(&value);
    let matches = same("scene", serde_json::to_value(cfg).ok()?)
        && same("protocol", serde_json::to_value(protocol).ok()?)
        && same("revision", MODULUS_REVISION.into());
    matches.then_some(())?;
    Some((
        serde_json::from_value(v.get("run")?.clone()).ok()?,
        v.get("core_seconds")?.as_f64()?,
    ))
}

/// Why one network gave no [`ModulusRun`].
enum SeedFailure {
    /// The protocol itself refused or failed (either engine).
    Protocol(ModulusError),
    /// LAMMPS failed on the deck, or its output cannot be read.
    Lammps(anyhow::Error),
    /// The scene has no LAMMPS deck (an integrator LAMMPS does not have), or its folder
    /// cannot be written.
    Input(anyhow::Error),
    /// Stopped by SIGINT or SIGTERM, LAMMPS (and its MPI ranks) with it.
    Interrupted(String),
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
    signals: &StopSignal,
) -> Result<ModulusRun, SeedFailure> {
    let pruned = pruned_network(network);
    if pruned.bonds.is_empty() {
        return Err(SeedFailure::Protocol(ModulusError::NothingPercolates {
            seed: cfg.seed,
            p: cfg.p,
        }));
    }
    let deck = render_modulus(cfg, &pruned, protocol).map_err(|e| SeedFailure::Input(e.into()))?;
    let folder = lammps_folder(out, cfg.seed);
    let read_back = || read_modulus_run(&folder, cfg.seed, &pruned, protocol, cfg.mu);
    let same_deck = [(DATA_FILE, &deck.data), (INPUT_FILE, &deck.input)]
        .iter()
        .all(|(name, text)| std::fs::read_to_string(folder.join(name)).is_ok_and(|t| &t == *text));
    // LAMMPS writes its total wall time last: without it the run did not finish.
    let finished = std::fs::read_to_string(folder.join("log.lammps"))
        .is_ok_and(|log| log.contains("Total wall time"));
    if same_deck && finished {
        if let Ok(run) = read_back() {
            return Ok(run);
        }
    }
    let context = format!("network seed {} (LAMMPS in {})", cfg.seed, folder.display());
    if signals.requested() {
        return Err(SeedFailure::Interrupted(context));
    }
    let failed = |e: anyhow::Error| SeedFailure::Lammps(e.context(context.clone()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder)
        .with_context(|| format!("creating {}", folder.display()))
        .map_err(SeedFailure::Input)?;
    for (name, text) in [(DATA_FILE, &deck.data), (INPUT_FILE, &deck.input)] {
        let path = folder.join(name);
        write_atomic(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
            .map_err(SeedFailure::Input)?;
    }
    match lammps.run_deck(&folder, Some(signals.flag())) {
        Ok(_) => read_back().map_err(|e| failed(e.into())),
        Err(RunnerError::Interrupted { .. }) => Err(SeedFailure::Interrupted(context)),
        Err(e) => Err(failed(e.into())),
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

/// The LAMMPS decks of the protocol, one per seed, on the pruned networks.
pub(crate) fn write_decks(
    base: &RunConfig,
    file_network: Network,
    seeds: u64,
    protocol: &ModulusProtocol,
    dir: &Path,
    quiet: bool,
) -> Result<(), Failure> {
    for k in 0..seeds {
        let mut cfg = base.clone();
        cfg.seed = base.seed + k;
        if seeds > 1 {
            cfg.noise_seed = derived_noise_seed(cfg.seed);
        }
        let network = if k == 0 {
            file_network.clone()
        } else {
            Network::triangular(cfg.size, cfg.p, cfg.seed).map_err(Failure::input)?
        };
        let pruned = pruned_network(&network);
        if pruned.bonds.is_empty() {
            return Err(Failure::input(ModulusError::NothingPercolates {
                seed: cfg.seed,
                p: cfg.p,
            }));
        }
        let deck = render_modulus(&cfg, &pruned, protocol).map_err(Failure::input)?;
        let folder = if seeds > 1 {
            dir.join(format!("seed_{:04}", cfg.seed))
        } else {
            dir.to_path_buf()
        };
        std::fs::create_dir_all(&folder)
            .with_context(|| format!("creating {}", folder.display()))
            .map_err(Failure::input)?;
        for (name, text) in [(DATA_FILE, &deck.data), (INPUT_FILE, &deck.input)] {
            let path = folder.join(name);
            write_atomic(&path, text.as_bytes())
                .with_context(|| format!("writing {}", path.display()))
                .map_err(Failure::input)?;
        }
    }
    if !quiet {
        eprintln!(
            "wrote {seeds} modulus deck(s) under {}; run each with: lmp -in {INPUT_FILE}",
            dir.display()
        );
    }
    Ok(())
}
