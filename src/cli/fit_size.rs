//! `springnet fit-size`: the finite-size law sigma_p(L) = (L / alpha)^(-beta) + sigma_inf with
//! standard errors, and L_min (smallest maximum stress drop), per (p, T*, lambda) group of a
//! sweep's summary.csv (or any CSV with columns size, peak_stress[, peak_stress_sem,
//! max_stress_drop, p, tstar, lambda]).

use super::Failure;
use clap::Args;
use springnet::study::fit_size::{fit_groups, read_size_table, write_fits, GroupFit};
use std::path::PathBuf;

/// Flags of `springnet fit-size`.
#[derive(Args, Debug)]
pub struct FitSizeArgs {
    /// A sweep folder (its summary.csv) or a CSV file.
    #[arg(value_name = "DIR_OR_CSV")]
    pub input: PathBuf,
    /// Where to write fit.json [default: beside the input].
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print nothing.
    #[arg(long)]
    pub quiet: bool,
}

/// One line on a group's fit: its parameters as given (a column the table lacks shows as "-").
fn describe(group: &GroupFit) -> String {
    let shown = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| v.to_string());
    let name = format!(
        "p {} T* {} lambda {}",
        shown(group.p),
        shown(group.tstar),
        shown(group.lambda)
    );
    match &group.fit {
        Some(f) => format!(
            "{name}: alpha = {:.4} +- {:.4}, beta = {:.4} +- {:.4}, sigma_inf = {:.6} +- {:.6} \
             (reduced chi2 {:.2})",
            f.alpha, f.alpha_se, f.beta, f.beta_se, f.sigma_inf, f.sigma_inf_se, f.reduced_chi2
        ),
        None => format!("{name}: no fit: {}", group.error.as_deref().unwrap_or("")),
    }
}

/// `springnet fit-size`.
pub fn main(args: FitSizeArgs) -> Result<(), Failure> {
    let path = if args.input.is_dir() {
        args.input.join(springnet::study::sweep::SUMMARY_FILE)
    } else {
        args.input.clone()
    };
    let rows = read_size_table(&path).map_err(Failure::input)?;
    let fits = fit_groups(&rows);
    if !args.quiet {
        for group in &fits {
            println!("{}", describe(group));
        }
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| path.with_file_name("fit.json"));
    write_fits(&out, &fits).map_err(Failure::input)?;
    let failed = fits.iter().filter(|g| g.failed).count();
    if failed > 0 {
        return Err(Failure::numerical(anyhow::anyhow!(
            "{failed} of {} fits did not converge (see {})",
            fits.len(),
            out.display()
        )));
    }
    Ok(())
}
