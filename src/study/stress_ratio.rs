//! The stress ratio sigma / sigma_ath along the strain of unbreakable networks (the paper's
//! figure 3(c, e, f)), and the strain of the thermal-to-stretching transition it shows.
//!
//! sigma_ath is the mean stress of the same networks at the lowest T* of the grid (the paper
//! takes T* = 1e-8). Both are means over networks of each network's stress averaged over the
//! trace rows within a relative window of the strain ([`WINDOW`]); the ratio's SEM comes from
//! the delta method with the two means' covariance, since the same networks (seeds) are run at
//! every T*. Stresses are -P_yy / mu including the kinetic part, strain (Ly - Ly0) / Ly0.

use crate::compare::stats::mean_sem;
use crate::observe::TraceRow;

/// Half-width of the strain window, relative to the strain: a point at strain s averages the
/// rows with |strain - s| <= WINDOW * s.
pub const WINDOW: f64 = 0.1;

/// Strains per decade of the ratio curve, which runs from [`FIRST_STRAIN`] to the final strain.
pub const PER_DECADE: usize = 10;

/// Smallest strain of the ratio curve. Below it the athermal stress is a few SEM of zero.
pub const FIRST_STRAIN: f64 = 1e-3;

/// The transition strain is where sigma / sigma_ath falls for good to at most 1 + TOLERANCE:
/// beyond it temperature changes the stress by less than 10 %. The paper names the transition
/// (figure 3(d-f)) but gives it no number; this threshold is our reading.
pub const TOLERANCE: f64 = 0.1;

/// The ratio of two means over the same networks, x / a: each network gives one value of
/// each (the statistic at the curve's T* and at the reference), and the SEM of the ratio
/// comes from the delta method with the two means' covariance (paired by network).
#[derive(Clone, Debug, PartialEq)]
pub struct PairedRatio {
    /// Networks paired.
    pub n: usize,
    /// Mean at the T* of the curve, and its SEM.
    pub stress: f64,
    pub stress_sem: f64,
    /// Mean at the reference, and its SEM.
    pub stress_ath: f64,
    pub stress_ath_sem: f64,
    /// stress / stress_ath, and its SEM.
    pub ratio: f64,
    pub ratio_sem: f64,
}

impl PairedRatio {
    /// Its numbers as a table row writes them: the two means and the ratio, each with its SEM.
    pub fn values(&self) -> [f64; 6] {
        [
            self.stress,
            self.stress_sem,
            self.stress_ath,
            self.stress_ath_sem,
            self.ratio,
            self.ratio_sem,
        ]
    }
}

/// One point of a ratio curve.
#[derive(Clone, Debug, PartialEq)]
pub struct RatioPoint {
    /// Strain of the point.
    pub strain: f64,
    /// The ratio there.
    pub value: PairedRatio,
}

/// The paired ratio of `pairs`, (value at the T*, value at the reference) per network; `None`
/// for fewer than two networks or a reference mean that is not positive.
pub fn paired_ratio(pairs: &[(f64, f64)]) -> Option<PairedRatio> {
    let n = pairs.len();
    if n < 2 {
        return None;
    }
    let x = mean_sem(&pairs.iter().map(|p| p.0).collect::<Vec<_>>());
    let a = mean_sem(&pairs.iter().map(|p| p.1).collect::<Vec<_>>());
    if a.mean <= 0.0 {
        return None;
    }
    let cov = pairs
        .iter()
        .map(|p| (p.0 - x.mean) * (p.1 - a.mean))
        .sum::<f64>()
        / ((n - 1) * n) as f64;
    let ratio = x.mean / a.mean;
    let rel_var =
        (x.sem / x.mean).powi(2) + (a.sem / a.mean).powi(2) - 2.0 * cov / (x.mean * a.mean);
    Some(PairedRatio {
        n,
        stress: x.mean,
        stress_sem: x.sem,
        stress_ath: a.mean,
        stress_ath_sem: a.sem,
        ratio,
        ratio_sem: ratio.abs() * rel_var.max(0.0).sqrt(),
    })
}

/// Log-spaced strains from [`FIRST_STRAIN`] to `last`, [`PER_DECADE`] per decade, `last` included.
pub fn strain_grid(last: f64) -> Vec<f64> {
    let mut grid = Vec::new();
    let mut k = 0;
    loop {
        let s = FIRST_STRAIN * 10f64.powf(k as f64 / PER_DECADE as f64);
        if s >= last * (1.0 - 1e-9) {
            break;
        }
        grid.push(s);
        k += 1;
    }
    if last > 0.0 {
        grid.push(last);
    }
    grid
}

/// The stress of one trace averaged over its rows within the window around `strain`; `None`
/// when no row is inside (the run stopped before, or the trace is too sparse).
pub fn stress_near(trace: &[TraceRow], strain: f64) -> Option<f64> {
    let half = WINDOW * strain;
    let inside: Vec<f64> = trace
        .iter()
        .filter(|r| (r.strain - strain).abs() <= half)
        .map(|r| r.stress)
        .collect();
    (!inside.is_empty()).then(|| inside.iter().sum::<f64>() / inside.len() as f64)
}

/// sigma / sigma_ath at each strain of `strains`. `runs` and `reference` are (seed, trace) of
/// the networks at the curve's T* and at the reference T*; only the seeds present in both count.
/// A strain where fewer than two networks pair, or sigma_ath is not positive, has no point
/// ([`paired_ratio`]).
pub fn ratio_curve(
    runs: &[(u64, &[TraceRow])],
    reference: &[(u64, &[TraceRow])],
    strains: &[f64],
) -> Vec<RatioPoint> {
    strains
        .iter()
        .filter_map(|&s| {
            let pairs: Vec<(f64, f64)> = runs
                .iter()
                .filter_map(|(seed, t)| {
                    let (_, a) = reference.iter().find(|(rs, _)| rs == seed)?;
                    Some((stress_near(t, s)?, stress_near(a, s)?))
                })
                .collect();
            paired_ratio(&pairs).map(|value| RatioPoint { strain: s, value })
        })
        .collect()
}

/// Where the curve falls for good to at most 1 + [`TOLERANCE`]: the crossing after the last
/// point above it, interpolated in log strain. `None` if no point is above it (the T* is
/// athermal at every strain of the curve) or the last point still is (not reached).
pub fn transition_strain(curve: &[RatioPoint]) -> Option<f64> {
    let line = 1.0 + TOLERANCE;
    let last_above = curve.iter().rposition(|p| p.value.ratio > line)?;
    let (a, b) = (&curve[last_above], curve.get(last_above + 1)?);
    let f = (a.value.ratio - line) / (a.value.ratio - b.value.ratio);
    Some((a.strain.ln() + f * (b.strain.ln() - a.strain.ln())).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(stress: impl Fn(f64) -> f64) -> Vec<TraceRow> {
        (0..=1000)
            .map(|k| {
                let strain = k as f64 * 1e-3;
                TraceRow {
                    step: k,
                    time: k as f64,
                    strain,
                    stress: stress(strain),
                    temperature: 0.0,
                    broken: 0,
                    stress_virial: 0.0,
                    ly: 1.0 + strain,
                    bonds: 1,
                }
            })
            .collect()
    }

    #[test]
    fn strain_grid_is_log_spaced_and_ends_at_the_final_strain() {
        let g = strain_grid(1.0);
        assert_eq!(g.len(), 31);
        assert!((g[10] - 0.01).abs() < 1e-12 && (g[20] - 0.1).abs() < 1e-12);
        assert_eq!(*g.last().unwrap(), 1.0);
        assert_eq!(strain_grid(0.5).last(), Some(&0.5));
    }

    #[test]
    fn the_ratio_of_scaled_networks_is_the_scale_and_crosses_where_it_falls() {
        // Networks whose thermal stress is the athermal one times 1 + 0.01 / strain: the
        // ratio is 1.1 at strain 0.1.
        let ath: Vec<Vec<TraceRow>> = (1..=4).map(|s| trace(|e| s as f64 * e)).collect();
        let hot: Vec<Vec<TraceRow>> = (1..=4).map(|s| trace(|e| s as f64 * (e + 0.01))).collect();
        let pair = |v: &[Vec<TraceRow>]| -> Vec<(u64, Vec<TraceRow>)> {
            v.iter()
                .cloned()
                .enumerate()
                .map(|(k, t)| (k as u64, t))
                .collect()
        };
        let (a, h) = (pair(&ath), pair(&hot));
        let a_ref: Vec<(u64, &[TraceRow])> = a.iter().map(|(s, t)| (*s, t.as_slice())).collect();
        let h_ref: Vec<(u64, &[TraceRow])> = h.iter().map(|(s, t)| (*s, t.as_slice())).collect();
        let curve = ratio_curve(&h_ref, &a_ref, &strain_grid(1.0));
        let at = |s: f64| {
            curve
                .iter()
                .min_by(|a, b| (a.strain - s).abs().total_cmp(&(b.strain - s).abs()))
                .unwrap()
        };
        assert!(
            (at(0.5).strain - 0.5).abs() < 0.01
                && (at(0.5).value.ratio - (1.0 + 0.01 / at(0.5).strain)).abs() < 1e-3,
            "{:?}",
            at(0.5)
        );
        // Every network has the same ratio, so the paired SEM of the ratio vanishes.
        assert!(at(0.5).value.ratio_sem < 1e-6, "{:?}", at(0.5));
        let x = transition_strain(&curve).unwrap();
        assert!((x - 0.1).abs() < 0.01, "{x}");
        // The athermal curve against itself never leaves 1.
        assert_eq!(
            transition_strain(&ratio_curve(&a_ref, &a_ref, &strain_grid(1.0))),
            None
        );
    }

    #[test]
    fn the_paired_ratio_sem_has_the_analytic_value_when_one_side_is_constant() {
        // A constant reference: the SEM is the numerator's over it.
        let x = [1.0, 2.0, 4.0, 5.0];
        let pairs: Vec<(f64, f64)> = x.iter().map(|&v| (v, 2.0)).collect();
        let r = paired_ratio(&pairs).unwrap();
        let m = mean_sem(&x);
        assert!((r.ratio - m.mean / 2.0).abs() < 1e-15);
        assert!((r.ratio_sem - m.sem / 2.0).abs() < 1e-15, "{r:?}");
        // A constant numerator X over a varying reference a: SEM = X sem(a) / mean(a)^2.
        let pairs: Vec<(f64, f64)> = x.iter().map(|&a| (3.0, a)).collect();
        let r = paired_ratio(&pairs).unwrap();
        assert!(
            (r.ratio_sem - 3.0 * m.sem / (m.mean * m.mean)).abs() < 1e-15,
            "{r:?}"
        );
        // Perfectly anti-correlated sides add their errors; correlated ones cancel (tested
        // above with an exact scale).
        let pairs: Vec<(f64, f64)> = x.iter().map(|&v| (v, 10.0 - v)).collect();
        let r = paired_ratio(&pairs).unwrap();
        let (xm, am) = (m.mean, 10.0 - m.mean);
        let expected = r.ratio * (m.sem / xm + m.sem / am);
        assert!((r.ratio_sem - expected).abs() < 1e-12, "{r:?} {expected}");
    }

    #[test]
    fn unpaired_seeds_and_single_networks_give_no_point() {
        let t = trace(|e| e);
        let one: Vec<(u64, &[TraceRow])> = vec![(1, t.as_slice())];
        let other: Vec<(u64, &[TraceRow])> = vec![(2, t.as_slice()), (3, t.as_slice())];
        assert!(ratio_curve(&one, &one, &[0.5]).is_empty());
        assert!(ratio_curve(&other, &one, &[0.5]).is_empty());
    }
}
