//! One run's network pictures: its broken bonds on the rest network (coloured before and after
//! the peak: figure 6), its bonds coloured by extension at one strain and the histogram of
//! those extensions (figure 8(a-d)).

use super::chart::{network_picture, viridis, DrawnBond, LineChart, RGBColor, Series};
use super::{At, FigureError};
use crate::cell::Cell;
use crate::forces::BondList;
use crate::network::Network;
use crate::observe::files::read_broken;
use crate::observe::kurtosis::bond_lengths;
use crate::protocol::bond_types::BondTypes;
use crate::protocol::fracture;
use crate::protocol::phase::Phase;
use crate::protocol::sink::{MemorySink, Snapshot};
use crate::protocol::tap::{SnapshotObserver, Tap};
use crate::rundir::Summary;
use crate::scene::RunConfig;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The state at one step of a replay: strain, box, positions and intact bonds.
type Frame = (f64, Cell, Vec<f64>, Vec<f64>, BondList);

/// Captures the state at one deformation step; the replay then ends (it has what it needs).
struct Capture {
    step: u64,
    state: Option<Frame>,
}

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
        Ok(())
    }
    fn done(&self) -> bool {
        self.state.is_some()
    }
}

/// The network a run folder ran and the scene that runs it again: its `network.data` when it
/// has one (a `--network` run's copy of the file, or a deck's, whose `scene.json` numbers the
/// bond types as its data file does), else the generated lattice of its scene.
fn network_of_folder(dir: &Path, summary: &Summary) -> Result<(Network, RunConfig), FigureError> {
    let data = dir.join(crate::rundir::NETWORK_DATA_FILE);
    let deck_scene = dir.join(crate::lammps::deck::SCENE_FILE);
    let cfg = if data.exists() && deck_scene.exists() {
        crate::lammps::deck::read_scene(&deck_scene)
            .map_err(|e| FigureError::Data(format!("{}: {e}", deck_scene.display())))?
    } else {
        summary.scene.clone()
    };
    if data.exists() {
        let network = crate::lammps::data::read_data_file(&data)
            .map(|file| file.network)
            .map_err(|e| FigureError::Data(e.to_string()))?;
        return Ok((network, cfg));
    }
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed)?;
    Ok((network, cfg))
}

/// The pictures of the run folder `dir` into `out`: its broken bonds on the rest network,
/// coloured before / after the peak, and its bonds coloured by extension at `at_strain` (the
/// run is replayed to that strain: the same scene and seeds give the same trajectory; default
/// the peak strain) with the histogram of those extensions.
pub fn network_figures(
    dir: &Path,
    at_strain: Option<f64>,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let summary = Summary::read(dir)
        .map_err(|e| FigureError::Data(format!("{e} (the pictures need the run's scene)")))?;
    let (network, cfg) = network_of_folder(dir, &summary)?;
    let cfg = &cfg;
    let what = match &summary.network {
        Some(note) => note.path.clone(),
        None => format!("L = {}, p = {}", cfg.size, cfg.p),
    };
    let broken = read_broken(&dir.join("broken.csv")).map_err(FigureError::Data)?;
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
            "Broken bonds on the rest network ({what}, T* = {:e}, seed {})",
            cfg.tstar, cfg.seed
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
    )
    .at(&first)?;

    // Replay the run to the requested strain (a trace-row step) and colour by extension.
    let target = at_strain.unwrap_or(summary.descriptors.peak_strain.unwrap_or(0.1));
    let step = ((target / (cfg.strain_rate * cfg.dt) / cfg.thermo as f64).round() as u64
        * cfg.thermo)
        .min(cfg.deform_steps);
    let mut memory = MemorySink::default();
    let mut tap = Tap::new(&mut memory, Capture { step, state: None });
    fracture::run(cfg, &network, &mut tap)?;
    let Some((strain, cell, x, y, intact)) = tap.observer.state.take() else {
        bail!("the run ended before strain {target}");
    };
    // Each bond's extension (l - r0) / lambda by its own type (lambda 0.03 when nothing breaks).
    let types = BondTypes::of(cfg, &network).map_err(|e| FigureError::Data(e.to_string()))?;
    let lengths = bond_lengths(&cell, &x, &y, &intact);
    let extensions: Vec<f64> = (0..intact.len())
        .map(|k| {
            let t = &types.types[intact.kind[k] as usize];
            let r0 = t.spring.rest_length;
            let lambda = t
                .file_types
                .first()
                .and_then(|&f| cfg.break_stretch_of(f))
                .unwrap_or(0.03);
            (lengths[k] - r0) / lambda
        })
        .collect();
    let (lo, hi) = (-0.5, 1.0);
    let drawn: Vec<DrawnBond> = (0..intact.len())
        .map(|k| DrawnBond {
            i: intact.i[k] as usize,
            j: intact.j[k] as usize,
            color: viridis((extensions[k] - lo) / (hi - lo)),
            width: 2,
        })
        .collect();
    let second = out.join("network_extension.svg");
    network_picture(
        &second,
        &format!(
            "Bond extension (l - r0) / lambda at strain {strain:.3} ({what}, T* = {:e})",
            cfg.tstar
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
    )
    .at(&second)?;
    let (table, chart) = extension_histogram(&extensions, strain, cfg, &what, out)?;
    Ok(vec![first, second, table, chart])
}

/// Bins of the extension histogram: (l - r0) / lambda from -1 to 1.5 (values outside go to the
/// end bins; a bond can sit beyond 1 between two rupture checks).
const EXTENSION_BINS: (f64, f64, usize) = (-1.0, 1.5, 50);

/// The distribution of bond extension (l - r0) / lambda over the intact bonds, as
/// `extension_histogram.csv` (bin centre, count, probability density) and its chart (the
/// histograms of the paper's figure 8(b, d)).
fn extension_histogram(
    extensions: &[f64],
    strain: f64,
    cfg: &RunConfig,
    what: &str,
    out: &Path,
) -> Result<(PathBuf, PathBuf), FigureError> {
    let (lo, hi, n) = EXTENSION_BINS;
    let width = (hi - lo) / n as f64;
    let mut counts = vec![0u64; n];
    for &e in extensions {
        counts[(((e - lo) / width).floor().max(0.0) as usize).min(n - 1)] += 1;
    }
    let total = extensions.len().max(1) as f64;
    let centre = |k: usize| lo + (k as f64 + 0.5) * width;
    let table = out.join("extension_histogram.csv");
    let mut w = csv::Writer::from_path(&table).at(&table)?;
    w.write_record(["extension", "count", "density"])
        .at(&table)?;
    for (k, &c) in counts.iter().enumerate() {
        w.write_record([
            format!("{:.4}", centre(k)),
            c.to_string(),
            format!("{:.6}", c as f64 / total / width),
        ])
        .at(&table)?;
    }
    w.flush().at(&table)?;
    let chart = LineChart {
        title: format!(
            "Bond extension at strain {strain:.3} ({what}, T* = {:e}, {} intact bonds)",
            cfg.tstar,
            extensions.len()
        ),
        x_label: "(l - r0) / lambda".into(),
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
    chart.write(&path).at(&path)?;
    Ok((table, path))
}
