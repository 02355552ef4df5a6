//! Each integrator's largest stable timestep, bisected on the full lattice and on the scene's
//! diluted network, against the analytic limits.

use super::at_timestep;
use crate::integrate::IntegratorKind;
use crate::network::Network;
use crate::protocol::fracture::run;
use crate::protocol::outcome::RunError;
use crate::protocol::sink::MemorySink;
use crate::scene::RunConfig;
use rayon::prelude::*;
use serde::Serialize;

/// The largest stable timestep of one integrator on one network, found by bisection.
#[derive(Clone, Debug, Serialize)]
pub struct StabilityRow {
    pub integrator: String,
    pub p: f64,
    /// Largest dt (tau) at which a run at rest stayed finite and bounded.
    pub largest_stable_dt: f64,
    /// Smallest dt found unstable.
    pub smallest_unstable_dt: f64,
    /// The analytic limit (2 / omega_max, or 2 gamma / (6 mu) for Brownian dynamics).
    pub analytic_limit: f64,
    /// largest_stable_dt / analytic_limit.
    pub ratio: f64,
}

/// Whether `tau` at rest (then a short pull) with `kind` at `dt` stays stable.
fn stable_at(base: &RunConfig, kind: IntegratorKind, p: f64, dt: f64, tau: f64) -> bool {
    // Any dt of the bisection: without rupture and with its own trace rows, no interval needs
    // to be a whole number of steps.
    let mut unbreakable = base.clone();
    unbreakable.break_stretch = None;
    unbreakable.thermo_interval = dt;
    let Some(mut cfg) = at_timestep(&unbreakable, kind, dt, base.seed) else {
        return false;
    };
    cfg.p = p;
    cfg.equilibrate_steps = (tau / dt).round().max(1.0) as u64;
    cfg.thermo = ((0.05 / dt).round() as u64).max(1);
    cfg.break_stretch = None;
    cfg.deform_steps = cfg.deform_steps.min((tau / dt).round() as u64);
    let Ok(network) = Network::triangular(cfg.size, p, base.seed) else {
        return false;
    };
    let mut sink = MemorySink::default();
    !matches!(
        run(&cfg, &network, &mut sink),
        Err(RunError::Unstable { .. })
    )
}

/// Bisection of the stability limit for each integrator, on the full lattice and on the
/// scene's diluted one, from a bracket [limit / 4, limit * 4] around the analytic value.
pub fn stability_limits(
    base: &RunConfig,
    integrators: &[IntegratorKind],
    tau: f64,
) -> Vec<StabilityRow> {
    let gamma = crate::units::friction_from_damp(base.damp);
    let mut jobs = Vec::new();
    for &kind in integrators {
        for p in [1.0, base.p] {
            jobs.push((kind, p));
        }
    }
    jobs.dedup();
    jobs.par_iter()
        .map(|&(kind, p)| {
            let analytic = kind.stability_limit(base.mu, gamma);
            let (mut lo, mut hi) = (analytic / 4.0, analytic * 4.0);
            if !stable_at(base, kind, p, lo, tau) {
                hi = lo;
                lo = 0.0;
            }
            for _ in 0..10 {
                let mid = 0.5 * (lo + hi);
                if stable_at(base, kind, p, mid, tau) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            StabilityRow {
                integrator: kind.name().to_string(),
                p,
                largest_stable_dt: lo,
                smallest_unstable_dt: hi,
                analytic_limit: analytic,
                ratio: lo / analytic,
            }
        })
        .collect()
}
