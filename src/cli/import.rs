//! `springnet import DIR`: a deck that `springnet deck` wrote and LAMMPS ran by hand in DIR, read
//! back into trace.csv, broken.csv and summary.json there.

use super::Failure;
use clap::Args;
use springnet::lammps::import::{import_run, HandRun};
use std::path::PathBuf;

/// Flags of `springnet import`.
#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The deck's folder, where LAMMPS ran (in.springnet, network.data, scene.json, trace.txt).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The broken-bond dump, if the run moved it with `-var bondfile PATH` (a relative path from
    /// here, or else from DIR) [default: DIR/bonds.dump].
    #[arg(long, value_name = "FILE")]
    pub bonds: Option<PathBuf>,
    /// LAMMPS's log or its captured screen output, for the version and the loop time (a
    /// relative path from here, or else from DIR) [default: DIR/log.lammps].
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Print nothing.
    #[arg(long)]
    pub quiet: bool,
}

/// `springnet import`.
pub fn main(args: ImportArgs) -> Result<(), Failure> {
    let mut run = HandRun::in_folder(&args.dir);
    // A relative path is the shell's (from here), or else LAMMPS's (from the deck's folder,
    // where `-var bondfile PATH` and `-log PATH` are read).
    let resolve = |path: PathBuf| {
        if path.is_relative() && !path.exists() && args.dir.join(&path).exists() {
            args.dir.join(path)
        } else {
            path
        }
    };
    if let Some(bonds) = args.bonds.clone() {
        run.bonds = resolve(bonds);
    }
    if let Some(log) = args.log.clone() {
        run.log = resolve(log);
    }
    let summary = import_run(&run).map_err(Failure::input)?;
    if !args.quiet {
        eprintln!(
            "LAMMPS {}, {} steps: peak stress {:.5} at strain {:.4}; trace.csv, broken.csv and \
             summary.json in {}",
            summary
                .lammps_version
                .as_deref()
                .unwrap_or("(version not printed)"),
            summary.steps,
            summary.descriptors.peak_stress.unwrap_or(f64::NAN),
            summary.descriptors.peak_strain.unwrap_or(f64::NAN),
            args.dir.display()
        );
    }
    Ok(())
}
