//! Figure 7 (size effects): sigma_p and Delta sigma_max against L per T*, the finite-size law
//! sigma_p(L) = (L / alpha)^(-beta) + sigma_inf fitted per T* ([`crate::study::fit_size`]),
//! sigma_p_inf / sigma_p_inf,ath and L_min against T*.

use super::chart::{LineChart, Series};
use super::{distinct, At, FigureError};
use crate::scene::Scheme;
use crate::study::fit_size::{fit_groups, read_size_table, write_fits, SizeTableError};
use crate::study::paper::layout::Layout;
use crate::study::paper::Part;
use crate::study::sweep::SUMMARY_FILE;
use std::path::{Path, PathBuf};

fn table_error(e: SizeTableError) -> FigureError {
    FigureError::Data(e.to_string())
}

/// Figure 7's panels for the parts of `fig_dir`: sigma_p and Delta sigma_max against L per T*,
/// one chart per (p, lambda), with its merged table; the finite-size fit of each
/// ([`fit_groups`], what `springnet fit-size` writes) into tables/fit_pP_lamL.json; and
/// sigma_p_inf / sigma_p_inf,ath and L_min against T* over every pair.
pub fn size_panels(
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
    figs: &Path,
    tables: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut written = Vec::new();
    let mut fits = Vec::new();
    let mut pairs: Vec<(f64, Option<f64>)> =
        parts.iter().map(|(p, _)| (p.p[0], p.lambda)).collect();
    pairs.dedup();
    for (p, lambda) in pairs {
        let lam = lambda.unwrap_or(0.0);
        let mut rows: Vec<csv::StringRecord> = Vec::new();
        let mut header = None;
        for (k, _) in parts
            .iter()
            .enumerate()
            .filter(|(_, (part, _))| part.p[0] == p && part.lambda == lambda)
        {
            let summary = Layout::part_dir(fig_dir, k).join(SUMMARY_FILE);
            let mut reader = csv::Reader::from_path(&summary).at(&summary)?;
            header = Some(reader.headers().at(&summary)?.clone());
            rows.extend(
                reader
                    .records()
                    .collect::<Result<Vec<_>, _>>()
                    .at(&summary)?,
            );
        }
        let Some(header) = header else {
            bail!("no summary for p = {p}");
        };
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| FigureError::Data(format!("summary.csv has no {name}")))
        };
        let (cl, ct, cs, cse, cd, cdse) = (
            col("size")?,
            col("tstar")?,
            col("peak_stress")?,
            col("peak_stress_sem")?,
            col("max_stress_drop")?,
            col("max_stress_drop_sem")?,
        );
        let table = tables.join(format!("size_p{p}_lam{lam}.csv"));
        let mut w = csv::Writer::from_path(&table).at(&table)?;
        w.write_record(&header).at(&table)?;
        for r in &rows {
            w.write_record(r).at(&table)?;
        }
        w.flush().at(&table)?;
        written.push(table.clone());
        let tstars = distinct(rows.iter().filter_map(|r| r[ct].parse().ok()));
        let num = |r: &csv::StringRecord, c: usize| r[c].parse::<f64>().unwrap_or(f64::NAN);
        let mut series = Vec::new();
        for &t in &tstars {
            let mut at: Vec<&csv::StringRecord> = rows.iter().filter(|r| num(r, ct) == t).collect();
            at.sort_by(|a, b| num(a, cl).total_cmp(&num(b, cl)));
            series.push(Series {
                label: format!("sigma_p, T* = {t:.2e}"),
                points: at
                    .iter()
                    .map(|r| (num(r, cl), num(r, cs), num(r, cse)))
                    .collect(),
            });
            series.push(Series {
                label: format!("Delta sigma_max, T* = {t:.2e}"),
                points: at
                    .iter()
                    .map(|r| (num(r, cl), num(r, cd), num(r, cdse)))
                    .collect(),
            });
        }
        let chart = LineChart {
            title: format!("Peak stress and largest drop against L (p = {p}, lambda = {lam})"),
            x_label: "L".into(),
            y_label: "stress / mu".into(),
            log_x: true,
            log_y: true,
            markers: true,
            series,
        };
        let path = figs.join(format!("size_p{p}_lam{lam}.svg"));
        chart.write(&path).at(&path)?;
        written.push(path);
        // The finite-size law per T* (a group with too few sizes has no fit, which fit.json
        // says).
        let fit = tables.join(format!("fit_p{p}_lam{lam}.json"));
        let groups = fit_groups(&read_size_table(&table).map_err(table_error)?);
        write_fits(&fit, &groups).map_err(table_error)?;
        fits.push((p, lam, groups));
        written.push(fit);
    }
    // (e) sigma_p_inf / sigma_p_inf,ath against T* / (lambda^2 / 2), the athermal reference being
    // each pair's lowest T*; (f) L_min against T*.
    let (mut ratio, mut l_min) = (Vec::new(), Vec::new());
    for (p, lam, groups) in &fits {
        // (T*, sigma_inf, its SE, L_min, whether L_min is only a lower bound)
        // A value fit.json cannot hold (not finite: written as null) counts as missing.
        let finite = |v: f64| v.is_finite().then_some(v);
        let mut points: Vec<(f64, f64, f64, Option<f64>, bool)> = groups
            .iter()
            .filter_map(|g| {
                let fit = g.fit.as_ref();
                Some((
                    finite(g.tstar?)?,
                    fit.and_then(|f| finite(f.sigma_inf)).unwrap_or(f64::NAN),
                    fit.and_then(|f| finite(f.sigma_inf_se)).unwrap_or(0.0),
                    g.l_min.and_then(finite),
                    g.l_min_is_lower_bound,
                ))
            })
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let label = format!("p = {p}, lambda = {lam}");
        if let Some(&(_, reference, ..)) = points.iter().find(|q| q.1.is_finite()) {
            let melting = lam * lam / 2.0;
            ratio.push(Series {
                label: label.clone(),
                points: points
                    .iter()
                    .filter(|q| q.1.is_finite())
                    .map(|q| (q.0 / melting, q.1 / reference, q.2 / reference))
                    .collect(),
            });
        }
        // An L_min at the largest size is a lower bound: drawn as a series of its own.
        let l_min_of = |bound: bool| {
            points
                .iter()
                .filter(|q| q.4 == bound)
                .filter_map(|q| Some((q.0, q.3?, 0.0)))
                .collect()
        };
        l_min.extend(
            [
                Series {
                    label: label.clone(),
                    points: l_min_of(false),
                },
                Series {
                    label: format!("{label}: at least (the largest L)"),
                    points: l_min_of(true),
                },
            ]
            .into_iter()
            .filter(|s| !s.points.is_empty()),
        );
    }
    for (name, chart) in [
        (
            "sigma_inf_ratio_vs_tstar.svg",
            LineChart {
                title: "Peak stress of the infinite network over its athermal value".into(),
                x_label: "T* / (lambda^2 / 2)".into(),
                y_label: "sigma_p_inf / sigma_p_inf,ath".into(),
                log_x: true,
                log_y: false,
                markers: true,
                series: ratio,
            },
        ),
        (
            "l_min_vs_tstar.svg",
            LineChart {
                title: "Size of the smallest largest stress drop".into(),
                x_label: "T*".into(),
                y_label: "L_min".into(),
                log_x: true,
                log_y: true,
                markers: true,
                series: l_min,
            },
        ),
    ] {
        if chart.series.iter().any(|s| !s.points.is_empty()) {
            let path = figs.join(name);
            chart.write(&path).at(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}
