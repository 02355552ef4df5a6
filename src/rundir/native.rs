//! A native run into a run folder: trace.csv and broken.csv as the run goes (dump files when
//! asked), then summary.json, through the folder's lifecycle ([`run_in_folder`]); and the
//! resume of an interrupted run from its checkpoint.

use super::folder_sink::FolderSink;
use super::lifecycle::{run_in_folder, FolderError, OnInterrupt};
use super::stop::StopSignal;
use super::summary::{summarise, write_summary, Summary};
use crate::network::Network;
use crate::protocol::checkpoint::Checkpoint;
use crate::protocol::fracture::{self, Control, Perturbation};
use crate::protocol::observers::with_dump;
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
    /// Called with (steps done, steps in all) as the run goes.
    pub progress: Option<Box<dyn FnMut(u64, u64)>>,
    /// Stops the run (checkpoint written, status interrupted) when requested.
    pub stop: Option<&'a StopSignal>,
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
        progress,
        stop,
    } = options;
    let control = control(stop, checkpoint_every);
    run_in_folder(
        out,
        || interrupted_note(stop, out),
        || {
            let mut sink = FolderSink::create(out)?;
            sink.on_progress = progress;
            record_native_run(cfg, out, sink, |sink| {
                let simulate = move |sink: &mut dyn RunSink| match perturbation {
                    Some(p) => fracture::run_perturbed(cfg, &network, p, control, sink),
                    None => fracture::run_controlled(cfg, network, control, sink),
                };
                match dump_every {
                    Some(n) => with_dump(out, n, cfg.equilibrate_steps > 0, sink, simulate),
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
            record_native_run(&cfg, dir, sink, |sink| {
                fracture::resume(checkpoint, control, sink)
            })
        },
    )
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
    let summary = summarise("native", cfg, (&outcome).into(), &sink.rows);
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

/// What an interrupted native run's status.json says: the signal, and the resume command.
fn interrupted_note(stop: Option<&StopSignal>, dir: &Path) -> OnInterrupt {
    OnInterrupt {
        reason: format!("stopped by {}", stop.map_or("a signal", StopSignal::name)),
        resume: format!("springnet run --resume {}", dir.display()),
        keep_checkpoint: true,
    }
}
