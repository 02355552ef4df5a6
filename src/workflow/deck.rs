//! A scene's LAMMPS deck written, and run by LAMMPS into a run folder, as `springnet deck` and
//! `springnet lammps` do.

use super::run::Prepared;
use crate::lammps::data::record_origin;
use crate::lammps::deck::write_deck;
use crate::lammps::run_folder::{run_lammps, LammpsRunError};
use crate::lammps::runner::Lammps;
use crate::protocol::modulus::{check_scene_physics, ModulusTimes};
use crate::rundir::{start_anew_in, FolderError, StopSignal, Summary};
use crate::study::modulus_point::{write_decks, ModulusPoint};
use std::path::Path;

/// The protocols that have a deck template in lammps_inputs/.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DeckProtocol {
    /// Extension with rupture (lammps_inputs/fracture.in).
    Fracture,
    /// Extension without rupture (lammps_inputs/unbreakable.in).
    Unbreakable,
    /// The linear modulus on the pruned network (lammps_inputs/modulus.in).
    Modulus,
    /// The athermal quasi-static extension without rupture (lammps_inputs/aqs.in).
    Aqs,
}

/// Writes the deck of `prepared` into `out`: network.data and in.springnet. `protocol`
/// overrides the scene's (fracture with the scene's lambda, else 0.03; unbreakable; or the
/// modulus protocol, with `equilibrate_tau` of equilibration, else the paper's 100 tau).
pub fn write_scene_deck(
    prepared: Prepared,
    protocol: Option<DeckProtocol>,
    lambda: Option<f64>,
    equilibrate_tau: Option<f64>,
    out: &Path,
) -> anyhow::Result<()> {
    let Prepared {
        mut cfg,
        network,
        file,
        ..
    } = prepared;
    match protocol {
        Some(DeckProtocol::Modulus) => {
            check_scene_physics(&cfg, &network)?;
            let times = ModulusTimes {
                equilibrate_tau: equilibrate_tau.unwrap_or(100.0),
                ..ModulusTimes::PAPER
            };
            times.check()?;
            let protocol = times.protocol(cfg.dt);
            cfg.equilibrate_steps = protocol.equilibrate_steps;
            write_decks(&ModulusPoint::deck_of(cfg, protocol, network), out)?;
            return Ok(());
        }
        // An explicit deck protocol wins over the scene's: fracture and unbreakable are dynamics.
        Some(DeckProtocol::Fracture) => {
            cfg.aqs = None;
            cfg.break_stretch = cfg.break_stretch.or(Some(lambda.unwrap_or(0.03)))
        }
        Some(DeckProtocol::Unbreakable) => {
            cfg.aqs = None;
            cfg.break_stretch = None
        }
        Some(DeckProtocol::Aqs) => cfg.break_stretch = None,
        None => {}
    }
    record_origin(out, file.as_ref(), &cfg)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    write_deck(&cfg, &network, out)?;
    Ok(())
}

/// Why a LAMMPS run into a folder did not finish.
#[derive(Debug, thiserror::Error)]
pub enum LammpsFailure {
    /// Bad input: the folder, the deck, or what could not be written before LAMMPS started.
    #[error(transparent)]
    Input(#[from] anyhow::Error),
    /// LAMMPS ran and did not finish, or was stopped.
    #[error(transparent)]
    Run(#[from] FolderError<LammpsRunError>),
}

/// Writes the deck of `prepared` into `out`, runs `lammps` on it and turns its output into the
/// files a native run writes (trace.csv, broken.csv, summary.json, status.json). A finished
/// run in `out` is refused unless `overwrite`.
pub fn run_scene_in_lammps(
    prepared: &Prepared,
    lammps: &Lammps,
    out: &Path,
    overwrite: bool,
    stop: Option<&StopSignal>,
) -> Result<Summary, LammpsFailure> {
    start_anew_in(out, overwrite).map_err(anyhow::Error::new)?;
    record_origin(out, prepared.file.as_ref(), &prepared.cfg)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    Ok(run_lammps(
        &prepared.cfg,
        &prepared.network,
        lammps,
        out,
        stop,
    )?)
}
