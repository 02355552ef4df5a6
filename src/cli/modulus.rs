//! `springnet modulus`: the linear protocol (Young's modulus, Gamma_mech, dr_fluc) on the pruned
//! network, over one or more network seeds, into `DIR/modulus.json`, natively or in LAMMPS.

use super::args::SceneArgs;
use super::run::prepare;
use super::{progress_bar, Failure};
use clap::Args;
use springnet::lammps::runner::Lammps;
use springnet::protocol::modulus::{ModulusError, ModulusTimes};
use springnet::rundir::{FolderError, StopSignal};
use springnet::study::modulus_point::{
    is_measured, measure_point, write_decks, ModulusPoint, ModulusPointError, REPORT_FILE,
};
use springnet::study::Solver;
use springnet::workflow::modulus::{modulus_spec, ModulusSpec};
use std::path::PathBuf;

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
    pub engine: Solver,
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
    let layered = scene.scene().map_err(Failure::input)?;
    layered
        .refuse_quasistatic("modulus")
        .map_err(Failure::input)?;
    let noise_seed = layered.noise_seed;
    if args.seeds > 1 {
        scene
            .scene()
            .and_then(|s| s.refuse_noise_seed("modulus over several networks"))
            .map_err(Failure::input)?;
    }
    let prepared = prepare(&scene, args.network.as_deref(), args.force)?;
    let times = ModulusTimes {
        equilibrate_tau: args.scene.equilibrate.unwrap_or(100.0),
        average_tau: args.average,
        strain: args.strain,
        sample_interval_tau: args.sample_interval,
    };
    let ModulusSpec {
        base,
        protocol,
        network_file,
    } = modulus_spec(prepared, &times, args.sample_every, args.seeds).map_err(Failure::input)?;
    if let (true, None, Some(out)) = (args.reuse, &args.deck, &args.out) {
        if is_measured(out, &base, &protocol, args.engine, args.seeds) {
            if !args.quiet {
                eprintln!(
                    "{} already holds this protocol over {} network(s): kept (--reuse)",
                    out.join(REPORT_FILE).display(),
                    args.seeds
                );
            }
            return Ok(());
        }
    }
    let lammps = match args.engine {
        Solver::Lammps if args.deck.is_none() => {
            Some(Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?)
        }
        Solver::Native if args.np > 1 || args.lmp.is_some() => {
            return Err(Failure::input(anyhow::anyhow!(
                "--np and --lmp are for --engine lammps"
            )));
        }
        _ => None,
    };
    // SIGINT / SIGTERM stop the networks under way (LAMMPS with its MPI ranks); the finished
    // ones are kept, and running the same command again measures the others.
    let stop = Some(StopSignal::install().map_err(Failure::input)?);
    let cores = springnet::study::machine::cores();
    let bar = progress_bar(args.quiet || args.deck.is_some(), args.seeds, "networks");
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let point = ModulusPoint {
        keep_noise_seed: noise_seed.is_some() && args.seeds == 1,
        network_file,
        base,
        protocol,
        seeds: args.seeds,
        solver: args.engine,
        lammps: lammps.as_ref(),
        jobs: args
            .jobs
            .unwrap_or(cores / lammps.as_ref().map_or(1, |l| l.np))
            .max(1),
        reuse: args.reuse,
        stop: stop.as_ref(),
        on_network_done: Some(&tick),
    };
    if let Some(dir) = &args.deck {
        let written = write_decks(&point, dir).map_err(Failure::input)?;
        if !args.quiet {
            eprintln!(
                "wrote {written} modulus deck(s) under {}; run each with: lmp -in {}",
                dir.display(),
                springnet::lammps::deck::INPUT_FILE
            );
        }
        return Ok(());
    }
    let out = args
        .out
        .clone()
        .expect("clap requires --out without --deck");
    let report = measure_point(&point, &out).map_err(|e| point_failure(e, stop.as_ref()))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if !args.quiet {
        eprintln!(
            "E = {:.5} +- {:.5} (mu), Gamma_mech = {:.4}, dr_fluc = {:.3e} over {} network(s); {}",
            report.youngs_modulus,
            report.youngs_modulus_sem,
            report.gamma_mech,
            report.dr_fluc,
            report.n_seeds,
            out.join(REPORT_FILE).display()
        );
        for t in &report.thinned {
            eprintln!(
                "  sampled every {} tau ({} samples): Gamma_mech = {:.4} +- {:.4}",
                t.interval_tau, t.samples, t.gamma_mech, t.gamma_mech_sem
            );
        }
    }
    Ok(())
}

/// The exit code of a modulus point that was not measured: 130 / 143 when stopped, 3 when the
/// integration became unstable, 2 otherwise (bad input, or a failed LAMMPS run, as everywhere).
pub fn point_failure(e: FolderError<ModulusPointError>, stop: Option<&StopSignal>) -> Failure {
    match (e, stop) {
        (FolderError::Work(e @ ModulusPointError::Interrupted(_)), Some(stop)) => {
            let context = format!("stopped by {}", stop.name());
            Failure::stopped(stop, anyhow::Error::new(e).context(context))
        }
        (FolderError::Work(e @ ModulusPointError::Protocol(ModulusError::Unstable { .. })), _) => {
            Failure::numerical(e)
        }
        (other, _) => Failure::input(other),
    }
}
