//! `springnet plot`: the paper's figures as SVG, drawn by [`springnet::figures`]: a sweep's
//! panels (and, for an unbreakable sweep, figure 3's stress-ratio panels and tables), figure 2
//! from `--modulus` points, or one run's network pictures (`--run`).

use super::Failure;
use clap::Args;
use springnet::figures::linear::modulus_figures;
use springnet::figures::network::network_figures;
use springnet::figures::sweep::sweep_figures;
use std::path::PathBuf;

/// Flags of `springnet plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// A sweep folder (plan.json, runs/).
    #[arg(value_name = "SWEEP")]
    pub sweep: Option<PathBuf>,
    /// Only this lattice size of the sweep [default: its first].
    #[arg(long, value_name = "L")]
    pub size: Option<usize>,
    /// Folders of `springnet modulus` runs of one size (comma-separated): figure 2's panels
    /// (E against p and T* with power-law fits, the rescaling, Gamma_mech and dr_fluc against p)
    /// and their tables (modulus.csv, modulus_power_law.csv, modulus_local_exponent.csv).
    #[arg(long, value_delimiter = ',', value_name = "DIR,...")]
    pub modulus: Vec<PathBuf>,
    /// A run folder: network pictures.
    #[arg(long, value_name = "DIR")]
    pub run: Option<PathBuf>,
    /// Strain of the bond-extension picture of --run [default: the peak strain].
    #[arg(long, value_name = "S")]
    pub at_strain: Option<f64>,
    /// Output folder for the SVG files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print nothing.
    #[arg(long)]
    pub quiet: bool,
}

/// `springnet plot`.
pub fn main(args: PlotArgs) -> Result<(), Failure> {
    if args.sweep.is_none() && args.modulus.is_empty() && args.run.is_none() {
        return Err(Failure::input(anyhow::anyhow!(
            "nothing to plot: give a sweep folder, --modulus DIRS or --run DIR"
        )));
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::input(anyhow::anyhow!("creating {}: {e}", args.out.display())))?;
    let mut written = Vec::new();
    if let Some(sweep) = &args.sweep {
        written.extend(sweep_figures(sweep, args.size, &args.out).map_err(Failure::input)?);
    }
    if !args.modulus.is_empty() {
        written.extend(
            modulus_figures(&args.modulus, &args.out, &args.out, None).map_err(Failure::input)?,
        );
    }
    if let Some(run) = &args.run {
        written.extend(network_figures(run, args.at_strain, &args.out).map_err(Failure::input)?);
    }
    if !args.quiet {
        for w in &written {
            println!("{}", w.display());
        }
    }
    Ok(())
}
