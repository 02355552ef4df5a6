//! The figures of `springnet reproduce`, drawn from a figure's part folders (the sweeps and
//! modulus points that [`crate::study::paper`] ran): each figure's panels and the tables behind
//! them, and the note that a reduced-scale figure carries.

use super::driving::driving_panels;
use super::finished_runs::{group_by_p, read_finished_runs};
use super::linear::modulus_figures;
use super::network::network_figures;
use super::peak_ratio::{peak_ratio_panels, peaks, PeakReference};
use super::size::size_panels;
use super::sweep::{sweep_figures, PEAK_RATIO_STEM};
use super::{create_dir, At, FigureError};
use crate::rundir::{is_finished, Summary};
use crate::scene::Scheme;
use crate::study::paper::layout::Layout;
use crate::study::paper::{Figure, Part, Protocol};
use crate::study::sweep::{run_dir, write_tables, Plan, RESULTS_FILE, SUMMARY_FILE};
use std::path::{Path, PathBuf};

/// Draws the panels of `figure` from the part folders of `fig_dir` into FIGURE/figures and the
/// tables behind them into FIGURE/tables; a figure made at a reduced scale carries `note` along
/// its bottom edge. Returns the files written.
pub fn draw(
    figure: Figure,
    layout: &Layout,
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
    note: &str,
) -> Result<Vec<PathBuf>, FigureError> {
    let (figs, tables) = (fig_dir.join("figures"), fig_dir.join("tables"));
    // Drawn anew: nothing of an earlier drawing of another grid stays beside this one.
    for d in [&figs, &tables] {
        if d.exists() {
            std::fs::remove_dir_all(d).at(d)?;
        }
        create_dir(d)?;
    }
    let mut written = Vec::new();
    for (k, (part, scheme)) in parts.iter().enumerate() {
        let dir = Layout::part_dir(fig_dir, k);
        let out = if parts.len() > 1 && figure != Figure::Size {
            figs.join(format!("part{}", k + 1))
        } else {
            figs.clone()
        };
        match part.protocol {
            Protocol::Modulus => {
                // One set of panels and tables per size (figures/L64/, tables/L64/ when there
                // are several).
                for &size in &part.sizes {
                    let one = Part {
                        sizes: vec![size],
                        ..part.clone()
                    };
                    let points = layout.finished_modulus_points(&one, *scheme);
                    if points.is_empty() {
                        bail!(
                            "no finished point of L = {size} of this grid in {}",
                            layout.pool_dir(part, *scheme).display()
                        );
                    }
                    let (out, tables) = if part.sizes.len() > 1 {
                        (
                            out.join(format!("L{size}")),
                            tables.join(format!("L{size}")),
                        )
                    } else {
                        (out.clone(), tables.clone())
                    };
                    for d in [&out, &tables] {
                        create_dir(d)?;
                    }
                    written.extend(modulus_figures(
                        &points,
                        &out,
                        &tables,
                        Some(&Figure::LINEAR_PANEL_B),
                    )?);
                }
            }
            Protocol::Fracture | Protocol::Unbreakable | Protocol::Aqs => {
                write_tables(&dir, &Plan::read(&dir)?)?;
                for (name, table) in [(SUMMARY_FILE, "summary"), (RESULTS_FILE, "results")] {
                    let from = dir.join(name);
                    let to = tables.join(format!("part{}_{table}.csv", k + 1));
                    std::fs::copy(&from, &to).at(&to)?;
                }
                create_dir(&out)?;
                match figure {
                    Figure::Patterns => {
                        written.extend(pattern_pictures(&dir, &out, |_| true, None)?)
                    }
                    Figure::Heterogeneity => {
                        written.extend(sweep_figures(&dir, None, &out)?);
                        let (tstars, strain) = Figure::HETEROGENEITY_MAPS;
                        written.extend(pattern_pictures(
                            &dir,
                            &out,
                            |t| tstars.contains(&t),
                            Some(strain),
                        )?);
                    }
                    Figure::Size => {}
                    _ => {
                        // The tables behind the panels (figure 3's stress ratio) go with the others.
                        let files = sweep_figures(&dir, None, &out)?;
                        let prefix = format!("part{}_", k + 1);
                        written.extend(tables_moved(files, &tables, &prefix)?);
                    }
                }
            }
        }
    }
    written.extend(quasistatic_ratio(fig_dir, parts, &figs, &tables)?);
    if figure == Figure::Size {
        written.extend(size_panels(fig_dir, parts, &figs, &tables)?);
    }
    if figure == Figure::Driving {
        let summaries: Vec<(&Part, PathBuf)> = parts
            .iter()
            .enumerate()
            .map(|(k, (part, _))| (part, Layout::part_dir(fig_dir, k).join(SUMMARY_FILE)))
            .collect();
        written.extend(driving_panels(&summaries, &figs, &tables)?);
    }
    if !note.is_empty() {
        for f in written
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "svg"))
        {
            stamp(f, note)?;
        }
    }
    Ok(written)
}

/// Figure 4(d) against both athermal references when the figure has a quasi-static part
/// (`reproduce --protocol aqs`): for each fracture part with its AQS reference (same sizes, p,
/// lambda and networks), sigma_p / sigma_p,ath against the part's lowest T* and against AQS,
/// as `peak_stress_ratio.csv` in `tables` (both references) and a chart per reference in
/// `figs`. Nothing without a quasi-static part.
fn quasistatic_ratio(
    fig_dir: &Path,
    parts: &[(Part, Scheme)],
    figs: &Path,
    tables: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut written = Vec::new();
    let is_reference_of = |aqs: &Part, part: &Part| {
        (&aqs.sizes, &aqs.p, aqs.lambda, aqs.seeds)
            == (&part.sizes, &part.p, part.lambda, part.seeds)
    };
    for (k, (aqs, _)) in parts
        .iter()
        .enumerate()
        .filter(|(_, (p, _))| p.protocol == Protocol::Aqs)
    {
        // The fracture parts it is the reference of (one, unless a scheme split the T*).
        let mut runs = Vec::new();
        let mut size = None;
        for (j, _) in parts
            .iter()
            .enumerate()
            .filter(|(_, (p, _))| p.protocol == Protocol::Fracture && is_reference_of(aqs, p))
        {
            let (these, l, _) = read_finished_runs(&Layout::part_dir(fig_dir, j), size)?;
            runs.extend(these);
            size = Some(l);
        }
        let Some(size) = size else {
            continue;
        };
        let (quasistatic, _, _) = read_finished_runs(&Layout::part_dir(fig_dir, k), Some(size))?;
        let by_p = group_by_p(&runs);
        let lowest = PeakReference {
            file_suffix: "lowest_tstar".into(),
            ..PeakReference::lowest_tstar(&by_p)
        };
        let aqs_peaks = group_by_p(&quasistatic)
            .iter()
            .map(|(p, t_groups)| (*p, t_groups.iter().flat_map(|(_, g)| peaks(g)).collect()))
            .collect();
        let reference = PeakReference {
            name: "AQS (quasi-static, T* = 0)".into(),
            file_suffix: "aqs".into(),
            peaks: aqs_peaks,
        };
        let files = peak_ratio_panels(&by_p, &[lowest, reference], size, figs, PEAK_RATIO_STEM)?;
        written.extend(tables_moved(files, tables, "")?);
    }
    Ok(written)
}

/// `files` with every CSV among them moved into `tables`, its name prefixed with `prefix`.
fn tables_moved(
    files: Vec<PathBuf>,
    tables: &Path,
    prefix: &str,
) -> Result<Vec<PathBuf>, FigureError> {
    files
        .into_iter()
        .map(|f| {
            if f.extension().is_none_or(|e| e != "csv") {
                return Ok(f);
            }
            let name = f.file_name().expect("a file").to_string_lossy();
            let to = tables.join(format!("{prefix}{name}"));
            std::fs::rename(&f, &to).at(&to)?;
            Ok(to)
        })
        .collect()
}

/// The network pictures of the first network of every (p, T*) of the part whose T* `pick`s:
/// broken bonds, and bond extension (map and histogram) at `at_strain` (default: the peak).
/// Figure 6 takes every T* at the peak; figure 8(a-d) two T* at 10 % strain.
fn pattern_pictures(
    dir: &Path,
    out: &Path,
    pick: impl Fn(f64) -> bool,
    at_strain: Option<f64>,
) -> Result<Vec<PathBuf>, FigureError> {
    let plan = Plan::read(dir)?;
    let mut written = Vec::new();
    for run in plan
        .runs
        .iter()
        .filter(|r| r.scene.seed == 1 && pick(r.scene.tstar))
    {
        let run_dir = run_dir(dir, run);
        if is_finished(&run_dir) {
            let o = out.join(&run.name);
            create_dir(&o)?;
            // A network that failed before the strain asked for is drawn at its peak (the
            // picture's title gives the strain).
            let failed_before = |s: f64| {
                Summary::read(&run_dir)
                    .ok()
                    .and_then(|m| m.failure_strain)
                    .is_some_and(|f| f < s)
            };
            let strain = at_strain.filter(|&s| !failed_before(s));
            written.extend(network_figures(&run_dir, strain, &o)?);
        }
    }
    Ok(written)
}

/// Writes `note` on an SVG figure, one clause ("; "-separated) per line along its bottom edge.
pub fn stamp(path: &Path, note: &str) -> Result<(), FigureError> {
    let svg = std::fs::read_to_string(path).at(path)?;
    let Some(end) = svg.rfind("</svg>") else {
        return Ok(());
    };
    let height: f64 = svg
        .split_once("height=\"")
        .and_then(|(_, rest)| rest.split('"').next())
        .and_then(|h| h.trim_end_matches("px").parse().ok())
        .unwrap_or(600.0);
    let lines: Vec<&str> = note.split("; ").collect();
    let mut text = String::new();
    for (k, line) in lines.iter().enumerate() {
        let escaped = line
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let y = height - 4.0 - 11.0 * (lines.len() - 1 - k) as f64;
        text += &format!(
            "<text x=\"6\" y=\"{y}\" font-family=\"sans-serif\" font-size=\"10\" \
            fill=\"#b00000\">{escaped}</text>\n"
        );
    }
    let stamped = format!("{}{}{}", &svg[..end], text, &svg[end..]);
    crate::observe::files::write_atomic(path, stamped.as_bytes()).at(path)
}
