//! Figure 2's panels and tables from `springnet modulus` points (one folder per (L, p, T*)):
//! (a) E against p per T*, (b) E against T* per p with the power-law fits, (c) the critical
//! rescaling, (d) Gamma_mech against p per T*, and the supplement's dr_fluc against p. The
//! numbers come from [`crate::study::elasticity`].

use super::chart::{LineChart, Series};
use super::{label_tstar, At, FigureError};
use crate::study::elasticity::{
    fit_points, local_exponents, CriticalScaling, LocalExponent, ModulusRow, PowerLaw,
};
use std::path::{Path, PathBuf};

/// Table of every point.
pub const POINTS_TABLE: &str = "modulus.csv";
/// The power law E ~ T*^alpha of each p.
pub const POWER_LAW_TABLE: &str = "modulus_power_law.csv";
/// d ln E / d ln T* between neighbouring T*.
pub const LOCAL_EXPONENT_TABLE: &str = "modulus_local_exponent.csv";

/// The distinct values of `key` over `points`, sorted.
fn distinct(points: &[ModulusRow], key: impl Fn(&ModulusRow) -> f64) -> Vec<f64> {
    let mut v: Vec<f64> = points.iter().map(key).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// One series per value of `group`, x = `x`, y and its SEM from `y`, sorted by x.
fn series_by(
    points: &[ModulusRow],
    group: impl Fn(&ModulusRow) -> f64,
    label: impl Fn(f64) -> String,
    x: impl Fn(&ModulusRow) -> f64,
    y: impl Fn(&ModulusRow) -> (f64, f64),
) -> Vec<Series> {
    distinct(points, &group)
        .into_iter()
        .map(|g| {
            let mut pts: Vec<(f64, f64, f64)> = points
                .iter()
                .filter(|q| group(q) == g)
                .map(|q| (x(q), y(q).0, y(q).1))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series {
                label: label(g),
                points: pts,
            }
        })
        .collect()
}

/// The error of alpha in the legend: the larger of the networks' (where the jackknife could
/// run) and the fit's own. The first sees the correlation of points run on the same networks,
/// the second a curve that is not one power law.
fn larger_error(networks: f64, fit: f64) -> f64 {
    if networks.is_finite() {
        networks.max(fit)
    } else {
        fit
    }
}

/// Writes `rows` under the header `columns` (written even without rows, so that an empty
/// table still reads as one).
fn write_csv<T: serde::Serialize>(
    path: &Path,
    columns: &[&str],
    rows: &[T],
) -> Result<(), FigureError> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_path(path)
        .at(path)?;
    w.write_record(columns).at(path)?;
    for r in rows {
        w.serialize(r).at(path)?;
    }
    w.flush().at(path)?;
    Ok(())
}

/// The panels of the points in `dirs` (one size, one protocol revision, each (p, T*) once)
/// into `out` and their tables into `tables`. Panel (b) draws the p of `panel_b` that the
/// points have (all p when none or no list is given); the fits and local exponents cover
/// every p.
pub fn modulus_figures(
    dirs: &[PathBuf],
    out: &Path,
    tables: &Path,
    panel_b: Option<&[f64]>,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut points = dirs
        .iter()
        .map(|d| ModulusRow::read(d))
        .collect::<Result<Vec<_>, _>>()?;
    points.sort_by(|a, b| a.p.total_cmp(&b.p).then(a.tstar.total_cmp(&b.tstar)));
    let sizes = distinct(&points, |q| q.size as f64);
    match sizes[..] {
        [] => bail!("no modulus point to draw"),
        [_] => {}
        _ => bail!(
            "modulus points of several sizes (L = {}): draw one size at a time",
            sizes
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
    let revisions = distinct(&points, |q| q.revision as f64);
    if revisions.len() > 1 {
        bail!(
            "modulus points of several protocol revisions ({}): measure the older ones again \
            (`springnet modulus --reuse` does)",
            revisions
                .iter()
                .map(|r| r.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if let Some(w) = points
        .windows(2)
        .find(|w| w[0].p == w[1].p && w[0].tstar == w[1].tstar)
    {
        bail!(
            "the point p = {}, T* = {} is given twice",
            w[0].p,
            w[0].tstar
        );
    }
    let size = sizes[0];
    let mut written = Vec::new();

    let e = |q: &ModulusRow| (q.youngs_modulus, q.youngs_modulus_sem);
    let fits: Vec<PowerLaw> = distinct(&points, |q| q.p)
        .into_iter()
        .filter_map(|p| fit_points(p, &points.iter().filter(|q| q.p == p).collect::<Vec<_>>()))
        .collect();
    let local: Vec<_> = distinct(&points, |q| q.p)
        .into_iter()
        .flat_map(|p| {
            local_exponents(
                p,
                &points
                    .iter()
                    .filter(|q| q.p == p)
                    .map(|q| (q.tstar, q.youngs_modulus, q.youngs_modulus_sem))
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    let table = tables.join(POINTS_TABLE);
    write_csv(&table, &ModulusRow::COLUMNS, &points)?;
    written.push(table);
    let table = tables.join(POWER_LAW_TABLE);
    write_csv(&table, &PowerLaw::COLUMNS, &fits)?;
    written.push(table);
    let table = tables.join(LOCAL_EXPONENT_TABLE);
    write_csv(&table, &LocalExponent::COLUMNS, &local)?;
    written.push(table);

    let mut chart = |name: &str,
                     title: String,
                     x_label: &str,
                     y_label: &str,
                     log_x: bool,
                     series: Vec<Series>,
                     fit_lines: &[Vec<(f64, f64)>]|
     -> Result<(), FigureError> {
        let path = out.join(name);
        LineChart {
            title,
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x,
            log_y: true,
            markers: true,
            series,
        }
        .write_with_fits(&path, fit_lines)
        .at(&path)?;
        written.push(path);
        Ok(())
    };
    // (a) and (d), and the supplement's dr_fluc: one curve per T* against p.
    chart(
        "modulus_vs_p.svg",
        format!("(a) Young's modulus, L = {size} (mean ± SEM; E <= 0 not shown)"),
        "p",
        "E / mu",
        false,
        series_by(&points, |q| q.tstar, label_tstar, |q| q.p, e),
        &[],
    )?;
    chart(
        "gamma_mech_vs_p.svg",
        format!("(d) Non-affinity at 1.5 % strain, L = {size}"),
        "p",
        "Gamma_mech",
        false,
        series_by(
            &points,
            |q| q.tstar,
            label_tstar,
            |q| q.p,
            |q| (q.gamma_mech, q.gamma_mech_sem),
        ),
        &[],
    )?;
    chart(
        "dr_fluc_vs_p.svg",
        format!("Thermal fluctuation size at rest, L = {size}"),
        "p",
        "dr_fluc / l0",
        false,
        series_by(
            &points,
            |q| q.tstar,
            label_tstar,
            |q| q.p,
            |q| (q.dr_fluc, q.dr_fluc_sem),
        ),
        &[],
    )?;

    // (b): E against T* with the dashed power law of each p.
    let all_p = distinct(&points, |q| q.p);
    let shown: Vec<f64> = match panel_b {
        Some(list) if all_p.iter().any(|p| list.contains(p)) => {
            all_p.iter().copied().filter(|p| list.contains(p)).collect()
        }
        _ => all_p.clone(),
    };
    let in_b: Vec<ModulusRow> = points
        .iter()
        .filter(|q| shown.contains(&q.p))
        .cloned()
        .collect();
    let fit_of = |p: f64| fits.iter().find(|f| f.p == p);
    let label = |p: f64| match fit_of(p) {
        Some(f) => format!(
            "p = {p}: alpha = {:.2} ± {:.2}, chi2/dof {:.1}; OLS {:.2}",
            f.alpha,
            larger_error(f.alpha_se_networks, f.alpha_se),
            f.reduced_chi2,
            f.alpha_equal_weights
        ),
        None => format!("p = {p}: no fit"),
    };
    let lines: Vec<Vec<(f64, f64)>> = shown
        .iter()
        .map(|&p| {
            fit_of(p).map_or(Vec::new(), |f| {
                (0..=20)
                    .map(|k| f.tstar_min * (f.tstar_max / f.tstar_min).powf(k as f64 / 20.0))
                    .map(|t| (t, f.prefactor * t.powf(f.alpha)))
                    .collect()
            })
        })
        .collect();
    chart(
        "modulus_vs_tstar.svg",
        format!("(b) E against T*, L = {size}; dashed: weighted fit E ~ T*^alpha"),
        "T*",
        "E / mu",
        true,
        series_by(&in_b, |q| q.p, label, |q| q.tstar, e),
        &lines,
    )?;

    // (c): the critical rescaling, one curve per p.
    let s = CriticalScaling::PAPER;
    let rescaled: Vec<Series> = all_p
        .iter()
        .filter(|&&p| s.dz(p).abs() > 1e-12)
        .map(|&p| Series {
            label: format!("p = {p} (dz = {:+.2})", s.dz(p)),
            points: points
                .iter()
                .filter(|q| q.p == p)
                .filter_map(|q| s.rescale(p, q.tstar, q.youngs_modulus, q.youngs_modulus_sem))
                .collect(),
        })
        .collect();
    chart(
        "modulus_rescaled.svg",
        format!(
            "(c) Rescaled as Dennison et al.: z = 6p, z_c = {}, a = {}, b = {}, L = {size}",
            s.z_c, s.a, s.b
        ),
        "T* / |z - z_c|^b",
        "E / (mu |z - z_c|^a)",
        true,
        rescaled,
        &[],
    )?;
    Ok(written)
}
