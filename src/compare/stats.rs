//! Ensemble statistics and the comparison verdicts of two sets of runs (say native and LAMMPS):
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

use crate::observe::trace_descriptors::{describe, Descriptors};
use crate::observe::{BrokenRow, TraceRow};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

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
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            alpha: 0.05,
            margin: 0.05,
            bin: 0.01,
        }
    }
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

/// The test behind one p-value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum TestKind {
    /// Paired t-test on B - A.
    PairedT,
    /// Welch's unequal-variance t-test.
    WelchT,
    /// Both sets without spread: the p-value is 1 if they are identical and 0 otherwise.
    Exact,
    /// Pooled two-sample Kolmogorov–Smirnov test, asymptotic p-value.
    KolmogorovSmirnov,
}

impl TestKind {
    /// Short name for tables.
    pub fn label(self) -> &'static str {
        match self {
            TestKind::PairedT => "paired t",
            TestKind::WelchT => "Welch t",
            TestKind::Exact => "exact (no spread)",
            TestKind::KolmogorovSmirnov => "KS (pooled)",
        }
    }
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

/// Mean and standard error of the mean of one set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanSem {
    /// Mean.
    pub mean: f64,
    /// Standard error of the mean (sample standard deviation / sqrt n); 0 for n < 2.
    pub sem: f64,
    /// Number of values.
    pub n: usize,
}

/// Mean and SEM of `values`.
pub fn mean_sem(values: &[f64]) -> MeanSem {
    let n = values.len();
    if n == 0 {
        return MeanSem {
            mean: f64::NAN,
            sem: f64::NAN,
            n,
        };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let sem = if n < 2 {
        0.0
    } else {
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        (var / n as f64).sqrt()
    };
    MeanSem { mean, sem, n }
}

/// Outcome of a difference test with its equivalence test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TestOutcome {
    /// Which test.
    pub test: TestKind,
    /// Estimated difference B - A.
    pub difference: f64,
    /// 95 % confidence interval of the difference (for KS: NaN).
    pub ci95: (f64, f64),
    /// Test statistic (t, or D for KS).
    pub statistic: f64,
    /// Two-sided p-value of "no difference", before correction.
    pub p_value: f64,
    /// TOST p-value of "|B - A| >= margin" (small = equivalent); None without a margin.
    pub p_equivalence: Option<f64>,
}

/// Below this relative size a difference between spread-free sets counts as rounding.
const IDENTICAL: f64 = 1e-12;

/// A t-based test from an estimated difference, its standard error and degrees of freedom.
fn t_outcome(
    test: TestKind,
    difference: f64,
    se: f64,
    df: f64,
    margin: f64,
    scale: f64,
) -> TestOutcome {
    if se <= IDENTICAL * scale.abs().max(f64::MIN_POSITIVE) || !se.is_finite() || df < 1.0 {
        let identical = difference.abs() <= IDENTICAL * scale.abs().max(f64::MIN_POSITIVE);
        return TestOutcome {
            test: TestKind::Exact,
            difference,
            ci95: (difference, difference),
            statistic: if identical { 0.0 } else { f64::INFINITY },
            p_value: if identical { 1.0 } else { 0.0 },
            p_equivalence: Some(if difference.abs() <= margin { 0.0 } else { 1.0 }),
        };
    }
    let t = StudentsT::new(0.0, 1.0, df).expect("df >= 1");
    let statistic = difference / se;
    let p_value = (2.0 * t.sf(statistic.abs())).min(1.0);
    let half = t.inverse_cdf(0.975) * se;
    // TOST: reject "difference <= -margin" and "difference >= margin" one-sidedly.
    let p_lower = t.sf((difference + margin) / se);
    let p_upper = t.cdf((difference - margin) / se);
    TestOutcome {
        test,
        difference,
        ci95: (difference - half, difference + half),
        statistic,
        p_value,
        p_equivalence: Some(p_lower.max(p_upper)),
    }
}

/// Paired t-test (and TOST with `margin`) of `b - a`, element by element.
pub fn paired_t(a: &[f64], b: &[f64], margin: f64) -> TestOutcome {
    assert_eq!(a.len(), b.len(), "paired samples need equal lengths");
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let s = mean_sem(&d);
    let scale = mean_sem(a).mean.abs().max(mean_sem(b).mean.abs());
    t_outcome(
        TestKind::PairedT,
        s.mean,
        s.sem,
        (d.len() as f64) - 1.0,
        margin,
        scale,
    )
}

/// Welch's t-test (and TOST with `margin`) of mean(b) - mean(a).
pub fn welch_t(a: &[f64], b: &[f64], margin: f64) -> TestOutcome {
    let (sa, sb) = (mean_sem(a), mean_sem(b));
    let (va, vb) = (sa.sem.powi(2), sb.sem.powi(2));
    let se = (va + vb).sqrt();
    // Welch–Satterthwaite; a set without spread contributes no uncertainty and no term.
    let mut denominator = 0.0;
    if va > 0.0 {
        denominator += va * va / (sa.n as f64 - 1.0);
    }
    if vb > 0.0 {
        denominator += vb * vb / (sb.n as f64 - 1.0);
    }
    let df = if denominator > 0.0 {
        (va + vb).powi(2) / denominator
    } else {
        0.0
    };
    let scale = sa.mean.abs().max(sb.mean.abs());
    t_outcome(TestKind::WelchT, sb.mean - sa.mean, se, df, margin, scale)
}

/// Holm's step-down adjusted p-values, in the order given: reject hypothesis k at level alpha
/// iff its adjusted p-value is below alpha; the family-wise error rate is then at most alpha.
pub fn holm(p_values: &[f64]) -> Vec<f64> {
    let m = p_values.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&x, &y| p_values[x].total_cmp(&p_values[y]));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &k) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p_values[k]).min(1.0));
        adjusted[k] = running;
    }
    adjusted
}

/// Survival function of the Kolmogorov distribution, Q(x) = 2 sum_{j>=1} (-1)^(j-1) exp(-2 j^2 x^2).
pub fn kolmogorov_sf(x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    // The alternating series converges badly near 0, where Q is 1 to double precision anyway.
    if x < 0.18 {
        return 1.0;
    }
    let mut sum = 0.0;
    for j in 1..=100 {
        let term = (-2.0 * (j * j) as f64 * x * x).exp();
        sum += if j % 2 == 1 { term } else { -term };
        if term < 1e-17 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

/// Two-sample Kolmogorov–Smirnov test: D = sup |F_a - F_b| and the asymptotic p-value with
/// Stephens' small-sample correction, Q((sqrt(n_e) + 0.12 + 0.11 / sqrt(n_e)) D),
/// n_e = n_a n_b / (n_a + n_b).
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> TestOutcome {
    let outcome = |statistic: f64, p_value: f64| TestOutcome {
        test: TestKind::KolmogorovSmirnov,
        difference: f64::NAN,
        ci95: (f64::NAN, f64::NAN),
        statistic,
        p_value,
        p_equivalence: None,
    };
    match (a.is_empty(), b.is_empty()) {
        (true, true) => return outcome(0.0, 1.0),
        (true, false) | (false, true) => return outcome(1.0, 0.0),
        _ => {}
    }
    let mut xa = a.to_vec();
    let mut xb = b.to_vec();
    xa.sort_by(f64::total_cmp);
    xb.sort_by(f64::total_cmp);
    let (na, nb) = (xa.len(), xb.len());
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < na && j < nb {
        // Step past every copy of the smaller value, so ties move both distributions together.
        let x = xa[i].min(xb[j]);
        while i < na && xa[i] <= x {
            i += 1;
        }
        while j < nb && xb[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na as f64 - j as f64 / nb as f64).abs());
    }
    let ne = (na * nb) as f64 / (na + nb) as f64;
    let sqrt_ne = ne.sqrt();
    outcome(d, kolmogorov_sf((sqrt_ne + 0.12 + 0.11 / sqrt_ne) * d))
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
    let scalars = [
        ("peak_stress", of(|d| d.peak_stress)),
        ("peak_strain", of(|d| d.peak_strain)),
        ("max_stress_drop", of(|d| d.max_stress_drop)),
        ("broken_fraction_final", (fa, fb)),
        ("mean_temperature", of(|d| d.mean_temperature)),
    ];
    for (name, (va, vb)) in scalars {
        let (xa, xb) = columns(design, &va, &vb);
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
    for (row, p) in rows.iter_mut().zip(adjusted) {
        row.p_adjusted = p;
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
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_sem_of_known_values() {
        let s = mean_sem(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        // sd = sqrt(5/3), sem = sd / 2.
        assert!((s.sem - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-14);
    }
}
