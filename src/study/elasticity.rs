//! The linear elasticity of figure 2 from a grid of `springnet modulus` points (one
//! `modulus.json` per (L, p, T*)): the table of E, Gamma_mech and dr_fluc per point, the power
//! law E ~ T*^alpha fitted per p (panel b), the local exponent between neighbouring T*, and the
//! critical rescaling of Dennison et al. (panel c).
//!
//! Units: E in units of mu (stress / mu per strain, kinetic part of the stress included, as in
//! docs/model.md, "Stress and strain"), Gamma_mech in l0^2 per strain^2, dr_fluc in l0, T* = kT / (mu l0^2).

use crate::study::modulus_point::ModulusReport;
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// One point of the grid as a row of figure 2's table (modulus.csv): the means and SEMs over
/// its networks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModulusRow {
    /// Lattice size L.
    #[serde(rename = "L")]
    pub size: usize,
    /// Bond probability p.
    pub p: f64,
    /// Reduced temperature T*.
    pub tstar: f64,
    /// Networks asked for.
    pub networks: usize,
    /// Networks whose pruned network percolates (the others count as E = 0).
    pub percolating: usize,
    /// Mean Young's modulus E / mu over all networks.
    #[serde(rename = "E_over_mu")]
    pub youngs_modulus: f64,
    /// Its SEM (NaN with fewer than two networks).
    #[serde(rename = "E_sem_over_mu")]
    pub youngs_modulus_sem: f64,
    /// Mean Gamma_mech over the percolating networks (l0^2 / strain^2).
    pub gamma_mech: f64,
    /// Its SEM.
    pub gamma_mech_sem: f64,
    /// Mean dr_fluc over the percolating networks (l0).
    #[serde(rename = "dr_fluc_l0")]
    pub dr_fluc: f64,
    /// Its SEM.
    #[serde(rename = "dr_fluc_sem_l0")]
    pub dr_fluc_sem: f64,
    /// Revision of the protocol that measured it ([`crate::protocol::modulus::MODULUS_REVISION`];
    /// 1 for reports older than the field).
    pub revision: u32,
    /// E / mu of each network, by network seed (0 for a network that does not percolate). Not
    /// a column of the table: the fits resample it ([`fit_points`]).
    #[serde(skip)]
    pub per_network: Vec<(u64, f64)>,
}

/// Why a point cannot be read.
#[derive(Debug, Error)]
pub enum ElasticityError {
    /// Its modulus.json cannot be read (the message names the file).
    #[error("{0}")]
    Point(String),
}

impl ModulusRow {
    /// The CSV header of a table of points (the serialised field names).
    pub const COLUMNS: [&'static str; 12] = [
        "L",
        "p",
        "tstar",
        "networks",
        "percolating",
        "E_over_mu",
        "E_sem_over_mu",
        "gamma_mech",
        "gamma_mech_sem",
        "dr_fluc_l0",
        "dr_fluc_sem_l0",
        "revision",
    ];

    /// The row of the `modulus.json` in `dir`.
    pub fn read(dir: &Path) -> Result<ModulusRow, ElasticityError> {
        ModulusReport::read(dir)
            .map(|report| ModulusRow::of(&report))
            .map_err(ElasticityError::Point)
    }

    /// The row of a modulus point's report.
    pub fn of(report: &ModulusReport) -> ModulusRow {
        let networks = report.n_seeds;
        let non_percolating = &report.non_percolating_seeds;
        let percolating = networks.saturating_sub(non_percolating.len());
        let per_network = report
            .runs
            .iter()
            .map(|run| (run.seed, run.youngs_modulus))
            .chain(non_percolating.iter().map(|&seed| (seed, 0.0)))
            .collect();
        // A mean over one network has no standard error; nothing percolating, no mean.
        let sem = |value: f64, n: usize| if n < 2 { f64::NAN } else { value };
        let over_percolating = |value: f64| if percolating > 0 { value } else { f64::NAN };
        ModulusRow {
            size: report.scene.size,
            p: report.scene.p,
            tstar: report.scene.tstar,
            networks,
            percolating,
            youngs_modulus: report.youngs_modulus,
            youngs_modulus_sem: sem(report.youngs_modulus_sem, networks),
            gamma_mech: over_percolating(report.gamma_mech),
            gamma_mech_sem: sem(report.gamma_mech_sem, percolating),
            dr_fluc: over_percolating(report.dr_fluc),
            dr_fluc_sem: sem(report.dr_fluc_sem, percolating),
            revision: report.revision,
            per_network,
        }
    }
}

/// The largest relative SEM of E that enters a power-law fit: beyond it ln E's error is no
/// longer SEM / E, and E may be at the noise (zero within two SEM).
pub const MAX_RELATIVE_SEM: f64 = 0.5;

/// E = prefactor T*^alpha fitted to the points of one p.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PowerLaw {
    /// Bond probability p.
    pub p: f64,
    /// The exponent alpha.
    pub alpha: f64,
    /// Its standard error, scaled by the reduced chi-square as in [`crate::study::fit_size`]
    /// (errors grow with the scatter about the line, so curvature shows in them).
    pub alpha_se: f64,
    /// E / mu at T* = 1 on the fitted line.
    pub prefactor: f64,
    /// Lowest T* fitted.
    pub tstar_min: f64,
    /// Highest T* fitted.
    pub tstar_max: f64,
    /// Points fitted.
    pub points: usize,
    /// Points left out (T* <= 0, E <= 0, relative SEM above [`MAX_RELATIVE_SEM`], or fewer
    /// than two networks).
    pub left_out: usize,
    /// Weighted residual sum of squares per degree of freedom (1 for a straight line within the
    /// SEMs; well above 1: E(T*) is not one power law over the range).
    pub reduced_chi2: f64,
    /// The exponent of the same points fitted with equal weights (ordinary least squares of
    /// ln E on ln T*, each decade counting alike: the usual fit to a log-log plot, which the
    /// paper does not specify). Where E(T*) bends, the weighted fit follows the most precise
    /// points (the highest T*) and the two differ.
    pub alpha_equal_weights: f64,
    /// Its standard error from the scatter about that line.
    pub alpha_equal_weights_se: f64,
    /// The standard error of `alpha` from the networks: a jackknife that leaves out one network
    /// seed at a time from every point and fits again. The grid runs the same seeds at every T*,
    /// so the points are correlated and the two errors above, which take them as independent,
    /// are too small. NaN unless every point fitted has the same three or more seeds.
    pub alpha_se_networks: f64,
    /// The same jackknife for `alpha_equal_weights`.
    pub alpha_equal_weights_se_networks: f64,
}

impl PowerLaw {
    /// The CSV header of a table of fits (the serialised field names).
    pub const COLUMNS: [&'static str; 13] = [
        "p",
        "alpha",
        "alpha_se",
        "prefactor",
        "tstar_min",
        "tstar_max",
        "points",
        "left_out",
        "reduced_chi2",
        "alpha_equal_weights",
        "alpha_equal_weights_se",
        "alpha_se_networks",
        "alpha_equal_weights_se_networks",
    ];
}

impl LocalExponent {
    /// The CSV header of a table of local exponents (the serialised field names).
    pub const COLUMNS: [&'static str; 5] = [
        "p",
        "tstar_low",
        "tstar_high",
        "alpha_local",
        "alpha_local_se",
    ];
}

/// Whether a point's E can enter a fit on log axes.
fn fittable(e: f64, sem: f64) -> bool {
    e > 0.0 && sem.is_finite() && sem > 0.0 && sem / e <= MAX_RELATIVE_SEM
}

/// A straight line y = intercept + slope x fitted to (x, y, weight) points by weighted least
/// squares, with the weighted residual sum of squares per degree of freedom.
struct Line {
    slope: f64,
    intercept: f64,
    reduced_chi2: f64,
    /// The slope's standard error, scaled by the reduced chi-square.
    slope_se: f64,
}

/// `None` with fewer than three points (no error estimate) or a single x.
fn least_squares(points: &[(f64, f64, f64)]) -> Option<Line> {
    if points.len() < 3 {
        return None;
    }
    let (s, sx, sy) = points.iter().fold((0.0, 0.0, 0.0), |a, q| {
        (a.0 + q.2, a.1 + q.2 * q.0, a.2 + q.2 * q.1)
    });
    let (mx, my) = (sx / s, sy / s);
    let sxx: f64 = points.iter().map(|q| q.2 * (q.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = points
        .iter()
        .map(|q| q.2 * (q.0 - mx) * (q.1 - my))
        .sum::<f64>()
        / sxx;
    let intercept = my - slope * mx;
    let chi2: f64 = points
        .iter()
        .map(|q| q.2 * (q.1 - intercept - slope * q.0).powi(2))
        .sum();
    let reduced_chi2 = chi2 / (points.len() - 2) as f64;
    Some(Line {
        slope,
        intercept,
        reduced_chi2,
        slope_se: (reduced_chi2 / sxx).sqrt(),
    })
}

/// The weighted least-squares line ln E = ln prefactor + alpha ln T* through the (T*, E, SEM)
/// points of one p, each weighted by (E / SEM)^2 (the variance of ln E is (SEM / E)^2), and the
/// same points with equal weights. `None` with fewer than three usable points (no error
/// estimate).
pub fn fit_power_law(p: f64, points: &[(f64, f64, f64)]) -> Option<PowerLaw> {
    let kept: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|q| q.0 > 0.0 && fittable(q.1, q.2))
        .collect();
    let weighted: Vec<(f64, f64, f64)> = kept
        .iter()
        .map(|q| (q.0.ln(), q.1.ln(), (q.1 / q.2).powi(2)))
        .collect();
    let equal: Vec<(f64, f64, f64)> = weighted.iter().map(|q| (q.0, q.1, 1.0)).collect();
    let (line, plain) = (least_squares(&weighted)?, least_squares(&equal)?);
    let tstars = kept.iter().map(|q| q.0);
    Some(PowerLaw {
        p,
        alpha: line.slope,
        alpha_se: line.slope_se,
        prefactor: line.intercept.exp(),
        tstar_min: tstars.clone().fold(f64::INFINITY, f64::min),
        tstar_max: tstars.fold(f64::NEG_INFINITY, f64::max),
        points: weighted.len(),
        left_out: points.len() - weighted.len(),
        reduced_chi2: line.reduced_chi2,
        alpha_equal_weights: plain.slope,
        alpha_equal_weights_se: plain.slope_se,
        alpha_se_networks: f64::NAN,
        alpha_equal_weights_se_networks: f64::NAN,
    })
}

/// [`fit_power_law`] of the points of one p, with the errors of both exponents from the
/// networks (`alpha_se_networks`): each network seed in turn is left out of every point's mean
/// E, the weights are kept, and both lines are fitted again; the jackknife error is
/// sqrt((n - 1) / n sum (alpha_i - mean)^2) over the n seeds.
pub fn fit_points(p: f64, points: &[&ModulusRow]) -> Option<PowerLaw> {
    let triples: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|q| (q.tstar, q.youngs_modulus, q.youngs_modulus_sem))
        .collect();
    let mut fit = fit_power_law(p, &triples)?;
    let kept: Vec<&&ModulusRow> = points
        .iter()
        .filter(|q| q.tstar > 0.0 && fittable(q.youngs_modulus, q.youngs_modulus_sem))
        .collect();
    let seeds = |q: &ModulusRow| {
        let mut s: Vec<u64> = q.per_network.iter().map(|n| n.0).collect();
        s.sort_unstable();
        s
    };
    let common = seeds(kept[0]);
    if common.len() < 3
        || kept
            .iter()
            .any(|q| seeds(q) != common || q.per_network.len() != common.len())
    {
        return Some(fit);
    }
    let n = common.len() as f64;
    let mut slopes: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for &out in &common {
        let without = |q: &ModulusRow| {
            q.per_network
                .iter()
                .filter(|r| r.0 != out)
                .map(|r| r.1)
                .sum::<f64>()
                / (n - 1.0)
        };
        let weighted: Vec<(f64, f64, f64)> = kept
            .iter()
            .map(|q| {
                (
                    q.tstar.ln(),
                    without(q),
                    (q.youngs_modulus / q.youngs_modulus_sem).powi(2),
                )
            })
            .filter(|r| r.1 > 0.0)
            .map(|r| (r.0, r.1.ln(), r.2))
            .collect();
        if weighted.len() != kept.len() {
            return Some(fit); // a mean without this network is not positive: no log to fit
        }
        let equal: Vec<(f64, f64, f64)> = weighted.iter().map(|r| (r.0, r.1, 1.0)).collect();
        let (Some(a), Some(b)) = (least_squares(&weighted), least_squares(&equal)) else {
            return Some(fit);
        };
        slopes.0.push(a.slope);
        slopes.1.push(b.slope);
    }
    let jackknife = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / n;
        ((n - 1.0) / n * v.iter().map(|a| (a - mean).powi(2)).sum::<f64>()).sqrt()
    };
    fit.alpha_se_networks = jackknife(&slopes.0);
    fit.alpha_equal_weights_se_networks = jackknife(&slopes.1);
    Some(fit)
}

/// The slope d ln E / d ln T* between two neighbouring temperatures of one p.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalExponent {
    /// Bond probability p.
    pub p: f64,
    /// The lower T*.
    pub tstar_low: f64,
    /// The higher T*.
    pub tstar_high: f64,
    /// ln(E_high / E_low) / ln(T*_high / T*_low).
    pub alpha_local: f64,
    /// Its standard error from the two SEMs taken as independent. The grid runs the same
    /// network seeds at every T*, so where the two E correlate positively this is an upper
    /// bound.
    pub alpha_local_se: f64,
}

/// The local exponents between consecutive T* of one p's (T*, E, SEM) points (sorted by T*),
/// over the pairs whose both points could enter a fit.
pub fn local_exponents(p: f64, points: &[(f64, f64, f64)]) -> Vec<LocalExponent> {
    let mut sorted: Vec<(f64, f64, f64)> = points.iter().copied().filter(|q| q.0 > 0.0).collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    sorted
        .windows(2)
        .filter(|w| fittable(w[0].1, w[0].2) && fittable(w[1].1, w[1].2))
        .map(|w| {
            let span = (w[1].0 / w[0].0).ln();
            LocalExponent {
                p,
                tstar_low: w[0].0,
                tstar_high: w[1].0,
                alpha_local: (w[1].1 / w[0].1).ln() / span,
                alpha_local_se: ((w[0].2 / w[0].1).powi(2) + (w[1].2 / w[1].1).powi(2)).sqrt()
                    / span,
            }
        })
        .collect()
}

/// The critical rescaling of figure 2(c) (Dennison et al. 2013): E / |dz|^a against
/// T* / |dz|^b, dz = z - z_c with z = 6 p the mean coordination of the diluted triangular
/// lattice (our reading: the paper does not say whether z is counted before or after pruning).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalScaling {
    /// Exponent of |dz| dividing E.
    pub a: f64,
    /// Exponent of |dz| dividing T*.
    pub b: f64,
    /// The critical coordination z_c.
    pub z_c: f64,
}

impl CriticalScaling {
    /// The paper's values: a = 1.4, b = 2.8, z_c = 3.78 (figure 2(c)).
    pub const PAPER: CriticalScaling = CriticalScaling {
        a: 1.4,
        b: 2.8,
        z_c: 3.78,
    };

    /// dz = 6 p - z_c.
    pub fn dz(&self, p: f64) -> f64 {
        6.0 * p - self.z_c
    }

    /// (T* / |dz|^b, E / |dz|^a, SEM / |dz|^a) of a point of bond probability p; `None` at
    /// dz = 0, where the rescaling is undefined.
    pub fn rescale(&self, p: f64, tstar: f64, e: f64, sem: f64) -> Option<(f64, f64, f64)> {
        let dz = self.dz(p).abs();
        (dz > 1e-12).then(|| {
            (
                tstar / dz.powf(self.b),
                e / dz.powf(self.a),
                sem / dz.powf(self.a),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn an_exact_power_law_is_recovered_with_no_scatter() {
        let points: Vec<(f64, f64, f64)> = [1e-8, 1e-6, 1e-4, 1e-2]
            .iter()
            .map(|&t: &f64| (t, 3.0 * t.powf(0.84), 0.05 * 3.0 * t.powf(0.84)))
            .collect();
        let fit = fit_power_law(0.55, &points).unwrap();
        assert_relative_eq!(fit.alpha, 0.84, epsilon = 1e-12);
        assert_relative_eq!(fit.prefactor, 3.0, epsilon = 1e-9);
        assert!(fit.alpha_se < 1e-9 && fit.reduced_chi2 < 1e-18, "{fit:?}");
        assert_relative_eq!(fit.alpha_equal_weights, 0.84, epsilon = 1e-12);
        assert_eq!(
            (fit.points, fit.left_out, fit.tstar_min, fit.tstar_max),
            (4, 0, 1e-8, 1e-2)
        );
    }

    #[test]
    fn on_a_bent_curve_the_weighted_fit_follows_the_precise_points_and_equal_weights_do_not() {
        // ln E = 0, 1, 3, 5 at ln T* = 0, 1, 2, 3: slope 1, then 2. With the last two points
        // 100 times more precise the weighted slope is nearly the last segments' 2; equal
        // weights give the ordinary least-squares slope 1.7 about -0.3 + 1.7 x, residuals
        // 0.3, -0.4, -0.1, 0.2: rss = 0.3 over 2 dof, sxx = 5.
        let e = std::f64::consts::E;
        let points = [
            (1.0, 1.0, 0.1),
            (e, e, 0.1 * e),
            (e.powi(2), e.powi(3), 0.001 * e.powi(3)),
            (e.powi(3), e.powi(5), 0.001 * e.powi(5)),
        ];
        let fit = fit_power_law(0.55, &points).unwrap();
        assert_relative_eq!(fit.alpha_equal_weights, 1.7, epsilon = 1e-12);
        assert_relative_eq!(
            fit.alpha_equal_weights_se,
            (0.15f64 / 5.0).sqrt(),
            epsilon = 1e-12
        );
        assert!(fit.alpha > 1.99 && fit.alpha < 2.0, "{fit:?}");
        assert!(fit.reduced_chi2 > 10.0, "{fit:?}");
    }

    #[test]
    fn the_slope_error_grows_with_the_scatter_and_noisy_points_are_left_out() {
        // A known weighted fit: equal weights, ln E = 0, 1, 0 at ln T* = -1, 0, 1: slope 0, and
        // residuals 1/3, -2/3, 1/3 in units of ln E; chi2 = w (1/9 + 4/9 + 1/9), w = (1/0.1)^2.
        let e = std::f64::consts::E;
        let points = [
            (1.0 / e, 1.0, 0.1),
            (1.0, e, 0.1 * e),
            (e, 1.0, 0.1),
            (1e-3, -1.0, 0.1),
            (1e-2, 1e-3, 1e-3),
            (0.5, 2.0, f64::NAN),
        ];
        let fit = fit_power_law(0.7, &points).unwrap();
        assert!(fit.alpha.abs() < 1e-12, "{fit:?}");
        let reduced_chi2 = 100.0 * (6.0 / 9.0) / 1.0;
        assert_relative_eq!(fit.reduced_chi2, reduced_chi2, epsilon = 1e-9);
        // sxx = w * 2 (ln T* = -1, 1 about the mean 0).
        assert_relative_eq!(fit.alpha_se, (reduced_chi2 / 200.0).sqrt(), epsilon = 1e-9);
        // E <= 0, E at its own SEM, and a point without SEM are left out.
        assert_eq!((fit.points, fit.left_out), (3, 3));
        assert!(
            fit_power_law(0.7, &points[..2]).is_none(),
            "two points give no error estimate"
        );
    }

    /// A point whose networks have E = c T*^alpha_k, with its mean and SEM.
    fn point_of(tstar: f64, networks: &[(u64, f64, f64)]) -> ModulusRow {
        let per_network: Vec<(u64, f64)> = networks
            .iter()
            .map(|&(seed, c, a)| (seed, c * tstar.powf(a)))
            .collect();
        let n = per_network.len() as f64;
        let mean = per_network.iter().map(|r| r.1).sum::<f64>() / n;
        let sd = (per_network
            .iter()
            .map(|r| (r.1 - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0))
            .sqrt();
        ModulusRow {
            size: 16,
            p: 0.55,
            tstar,
            networks: networks.len(),
            percolating: networks.len(),
            youngs_modulus: mean,
            youngs_modulus_sem: sd / n.sqrt(),
            gamma_mech: 1.0,
            gamma_mech_sem: 0.1,
            dr_fluc: 0.1,
            dr_fluc_sem: 0.01,
            revision: 2,
            per_network,
        }
    }

    #[test]
    fn the_network_jackknife_sees_the_spread_of_exponents_that_correlated_points_hide() {
        // Four networks, each an exact power law of its own exponent, run at every T*. The
        // mean curve is almost straight, so the independent-point errors are small; the
        // exponent is uncertain by the networks' spread, SD(alpha_k) / sqrt(4) = 0.0129 (the
        // jackknife gives 0.0131; the independent-point error is 3.5e-4).
        let networks = [
            (1, 1.0, 0.82),
            (2, 1.0, 0.84),
            (3, 1.0, 0.86),
            (4, 1.0, 0.88),
        ];
        let points: Vec<ModulusRow> = [1e-6, 1e-5, 1e-4, 1e-3]
            .iter()
            .map(|&t| point_of(t, &networks))
            .collect();
        let fit = fit_points(0.55, &points.iter().collect::<Vec<_>>()).unwrap();
        assert!(
            fit.alpha_se_networks > 0.01 && fit.alpha_se_networks < 0.016,
            "{fit:?}"
        );
        assert!(
            fit.alpha_equal_weights_se_networks > 0.01
                && fit.alpha_equal_weights_se_networks < 0.016,
            "{fit:?}"
        );
        assert!(
            fit.alpha_se_networks > 3.0 * fit.alpha_se
                && fit.alpha_equal_weights_se_networks > 3.0 * fit.alpha_equal_weights_se,
            "{fit:?}"
        );
        // Networks of one exponent and different prefactors: every refit gives it exactly.
        let same = [(1, 1.0, 0.84), (2, 2.0, 0.84), (3, 0.5, 0.84)];
        let points: Vec<ModulusRow> = [1e-6, 1e-4, 1e-2]
            .iter()
            .map(|&t| point_of(t, &same))
            .collect();
        let fit = fit_points(0.55, &points.iter().collect::<Vec<_>>()).unwrap();
        assert_relative_eq!(fit.alpha, 0.84, epsilon = 1e-12);
        assert!(
            fit.alpha_se_networks < 1e-9 && fit.alpha_equal_weights_se_networks < 1e-9,
            "{fit:?}"
        );
        // Points of different seeds cannot be resampled together.
        let mut other = points.clone();
        other[1] = point_of(1e-4, &[(1, 1.0, 0.84), (2, 2.0, 0.84), (9, 0.5, 0.84)]);
        let fit = fit_points(0.55, &other.iter().collect::<Vec<_>>()).unwrap();
        assert!(
            fit.alpha_se_networks.is_nan() && fit.alpha_equal_weights_se_networks.is_nan(),
            "{fit:?}"
        );
    }

    #[test]
    fn local_exponents_follow_the_curve() {
        let points = [
            (1e-4, 0.5, 0.01),
            (1e-6, 0.5, 0.01),
            (1e-2, 5.0, 0.1),
            (1e-3, 0.0, 0.01),
        ];
        let local = local_exponents(0.7, &points);
        // 1e-6 -> 1e-4 flat; 1e-4 -> 1e-3 has E = 0 (left out); 1e-3 -> 1e-2 likewise.
        assert_eq!(local.len(), 1);
        assert_eq!((local[0].tstar_low, local[0].tstar_high), (1e-6, 1e-4));
        assert!(local[0].alpha_local.abs() < 1e-12);
        assert_relative_eq!(
            local[0].alpha_local_se,
            (2.0f64 * 0.02f64.powi(2)).sqrt() / 100f64.ln(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn the_rescaling_divides_by_powers_of_the_distance_to_z_c() {
        let s = CriticalScaling::PAPER;
        assert_relative_eq!(s.dz(0.55), 3.3 - 3.78, epsilon = 1e-12);
        let (x, y, e) = s.rescale(0.55, 1e-4, 0.01, 0.001).unwrap();
        let dz: f64 = 0.48;
        assert_relative_eq!(x, 1e-4 / dz.powf(2.8), epsilon = 1e-9);
        assert_relative_eq!(y, 0.01 / dz.powf(1.4), epsilon = 1e-9);
        assert_relative_eq!(e, 0.001 / dz.powf(1.4), epsilon = 1e-9);
        assert!(s.rescale(0.63, 1e-4, 0.01, 0.001).is_none());
    }

    #[test]
    fn the_table_headers_are_the_serialised_field_names() {
        fn header<T: Serialize>(row: &T) -> Vec<String> {
            let mut w = csv::Writer::from_writer(Vec::new());
            w.serialize(row).unwrap();
            String::from_utf8(w.into_inner().unwrap())
                .unwrap()
                .lines()
                .next()
                .unwrap()
                .split(',')
                .map(String::from)
                .collect()
        }
        let point = ModulusRow {
            size: 8,
            p: 0.6,
            tstar: 1e-4,
            networks: 2,
            percolating: 2,
            youngs_modulus: 0.1,
            youngs_modulus_sem: 0.01,
            gamma_mech: 1.0,
            gamma_mech_sem: 0.1,
            dr_fluc: 0.01,
            dr_fluc_sem: 0.001,
            revision: 2,
            per_network: vec![(1, 0.09), (2, 0.11)],
        };
        assert_eq!(header(&point), ModulusRow::COLUMNS);
        let points: Vec<(f64, f64, f64)> = [1e-6, 1e-4, 1e-2]
            .iter()
            .map(|&t: &f64| (t, t.sqrt(), 0.1 * t.sqrt()))
            .collect();
        assert_eq!(
            header(&fit_power_law(0.6, &points).unwrap()),
            PowerLaw::COLUMNS
        );
        assert_eq!(
            header(&local_exponents(0.6, &points)[0]),
            LocalExponent::COLUMNS
        );
    }

    #[test]
    fn a_point_is_read_with_its_counts_and_an_old_report_is_revision_one() {
        let tmp = tempfile::tempdir().unwrap();
        // A committed report of figure 2's pool, cut to three networks of which the second does
        // not percolate, and without the revision field that reports before revision 2 lack.
        let committed = include_str!(
            "../../docs/paper/linear/pool/modulus_unbreakable_rate0.001_damp0.1_fast_native/\
             L128_p0.58_T1e-4/modulus.json"
        );
        let mut report: serde_json::Value = serde_json::from_str(committed).unwrap();
        let mut runs: Vec<serde_json::Value> = report["runs"].as_array().unwrap()[..2].to_vec();
        for (run, (seed, e)) in runs.iter_mut().zip([(1, 0.1), (3, 0.2)]) {
            run["seed"] = seed.into();
            run["youngs_modulus"] = e.into();
        }
        report["runs"] = runs.into();
        report["n_seeds"] = 3.into();
        report["non_percolating_seeds"] = serde_json::json!([2]);
        report["gamma_mech_sem"] = 0.5.into();
        report["scene"]["size"] = 16.into();
        report.as_object_mut().unwrap().remove("revision");
        std::fs::write(tmp.path().join("modulus.json"), report.to_string()).unwrap();
        let point = ModulusRow::read(tmp.path()).unwrap();
        assert_eq!(
            (
                point.size,
                point.networks,
                point.percolating,
                point.revision
            ),
            (16, 3, 2, 1)
        );
        assert_eq!(
            point.per_network,
            vec![(1, 0.1), (3, 0.2), (2, 0.0)],
            "the network that does not percolate counts as E = 0"
        );
        assert_eq!(point.gamma_mech_sem, 0.5);
        let mut one = report.clone();
        one["n_seeds"] = 2.into();
        std::fs::write(tmp.path().join("modulus.json"), one.to_string()).unwrap();
        let point = ModulusRow::read(tmp.path()).unwrap();
        assert!(
            point.gamma_mech_sem.is_nan() && point.dr_fluc_sem.is_nan(),
            "one percolating network has no SEM"
        );
        std::fs::write(tmp.path().join("modulus.json"), "{}").unwrap();
        let e = ModulusRow::read(tmp.path()).unwrap_err().to_string();
        assert!(
            e.contains("modulus.json") && e.contains("missing field"),
            "{e}"
        );
    }
}
