//! The speed-accuracy chart: |error| (log) with its standard error against the cost in wall
//! seconds per simulated tau (log) measured on the runs that produced the error, one colour per
//! integrator and one marker per timestep (legend), the noise floor (two standard errors of the
//! difference: an error below it cannot be told from zero) as a grey band, the paper's dt =
//! 0.001 and the fast path's dt ringed, and for each integrator the largest dt up to which its
//! points stay in the band. Left: configurational error at rest (relative mean spring energy);
//! right: peak-stress error, paired by network against each network's mean peak over the
//! integrators at the smallest dt (in tables written before the pairing was recorded: the
//! difference of the means against the LAMMPS scheme at the smallest dt).

use crate::study::accuracy::AccuracyRow;
use plotters::prelude::*;
use std::io;
use std::path::Path;

static COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// One plotted point: which run, its cost and its error with the error's standard error.
struct Point {
    integrator: String,
    dt: f64,
    /// Wall seconds per simulated tau.
    cost: f64,
    error: f64,
    sem: f64,
}

/// A log-axis tick: 1e-4, 2e-4, 0.01 ... without float noise.
fn tick(v: &f64) -> String {
    let exponent = v.abs().log10().floor();
    let mantissa = v / 10f64.powf(exponent);
    let m = format!("{:.0}", mantissa);
    if (-2.0..=3.0).contains(&exponent) {
        let digits = (-exponent).max(0.0) as usize;
        format!("{:.*}", digits, (mantissa.round()) * 10f64.powf(exponent))
    } else {
        format!("{m}e{exponent}")
    }
}

/// The marker glyph of the k-th timestep.
const GLYPHS: [&str; 12] = [
    "\u{25CF}", "\u{25B2}", "\u{25A0}", "\u{25C6}", "\u{25CB}", "\u{25B3}", "\u{25A1}", "\u{25C7}",
    "\u{2715}", "\u{25BC}", "\u{2605}", "\u{25BD}",
];

/// The marker of the k-th timestep, centred on `at`.
fn marker<C>(k: usize, at: C, color: &'static RGBColor) -> Text<'static, C, &'static str> {
    let style = TextStyle::from(("sans-serif", 14).into_font())
        .color(color)
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
    Text::new(GLYPHS[k % GLYPHS.len()], at, style)
}

fn panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    points: &[Point],
    dts: &[f64],
    title: &str,
    ylabel: &str,
    fast_dt: f64,
) -> Result<(), String> {
    let shown: Vec<&Point> = points
        .iter()
        .filter(|p| p.cost.is_finite() && p.cost > 0.0 && p.error.is_finite())
        .collect();
    if shown.is_empty() {
        return Ok(());
    }
    let mut sems: Vec<f64> = shown
        .iter()
        .map(|p| p.sem)
        .filter(|s| s.is_finite() && *s > 0.0)
        .collect();
    sems.sort_by(f64::total_cmp);
    let floor = 2.0 * sems.get(sems.len() / 2).copied().unwrap_or(0.0);
    let (xmin, xmax) = shown.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.cost), b.max(p.cost))
    });
    // Headroom above the data for the legend.
    let ymax = shown
        .iter()
        .map(|p| p.error.abs() + p.sem)
        .fold(floor, f64::max)
        * 15.0;
    let ymin = shown
        .iter()
        .map(|p| p.error.abs())
        .filter(|e| *e > 0.0)
        .fold(floor.max(f64::MIN_POSITIVE), f64::min)
        / 5.0;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(
            (xmin / 1.5..xmax * 1.5).log_scale(),
            (ymin..ymax).log_scale(),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("cost: wall seconds per simulated tau (the runs behind the error)")
        .y_desc(ylabel)
        .x_labels(6)
        .y_labels(8)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(|e| e.to_string())?;
    if floor > ymin {
        let band = Rectangle::new(
            [(xmin / 1.5, ymin), (xmax * 1.5, floor)],
            RGBColor(200, 200, 200).mix(0.4).filled(),
        );
        chart
            .draw_series(std::iter::once(band))
            .map_err(|e| e.to_string())?
            .label("noise floor (2 SEM of the difference)")
            .legend(|(x, y)| {
                Rectangle::new(
                    [(x, y - 5), (x + 20, y + 5)],
                    RGBColor(200, 200, 200).filled(),
                )
            });
    }
    let mut kinds: Vec<&str> = shown.iter().map(|p| p.integrator.as_str()).collect();
    kinds.dedup();
    for (c, kind) in kinds.iter().enumerate() {
        let color_ref: &'static RGBColor = &COLORS[c % COLORS.len()];
        let color = *color_ref;
        let mut line: Vec<&&Point> = shown.iter().filter(|p| p.integrator == *kind).collect();
        line.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        let at = |p: &Point| (p.cost, p.error.abs().max(ymin));
        chart
            .draw_series(LineSeries::new(
                line.iter().map(|p| at(p)),
                color.mix(0.5).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
        for p in &line {
            let (x, y) = at(p);
            let (lo, hi) = ((p.error.abs() - p.sem).max(ymin), p.error.abs() + p.sem);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    color.stroke_width(1),
                )))
                .map_err(|e| e.to_string())?;
            let k = dts
                .iter()
                .position(|d| (d - p.dt).abs() < 1e-12)
                .unwrap_or(0);
            chart
                .draw_series(std::iter::once(marker(k, (x, y), color_ref)))
                .map_err(|e| e.to_string())?;
            let ringed =
                (p.dt - 0.001).abs() < 1e-12 || (p.dt - fast_dt).abs() < 1e-12 && *kind == "gjf";
            if ringed {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (x, y),
                        10,
                        BLACK.stroke_width(2),
                    )))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    // How far each integrator's timestep goes before its error leaves the band: the largest dt
    // up to which every one of its points lies inside, written in the panel's lower left.
    for (c, kind) in kinds.iter().enumerate() {
        let reach = inside_band_up_to(&shown, kind, floor);
        let text = match reach {
            Some(dt) => format!("{kind}: inside the band up to dt = {dt}"),
            None => format!("{kind}: outside the band from its smallest dt"),
        };
        let style =
            TextStyle::from(("sans-serif", 13).into_font()).color(&COLORS[c % COLORS.len()]);
        let y = ymin * 1.25 * 1.9f64.powi((kinds.len() - 1 - c) as i32);
        chart
            .draw_series(std::iter::once(Text::new(text, (xmin / 1.4, y), style)))
            .map_err(|e| e.to_string())?;
    }
    // The legend: a colour per integrator, a marker per timestep (each point is one of each).
    for (c, kind) in kinds.iter().enumerate() {
        let color = COLORS[c % COLORS.len()];
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|e| e.to_string())?
            .label(*kind)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
    }
    for (k, dt) in dts.iter().enumerate() {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|e| e.to_string())?
            .label(format!("dt = {dt}"))
            .legend(move |(x, y)| marker(k, (x + 10, y), &BLACK));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The largest timestep of `kind` up to which each of its points' |error| is at most `floor`
/// (None: not even its smallest).
fn inside_band_up_to(points: &[&Point], kind: &str, floor: f64) -> Option<f64> {
    let mut mine: Vec<&&Point> = points.iter().filter(|p| p.integrator == kind).collect();
    mine.sort_by(|a, b| a.dt.total_cmp(&b.dt));
    mine.iter()
        .take_while(|p| p.error.abs() <= floor)
        .last()
        .map(|p| p.dt)
}

/// Writes the chart to `path` (SVG).
pub fn write_accuracy_chart(rows: &[AccuracyRow], path: &Path) -> io::Result<()> {
    let stable: Vec<&AccuracyRow> = rows.iter().filter(|r| r.stable).collect();
    let mut dts: Vec<f64> = stable.iter().map(|r| r.dt).collect();
    dts.sort_by(f64::total_cmp);
    dts.dedup();
    let reference = stable
        .iter()
        .filter(|r| r.integrator == "lammps")
        .min_by(|a, b| a.dt.total_cmp(&b.dt))
        .copied();
    let config: Vec<Point> = stable
        .iter()
        .filter(|r| r.config_error != 0.0)
        .map(|r| Point {
            integrator: r.integrator.clone(),
            dt: r.dt,
            cost: r.seconds_per_tau,
            error: r.config_error,
            sem: r.config_error_sem,
        })
        .collect();
    // Paired by network where the rows have it (the same networks at every point), else the
    // difference of the means (files written before pairing was recorded).
    let paired = stable
        .iter()
        .any(|r| r.peak_stress_paired_error.is_finite());
    let peak: Vec<Point> = match reference {
        Some(reference) if reference.peak_stress > 0.0 => stable
            .iter()
            .filter(|r| !std::ptr::eq(**r, reference))
            .map(|r| {
                let (error, sem) = if paired {
                    (r.peak_stress_paired_error, r.peak_stress_paired_error_sem)
                } else {
                    (
                        (r.peak_stress - reference.peak_stress) / reference.peak_stress,
                        (r.peak_stress_sem.powi(2) + reference.peak_stress_sem.powi(2)).sqrt()
                            / reference.peak_stress,
                    )
                };
                Point {
                    integrator: r.integrator.clone(),
                    dt: r.dt,
                    cost: r.seconds_per_tau,
                    error,
                    sem,
                }
            })
            .collect(),
        _ => Vec::new(),
    };
    let fast_dt = crate::scene::FAST_SCHEME.dt;
    let root = SVGBackend::new(path, (1500, 650)).into_drawing_area();
    root.fill(&WHITE)
        .map_err(|e| io::Error::other(e.to_string()))?;
    let (left, right) = root.split_horizontally(750);
    let ringed = format!("ringed: dt = 0.001 and the fast path's gjf dt = {fast_dt}");
    panel(
        &left,
        &config,
        &dts,
        &format!("spring energy at rest ({ringed})"),
        "|relative error| of the mean spring energy",
        fast_dt,
    )
    .map_err(io::Error::other)?;
    let peak_label = if paired {
        "|mean over the networks of peak / its peak at the smallest dt - 1|"
    } else {
        "|relative difference| of the mean peak stress"
    };
    panel(
        &right,
        &peak,
        &dts,
        &format!("peak stress ({ringed})"),
        peak_label,
        fast_dt,
    )
    .map_err(io::Error::other)?;
    root.present().map_err(|e| io::Error::other(e.to_string()))
}

/// Peak stress (left) and final broken fraction (right) against the scanned parameter, one line
/// per T*, with SEM bars.
pub fn write_scan_chart(
    rows: &[crate::study::accuracy::ScanRow],
    xlabel: &str,
    path: &Path,
) -> io::Result<()> {
    let root = SVGBackend::new(path, (1300, 560)).into_drawing_area();
    root.fill(&WHITE)
        .map_err(|e| io::Error::other(e.to_string()))?;
    let (left, right) = root.split_horizontally(650);
    type Pick = fn(&crate::study::accuracy::ScanRow) -> (f64, f64);
    let panels: [(&DrawingArea<SVGBackend, plotters::coord::Shift>, &str, Pick); 2] = [
        (&left, "peak stress / mu", |r| {
            (r.peak_stress, r.peak_stress_sem)
        }),
        (&right, "broken fraction at the end", |r| {
            (r.broken_fraction_final, r.broken_fraction_final_sem)
        }),
    ];
    for (area, title, pick) in panels {
        scan_panel(area, rows, title, xlabel, pick).map_err(io::Error::other)?;
    }
    root.present().map_err(|e| io::Error::other(e.to_string()))
}

fn scan_panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    rows: &[crate::study::accuracy::ScanRow],
    title: &str,
    xlabel: &str,
    pick: fn(&crate::study::accuracy::ScanRow) -> (f64, f64),
) -> Result<(), String> {
    let good: Vec<&crate::study::accuracy::ScanRow> = rows
        .iter()
        .filter(|r| r.runs > 0 && r.value > 0.0 && pick(r).0.is_finite())
        .collect();
    if good.is_empty() {
        return Ok(());
    }
    let (xmin, xmax) = good.iter().fold((f64::MAX, f64::MIN), |(a, b), r| {
        (a.min(r.value), b.max(r.value))
    });
    let ymax = good
        .iter()
        .map(|r| pick(r).0 + pick(r).1)
        .fold(0.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((xmin / 1.5..xmax * 1.5).log_scale(), 0.0..ymax * 1.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(title)
        .draw()
        .map_err(|e| e.to_string())?;
    let mut tstars: Vec<f64> = good.iter().map(|r| r.tstar).collect();
    tstars.sort_by(f64::total_cmp);
    tstars.dedup();
    for (c, &t) in tstars.iter().enumerate() {
        let color = COLORS[c % COLORS.len()];
        let mut line: Vec<(f64, f64, f64)> = good
            .iter()
            .filter(|r| r.tstar == t)
            .map(|r| (r.value, pick(r).0, pick(r).1))
            .collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(
                line.iter().map(|p| (p.0, p.1)),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(format!("T* = {t:e}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        for &(x, y, e) in &line {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, y - e), (x, y + e)],
                    color.stroke_width(1),
                )))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Circle::new((x, y), 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(integrator: &str, dt: f64, error: f64, peak: f64) -> AccuracyRow {
        AccuracyRow {
            integrator: integrator.into(),
            dt,
            ns_per_atom_step: 6.0,
            seconds_per_tau: 1e-3 / dt,
            temperature_error: 0.0,
            temperature_error_sem: 1e-3,
            config_error: error,
            config_error_sem: 1e-3,
            peak_stress_error: 0.0,
            peak_strain_error: 0.0,
            broken_fraction_error: 0.0,
            peak_stress: peak,
            peak_stress_sem: 1e-4,
            stable: true,
            peak_stress_paired_error: peak / 0.01 - 1.0,
            peak_stress_paired_error_sem: 2e-3,
        }
    }

    #[test]
    fn the_chart_shows_errors_with_bars_the_noise_floor_and_a_legend_of_integrators_and_timesteps()
    {
        let rows = vec![
            row("lammps", 0.001, 1e-3, 0.01),
            row("lammps", 0.01, 0.05, 0.011),
            row("gjf", 0.001, 2e-3, 0.0101),
            row("gjf", 0.01, 1.5e-3, 0.0102),
        ];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("accuracy.svg");
        write_accuracy_chart(&rows, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        for text in [
            "noise floor",
            "dt = 0.001",
            "dt = 0.01",
            "lammps",
            "gjf",
            "wall seconds per simulated tau",
            "peak stress",
            "gjf: inside the band up to dt = 0.01",
            "lammps: outside the band from its smallest dt",
        ] {
            assert!(svg.contains(text), "the chart lacks {text:?}");
        }
        // No float noise in the tick labels.
        assert!(!svg.contains("99999"), "a tick label carries float noise");
    }
}
