//! A sweep's panels, from its finished run folders (one size and rupture stretch): the mean
//! stress-strain curve, broken fraction, kurtosis and non-affinity against strain per T* (one
//! chart per p); sigma_p, phi_p and the kurtosis extremes against T*; sigma_p / sigma_p,ath
//! against p. An unbreakable sweep gets the stress-ratio panels of [`super::stress_ratio`]
//! instead of the fracture ones.

use super::chart::{LineChart, Series};
use super::finished_runs::{group_by_p, read_finished_runs, FinishedRun};
use super::peak_ratio::{peak_ratio_panels, PeakReference};
use super::stress_ratio::stress_ratio_figures;
use super::{label_tstar, At, FigureError};
use crate::compare::stats::mean_sem;
use crate::observe::TraceRow;
use std::path::{Path, PathBuf};

/// The file stem of a sweep's sigma_p / sigma_p,ath table and chart.
pub const PEAK_RATIO_STEM: &str = "peak_stress_ratio";

/// A curve's points: (x, y, error bar).
type Points = Vec<(f64, f64, f64)>;

/// Mean curve over runs aligned by row (same scene, same strain grid), kept where at least half
/// the runs still have rows.
fn mean_curve<T>(
    runs: &[&[T]],
    x: impl Fn(&T) -> f64,
    y: impl Fn(&T) -> Option<f64>,
) -> Vec<(f64, f64, f64)> {
    let longest = runs.iter().map(|r| r.len()).max().unwrap_or(0);
    (0..longest)
        .filter_map(|k| {
            let here: Vec<&T> = runs.iter().filter_map(|r| r.get(k)).collect();
            if 2 * here.len() < runs.len() {
                return None;
            }
            let values: Vec<f64> = here.iter().filter_map(|r| y(r)).collect();
            let m = mean_sem(&values);
            (m.n > 0).then(|| (x(here[0]), m.mean, 0.0))
        })
        .collect()
}

fn traces<'a>(g: &[&'a FinishedRun]) -> Vec<&'a [TraceRow]> {
    g.iter().map(|r| r.trace.as_slice()).collect()
}

/// The panels of the sweep in `dir` at size `size` (default: its first) into `out`; returns
/// the files written (an unbreakable sweep's stress-ratio tables among them).
pub fn sweep_figures(
    dir: &Path,
    size: Option<usize>,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let (runs, size, lambda) = read_finished_runs(dir, size)?;
    let by_p = group_by_p(&runs);
    let mut written = Vec::new();
    let lam = lambda.map_or("unbreakable".to_string(), |l| format!("lambda = {l}"));
    for (p, t_groups) in &by_p {
        let p = *p;
        let per_t = |y: &dyn Fn(&[&FinishedRun]) -> Points| -> Vec<Series> {
            t_groups
                .iter()
                .map(|(t, g)| Series {
                    label: format!("{} (n = {})", label_tstar(*t), g.len()),
                    points: y(g),
                })
                .collect()
        };
        let stress = LineChart {
            title: format!("Stress-strain, L = {size}, p = {p}, {lam} (mean over seeds)"),
            x_label: "strain".into(),
            y_label: "stress sigma / mu".into(),
            log_x: false,
            log_y: false,
            markers: false,
            series: per_t(&|g| mean_curve(&traces(g), |r| r.strain, |r| Some(r.stress))),
        };
        let path = out.join(format!("stress_strain_p{p}.svg"));
        stress.write(&path).at(&path)?;
        written.push(path);
        if lambda.is_some() {
            let phi = LineChart {
                title: format!("Broken fraction, L = {size}, p = {p}"),
                x_label: "strain".into(),
                y_label: "broken fraction phi".into(),
                log_x: false,
                log_y: false,
                markers: false,
                series: per_t(&|g| {
                    let bonds: Vec<f64> =
                        g.iter().map(|r| r.summary.n_bonds.max(1) as f64).collect();
                    let runs: Vec<Vec<(f64, f64)>> = g
                        .iter()
                        .zip(&bonds)
                        .map(|(r, b)| {
                            r.trace
                                .iter()
                                .map(|t| (t.strain, t.broken as f64 / b))
                                .collect()
                        })
                        .collect();
                    mean_curve(
                        &runs.iter().map(|r| r.as_slice()).collect::<Vec<_>>(),
                        |p| p.0,
                        |p| Some(p.1),
                    )
                }),
            };
            let path = out.join(format!("phi_vs_strain_p{p}.svg"));
            phi.write(&path).at(&path)?;
            written.push(path);
        }
        if t_groups
            .iter()
            .any(|(_, g)| g.iter().any(|r| !r.descriptors.is_empty()))
        {
            let kappa = LineChart {
                title: format!("Excess kurtosis of bond lengths, L = {size}, p = {p}"),
                x_label: "strain".into(),
                y_label: "kappa_e".into(),
                log_x: false,
                log_y: false,
                markers: true,
                series: per_t(&|g| {
                    mean_curve(
                        &g.iter()
                            .map(|r| r.descriptors.as_slice())
                            .collect::<Vec<_>>(),
                        |d| d.strain,
                        |d| d.kurtosis,
                    )
                }),
            };
            let path = out.join(format!("kurtosis_vs_strain_p{p}.svg"));
            kappa.write(&path).at(&path)?;
            written.push(path);
            let gamma = LineChart {
                title: format!("Instantaneous non-affinity, L = {size}, p = {p}"),
                x_label: "strain".into(),
                y_label: "Gamma = <(r - r_aff)^2> / strain^2".into(),
                log_x: false,
                log_y: true,
                markers: true,
                series: per_t(&|g| {
                    mean_curve(
                        &g.iter()
                            .map(|r| r.descriptors.as_slice())
                            .collect::<Vec<_>>(),
                        |d| d.strain,
                        |d| d.gamma,
                    )
                }),
            };
            let path = out.join(format!("gamma_vs_strain_p{p}.svg"));
            gamma.write(&path).at(&path)?;
            written.push(path);
        }
    }
    if lambda.is_none() {
        // Unbreakable networks have no peak, no broken bonds and no fracture descriptors.
        written.extend(stress_ratio_figures(&by_p, size, out)?);
        return Ok(written);
    }
    // Descriptors against T*, one series per p.
    let stat = |f: &dyn Fn(&FinishedRun) -> Option<f64>| -> Vec<Series> {
        by_p.iter()
            .map(|(p, t_groups)| {
                let points = t_groups
                    .iter()
                    .filter_map(|(t, g)| {
                        let m = mean_sem(&g.iter().filter_map(|r| f(r)).collect::<Vec<_>>());
                        (m.n > 0).then_some((*t, m.mean, m.sem))
                    })
                    .collect();
                Series {
                    label: format!("p = {p}"),
                    points,
                }
            })
            .collect()
    };
    let against_t =
        |name: &str, title: &str, y: &str, series: Vec<Series>| -> Result<PathBuf, FigureError> {
            let chart = LineChart {
                title: format!("{title}, L = {size} (mean ± SEM over seeds)"),
                x_label: "T*".into(),
                y_label: y.into(),
                log_x: true,
                log_y: false,
                markers: true,
                series,
            };
            let path = out.join(name);
            chart.write(&path).at(&path)?;
            Ok(path)
        };
    // Against T* on a log axis: nothing to draw for a sweep at T* = 0 only (quasi-static).
    if runs.iter().any(|r| r.tstar > 0.0) {
        written.push(against_t(
            "peak_stress_vs_tstar.svg",
            "Peak stress",
            "sigma_p",
            stat(&|r| r.summary.descriptors.peak_stress),
        )?);
        written.push(against_t(
            "phi_p_vs_tstar.svg",
            "Broken fraction at the peak",
            "phi_p",
            stat(&|r| r.summary.descriptors.broken_fraction_at_peak),
        )?);
        if runs.iter().any(|r| r.kappa.0.is_some()) {
            let mut series: Vec<Series> = stat(&|r| r.kappa.0)
                .into_iter()
                .map(|s| Series {
                    label: format!("kappa_max, {}", s.label),
                    ..s
                })
                .collect();
            series.extend(stat(&|r| r.kappa.1).into_iter().map(|s| Series {
                label: format!("kappa_min, {}", s.label),
                ..s
            }));
            written.push(against_t(
                "kappa_vs_tstar.svg",
                "Kurtosis extremes",
                "kappa_e",
                series,
            )?);
        }
    }
    // sigma_p / sigma_p,ath against p, the athermal reference being the lowest T* of the grid
    // (nothing to draw for a sweep at one T*).
    if by_p.iter().any(|(_, t_groups)| t_groups.len() > 1) {
        let lowest = PeakReference::lowest_tstar(&by_p);
        written.extend(peak_ratio_panels(
            &by_p,
            &[lowest],
            size,
            out,
            PEAK_RATIO_STEM,
        )?);
    }
    Ok(written)
}
