//! The chart kit, SVG through plotters: line charts with error bars and dashed fit lines on
//! linear or logarithmic axes (with their own ticks), legends placed where they hide no point,
//! ordered colours, and network pictures (bonds drawn between their nodes, each in its own
//! colour).

use crate::cell::Cell;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::prelude::*;
use std::io;
use std::path::Path;

pub use plotters::style::RGBColor;

/// One curve: points (x, y, error bar half-width, 0 for none).
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64, f64)>,
}

/// A line chart.
#[derive(Clone, Debug)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis (points with x <= 0 are left out).
    pub log_x: bool,
    /// Logarithmic y axis (points with y <= 0 are left out).
    pub log_y: bool,
    /// Draw markers at the points.
    pub markers: bool,
    /// The curves.
    pub series: Vec<Series>,
}

/// Colour `k` of `n` along a perceptually ordered map (viridis anchors), so that ordered
/// parameters (T*, p) read as ordered colours.
pub fn ordered_color(k: usize, n: usize) -> RGBColor {
    let t = if n <= 1 {
        0.0
    } else {
        k as f64 / (n - 1) as f64
    };
    viridis(0.9 * t)
}

/// Viridis at t in [0, 1] (linear between five anchors).
pub fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let w = t - k as f64;
    let (a, b) = (ANCHORS[k], ANCHORS[k + 1]);
    let mix = |u: f64, v: f64| (u + w * (v - u)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A tick label without binary-to-decimal noise (0.15, not 0.15000000000000002), and with
/// small and large values as the T* legends write them (1e-4, 2.5e-6).
fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() < 1e-3 || v.abs() >= 1e5 {
        return format!("{v:.1e}").replace(".0e", "e");
    }
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn to_io(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(format!("drawing a figure: {e}"))
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return if log { (1e-3, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        return (lo / 1.5, hi * 1.5);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

/// The labelled ticks of a log axis over [lo, hi]: the powers of ten, with 2 and 5 between them
/// when the axis spans three decades or less, and every digit when it spans less than one.
/// (Plotters' own start at the first power of ten inside the axis, so an axis such as a modulus
/// flat at 0.18 got no tick at all, and one from 0.002 to 0.03 none below 0.01.)
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi / lo).log10();
    let digits: &[f64] = if span < 1.0 {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    } else if span <= 3.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    log_points(lo, hi, digits)
}

/// The grid lines of a log axis: every digit of every decade.
fn log_grid(lo: f64, hi: f64) -> Vec<f64> {
    log_points(lo, hi, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
}

fn log_points(lo: f64, hi: f64, digits: &[f64]) -> Vec<f64> {
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    // Written as digit "e" decade and parsed, so that 3e-3 is the double nearest 0.003.
    (first..=last)
        .flat_map(|d| {
            digits
                .iter()
                .map(move |m| format!("{m}e{d}").parse::<f64>().expect("a number"))
        })
        .filter(|v| *v >= lo && *v <= hi)
        .collect()
}

/// A log axis over [lo, hi] with the ticks of [`log_ticks`] and the grid of [`log_grid`].
fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    (lo..hi)
        .log_scale()
        .with_key_points(log_ticks(lo, hi))
        .with_light_points(log_grid(lo, hi))
}

/// The size in pixels of a line chart's plot (a legend beside it widens the picture).
const CHART_SIZE: (u32, u32) = (820, 560);

/// The width in pixels of a legend's colour swatch with its gap.
const LEGEND_SWATCH: u32 = 34;

/// Where a chart's legend is drawn.
#[derive(Clone, Debug)]
enum LegendPlace {
    /// In this corner of the plot, which holds no data point.
    Inside(SeriesLabelPosition),
    /// Right of the plot: every corner holds data.
    Beside,
}

impl LineChart {
    /// Writes the chart to the SVG file `path`.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        self.write_with_fits(path, &[])
    }

    /// Writes the chart with fitted curves: `fits[k]` (x, y), if not empty, is drawn dashed in
    /// the colour of series k, without markers or a legend entry of its own.
    pub fn write_with_fits(&self, path: &Path, fits: &[Vec<(f64, f64)>]) -> io::Result<()> {
        let (log_x, log_y) = (self.log_x, self.log_y);
        let keep = move |x: f64, y: f64| {
            (!log_x || x > 0.0) && (!log_y || y > 0.0) && x.is_finite() && y.is_finite()
        };
        let (x0, x1) = range(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0)),
            log_x,
        );
        let bars = self.series.iter().flat_map(|s| {
            s.points
                .iter()
                .filter(|p| keep(p.0, p.1))
                .flat_map(|p| [p.1 - p.2, p.1 + p.2])
        });
        let (y0, y1) = range(bars, log_y);
        let place = self.legend_place(keep, (x0, x1), (y0, y1));
        let beside = match place {
            LegendPlace::Beside => self.legend_width(),
            LegendPlace::Inside(_) => 0,
        };
        let root = SVGBackend::new(path, (CHART_SIZE.0 + beside, CHART_SIZE.1)).into_drawing_area();
        root.fill(&WHITE).map_err(to_io)?;
        let (plot, legend_area) = root.split_horizontally(CHART_SIZE.0);
        let mut builder = ChartBuilder::on(&plot);
        builder
            .caption(&self.title, ("sans-serif", 22))
            .margin(18)
            .x_label_area_size(50)
            .y_label_area_size(85);
        // A log x axis reads in powers of ten (1e-8 ... 1e-2) unless all of it is plain (friction 1 ... 100).
        let x_plain = x0 >= 1e-3 && x1 < 1e5;
        let sci = move |v: &f64| {
            if x_plain {
                tick_label(*v)
            } else {
                format!("{v:.0e}")
            }
        };
        macro_rules! finish {
            ($chart:expr, $x_fmt:expr, $y_fmt:expr) => {{
                let mut chart = $chart.map_err(to_io)?;
                chart
                    .configure_mesh()
                    .x_desc(&self.x_label)
                    .y_desc(&self.y_label)
                    .x_label_formatter($x_fmt)
                    .y_label_formatter($y_fmt)
                    .label_style(("sans-serif", 15))
                    .draw()
                    .map_err(to_io)?;
                self.draw_series(&mut chart, keep, fits, place.clone())?;
            }};
        }
        let plain = |v: &f64| tick_label(*v);
        match (log_x, log_y) {
            (true, true) => finish!(
                builder.build_cartesian_2d(log_axis(x0, x1), log_axis(y0, y1)),
                &sci,
                &plain
            ),
            (true, false) => finish!(
                builder.build_cartesian_2d(log_axis(x0, x1), y0..y1),
                &sci,
                &plain
            ),
            (false, true) => finish!(
                builder.build_cartesian_2d(x0..x1, log_axis(y0, y1)),
                &plain,
                &plain
            ),
            (false, false) => finish!(builder.build_cartesian_2d(x0..x1, y0..y1), &plain, &plain),
        }
        if let LegendPlace::Beside = place {
            self.draw_legend_beside(&legend_area)?;
        }
        root.present().map_err(to_io)
    }

    /// Where the legend goes: the corner of the plot that holds no data point (upper right
    /// first; a rising curve on log axes fills the upper right), or beside the plot when every
    /// corner holds some, so that it never hides a point.
    fn legend_place(
        &self,
        keep: impl Fn(f64, f64) -> bool,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
    ) -> LegendPlace {
        let fraction = |v: f64, lo: f64, hi: f64, log: bool| {
            if log {
                (v / lo).ln() / (hi / lo).ln()
            } else {
                (v - lo) / (hi - lo)
            }
        };
        let spots: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| keep(p.0, p.1))
            .map(|p| {
                (
                    fraction(p.0, x0, x1, self.log_x),
                    fraction(p.1, y0, y1, self.log_y),
                )
            })
            .collect();
        let inside = |right: bool, upper: bool| {
            spots
                .iter()
                .filter(|(fx, fy)| {
                    (*fx > 0.5) == right && if upper { *fy > 0.6 } else { *fy < 0.4 }
                })
                .count()
        };
        [
            (true, true, SeriesLabelPosition::UpperRight),
            (false, true, SeriesLabelPosition::UpperLeft),
            (true, false, SeriesLabelPosition::LowerRight),
            (false, false, SeriesLabelPosition::LowerLeft),
        ]
        .into_iter()
        .find(|(right, upper, _)| inside(*right, *upper) == 0)
        .map_or(LegendPlace::Beside, |c| LegendPlace::Inside(c.2))
    }

    /// The width in pixels of a legend drawn beside the plot: its longest label at the legend's
    /// font (about 8 px a character at 14 px) after the colour swatch.
    fn legend_width(&self) -> u32 {
        let longest = self
            .series
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(0) as u32;
        LEGEND_SWATCH + 8 * longest + 24
    }

    /// The legend in its own area right of the plot, top-aligned with the plot's area.
    fn draw_legend_beside(
        &self,
        area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    ) -> io::Result<()> {
        let n = self.series.len();
        let top = 60;
        for (k, s) in self.series.iter().enumerate() {
            let (color, y) = (ordered_color(k, n), top + 22 * k as i32);
            area.draw(&PathElement::new(
                vec![(4, y), (4 + 22, y)],
                color.stroke_width(3),
            ))
            .map_err(to_io)?;
            area.draw(&Text::new(
                s.label.clone(),
                (LEGEND_SWATCH as i32, y - 8),
                ("sans-serif", 14),
            ))
            .map_err(to_io)?;
        }
        Ok(())
    }

    fn draw_series<'a, X, Y>(
        &self,
        chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
        keep: impl Fn(f64, f64) -> bool,
        fits: &[Vec<(f64, f64)>],
        place: LegendPlace,
    ) -> io::Result<()>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let n = self.series.len();
        for (k, s) in self.series.iter().enumerate() {
            let color = ordered_color(k, n);
            let pts: Vec<(f64, f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| keep(p.0, p.1))
                .collect();
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    color.stroke_width(2),
                ))
                .map_err(to_io)?
                .label(s.label.clone())
                .legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 22, py)], color.stroke_width(3))
                });
            chart
                .draw_series(
                    pts.iter()
                        .filter(|p| p.2 > 0.0 && p.2.is_finite())
                        .map(|p| {
                            PathElement::new(
                                vec![
                                    (
                                        p.0,
                                        if self.log_y {
                                            (p.1 - p.2).max(p.1 * 0.05)
                                        } else {
                                            p.1 - p.2
                                        },
                                    ),
                                    (p.0, p.1 + p.2),
                                ],
                                color.stroke_width(2),
                            )
                        }),
                )
                .map_err(to_io)?;
            if self.markers {
                chart
                    .draw_series(
                        pts.iter()
                            .map(|p| Circle::new((p.0, p.1), 4, color.filled())),
                    )
                    .map_err(to_io)?;
            }
            if let Some(fit) = fits.get(k).filter(|f| !f.is_empty()) {
                let line: Vec<(f64, f64)> =
                    fit.iter().copied().filter(|q| keep(q.0, q.1)).collect();
                chart
                    .draw_series(DashedLineSeries::new(line, 8, 5, color.stroke_width(1)))
                    .map_err(to_io)?;
            }
        }
        let LegendPlace::Inside(corner) = place else {
            return Ok(());
        };
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(to_io)
    }
}

/// A bond to draw: from node i to node j (minimum image), its colour and width in pixels.
#[derive(Clone, Copy, Debug)]
pub struct DrawnBond {
    /// Node index.
    pub i: usize,
    /// Node index.
    pub j: usize,
    /// Colour.
    pub color: RGBColor,
    /// Stroke width (pixels).
    pub width: u32,
}

/// A picture of a network in its box: each bond a segment from node i along its minimum-image
/// vector (so bonds across the periodic boundary stick out of the box edge instead of crossing
/// the picture). `legend` lines are written under the title.
pub fn network_picture(
    path: &Path,
    title: &str,
    legend: &[(String, RGBColor)],
    cell: &Cell,
    x: &[f64],
    y: &[f64],
    bonds: &[DrawnBond],
) -> io::Result<()> {
    let width = 900u32;
    let height = ((width as f64) * cell.len[1] / cell.len[0]).round() as u32 + 110;
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(to_io)?;
    let (top, body) = root.split_vertically(90);
    top.draw(&Text::new(title.to_string(), (20, 12), ("sans-serif", 22)))
        .map_err(to_io)?;
    for (k, (text, color)) in legend.iter().enumerate() {
        let x0 = 20 + 290 * k as i32;
        top.draw(&PathElement::new(
            vec![(x0, 62), (x0 + 30, 62)],
            color.stroke_width(4),
        ))
        .map_err(to_io)?;
        top.draw(&Text::new(text.clone(), (x0 + 38, 54), ("sans-serif", 16)))
            .map_err(to_io)?;
    }
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .build_cartesian_2d(
            cell.lo[0] - 0.5..cell.hi[0] + 0.5,
            cell.lo[1] - 0.5..cell.hi[1] + 0.5,
        )
        .map_err(to_io)?;
    let frame = [
        (cell.lo[0], cell.lo[1]),
        (cell.hi[0], cell.lo[1]),
        (cell.hi[0], cell.hi[1]),
        (cell.lo[0], cell.hi[1]),
        (cell.lo[0], cell.lo[1]),
    ];
    chart
        .draw_series(std::iter::once(PathElement::new(
            frame.to_vec(),
            BLACK.mix(0.4).stroke_width(1),
        )))
        .map_err(to_io)?;
    let wrap = |axis: usize, v: f64| cell.lo[axis] + (v - cell.lo[axis]).rem_euclid(cell.len[axis]);
    chart
        .draw_series(bonds.iter().map(|b| {
            let (xi, yi) = (wrap(0, x[b.i]), wrap(1, y[b.i]));
            let (dx, dy) = cell.displacement(x[b.j], y[b.j], x[b.i], y[b.i]);
            PathElement::new(
                vec![(xi, yi), (xi + dx, yi + dy)],
                b.color.stroke_width(b.width),
            )
        }))
        .map_err(to_io)?;
    root.present().map_err(to_io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_goes_to_an_empty_corner_or_beside_the_plot() {
        let chart = |points: Vec<(f64, f64, f64)>, log: bool| LineChart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: log,
            log_y: log,
            markers: true,
            series: vec![Series {
                label: "a".into(),
                points,
            }],
        };
        let keep = |_: f64, _: f64| true;
        // A rising power law on log axes fills the lower left and the upper right.
        let rising = chart(
            (0..7)
                .map(|k| (10f64.powi(k - 8), 10f64.powi(k - 8).powf(0.8), 0.0))
                .collect(),
            true,
        );
        assert!(matches!(
            rising.legend_place(keep, (1e-8 / 1.5, 1e-2 * 1.5), (1e-6 / 1.5, 0.05)),
            LegendPlace::Inside(SeriesLabelPosition::UpperLeft)
        ));
        // A falling line leaves the upper right free, the first choice.
        let falling = chart(
            (0..5).map(|k| (k as f64, 4.0 - k as f64, 0.0)).collect(),
            false,
        );
        assert!(matches!(
            falling.legend_place(keep, (-0.2, 4.2), (-0.2, 4.2)),
            LegendPlace::Inside(SeriesLabelPosition::UpperRight)
        ));
        // A point in every corner: beside the plot, which widens the picture.
        let everywhere = chart(
            vec![
                (0.0, 0.0, 0.0),
                (0.0, 4.0, 0.0),
                (4.0, 0.0, 0.0),
                (4.0, 4.0, 0.0),
            ],
            false,
        );
        assert!(matches!(
            everywhere.legend_place(keep, (-0.2, 4.2), (-0.2, 4.2)),
            LegendPlace::Beside
        ));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("beside.svg");
        everywhere.write(&path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(
            svg.contains(&format!(
                "width=\"{}\"",
                CHART_SIZE.0 + everywhere.legend_width()
            )),
            "the picture is widened by the legend"
        );
        assert!(svg.contains(">\na\n</text>"), "the legend's label is drawn");
    }

    #[test]
    fn a_log_axis_gets_ticks_however_narrow_it_is() {
        // Less than a decade, between two powers of ten (a modulus flat at 0.18).
        assert_eq!(log_ticks(0.116, 0.367), [0.2, 0.3]);
        // One to three decades: 1, 2 and 5, below the first power of ten too.
        assert_eq!(log_ticks(0.0023, 0.031), [0.005, 0.01, 0.02]);
        // More: the powers of ten only.
        assert_eq!(
            log_ticks(6e-9, 1.5e-2),
            [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]
        );
        // The grid has every digit, the ticks among them.
        let grid = log_grid(0.0023, 0.031);
        assert_eq!(
            (grid.first(), grid.last(), grid.len()),
            (Some(&0.003), Some(&0.03), 10),
            "0.003 ... 0.009, 0.01, 0.02, 0.03"
        );
        assert!(log_ticks(0.0023, 0.031).iter().all(|t| grid.contains(t)));
    }

    #[test]
    fn tick_labels_carry_no_float_noise_and_no_empty_decimals() {
        assert_eq!(tick_label(0.1 + 0.2), "0.3");
        assert_eq!(tick_label(0.001), "0.001");
        assert_eq!(tick_label(1e-4), "1e-4");
        assert_eq!(tick_label(2.5e-6), "2.5e-6");
        assert_eq!(tick_label(-3e5), "-3e5");
        assert_eq!(tick_label(0.0), "0");
    }
}
