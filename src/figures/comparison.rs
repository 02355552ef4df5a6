//! A comparison's report: `report.md` (the verdict and table of [`crate::compare::report`]),
//! `comparison.csv`, and its SVG charts: the mean stress-strain curves of both sets with SEM
//! bands, the broken fraction against strain, and the per-bin stress difference B - A with its
//! 95 % confidence band and the equivalence margin.

use super::{At, FigureError};
use crate::compare::comparison::{Comparison, Design, Family};
use crate::compare::report::{comparison_csv, report_markdown};
use crate::compare::stats::MeanSem;
use crate::observe::files::write_atomic;
use plotters::prelude::*;
use std::io;
use std::path::{Path, PathBuf};

/// Writes `out/report.md`, `out/comparison.csv` and the SVG charts (creating `out`); returns
/// the files written. `a_name` and `b_name` label the sets in the charts and the report.
pub fn write_report(
    cmp: &Comparison,
    a_name: &str,
    b_name: &str,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    super::create_dir(out)?;
    let csv_path = out.join("comparison.csv");
    write_atomic(&csv_path, &comparison_csv(cmp)).at(&csv_path)?;
    let charts = write_charts(cmp, a_name, b_name, out).at(out)?;
    let md_path = out.join("report.md");
    let md = report_markdown(cmp, a_name, b_name, &charts);
    write_atomic(&md_path, md.as_bytes()).at(&md_path)?;
    let mut written = vec![csv_path, md_path];
    written.extend(charts);
    Ok(written)
}

/// A curve with a shaded band around it.
struct Band {
    label: String,
    color: RGBColor,
    centre: Vec<f64>,
    low: Vec<f64>,
    high: Vec<f64>,
}

impl Band {
    /// Mean ± SEM.
    fn of_means(label: &str, color: RGBColor, values: &[MeanSem]) -> Band {
        Band {
            label: label.to_string(),
            color,
            centre: values.iter().map(|v| v.mean).collect(),
            low: values.iter().map(|v| v.mean - v.sem).collect(),
            high: values.iter().map(|v| v.mean + v.sem).collect(),
        }
    }
}

/// A horizontal reference line.
struct Level {
    label: String,
    value: f64,
    color: RGBColor,
}

const BLUE_A: RGBColor = RGBColor(31, 119, 180);
const ORANGE_B: RGBColor = RGBColor(255, 127, 14);
const MARGIN_RED: RGBColor = RGBColor(200, 40, 40);

fn to_io(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(format!("drawing a chart: {e}"))
}

/// Draws `bands` against `x` into the SVG file `path`.
fn draw(
    path: &Path,
    title: &str,
    y_label: &str,
    x: &[f64],
    bands: &[Band],
    levels: &[Level],
) -> io::Result<()> {
    let finite = |v: &&f64| v.is_finite();
    let ys: Vec<f64> = bands
        .iter()
        .flat_map(|b| b.low.iter().chain(&b.high).chain(&b.centre))
        .chain(levels.iter().map(|l| &l.value))
        .filter(finite)
        .copied()
        .collect();
    let (mut y0, mut y1) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &y| {
            (lo.min(y), hi.max(y))
        });
    if !(y0.is_finite() && y1.is_finite()) {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        0.5 * y0.abs().max(1e-12)
    };
    let x1 = x.last().copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(to_io)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..x1 * 1.02, (y0 - pad)..(y1 + pad))
        .map_err(to_io)?;
    chart
        .configure_mesh()
        .x_desc("strain")
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(to_io)?;
    for level in levels {
        let color = level.color;
        let series = chart
            .draw_series(LineSeries::new(
                [(0.0, level.value), (x1, level.value)],
                color.stroke_width(1),
            ))
            .map_err(to_io)?;
        if !level.label.is_empty() {
            series
                .label(level.label.clone())
                .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], color));
        }
    }
    for band in bands {
        let points = |ys: &[f64]| -> Vec<(f64, f64)> {
            x.iter()
                .zip(ys)
                .filter(|(_, y)| y.is_finite())
                .map(|(&a, &b)| (a, b))
                .collect()
        };
        let mut outline = points(&band.high);
        outline.extend(points(&band.low).into_iter().rev());
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                band.color.mix(0.25).filled(),
            )))
            .map_err(to_io)?;
        let color = band.color;
        chart
            .draw_series(LineSeries::new(points(&band.centre), color.stroke_width(2)))
            .map_err(to_io)?
            .label(band.label.clone())
            .legend(move |(px, py)| {
                PathElement::new(vec![(px, py), (px + 20, py)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(to_io)?;
    root.present().map_err(to_io)
}

/// Writes `stress_strain.svg`, `broken_fraction.svg` and `stress_difference.svg` into `out`.
pub fn write_charts(
    cmp: &Comparison,
    a_name: &str,
    b_name: &str,
    out: &Path,
) -> io::Result<Vec<PathBuf>> {
    let c = &cmp.curves;
    let label = |name: &str, set: &str, n: usize| format!("{set}: {name} (n = {n}), mean ± SEM");
    let stress = out.join("stress_strain.svg");
    draw(
        &stress,
        "Mean stress-strain curves",
        "stress -P_yy / mu",
        &c.strain,
        &[
            Band::of_means(&label(a_name, "A", cmp.n_a), BLUE_A, &c.stress_a),
            Band::of_means(&label(b_name, "B", cmp.n_b), ORANGE_B, &c.stress_b),
        ],
        &[],
    )?;
    let broken = out.join("broken_fraction.svg");
    draw(
        &broken,
        "Broken fraction",
        "broken bonds / initial bonds",
        &c.strain,
        &[
            Band::of_means(&label(a_name, "A", cmp.n_a), BLUE_A, &c.broken_a),
            Band::of_means(&label(b_name, "B", cmp.n_b), ORANGE_B, &c.broken_b),
        ],
        &[],
    )?;
    let bins: Vec<_> = cmp
        .rows
        .iter()
        .filter(|r| r.family == Family::StressBin)
        .collect();
    let margin = bins.first().and_then(|r| r.margin).unwrap_or(0.0);
    let difference = out.join("stress_difference.svg");
    draw(
        &difference,
        &format!(
            "Stress difference B - A per bin ({})",
            match cmp.design {
                Design::Paired => "paired by network seed",
                Design::Unpaired => "unpaired, Welch",
            }
        ),
        "stress difference",
        &c.strain,
        &[Band {
            label: "B - A with 95 % confidence band".into(),
            color: BLUE_A,
            centre: bins.iter().map(|r| r.outcome.difference).collect(),
            low: bins.iter().map(|r| r.outcome.ci95.0).collect(),
            high: bins.iter().map(|r| r.outcome.ci95.1).collect(),
        }],
        &[
            Level {
                label: "zero".into(),
                value: 0.0,
                color: BLACK,
            },
            Level {
                label: format!(
                    "equivalence margin ± {} % of peak stress",
                    cmp.options.margin * 100.0
                ),
                value: margin,
                color: MARGIN_RED,
            },
            Level {
                label: String::new(),
                value: -margin,
                color: MARGIN_RED,
            },
        ],
    )?;
    Ok(vec![stress, broken, difference])
}
