//! Excess kurtosis of the bond-length distribution (the paper's measure of stress heterogeneity):
//! kappa_e = sum (l_i - <l>)^4 / (N_b s^4) - 3 over intact bonds, with s the population standard
//! deviation; 0 for a Gaussian, -1.2 for a uniform distribution, large for heavy tails.

use crate::cell::Cell;
use crate::forces::BondList;

/// Lengths of the intact bonds (minimum image in `cell`), length units.
pub fn bond_lengths(cell: &Cell, x: &[f64], y: &[f64], bonds: &BondList) -> Vec<f64> {
    bonds
        .i
        .iter()
        .zip(&bonds.j)
        .map(|(&i, &j)| {
            let (dx, dy) =
                cell.displacement(x[i as usize], y[i as usize], x[j as usize], y[j as usize]);
            (dx * dx + dy * dy).sqrt()
        })
        .collect()
}

/// Excess kurtosis m4 / m2^2 - 3 of `values`; `None` with fewer than 2 values or no spread.
pub fn excess_kurtosis(values: &[f64]) -> Option<f64> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let (mut m2, mut m4) = (0.0, 0.0);
    for &v in values {
        let d2 = (v - mean).powi(2);
        m2 += d2;
        m4 += d2 * d2;
    }
    let (m2, m4) = (m2 / n as f64, m4 / n as f64);
    (m2 > 0.0 && m2.is_finite()).then(|| m4 / (m2 * m2) - 3.0)
}

/// kappa_max (the largest kappa_e at strains up to and including `peak_strain`) and kappa_min
/// (the smallest in `peak_strain` +- `window`), from `(strain, kappa_e)` samples.
pub fn kappa_extremes(
    series: &[(f64, f64)],
    peak_strain: f64,
    window: f64,
) -> (Option<f64>, Option<f64>) {
    // Strains are sampled on a grid; a tolerance keeps the sample at the peak itself.
    let tol = 1e-9;
    let max = series
        .iter()
        .filter(|(e, k)| *e <= peak_strain + tol && k.is_finite())
        .map(|p| p.1)
        .fold(None, |m: Option<f64>, k| Some(m.map_or(k, |m| m.max(k))));
    let min = series
        .iter()
        .filter(|(e, k)| (e - peak_strain).abs() <= window + tol && k.is_finite())
        .map(|p| p.1)
        .fold(None, |m: Option<f64>, k| Some(m.map_or(k, |m| m.min(k))));
    (max, min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_distributions_have_known_kurtosis() {
        // Two-point distribution: m4 / m2^2 = 1, kappa = -2.
        assert!((excess_kurtosis(&[1.0, 2.0, 1.0, 2.0]).unwrap() + 2.0).abs() < 1e-12);
        // Uniform on a fine grid: -6/5.
        let u: Vec<f64> = (0..100_001).map(|k| k as f64 / 100_000.0).collect();
        assert!((excess_kurtosis(&u).unwrap() + 1.2).abs() < 1e-4);
        assert_eq!(excess_kurtosis(&[1.0; 5]), None);
    }

    #[test]
    fn heavy_tail_has_large_positive_kurtosis() {
        // 99 equal values and one outlier: kappa = (n^2 - 3n + 3) / (n - 1) - 3 for n = 100.
        let mut v = vec![1.0; 99];
        v.push(2.0);
        let n = 100.0f64;
        let expected = (n * n - 3.0 * n + 3.0) / (n - 1.0) - 3.0;
        assert!((excess_kurtosis(&v).unwrap() - expected).abs() < 1e-9);
        assert!(expected > 90.0);
    }

    #[test]
    fn extremes_use_the_pre_peak_range_and_the_window() {
        let s = [
            (0.0, 0.5),
            (0.01, 3.0),
            (0.02, 2.0),
            (0.03, 1.0),
            (0.04, 4.0),
            (0.05, 0.2),
        ];
        assert_eq!(kappa_extremes(&s, 0.03, 0.01), (Some(3.0), Some(1.0)));
        assert_eq!(kappa_extremes(&s, 0.03, 0.02), (Some(3.0), Some(0.2)));
    }
}
