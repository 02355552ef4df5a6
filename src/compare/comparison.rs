//! The comparison of two sets of runs (say native and LAMMPS), from the tests of [`super::stats`]:
//! mean and standard error of each set, paired t-tests when both sets hold the same network seeds
//! (same network, different noise) and Welch's t-test otherwise, two one-sided tests (TOST) for
//! equivalence within a margin, a pooled two-sample Kolmogorov–Smirnov test on the breaking
//! strains, and Holm's step-down correction over every test of a comparison at once, so that the
//! overall verdict "agree" holds with family-wise error at most alpha. No I/O here.
//!
//! Each quantity gets one of four verdicts:
//!
//! - *differs*: the Holm-adjusted p-value is below alpha, and TOST cannot show |B - A| below the
//!   margin;
//! - *different, within the margin*: the difference is detected, but TOST shows it smaller than
//!   the margin. It is real but below the size the margin declares to matter, as for a
//!   reported temperature 0.1 % apart at an SEM of 0.01 %. It does not make the sets disagree,
//!   and the report names it with its size;
//! - *equivalent*: no difference, and TOST shows that |B - A| is below the margin at level
//!   alpha. TOST is an intersection-union test, so claiming equivalence for every quantity at
//!   once needs no correction;
//! - *no detectable difference*: neither; the sets are too small or too noisy to bound the
//!   difference by the margin.
//!
//! Holm runs over all tests of a comparison together (every stress bin, every broken-bond bin,
//! the scalars and the KS test), not per family: the overall verdict is then one test with
//! family-wise error at most alpha, at the price of power in each bin. The KS test pools the
//! breaking strains of every run of a set; bonds of one run break in correlated avalanches, so
//! the pooled strains are not independent and its p-value is an approximation (too small, if
//! anything: it errs towards reporting a difference).

use super::stats::{
    detectable_difference, holm, ks_two_sample, mean_sem, networks_for, paired_t, welch_t, MeanSem,
    TestOutcome, RESOLUTION_POWER,
};
use crate::observe::trace_descriptors::{describe, Descriptors};
use crate::observe::{BrokenRow, TraceRow};
use serde::Serialize;

/// What one run contributes to a comparison.
#[derive(Clone, Debug)]
pub struct RunData {
    /// Name (the run folder), for reports.
    pub name: String,
    /// Network seed: runs of two sets with the same seed share their network.
    pub seed: u64,
    /// Bonds at the start of the deformation.
    pub n_bonds: usize,
    /// The trace, step 0 = start of the deformation.
    pub trace: Vec<TraceRow>,
    /// Every broken bond.
    pub broken: Vec<BrokenRow>,
    /// Strain at which the network stopped percolating in y (None if it never did).
    pub failure_strain: Option<f64>,
}

/// Settings of a comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareOptions {
    /// Family-wise error rate of the whole comparison (and level of the equivalence tests).
    pub alpha: f64,
    /// Equivalence margin as a fraction of each quantity's scale (the mean peak stress for the
    /// stress bins, the mean broken fraction per bin (final fraction / bins) for the broken-bond
    /// bins, the pooled mean
    /// magnitude for the scalar descriptors).
    pub margin: f64,
    /// Width of the strain bins.
    pub bin: f64,
    /// A resolution asked for, as a fraction of each headline observable's mean in set A: the
    /// report then says how many networks per set would detect it (a planning answer; `None`:
    /// not asked).
    pub resolve: Option<f64>,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            alpha: 0.05,
            margin: 0.05,
            bin: 0.01,
            resolve: None,
        }
    }
}

/// The observables a comparison states its resolution for, with the stress curve.
pub const HEADLINE: [&str; 5] = [
    "peak_stress",
    "broken_fraction_at_peak",
    "failure_strain",
    "broken_fraction_final",
    "mean_temperature",
];

/// What a comparison could see in one headline observable, relative to set A's mean.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Resolution {
    /// The observable ("peak_stress", ..., or "stress_curve": the median over the stress bins).
    pub quantity: String,
    /// (B - A) / |A| (NaN for the stress curve).
    pub difference: f64,
    /// Its 95 % confidence interval, relative to |A| (NaN for the stress curve).
    pub ci95: (f64, f64),
    /// The smallest |B - A| / |A| detected in 80 % of repetitions at Holm's strictest level.
    pub detectable: f64,
    /// Networks per set that would detect the resolution asked for (`resolve`), if asked.
    pub networks_needed: Option<usize>,
}

/// Paired (same network seeds in both sets) or unpaired design.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Design {
    /// Runs paired by network seed; tests on the differences B - A.
    Paired,
    /// Independent sets; Welch's tests.
    Unpaired,
}

/// Verdict on one quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// No difference, and |B - A| is shown to be below the margin.
    Equivalent,
    /// No difference detected, but the margin could not be shown either.
    NoDetectableDifference,
    /// The Holm-adjusted p-value is below alpha, and |B - A| is shown to be below the margin.
    DiffersWithinMargin,
    /// The Holm-adjusted p-value is below alpha, and |B - A| is not shown below the margin.
    Differs,
}

impl Verdict {
    /// Short name for tables.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Equivalent => "equivalent",
            Verdict::NoDetectableDifference => "no detectable difference",
            Verdict::DiffersWithinMargin => "different, within the margin",
            Verdict::Differs => "DIFFERS",
        }
    }
}

/// Which group of quantities a row belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Mean stress in a strain bin.
    StressBin,
    /// Fraction of the bonds that broke within a strain bin.
    BrokenBin,
    /// A per-run scalar (peak stress, ...).
    Scalar,
    /// A distribution (breaking strains).
    Distribution,
}

/// One tested quantity.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuantityRow {
    /// Name, e.g. "stress" or "peak_stress".
    pub quantity: String,
    /// Its family.
    pub family: Family,
    /// Strain bin [low, high) for binned quantities.
    pub bin: Option<(f64, f64)>,
    /// Set A.
    pub a: MeanSem,
    /// Set B.
    pub b: MeanSem,
    /// The test.
    pub outcome: TestOutcome,
    /// Equivalence margin in the quantity's units (None when not tested for equivalence).
    pub margin: Option<f64>,
    /// Holm-adjusted p-value over every test of the comparison.
    pub p_adjusted: f64,
    /// The smallest |B - A| this test detects in 80 % of repetitions at Holm's strictest level
    /// alpha / (tests in the family), from the measured spread and the network count; `None`
    /// for KS and spread-free rows.
    pub detectable: Option<f64>,
    /// Verdict.
    pub verdict: Verdict,
}

/// Per-bin means of both sets, for charts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BinCurves {
    /// Bin centres (strain).
    pub strain: Vec<f64>,
    /// Mean stress per bin, set A and B.
    pub stress_a: Vec<MeanSem>,
    /// As `stress_a`, set B.
    pub stress_b: Vec<MeanSem>,
    /// Mean cumulative broken fraction per bin, set A.
    pub broken_a: Vec<MeanSem>,
    /// As `broken_a`, set B.
    pub broken_b: Vec<MeanSem>,
}

/// The comparison of two sets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Paired or unpaired.
    pub design: Design,
    /// Settings.
    pub options: CompareOptions,
    /// Runs of set A and B that entered.
    pub n_a: usize,
    /// As `n_a`, set B.
    pub n_b: usize,
    /// Largest strain reached by every run; bins stop there.
    pub common_max_strain: f64,
    /// Every tested quantity, stress bins first.
    pub rows: Vec<QuantityRow>,
    /// Curves for charts.
    pub curves: BinCurves,
    /// Runs left out (by the caller), with the reason, for the report.
    pub excluded: Vec<String>,
    /// Quantities not compared because too few runs have them, with the counts.
    pub not_compared: Vec<String>,
}

impl Comparison {
    /// True iff no quantity differs after the Holm correction.
    pub fn agree(&self) -> bool {
        self.rows.iter().all(|r| r.verdict != Verdict::Differs)
    }

    /// True iff every quantity with a margin is shown within it (equivalent, or different
    /// within the margin).
    pub fn equivalent(&self) -> bool {
        self.rows.iter().filter(|r| r.margin.is_some()).all(|r| {
            matches!(
                r.verdict,
                Verdict::Equivalent | Verdict::DiffersWithinMargin
            )
        })
    }

    /// Holm's strictest level, alpha / (tests in the family): the level of the resolution.
    pub fn strictest_level(&self) -> f64 {
        self.options.alpha / self.rows.len().max(1) as f64
    }

    /// The resolution of each headline observable the comparison has ([`HEADLINE`]), then of
    /// the stress curve (the median over its bins of each bin's resolution relative to its
    /// mean in A).
    pub fn resolution(&self) -> Vec<Resolution> {
        let level = self.strictest_level();
        let needed = |row: &QuantityRow, scale: f64| {
            let n = row.a.n.min(row.b.n);
            self.options.resolve.and_then(|target| {
                networks_for(row.outcome.se, n, target * scale, level, RESOLUTION_POWER)
            })
        };
        let mut out: Vec<Resolution> = HEADLINE
            .iter()
            .filter_map(|&name| {
                let row = self.rows.iter().find(|r| r.quantity == name)?;
                let scale = row.a.mean.abs();
                let detectable = row.detectable? / scale;
                Some(Resolution {
                    quantity: name.to_string(),
                    difference: row.outcome.difference / scale,
                    ci95: (row.outcome.ci95.0 / scale, row.outcome.ci95.1 / scale),
                    detectable,
                    networks_needed: needed(row, scale),
                })
            })
            .filter(|r| r.detectable.is_finite())
            .collect();
        let mut bins: Vec<(f64, &QuantityRow)> = self
            .rows
            .iter()
            .filter(|r| r.family == Family::StressBin && r.a.mean.abs() > 0.0)
            .filter_map(|r| Some((r.detectable? / r.a.mean.abs(), r)))
            .collect();
        if !bins.is_empty() {
            bins.sort_by(|x, y| x.0.total_cmp(&y.0));
            let (detectable, row) = bins[bins.len() / 2];
            out.push(Resolution {
                quantity: "stress_curve".into(),
                difference: f64::NAN,
                ci95: (f64::NAN, f64::NAN),
                detectable,
                networks_needed: needed(row, row.a.mean.abs()),
            });
        }
        out
    }

    /// The rows that differ.
    pub fn differing(&self) -> impl Iterator<Item = &QuantityRow> {
        self.rows.iter().filter(|r| r.verdict == Verdict::Differs)
    }

    /// The rows whose difference is detected but shown smaller than the margin.
    pub fn different_within_margin(&self) -> impl Iterator<Item = &QuantityRow> {
        self.rows
            .iter()
            .filter(|r| r.verdict == Verdict::DiffersWithinMargin)
    }
}

/// A comparison that cannot be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StatsError {
    #[error("set {set} has {n} usable run(s); a comparison needs at least 2 per set")]
    TooFewRuns { set: &'static str, n: usize },
    #[error("--bin {0}: the strain bin width must be finite and > 0")]
    BadBin(f64),
    #[error("--alpha {0}: must lie in (0, 1)")]
    BadAlpha(f64),
    #[error("--margin {0}: must be finite and >= 0")]
    BadMargin(f64),
    #[error(
        "the runs share no strain range of one bin ({bin}): the shortest reaches strain {max}"
    )]
    NoCommonStrain { bin: f64, max: f64 },
}

/// Mean of the rows of `trace` with strain in [low, high), or None if there are none.
fn bin_mean(
    trace: &[TraceRow],
    low: f64,
    high: f64,
    value: impl Fn(&TraceRow) -> f64,
) -> Option<f64> {
    let values: Vec<f64> = trace
        .iter()
        .filter(|r| r.strain >= low && r.strain < high)
        .map(value)
        .collect();
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// The pairs (paired design) or the two columns (unpaired) of a per-run value that may be
/// missing; paired runs with a missing side are dropped as a pair.
fn columns(design: Design, a: &[Option<f64>], b: &[Option<f64>]) -> (Vec<f64>, Vec<f64>) {
    match design {
        Design::Paired => a
            .iter()
            .zip(b)
            .filter_map(|(x, y)| Some(((*x)?, (*y)?)))
            .unzip(),
        Design::Unpaired => (
            a.iter().flatten().copied().collect(),
            b.iter().flatten().copied().collect(),
        ),
    }
}

fn test(design: Design, a: &[f64], b: &[f64], margin: f64) -> TestOutcome {
    match design {
        Design::Paired if a.len() >= 2 => paired_t(a, b, margin),
        _ => welch_t(a, b, margin),
    }
}

/// Orders set B like set A by network seed when both hold the same seeds (each once).
fn pair_up(a: &mut [RunData], b: &mut [RunData]) -> Design {
    let seeds = |s: &[RunData]| {
        let mut v: Vec<u64> = s.iter().map(|r| r.seed).collect();
        v.sort_unstable();
        v
    };
    let (sa, sb) = (seeds(a), seeds(b));
    let unique = sa.windows(2).all(|w| w[0] != w[1]);
    if sa == sb && unique {
        a.sort_by_key(|r| r.seed);
        b.sort_by_key(|r| r.seed);
        Design::Paired
    } else {
        Design::Unpaired
    }
}

/// Compares set B with set A (differences are B - A).
pub fn compare(
    mut a: Vec<RunData>,
    mut b: Vec<RunData>,
    options: &CompareOptions,
) -> Result<Comparison, StatsError> {
    if !(options.bin > 0.0 && options.bin.is_finite()) {
        return Err(StatsError::BadBin(options.bin));
    }
    if !(options.alpha > 0.0 && options.alpha < 1.0) {
        return Err(StatsError::BadAlpha(options.alpha));
    }
    if !(options.margin >= 0.0 && options.margin.is_finite()) {
        return Err(StatsError::BadMargin(options.margin));
    }
    for (set, runs) in [("A", &a), ("B", &b)] {
        if runs.len() < 2 {
            return Err(StatsError::TooFewRuns { set, n: runs.len() });
        }
    }
    let design = pair_up(&mut a, &mut b);
    let common_max_strain = a
        .iter()
        .chain(&b)
        .map(|r| r.trace.last().map_or(0.0, |row| row.strain))
        .fold(f64::INFINITY, f64::min);
    // Only full bins; the tiny slack keeps a bin ending exactly at the last strain.
    let n_bins = (common_max_strain / options.bin + 1e-9).floor() as usize;
    if n_bins == 0 {
        return Err(StatsError::NoCommonStrain {
            bin: options.bin,
            max: common_max_strain,
        });
    }
    let descriptors = |runs: &[RunData]| -> Vec<_> {
        runs.iter().map(|r| describe(&r.trace, r.n_bonds)).collect()
    };
    let (da, db) = (descriptors(&a), descriptors(&b));
    let fraction = |r: &RunData, broken: f64| {
        if r.n_bonds > 0 {
            broken / r.n_bonds as f64
        } else {
            0.0
        }
    };
    let final_broken = |runs: &[RunData]| -> Vec<Option<f64>> {
        runs.iter()
            .map(|r| r.trace.last().map(|row| fraction(r, row.broken as f64)))
            .collect()
    };
    let (fa, fb) = (final_broken(&a), final_broken(&b));
    let peak_scale = {
        let peaks: Vec<f64> = da.iter().chain(&db).filter_map(|d| d.peak_stress).collect();
        mean_sem(&peaks).mean.abs()
    };
    let broken_scale = mean_sem(&fa.iter().chain(&fb).flatten().copied().collect::<Vec<_>>())
        .mean
        .abs();

    let mut rows = Vec::new();
    let mut curves = BinCurves {
        strain: Vec::new(),
        stress_a: Vec::new(),
        stress_b: Vec::new(),
        broken_a: Vec::new(),
        broken_b: Vec::new(),
    };
    let mut push =
        |quantity: &str, family, bin, xa: &[f64], xb: &[f64], outcome: TestOutcome, margin| {
            rows.push(QuantityRow {
                quantity: quantity.into(),
                family,
                bin,
                a: mean_sem(xa),
                b: mean_sem(xb),
                outcome,
                margin,
                p_adjusted: f64::NAN,
                detectable: None,
                verdict: Verdict::NoDetectableDifference,
            });
        };
    let per_run = |runs: &[RunData], f: &dyn Fn(&RunData) -> Option<f64>| -> Vec<Option<f64>> {
        runs.iter().map(f).collect()
    };

    let margin = options.margin * peak_scale;
    for k in 0..n_bins {
        let (low, high) = (k as f64 * options.bin, (k + 1) as f64 * options.bin);
        let stress = |r: &RunData| bin_mean(&r.trace, low, high, |row| row.stress);
        let (xa, xb) = columns(design, &per_run(&a, &stress), &per_run(&b, &stress));
        let outcome = test(design, &xa, &xb, margin);
        curves.strain.push(0.5 * (low + high));
        curves.stress_a.push(mean_sem(&xa));
        curves.stress_b.push(mean_sem(&xb));
        let cumulative =
            |r: &RunData| bin_mean(&r.trace, low, high, |row| fraction(r, row.broken as f64));
        let all = |runs: &[RunData]| {
            per_run(runs, &cumulative)
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
        };
        curves.broken_a.push(mean_sem(&all(&a)));
        curves.broken_b.push(mean_sem(&all(&b)));
        push(
            "stress",
            Family::StressBin,
            Some((low, high)),
            &xa,
            &xb,
            outcome,
            Some(margin),
        );
    }
    // The mean fraction breaking per bin: a margin of the final fraction would be far wider
    // than what one bin holds.
    let margin = options.margin * broken_scale / n_bins as f64;
    for k in 0..n_bins {
        let (low, high) = (k as f64 * options.bin, (k + 1) as f64 * options.bin);
        let in_bin = |r: &RunData| {
            let count = r
                .broken
                .iter()
                .filter(|x| x.strain >= low && x.strain < high)
                .count();
            Some(fraction(r, count as f64))
        };
        let (xa, xb) = columns(design, &per_run(&a, &in_bin), &per_run(&b, &in_bin));
        let outcome = test(design, &xa, &xb, margin);
        push(
            "broken_in_bin",
            Family::BrokenBin,
            Some((low, high)),
            &xa,
            &xb,
            outcome,
            Some(margin),
        );
    }
    type Column = Vec<Option<f64>>;
    let of = |pick: fn(&Descriptors) -> Option<f64>| -> (Column, Column) {
        (da.iter().map(pick).collect(), db.iter().map(pick).collect())
    };
    let failure: (Column, Column) = (
        a.iter().map(|r| r.failure_strain).collect(),
        b.iter().map(|r| r.failure_strain).collect(),
    );
    let mut not_compared = Vec::new();
    let scalars = [
        ("peak_stress", of(|d| d.peak_stress)),
        ("peak_strain", of(|d| d.peak_strain)),
        ("broken_fraction_at_peak", of(|d| d.broken_fraction_at_peak)),
        ("failure_strain", failure),
        ("max_stress_drop", of(|d| d.max_stress_drop)),
        ("broken_fraction_final", (fa, fb)),
        ("mean_temperature", of(|d| d.mean_temperature)),
    ];
    for (name, (va, vb)) in scalars {
        let (xa, xb) = columns(design, &va, &vb);
        if xa.len() < 2 || xb.len() < 2 {
            // Too few runs have it (networks that never fail have no failure strain).
            let has = |v: &Column| v.iter().flatten().count();
            not_compared.push(format!(
                "{name}: {} of {} runs in A and {} of {} in B have it{}",
                has(&va),
                va.len(),
                has(&vb),
                vb.len(),
                if design == Design::Paired {
                    " (pairs need it on both sides)"
                } else {
                    ""
                }
            ));
            continue;
        }
        let scale = mean_sem(&xa.iter().chain(&xb).map(|x| x.abs()).collect::<Vec<_>>()).mean;
        let margin = options.margin * scale;
        let outcome = test(design, &xa, &xb, margin);
        push(name, Family::Scalar, None, &xa, &xb, outcome, Some(margin));
    }
    let strains = |runs: &[RunData]| -> Vec<f64> {
        runs.iter()
            .flat_map(|r| r.broken.iter().map(|x| x.strain))
            .collect()
    };
    let (sa, sb) = (strains(&a), strains(&b));
    push(
        "breaking_strain",
        Family::Distribution,
        None,
        &sa,
        &sb,
        ks_two_sample(&sa, &sb),
        None,
    );

    let adjusted = holm(&rows.iter().map(|r| r.outcome.p_value).collect::<Vec<_>>());
    let strictest = options.alpha / rows.len() as f64;
    for (row, p) in rows.iter_mut().zip(adjusted) {
        row.p_adjusted = p;
        row.detectable =
            detectable_difference(row.outcome.se, row.outcome.df, strictest, RESOLUTION_POWER);
        let within_margin = row.outcome.p_equivalence.is_some_and(|q| q < options.alpha);
        row.verdict = match (p < options.alpha, within_margin) {
            (true, true) => Verdict::DiffersWithinMargin,
            (true, false) => Verdict::Differs,
            (false, true) => Verdict::Equivalent,
            (false, false) => Verdict::NoDetectableDifference,
        };
    }
    Ok(Comparison {
        design,
        options: options.clone(),
        n_a: a.len(),
        n_b: b.len(),
        common_max_strain,
        rows,
        curves,
        excluded: Vec::new(),
        not_compared,
    })
}
