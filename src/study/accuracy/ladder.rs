//! Speed against accuracy: every integrator on a ladder of timesteps, measured for cost
//! (ns per atom-step), equilibrium error at rest (kinetic temperature against kT, mean spring
//! energy against the dt -> 0 reference), fracture error (peak stress and strain, broken
//! fraction, against the smallest-dt LAMMPS-scheme runs, in units of the ensemble SEM) and
//! stability. The runs go through the same protocol code as `springnet run`.

use super::at_timestep;
use crate::compare::stats::{mean_sem, MeanSem};
use crate::integrate::IntegratorKind;
use crate::network::Network;
use crate::observe::trace_descriptors::describe;
use crate::observe::TraceRow;
use crate::protocol::fracture::run;
use crate::protocol::outcome::RunError;
use crate::protocol::phase::Phase;
use crate::protocol::sink::{MemorySink, RunSink, Snapshot};
use crate::scene::RunConfig;
use rayon::prelude::*;
use serde::Serialize;

/// What to measure.
#[derive(Clone, Debug)]
pub struct LadderOptions {
    /// Integrators to compare.
    pub integrators: Vec<IntegratorKind>,
    /// Timesteps (tau), in increasing order.
    pub dts: Vec<f64>,
    /// Networks per point (seeds base.seed ..).
    pub seeds: u64,
    /// Simulated time of each run at rest (tau); the first fifth is discarded.
    pub rest_tau: f64,
    /// Strains at which the broken fraction is compared.
    pub broken_at: Vec<f64>,
}

/// One integrator at one timestep.
#[derive(Clone, Debug, Serialize)]
pub struct LadderPoint {
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Timestep (tau).
    pub dt: f64,
    /// Every run stayed finite and bounded.
    pub stable: bool,
    /// Wall nanoseconds per node per step (fracture runs).
    pub ns_per_atom_step: f64,
    /// Wall seconds per simulated tau (fracture runs).
    pub seconds_per_tau: f64,
    /// Mean kinetic temperature at rest / kT.
    pub temperature: MeanSem,
    /// Mean spring energy per bond at rest / (kT / 2).
    pub spring_energy: MeanSem,
    /// Peak stress (stress / mu).
    pub peak_stress: MeanSem,
    /// Each network's peak stress (stress / mu), by network seed from the first: NaN where the
    /// run gave none. The same networks at every point, so that differences pair.
    pub peak_stress_by_network: Vec<f64>,
    /// Peak strain.
    pub peak_strain: MeanSem,
    /// Broken fraction at each of `LadderOptions::broken_at`.
    pub broken_fraction: Vec<MeanSem>,
}

/// Samples temperature and spring energy during the (only) run at rest.
struct RestSampler {
    mu: f64,
    after: u64,
    every: u64,
    temperature: Vec<f64>,
    energy_per_bond: Vec<f64>,
}

impl RunSink for RestSampler {
    fn row(&mut self, _: &TraceRow) -> std::io::Result<()> {
        Ok(())
    }
    fn broken(&mut self, _: &[crate::observe::BrokenRow]) -> std::io::Result<()> {
        Ok(())
    }
    fn wants_snapshot(&self, phase: Phase, step: u64) -> bool {
        phase == Phase::Equilibrate && step > self.after && step.is_multiple_of(self.every)
    }
    fn snapshot(&mut self, s: &Snapshot) -> std::io::Result<()> {
        let n = s.x.len();
        let kinetic: f64 = s.vx.iter().zip(s.vy).map(|(a, b)| a * a + b * b).sum();
        self.temperature.push(kinetic / (2.0 * n as f64 - 2.0));
        let mut energy = 0.0;
        for (&i, &j) in s.bonds.i.iter().zip(&s.bonds.j) {
            let (i, j) = (i as usize, j as usize);
            let (dx, dy) = s.cell.displacement(s.x[i], s.y[i], s.x[j], s.y[j]);
            let stretch = (dx * dx + dy * dy).sqrt() - 1.0;
            energy += 0.5 * self.mu * stretch * stretch;
        }
        self.energy_per_bond
            .push(energy / s.bonds.len().max(1) as f64);
        Ok(())
    }
}

enum Outcome {
    Rest {
        temperature: f64,
        energy: f64,
    },
    Fracture {
        rows: Vec<TraceRow>,
        n_bonds: usize,
        ns: f64,
        seconds_per_tau: f64,
    },
    Unstable,
}

fn one_run(
    base: &RunConfig,
    kind: IntegratorKind,
    dt: f64,
    seed: u64,
    rest: bool,
    opts: &LadderOptions,
) -> Outcome {
    let Some(mut cfg) = at_timestep(base, kind, dt, seed) else {
        return Outcome::Unstable;
    };
    let network = match Network::triangular(cfg.size, cfg.p, seed) {
        Ok(n) => n,
        Err(_) => return Outcome::Unstable,
    };
    let result = if rest {
        cfg.strain_rate = 0.0;
        cfg.deform_steps = 0;
        cfg.break_stretch = None;
        cfg.equilibrate_steps = (opts.rest_tau / dt).round() as u64;
        cfg.thermo = ((0.01 / dt).round() as u64).max(1);
        let mut sampler = RestSampler {
            mu: cfg.mu,
            after: cfg.equilibrate_steps / 5,
            every: cfg.thermo,
            temperature: vec![],
            energy_per_bond: vec![],
        };
        run(&cfg, &network, &mut sampler).map(|_| {
            let t = mean_sem(&sampler.temperature).mean / cfg.kt().max(f64::MIN_POSITIVE);
            let e =
                mean_sem(&sampler.energy_per_bond).mean / (0.5 * cfg.kt()).max(f64::MIN_POSITIVE);
            Outcome::Rest {
                temperature: t,
                energy: e,
            }
        })
    } else {
        let mut sink = MemorySink::default();
        run(&cfg, &network, &mut sink).map(|o| {
            let tau = o.steps as f64 * dt;
            Outcome::Fracture {
                rows: sink.rows,
                n_bonds: o.n_bonds,
                ns: o.ns_per_atom_step(),
                seconds_per_tau: o.wall_seconds / tau.max(1e-12),
            }
        })
    };
    match result {
        Ok(o) => o,
        Err(RunError::Unstable { .. }) => Outcome::Unstable,
        Err(_) => Outcome::Unstable,
    }
}

/// Broken fraction of a trace at `strain` (the last row at or below it).
fn broken_fraction_at(rows: &[TraceRow], n_bonds: usize, strain: f64) -> f64 {
    let row = rows
        .iter()
        .take_while(|r| r.strain <= strain + 1e-12)
        .last()
        .unwrap_or(&rows[0]);
    row.broken as f64 / n_bonds.max(1) as f64
}

/// Runs the whole ladder (all cores, one run per task).
pub fn run_ladder(base: &RunConfig, opts: &LadderOptions) -> Vec<LadderPoint> {
    let mut tasks = Vec::new();
    for &kind in &opts.integrators {
        for &dt in &opts.dts {
            for k in 0..opts.seeds {
                for rest in [true, false] {
                    tasks.push((kind, dt, base.seed + k, rest));
                }
            }
        }
    }
    let outcomes: Vec<Outcome> = tasks
        .par_iter()
        .map(|&(kind, dt, seed, rest)| one_run(base, kind, dt, seed, rest, opts))
        .collect();
    let mut points = Vec::new();
    for &kind in &opts.integrators {
        for &dt in &opts.dts {
            let mine: Vec<(u64, &Outcome)> = tasks
                .iter()
                .zip(&outcomes)
                .filter(|((k, d, _, _), _)| *k == kind && *d == dt)
                .map(|((_, _, seed, _), o)| (seed - base.seed, o))
                .collect();
            let stable = !mine.iter().any(|(_, o)| matches!(o, Outcome::Unstable));
            let (mut temps, mut energies, mut peaks, mut peak_strains, mut ns, mut spt) =
                (vec![], vec![], vec![], vec![], vec![], vec![]);
            let mut by_network = vec![f64::NAN; opts.seeds as usize];
            let mut broken: Vec<Vec<f64>> = vec![vec![]; opts.broken_at.len()];
            for &(network, o) in &mine {
                match o {
                    Outcome::Rest {
                        temperature,
                        energy,
                    } => {
                        temps.push(*temperature);
                        energies.push(*energy);
                    }
                    Outcome::Fracture {
                        rows,
                        n_bonds,
                        ns: n,
                        seconds_per_tau,
                    } => {
                        let d = describe(rows, *n_bonds);
                        peaks.push(d.peak_stress.unwrap_or(f64::NAN));
                        by_network[network as usize] = d.peak_stress.unwrap_or(f64::NAN);
                        peak_strains.push(d.peak_strain.unwrap_or(f64::NAN));
                        for (b, &s) in broken.iter_mut().zip(&opts.broken_at) {
                            b.push(broken_fraction_at(rows, *n_bonds, s));
                        }
                        ns.push(*n);
                        spt.push(*seconds_per_tau);
                    }
                    Outcome::Unstable => {}
                }
            }
            points.push(LadderPoint {
                integrator: kind,
                dt,
                stable,
                ns_per_atom_step: mean_sem(&ns).mean,
                seconds_per_tau: mean_sem(&spt).mean,
                temperature: mean_sem(&temps),
                spring_energy: mean_sem(&energies),
                peak_stress: mean_sem(&peaks),
                peak_stress_by_network: by_network,
                peak_strain: mean_sem(&peak_strains),
                broken_fraction: broken.iter().map(|b| mean_sem(b)).collect(),
            });
        }
    }
    points
}

/// One row of `accuracy.csv`: a ladder point with its errors.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct AccuracyRow {
    pub integrator: String,
    pub dt: f64,
    pub ns_per_atom_step: f64,
    pub seconds_per_tau: f64,
    /// Relative error of the mean kinetic temperature at rest, T / kT - 1 (BD has no
    /// velocities: -1).
    pub temperature_error: f64,
    pub temperature_error_sem: f64,
    /// Relative error of the mean spring energy at rest against the reference (BAOAB at the
    /// smallest dt: configurational sampling converges fastest for it).
    pub config_error: f64,
    pub config_error_sem: f64,
    /// (peak stress - reference) / combined SEM; the reference is the LAMMPS scheme at the
    /// smallest dt.
    pub peak_stress_error: f64,
    pub peak_strain_error: f64,
    /// Largest |broken-fraction difference| / combined SEM over the comparison strains.
    pub broken_fraction_error: f64,
    pub peak_stress: f64,
    pub peak_stress_sem: f64,
    pub stable: bool,
    /// The peak stress's error paired by network: the mean over the networks of peak / (the
    /// network's reference peak) - 1, and its standard error. The reference peak of a network is
    /// the mean of its peaks at the ladder's smallest dt over the integrators run there (a point
    /// at that dt is then compared with a mean that holds it). The difference of noisy runs of
    /// one network, without the network-to-network spread. NaN in files written before it was
    /// recorded.
    #[serde(default = "not_recorded")]
    pub peak_stress_paired_error: f64,
    #[serde(default = "not_recorded")]
    pub peak_stress_paired_error_sem: f64,
}

fn not_recorded() -> f64 {
    f64::NAN
}

/// Each network's reference peak stress: the mean of its peaks at the smallest stable dt over
/// the integrators run there (NaN for a network none of them gave a peak).
fn pooled_reference(points: &[LadderPoint]) -> Vec<f64> {
    let smallest = points
        .iter()
        .filter(|p| p.stable)
        .map(|p| p.dt)
        .min_by(f64::total_cmp);
    let at_smallest: Vec<&LadderPoint> = points
        .iter()
        .filter(|p| p.stable && Some(p.dt) == smallest)
        .collect();
    let networks = points
        .iter()
        .map(|p| p.peak_stress_by_network.len())
        .max()
        .unwrap_or(0);
    (0..networks)
        .map(|k| {
            let peaks: Vec<f64> = at_smallest
                .iter()
                .filter_map(|p| p.peak_stress_by_network.get(k).copied())
                .filter(|v| v.is_finite())
                .collect();
            mean_sem(&peaks).mean
        })
        .collect()
}

/// One network's peak stress at one point of the ladder: a row of `accuracy_networks.csv`, so
/// that other pairings can be made from the runs.
#[derive(Clone, Debug, Serialize)]
pub struct NetworkPeakRow {
    pub integrator: String,
    pub dt: f64,
    /// Network seed.
    pub seed: u64,
    /// Peak stress (stress / mu); NaN when the run gave none.
    pub peak_stress: f64,
}

/// Every network's peak stress at every point, networks numbered from `first_seed`.
pub fn network_peak_rows(points: &[LadderPoint], first_seed: u64) -> Vec<NetworkPeakRow> {
    points
        .iter()
        .flat_map(|p| {
            p.peak_stress_by_network
                .iter()
                .enumerate()
                .map(move |(k, &peak)| NetworkPeakRow {
                    integrator: p.integrator.name().to_string(),
                    dt: p.dt,
                    seed: first_seed + k as u64,
                    peak_stress: peak,
                })
        })
        .collect()
}

/// The mean and standard error over the networks of `a / reference - 1`, for the networks that
/// both have.
fn paired_relative(a: &[f64], reference: &[f64]) -> MeanSem {
    let ratios: Vec<f64> = a
        .iter()
        .zip(reference)
        .filter(|(x, r)| x.is_finite() && r.is_finite() && **r != 0.0)
        .map(|(x, r)| x / r - 1.0)
        .collect();
    mean_sem(&ratios)
}

fn in_sems(a: &MeanSem, reference: &MeanSem) -> f64 {
    let sem = (a.sem * a.sem + reference.sem * reference.sem).sqrt();
    if sem > 0.0 {
        (a.mean - reference.mean) / sem
    } else if a.mean == reference.mean {
        0.0
    } else {
        f64::INFINITY
    }
}

/// Errors of every point against the references.
pub fn accuracy_rows(points: &[LadderPoint]) -> Vec<AccuracyRow> {
    let smallest = |kind: IntegratorKind| {
        points
            .iter()
            .filter(|p| p.integrator == kind && p.stable)
            .min_by(|a, b| a.dt.total_cmp(&b.dt))
    };
    let config_ref = smallest(IntegratorKind::Baoab)
        .or_else(|| smallest(IntegratorKind::Lammps))
        .map(|p| p.spring_energy);
    let fracture_ref = smallest(IntegratorKind::Lammps).or_else(|| {
        points
            .iter()
            .filter(|p| p.stable)
            .min_by(|a, b| a.dt.total_cmp(&b.dt))
    });
    let pooled = pooled_reference(points);
    points
        .iter()
        .map(|p| {
            let (config_error, config_error_sem) = match config_ref {
                Some(r) if r.mean > 0.0 => (
                    p.spring_energy.mean / r.mean - 1.0,
                    ((p.spring_energy.sem / r.mean).powi(2)
                        + (p.spring_energy.mean * r.sem / (r.mean * r.mean)).powi(2))
                    .sqrt(),
                ),
                _ => (f64::NAN, f64::NAN),
            };
            let (peak_stress_error, peak_strain_error, broken_fraction_error) = match fracture_ref {
                Some(r) => (
                    in_sems(&p.peak_stress, &r.peak_stress),
                    in_sems(&p.peak_strain, &r.peak_strain),
                    p.broken_fraction
                        .iter()
                        .zip(&r.broken_fraction)
                        .map(|(a, b)| in_sems(a, b).abs())
                        .fold(0.0, f64::max),
                ),
                None => (f64::NAN, f64::NAN, f64::NAN),
            };
            let paired = paired_relative(&p.peak_stress_by_network, &pooled);
            AccuracyRow {
                integrator: p.integrator.name().to_string(),
                dt: p.dt,
                ns_per_atom_step: p.ns_per_atom_step,
                seconds_per_tau: p.seconds_per_tau,
                temperature_error: p.temperature.mean - 1.0,
                temperature_error_sem: p.temperature.sem,
                config_error,
                config_error_sem,
                peak_stress_error,
                peak_strain_error,
                broken_fraction_error,
                peak_stress: p.peak_stress.mean,
                peak_stress_sem: p.peak_stress.sem,
                stable: p.stable,
                peak_stress_paired_error: paired.mean,
                peak_stress_paired_error_sem: paired.sem,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(integrator: IntegratorKind, dt: f64, peaks: &[f64]) -> LadderPoint {
        let rest = mean_sem(&[1.0, 1.0]);
        LadderPoint {
            integrator,
            dt,
            stable: true,
            ns_per_atom_step: 1.0,
            seconds_per_tau: 1.0 / dt,
            temperature: rest,
            spring_energy: rest,
            peak_stress: mean_sem(peaks),
            peak_stress_by_network: peaks.to_vec(),
            peak_strain: mean_sem(peaks),
            broken_fraction: vec![],
        }
    }

    #[test]
    fn the_paired_error_leaves_out_the_spread_between_networks() {
        // Networks whose peaks differ by a factor of 3; the larger steps raise each by 1 %, and
        // the second network has no peak at one of them.
        let reference = point(IntegratorKind::Lammps, 0.0005, &[1.0, 2.0, 3.0]);
        let coarse = point(IntegratorKind::Gjf, 0.02, &[1.01, 2.02, 3.03]);
        let gap = point(IntegratorKind::Gjf, 0.01, &[1.01, f64::NAN, 3.03]);
        let rows = accuracy_rows(&[reference, coarse, gap]);
        approx::assert_relative_eq!(rows[2].peak_stress_paired_error, 0.01, max_relative = 1e-12);
        // The only integrator at the smallest dt is the reference by itself.
        assert_eq!(rows[0].peak_stress_paired_error, 0.0);
        approx::assert_relative_eq!(rows[1].peak_stress_paired_error, 0.01, max_relative = 1e-12);
        assert!(rows[1].peak_stress_paired_error_sem < 1e-12);
        // Unpaired, the 1 % is lost in the spread.
        let unpaired_sem = rows[1].peak_stress_sem / 2.0;
        assert!(unpaired_sem > 0.1, "{unpaired_sem}");
    }

    #[test]
    fn the_reference_pools_every_integrator_at_the_smallest_dt() {
        // Two integrators at the smallest dt, 2 % apart on every network: the reference is
        // their mean, 1 % from each.
        let a = point(IntegratorKind::Lammps, 0.001, &[1.0, 2.0]);
        let b = point(IntegratorKind::Gjf, 0.001, &[1.02, 2.04]);
        let c = point(IntegratorKind::Gjf, 0.02, &[1.01, 2.02]);
        let rows = accuracy_rows(&[a, b, c]);
        approx::assert_relative_eq!(
            rows[0].peak_stress_paired_error,
            -1.0 / 101.0,
            max_relative = 1e-9
        );
        approx::assert_relative_eq!(
            rows[1].peak_stress_paired_error,
            1.0 / 101.0,
            max_relative = 1e-9
        );
        assert!(rows[2].peak_stress_paired_error.abs() < 1e-12);
        let table = network_peak_rows(&[point(IntegratorKind::Gjf, 0.02, &[1.5, f64::NAN])], 7);
        assert_eq!((table[0].seed, table[1].seed), (7, 8));
        assert!(table[1].peak_stress.is_nan());
    }
}
