//! Descriptors of a stress-strain trace (native or LAMMPS): peak stress and strain, the maximum
//! stress drop with the paper's interval algorithm, broken fractions.

use crate::observe::TraceRow;
use serde::{Deserialize, Serialize};

/// A drop interval: consecutive trace points over which the stress decreases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drop {
    /// Index of the first point (stress before the drop).
    pub start: usize,
    /// Index of the last point (stress after the drop).
    pub end: usize,
    /// sigma(start) - sigma(end) > 0.
    pub size: f64,
}

/// The drop intervals of `stress`: maximal runs of negative discrete derivative.
pub fn drops(stress: &[f64]) -> Vec<Drop> {
    let mut out = Vec::new();
    let mut k = 0;
    while k + 1 < stress.len() {
        if stress[k + 1] < stress[k] {
            let start = k;
            while k + 1 < stress.len() && stress[k + 1] < stress[k] {
                k += 1;
            }
            out.push(Drop {
                start,
                end: k,
                size: stress[start] - stress[k],
            });
        } else {
            k += 1;
        }
    }
    out
}

/// Index of the highest stress (the first one on a tie).
pub fn peak_index(stress: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (k, &s) in stress.iter().enumerate() {
        if s.is_finite() && best.is_none_or(|b| s > stress[b]) {
            best = Some(k);
        }
    }
    best
}

/// The descriptors of one run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Descriptors {
    /// Highest stress sigma_p (dimensionless, stress / mu).
    pub peak_stress: Option<f64>,
    /// Strain of the peak.
    pub peak_strain: Option<f64>,
    /// Largest stress drop Delta sigma_max.
    pub max_stress_drop: Option<f64>,
    /// Strain where the largest drop starts.
    pub max_stress_drop_strain: Option<f64>,
    /// Broken fraction at the end of the drop that begins at the peak (phi_p).
    pub broken_fraction_at_peak: Option<f64>,
    /// Broken fraction at the last trace row.
    pub broken_fraction_final: Option<f64>,
    /// Broken fraction added after the peak event (post-peak fraction).
    pub broken_fraction_post_peak: Option<f64>,
    /// Mean kinetic temperature over the deformation (energy units).
    pub mean_temperature: Option<f64>,
}

/// Descriptors of a trace; `n_bonds` is the network's bond count at the start of the run
/// (before the equilibration).
pub fn describe(rows: &[TraceRow], n_bonds: usize) -> Descriptors {
    let stress: Vec<f64> = rows.iter().map(|r| r.stress).collect();
    let Some(peak) = peak_index(&stress) else {
        return Descriptors::default();
    };
    let fraction = |k: usize| {
        if n_bonds > 0 {
            rows[k].broken as f64 / n_bonds as f64
        } else {
            0.0
        }
    };
    let all = drops(&stress);
    let largest = all
        .iter()
        .copied()
        .fold(None::<Drop>, |best, d| match best {
            Some(b) if b.size >= d.size => Some(b),
            _ => Some(d),
        });
    let peak_end = all
        .iter()
        .find(|d| d.start == peak)
        .map(|d| d.end)
        .unwrap_or(peak);
    let last = rows.len() - 1;
    Descriptors {
        peak_stress: Some(stress[peak]),
        peak_strain: Some(rows[peak].strain),
        max_stress_drop: Some(largest.map(|d| d.size).unwrap_or(0.0)),
        max_stress_drop_strain: largest.map(|d| rows[d.start].strain),
        broken_fraction_at_peak: Some(fraction(peak_end)),
        broken_fraction_final: Some(fraction(last)),
        broken_fraction_post_peak: Some(fraction(last) - fraction(peak_end)),
        mean_temperature: Some(rows.iter().map(|r| r.temperature).sum::<f64>() / rows.len() as f64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(stress: &[f64], broken: &[u64]) -> Vec<TraceRow> {
        stress
            .iter()
            .zip(broken)
            .enumerate()
            .map(|(k, (&s, &b))| TraceRow {
                step: k as u64 * 100,
                time: k as f64 * 0.1,
                strain: k as f64 * 0.01,
                stress: s,
                temperature: 0.1,
                broken: b,
                stress_virial: s,
                ly: 1.0,
                bonds: 100 - b,
            })
            .collect()
    }

    #[test]
    fn two_drops_of_known_size() {
        // Rise to 0.5, drop to 0.3 over two points (0.2), rise to 0.45, drop to 0.05 (0.4).
        let s = [0.0, 0.2, 0.5, 0.4, 0.3, 0.45, 0.3, 0.05, 0.05];
        let b = [0, 0, 0, 2, 5, 5, 20, 40, 40];
        let d = drops(&s);
        assert_eq!(d.len(), 2);
        assert_eq!((d[0].start, d[0].end), (2, 4));
        assert!((d[0].size - 0.2).abs() < 1e-12);
        assert!((d[1].size - 0.4).abs() < 1e-12);
        let desc = describe(&rows(&s, &b), 100);
        assert_eq!(desc.peak_stress, Some(0.5));
        assert_eq!(desc.peak_strain, Some(0.02));
        assert!((desc.max_stress_drop.unwrap() - 0.4).abs() < 1e-12);
        // phi_p includes the peak event: broken at the end of the drop starting at the peak.
        assert_eq!(desc.broken_fraction_at_peak, Some(0.05));
        assert!((desc.broken_fraction_post_peak.unwrap() - 0.35).abs() < 1e-12);
    }

    #[test]
    fn monotone_curve_has_no_drop() {
        let s = [0.0, 0.1, 0.2];
        let desc = describe(&rows(&s, &[0, 0, 0]), 10);
        assert_eq!(desc.max_stress_drop, Some(0.0));
        assert_eq!(desc.peak_strain, Some(0.02));
    }
}
