//! Times in tau and their step counts: the rupture-check and trace intervals (0.1 tau by
//! default), the refusal of a timestep that does not divide them (with the timesteps that do),
//! and the deformation's step count.

use super::error::SceneError;

/// Rupture checks every 0.1 tau by default: the paper's 100 steps at dt = 0.001.
pub const DEFAULT_BREAK_INTERVAL: f64 = 0.1;
/// Trace rows every 0.1 tau by default.
pub const DEFAULT_THERMO_INTERVAL: f64 = 0.1;
/// Relative tolerance on interval / dt being a whole number of steps.
const WHOLE_STEPS: f64 = 1e-9;

/// One of the two intervals a scene states in tau, for messages.
pub(super) struct IntervalKind {
    flag: &'static str,
    steps_flag: &'static str,
    what: &'static str,
}

pub(super) const BREAK: IntervalKind = IntervalKind {
    flag: "--break-interval",
    steps_flag: "--break-every",
    what: "every rupture check",
};
pub(super) const THERMO: IntervalKind = IntervalKind {
    flag: "--thermo-interval",
    steps_flag: "--thermo",
    what: "every trace row",
};

/// Refuses a `dt` that does not divide every interval (tau) of `derived`, listing the
/// timesteps near it that divide them all.
pub(super) fn check_whole_steps(
    dt: f64,
    derived: &[(&IntervalKind, f64)],
) -> Result<(), SceneError> {
    let Some(&(kind, interval)) = derived.iter().find(|(_, i)| !divides(dt, *i)) else {
        return Ok(());
    };
    let values: Vec<f64> = derived.iter().map(|&(_, i)| i).collect();
    let fits: Vec<String> = fitting_timesteps(&values, dt)
        .iter()
        .map(|d| format!("{}", (d * 1e12).round() / 1e12))
        .collect();
    Err(SceneError::Indivisible {
        flag: kind.flag,
        steps_flag: kind.steps_flag,
        what: kind.what,
        interval,
        dt,
        ratio: format!("{:.4}", interval / dt),
        fits: fits.join(", "),
    })
}

/// Whether `interval` is a whole number (>= 1) of steps `dt`, to a relative 1e-9.
fn divides(dt: f64, interval: f64) -> bool {
    let n = interval / dt;
    n.round() >= 1.0 && (n - n.round()).abs() <= WHOLE_STEPS * n
}

/// Steps of `interval` at `dt` (a whole number when `dt` divides it; else the nearest, at
/// least 1).
pub fn steps_of(interval: f64, dt: f64) -> u64 {
    ((interval / dt).round() as u64).max(1)
}

/// Steps of the deformation to `max_strain` at `strain_rate` (1/tau) and `dt` (0 without a
/// rate), rounded to the nearest: the last step lands within dt / 2 of the intended time.
pub(super) fn deformation_steps(max_strain: f64, strain_rate: f64, dt: f64) -> f64 {
    if strain_rate > 0.0 {
        (max_strain / (strain_rate * dt)).round()
    } else {
        0.0
    }
}

/// Up to two timesteps below `dt` and two above it that divide every one of `intervals` (the
/// divisors interval / k of the first one, k = 1, 2, ..., that divide the others too).
fn fitting_timesteps(intervals: &[f64], dt: f64) -> Vec<f64> {
    let fits: Vec<f64> = (1..=100_000u32)
        .map(|k| intervals[0] / k as f64)
        .filter(|&d| intervals.iter().all(|&i| divides(d, i)))
        .collect();
    // `fits` decreases: the smallest two above dt end its first part, the largest two below
    // begin its second.
    let above: Vec<f64> = fits.iter().copied().filter(|&d| d > dt).collect();
    let below = fits.iter().copied().filter(|&d| d < dt).take(2);
    let mut out: Vec<f64> = above[above.len().saturating_sub(2)..]
        .iter()
        .copied()
        .chain(below)
        .collect();
    out.sort_by(f64::total_cmp);
    out
}
