//! `springnet compare`: the statistical comparison of two sets of run folders.

use super::{Exit, Failure};
use anyhow::Context;
use clap::Args;
use springnet::report::{self, CompareError};
use springnet::stats::CompareOptions;
use std::path::{Path, PathBuf};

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
    /// Output folder for report.md, comparison.csv and the SVG charts.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Family-wise error rate over all tests (Holm).
    #[arg(long, value_name = "A", default_value_t = 0.05)]
    pub alpha: f64,
    /// Equivalence margin, as a fraction of each quantity's scale (peak stress for the curve).
    #[arg(long, value_name = "F", default_value_t = 0.05)]
    pub margin: f64,
    /// Strain bin width.
    #[arg(long, value_name = "S", default_value_t = 0.01)]
    pub bin: f64,
}

/// The name a set is shown with: its folder name.
fn set_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// `springnet compare`.
pub fn main(args: CompareArgs) -> Result<(), Failure> {
    let options = CompareOptions {
        alpha: args.alpha,
        margin: args.margin,
        bin: args.bin,
    };
    let cmp = report::compare_sets(&args.set_a, &args.set_b, &options)
        .map_err(|e: CompareError| Failure::input(e))?;
    let (a_name, b_name) = (set_name(&args.set_a), set_name(&args.set_b));
    print!("{}", report::text_table(&cmp));
    print!("{}", report::verdict_text(&cmp));
    report::write_report(&cmp, &a_name, &b_name, &args.out)
        .with_context(|| format!("writing the report into {}", args.out.display()))
        .map_err(Failure::input)?;
    println!("report: {}", args.out.join("report.md").display());
    if cmp.agree() {
        Ok(())
    } else {
        let names: Vec<String> = cmp.differing().map(report::quantity_label).collect();
        Err(Failure {
            exit: Exit::Differs,
            error: anyhow::anyhow!("the sets differ in {}", names.join(", ")),
        })
    }
}
