//! A native run into a run folder: trace.csv and broken.csv as the run goes (dump files when
//! asked), then summary.json, through the folder's lifecycle ([`run_in_folder`]); and the
//! resume of an interrupted run from its checkpoint.

use super::folder_sink::{EndHook, FolderSink};
use super::lifecycle::{run_in_folder, FolderError, OnInterrupt};
use super::stop::StopSignal;
use super::summary::{summarise, write_summary, Summary};
use crate::network::Network;
use crate::protocol::bond_types::BondTypes;
use crate::protocol::checkpoint::Checkpoint;
use crate::protocol::fracture::{self, Control, Perturbation};
use crate::protocol::observers::{with_dump, DumpOptions};
use crate::protocol::outcome::{RunError, RunOutcome};
use crate::protocol::sink::RunSink;
use crate::scene::RunConfig;
use std::borrow::Cow;
use std::path::Path;

/// How a native run into a folder is run, besides its scene.
#[derive(Default)]
pub struct NativeRun<'a> {
    /// Steps (equilibration and deformation together) between checkpoints; `None`: only when
    /// stopped.
    pub checkpoint_every: Option<u64>,
    /// Steps between LAMMPS dump snapshots (DIR/dump.lammpstrj, and dump.equilibrate.lammpstrj
    /// when the scene equilibrates), a multiple of the trace interval; `None`: no dumps.
    pub dump_every: Option<u64>,
    /// With `dump_every`, also the intact bonds of each deformation frame
    /// (DIR/dump.bonds.lammpstrj).
    pub dump_bonds: bool,
    /// Called with (steps done, steps in all) as the run goes.
    pub progress: Option<Box<dyn FnMut(u64, u64)>>,
    /// Stops the run (checkpoint written, status interrupted) when requested.
    pub stop: Option<&'a StopSignal>,
    /// Called once with the state at the end of the run, before summary.json is written.
    pub on_finished: Option<EndHook>,
}

/// A native run folder that could not be written, or whose run failed or was stopped.
pub type NativeRunError = FolderError<RunError>;

/// Runs the native solver on `network` into the folder `out`.
pub fn run_native(
    cfg: &RunConfig,
    network: Cow<'_, Network>,
    out: &Path,
    options: NativeRun,
) -> Result<Summary, NativeRunError> {
    run_native_model(cfg, network, None, out, options)
}

/// [`run_native`] with a deliberately wrong model: the validation of the cross-check only.
pub fn run_native_perturbed(
    cfg: &RunConfig,
    network: &Network,
    perturbation: &Perturbation,
    out: &Path,
    options: NativeRun,
) -> Result<Summary, NativeRunError> {
    run_native_model(
        cfg,
        Cow::Borrowed(network),
        Some(perturbation),
        out,
        options,
    )
}

fn run_native_model(
    cfg: &RunConfig,
    network: Cow<'_, Network>,
    perturbation: Option<&Perturbation>,
    out: &Path,
    options: NativeRun,
) -> Result<Summary, NativeRunError> {
    let NativeRun {
        checkpoint_every,
        dump_every,
        dump_bonds,
        progress,
        stop,
        on_finished,
    } = options;
    let control = control(stop, checkpoint_every);
    // The length each bond kind's extension is measured from in the bond dump: its rupture
    // length, or its rest length when nothing breaks.
    let references: Vec<f64> = match BondTypes::of(cfg, &network) {
        Ok(types) => types
            .types
            .iter()
            .map(|t| t.break_length.unwrap_or(t.spring.rest_length))
            .collect(),
        Err(_) => Vec::new(), // the run itself refuses the scene
    };
    run_in_folder(
        out,
        || match cfg.aqs {
            Some(_) => restart_note(stop),
            None => interrupted_note(stop, out),
        },
        || {
            let mut sink = FolderSink::create(out)?;
            sink.on_progress = progress;
            sink.on_finished = on_finished;
            record_native_run(cfg, out, sink, |sink| {
                let simulate = move |sink: &mut dyn RunSink| match perturbation {
                    Some(p) => fracture::run_perturbed(cfg, &network, p, control, sink),
                    None => fracture::run_controlled(cfg, network, control, sink),
                };
                match dump_every {
                    Some(every) => {
                        let options = DumpOptions {
                            every,
                            equilibrates: cfg.equilibrate_steps > 0,
                            bonds_from: dump_bonds.then(|| references.clone()),
                        };
                        with_dump(out, options, sink, simulate)
                    }
                    None => simulate(sink),
                }
            })
        },
    )
}

/// Continues the interrupted or killed run in `dir` from `checkpoint` (its scene, its state):
/// trace.csv and broken.csv are cut back to what the checkpoint covers and the rest of the run
/// is appended, so they come out byte-identical to those of an uninterrupted run.
pub fn resume_native(
    dir: &Path,
    checkpoint: Checkpoint,
    options: NativeRun,
) -> Result<Summary, NativeRunError> {
    let NativeRun {
        checkpoint_every,
        progress,
        stop,
        on_finished,
        ..
    } = options;
    let cfg = checkpoint.scene.clone();
    let control = control(stop, checkpoint_every);
    run_in_folder(
        dir,
        || interrupted_note(stop, dir),
        || {
            let mut sink = FolderSink::resume(dir, &checkpoint.outputs)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", dir.display())))?;
            sink.on_progress = progress;
            sink.on_finished = on_finished;
            record_native_run(&cfg, dir, sink, |sink| {
                fracture::resume(checkpoint, control, sink)
            })
        },
    )
}

/// Why a run folder cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// Its status says finished.
    #[error("--resume {}: this run has already finished", dir.display())]
    Finished {
        /// The run folder.
        dir: std::path::PathBuf,
    },
    /// It has no checkpoint that reads.
    #[error(
        "--resume {}: {message} (a run writes its checkpoint every --checkpoint-every tau and \
         when interrupted)",
        dir.display()
    )]
    NoCheckpoint {
        /// The run folder.
        dir: std::path::PathBuf,
        /// What is wrong with its checkpoint.
        message: String,
    },
}

/// The checkpoint to resume the run in `dir` from; a finished run, or one without a checkpoint
/// that reads, is refused.
pub fn checkpoint_to_resume(dir: &Path) -> Result<Checkpoint, ResumeError> {
    if super::read_status(dir) == Some(super::Status::Finished) {
        return Err(ResumeError::Finished {
            dir: dir.to_path_buf(),
        });
    }
    super::read_checkpoint(dir).map_err(|message| ResumeError::NoCheckpoint {
        dir: dir.to_path_buf(),
        message,
    })
}

/// A checkpoint written by kernels on another vector unit continues the same physics, not the
/// same last bits: the warning that says so, and how to get the bits back (None on the same
/// unit).
pub fn vector_unit_warning(checkpoint: &Checkpoint, dir: &Path) -> Option<String> {
    use crate::simd::Isa;
    let now = Isa::detect();
    let recorded = checkpoint
        .vector_unit
        .as_deref()
        .filter(|&r| r != now.name())?;
    let how = match Isa::from_name(recorded) {
        Some(isa) if isa.width() <= Isa::best().width() => {
            format!("resume with --isa {recorded} to continue them bit for bit")
        }
        _ => format!("this CPU cannot run {recorded}, so the bits cannot be continued here"),
    };
    Some(format!(
        "{} was written by kernels on {recorded}, this run uses {}: the trajectory continues \
         with the same physics but other last bits than an uninterrupted run; {how}",
        dir.join(super::CHECKPOINT_FILE).display(),
        now.name()
    ))
}

/// The work of a native run folder: `simulate` into `sink`, the files flushed (an empty
/// broken.csv gets its header), then summary.json. An interrupted run leaves its files as its
/// checkpoint covers them.
pub fn record_native_run(
    cfg: &RunConfig,
    out: &Path,
    mut sink: FolderSink,
    simulate: impl FnOnce(&mut FolderSink) -> Result<RunOutcome, RunError>,
) -> Result<Summary, RunError> {
    let result = simulate(&mut sink);
    if let Err(e @ RunError::Interrupted { .. }) = result {
        return Err(e);
    }
    let any_broken = sink.rows.last().is_some_and(|r| r.broken > 0);
    let _ = sink.finish(any_broken);
    let outcome = result?;
    let mut summary = summarise("native", cfg, (&outcome).into(), &sink.rows);
    summary.network = super::read_network_note(out).map_err(std::io::Error::other)?;
    write_summary(out, &summary)?;
    Ok(summary)
}

fn control(stop: Option<&StopSignal>, checkpoint_every: Option<u64>) -> Control<'_> {
    match stop {
        Some(s) => s.control(checkpoint_every),
        None => Control {
            checkpoint_every,
            stop: None,
        },
    }
}

/// What a stopped quasi-static run's status.json says: it keeps no checkpoint, so it is run
/// again from the start.
fn restart_note(stop: Option<&StopSignal>) -> OnInterrupt {
    OnInterrupt {
        reason: format!("stopped by {}", stop.map_or("a signal", StopSignal::name)),
        resume: "run the same command again with --overwrite (a quasi-static run keeps no \
                 checkpoint; trace.csv and broken.csv hold the strain steps it finished)"
            .into(),
        keep_checkpoint: false,
    }
}

/// What an interrupted native run's status.json says: the signal, and the resume command.
fn interrupted_note(stop: Option<&StopSignal>, dir: &Path) -> OnInterrupt {
    OnInterrupt {
        reason: format!("stopped by {}", stop.map_or("a signal", StopSignal::name)),
        resume: format!("springnet run --resume {}", dir.display()),
        keep_checkpoint: true,
    }
}
