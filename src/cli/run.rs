//! `springnet run`: one native simulation into a run folder.

use super::args::{ProtocolFlag, SceneArgs};
use super::{progress_callback, Failure};
use clap::Args;
use springnet::protocol::outcome::RunError;
use springnet::rundir::{self, FolderError, StopSignal, Summary};
use springnet::workflow::{
    self,
    run::{label, NetworkSource, Prepared, RunFailure, RunOptions},
};
use std::path::{Path, PathBuf};

/// Flags of `springnet run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub protocol: ProtocolFlag,
    /// Use this LAMMPS data file (atom_style bond) instead of a generated lattice.
    #[arg(long, value_name = "FILE")]
    pub network: Option<PathBuf>,
    /// Run even with a timestep far above the stability limit.
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Write DIR/checkpoint.bin every TAU of simulated time (0: only when interrupted)
    /// [default: 50 for runs longer than 200 tau, else 0].
    #[arg(long, value_name = "TAU", allow_hyphen_values = true)]
    pub checkpoint_every: Option<f64>,
    /// Continue the interrupted or killed run in DIR from its checkpoint (the scene comes from
    /// the checkpoint; no scene flags).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["network", "out"])]
    pub resume: Option<PathBuf>,
    /// Write LAMMPS dump snapshots (id type x y z ix iy iz) every N steps, a multiple of
    /// --thermo: DIR/dump.lammpstrj (deformation) and DIR/dump.equilibrate.lammpstrj, for OVITO
    /// or VMD.
    #[arg(long, value_name = "N", conflicts_with = "resume")]
    pub dump: Option<u64>,
    /// With --dump, also the intact bonds of each deformation frame as a LAMMPS dump local,
    /// DIR/dump.bonds.lammpstrj (atom ids, length, extension beyond the rupture length), which
    /// OVITO loads over network.data and dump.lammpstrj.
    #[arg(long, requires = "dump")]
    pub dump_bonds: bool,
    /// Write DIR/final.data, the network at the end of the run as a LAMMPS data file (positions
    /// wrapped into the final box, velocities, the intact bonds and their Bond Coeffs).
    #[arg(long)]
    pub write_final: bool,
    /// Write DIR/network.data, the network at the start as a LAMMPS data file (LAMMPS and OVITO
    /// read it); a --network run always writes it.
    #[arg(long, conflicts_with = "resume")]
    pub write_network: bool,
    /// Replace what DIR holds (a finished, failed or interrupted run) with a run from the start.
    /// Without it, an interrupted run of the same scene in DIR is resumed, and anything else
    /// there is refused (exit 2).
    #[arg(long, conflicts_with = "resume")]
    pub overwrite: bool,
    /// Output folder (created; trace.csv, broken.csv, summary.json, status.json).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
}

/// The validated scene and its network (generated, or read from `network` and held to the
/// scene), its warnings printed; a timestep above the stability limit refused unless `force`.
pub fn prepare(
    scene: &SceneArgs,
    network: Option<&Path>,
    force: bool,
) -> Result<Prepared, Failure> {
    let scene = scene.scene().map_err(Failure::input)?;
    let source = match network {
        Some(path) => NetworkSource::File(path.to_path_buf()),
        None => NetworkSource::Lattice,
    };
    let prepared = workflow::run::prepare(&scene, &source, force).map_err(Failure::input)?;
    for warning in &prepared.warnings {
        eprintln!("springnet: warning: {warning}");
    }
    Ok(prepared)
}

/// The exit code and message of a native run folder that did not finish: 130 / 143 and the
/// resume command when stopped, 3 (the trace so far kept) when unstable, 2 otherwise.
pub fn native_failure(e: RunFailure, stop: &StopSignal, out: &Path) -> Failure {
    let e = match e {
        RunFailure::Input(e) => return Failure::input(e),
        RunFailure::Run(e) => e,
    };
    match e {
        FolderError::Work(e @ RunError::StoppedQuasistatic { .. }) => {
            Failure::stopped(stop, anyhow::Error::new(e))
        }
        FolderError::Work(e @ RunError::Interrupted { .. }) => {
            let resume = format!("springnet run --resume {}", out.display());
            let context = format!("stopped by {}; continue with `{resume}`", stop.name());
            Failure::stopped(stop, anyhow::Error::new(e).context(context))
        }
        FolderError::Work(e @ (RunError::Unstable { .. } | RunError::Minimisation { .. })) => {
            Failure::numerical(
                anyhow::Error::new(e).context(format!("trace so far kept in {}", out.display())),
            )
        }
        other => Failure::input(other),
    }
}

/// `springnet run`.
pub fn main(args: RunArgs) -> Result<(), Failure> {
    let stop = StopSignal::install().map_err(Failure::input)?;
    let notice = |message: &str| eprintln!("springnet: {message}");
    let summary = match &args.resume {
        Some(dir) => {
            if args.scene != SceneArgs::default() || args.protocol != ProtocolFlag::default() {
                return Err(Failure::input(anyhow::anyhow!(
                    "--resume {}: the scene comes from the checkpoint; drop the scene flags \
                     (--size, --p, ...)",
                    dir.display()
                )));
            }
            let checkpoint = rundir::checkpoint_to_resume(dir).map_err(Failure::input)?;
            let file = rundir::read_network_note(dir)
                .ok()
                .flatten()
                .map(|note| note.path);
            let what = format!("{} (resumed)", label(file.as_deref(), &checkpoint.scene));
            let options = RunOptions {
                checkpoint_every: args.checkpoint_every,
                write_final: args.write_final,
                progress: progress_callback(args.quiet, checkpoint.scene.total_steps(), &what),
                stop: Some(&stop),
                notice: Some(&notice),
                ..RunOptions::default()
            };
            workflow::run::resume_in(dir, options).map_err(|e| native_failure(e, &stop, dir))?
        }
        None => {
            let out = args
                .out
                .as_deref()
                .expect("clap requires --out without --resume");
            let scene = args.scene.with(&args.protocol);
            let prepared = prepare(&scene, args.network.as_deref(), args.force)?;
            if prepared.cfg.aqs.is_some() {
                let flag = [
                    ("--dump", args.dump.is_some()),
                    ("--checkpoint-every", args.checkpoint_every.is_some()),
                ]
                .into_iter()
                .find_map(|(flag, given)| given.then_some(flag));
                if let Some(flag) = flag {
                    return Err(Failure::input(anyhow::anyhow!(
                        "{flag}: the quasi-static protocol (--protocol aqs) has no time steps to \
                         dump or checkpoint; its trace has a row per strain step"
                    )));
                }
            }
            let what = prepared.label();
            let options = RunOptions {
                checkpoint_every: args.checkpoint_every,
                dump: args.dump,
                dump_bonds: args.dump_bonds,
                write_network: args.write_network,
                write_final: args.write_final,
                overwrite: args.overwrite,
                progress: progress_callback(args.quiet, prepared.cfg.total_steps(), &what),
                stop: Some(&stop),
                notice: Some(&notice),
            };
            workflow::run::run_into(prepared, out, options)
                .map_err(|e| native_failure(e, &stop, out))?
        }
    };
    let out = args
        .resume
        .as_deref()
        .or(args.out.as_deref())
        .expect("one of the two");
    finish(&summary, out, args.quiet)
}

/// The closing line of a finished run.
fn finish(summary: &Summary, out: &Path, quiet: bool) -> Result<(), Failure> {
    if !quiet {
        eprintln!("{}; outputs in {}", describe(summary), out.display());
    }
    Ok(())
}

/// One line on a finished run: network, peak, failure, cost.
fn describe(summary: &Summary) -> String {
    format!(
        "{} nodes, {} bonds: peak stress {:.5} at strain {:.4}, {} ; {:.2} ns per atom-step",
        summary.n_nodes,
        summary.n_bonds,
        summary.descriptors.peak_stress.unwrap_or(f64::NAN),
        summary.descriptors.peak_strain.unwrap_or(f64::NAN),
        match summary.failure_strain {
            Some(s) => format!("failure at strain {s:.4}"),
            None => "no failure".into(),
        },
        summary.ns_per_atom_step,
    )
}
