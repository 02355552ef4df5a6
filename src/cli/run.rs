//! `springnet run`: one native simulation into a run folder.

use super::args::SceneArgs;
use super::{progress_callback, Failure};
use clap::Args;
use springnet::lammps::data::{read_data_file, record_lattice, record_origin, DataFile};
use springnet::network::Network;
use springnet::protocol::bond_types::BondTypes;
use springnet::protocol::outcome::RunError;
use springnet::rundir::{self, FolderError, NativeRun, NativeRunError, Rerun, StopSignal, Summary};
use springnet::scene::RunConfig;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Flags of `springnet run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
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
/// scene); warns when the scene melts or the file's bonds start beyond their rupture length,
/// refuses a timestep above the stability limit unless `force`. Nothing is written: a network
/// read from a file comes with its [`DataFile`] (without its network), for
/// [`DataFile::record_in`] the run folder.
pub fn prepare(
    scene: &SceneArgs,
    network: Option<&Path>,
    force: bool,
) -> Result<(RunConfig, Network, Option<DataFile>), Failure> {
    let mut cfg = scene
        .scene()
        .map_err(Failure::input)?
        .validate()
        .map_err(Failure::input)?;
    let (network, file) = match network {
        Some(path) => {
            let file = read_data_file(path).map_err(Failure::input)?;
            cfg.mass = file.mass;
            for warning in file.check_against(&cfg).map_err(Failure::input)? {
                eprintln!("springnet: warning: {warning}");
            }
            (file.network.clone(), Some(file))
        }
        None => {
            BondTypes::check_lattice_table(&cfg).map_err(Failure::input)?;
            let network = Network::triangular(cfg.size, cfg.p, cfg.seed).map_err(Failure::input)?;
            (network, None)
        }
    };
    let types = BondTypes::of(&cfg, &network).map_err(Failure::input)?;
    if !force {
        let stiffest = types
            .types
            .iter()
            .map(|t| 2.0 * t.spring.k)
            .fold(0.0, f64::max);
        cfg.check_timestep_for(stiffest).map_err(Failure::input)?;
    }
    if let Some(warning) = cfg.melting_warning() {
        eprintln!("springnet: warning: {warning}");
    }
    Ok((cfg, network, file))
}

/// The exit code and message of a native run folder that did not finish: 130 / 143 and the
/// resume command when stopped, 3 (the trace so far kept) when unstable, 2 otherwise.
pub fn native_failure(e: NativeRunError, stop: &StopSignal, out: &Path) -> Failure {
    match e {
        FolderError::Work(e @ RunError::Interrupted { .. }) => {
            let resume = format!("springnet run --resume {}", out.display());
            let context = format!("stopped by {}; continue with `{resume}`", stop.name());
            Failure::stopped(stop, anyhow::Error::new(e).context(context))
        }
        FolderError::Work(e @ RunError::Unstable { .. }) => Failure::numerical(
            anyhow::Error::new(e).context(format!("trace so far kept in {}", out.display())),
        ),
        other => Failure::input(other),
    }
}

/// Steps between checkpoints from `--checkpoint-every` (tau), or the default for this scene.
fn checkpoint_steps(flag: Option<f64>, cfg: &RunConfig) -> Result<Option<u64>, Failure> {
    let total = cfg.equilibrate_steps + cfg.deform_steps;
    let tau = match flag {
        Some(t) if !(t >= 0.0 && t.is_finite()) => {
            return Err(Failure::input(anyhow::anyhow!(
                "--checkpoint-every {t}: must be finite and >= 0 (tau; 0 checkpoints only when \
                 interrupted)"
            )))
        }
        Some(t) => t,
        None if total as f64 * cfg.dt > 200.0 => 50.0,
        None => 0.0,
    };
    Ok((tau > 0.0).then(|| ((tau / cfg.dt).round() as u64).max(1)))
}

/// The progress bar's label: "L=16 p=0.65 T*=0.0001", or for a data file "tri8.data
/// T*=0.0001".
fn label(file: Option<&str>, cfg: &RunConfig) -> String {
    match file {
        Some(f) => {
            let name = Path::new(f)
                .file_name()
                .map_or_else(|| f.to_string(), |n| n.to_string_lossy().into_owned());
            format!("{name} T*={}", cfg.tstar)
        }
        None => format!("L={} p={} T*={}", cfg.size, cfg.p, cfg.tstar),
    }
}

/// `springnet run`.
pub fn main(args: RunArgs) -> Result<(), Failure> {
    let stop = StopSignal::install().map_err(Failure::input)?;
    let (summary, out) = match &args.resume {
        Some(dir) => (resume(dir, &args, &stop)?, dir.clone()),
        None => {
            let out = args
                .out
                .clone()
                .expect("clap requires --out without --resume");
            let (cfg, network, file) = prepare(&args.scene, args.network.as_deref(), args.force)?;
            let checkpoint_every = checkpoint_steps(args.checkpoint_every, &cfg)?;
            if let Some(n) = args.dump {
                springnet::observe::dump::check_every(n, cfg.thermo)
                    .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
            }
            let sha = file.as_ref().map(|f| f.sha256.as_str());
            match rundir::rerun_of(&out, &cfg, sha, args.overwrite).map_err(Failure::input)? {
                Rerun::Resume(checkpoint) => {
                    if args.dump.is_some() || args.write_network {
                        eprintln!(
                            "springnet: warning: the resumed part of a run writes no dump and no \
                             network.data (--dump, --dump-bonds, --write-network apply to a run \
                             from the start: give --overwrite for that)"
                        );
                    }
                    eprintln!(
                        "springnet: {} holds an interrupted run of this scene: resuming it from \
                         its checkpoint",
                        out.display()
                    );
                    let summary = resume_from(&out, *checkpoint, &args, &stop)?;
                    return finish(&summary, &out, args.quiet);
                }
                Rerun::Fresh => {}
            }
            record_origin(&out, file.as_ref(), &cfg)
                .and_then(|()| match (&file, args.write_network) {
                    (None, true) => record_lattice(&network, &cfg, &out),
                    _ => Ok(()),
                })
                .map_err(|e| Failure::input(anyhow::anyhow!("writing {}: {e}", out.display())))?;
            let options = NativeRun {
                checkpoint_every,
                dump_every: args.dump,
                dump_bonds: args.dump_bonds,
                progress: progress_callback(
                    args.quiet,
                    cfg.total_steps(),
                    &label(file.as_ref().map(|f| f.file.as_str()), &cfg),
                ),
                stop: Some(&stop),
            };
            let summary = rundir::run_native(&cfg, Cow::Owned(network), &out, options)
                .map_err(|e| native_failure(e, &stop, &out))?;
            (summary, out)
        }
    };
    finish(&summary, &out, args.quiet)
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

/// `springnet run --resume DIR`: the checkpoint's scene and state, the folder's outputs cut back
/// to the checkpoint, and the rest of the run appended.
fn resume(dir: &Path, args: &RunArgs, stop: &StopSignal) -> Result<Summary, Failure> {
    if args.scene != SceneArgs::default() {
        return Err(Failure::input(anyhow::anyhow!(
            "--resume {}: the scene comes from the checkpoint; drop the scene flags (--size, --p, \
             ...)",
            dir.display()
        )));
    }
    let checkpoint = rundir::checkpoint_to_resume(dir).map_err(Failure::input)?;
    resume_from(dir, checkpoint, args, stop)
}

/// Continues the run in `dir` from `checkpoint`.
fn resume_from(
    dir: &Path,
    checkpoint: springnet::protocol::checkpoint::Checkpoint,
    args: &RunArgs,
    stop: &StopSignal,
) -> Result<Summary, Failure> {
    if let Some(warning) = rundir::vector_unit_warning(&checkpoint, dir) {
        eprintln!("springnet: warning: {warning}");
    }
    let cfg = checkpoint.scene.clone();
    let file = rundir::read_network_note(dir)
        .ok()
        .flatten()
        .map(|note| note.path);
    let checkpoint_every = match args.checkpoint_every {
        Some(_) => checkpoint_steps(args.checkpoint_every, &cfg)?,
        None => checkpoint.checkpoint_every,
    };
    let options = NativeRun {
        checkpoint_every,
        dump_every: None,
        dump_bonds: false,
        progress: progress_callback(
            args.quiet,
            cfg.total_steps(),
            &format!("{} (resumed)", label(file.as_deref(), &cfg)),
        ),
        stop: Some(stop),
    };
    rundir::resume_native(dir, checkpoint, options).map_err(|e| native_failure(e, stop, dir))
}
