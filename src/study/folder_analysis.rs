//! Descriptors of a run folder (native or LAMMPS), recomputed from its files: `trace.csv` and
//! `broken.csv` give peak, drops, phi(strain), phi_p, the post-peak fraction; positions, when the
//! folder has them (`dump.lammpstrj` from `--dump`, or a `descriptors.csv` sampled during the
//! run), give the kurtosis series with kappa_max / kappa_min and the non-affinity Gamma(strain).
//! An athermal reference folder gives the stress ratio sigma / sigma_ath of unbreakable runs.

use crate::forces::BondList;
use crate::network::Network;
use crate::observe::descriptors::{DescriptorRow, StrainSeries};
use crate::observe::dump::{read_frames, Frame, DUMP_FILE, EQUILIBRATE_DUMP_FILE};
use crate::observe::files::{read_broken, read_trace, write_atomic};
use crate::observe::kurtosis::kappa_extremes;
use crate::observe::trace_descriptors::{describe, Descriptors};
use crate::observe::{BrokenRow, TraceRow};
use crate::rundir::Summary;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use thiserror::Error;

/// File of the per-strain descriptor samples.
pub const DESCRIPTORS_FILE: &str = "descriptors.csv";
/// The analysis written by `springnet analyze`.
pub const ANALYSIS_FILE: &str = "analysis.json";

/// Why a folder cannot be analysed.
#[derive(Debug, Error)]
pub enum AnalyzeError {
    #[error("{0}")]
    Read(String),
    #[error(
        "{dir}: no trace rows; is this a run folder (trace.csv from springnet run or lammps)?"
    )]
    Empty { dir: String },
    #[error("{file}: atom id {id} is not in the network; pass the run's data file with --network")]
    UnknownAtom { file: String, id: u64 },
    #[error(
        "{dir}: positions are in a dump but the network is unknown (no summary.json); pass \
        --network"
    )]
    NoNetwork { dir: String },
    #[error("writing {file}: {error}")]
    Write { file: String, error: std::io::Error },
}

/// Options of the analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyzeOptions {
    /// Half-width of the strain window around the peak in which kappa_min is sought.
    pub kappa_window: f64,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions { kappa_window: 0.02 }
    }
}

/// `analysis.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Bonds at the start of the deformation.
    pub n_bonds: usize,
    /// Peak, drops, broken fractions.
    #[serde(flatten)]
    pub descriptors: Descriptors,
    /// Strain where the network stopped percolating in y (from summary.json).
    pub failure_strain: Option<f64>,
    /// Largest excess kurtosis up to and including the peak strain.
    pub kappa_max: Option<f64>,
    /// Smallest excess kurtosis within the window around the peak strain.
    pub kappa_min: Option<f64>,
    /// The window used for kappa_min (+- strain).
    pub kappa_window: f64,
    /// Samples of the kurtosis / non-affinity series.
    pub n_position_samples: usize,
    /// Where they came from: "dump", "descriptors.csv" or "none".
    pub positions_from: String,
    /// Gamma at the peak strain sample (nearest one), if sampled.
    pub gamma_at_peak: Option<f64>,
}

/// A row of `stress_ratio.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StressRatioRow {
    /// Strain.
    pub strain: f64,
    /// This run's stress.
    pub stress: f64,
    /// The athermal run's stress at the same strain (linear interpolation).
    pub stress_athermal: f64,
    /// stress / stress_athermal.
    pub ratio: f64,
}

/// The stress ratio of `rows` against the athermal trace `reference`, at the strains both cover.
pub fn stress_ratio(rows: &[TraceRow], reference: &[TraceRow]) -> Vec<StressRatioRow> {
    let Some(last) = reference.last() else {
        return Vec::new();
    };
    rows.iter()
        .filter(|r| r.strain > 0.0 && r.strain <= last.strain)
        .filter_map(|r| {
            let k = reference.partition_point(|q| q.strain < r.strain);
            let ath = if k == 0 {
                reference[0].stress
            } else {
                let (a, b) = (&reference[k - 1], &reference[k.min(reference.len() - 1)]);
                let w = if b.strain > a.strain {
                    (r.strain - a.strain) / (b.strain - a.strain)
                } else {
                    0.0
                };
                a.stress + w * (b.stress - a.stress)
            };
            (ath != 0.0).then(|| StressRatioRow {
                strain: r.strain,
                stress: r.stress,
                stress_athermal: ath,
                ratio: r.stress / ath,
            })
        })
        .collect()
}

/// Analysis of the trace and of a position series (either may be empty).
pub fn analyse(
    rows: &[TraceRow],
    n_bonds: usize,
    series: &[DescriptorRow],
    options: &AnalyzeOptions,
) -> Analysis {
    let descriptors = describe(rows, n_bonds);
    let kurtosis: Vec<(f64, f64)> = series
        .iter()
        .filter_map(|r| r.kurtosis.map(|k| (r.strain, k)))
        .collect();
    let (kappa_max, kappa_min) = match descriptors.peak_strain {
        Some(peak) => kappa_extremes(&kurtosis, peak, options.kappa_window),
        None => (None, None),
    };
    let gamma_at_peak = descriptors.peak_strain.and_then(|peak| {
        series
            .iter()
            .filter(|r| r.gamma.is_some())
            .min_by(|a, b| (a.strain - peak).abs().total_cmp(&(b.strain - peak).abs()))
            .and_then(|r| r.gamma)
    });
    Analysis {
        n_bonds,
        descriptors,
        failure_strain: None,
        kappa_max,
        kappa_min,
        kappa_window: options.kappa_window,
        n_position_samples: series.len(),
        positions_from: "none".into(),
        gamma_at_peak,
    }
}

/// The position series from dump frames: equilibration frames give the rest average, each
/// deformation frame a sample with the bonds intact at its step (the network's bonds less those
/// in `broken` up to that step).
pub fn series_from_frames(
    network: &Network,
    rest: &[Frame],
    deform: &[Frame],
    broken: &[BrokenRow],
    file: &str,
) -> Result<Vec<DescriptorRow>, AnalyzeError> {
    let index: HashMap<u64, usize> = network
        .tags
        .iter()
        .enumerate()
        .map(|(k, &t)| (t, k))
        .collect();
    let order = |f: &Frame| -> Result<(Vec<f64>, Vec<f64>), AnalyzeError> {
        let (mut x, mut y) = (network.x.clone(), network.y.clone());
        for (k, id) in f.ids.iter().enumerate() {
            let &a = index.get(id).ok_or(AnalyzeError::UnknownAtom {
                file: file.into(),
                id: *id,
            })?;
            x[a] = f.x[k];
            y[a] = f.y[k];
        }
        Ok((x, y))
    };
    let mut series = StrainSeries::new();
    for f in rest {
        let (x, y) = order(f)?;
        series.rest_frame(&f.cell, &x, &y);
    }
    let Some(ly0) = deform.first().map(|f| f.cell.len[1]) else {
        return Ok(Vec::new());
    };
    let mut broken_sorted: Vec<&BrokenRow> = broken.iter().collect();
    broken_sorted.sort_by_key(|b| b.step);
    let mut gone = HashSet::new();
    let mut next = 0;
    for f in deform {
        while next < broken_sorted.len() && broken_sorted[next].step <= f.step as i64 {
            gone.insert(broken_sorted[next].bond);
            next += 1;
        }
        let intact: Vec<_> = network
            .bonds
            .iter()
            .copied()
            .filter(|b| !gone.contains(&b.id))
            .collect();
        let (x, y) = order(f)?;
        series.deformed_frame(
            f.step,
            (f.cell.len[1] - ly0) / ly0,
            &f.cell,
            &x,
            &y,
            &BondList::from_bonds(&intact),
        );
    }
    Ok(series.rows)
}

/// Writes rows as CSV atomically.
pub fn write_csv_atomic<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), AnalyzeError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)
            .map_err(|e| AnalyzeError::Read(e.to_string()))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| AnalyzeError::Read(e.to_string()))?;
    write_atomic(path, &bytes).map_err(|error| AnalyzeError::Write {
        file: path.display().to_string(),
        error,
    })
}

fn read_csv<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, AnalyzeError> {
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| AnalyzeError::Read(format!("{}: {e}", path.display())))?;
    r.deserialize()
        .collect::<Result<Vec<T>, _>>()
        .map_err(|e| AnalyzeError::Read(format!("{}: {e}", path.display())))
}

/// Analyses the run folder `dir`; `network` overrides the network rebuilt from summary.json's
/// scene (needed for runs on a data file). Writes `analysis.json`, `descriptors.csv` when
/// positions were found, and `stress_ratio.csv` with an athermal reference.
pub fn analyze_folder(
    dir: &Path,
    network: Option<&Network>,
    athermal: Option<&Path>,
    options: &AnalyzeOptions,
) -> Result<Analysis, AnalyzeError> {
    let rows = read_trace(&dir.join("trace.csv")).map_err(AnalyzeError::Read)?;
    if rows.is_empty() {
        return Err(AnalyzeError::Empty {
            dir: dir.display().to_string(),
        });
    }
    let broken = if dir.join("broken.csv").exists() {
        read_broken(&dir.join("broken.csv")).map_err(AnalyzeError::Read)?
    } else {
        Vec::new()
    };
    let summary = Summary::read(dir).ok();
    let n_bonds = summary
        .as_ref()
        .map(|s| s.n_bonds)
        .unwrap_or((rows[0].bonds + rows[0].broken) as usize);
    let dump = dir.join(DUMP_FILE);
    let (series, from) = if dump.exists() {
        let rebuilt;
        let network = match (network, &summary) {
            (Some(n), _) => n,
            (None, Some(s)) => {
                let data = dir.join(crate::rundir::NETWORK_DATA_FILE);
                rebuilt = if data.exists() {
                    crate::lammps::data::read_data_file(&data)
                        .map(|file| file.network)
                        .map_err(|e| AnalyzeError::Read(e.to_string()))?
                } else {
                    Network::triangular(s.scene.size, s.scene.p, s.scene.seed)
                        .map_err(|e| AnalyzeError::Read(e.to_string()))?
                };
                &rebuilt
            }
            (None, None) => {
                return Err(AnalyzeError::NoNetwork {
                    dir: dir.display().to_string(),
                })
            }
        };
        let rest_path = dir.join(EQUILIBRATE_DUMP_FILE);
        let rest = if rest_path.exists() {
            read_frames(&rest_path).map_err(AnalyzeError::Read)?
        } else {
            Vec::new()
        };
        let deform = read_frames(&dump).map_err(AnalyzeError::Read)?;
        let series = series_from_frames(
            network,
            &rest,
            &deform,
            &broken,
            &dump.display().to_string(),
        )?;
        write_csv_atomic(&dir.join(DESCRIPTORS_FILE), &series)?;
        (series, "dump")
    } else if dir.join(DESCRIPTORS_FILE).exists() {
        (read_csv(&dir.join(DESCRIPTORS_FILE))?, DESCRIPTORS_FILE)
    } else {
        (Vec::new(), "none")
    };
    let mut analysis = analyse(&rows, n_bonds, &series, options);
    analysis.positions_from = from.into();
    analysis.failure_strain = summary.and_then(|s| s.failure_strain);
    if let Some(reference) = athermal {
        let reference = read_trace(&reference.join("trace.csv")).map_err(AnalyzeError::Read)?;
        write_csv_atomic(
            &dir.join("stress_ratio.csv"),
            &stress_ratio(&rows, &reference),
        )?;
    }
    let text = serde_json::to_string_pretty(&analysis).expect("analysis serialises") + "\n";
    let path = dir.join(ANALYSIS_FILE);
    write_atomic(&path, text.as_bytes()).map_err(|error| AnalyzeError::Write {
        file: path.display().to_string(),
        error,
    })?;
    Ok(analysis)
}
