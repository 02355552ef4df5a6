//! A scheme against the paper's (lammps at dt = 0.001, every time kept in tau) over a grid of
//! T* x p, paired by network: peak stress, phi_p and failure strain (fracture), the stress along
//! the curve (unbreakable) or E and Gamma_mech (the modulus protocol), each row and each
//! observable's combined z judged with Holm's correction against an equivalence margin.

use crate::compare::stats::mean_sem;
use crate::network::Network;
use crate::observe::trace_descriptors::describe;
use crate::observe::TraceRow;
use crate::protocol::fracture::run;
use crate::protocol::sink::MemorySink;
use crate::scene::RunConfig;
use rayon::prelude::*;
use serde::Serialize;

/// What [`run_scheme_grid`] compares: the scene's scheme against the paper's on a grid.
#[derive(Clone, Debug)]
pub struct GridOptions {
    /// Reduced temperatures T*.
    pub tstars: Vec<f64>,
    /// Bond probabilities p.
    pub p_values: Vec<f64>,
    /// Networks per grid point (each point its own seeds, from base.seed on), each run once
    /// by either scheme.
    pub seeds: u64,
    /// Run the linear modulus protocol instead of the deformation, and compare E and
    /// Gamma_mech ([`MODULUS_OBSERVABLES`]).
    pub modulus: Option<crate::protocol::modulus::ModulusTimes>,
}

/// What a modulus grid compares: Young's modulus E (units of mu) and Gamma_mech (length^2 /
/// strain^2) of each network, in table order.
pub const MODULUS_OBSERVABLES: [&str; 2] = ["youngs_modulus", "gamma_mech"];

/// The observables of the grid comparison of fracture runs, in table order.
pub const GRID_OBSERVABLES: [&str; 3] = ["peak_stress", "phi_p", "failure_strain"];

/// Where an unbreakable grid reads the stress, as fractions of the scene's final strain (at
/// 100 % strain: 10, 30, 60 and 100 %): the soft start, the stiffening and the stiff end of
/// figure 3's curves.
pub const UNBREAKABLE_STRAIN_FRACTIONS: [f64; 4] = [0.1, 0.3, 0.6, 1.0];

/// Half-width of the strain window over which an unbreakable grid averages the stress, as a
/// fraction of the final strain (every trace row in the window counts; at 100 % strain and
/// erate 0.01, +-1 % strain is 21 rows).
const UNBREAKABLE_WINDOW: f64 = 0.01;

/// The observables a grid compares on `scheme`'s scene: peak stress, phi_p and failure strain of
/// fracture runs; the stress at [`UNBREAKABLE_STRAIN_FRACTIONS`] of the final strain of
/// unbreakable ones (named `stress_at_STRAIN`); E and Gamma_mech of the modulus protocol.
pub fn grid_observables(scheme: &RunConfig, opts: &GridOptions) -> Vec<String> {
    if opts.modulus.is_some() {
        return MODULUS_OBSERVABLES.iter().map(|o| o.to_string()).collect();
    }
    match scheme.break_stretch {
        Some(_) => GRID_OBSERVABLES.iter().map(|o| o.to_string()).collect(),
        None => UNBREAKABLE_STRAIN_FRACTIONS
            .iter()
            .map(|f| format!("stress_at_{}", round_strain(f * scheme.max_strain)))
            .collect(),
    }
}

/// A strain as the observable's name gives it (no float noise such as 0.30000000000000004).
fn round_strain(strain: f64) -> f64 {
    (strain * 1e6).round() / 1e6
}

/// The mean stress of the trace rows within [`UNBREAKABLE_WINDOW`] x `max_strain` of `strain`
/// (None if the trace holds none there).
fn stress_near(rows: &[TraceRow], strain: f64, max_strain: f64) -> Option<f64> {
    let half = UNBREAKABLE_WINDOW * max_strain;
    let near: Vec<f64> = rows
        .iter()
        .filter(|r| (r.strain - strain).abs() <= half)
        .map(|r| r.stress)
        .collect();
    (!near.is_empty()).then(|| near.iter().sum::<f64>() / near.len() as f64)
}

/// One observable at one grid point: the scheme against the paper's scheme on the same
/// networks (independent noise), as paired differences.
#[derive(Clone, Debug, Serialize)]
pub struct GridRow {
    pub tstar: f64,
    pub p: f64,
    /// peak_stress (stress / mu), phi_p (broken fraction at the end of the peak event) or
    /// failure_strain (strain where the network stopped percolating in y); for unbreakable
    /// scenes stress_at_STRAIN (stress / mu averaged over strain +- 1 % of the final strain).
    pub observable: String,
    /// The paper's scheme (LAMMPS mirror at dt = 0.001): mean and SEM.
    pub reference: f64,
    pub reference_sem: f64,
    /// The scheme under test: mean and SEM.
    pub scheme: f64,
    pub scheme_sem: f64,
    /// Mean paired difference scheme - reference and its SEM.
    pub difference: f64,
    pub difference_sem: f64,
    /// difference / difference_sem (a paired t with pairs - 1 degrees of freedom).
    pub z: f64,
    /// Two-sided p-value of "no difference", and after Holm's correction over every row.
    pub p_value: f64,
    pub p_holm: f64,
    /// |difference| <= reference_sem: the bias is below the ensemble's own uncertainty.
    pub within_one_sem: bool,
    /// The equivalence margin of this row (the observable's units): [`GridVerdict::margin_sd`]
    /// times the network-to-network standard deviation of the paper's ensemble (set by
    /// [`judge_grid`]).
    pub margin: f64,
    /// The difference is shown to lie inside +-margin: |difference| + q SEM < margin, q the
    /// normal quantile of alpha / 2 shared over the rows (Bonferroni; set by [`judge_grid`]).
    pub within_margin: bool,
    /// agrees (no difference found), differs within the margin, differs, untested (fewer
    /// than two pairs), or runs stopped (a run of the row stopped with an error); set by
    /// [`judge_grid`].
    pub verdict: &'static str,
    /// Networks where both runs have the observable (failure strain: both failed).
    pub pairs: usize,
    /// Networks whose run stopped with an error (numerical failure, the jump detector) on the
    /// paper's side and on the scheme's. Either fails the grid: the pairs left are a selection.
    pub reference_errors: usize,
    pub scheme_errors: usize,
}

/// The grid's observables of one run, in [`grid_observables`] order (None where a run has
/// none); Err if the run stopped with an error.
type GridObservables = Result<Vec<Option<f64>>, ()>;

fn grid_run(
    cfg: &RunConfig,
    modulus: Option<&crate::protocol::modulus::ModulusTimes>,
) -> GridObservables {
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed).map_err(|_| ())?;
    if let Some(times) = modulus {
        return match crate::protocol::modulus::measure(cfg, &network, &times.protocol(cfg.dt)) {
            Ok(m) => Ok(vec![Some(m.youngs_modulus), Some(m.gamma_mech)]),
            // Nothing percolates: no modulus on either side, no pair (not an error).
            Err(crate::protocol::modulus::ModulusError::NothingPercolates { .. }) => {
                Ok(vec![None, None])
            }
            Err(_) => Err(()),
        };
    }
    let mut sink = MemorySink::default();
    let outcome = run(cfg, &network, &mut sink).map_err(|_| ())?;
    Ok(match cfg.break_stretch {
        Some(_) => {
            let d = describe(&sink.rows, outcome.n_bonds);
            vec![
                d.peak_stress,
                d.broken_fraction_at_peak,
                outcome.failure_strain,
            ]
        }
        None => UNBREAKABLE_STRAIN_FRACTIONS
            .iter()
            .map(|f| stress_near(&sink.rows, f * cfg.max_strain, cfg.max_strain))
            .collect(),
    })
}

/// Runs `scheme` (the scene as it will run) and the paper's scheme (the same scene at the
/// paper's integrator and dt, times kept in tau) on every grid point and network, to failure
/// (an unbreakable scene: to its final strain), and compares them ([`grid_observables`]). Errors if the paper's dt does not divide the scene's intervals.
pub fn run_scheme_grid(
    scheme: &RunConfig,
    opts: &GridOptions,
) -> Result<Vec<GridRow>, crate::scene::SceneError> {
    let paper = &crate::scene::PAPER_SCHEME;
    let reference = scheme.at_timestep(paper.integrator, paper.dt)?;
    let mut tasks = Vec::new();
    let mut point = 0;
    for &tstar in &opts.tstars {
        for &p in &opts.p_values {
            for k in 0..opts.seeds {
                for (side, base) in [(0usize, &reference), (1, scheme)] {
                    let mut cfg = base.clone();
                    // Networks and noise of their own at every grid point, so that the rows are
                    // independent (and their combined z means what it says).
                    (cfg.tstar, cfg.p, cfg.seed, cfg.until_failure) =
                        (tstar, p, base.seed + point * opts.seeds + k, true);
                    // Independent noise on the two sides of a pair.
                    cfg.noise_seed = crate::scene::derived_noise_seed(if side == 0 {
                        cfg.seed
                    } else {
                        cfg.seed ^ 0x0005_eed0_0000_0000
                    });
                    tasks.push((tstar, p, k, side, cfg));
                }
            }
            point += 1;
        }
    }
    let results: Vec<GridObservables> = tasks
        .par_iter()
        .map(|t| grid_run(&t.4, opts.modulus.as_ref()))
        .collect();
    let observables = grid_observables(scheme, opts);
    let mut rows = Vec::new();
    for &tstar in &opts.tstars {
        for &p in &opts.p_values {
            let result = |s: usize, k: u64| {
                tasks
                    .iter()
                    .zip(&results)
                    .find(|(t, _)| t.0 == tstar && t.1 == p && t.2 == k && t.3 == s)
                    .map(|(_, r)| r.clone())
            };
            let side = |s: usize, k: u64| result(s, k).and_then(|r| r.ok());
            let errors = |s: usize| {
                (0..opts.seeds)
                    .filter(|&k| matches!(result(s, k), Some(Err(()))))
                    .count()
            };
            let (reference_errors, scheme_errors) = (errors(0), errors(1));
            for (o, observable) in observables.iter().enumerate() {
                let pairs: Vec<(f64, f64)> = (0..opts.seeds)
                    .filter_map(|k| Some((side(0, k)?[o]?, side(1, k)?[o]?)))
                    .collect();
                let (a, b): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
                let d: Vec<f64> = pairs.iter().map(|(x, y)| y - x).collect();
                let (ra, rb, rd) = (mean_sem(&a), mean_sem(&b), mean_sem(&d));
                let test = (pairs.len() >= 2).then(|| crate::compare::stats::paired_t(&a, &b, 0.0));
                rows.push(GridRow {
                    tstar,
                    p,
                    observable: observable.clone(),
                    reference: ra.mean,
                    reference_sem: ra.sem,
                    scheme: rb.mean,
                    scheme_sem: rb.sem,
                    difference: rd.mean,
                    difference_sem: rd.sem,
                    z: test.map_or(f64::NAN, |t| t.statistic),
                    p_value: test.map_or(1.0, |t| t.p_value),
                    p_holm: f64::NAN,
                    within_one_sem: rd.mean.abs() <= ra.sem,
                    margin: f64::NAN,
                    within_margin: false,
                    verdict: "",
                    pairs: pairs.len(),
                    reference_errors,
                    scheme_errors,
                });
            }
        }
    }
    let adjusted = crate::compare::stats::holm(&rows.iter().map(|r| r.p_value).collect::<Vec<_>>());
    for (r, p) in rows.iter_mut().zip(adjusted) {
        r.p_holm = p;
    }
    Ok(rows)
}

/// The verdict of a grid: per row, and per observable over the whole grid.
#[derive(Clone, Debug, Serialize)]
pub struct GridVerdict {
    /// Stouffer's combined z of each observable (sum of the rows' normal-equivalent z /
    /// sqrt(rows)): a bias of one sign at every point shows here long before it shows in any
    /// single row. With its two-sided p-value and the same after Holm over the observables.
    pub combined: Vec<(String, f64, f64, f64)>,
    /// Family-wise error rate: alpha / 2 for the rows (Holm over all of them) and alpha / 2 for
    /// the combined z's (Holm over the observables).
    pub alpha: f64,
    /// Rows with fewer than two pairs (nothing to compare).
    pub untested: usize,
    /// Runs that stopped with an error, over the grid's points (counted once per point, not
    /// per observable): on the paper's side and on the scheme's.
    pub reference_errors: usize,
    pub scheme_errors: usize,
    /// The equivalence margin in standard deviations of the paper's ensemble (network to
    /// network): a difference shown to be smaller is too small to change an answer.
    pub margin_sd: f64,
    /// Differences were found, each shown to lie within the margin.
    pub within_margin: bool,
    /// Every row has pairs, and every difference found (of a row, or of an observable's
    /// combined z) lies within the margin.
    pub agree: bool,
}

/// The default of [`judge_grid`]'s margin: 0.1 standard deviations of the ensemble. A bias that
/// small is 0.8 SEM of a point of 60 networks (the paper's most) and would take about 800
/// networks per point to see in an unpaired comparison; the paired grid sees much less (the
/// fast path's stress lag of one step, docs/accuracy.md).
pub const GRID_MARGIN_SD: f64 = 0.1;

/// The verdict of `rows` at family-wise level `alpha` with an equivalence margin of `margin_sd`
/// ensemble standard deviations; fills each row's margin, within_margin and verdict.
///
/// A row differs when its Holm-adjusted p-value is below alpha / 2, an observable when its
/// combined (Stouffer) z over the grid is, after Holm over the observables. A difference counts
/// against the scheme only if it is not shown to lie within the margin (for an observable:
/// in every one of its rows). A paired grid at low T* sees biases far below any ensemble's
/// resolution, which is why agreement is judged against the margin, not against zero.
pub fn judge_grid(rows: &mut [GridRow], alpha: f64, margin_sd: f64) -> GridVerdict {
    use statrs::distribution::{ContinuousCDF, Normal};
    let normal = Normal::new(0.0, 1.0).expect("unit normal");
    let mut observables: Vec<String> = Vec::new();
    for r in rows.iter() {
        if !observables.contains(&r.observable) {
            observables.push(r.observable.clone());
        }
    }
    let combined: Vec<(&str, f64, f64)> = observables
        .iter()
        .map(|o| {
            let zs: Vec<f64> = rows
                .iter()
                .filter(|r| r.observable == *o && r.z.is_finite())
                .map(|r| {
                    r.z.signum()
                        * normal.inverse_cdf((1.0 - r.p_value / 2.0).clamp(0.5, 1.0 - 1e-16))
                })
                .collect();
            let z = zs.iter().sum::<f64>() / (zs.len().max(1) as f64).sqrt();
            (o.as_str(), z, 2.0 * normal.sf(z.abs()))
        })
        .collect();
    let adjusted = crate::compare::stats::holm(&combined.iter().map(|c| c.2).collect::<Vec<_>>());
    let combined: Vec<(String, f64, f64, f64)> = combined
        .iter()
        .zip(adjusted)
        .map(|(&(o, z, p), h)| (o.to_string(), z, p, h))
        .collect();
    let half = alpha / 2.0;
    let q = normal.inverse_cdf(1.0 - half / rows.len().max(1) as f64);
    for r in rows.iter_mut() {
        r.margin = margin_sd * r.reference_sem * (r.pairs as f64).sqrt();
        r.within_margin = r.pairs >= 2 && r.difference.abs() + q * r.difference_sem < r.margin;
        r.verdict = match (r.pairs >= 2, r.p_holm < half, r.within_margin) {
            _ if r.reference_errors + r.scheme_errors > 0 => "runs stopped",
            (false, ..) => "untested",
            (true, false, _) => "agrees",
            (true, true, true) => "differs within the margin",
            (true, true, false) => "differs",
        };
    }
    // A row without two pairs tested nothing (its runs failed, or no network failed in both
    // schemes): the grid cannot say it agrees.
    let untested = rows.iter().filter(|r| r.pairs < 2).count();
    // An observable's bias over the grid: the mean of its rows' differences in ensemble
    // standard deviations, shown within the margin with the same q shared over the
    // observables (each row is also held to the margin on its own above).
    let q_combined = normal.inverse_cdf(1.0 - half / combined.len().max(1) as f64);
    let mean_within = |o: &str| {
        let sd = |r: &GridRow| r.reference_sem * (r.pairs as f64).sqrt();
        let standardized: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.observable == o && r.pairs >= 2)
            .map(|r| (r.difference / sd(r), r.difference_sem / sd(r)))
            .collect();
        let n = standardized.len() as f64;
        let mean = standardized.iter().map(|s| s.0).sum::<f64>() / n;
        let sem = standardized.iter().map(|s| s.1 * s.1).sum::<f64>().sqrt() / n;
        n > 0.0 && mean.abs() + q_combined * sem < margin_sd
    };
    let rows_ok = rows
        .iter()
        .all(|r| r.verdict == "agrees" || r.verdict == "differs within the margin");
    let combined_ok = combined.iter().all(|c| c.3 >= half || mean_within(&c.0));
    let found = rows.iter().any(|r| r.p_holm < half) || combined.iter().any(|c| c.3 < half);
    // A stopped run leaves a selection of networks behind: the grid cannot say it agrees.
    let per_point = observables.len().max(1);
    let reference_errors = rows
        .iter()
        .step_by(per_point)
        .map(|r| r.reference_errors)
        .sum();
    let scheme_errors = rows
        .iter()
        .step_by(per_point)
        .map(|r| r.scheme_errors)
        .sum();
    let agree = untested == 0 && reference_errors + scheme_errors == 0 && rows_ok && combined_ok;
    GridVerdict {
        combined,
        alpha,
        untested,
        reference_errors,
        scheme_errors,
        margin_sd,
        within_margin: agree && found,
        agree,
    }
}

/// The grid as a Markdown table: one line per (T*, p), each observable as reference, scheme
/// (mean ± SEM) and z; then the verdict.
pub fn grid_markdown(rows: &[GridRow], scheme: &str, verdict: &GridVerdict) -> String {
    use std::fmt::Write as _;
    let mut md = format!(
        "Scheme {scheme} against the paper's scheme (lammps, dt = 0.001), paired \
        by network (independent noise).\n\n"
    );
    let per_point = verdict.combined.len().max(1);
    md += "| T* | p |";
    for (o, ..) in &verdict.combined {
        let _ = write!(md, " {}: paper | scheme | z |", o.replace('_', " "));
    }
    md += &format!("\n|---|---|{}\n", "---|---|---|".repeat(per_point));
    // Four decimals where they carry the digits (stress ~ 1e-3 and up, fractions, strains);
    // four significant digits below (the soft start of an unbreakable network).
    let pm = |m: f64, s: f64| match m {
        m if !m.is_finite() => "-".into(),
        m if m == 0.0 || m.abs() >= 1e-3 => format!("{m:.4} ± {s:.4}"),
        m => format!("{m:.3e} ± {s:.1e}"),
    };
    for chunk in rows.chunks(per_point) {
        let _ = write!(md, "| {:e} | {} |", chunk[0].tstar, chunk[0].p);
        for r in chunk {
            let flag = match r.verdict {
                "differs" => " **(differs)**",
                "differs within the margin" => " (within margin)",
                _ => "",
            };
            let _ = write!(
                md,
                " {} | {} | {:+.2}{flag} |",
                pm(r.reference, r.reference_sem),
                pm(r.scheme, r.scheme_sem),
                r.z
            );
        }
        md += "\n";
    }
    let finite: Vec<&GridRow> = rows.iter().filter(|r| r.z.is_finite()).collect();
    let worst = finite.iter().map(|r| r.z.abs()).fold(0.0, f64::max);
    let below_one = finite.iter().filter(|r| r.z.abs() < 1.0).count();
    let within = rows.iter().filter(|r| r.within_one_sem).count();
    let _ = writeln!(
        md,
        "\nz = paired difference / its SEM. Worst |z| = {worst:.2}; |z| < 1 in \
        {below_one} of {} rows (about 68 % expected without a bias).",
        finite.len()
    );
    let _ = writeln!(
        md,
        "Bias within one reference SEM (|difference| <= SEM of the paper's \
        ensemble): {within} of {} rows.",
        rows.len()
    );
    let combined: Vec<String> = verdict
        .combined
        .iter()
        .map(|(o, z, _, h)| format!("{o} {z:+.2} (p Holm {h:.3})"))
        .collect();
    let _ = writeln!(
        md,
        "Combined (Stouffer) z of each observable over the grid: {}.",
        combined.join(", ")
    );
    if verdict.untested > 0 {
        let _ = writeln!(
            md,
            "{} of {} rows have fewer than two networks with the observable in \
            both schemes: untested.",
            verdict.untested,
            rows.len()
        );
    }
    let inside = rows
        .iter()
        .filter(|r| r.verdict == "differs within the margin")
        .count();
    if inside > 0 {
        let largest = rows
            .iter()
            .filter(|r| r.pairs >= 2)
            .map(|r| r.difference.abs() / (r.reference_sem * (r.pairs as f64).sqrt()))
            .fold(0.0, f64::max);
        let _ = writeln!(
            md,
            "{inside} rows differ within the margin of {} ensemble standard deviations (largest \
                |difference| {largest:.3} SD).",
            verdict.margin_sd
        );
    }
    if verdict.reference_errors + verdict.scheme_errors > 0 {
        let _ = writeln!(
            md,
            "Runs that stopped with an error (numerical failure or the jump detector): {} of the \
                scheme's, {} of the paper's. The pairs left are a selection of the networks.",
            verdict.scheme_errors, verdict.reference_errors
        );
    }
    let text = match (
        verdict.agree,
        verdict.within_margin,
        verdict.untested,
        verdict.reference_errors + verdict.scheme_errors,
    ) {
        (true, false, ..) => "agrees with the paper's scheme everywhere",
        (true, true, ..) => {
            "agrees with the paper's scheme within the margin everywhere \
            (differences found, each smaller)"
        }
        (false, _, _, stopped) if stopped > 0 => {
            "is not shown to agree (runs stopped with an \
            error)"
        }
        (false, _, 0, _) => "differs from the paper's scheme",
        (false, ..) => "is not shown to agree (untested rows)",
    };
    let _ = writeln!(
        md,
        "Verdict at family-wise alpha = {} (alpha/2 for the {} rows, Holm; alpha/2 for the {} \
            combined z's, Holm): the scheme {text}.",
        verdict.alpha,
        rows.len(),
        verdict.combined.len()
    );
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row of `pairs` networks whose paper ensemble has standard deviation 1 and whose paired
    /// difference is `difference` ± `sem`, with the p-value of that z (Holm left to equal it).
    fn row(observable: &str, difference: f64, sem: f64, pairs: usize) -> GridRow {
        use statrs::distribution::{ContinuousCDF, Normal};
        let z = difference / sem;
        let p = 2.0 * Normal::new(0.0, 1.0).unwrap().sf(z.abs());
        GridRow {
            tstar: 1e-8,
            p: 0.9,
            observable: observable.into(),
            reference: 10.0,
            reference_sem: 1.0 / (pairs as f64).sqrt(),
            scheme: 10.0 + difference,
            scheme_sem: 1.0 / (pairs as f64).sqrt(),
            difference,
            difference_sem: sem,
            z,
            p_value: p,
            p_holm: (p * 2.0).min(1.0),
            within_one_sem: false,
            margin: f64::NAN,
            within_margin: false,
            verdict: "",
            pairs,
            reference_errors: 0,
            scheme_errors: 0,
        }
    }

    #[test]
    fn a_tiny_bias_the_pairs_resolve_differs_within_the_margin_and_passes() {
        // 0.01 SD, seen at z = 100 (the fast path's stress lag at T* = 1e-8).
        let mut rows = vec![
            row("stress_at_1", 0.01, 1e-4, 32),
            row("stress_at_0.5", 0.0, 1e-3, 32),
        ];
        let v = judge_grid(&mut rows, 0.05, GRID_MARGIN_SD);
        assert_eq!(rows[0].verdict, "differs within the margin");
        assert_eq!(rows[1].verdict, "agrees");
        assert!(v.agree && v.within_margin, "{v:?}");
        // The same bias against a margin of zero fails.
        let v = judge_grid(&mut rows, 0.05, 0.0);
        assert_eq!(rows[0].verdict, "differs");
        assert!(!v.agree);
    }

    #[test]
    fn a_bias_beyond_the_margin_or_too_uncertain_to_bound_differs() {
        // 0.3 SD: beyond the margin.
        let mut rows = vec![row("peak_stress", 0.3, 0.01, 32)];
        assert!(!judge_grid(&mut rows, 0.05, GRID_MARGIN_SD).agree);
        assert_eq!(rows[0].verdict, "differs");
        // 0.09 SD found at z = 9, but with its SEM (0.01) not shown below 0.1 SD.
        let mut rows = vec![row("peak_stress", 0.09, 0.01, 32)];
        assert!(!judge_grid(&mut rows, 0.05, GRID_MARGIN_SD).agree);
        // A row with one pair is untested, and the grid does not agree.
        let mut rows = vec![row("failure_strain", 0.0, 1.0, 1)];
        let v = judge_grid(&mut rows, 0.05, GRID_MARGIN_SD);
        assert_eq!(
            (rows[0].verdict, v.untested, v.agree),
            ("untested", 1, false)
        );
    }

    #[test]
    fn a_run_that_stopped_fails_the_grid_even_when_the_pairs_left_agree() {
        // 31 pairs that agree, and one network whose run on the scheme stopped.
        let mut rows = vec![
            row("peak_stress", 0.0, 0.01, 31),
            row("phi_p", 0.0, 0.01, 31),
        ];
        assert!(judge_grid(&mut rows, 0.05, GRID_MARGIN_SD).agree);
        for r in &mut rows {
            r.scheme_errors = 1;
        }
        let v = judge_grid(&mut rows, 0.05, GRID_MARGIN_SD);
        assert_eq!(
            (rows[0].verdict, v.scheme_errors, v.agree),
            ("runs stopped", 1, false)
        );
        assert!(grid_markdown(&rows, "test", &v).contains("runs stopped with an error"));
    }
}
