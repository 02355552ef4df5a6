//! Ensemble statistics: the mean and standard error of a set, the paired and Welch t-tests with
//! their two one-sided tests (TOST) for equivalence within a margin, the two-sample
//! Kolmogorov-Smirnov test, and Holm's step-down correction. [`super::comparison`] assembles
//! them into the comparison of two sets of runs. No I/O here.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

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
    /// Standard error of the difference (0 for an exact comparison, NaN for KS).
    pub se: f64,
    /// Degrees of freedom of the t statistic (NaN for KS and exact comparisons).
    pub df: f64,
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
            se: 0.0,
            df: f64::NAN,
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
        se,
        df,
    }
}

/// The power of the resolution a comparison states: a difference "it could detect" is one its
/// test finds in 80 % of repetitions.
pub const RESOLUTION_POWER: f64 = 0.8;

/// The smallest true |difference| that a two-sided t-test with standard error `se` and `df`
/// degrees of freedom detects with probability `power` at level `level`:
/// (t_{1 - level/2} + t_{power}) se, the usual shifted-central-t approximation of the
/// noncentral t (slightly optimistic below 5 degrees of freedom). `None` without a usable
/// spread.
pub fn detectable_difference(se: f64, df: f64, level: f64, power: f64) -> Option<f64> {
    if !(se.is_finite() && se > 0.0 && df >= 1.0 && level > 0.0 && level < 1.0) {
        return None;
    }
    // statrs's t quantiles lose accuracy at very many degrees of freedom, where the t is the
    // normal to 1e-5.
    let quantile = |q: f64| -> Option<f64> {
        if df > 1e5 {
            Some(
                statrs::distribution::Normal::new(0.0, 1.0)
                    .ok()?
                    .inverse_cdf(q),
            )
        } else {
            Some(StudentsT::new(0.0, 1.0, df).ok()?.inverse_cdf(q))
        }
    };
    Some((quantile(1.0 - level / 2.0)? + quantile(power)?) * se)
}

/// How many networks per set a test whose standard error is `se` with `n` networks needs to
/// detect a difference of `target` with probability `power` at `level` (the standard error
/// shrinks as 1 / sqrt(n), the degrees of freedom are n - 1); `None` above a million.
pub fn networks_for(se: f64, n: usize, target: f64, level: f64, power: f64) -> Option<usize> {
    if !(target > 0.0 && se.is_finite() && se > 0.0 && n >= 2) {
        return None;
    }
    let spread = se * (n as f64).sqrt();
    let detects = |m: usize| {
        detectable_difference(spread / (m as f64).sqrt(), m as f64 - 1.0, level, power)
            .is_some_and(|d| d <= target)
    };
    // The detectable difference falls with m: double, then bisect.
    let mut high = 2;
    while !detects(high) {
        high *= 2;
        if high > 1 << 20 {
            return None;
        }
    }
    let mut low = high / 2;
    while high - low > 1 {
        let mid = (low + high) / 2;
        if detects(mid) {
            high = mid;
        } else {
            low = mid;
        }
    }
    Some(high.max(2))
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
        se: f64::NAN,
        df: f64::NAN,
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
