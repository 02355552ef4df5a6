//! Where the protocol fails: the peak stress and broken fraction as the rupture-check interval
//! (`break-every`) or the strain rate (`erate`) grows, over a list of T*.

use crate::compare::stats::mean_sem;
use crate::network::Network;
use crate::observe::trace_descriptors::describe;
use crate::protocol::fracture::run;
use crate::protocol::sink::MemorySink;
use crate::scene::RunConfig;
use rayon::prelude::*;
use serde::Serialize;

/// A parameter the protocol's validity depends on, scanned in [`run_scan`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ScanParameter {
    /// Steps between rupture checks (LAMMPS's bond/break Nevery; the paper: 100).
    BreakEvery,
    /// Engineering strain rate (1/tau; the paper: 0.001).
    Erate,
}

/// One point of a scan: the ensemble at one parameter value and one temperature.
#[derive(Clone, Debug, Serialize)]
pub struct ScanRow {
    pub parameter: ScanParameter,
    pub value: f64,
    pub tstar: f64,
    pub peak_stress: f64,
    pub peak_stress_sem: f64,
    pub peak_strain: f64,
    pub peak_strain_sem: f64,
    pub broken_fraction_final: f64,
    pub broken_fraction_final_sem: f64,
    pub runs: usize,
}

/// Fracture runs of `base` for every (value, T*) pair over `seeds` networks (all cores).
pub fn run_scan(
    base: &RunConfig,
    parameter: ScanParameter,
    values: &[f64],
    tstars: &[f64],
    seeds: u64,
) -> Vec<ScanRow> {
    let mut tasks = Vec::new();
    for &value in values {
        for &tstar in tstars {
            for k in 0..seeds {
                tasks.push((value, tstar, base.seed + k));
            }
        }
    }
    let results: Vec<Option<(f64, f64, f64)>> = tasks
        .par_iter()
        .map(|&(value, tstar, seed)| {
            let mut cfg = base.clone();
            cfg.tstar = tstar;
            cfg.seed = seed;
            cfg.noise_seed = crate::scene::derived_noise_seed(seed);
            cfg.until_failure = false;
            match parameter {
                ScanParameter::BreakEvery => cfg.break_every = value.round().max(1.0) as u64,
                ScanParameter::Erate => {
                    cfg.strain_rate = value;
                    cfg.deform_steps = (cfg.max_strain / (value * cfg.dt)).round() as u64;
                    cfg.thermo =
                        ((base.thermo as f64 * base.strain_rate / value).round() as u64).max(1);
                }
            }
            let network = Network::triangular(cfg.size, cfg.p, seed).ok()?;
            let mut sink = MemorySink::default();
            let outcome = run(&cfg, &network, &mut sink).ok()?;
            let d = describe(&sink.rows, outcome.n_bonds);
            Some((d.peak_stress?, d.peak_strain?, d.broken_fraction_final?))
        })
        .collect();
    let mut rows = Vec::new();
    for &value in values {
        for &tstar in tstars {
            let mine: Vec<(f64, f64, f64)> = tasks
                .iter()
                .zip(&results)
                .filter(|((v, t, _), _)| *v == value && *t == tstar)
                .filter_map(|(_, r)| *r)
                .collect();
            let col =
                |f: fn(&(f64, f64, f64)) -> f64| mean_sem(&mine.iter().map(f).collect::<Vec<_>>());
            let (peak, strain, broken) = (col(|r| r.0), col(|r| r.1), col(|r| r.2));
            rows.push(ScanRow {
                parameter,
                value,
                tstar,
                peak_stress: peak.mean,
                peak_stress_sem: peak.sem,
                peak_strain: strain.mean,
                peak_strain_sem: strain.sem,
                broken_fraction_final: broken.mean,
                broken_fraction_final_sem: broken.sem,
                runs: mine.len(),
            });
        }
    }
    rows
}
