//! Figure 4(d): the peak stress over its athermal value, sigma_p / sigma_p,ath, against p, one
//! series per T*, against one or more athermal references (the sweep's lowest T*, the paper's
//! choice; or quasi-static fracture, `reproduce --protocol aqs`), and the table behind it.
//!
//! Each ratio is paired by network ([`crate::study::stress_ratio::paired_ratio`]): every T* and
//! every reference runs the same networks (seeds), and only the networks with a peak in both
//! count. Stresses are -P_yy / mu including the kinetic part.

use super::chart::{LineChart, Series};
use super::finished_runs::{ByP, FinishedRun};
use super::{label_tstar, At, FigureError};
use crate::study::stress_ratio::{paired_ratio, PairedRatio};
use std::path::{Path, PathBuf};

/// An athermal reference: what it is called, and each network's peak stress (seed, sigma_p)
/// at each p.
pub struct PeakReference {
    /// Its name in the table and in the chart's title ("T* = 1e-7", "AQS").
    pub name: String,
    /// The suffix of its chart's file name ("" for `STEM_vs_p.svg`, "aqs" for
    /// `STEM_vs_p_aqs.svg`).
    pub file_suffix: String,
    /// (p, [(seed, sigma_p)]) for every p it has.
    pub peaks: Vec<(f64, Vec<(u64, f64)>)>,
}

/// Each network's peak stress, (seed, sigma_p), of a group of runs (runs without a peak left
/// out).
pub fn peaks(runs: &[&FinishedRun]) -> Vec<(u64, f64)> {
    runs.iter()
        .filter_map(|r| Some((r.seed, r.summary.descriptors.peak_stress?)))
        .collect()
}

/// (value, reference value) of every seed in both lists, in the order of `values`.
pub fn pair_by_seed(values: &[(u64, f64)], reference: &[(u64, f64)]) -> Vec<(f64, f64)> {
    values
        .iter()
        .filter_map(|&(seed, v)| {
            let &(_, a) = reference.iter().find(|(s, _)| *s == seed)?;
            Some((v, a))
        })
        .collect()
}

impl PeakReference {
    /// The lowest T* of each p of `by_p` as the reference (the paper's choice).
    pub fn lowest_tstar(by_p: &ByP<'_>) -> PeakReference {
        let lowest = by_p
            .iter()
            .filter_map(|(_, t)| t.first().map(|g| g.0))
            .fold(f64::INFINITY, f64::min);
        PeakReference {
            name: label_tstar(lowest),
            file_suffix: String::new(),
            peaks: by_p
                .iter()
                .filter_map(|(p, t_groups)| {
                    let (_, g) = t_groups.iter().find(|(t, _)| *t == lowest)?;
                    Some((*p, peaks(g)))
                })
                .collect(),
        }
    }
}

/// sigma_p / sigma_p,ath of every (p, T*) of `by_p` against every reference: the table
/// `STEM.csv` (one row per p, T* and reference) and one chart `STEM_vs_p[_SUFFIX].svg` per
/// reference, a series per T* (the reference's own T* among them when it is not one of the
/// sweep's). Returns the files written.
pub fn peak_ratio_panels(
    by_p: &ByP<'_>,
    references: &[PeakReference],
    size: usize,
    out: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, FigureError> {
    // (reference, T*, p, ratio) of every pairing with at least two networks.
    let mut rows: Vec<(usize, f64, f64, PairedRatio)> = Vec::new();
    for (k, reference) in references.iter().enumerate() {
        for (p, t_groups) in by_p {
            let Some((_, ath)) = reference.peaks.iter().find(|(q, _)| q == p) else {
                continue;
            };
            for (t, g) in t_groups {
                if let Some(ratio) = paired_ratio(&pair_by_seed(&peaks(g), ath)) {
                    rows.push((k, *t, *p, ratio));
                }
            }
        }
    }
    let mut written = Vec::new();
    let table = out.join(format!("{stem}.csv"));
    let mut w = csv::Writer::from_path(&table).at(&table)?;
    w.write_record([
        "p",
        "tstar",
        "reference",
        "n",
        "sigma_p",
        "sigma_p_sem",
        "sigma_p_ath",
        "sigma_p_ath_sem",
        "ratio",
        "ratio_sem",
    ])
    .at(&table)?;
    for (k, t, p, r) in &rows {
        let mut record = vec![
            p.to_string(),
            t.to_string(),
            references[*k].name.clone(),
            r.n.to_string(),
        ];
        record.extend(r.values().iter().map(|v| v.to_string()));
        w.write_record(&record).at(&table)?;
    }
    w.flush().at(&table)?;
    written.push(table);
    for (k, reference) in references.iter().enumerate() {
        let mut temps: Vec<f64> = rows.iter().filter(|r| r.0 == k).map(|r| r.1).collect();
        temps.sort_by(f64::total_cmp);
        temps.dedup();
        let series = temps
            .iter()
            .map(|&t| Series {
                label: label_tstar(t),
                points: rows
                    .iter()
                    .filter(|r| r.0 == k && r.1 == t)
                    .map(|r| (r.2, r.3.ratio, r.3.ratio_sem))
                    .collect(),
            })
            .collect();
        let chart = LineChart {
            title: format!(
                "Peak stress relative to {}, L = {size} (paired by network, ± SEM)",
                reference.name
            ),
            x_label: "p".into(),
            y_label: "sigma_p / sigma_p,ath".into(),
            log_x: false,
            log_y: false,
            markers: true,
            series,
        };
        let name = match reference.file_suffix.as_str() {
            "" => format!("{stem}_vs_p.svg"),
            suffix => format!("{stem}_vs_p_{suffix}.svg"),
        };
        let path = out.join(name);
        chart.write(&path).at(&path)?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_pair_by_seed_not_by_position_and_unpaired_seeds_drop_out() {
        let values = [(3, 30.0), (1, 10.0), (2, 20.0)];
        let reference = [(1, 1.0), (3, 3.0), (4, 4.0)];
        assert_eq!(
            pair_by_seed(&values, &reference),
            [(30.0, 3.0), (10.0, 1.0)]
        );
    }
}
