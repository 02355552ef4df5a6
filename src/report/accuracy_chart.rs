//! The speed-accuracy chart: error (log) against cost (log), one line per integrator, points
//! labelled by dt, the paper's dt = 0.001 ringed. Left: configurational error at rest; right:
//! peak-stress error in units of the ensemble SEM.

use crate::accuracy::AccuracyRow;
use plotters::prelude::*;
use std::io;
use std::path::Path;

const COLORS: [RGBColor; 4] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];

fn panel(area: &DrawingArea<SVGBackend, plotters::coord::Shift>, rows: &[AccuracyRow], title: &str, value: impl Fn(&AccuracyRow) -> f64) -> Result<(), String> {
    let points: Vec<(&AccuracyRow, f64, f64)> = rows
        .iter()
        .filter(|r| r.stable && r.ns_per_atom_step.is_finite() && r.ns_per_atom_step > 0.0)
        .map(|r| (r, r.ns_per_atom_step / r.dt, value(r).abs()))
        // The reference points themselves (error exactly 0) have nothing to show on a log axis.
        .filter(|p| p.2.is_finite() && p.2 > 0.0)
        .collect();
    if points.is_empty() {
        return Ok(());
    }
    let (xmin, xmax) = points.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (ymin, ymax) = points.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.2), b.max(p.2)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((xmin / 1.5..xmax * 1.5).log_scale(), (ymin / 2.0..ymax * 2.0).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("cost: wall ns per atom per simulated tau")
        .y_desc("|error|")
        .draw()
        .map_err(|e| e.to_string())?;
    let mut kinds: Vec<&str> = points.iter().map(|p| p.0.integrator.as_str()).collect();
    kinds.dedup();
    for (c, kind) in kinds.iter().enumerate() {
        let color = COLORS[c % COLORS.len()];
        let mut line: Vec<(f64, f64, f64)> = points.iter().filter(|p| p.0.integrator == *kind).map(|p| (p.1, p.2, p.0.dt)).collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(line.iter().map(|p| (p.0, p.1)), color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(*kind)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        for &(x, y, dt) in &line {
            chart.draw_series(std::iter::once(Circle::new((x, y), 4, color.filled()))).map_err(|e| e.to_string())?;
            if (dt - 0.001).abs() < 1e-12 {
                chart.draw_series(std::iter::once(Circle::new((x, y), 9, BLACK.stroke_width(2)))).map_err(|e| e.to_string())?;
            }
            chart
                .draw_series(std::iter::once(Text::new(format!("{dt}"), (x, y), ("sans-serif", 11).into_font().color(&color))))
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes the chart to `path` (SVG).
pub fn write_accuracy_chart(rows: &[AccuracyRow], path: &Path) -> io::Result<()> {
    let root = SVGBackend::new(path, (1300, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| io::Error::other(e.to_string()))?;
    let (left, right) = root.split_horizontally(650);
    panel(&left, rows, "configurational error at rest (ringed: dt = 0.001)", |r| r.config_error).map_err(io::Error::other)?;
    panel(&right, rows, "peak-stress error / ensemble SEM (ringed: dt = 0.001)", |r| r.peak_stress_error).map_err(io::Error::other)?;
    root.present().map_err(|e| io::Error::other(e.to_string()))
}

/// Peak stress (left) and final broken fraction (right) against the scanned parameter, one line
/// per T*, with SEM bars.
pub fn write_scan_chart(rows: &[crate::accuracy::ScanRow], xlabel: &str, path: &Path) -> io::Result<()> {
    let root = SVGBackend::new(path, (1300, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| io::Error::other(e.to_string()))?;
    let (left, right) = root.split_horizontally(650);
    type Pick = fn(&crate::accuracy::ScanRow) -> (f64, f64);
    let panels: [(&DrawingArea<SVGBackend, plotters::coord::Shift>, &str, Pick); 2] = [
        (&left, "peak stress / mu", |r| (r.peak_stress, r.peak_stress_sem)),
        (&right, "broken fraction at the end", |r| (r.broken_fraction_final, r.broken_fraction_final_sem)),
    ];
    for (area, title, pick) in panels {
        scan_panel(area, rows, title, xlabel, pick).map_err(io::Error::other)?;
    }
    root.present().map_err(|e| io::Error::other(e.to_string()))
}

fn scan_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    rows: &[crate::accuracy::ScanRow],
    title: &str,
    xlabel: &str,
    pick: fn(&crate::accuracy::ScanRow) -> (f64, f64),
) -> Result<(), String> {
    let good: Vec<&crate::accuracy::ScanRow> = rows.iter().filter(|r| r.runs > 0 && r.value > 0.0 && pick(r).0.is_finite()).collect();
    if good.is_empty() {
        return Ok(());
    }
    let (xmin, xmax) = good.iter().fold((f64::MAX, f64::MIN), |(a, b), r| (a.min(r.value), b.max(r.value)));
    let ymax = good.iter().map(|r| pick(r).0 + pick(r).1).fold(0.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((xmin / 1.5..xmax * 1.5).log_scale(), 0.0..ymax * 1.1)
        .map_err(|e| e.to_string())?;
    chart.configure_mesh().x_desc(xlabel).y_desc(title).draw().map_err(|e| e.to_string())?;
    let mut tstars: Vec<f64> = good.iter().map(|r| r.tstar).collect();
    tstars.sort_by(f64::total_cmp);
    tstars.dedup();
    for (c, &t) in tstars.iter().enumerate() {
        let color = COLORS[c % COLORS.len()];
        let mut line: Vec<(f64, f64, f64)> = good.iter().filter(|r| r.tstar == t).map(|r| (r.value, pick(r).0, pick(r).1)).collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(line.iter().map(|p| (p.0, p.1)), color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(format!("T* = {t:e}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        for &(x, y, e) in &line {
            chart.draw_series(std::iter::once(PathElement::new(vec![(x, y - e), (x, y + e)], color.stroke_width(1)))).map_err(|e| e.to_string())?;
            chart.draw_series(std::iter::once(Circle::new((x, y), 4, color.filled()))).map_err(|e| e.to_string())?;
        }
    }
    chart.configure_series_labels().border_style(BLACK).background_style(WHITE.mix(0.8)).draw().map_err(|e| e.to_string())?;
    Ok(())
}
