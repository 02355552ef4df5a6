//! `springnet analyze DIR`: recomputes the descriptors of a run folder into `DIR/analysis.json`
//! (and `descriptors.csv`, `stress_ratio.csv` when it has the inputs for them).

use super::Failure;
use clap::Args;
use springnet::lammps::data::read_data_file;
use springnet::study::folder_analysis::{analyze_folder, AnalyzeOptions};
use std::path::PathBuf;

/// Flags of `springnet analyze`.
#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    /// The run folder (trace.csv, broken.csv; summary.json and dump.lammpstrj when present).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The run's LAMMPS data file, when it did not use a generated lattice.
    #[arg(long, value_name = "FILE")]
    pub network: Option<PathBuf>,
    /// An athermal run folder of the same scene: writes the stress ratio sigma / sigma_ath.
    #[arg(long, value_name = "DIR")]
    pub athermal: Option<PathBuf>,
    /// Half-width of the strain window around the peak in which kappa_min is sought.
    #[arg(long, default_value_t = 0.02, value_name = "S")]
    pub kappa_window: f64,
    /// Print nothing.
    #[arg(long)]
    pub quiet: bool,
}

/// `springnet analyze`.
pub fn main(args: AnalyzeArgs) -> Result<(), Failure> {
    let network = args
        .network
        .as_deref()
        .map(|path| read_data_file(path).map(|file| file.network))
        .transpose()
        .map_err(Failure::input)?;
    let options = AnalyzeOptions {
        kappa_window: args.kappa_window,
    };
    let a = analyze_folder(
        &args.dir,
        network.as_ref(),
        args.athermal.as_deref(),
        &options,
    )
    .map_err(Failure::input)?;
    if !args.quiet {
        let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.5}"));
        println!(
            "peak stress {} at strain {}, max drop {}, phi_p {}, kappa_max {}, kappa_min {} ({} \
                position samples from {}); {}",
            show(a.descriptors.peak_stress),
            show(a.descriptors.peak_strain),
            show(a.descriptors.max_stress_drop),
            show(a.descriptors.broken_fraction_at_peak),
            show(a.kappa_max),
            show(a.kappa_min),
            a.n_position_samples,
            a.positions_from,
            args.dir
                .join(springnet::study::folder_analysis::ANALYSIS_FILE)
                .display()
        );
    }
    Ok(())
}
