//! Figure 3(c-f)'s panels for an unbreakable sweep: the stress over its athermal value
//! (computed by [`crate::study::stress_ratio`]) against strain, and the transition strain where
//! it falls to athermal, with the tables behind them (stress_ratio.csv, transition_strain.csv).

use super::chart::{LineChart, Series};
use super::finished_runs::{ByP, FinishedRun};
use super::{distinct, label_tstar, At, FigureError};
use crate::observe::TraceRow;
use crate::study::stress_ratio::{
    ratio_curve, strain_grid, transition_strain, RatioPoint, TOLERANCE,
};
use std::path::{Path, PathBuf};

/// The (seed, trace) of each network of a group.
fn seeded_traces<'a>(g: &[&'a FinishedRun]) -> Vec<(u64, &'a [TraceRow])> {
    g.iter().map(|r| (r.seed, r.trace.as_slice())).collect()
}

/// Figure 3(c, e, f) for unbreakable networks: sigma / sigma_ath against strain, one chart per p
/// (a series per T*) and, when the grid has several p, one per T* (a series per p); the
/// transition strain against T* (3(d)); and the tables behind them, stress_ratio.csv and
/// transition_strain.csv. sigma_ath is the p's lowest T* ([`crate::study::stress_ratio`]).
pub fn stress_ratio_figures(
    by_p: &ByP<'_>,
    size: usize,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    // (p, T*, reference T*, curve) for every T* above the p's lowest.
    let mut curves: Vec<(f64, f64, f64, Vec<RatioPoint>)> = Vec::new();
    for (_, t_groups) in by_p {
        let Some((t_ref, reference)) = t_groups.first() else {
            continue;
        };
        let last = reference
            .iter()
            .filter_map(|r| r.trace.last())
            .map(|t| t.strain)
            .fold(f64::INFINITY, f64::min);
        let grid = strain_grid(last);
        for (t, g) in &t_groups[1..] {
            curves.push((
                g[0].p,
                *t,
                *t_ref,
                ratio_curve(&seeded_traces(g), &seeded_traces(reference), &grid),
            ));
        }
    }
    let mut written = Vec::new();
    let table = out.join("stress_ratio.csv");
    let mut w = csv::Writer::from_path(&table).at(&table)?;
    w.write_record([
        "p",
        "tstar",
        "tstar_ath",
        "strain",
        "n",
        "stress",
        "stress_sem",
        "stress_ath",
        "stress_ath_sem",
        "ratio",
        "ratio_sem",
    ])
    .at(&table)?;
    for (p, t, t_ref, curve) in &curves {
        for q in curve {
            let point = [*p, *t, *t_ref, q.strain, q.value.n as f64];
            let values = q.value.values();
            let record = point.iter().chain(&values).map(|v| v.to_string());
            w.write_record(record).at(&table)?;
        }
    }
    w.flush().at(&table)?;
    written.push(table);
    let table = out.join("transition_strain.csv");
    let mut w = csv::Writer::from_path(&table).at(&table)?;
    w.write_record([
        "p",
        "tstar",
        "tstar_ath",
        "tolerance",
        "transition_strain",
        "status",
    ])
    .at(&table)?;
    // (p, T*, transition strain) where the curve crossed.
    let mut transitions: Vec<(f64, f64, f64)> = Vec::new();
    for (p, t, t_ref, curve) in &curves {
        let x = transition_strain(curve);
        let status = match x {
            Some(_) => "crossed",
            None if curve.iter().all(|q| q.value.ratio <= 1.0 + TOLERANCE) => {
                "athermal at every strain"
            }
            None => "not reached",
        };
        w.write_record([
            p.to_string(),
            t.to_string(),
            t_ref.to_string(),
            TOLERANCE.to_string(),
            x.map_or(String::new(), |v| v.to_string()),
            status.to_string(),
        ])
        .at(&table)?;
        if let Some(x) = x {
            transitions.push((*p, *t, x));
        }
    }
    w.flush().at(&table)?;
    written.push(table);
    let ratio_chart =
        |title: String, series: Vec<Series>, name: String| -> Result<PathBuf, FigureError> {
            let chart = LineChart {
                title,
                x_label: "strain".into(),
                y_label: "sigma / sigma_ath (mean ± SEM over networks)".into(),
                log_x: true,
                log_y: true,
                markers: true,
                series,
            };
            let path = out.join(name);
            chart.write(&path).at(&path)?;
            Ok(path)
        };
    let points = |c: &[RatioPoint]| -> Vec<(f64, f64, f64)> {
        c.iter()
            .map(|q| (q.strain, q.value.ratio, q.value.ratio_sem))
            .collect()
    };
    for &(p, _) in by_p {
        let here: Vec<&(f64, f64, f64, Vec<RatioPoint>)> =
            curves.iter().filter(|c| c.0 == p).collect();
        if let Some(t_ref) = here.first().map(|c| c.2) {
            let series = here
                .iter()
                .map(|c| Series {
                    label: label_tstar(c.1),
                    points: points(&c.3),
                })
                .collect();
            written.push(ratio_chart(
                format!(
                    "Stress over its value at {}, L = {size}, p = {p}",
                    label_tstar(t_ref)
                ),
                series,
                format!("stress_ratio_vs_strain_p{p}.svg"),
            )?);
        }
    }
    if by_p.len() > 1 {
        for t in distinct(curves.iter().map(|c| c.1)) {
            let series = curves
                .iter()
                .filter(|c| c.1 == t)
                .map(|c| Series {
                    label: format!("p = {}", c.0),
                    points: points(&c.3),
                })
                .collect();
            written.push(ratio_chart(
                format!(
                    "Stress at {} over its athermal value, L = {size}",
                    label_tstar(t)
                ),
                series,
                format!("stress_ratio_vs_strain_T{t:e}.svg"),
            )?);
        }
    }
    // The transition strain against T* (a series per p) and, when several p share a T*, against
    // p (a series per T*): the boundary of the mechanical phase diagram, figure 3(d).
    for (against_p, name) in [
        (false, "transition_strain_vs_tstar.svg"),
        (true, "transition_strain_vs_p.svg"),
    ] {
        // One series per group value (T* against p, p against T*), in increasing order.
        let group_of = |&(p, t, _): &(f64, f64, f64)| if against_p { t } else { p };
        let series: Vec<Series> = distinct(transitions.iter().map(group_of))
            .into_iter()
            .map(|group| Series {
                label: if against_p {
                    label_tstar(group)
                } else {
                    format!("p = {group}")
                },
                points: transitions
                    .iter()
                    .filter(|q| group_of(q) == group)
                    .map(|&(p, t, x)| (if against_p { p } else { t }, x, 0.0))
                    .collect(),
            })
            .collect();
        if series.iter().any(|s| s.points.len() > 1) {
            let chart = LineChart {
                title: format!(
                    "Strain beyond which sigma / sigma_ath <= {}, L = {size}",
                    1.0 + TOLERANCE
                ),
                x_label: if against_p { "p" } else { "T*" }.into(),
                y_label: "transition strain".into(),
                log_x: !against_p,
                log_y: true,
                markers: true,
                series,
            };
            let path = out.join(name);
            chart.write(&path).at(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}
