//! `springnet deck`: the LAMMPS data file and input script of a scene.

use super::args::SceneArgs;
use super::run::prepare;
use super::Failure;
use clap::Args;
use springnet::lammps::deck::{write_deck, DATA_FILE, INPUT_FILE};
use springnet::protocol::modulus::ModulusTimes;
use springnet::study::modulus_point::{write_decks, ModulusPoint};
use std::path::PathBuf;

/// Flags of `springnet deck`.
#[derive(Args, Debug)]
pub struct DeckArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Use this LAMMPS data file instead of a generated lattice.
    #[arg(long, value_name = "FILE")]
    pub network: Option<PathBuf>,
    /// Write a deck even for a timestep far above the stability limit.
    #[arg(long)]
    pub force: bool,
    /// Which protocol's deck: fracture or unbreakable (default: as the scene says) or modulus
    /// (the linear protocol on the pruned network, with the paper's 100 tau of equilibration
    /// unless --equilibrate is given, 1900 tau of averaging, strain 0.015, samples every 0.1 tau).
    #[arg(long, value_enum)]
    pub protocol: Option<DeckProtocol>,
    /// No progress or summary message.
    #[arg(long)]
    pub quiet: bool,
    /// Output folder for network.data and in.springnet.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The protocols that have a deck template in lammps_inputs/.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DeckProtocol {
    /// Extension with rupture (lammps_inputs/fracture.in).
    Fracture,
    /// Extension without rupture (lammps_inputs/unbreakable.in).
    Unbreakable,
    /// The linear modulus on the pruned network (lammps_inputs/modulus.in).
    Modulus,
}

/// `springnet deck`.
pub fn main(args: DeckArgs) -> Result<(), Failure> {
    let (mut cfg, network, file) = prepare(&args.scene, args.network.as_deref(), args.force)?;
    match args.protocol {
        Some(DeckProtocol::Modulus) => {
            springnet::protocol::modulus::check_scene_physics(&cfg, &network)
                .map_err(Failure::input)?;
            let times = ModulusTimes {
                equilibrate_tau: args.scene.equilibrate.unwrap_or(100.0),
                ..ModulusTimes::PAPER
            };
            let protocol = times.protocol(cfg.dt);
            cfg.equilibrate_steps = protocol.equilibrate_steps;
            let point = ModulusPoint::deck_of(cfg, protocol, network);
            write_decks(&point, &args.out).map_err(Failure::input)?;
            if !args.quiet {
                eprintln!(
                    "wrote 1 modulus deck(s) under {}; run each with: lmp -in {INPUT_FILE}",
                    args.out.display()
                );
            }
            return Ok(());
        }
        Some(DeckProtocol::Fracture) => {
            cfg.break_stretch = cfg
                .break_stretch
                .or(Some(args.scene.lambda.unwrap_or(0.03)))
        }
        Some(DeckProtocol::Unbreakable) => cfg.break_stretch = None,
        None => {}
    }
    springnet::lammps::data::record_origin(&args.out, file.as_ref(), &cfg)
        .map_err(|e| Failure::input(anyhow::anyhow!("writing {}: {e}", args.out.display())))?;
    write_deck(&cfg, &network, &args.out).map_err(Failure::input)?;
    if args.quiet {
        return Ok(());
    }
    eprintln!(
        "wrote {0}/{DATA_FILE} and {0}/{INPUT_FILE}; run it with: cd {0} && lmp -in {INPUT_FILE}",
        args.out.display()
    );
    Ok(())
}
