//! Figure S4's summary panels (c, f): the peak stress against the strain rate at the paper's
//! friction, and against the friction at the paper's strain rate, one curve per (p, T*), drawn
//! from the summary.csv of every part of `reproduce driving`.

use super::chart::{LineChart, Series};
use super::{At, FigureError};
use crate::study::paper::{Part, DAMP, RATE};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The columns of a part's summary.csv that the panels use.
#[derive(Deserialize)]
struct SummaryRow {
    p: f64,
    tstar: f64,
    n: u64,
    peak_stress: f64,
    peak_stress_sem: f64,
    peak_strain: f64,
    peak_strain_sem: f64,
    failure_strain: f64,
    failure_strain_sem: f64,
}

/// One row of `driving_peak_stress.csv`: one (p, T*, strain rate, friction) point.
#[derive(Serialize)]
struct DrivingRow {
    p: f64,
    tstar: f64,
    /// Engineering strain rate (1 / tau).
    strain_rate: f64,
    /// Langevin damping time (tau).
    damp: f64,
    /// Friction coefficient zeta = m / damp (mass 1).
    zeta: f64,
    n: u64,
    /// Peak stress sigma_p (stress / mu) and its SEM over the networks.
    peak_stress: f64,
    peak_stress_sem: f64,
    /// sigma_p over that of the same (p, T*) at the paper's rate and friction (erate = 0.001,
    /// zeta = 10); its SEM takes the two as independent (other runs, the same network seeds).
    peak_stress_over_paper: f64,
    peak_stress_over_paper_sem: f64,
    peak_strain: f64,
    peak_strain_sem: f64,
    failure_strain: f64,
    failure_strain_sem: f64,
}

/// Reads every part's summary (the part that runs the paper's rate and friction appears once
/// in each series), writes `tables/driving_peak_stress.csv` and the two panels.
pub fn driving_panels(
    parts: &[(&Part, PathBuf)],
    figs: &Path,
    tables: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut rows: Vec<(f64, f64, f64, f64, SummaryRow)> = Vec::new();
    for (part, summary) in parts {
        let mut reader = csv::Reader::from_path(summary).at(summary)?;
        for row in reader.deserialize::<SummaryRow>() {
            let row = row.at(summary)?;
            rows.push((row.p, row.tstar, part.strain_rate, part.damp, row));
        }
    }
    rows.sort_by(|a, b| {
        (a.0, a.1, a.2, a.3)
            .partial_cmp(&(b.0, b.1, b.2, b.3))
            .expect("finite grid values")
    });
    rows.dedup_by(|a, b| (a.0, a.1, a.2, a.3) == (b.0, b.1, b.2, b.3));
    let paper = |p: f64, tstar: f64| {
        rows.iter()
            .find(|r| r.0 == p && r.1 == tstar && r.2 == RATE && r.3 == DAMP)
            .map(|r| (r.4.peak_stress, r.4.peak_stress_sem))
    };
    let table: Vec<DrivingRow> = rows
        .iter()
        .map(|(p, tstar, rate, damp, r)| {
            let (ratio, ratio_sem) = match paper(*p, *tstar) {
                Some((s0, e0)) => (
                    r.peak_stress / s0,
                    r.peak_stress / s0
                        * ((r.peak_stress_sem / r.peak_stress).powi(2) + (e0 / s0).powi(2)).sqrt(),
                ),
                None => (f64::NAN, f64::NAN),
            };
            let same_run = *rate == RATE && *damp == DAMP;
            DrivingRow {
                p: *p,
                tstar: *tstar,
                strain_rate: *rate,
                damp: *damp,
                zeta: 1.0 / damp,
                n: r.n,
                peak_stress: r.peak_stress,
                peak_stress_sem: r.peak_stress_sem,
                peak_stress_over_paper: ratio,
                peak_stress_over_paper_sem: if same_run { 0.0 } else { ratio_sem },
                peak_strain: r.peak_strain,
                peak_strain_sem: r.peak_strain_sem,
                failure_strain: r.failure_strain,
                failure_strain_sem: r.failure_strain_sem,
            }
        })
        .collect();
    let path = tables.join("driving_peak_stress.csv");
    let mut w = csv::Writer::from_path(&path).at(&path)?;
    for r in &table {
        w.serialize(r).at(&path)?;
    }
    w.flush().at(&path)?;
    let mut written = vec![path];
    let mut groups: Vec<(f64, f64)> = table.iter().map(|r| (r.p, r.tstar)).collect();
    groups.dedup();
    let series = |x: fn(&DrivingRow) -> f64, on: fn(&DrivingRow) -> bool| -> Vec<Series> {
        groups
            .iter()
            .map(|&(p, t)| Series {
                label: format!("p = {p}, T* = {t:e}"),
                points: table
                    .iter()
                    .filter(|r| r.p == p && r.tstar == t && on(r))
                    .map(|r| (x(r), r.peak_stress, r.peak_stress_sem))
                    .collect(),
            })
            .filter(|s| s.points.len() > 1)
            .collect()
    };
    for (name, title, x_label, chart_series) in [
        (
            "peak_stress_vs_rate.svg",
            "(c, f) Peak stress against strain rate, zeta = 10",
            "strain rate (1 / tau)",
            series(|r| r.strain_rate, |r| r.damp == DAMP),
        ),
        (
            "peak_stress_vs_friction.svg",
            "Peak stress against friction, strain rate 0.001 / tau",
            "zeta = m / damp",
            series(|r| r.zeta, |r| r.strain_rate == RATE),
        ),
    ] {
        if chart_series.is_empty() {
            continue;
        }
        let chart = LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: "sigma_p / mu".into(),
            log_x: true,
            log_y: true,
            markers: true,
            series: chart_series,
        };
        let path = figs.join(name);
        chart.write(&path).at(&path)?;
        written.push(path);
    }
    Ok(written)
}
