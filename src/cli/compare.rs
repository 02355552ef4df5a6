//! `springnet compare`: the statistical comparison of two sets of run folders.

use super::{Exit, Failure};
use anyhow::Context;
use clap::Args;
use springnet::compare::report::{self, CompareError};
use springnet::compare::stats::CompareOptions;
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
}

/// The name a set is shown with: its folder name.
fn set_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// Where the report goes without --out: `compare-A-vs-B` beside set A.
fn default_out(set_a: &Path, a_name: &str, b_name: &str) -> PathBuf {
    let parent = set_a
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!("compare-{a_name}-vs-{b_name}"))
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
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.set_a, &a_name, &b_name));
    if !args.quiet {
        print!("{}", report::text_table(&cmp));
    }
    print!("{}", report::verdict_text(&cmp));
    report::write_report(&cmp, &a_name, &b_name, &out)
        .with_context(|| format!("writing the report into {}", out.display()))
        .map_err(Failure::input)?;
    println!("report: {}", out.join("report.md").display());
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
