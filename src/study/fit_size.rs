//! Finite-size scaling of the peak stress: sigma_p(L) = (L / alpha)^(-beta) + sigma_inf, fitted
//! by weighted least squares (Levenberg-Marquardt, the `levenberg-marquardt` crate) with the
//! parameters' standard errors from the covariance s^2 (J^T W J)^-1 at the optimum, s^2 the
//! reduced chi-square (as scipy's `curve_fit` does by default: errors scale with the scatter).
//! And L_min, the size where the maximum stress drop is smallest.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DVector, Dyn, Matrix3, OMatrix, Owned, Vector3, U3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One size of the data: L, mean sigma_p and its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizePoint {
    /// Lattice size L.
    pub size: f64,
    /// Mean peak stress (stress / mu).
    pub peak_stress: f64,
    /// Its standard error (<= 0 or non-finite: unweighted).
    pub peak_stress_sem: f64,
}

/// The fitted law with standard errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeFit {
    /// alpha (length, units of l0).
    pub alpha: f64,
    /// Standard error of alpha.
    pub alpha_se: f64,
    /// beta (dimensionless exponent).
    pub beta: f64,
    /// Standard error of beta.
    pub beta_se: f64,
    /// sigma_inf, the macroscopic peak stress (stress / mu).
    pub sigma_inf: f64,
    /// Standard error of sigma_inf.
    pub sigma_inf_se: f64,
    /// Weighted residual sum of squares / (n - 3).
    pub reduced_chi2: f64,
    /// Points fitted.
    pub n_points: usize,
    /// Whether weights came from the SEMs.
    pub weighted: bool,
}

/// Why a fit failed.
#[derive(Debug, Error, PartialEq)]
pub enum FitError {
    #[error(
        "{0} sizes: the three-parameter law needs at least 4 distinct sizes to have an error \
        estimate"
    )]
    TooFewSizes(usize),
    #[error("the fit did not converge ({0}); the data may not follow a power law plus a constant")]
    NoConvergence(String),
    #[error("the covariance is singular: the parameters are not all determined by these sizes")]
    Singular,
}

/// The model (L / alpha)^(-beta) + sigma_inf.
pub fn size_law(size: f64, alpha: f64, beta: f64, sigma_inf: f64) -> f64 {
    (size / alpha).powf(-beta) + sigma_inf
}

struct Problem<'a> {
    points: &'a [SizePoint],
    weights: Vec<f64>,
    params: Vector3<f64>,
}

impl LeastSquaresProblem<f64, Dyn, U3> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U3>;
    type ParameterStorage = Owned<f64, U3>;

    fn set_params(&mut self, p: &Vector3<f64>) {
        self.params = *p;
    }
    fn params(&self) -> Vector3<f64> {
        self.params
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        let (a, b, c) = (self.params[0], self.params[1], self.params[2]);
        Some(DVector::from_iterator(
            self.points.len(),
            self.points
                .iter()
                .zip(&self.weights)
                .map(|(p, w)| w * (size_law(p.size, a, b, c) - p.peak_stress)),
        ))
    }
    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U3>> {
        Some(jacobian(self.points, &self.weights, &self.params))
    }
}

fn jacobian(points: &[SizePoint], weights: &[f64], params: &Vector3<f64>) -> OMatrix<f64, Dyn, U3> {
    let (a, b) = (params[0], params[1]);
    let mut j = OMatrix::<f64, Dyn, U3>::zeros(points.len());
    for (k, (p, w)) in points.iter().zip(weights).enumerate() {
        let power = (p.size / a).powf(-b);
        j[(k, 0)] = w * power * b / a;
        j[(k, 1)] = -w * power * (p.size / a).ln();
        j[(k, 2)] = *w;
    }
    j
}

/// A starting point: for each trial sigma_inf below the data, the straight line through
/// log(sigma - sigma_inf) against log L; the best of them.
fn initial_guess(points: &[SizePoint]) -> Vector3<f64> {
    let min = points
        .iter()
        .map(|p| p.peak_stress)
        .fold(f64::INFINITY, f64::min);
    let max = points
        .iter()
        .map(|p| p.peak_stress)
        .fold(f64::NEG_INFINITY, f64::max);
    let span = (max - min).max(1e-12);
    let mut best = (f64::INFINITY, Vector3::new(1.0, 1.0, 0.0));
    for k in 1..200 {
        // Trial asymptotes from just below the smallest value to far below it.
        let c = min - span * (k as f64 / 20.0).powi(2);
        let xs: Vec<f64> = points.iter().map(|p| p.size.ln()).collect();
        let ys: Vec<f64> = points.iter().map(|p| (p.peak_stress - c).ln()).collect();
        let n = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
        let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        if sxx <= 0.0 {
            continue;
        }
        let slope = sxy / sxx;
        let intercept = my - slope * mx;
        let beta = -slope;
        if beta.is_nan() || beta <= 0.0 {
            continue;
        }
        // ln(sigma - c) = -beta ln L + beta ln alpha
        let alpha = (intercept / beta).exp();
        let rss: f64 = points
            .iter()
            .map(|p| (size_law(p.size, alpha, beta, c) - p.peak_stress).powi(2))
            .sum();
        if rss < best.0 {
            best = (rss, Vector3::new(alpha, beta, c));
        }
    }
    best.1
}

/// Fits the size law to `points` (one per size).
pub fn fit_size_law(points: &[SizePoint]) -> Result<SizeFit, FitError> {
    let mut sizes: Vec<f64> = points.iter().map(|p| p.size).collect();
    sizes.sort_by(f64::total_cmp);
    sizes.dedup();
    if sizes.len() < 4 {
        return Err(FitError::TooFewSizes(sizes.len()));
    }
    let weighted = points
        .iter()
        .all(|p| p.peak_stress_sem.is_finite() && p.peak_stress_sem > 0.0);
    let weights: Vec<f64> = points
        .iter()
        .map(|p| {
            if weighted {
                1.0 / p.peak_stress_sem
            } else {
                1.0
            }
        })
        .collect();
    let problem = Problem {
        points,
        weights: weights.clone(),
        params: initial_guess(points),
    };
    let (solved, report) = LevenbergMarquardt::new()
        .with_patience(1000)
        .minimize(problem);
    if !report.termination.was_successful() {
        return Err(FitError::NoConvergence(format!("{:?}", report.termination)));
    }
    let p = solved.params;
    let residuals = solved.residuals().expect("residuals exist");
    let dof = (points.len() - 3) as f64;
    let reduced_chi2 = residuals.norm_squared() / dof;
    let j = jacobian(points, &weights, &p);
    let jtj: Matrix3<f64> = j.transpose() * &j;
    let cov = jtj.try_inverse().ok_or(FitError::Singular)? * reduced_chi2;
    let se = |k: usize| cov[(k, k)].max(0.0).sqrt();
    Ok(SizeFit {
        alpha: p[0],
        alpha_se: se(0),
        beta: p[1],
        beta_se: se(1),
        sigma_inf: p[2],
        sigma_inf_se: se(2),
        reduced_chi2,
        n_points: points.len(),
        weighted,
    })
}

/// L_min: the size whose mean maximum stress drop is smallest (`(size, drop)` pairs).
pub fn size_of_smallest_drop(drops: &[(f64, f64)]) -> Option<f64> {
    drops
        .iter()
        .filter(|d| d.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|d| d.0)
}

/// One row of a size table (a sweep's summary.csv, or any CSV with columns size, peak_stress
/// and optionally peak_stress_sem, max_stress_drop, p, tstar, lambda).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct SizeRow {
    /// Lattice size L.
    pub size: f64,
    /// Mean peak stress (stress / mu).
    pub peak_stress: f64,
    /// Its standard error.
    #[serde(default)]
    pub peak_stress_sem: Option<f64>,
    /// Mean largest stress drop (stress / mu).
    #[serde(default)]
    pub max_stress_drop: Option<f64>,
    /// The group: bond probability, reduced temperature, rupture stretch.
    #[serde(default)]
    pub p: Option<f64>,
    #[serde(default)]
    pub tstar: Option<f64>,
    #[serde(default)]
    pub lambda: Option<f64>,
}

/// The fit of one (p, T*, lambda) group of a size table, as fit.json lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupFit {
    /// The group (None where the table has no such column).
    pub p: Option<f64>,
    pub tstar: Option<f64>,
    pub lambda: Option<f64>,
    /// The sizes fitted, in table order.
    pub sizes: Vec<f64>,
    /// The law's parameters, when the fit exists.
    #[serde(flatten)]
    pub fit: Option<SizeFit>,
    /// Why there is no fit, if there is none.
    pub error: Option<String>,
    /// The size where the mean maximum stress drop is smallest.
    pub l_min: Option<f64>,
    /// That size is the largest of the group: the drop may fall further beyond it, so L_min is
    /// only bounded from below.
    pub l_min_is_lower_bound: bool,
    /// Whether the fit was tried and failed (no convergence, singular covariance), rather than
    /// not possible (too few sizes).
    #[serde(skip)]
    pub failed: bool,
}

/// A size table that cannot be read or a fit.json that cannot be written.
#[derive(Debug, Error)]
pub enum SizeTableError {
    #[error("reading {}: {source}", path.display())]
    Read {
        path: std::path::PathBuf,
        source: csv::Error,
    },
    #[error("writing {}: {source}", path.display())]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
}

/// The rows of the size table at `path`.
pub fn read_size_table(path: &std::path::Path) -> Result<Vec<SizeRow>, SizeTableError> {
    let read = |source| SizeTableError::Read {
        path: path.to_path_buf(),
        source,
    };
    csv::Reader::from_path(path)
        .map_err(read)?
        .deserialize()
        .collect::<Result<_, _>>()
        .map_err(read)
}

/// The finite-size law and L_min of every (p, T*, lambda) group of `rows`. Groups are listed
/// in the order of their text key "Some(p)_Some(T*)_Some(lambda)" (the order fit.json has
/// always had), sizes in table order within a group.
pub fn fit_groups(rows: &[SizeRow]) -> Vec<GroupFit> {
    let mut groups: std::collections::BTreeMap<String, Vec<&SizeRow>> = Default::default();
    for r in rows {
        groups
            .entry(format!("{:?}_{:?}_{:?}", r.p, r.tstar, r.lambda))
            .or_default()
            .push(r);
    }
    groups
        .values()
        .map(|group| {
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
            let failed = matches!(result, Err(FitError::NoConvergence(_) | FitError::Singular));
            let (fit, error) = match result {
                Ok(f) => (Some(f), None),
                Err(e) => (None, Some(e.to_string())),
            };
            let l_min = size_of_smallest_drop(&drops);
            GroupFit {
                p: group[0].p,
                tstar: group[0].tstar,
                lambda: group[0].lambda,
                sizes: points.iter().map(|p| p.size).collect(),
                fit,
                error,
                l_min,
                l_min_is_lower_bound: l_min.is_some_and(|l| drops.iter().all(|d| d.0 <= l)),
                failed,
            }
        })
        .collect()
}

/// Writes `fits` as fit.json to `path`, atomically.
pub fn write_fits(path: &std::path::Path, fits: &[GroupFit]) -> Result<(), SizeTableError> {
    let text = serde_json::to_string_pretty(fits).expect("fits serialise") + "\n";
    crate::observe::files::write_atomic(path, text.as_bytes()).map_err(|source| {
        SizeTableError::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_data_is_recovered() {
        let points: Vec<SizePoint> = [16.0, 32.0, 64.0, 128.0, 256.0, 512.0]
            .iter()
            .map(|&l| SizePoint {
                size: l,
                peak_stress: size_law(l, 2.0, 0.8, 0.01),
                peak_stress_sem: 0.0,
            })
            .collect();
        let fit = fit_size_law(&points).unwrap();
        assert!(
            (fit.alpha - 2.0).abs() < 1e-6
                && (fit.beta - 0.8).abs() < 1e-6
                && (fit.sigma_inf - 0.01).abs() < 1e-8,
            "{fit:?}"
        );
        assert!(!fit.weighted);
        assert_eq!(fit_size_law(&points[..3]), Err(FitError::TooFewSizes(3)));
    }

    #[test]
    fn smallest_drop_size() {
        assert_eq!(
            size_of_smallest_drop(&[(16.0, 0.3), (32.0, 0.1), (64.0, 0.2)]),
            Some(32.0)
        );
        assert_eq!(size_of_smallest_drop(&[]), None);
    }
}
