//! `springnet compare`: the statistical comparison of two sets of run folders.

use super::{Exit, Failure};
use clap::Args;
use springnet::compare::comparison::{CompareOptions, Comparison};
use springnet::compare::report::{quantity_label, text_table, verdict_text};
use springnet::workflow::compare::{compare_folders, default_report_dir};
use std::path::PathBuf;

/// Flags of `springnet compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Set A: a folder of run folders (the reference; differences are B - A).
    #[arg(value_name = "SET_A")]
    pub set_a: PathBuf,
    /// Set B: a folder of run folders. Runs are paired by network seed when both sets hold the
    /// same seeds.
    #[arg(value_name = "SET_B")]
    pub set_b: PathBuf,
    /// Output folder for report.md, comparison.csv and the SVG charts [default: compare-A-vs-B
    /// beside SET_A, A and B the two sets' folder names].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print only the verdict line (the report is written all the same).
    #[arg(long)]
    pub quiet: bool,
    /// Family-wise error rate over all tests (Holm).
    #[arg(long, value_name = "A", default_value_t = 0.05)]
    pub alpha: f64,
    /// Equivalence margin, as a fraction of each quantity's scale (peak stress for the curve).
    #[arg(long, value_name = "F", default_value_t = 0.05)]
    pub margin: f64,
    /// Strain bin width.
    #[arg(long, value_name = "S", default_value_t = 0.01)]
    pub bin: f64,
    /// Also say how many networks per set would detect a difference of PCT % of each headline
    /// observable (peak stress, phi_p, failure strain, final broken fraction, temperature, the
    /// stress curve), from the spreads measured here: a planning answer.
    #[arg(long, value_name = "PCT", value_parser = super::args::percent)]
    pub resolve: Option<f64>,
}

/// `springnet compare`.
pub fn main(args: CompareArgs) -> Result<(), Failure> {
    let options = CompareOptions {
        alpha: args.alpha,
        margin: args.margin,
        bin: args.bin,
        resolve: args.resolve.map(|pct| pct / 100.0),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_report_dir(&args.set_a, &args.set_b));
    let cmp = compare_folders(&args.set_a, &args.set_b, &options, &out).map_err(Failure::input)?;
    if !args.quiet {
        print!("{}", text_table(&cmp));
    }
    print!("{}", verdict_text(&cmp));
    println!("report: {}", out.join("report.md").display());
    verdict(&cmp, "the sets differ")
}

/// Exit 0 when the comparison agrees, 1 naming what differs otherwise.
pub fn verdict(cmp: &Comparison, what: &str) -> Result<(), Failure> {
    if cmp.agree() {
        return Ok(());
    }
    let names: Vec<String> = cmp.differing().map(quantity_label).collect();
    Err(Failure {
        exit: Exit::Differs,
        error: anyhow::anyhow!("{what} in {}", names.join(", ")),
    })
}
