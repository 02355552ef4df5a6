//! One native simulation, as `springnet run` does it: the scene validated and its network
//! generated or read ([`prepare`]), then a run folder started, or resumed when it holds an
//! interrupted run of the same scene ([`run_into`]), or an interrupted folder continued
//! ([`resume_in`]).

use crate::lammps::data::{
    final_network_hook, parse_data, read_data_file, record_lattice, record_origin, DataFile,
};
use crate::network::Network;
use crate::protocol::bond_types::BondTypes;
use crate::protocol::checkpoint::Checkpoint;
use crate::rundir::{self, NativeRun, NativeRunError, Rerun, StopSignal, Summary, CHECKPOINT_FILE};
use crate::scene::{RunConfig, Scene};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Where a run's network comes from.
#[derive(Clone, Debug)]
pub enum NetworkSource {
    /// The scene's generated lattice (its L, p and seed).
    Lattice,
    /// A LAMMPS data file (atom_style bond) on disk.
    File(PathBuf),
    /// A data file's content already in memory, named `name` in messages and records.
    Text {
        /// What the records call it (e.g. "springnet.Network").
        name: String,
        /// The data file's bytes.
        bytes: Vec<u8>,
    },
}

/// A scene ready to run: its validated configuration, its network, and the data file it came
/// from (for the run folder's records), with the warnings to show the user.
pub struct Prepared {
    /// The validated scene (its mass taken from the data file's Masses).
    pub cfg: RunConfig,
    /// The network at the start.
    pub network: Network,
    /// The data file, when the network came from one.
    pub file: Option<DataFile>,
    /// What the user should know before the run starts: a scene that melts, bonds that start
    /// beyond their rupture length.
    pub warnings: Vec<String>,
}

impl Prepared {
    /// A short label of the run: "L=16 p=0.65 T*=0.0001", or "tri8.data T*=0.0001".
    pub fn label(&self) -> String {
        label(self.file.as_ref().map(|f| f.file.as_str()), &self.cfg)
    }
}

/// Validates `scene`, makes or reads its network and holds the two to each other; refuses a
/// timestep above the stability limit of the network's stiffest spring unless `force`. Every
/// error is bad input and names the flag, key, file or line. Nothing is written.
pub fn prepare(scene: &Scene, source: &NetworkSource, force: bool) -> anyhow::Result<Prepared> {
    let mut cfg = scene.validate()?;
    let mut warnings = Vec::new();
    let file = match source {
        NetworkSource::Lattice => None,
        NetworkSource::File(path) => Some(read_data_file(path)?),
        NetworkSource::Text { name, bytes } => Some(parse_data(bytes, name)?),
    };
    let network = match &file {
        Some(file) => {
            cfg.mass = file.mass;
            warnings.extend(file.check_against(&cfg)?);
            file.network.clone()
        }
        None => {
            BondTypes::check_lattice_table(&cfg)?;
            Network::triangular(cfg.size, cfg.p, cfg.seed)?
        }
    };
    let types = BondTypes::of(&cfg, &network)?;
    // The quasi-static protocol takes no time steps (its minimiser sets its own).
    if !force && cfg.aqs.is_none() {
        cfg.check_timestep_for(types.stiffest())?;
    }
    warnings.extend(cfg.melting_warning());
    Ok(Prepared {
        cfg,
        network,
        file,
        warnings,
    })
}

/// How a run into a folder is run, besides its scene.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Simulated time between checkpoints (tau; 0: only when stopped). `None`: every 50 tau for
    /// runs longer than 200 tau, else only when stopped; a resumed run keeps its own.
    pub checkpoint_every: Option<f64>,
    /// Steps between LAMMPS dump snapshots (a multiple of the trace interval).
    pub dump: Option<u64>,
    /// With `dump`, the intact bonds of each deformation frame too.
    pub dump_bonds: bool,
    /// Write DIR/network.data for a generated lattice too (a file's network always is).
    pub write_network: bool,
    /// Write DIR/final.data, the network at the end of the run.
    pub write_final: bool,
    /// Replace what the folder holds with a run from the start.
    pub overwrite: bool,
    /// Called with (steps done, steps in all) as the run goes.
    pub progress: Option<Box<dyn FnMut(u64, u64)>>,
    /// Stops the run cleanly (checkpoint written, folder interrupted) when requested.
    pub stop: Option<&'a StopSignal>,
    /// Told what the run does besides running (a resume, what a resume cannot write).
    pub notice: Option<&'a dyn Fn(&str)>,
}

impl RunOptions<'_> {
    fn tell(&self, message: &str) {
        if let Some(notice) = self.notice {
            notice(message);
        }
    }
}

/// Why a run into a folder did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunFailure {
    /// Bad input: a flag, the folder's contents, or what could not be written before the run.
    #[error(transparent)]
    Input(#[from] anyhow::Error),
    /// The run started and did not finish: stopped (resumable), unstable, or its output failed.
    #[error(transparent)]
    Run(#[from] NativeRunError),
}

/// Runs `prepared` into the folder `out`: an interrupted run of the same scene there is resumed
/// from its checkpoint, anything else there is refused unless `options.overwrite`.
pub fn run_into(
    prepared: Prepared,
    out: &Path,
    options: RunOptions,
) -> Result<Summary, RunFailure> {
    let Prepared {
        cfg, network, file, ..
    } = prepared;
    let checkpoint_every = checkpoint_steps(options.checkpoint_every, &cfg)?;
    if let Some(n) = options.dump {
        crate::observe::dump::check_every(n, cfg.thermo).map_err(|e| anyhow::anyhow!(e))?;
    }
    let sha = file.as_ref().map(|f| f.sha256.as_str());
    if let Rerun::Resume(checkpoint) =
        rundir::rerun_of(out, &cfg, sha, options.overwrite).map_err(anyhow::Error::new)?
    {
        if options.dump.is_some() || options.write_network {
            options.tell(
                "warning: the resumed part of a run writes no dump and no network.data (--dump, \
                 --dump-bonds, --write-network apply to a run from the start: give --overwrite \
                 for that)",
            );
        }
        options.tell(&format!(
            "{} holds an interrupted run of this scene: resuming it from its checkpoint",
            out.display()
        ));
        return resume_from(out, *checkpoint, options);
    }
    record_origin(out, file.as_ref(), &cfg)
        .and_then(|()| match (&file, options.write_network) {
            (None, true) => record_lattice(&network, &cfg, out),
            _ => Ok(()),
        })
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    let on_finished = match options.write_final {
        true => Some(final_network_hook(
            out,
            &BondTypes::of(&cfg, &network).map_err(anyhow::Error::new)?,
            cfg.mass,
        )),
        false => None,
    };
    let native = NativeRun {
        checkpoint_every,
        dump_every: options.dump,
        dump_bonds: options.dump_bonds,
        progress: options.progress,
        stop: options.stop,
        on_finished,
    };
    Ok(rundir::run_native(&cfg, Cow::Owned(network), out, native)?)
}

/// Continues the interrupted or killed run in `dir` from its checkpoint (its scene, its state,
/// its checkpoint interval unless `options.checkpoint_every` is given).
pub fn resume_in(dir: &Path, options: RunOptions) -> Result<Summary, RunFailure> {
    let checkpoint = rundir::checkpoint_to_resume(dir).map_err(anyhow::Error::new)?;
    resume_from(dir, checkpoint, options)
}

fn resume_from(
    dir: &Path,
    checkpoint: Checkpoint,
    options: RunOptions,
) -> Result<Summary, RunFailure> {
    if let Some(warning) = rundir::vector_unit_warning(&checkpoint, dir) {
        options.tell(&format!("warning: {warning}"));
    }
    let checkpoint_every = match options.checkpoint_every {
        Some(_) => checkpoint_steps(options.checkpoint_every, &checkpoint.scene)?,
        None => checkpoint.checkpoint_every,
    };
    let on_finished = match (options.write_final, checkpoint_types(&checkpoint)) {
        (true, Some(types)) => Some(final_network_hook(dir, &types, checkpoint.scene.mass)),
        (true, None) => {
            options.tell(&format!(
                "warning: {} records no bond types (an older springnet wrote it): the resumed \
                 run writes no final.data",
                dir.join(CHECKPOINT_FILE).display()
            ));
            None
        }
        (false, _) => None,
    };
    let native = NativeRun {
        checkpoint_every,
        dump_every: None,
        dump_bonds: false,
        progress: options.progress,
        stop: options.stop,
        on_finished,
    };
    Ok(rundir::resume_native(dir, checkpoint, native)?)
}

/// The run types a checkpoint's bonds index, when it records them.
fn checkpoint_types(checkpoint: &Checkpoint) -> Option<BondTypes> {
    checkpoint.bond_types.as_ref().map(|types| BondTypes {
        types: types.clone(),
        kind: checkpoint.bonds.kind.clone(),
    })
}

/// Steps between checkpoints from a checkpoint interval in tau, or the default for `cfg`.
pub fn checkpoint_steps(every: Option<f64>, cfg: &RunConfig) -> anyhow::Result<Option<u64>> {
    let total = cfg.equilibrate_steps + cfg.deform_steps;
    let tau = match every {
        Some(t) if !(t >= 0.0 && t.is_finite()) => anyhow::bail!(
            "--checkpoint-every {t}: must be finite and >= 0 (tau; 0 checkpoints only when \
             interrupted)"
        ),
        Some(t) => t,
        None if total as f64 * cfg.dt > 200.0 => 50.0,
        None => 0.0,
    };
    Ok((tau > 0.0).then(|| ((tau / cfg.dt).round() as u64).max(1)))
}

/// The progress label: "L=16 p=0.65 T*=0.0001", or for a data file "tri8.data T*=0.0001".
pub fn label(file: Option<&str>, cfg: &RunConfig) -> String {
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
