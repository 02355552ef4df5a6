//! `springnet plot`: the paper's figures as SVG. From a sweep folder: mean stress-strain
//! curves, phi and kappa_e against strain per T* (one figure per p), sigma_p, phi_p, kappa_max /
//! kappa_min against T* and sigma_p / sigma_p,ath against p; for an unbreakable sweep, instead of
//! the fracture panels, sigma / sigma_ath against strain and the transition strain (figure 3(c-f))
//! with their CSV tables. From `--modulus` folders: figure 2 ([`super::linear_figures`]). From a run folder (`--run`): the rest network with broken bonds coloured before /
//! after the peak, and bonds coloured by extension at `--at-strain` (the run is replayed to that
//! strain: same scene and seeds give the same trajectory).

use super::Failure;
use anyhow::{anyhow, Context};
use clap::Args;
use springnet::cell::Cell;
use springnet::compare::report::figures::{
    network_picture, viridis, DrawnBond, LineChart, RGBColor, Series,
};
use springnet::compare::stats::mean_sem;
use springnet::forces::BondList;
use springnet::network::Network;
use springnet::observe::descriptors::DescriptorRow;
use springnet::observe::files::{read_broken, read_trace};
use springnet::observe::kurtosis::bond_lengths;
use springnet::observe::tap::{SnapshotObserver, Tap};
use springnet::observe::TraceRow;
use springnet::protocol::fracture::{self, MemorySink, Phase, RunError, Snapshot};
use springnet::rundir::is_finished;
use springnet::rundir::Summary;
use springnet::study::folder_analysis::DESCRIPTORS_FILE;
use springnet::study::sweep::{run_dir, Plan};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Flags of `springnet plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// A sweep folder (plan.json, runs/).
    #[arg(value_name = "SWEEP")]
    pub sweep: Option<PathBuf>,
    /// Only this lattice size of the sweep [default: its first].
    #[arg(long, value_name = "L")]
    pub size: Option<usize>,
    /// Folders of `springnet modulus` runs of one size (comma-separated): figure 2's panels
    /// (E against p and T* with power-law fits, the rescaling, Gamma_mech and dr_fluc against p)
    /// and their tables (modulus.csv, modulus_power_law.csv, modulus_local_exponent.csv).
    #[arg(long, value_delimiter = ',', value_name = "DIR,...")]
    pub modulus: Vec<PathBuf>,
    /// A run folder: network pictures.
    #[arg(long, value_name = "DIR")]
    pub run: Option<PathBuf>,
    /// Strain of the bond-extension picture of --run [default: the peak strain].
    #[arg(long, value_name = "S")]
    pub at_strain: Option<f64>,
    /// Output folder for the SVG files.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print nothing.
    #[arg(long)]
    pub quiet: bool,
}

/// `springnet plot`.
pub fn main(args: PlotArgs) -> Result<(), Failure> {
    if args.sweep.is_none() && args.modulus.is_empty() && args.run.is_none() {
        return Err(Failure::input(anyhow!(
            "nothing to plot: give a sweep folder, --modulus DIRS or --run DIR"
        )));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))
        .map_err(Failure::input)?;
    let mut written = Vec::new();
    if let Some(sweep) = &args.sweep {
        written.extend(sweep_figures(sweep, args.size, &args.out).map_err(Failure::input)?);
    }
    if !args.modulus.is_empty() {
        written.extend(
            super::linear_figures::modulus_figures(&args.modulus, &args.out, &args.out, None)
                .map_err(Failure::input)?,
        );
    }
    if let Some(run) = &args.run {
        written.extend(network_figures(run, args.at_strain, &args.out).map_err(Failure::input)?);
    }
    if !args.quiet {
        for w in &written {
            println!("{}", w.display());
        }
    }
    Ok(())
}

/// One finished run of a sweep.
struct Loaded {
    p: f64,
    seed: u64,
    tstar: f64,
    summary: Summary,
    trace: Vec<TraceRow>,
    descriptors: Vec<DescriptorRow>,
    kappa: (Option<f64>, Option<f64>),
}

/// A grouping key that sorts as the value does (p and T* are >= 0): fixed point, zero-padded,
/// so that p = 0.5 comes before 0.55 in legends and colour order.
fn key(v: f64) -> String {
    format!("{v:030.18}")
}

/// The legend text of a temperature: "T* = 1e-4".
pub(super) fn label_tstar(t: f64) -> String {
    if t == 0.0 {
        "T* = 0".into()
    } else {
        format!("T* = {t:.0e}")
    }
}

/// Mean curve over runs aligned by row (same scene, same strain grid), kept where at least half
/// the runs still have rows.
fn mean_curve<T>(
    runs: &[&[T]],
    x: impl Fn(&T) -> f64,
    y: impl Fn(&T) -> Option<f64>,
) -> Vec<(f64, f64, f64)> {
    let longest = runs.iter().map(|r| r.len()).max().unwrap_or(0);
    (0..longest)
        .filter_map(|k| {
            let here: Vec<&T> = runs.iter().filter_map(|r| r.get(k)).collect();
            if 2 * here.len() < runs.len() {
                return None;
            }
            let values: Vec<f64> = here.iter().filter_map(|r| y(r)).collect();
            let m = mean_sem(&values);
            (m.n > 0).then(|| (x(here[0]), m.mean, 0.0))
        })
        .collect()
}

/// The T* groups of one p, in increasing T*.
fn sorted_t<'a>(m: &BTreeMap<String, Vec<&'a Loaded>>) -> Vec<(f64, Vec<&'a Loaded>)> {
    let mut v: Vec<(f64, Vec<&'a Loaded>)> = m.values().map(|g| (g[0].tstar, g.clone())).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

fn traces<'a>(g: &[&'a Loaded]) -> Vec<&'a [TraceRow]> {
    g.iter().map(|r| r.trace.as_slice()).collect()
}

pub(super) fn sweep_figures(
    dir: &Path,
    size: Option<usize>,
    out: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let plan = Plan::read(dir)?;
    let size = size.unwrap_or(plan.grid.sizes[0]);
    let lambda = plan.grid.lambda[0];
    let mut runs = Vec::new();
    for run in plan
        .runs
        .iter()
        .filter(|r| r.scene.size == size && r.scene.break_stretch == lambda)
    {
        let folder = run_dir(dir, run);
        if !is_finished(&folder) {
            continue;
        }
        let summary = Summary::read(&folder).map_err(|e| anyhow!(e))?;
        let trace = read_trace(&folder.join("trace.csv")).map_err(|e| anyhow!(e))?;
        let descriptors: Vec<DescriptorRow> =
            match csv::Reader::from_path(folder.join(DESCRIPTORS_FILE)) {
                Ok(mut r) => r.deserialize().collect::<Result<_, _>>()?,
                Err(_) => Vec::new(),
            };
        let analysis: Option<springnet::study::folder_analysis::Analysis> =
            std::fs::read_to_string(folder.join(springnet::study::folder_analysis::ANALYSIS_FILE))
                .ok()
                .and_then(|t| serde_json::from_str(&t).ok());
        let kappa = analysis.map_or((None, None), |a| (a.kappa_max, a.kappa_min));
        runs.push(Loaded {
            p: run.scene.p,
            seed: run.scene.seed,
            tstar: run.scene.tstar,
            summary,
            trace,
            descriptors,
            kappa,
        });
    }
    if runs.is_empty() {
        return Err(anyhow!("{}: no finished runs at L = {size}", dir.display()));
    }
    let mut by_p: BTreeMap<String, BTreeMap<String, Vec<&Loaded>>> = BTreeMap::new();
    for r in &runs {
        by_p.entry(key(r.p))
            .or_default()
            .entry(key(r.tstar))
            .or_default()
            .push(r);
    }
    let mut written = Vec::new();
    let lam = lambda.map_or("unbreakable".to_string(), |l| format!("lambda = {l}"));
    for groups in by_p.values() {
        let p = groups.values().next().expect("non-empty")[0].p;
        let t_groups = sorted_t(groups);
        let per_t = |y: &dyn Fn(&[&Loaded]) -> Vec<(f64, f64, f64)>| -> Vec<Series> {
            t_groups
                .iter()
                .map(|(t, g)| Series {
                    label: format!("{} (n = {})", label_tstar(*t), g.len()),
                    points: y(g),
                })
                .collect()
        };
        let stress = LineChart {
            title: format!("Stress-strain, L = {size}, p = {p}, {lam} (mean over seeds)"),
            x_label: "strain".into(),
            y_label: "stress sigma / mu".into(),
            log_x: false,
            log_y: false,
            markers: false,
            series: per_t(&|g| mean_curve(&traces(g), |r| r.strain, |r| Some(r.stress))),
        };
        let path = out.join(format!("stress_strain_p{p}.svg"));
        stress.write(&path)?;
        written.push(path);
        if lambda.is_some() {
            let phi = LineChart {
                title: format!("Broken fraction, L = {size}, p = {p}"),
                x_label: "strain".into(),
                y_label: "broken fraction phi".into(),
                log_x: false,
                log_y: false,
                markers: false,
                series: per_t(&|g| {
                    let bonds: Vec<f64> =
                        g.iter().map(|r| r.summary.n_bonds.max(1) as f64).collect();
                    let runs: Vec<Vec<(f64, f64)>> = g
                        .iter()
                        .zip(&bonds)
                        .map(|(r, b)| {
                            r.trace
                                .iter()
                                .map(|t| (t.strain, t.broken as f64 / b))
                                .collect()
                        })
                        .collect();
                    mean_curve(
                        &runs.iter().map(|r| r.as_slice()).collect::<Vec<_>>(),
                        |p| p.0,
                        |p| Some(p.1),
                    )
                }),
            };
            let path = out.join(format!("phi_vs_strain_p{p}.svg"));
            phi.write(&path)?;
            written.push(path);
        }
        if t_groups
            .iter()
            .any(|(_, g)| g.iter().any(|r| !r.descriptors.is_empty()))
        {
            let kappa = LineChart {
                title: format!("Excess kurtosis of bond lengths, L = {size}, p = {p}"),
                x_label: "strain".into(),
                y_label: "kappa_e".into(),
                log_x: false,
                log_y: false,
                markers: true,
                series: per_t(&|g| {
                    mean_curve(
                        &g.iter()
                            .map(|r| r.descriptors.as_slice())
                            .collect::<Vec<_>>(),
                        |d| d.strain,
                        |d| d.kurtosis,
                    )
                }),
            };
            let path = out.join(format!("kurtosis_vs_strain_p{p}.svg"));
            kappa.write(&path)?;
            written.push(path);
            let gamma = LineChart {
                title: format!("Instantaneous non-affinity, L = {size}, p = {p}"),
                x_label: "strain".into(),
                y_label: "Gamma = <(r - r_aff)^2> / strain^2".into(),
                log_x: false,
                log_y: true,
                markers: true,
                series: per_t(&|g| {
                    mean_curve(
                        &g.iter()
                            .map(|r| r.descriptors.as_slice())
                            .collect::<Vec<_>>(),
                        |d| d.strain,
                        |d| d.gamma,
                    )
                }),
            };
            let path = out.join(format!("gamma_vs_strain_p{p}.svg"));
            gamma.write(&path)?;
            written.push(path);
        }
    }
    if lambda.is_none() {
        // Unbreakable networks have no peak, no broken bonds and no fracture descriptors.
        written.extend(stress_ratio_figures(&by_p, size, out)?);
        return Ok(written);
    }
    // Descriptors against T*, one series per p.
    let stat = |f: &dyn Fn(&Loaded) -> Option<f64>| -> Vec<Series> {
        by_p.values()
            .map(|groups| {
                let p = groups.values().next().expect("non-empty")[0].p;
                let points = sorted_t(groups)
                    .iter()
                    .filter_map(|(t, g)| {
                        let m = mean_sem(&g.iter().filter_map(|r| f(r)).collect::<Vec<_>>());
                        (m.n > 0).then_some((*t, m.mean, m.sem))
                    })
                    .collect();
                Series {
                    label: format!("p = {p}"),
                    points,
                }
            })
            .collect()
    };
    let against_t =
        |name: &str, title: &str, y: &str, series: Vec<Series>| -> anyhow::Result<PathBuf> {
            let chart = LineChart {
                title: format!("{title}, L = {size} (mean ± SEM over seeds)"),
                x_label: "T*".into(),
                y_label: y.into(),
                log_x: true,
                log_y: false,
                markers: true,
                series,
            };
            let path = out.join(name);
            chart.write(&path)?;
            Ok(path)
        };
    written.push(against_t(
        "peak_stress_vs_tstar.svg",
        "Peak stress",
        "sigma_p",
        stat(&|r| r.summary.descriptors.peak_stress),
    )?);
    written.push(against_t(
        "phi_p_vs_tstar.svg",
        "Broken fraction at the peak",
        "phi_p",
        stat(&|r| r.summary.descriptors.broken_fraction_at_peak),
    )?);
    if runs.iter().any(|r| r.kappa.0.is_some()) {
        let mut series: Vec<Series> = stat(&|r| r.kappa.0)
            .into_iter()
            .map(|s| Series {
                label: format!("kappa_max, {}", s.label),
                ..s
            })
            .collect();
        series.extend(stat(&|r| r.kappa.1).into_iter().map(|s| Series {
            label: format!("kappa_min, {}", s.label),
            ..s
        }));
        written.push(against_t(
            "kappa_vs_tstar.svg",
            "Kurtosis extremes",
            "kappa_e",
            series,
        )?);
    }
    // sigma_p / sigma_p,ath against p, the athermal reference being the lowest T* of the grid.
    let lowest = runs.iter().map(|r| r.tstar).fold(f64::INFINITY, f64::min);
    let mean_peak = |p: f64, t: f64| {
        mean_sem(
            &runs
                .iter()
                .filter(|r| r.p == p && r.tstar == t)
                .filter_map(|r| r.summary.descriptors.peak_stress)
                .collect::<Vec<_>>(),
        )
        .mean
    };
    let mut temps: Vec<f64> = runs.iter().map(|r| r.tstar).collect();
    temps.sort_by(f64::total_cmp);
    temps.dedup();
    let mut ps: Vec<f64> = runs.iter().map(|r| r.p).collect();
    ps.sort_by(f64::total_cmp);
    ps.dedup();
    let ratio = LineChart {
        title: format!("Peak stress relative to T* = {lowest:e}, L = {size}"),
        x_label: "p".into(),
        y_label: "sigma_p / sigma_p,ath".into(),
        log_x: false,
        log_y: false,
        markers: true,
        series: temps
            .iter()
            .map(|&t| Series {
                label: label_tstar(t),
                points: ps
                    .iter()
                    .map(|&p| (p, mean_peak(p, t) / mean_peak(p, lowest), 0.0))
                    .collect(),
            })
            .collect(),
    };
    let path = out.join("peak_stress_ratio_vs_p.svg");
    ratio.write(&path)?;
    written.push(path);
    Ok(written)
}

/// The (seed, trace) of each network of a group.
fn seeded_traces<'a>(g: &[&'a Loaded]) -> Vec<(u64, &'a [TraceRow])> {
    g.iter().map(|r| (r.seed, r.trace.as_slice())).collect()
}

/// Figure 3(c, e, f) for unbreakable networks: sigma / sigma_ath against strain, one chart per p
/// (a series per T*) and, when the grid has several p, one per T* (a series per p); the
/// transition strain against T* (3(d)); and the tables behind them, stress_ratio.csv and
/// transition_strain.csv. sigma_ath is the p's lowest T* (springnet::study::stress_ratio).
fn stress_ratio_figures(
    by_p: &BTreeMap<String, BTreeMap<String, Vec<&Loaded>>>,
    size: usize,
    out: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    use springnet::study::stress_ratio::{
        ratio_curve, strain_grid, transition_strain, RatioPoint, TOLERANCE,
    };
    // (p, T*, reference T*, curve) for every T* above the p's lowest.
    let mut curves: Vec<(f64, f64, f64, Vec<RatioPoint>)> = Vec::new();
    for groups in by_p.values() {
        let t_groups = sorted_t(groups);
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
    let mut w = csv::Writer::from_path(&table)?;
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
    ])?;
    for (p, t, t_ref, curve) in &curves {
        for q in curve {
            w.write_record(
                [
                    p,
                    t,
                    t_ref,
                    &q.strain,
                    &(q.n as f64),
                    &q.stress,
                    &q.stress_sem,
                    &q.stress_ath,
                    &q.stress_ath_sem,
                    &q.ratio,
                    &q.ratio_sem,
                ]
                .map(|v| v.to_string()),
            )?;
        }
    }
    w.flush()?;
    written.push(table);
    let table = out.join("transition_strain.csv");
    let mut w = csv::Writer::from_path(&table)?;
    w.write_record([
        "p",
        "tstar",
        "tstar_ath",
        "tolerance",
        "transition_strain",
        "status",
    ])?;
    // (p, T*, transition strain) where the curve crossed.
    let mut transitions: Vec<(f64, f64, f64)> = Vec::new();
    for (p, t, t_ref, curve) in &curves {
        let x = transition_strain(curve);
        let status = match x {
            Some(_) => "crossed",
            None if curve.iter().all(|q| q.ratio <= 1.0 + TOLERANCE) => "athermal at every strain",
            None => "not reached",
        };
        w.write_record([
            p.to_string(),
            t.to_string(),
            t_ref.to_string(),
            TOLERANCE.to_string(),
            x.map_or(String::new(), |v| v.to_string()),
            status.to_string(),
        ])?;
        if let Some(x) = x {
            transitions.push((*p, *t, x));
        }
    }
    w.flush()?;
    written.push(table);
    let ratio_chart =
        |title: String, series: Vec<Series>, name: String| -> anyhow::Result<PathBuf> {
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
            chart.write(&path)?;
            Ok(path)
        };
    let points = |c: &[RatioPoint]| -> Vec<(f64, f64, f64)> {
        c.iter().map(|q| (q.strain, q.ratio, q.ratio_sem)).collect()
    };
    for groups in by_p.values() {
        let p = groups.values().next().expect("non-empty")[0].p;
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
        let mut temps: Vec<f64> = curves.iter().map(|c| c.1).collect();
        temps.sort_by(f64::total_cmp);
        temps.dedup();
        for t in temps {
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
        let mut series: BTreeMap<String, Series> = BTreeMap::new();
        for &(p, t, x) in &transitions {
            let (group, at, label) = if against_p {
                (t, p, label_tstar(t))
            } else {
                (p, t, format!("p = {p}"))
            };
            series
                .entry(key(group))
                .or_insert(Series {
                    label,
                    points: Vec::new(),
                })
                .points
                .push((at, x, 0.0));
        }
        if series.values().any(|s| s.points.len() > 1) {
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
                series: series.into_values().collect(),
            };
            let path = out.join(name);
            chart.write(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Captures the state at one deformation step, then stops the run (it has what it needs).
struct Capture {
    step: u64,
    state: Option<(f64, Cell, Vec<f64>, Vec<f64>, BondList)>,
}

const CAPTURED: &str = "captured the requested frame";

impl SnapshotObserver for Capture {
    fn wants(&self, phase: Phase, step: u64) -> bool {
        phase == Phase::Deform && step == self.step
    }
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        self.state = Some((
            s.strain,
            s.cell.clone(),
            s.x.to_vec(),
            s.y.to_vec(),
            s.bonds.clone(),
        ));
        Err(std::io::Error::other(CAPTURED))
    }
}

pub(super) fn network_figures(
    dir: &Path,
    at_strain: Option<f64>,
    out: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let summary =
        Summary::read(dir).map_err(|e| anyhow!("{e} (the pictures need the run's scene)"))?;
    let cfg = &summary.scene;
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed)?;
    let broken = read_broken(&dir.join("broken.csv")).map_err(|e| anyhow!(e))?;
    let peak = summary.descriptors.peak_strain.unwrap_or(f64::INFINITY);
    let when: BTreeMap<u64, f64> = broken.iter().map(|b| (b.bond, b.strain)).collect();
    let (grey, before, after) = (
        RGBColor(170, 170, 170),
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
    );
    let bonds: Vec<DrawnBond> = network
        .bonds
        .iter()
        .map(|b| {
            let (color, width) = match when.get(&b.id) {
                Some(&e) if e <= peak => (before, 3),
                Some(_) => (after, 3),
                None => (grey, 1),
            };
            DrawnBond {
                i: b.i as usize,
                j: b.j as usize,
                color,
                width,
            }
        })
        .collect();
    let mut ordered = bonds.clone();
    ordered.sort_by_key(|b| b.width); // broken bonds on top
    let n_before = broken.iter().filter(|b| b.strain <= peak).count();
    let first = out.join("network_broken.svg");
    network_picture(
        &first,
        &format!(
            "Broken bonds on the rest network (L = {}, p = {}, T* = {:e}, seed {})",
            cfg.size, cfg.p, cfg.tstar, cfg.seed
        ),
        &[
            (format!("broken up to the peak ({n_before})"), before),
            (
                format!("broken after the peak ({})", broken.len() - n_before),
                after,
            ),
            ("intact".into(), grey),
        ],
        &network.cell,
        &network.x,
        &network.y,
        &ordered,
    )?;

    // Replay the run to the requested strain (a trace-row step) and colour by extension.
    let target = at_strain.unwrap_or(summary.descriptors.peak_strain.unwrap_or(0.1));
    let step = ((target / (cfg.strain_rate * cfg.dt) / cfg.thermo as f64).round() as u64
        * cfg.thermo)
        .min(cfg.deform_steps);
    let mut memory = MemorySink::default();
    let mut tap = Tap::new(&mut memory, Capture { step, state: None });
    match fracture::run(cfg, &network, &mut tap) {
        Err(RunError::Io(e)) if e.to_string() == CAPTURED => {}
        Err(e) => return Err(e.into()),
        Ok(_) => {}
    }
    let Some((strain, cell, x, y, intact)) = tap.observer.state.take() else {
        return Err(anyhow!("the run ended before strain {target}"));
    };
    let lambda = cfg.break_stretch.unwrap_or(0.03);
    let lengths = bond_lengths(&cell, &x, &y, &intact);
    let (lo, hi) = (-0.5, 1.0);
    let drawn: Vec<DrawnBond> = (0..intact.len())
        .map(|k| DrawnBond {
            i: intact.i[k] as usize,
            j: intact.j[k] as usize,
            color: viridis(((lengths[k] - 1.0) / lambda - lo) / (hi - lo)),
            width: 2,
        })
        .collect();
    let second = out.join("network_extension.svg");
    network_picture(
        &second,
        &format!(
            "Bond extension (l - l0) / lambda at strain {strain:.3} (L = {}, p = {}, T* = {:e})",
            cfg.size, cfg.p, cfg.tstar
        ),
        &[
            ("-0.5 or less (compressed)".into(), viridis(0.0)),
            ("0.25".into(), viridis(0.5)),
            ("1: at the rupture threshold".into(), viridis(1.0)),
        ],
        &cell,
        &x,
        &y,
        &drawn,
    )?;
    let extensions: Vec<f64> = lengths.iter().map(|l| (l - 1.0) / lambda).collect();
    let (table, chart) = extension_histogram(&extensions, strain, cfg, out)?;
    Ok(vec![first, second, table, chart])
}

/// Bins of the extension histogram: (l - l0) / lambda from -1 to 1.5 (values outside go to the
/// end bins; a bond can sit beyond 1 between two rupture checks).
const EXTENSION_BINS: (f64, f64, usize) = (-1.0, 1.5, 50);

/// The distribution of bond extension (l - l0) / lambda over the intact bonds, as
/// `extension_histogram.csv` (bin centre, count, probability density) and its chart (the
/// histograms of the paper's figure 8(b, d)).
fn extension_histogram(
    extensions: &[f64],
    strain: f64,
    cfg: &springnet::scene::RunConfig,
    out: &Path,
) -> anyhow::Result<(PathBuf, PathBuf)> {
    let (lo, hi, n) = EXTENSION_BINS;
    let width = (hi - lo) / n as f64;
    let mut counts = vec![0u64; n];
    for &e in extensions {
        counts[(((e - lo) / width).floor().max(0.0) as usize).min(n - 1)] += 1;
    }
    let total = extensions.len().max(1) as f64;
    let centre = |k: usize| lo + (k as f64 + 0.5) * width;
    let table = out.join("extension_histogram.csv");
    let mut w =
        csv::Writer::from_path(&table).with_context(|| format!("writing {}", table.display()))?;
    w.write_record(["extension", "count", "density"])?;
    for (k, &c) in counts.iter().enumerate() {
        w.write_record([
            format!("{:.4}", centre(k)),
            c.to_string(),
            format!("{:.6}", c as f64 / total / width),
        ])?;
    }
    w.flush()?;
    let chart = LineChart {
        title: format!(
            "Bond extension at strain {strain:.3} (L = {}, p = {}, T* = {:e}, {} intact bonds)",
            cfg.size,
            cfg.p,
            cfg.tstar,
            extensions.len()
        ),
        x_label: "(l - l0) / lambda".into(),
        y_label: "probability density".into(),
        log_x: false,
        log_y: false,
        markers: true,
        series: vec![Series {
            label: "intact bonds".into(),
            points: counts
                .iter()
                .enumerate()
                .map(|(k, &c)| (centre(k), c as f64 / total / width, 0.0))
                .collect(),
        }],
    };
    let path = out.join("extension_histogram.svg");
    chart.write(&path)?;
    Ok((table, path))
}
