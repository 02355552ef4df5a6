//! `springnet lammps`: write the deck, run LAMMPS on it, and turn its output into the files
//! `springnet run` writes (trace.csv, broken.csv, summary.json, status.json).

use super::args::SceneArgs;
use super::deck::write_deck;
use super::run::prepare;
use super::signals::Signals;
use super::{Exit, Failure};
use anyhow::Context;
use clap::Args;
use springnet::lammps::deck::TRACE_FILE;
use springnet::lammps::output::{read_trace_txt, to_run_files};
use springnet::lammps::runner::{Lammps, RunnerError};
use springnet::network::Network;
use springnet::observe::files::CsvLog;
use springnet::rundir::{self, Status, Summary};
use springnet::scene::RunConfig;
use std::path::{Path, PathBuf};

/// Flags of `springnet lammps`.
#[derive(Args, Debug)]
pub struct LammpsArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Use this LAMMPS data file instead of a generated lattice.
    #[arg(long, value_name = "FILE")]
    pub network: Option<PathBuf>,
    /// MPI ranks (1 = serial lmp; more runs under mpirun).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub np: usize,
    /// The LAMMPS executable [default: lmp on the PATH].
    #[arg(long, value_name = "PATH")]
    pub lmp: Option<PathBuf>,
    /// Write a deck even for a timestep far above the stability limit.
    #[arg(long)]
    pub force: bool,
    /// No progress or summary message.
    #[arg(long)]
    pub quiet: bool,
    /// Output folder: the deck, LAMMPS's log, and the run files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs a prepared scene through LAMMPS into `out`, stopping LAMMPS when `signals` reports SIGINT
/// or SIGTERM: status.json then says interrupted (rerunning the command starts the run again), and the exit code is 130 / 143.
pub fn run_lammps_until(
    cfg: &RunConfig,
    network: &Network,
    lammps: &Lammps,
    out: &Path,
    signals: Option<&Signals>,
) -> Result<Summary, Failure> {
    write_deck(cfg, network, out)?;
    rundir::write_status(out, &Status::Running).map_err(Failure::input)?;
    let fail = |e: anyhow::Error| {
        let _ = rundir::write_status(
            out,
            &Status::Failed {
                reason: format!("{e:#}"),
            },
        );
        Failure::input(e)
    };
    let (timing, frames) = match lammps.run_until(out, signals.map(Signals::stop)) {
        Ok(done) => done,
        Err(RunnerError::Interrupted { .. }) => {
            let signal = signals.map_or("a signal", Signals::name);
            let _ = rundir::write_status(
                out,
                &Status::Interrupted {
                    reason: format!("stopped by {signal}; LAMMPS was stopped too"),
                    resume: "run the same command again".into(),
                },
            );
            return Err(Failure {
                exit: signals.map_or(Exit::Interrupted, Signals::exit),
                error: anyhow::anyhow!(
                    "stopped by {signal}: LAMMPS was stopped; {} says interrupted",
                    out.join("status.json").display()
                ),
            });
        }
        Err(e) => return Err(fail(e.into())),
    };
    let rows = read_trace_txt(&out.join(TRACE_FILE), cfg).map_err(|e| fail(e.into()))?;
    let (rows, broken, failure) =
        to_run_files(cfg, network, rows, &frames).map_err(|e| fail(anyhow::anyhow!(e)))?;
    let write = || -> anyhow::Result<()> {
        let mut trace = CsvLog::create(&out.join("trace.csv"))?;
        for r in &rows {
            trace.row(r)?;
        }
        trace.flush()?;
        if broken.is_empty() {
            std::fs::write(out.join("broken.csv"), "step,strain,bond,i,j\n")?;
        } else {
            let mut b = CsvLog::create(&out.join("broken.csv"))?;
            for r in &broken {
                b.row(r)?;
            }
            b.flush()?;
        }
        Ok(())
    };
    write()
        .with_context(|| format!("writing the run files in {}", out.display()))
        .map_err(fail)?;
    let steps = cfg.equilibrate_steps + cfg.deform_steps;
    let mut summary = rundir::summarise(
        "lammps",
        cfg,
        network.n_nodes(),
        network.bonds.len(),
        &rows,
        failure,
        timing.loop_seconds,
        steps,
    );
    summary.wall_seconds = timing.loop_seconds;
    summary.lammps_version = timing.version.clone();
    rundir::write_summary(out, &summary).map_err(|e| fail(e.into()))?;
    rundir::write_status(out, &Status::Finished).map_err(|e| fail(e.into()))?;
    Ok(summary)
}

/// `springnet lammps`.
pub fn main(args: LammpsArgs) -> Result<(), Failure> {
    let (cfg, network) = prepare(&args.scene, args.network.as_deref(), args.force)?;
    let lammps = Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?;
    let signals = Signals::install().map_err(Failure::input)?;
    let summary = run_lammps_until(&cfg, &network, &lammps, &args.out, Some(&signals))?;
    if args.quiet {
        return Ok(());
    }
    eprintln!(
        "LAMMPS {} ({} rank{}): peak stress {:.5} at strain {:.4}; {:.2} ns per atom-step (LAMMPS loop time); outputs in {}",
        summary.lammps_version.as_deref().unwrap_or("(version not printed)"),
        lammps.np,
        if lammps.np > 1 { "s" } else { "" },
        summary.descriptors.peak_stress.unwrap_or(f64::NAN),
        summary.descriptors.peak_strain.unwrap_or(f64::NAN),
        summary.ns_per_atom_step,
        args.out.display()
    );
    Ok(())
}
