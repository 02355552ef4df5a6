//! Speed against accuracy, four studies that run through the same protocol code as
//! `springnet run`: every integrator on a ladder of timesteps ([`ladder`]: cost, equilibrium
//! error at rest, fracture error against the smallest-dt LAMMPS-scheme runs, stability); where
//! the protocol fails as the rupture-check interval or the strain rate grows ([`scan`]); each
//! integrator's largest stable timestep against the analytic limits ([`stability`]); and a
//! scheme against the paper's over a grid of T* and p, paired by network ([`grid`]).

pub mod grid;
pub mod ladder;
pub mod scan;
pub mod stability;

pub use grid::{
    grid_markdown, judge_grid, run_scheme_grid, GridOptions, GridRow, GridVerdict, GRID_MARGIN_SD,
    UNBREAKABLE_STRAIN_FRACTIONS,
};
pub use ladder::{
    accuracy_rows, network_peak_rows, run_ladder, AccuracyRow, LadderOptions, LadderPoint,
    NetworkPeakRow,
};
pub use scan::{run_scan, ScanParameter, ScanRow};
pub use stability::{stability_limits, StabilityRow};

use crate::integrate::IntegratorKind;
use crate::scene::RunConfig;

/// The scene run by `kind` at `dt` on network `seed`: its times (rupture checks, trace rows,
/// equilibration, deformation) kept in tau by [`RunConfig::at_timestep`]; `None` if `dt` does
/// not divide its intervals (the CLI refuses such a ladder before running).
pub(crate) fn at_timestep(
    base: &RunConfig,
    kind: IntegratorKind,
    dt: f64,
    seed: u64,
) -> Option<RunConfig> {
    let mut cfg = base.at_timestep(kind, dt).ok()?;
    cfg.seed = seed;
    cfg.noise_seed = crate::scene::derived_noise_seed(seed);
    cfg.until_failure = false;
    Some(cfg)
}
