//! `springnet deck`: the LAMMPS data file and input script of a scene.

use super::args::SceneArgs;
use super::run::prepare;
use super::Failure;
use clap::Args;
use springnet::lammps::deck::{DATA_FILE, INPUT_FILE};
use springnet::workflow::deck::{write_scene_deck, DeckProtocol};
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
    /// unless --equilibrate is given, 1900 tau of averaging, strain 0.015, samples every 0.1 tau)
    /// or aqs (the athermal quasi-static curve without rupture: change_box and FIRE minimize per
    /// strain step; needs --tstar 0).
    #[arg(long, value_enum)]
    pub protocol: Option<DeckProtocol>,
    /// No progress or summary message.
    #[arg(long)]
    pub quiet: bool,
    /// Output folder for network.data and in.springnet.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// `springnet deck`.
pub fn main(args: DeckArgs) -> Result<(), Failure> {
    let mut scene = args.scene.clone();
    if args.protocol == Some(DeckProtocol::Aqs) {
        scene.protocol = Some(springnet::scene::ProtocolKind::Aqs);
    }
    let prepared = prepare(&scene, args.network.as_deref(), args.force)?;
    write_scene_deck(
        prepared,
        args.protocol,
        args.scene.lambda,
        args.scene.equilibrate,
        &args.out,
    )
    .map_err(Failure::input)?;
    if args.quiet {
        return Ok(());
    }
    match args.protocol {
        Some(DeckProtocol::Modulus) => eprintln!(
            "wrote 1 modulus deck(s) under {}; run each with: lmp -in {INPUT_FILE}",
            args.out.display()
        ),
        _ => eprintln!(
            "wrote {0}/{DATA_FILE} and {0}/{INPUT_FILE}; run it with: cd {0} && lmp -in \
             {INPUT_FILE}",
            args.out.display()
        ),
    }
    Ok(())
}
