//! `springnet lammps`: write the deck, run LAMMPS on it, and turn its output into the files
//! `springnet run` writes (trace.csv, broken.csv, summary.json, status.json).

use super::args::{ProtocolFlag, SceneArgs};
use super::run::prepare;
use super::Failure;
use clap::Args;
use springnet::lammps::runner::Lammps;
use springnet::rundir::StopSignal;
use springnet::workflow::deck::{run_scene_in_lammps, LammpsFailure};
use std::path::{Path, PathBuf};

/// Flags of `springnet lammps`.
#[derive(Args, Debug)]
pub struct LammpsArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub protocol: ProtocolFlag,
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
    /// Replace a finished run in DIR (without it, a finished run there is refused, exit 2; an
    /// interrupted or failed one is run again from the start).
    #[arg(long)]
    pub overwrite: bool,
}

/// The exit code and message of a LAMMPS run folder that did not finish: 130 / 143 when
/// stopped (LAMMPS with it), 2 otherwise.
pub fn lammps_failure(e: LammpsFailure, stop: &StopSignal, out: &Path) -> Failure {
    let e = match e {
        LammpsFailure::Input(e) => return Failure::input(e),
        LammpsFailure::Run(e) => e,
    };
    if e.is_interruption() {
        return Failure::stopped(
            stop,
            anyhow::anyhow!(
                "stopped by {}: LAMMPS was stopped; {} says interrupted",
                stop.name(),
                out.join("status.json").display()
            ),
        );
    }
    Failure::input(e)
}

/// `springnet lammps`.
pub fn main(args: LammpsArgs) -> Result<(), Failure> {
    let scene = args.scene.with(&args.protocol);
    let prepared = prepare(&scene, args.network.as_deref(), args.force)?;
    let lammps = Lammps::locate(args.lmp.as_deref(), args.np).map_err(Failure::input)?;
    let stop = StopSignal::install().map_err(Failure::input)?;
    let summary = run_scene_in_lammps(&prepared, &lammps, &args.out, args.overwrite, Some(&stop))
        .map_err(|e| lammps_failure(e, &stop, &args.out))?;
    if args.quiet {
        return Ok(());
    }
    eprintln!(
        "LAMMPS {} ({} rank{}): peak stress {:.5} at strain {:.4}; {:.2} ns per atom-step (LAMMPS \
            loop time); outputs in {}",
        summary
            .lammps_version
            .as_deref()
            .unwrap_or("(version not printed)"),
        lammps.np,
        if lammps.np > 1 { "s" } else { "" },
        summary.descriptors.peak_stress.unwrap_or(f64::NAN),
        summary.descriptors.peak_strain.unwrap_or(f64::NAN),
        summary.ns_per_atom_step,
        args.out.display()
    );
    Ok(())
}
