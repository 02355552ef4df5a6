//! `springnet run`: one native simulation into a run folder.

use super::args::SceneArgs;
use super::signals::Signals;
use super::{progress_bar, Exit, Failure};
use anyhow::Context;
use clap::Args;
use springnet::lammps::data::read_data_file;
use springnet::network::Network;
use springnet::protocol::fracture::{self, RunError};
use springnet::rundir::{self, FolderSink, Status};
use springnet::scene::RunConfig;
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
    /// Write LAMMPS dump snapshots (id type x y z) every N steps, a multiple of --thermo:
    /// DIR/dump.lammpstrj (deformation) and DIR/dump.equilibrate.lammpstrj, for OVITO or VMD.
    #[arg(long, value_name = "N", conflicts_with = "resume")]
    pub dump: Option<u64>,
    /// Output folder (created; trace.csv, broken.csv, summary.json, status.json).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
}

/// Validates the scene and builds (or reads) the network; nothing is written.
pub fn prepare(
    scene: &SceneArgs,
    network: Option<&Path>,
    force: bool,
) -> Result<(RunConfig, Network), Failure> {
    let cfg = scene
        .scene()
        .map_err(Failure::input)?
        .validate()
        .map_err(Failure::input)?;
    let limit = cfg
        .integrator
        .stability_limit(cfg.mu, springnet::units::friction_from_damp(cfg.damp));
    if cfg.dt > limit && !force {
        return Err(Failure::input(anyhow::anyhow!(
            "--dt {}: above the stability limit {limit:.4} tau of the {:?} integrator on this network (mu = {}, omega_max^2 = 6 mu / m); use a smaller --dt, or --force to try anyway",
            cfg.dt, cfg.integrator, cfg.mu
        )));
    }
    if let Some(lambda) = cfg.break_stretch {
        let melt = springnet::units::melting_tstar(lambda);
        if cfg.tstar >= melt {
            eprintln!(
                "springnet: warning: T* = {} is at or above the melting temperature lambda^2/2 = {melt:.3e}: springs break spontaneously, without strain",
                cfg.tstar
            );
        }
    }
    let network = match network {
        Some(path) => read_data_file(path).map_err(Failure::input)?,
        None => Network::triangular(cfg.size, cfg.p, cfg.seed).map_err(Failure::input)?,
    };
    Ok((cfg, network))
}

/// Runs the native solver on a prepared scene into `out`. Returns the summary. `wrong` is the
/// true model ([`fracture::Perturbation::default`]) except in validation runs of the cross-check.
pub fn run_native(
    cfg: &RunConfig,
    network: &Network,
    out: &Path,
    quiet: bool,
    wrong: &fracture::Perturbation,
    signals: Option<&Signals>,
) -> Result<rundir::Summary, Failure> {
    let sink = create_folder(out)?;
    let label = format!("L={} p={} T*={}", network_size(network), cfg.p, cfg.tstar);
    let control = signals.map(|s| s.control(None)).unwrap_or_default();
    execute(cfg, out, sink, quiet, &label, signals, |sink| {
        fracture::run_perturbed(cfg, network, wrong, control, sink)
    })
}

fn create_folder(out: &Path) -> Result<FolderSink, Failure> {
    FolderSink::create(out)
        .with_context(|| format!("creating {}", out.display()))
        .map_err(Failure::input)
}

/// Runs `simulate` into the folder `out` behind `sink` and records how it ended: summary and
/// status when it finished, the status and exit code of a failure or an interrupt.
fn execute(
    cfg: &RunConfig,
    out: &Path,
    mut sink: FolderSink,
    quiet: bool,
    label: &str,
    signals: Option<&Signals>,
    simulate: impl FnOnce(&mut FolderSink) -> Result<fracture::RunOutcome, RunError>,
) -> Result<rundir::Summary, Failure> {
    rundir::write_status(out, &Status::Running).map_err(Failure::input)?;
    let total = cfg.equilibrate_steps + cfg.deform_steps;
    if let Some(bar) = progress_bar(quiet, total, label) {
        sink.on_progress = Some(Box::new(move |done, total| {
            bar.set_length(total);
            bar.set_position(done);
            if done >= total {
                bar.finish_and_clear();
            }
        }));
    }
    let result = simulate(&mut sink);
    let any_broken = sink.rows.last().is_some_and(|r| r.broken > 0);
    if let Err(RunError::Interrupted { .. }) = result {
        // The checkpoint covers what was written; broken.csv keeps its state for the resume.
        let resume = format!("springnet run --resume {}", out.display());
        let signal = signals.map_or("a signal", Signals::name);
        let _ = rundir::write_status(
            out,
            &Status::Interrupted {
                reason: format!("stopped by {signal}"),
                resume: resume.clone(),
            },
        );
        let e = result.expect_err("interrupted");
        return Err(Failure {
            exit: signals.map_or(Exit::Interrupted, Signals::exit),
            error: anyhow::Error::new(e)
                .context(format!("stopped by {signal}; continue with `{resume}`")),
        });
    }
    let _ = sink.finish(any_broken);
    match result {
        Ok(outcome) => {
            let summary = rundir::summarise(
                "native",
                cfg,
                outcome.n_nodes,
                outcome.n_bonds,
                &sink.rows,
                outcome.failure_strain,
                outcome.wall_seconds,
                outcome.steps,
            );
            rundir::write_summary(out, &summary).map_err(Failure::input)?;
            rundir::write_status(out, &Status::Finished).map_err(Failure::input)?;
            let _ = std::fs::remove_file(out.join(rundir::CHECKPOINT_FILE));
            Ok(summary)
        }
        Err(e) => {
            let _ = rundir::write_status(
                out,
                &Status::Failed {
                    reason: e.to_string(),
                },
            );
            Err(match e {
                RunError::Unstable { .. } => Failure::numerical(
                    anyhow::Error::new(e)
                        .context(format!("trace so far kept in {}", out.display())),
                ),
                other => Failure::input(other),
            })
        }
    }
}

/// Steps between checkpoints from `--checkpoint-every` (tau), or the default for this scene.
fn checkpoint_steps(flag: Option<f64>, cfg: &RunConfig) -> Result<Option<u64>, Failure> {
    let total = cfg.equilibrate_steps + cfg.deform_steps;
    let tau = match flag {
        Some(t) if !(t >= 0.0 && t.is_finite()) => {
            return Err(Failure::input(anyhow::anyhow!("--checkpoint-every {t}: must be finite and >= 0 (tau; 0 checkpoints only when interrupted)")))
        }
        Some(t) => t,
        None if total as f64 * cfg.dt > 200.0 => 50.0,
        None => 0.0,
    };
    Ok((tau > 0.0).then(|| ((tau / cfg.dt).round() as u64).max(1)))
}

fn network_size(network: &Network) -> usize {
    (network.n_nodes() as f64).sqrt().round() as usize
}

/// `springnet run`.
pub fn main(args: RunArgs) -> Result<(), Failure> {
    let (summary, out) = match &args.resume {
        Some(dir) => (resume(dir, &args)?, dir.clone()),
        None => {
            let out = args
                .out
                .clone()
                .expect("clap requires --out without --resume");
            let (cfg, network) = prepare(&args.scene, args.network.as_deref(), args.force)?;
            let every = checkpoint_steps(args.checkpoint_every, &cfg)?;
            if let Some(n) = args.dump {
                springnet::observe::dump::check_every(n, cfg.thermo)
                    .map_err(|e| Failure::input(anyhow::anyhow!(e)))?;
            }
            let signals = Signals::install().map_err(Failure::input)?;
            let sink = create_folder(&out)?;
            let label = format!("L={} p={} T*={}", network_size(&network), cfg.p, cfg.tstar);
            let control = signals.control(every);
            let summary = execute(
                &cfg,
                &out,
                sink,
                args.quiet,
                &label,
                Some(&signals),
                |sink| match args.dump {
                    Some(n) => springnet::observe::dump::with_dump(
                        &out,
                        n,
                        cfg.equilibrate_steps > 0,
                        sink,
                        |tap| {
                            fracture::run_controlled(
                                &cfg,
                                std::borrow::Cow::Owned(network),
                                control,
                                tap,
                            )
                        },
                    ),
                    None => fracture::run_controlled(
                        &cfg,
                        std::borrow::Cow::Owned(network),
                        control,
                        sink,
                    ),
                },
            )?;
            (summary, out)
        }
    };
    if !args.quiet {
        eprintln!(
            "{} nodes, {} bonds: peak stress {:.5} at strain {:.4}, {} ; {:.2} ns per atom-step; outputs in {}",
            summary.n_nodes,
            summary.n_bonds,
            summary.descriptors.peak_stress.unwrap_or(f64::NAN),
            summary.descriptors.peak_strain.unwrap_or(f64::NAN),
            match summary.failure_strain {
                Some(s) => format!("failure at strain {s:.4}"),
                None => "no failure".into(),
            },
            summary.ns_per_atom_step,
            out.display()
        );
    }
    Ok(())
}

/// A resume on another vector unit continues the same physics, not the same last bits: says so,
/// and how to get the bits back.
fn warn_on_other_vector_unit(checkpoint: &springnet::protocol::checkpoint::Checkpoint, dir: &Path) {
    use springnet::simd::Isa;
    let now = Isa::detect();
    let Some(recorded) = checkpoint
        .vector_unit
        .as_deref()
        .filter(|&r| r != now.name())
    else {
        return;
    };
    let how = match Isa::from_name(recorded) {
        Some(isa) if isa.width() <= Isa::best().width() => {
            format!("resume with --isa {recorded} to continue them bit for bit")
        }
        _ => format!("this CPU cannot run {recorded}, so the bits cannot be continued here"),
    };
    eprintln!(
        "springnet: warning: {} was written by kernels on {recorded}, this run uses {}: the trajectory continues with the same physics but other last bits than an uninterrupted run; {how}",
        dir.join(rundir::CHECKPOINT_FILE).display(),
        now.name()
    );
}

/// `springnet run --resume DIR`: the checkpoint's scene and state, the folder's outputs cut back
/// to the checkpoint, and the rest of the run appended.
fn resume(dir: &Path, args: &RunArgs) -> Result<rundir::Summary, Failure> {
    if args.scene != SceneArgs::default() {
        return Err(Failure::input(anyhow::anyhow!(
            "--resume {}: the scene comes from the checkpoint; drop the scene flags (--size, --p, ...)",
            dir.display()
        )));
    }
    if rundir::read_status(dir) == Some(Status::Finished) {
        return Err(Failure::input(anyhow::anyhow!(
            "--resume {}: this run has already finished",
            dir.display()
        )));
    }
    let checkpoint = rundir::read_checkpoint(dir)
        .map_err(|e| Failure::input(anyhow::anyhow!("--resume {}: {e} (a run writes its checkpoint every --checkpoint-every tau and when interrupted)", dir.display())))?;
    warn_on_other_vector_unit(&checkpoint, dir);
    let cfg = checkpoint.scene.clone();
    let every = match args.checkpoint_every {
        Some(_) => checkpoint_steps(args.checkpoint_every, &cfg)?,
        None => checkpoint.checkpoint_every,
    };
    let signals = Signals::install().map_err(Failure::input)?;
    let sink = FolderSink::resume(dir, &checkpoint.outputs)
        .with_context(|| format!("--resume {}", dir.display()))
        .map_err(Failure::input)?;
    let label = format!("L={} p={} T*={} (resumed)", cfg.size, cfg.p, cfg.tstar);
    let control = signals.control(every);
    execute(
        &cfg,
        dir,
        sink,
        args.quiet,
        &label,
        Some(&signals),
        |sink| fracture::resume(checkpoint, control, sink),
    )
}
