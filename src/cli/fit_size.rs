//! `springnet fit-size`: the finite-size law sigma_p(L) = (L / alpha)^(-beta) + sigma_inf with
//! standard errors, and L_min (smallest maximum stress drop), per (p, T*, lambda) group of a
//! sweep's summary.csv (or any CSV with columns size, peak_stress[, peak_stress_sem,
//! max_stress_drop, p, tstar, lambda]).

use super::Failure;
use anyhow::Context;
use clap::Args;
use serde::{Deserialize, Serialize};
use springnet::observe::files::write_atomic;
use springnet::study::fit_size::{
    fit_size_law, size_of_smallest_drop, FitError, SizeFit, SizePoint,
};
use std::collections::BTreeMap;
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

#[derive(Deserialize)]
struct InputRow {
    size: f64,
    peak_stress: f64,
    #[serde(default)]
    peak_stress_sem: Option<f64>,
    #[serde(default)]
    max_stress_drop: Option<f64>,
    #[serde(default)]
    p: Option<f64>,
    #[serde(default)]
    tstar: Option<f64>,
    #[serde(default)]
    lambda: Option<f64>,
}

#[derive(Serialize)]
struct GroupFit {
    p: Option<f64>,
    tstar: Option<f64>,
    lambda: Option<f64>,
    sizes: Vec<f64>,
    #[serde(flatten)]
    fit: Option<SizeFit>,
    /// Why there is no fit, if there is none.
    error: Option<String>,
    /// The size where the mean maximum stress drop is smallest.
    l_min: Option<f64>,
    /// That size is the largest of the group: the drop may fall further beyond it, so L_min is
    /// only bounded from below.
    l_min_is_lower_bound: bool,
}

/// `springnet fit-size`.
pub fn main(args: FitSizeArgs) -> Result<(), Failure> {
    let path = if args.input.is_dir() {
        args.input.join(springnet::study::sweep::SUMMARY_FILE)
    } else {
        args.input.clone()
    };
    let mut reader = csv::Reader::from_path(&path)
        .with_context(|| format!("reading {}", path.display()))
        .map_err(Failure::input)?;
    let rows: Vec<InputRow> = reader
        .deserialize()
        .collect::<Result<_, _>>()
        .with_context(|| format!("reading {}", path.display()))
        .map_err(Failure::input)?;
    let mut groups: BTreeMap<String, Vec<InputRow>> = BTreeMap::new();
    for r in rows {
        groups
            .entry(format!("{:?}_{:?}_{:?}", r.p, r.tstar, r.lambda))
            .or_default()
            .push(r);
    }
    let mut fits = Vec::new();
    let mut failed = 0;
    for group in groups.values() {
        let points: Vec<SizePoint> = group
            .iter()
            .map(|r| SizePoint {
                size: r.size,
                peak_stress: r.peak_stress,
                peak_stress_sem: r.peak_stress_sem.unwrap_or(0.0),
            })
            .collect();
        let drops: Vec<(f64, f64)> = group
            .iter()
            .filter_map(|r| r.max_stress_drop.map(|d| (r.size, d)))
            .collect();
        let result = fit_size_law(&points);
        failed += matches!(result, Err(FitError::NoConvergence(_) | FitError::Singular)) as usize;
        let (fit, error) = match result {
            Ok(f) => (Some(f), None),
            Err(e) => (None, Some(e.to_string())),
        };
        if !args.quiet {
            // A group's parameters as given (a column the CSV lacks shows as "-").
            let shown = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| v.to_string());
            let group_name = format!(
                "p {} T* {} lambda {}",
                shown(group[0].p),
                shown(group[0].tstar),
                shown(group[0].lambda)
            );
            match &fit {
                Some(f) => println!(
                    "{group_name}: alpha = {:.4} +- {:.4}, beta = {:.4} +- {:.4}, sigma_inf = {:.6} +- {:.6} (reduced chi2 {:.2})",
                    f.alpha, f.alpha_se, f.beta, f.beta_se, f.sigma_inf, f.sigma_inf_se, f.reduced_chi2
                ),
                None => println!("{group_name}: no fit: {}", error.as_deref().unwrap_or("")),
            }
        }
        fits.push(GroupFit {
            p: group[0].p,
            tstar: group[0].tstar,
            lambda: group[0].lambda,
            sizes: points.iter().map(|p| p.size).collect(),
            fit,
            error,
            l_min: size_of_smallest_drop(&drops),
            l_min_is_lower_bound: size_of_smallest_drop(&drops)
                .is_some_and(|l| drops.iter().all(|d| d.0 <= l)),
        });
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| path.with_file_name("fit.json"));
    let text = serde_json::to_string_pretty(&fits).expect("fits serialise") + "\n";
    write_atomic(&out, text.as_bytes())
        .with_context(|| format!("writing {}", out.display()))
        .map_err(Failure::input)?;
    if failed > 0 {
        return Err(Failure::numerical(anyhow::anyhow!(
            "{failed} of {} fits did not converge (see {})",
            fits.len(),
            out.display()
        )));
    }
    Ok(())
}
