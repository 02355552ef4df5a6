//! Descriptors that need positions: the excess kurtosis of intact bond lengths and the
//! instantaneous non-affinity Gamma against the time-averaged rest positions, sampled along the
//! deformation. [`StrainSeries`] is fed frames (from a live run by the protocol's descriptor
//! sampler, or from dump files by the analysis); it never touches the run.

use super::kurtosis::{bond_lengths, excess_kurtosis};
use super::nonaffinity::{gamma, PositionAverage};
use crate::cell::Cell;
use crate::forces::BondList;
use serde::{Deserialize, Serialize};

/// One sample along the deformation (a row of `descriptors.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DescriptorRow {
    /// Step of the deformation run.
    pub step: u64,
    /// Strain (Ly - Ly0) / Ly0.
    pub strain: f64,
    /// Intact bonds.
    pub bonds: usize,
    /// Excess kurtosis of the intact bond lengths (empty when undefined).
    pub kurtosis: Option<f64>,
    /// Instantaneous non-affinity Gamma (length^2 / strain^2; empty at strain 0).
    pub gamma: Option<f64>,
}

/// Rest-position average and the samples along the deformation.
#[derive(Clone, Debug, Default)]
pub struct StrainSeries {
    rest: Option<(Cell, PositionAverage)>,
    /// The samples so far.
    pub rows: Vec<DescriptorRow>,
}

impl StrainSeries {
    /// An empty series.
    pub fn new() -> Self {
        StrainSeries::default()
    }

    /// A frame of the equilibration at the rest box: adds to the rest-position average.
    pub fn rest_frame(&mut self, cell: &Cell, x: &[f64], y: &[f64]) {
        let (_, avg) = self
            .rest
            .get_or_insert_with(|| (cell.clone(), PositionAverage::new(x, y)));
        avg.sample(cell, x, y);
    }

    /// A frame of the deformation. Without equilibration frames, the first deformation frame is
    /// the rest reference.
    pub fn deformed_frame(
        &mut self,
        step: u64,
        strain: f64,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        bonds: &BondList,
    ) {
        if self.rest.is_none() {
            self.rest_frame(cell, x, y);
        }
        let (rest_cell, avg) = self.rest.as_ref().expect("rest set above");
        let (rx, ry) = avg.mean();
        self.rows.push(DescriptorRow {
            step,
            strain,
            bonds: bonds.len(),
            kurtosis: excess_kurtosis(&bond_lengths(cell, x, y, bonds)),
            gamma: gamma(rest_cell, &rx, &ry, cell, x, y, strain),
        });
    }

    /// `(strain, kappa_e)` pairs where kappa_e is defined.
    pub fn kurtosis_series(&self) -> Vec<(f64, f64)> {
        self.rows
            .iter()
            .filter_map(|r| r.kurtosis.map(|k| (r.strain, k)))
            .collect()
    }
}

/// Steps between samples at every `strain_step` of strain, on the trace-row grid (a multiple of
/// `thermo`, at least one row).
pub fn sample_steps(strain_step: f64, strain_rate: f64, dt: f64, thermo: u64) -> u64 {
    let raw = (strain_step / (strain_rate * dt)).round().max(1.0) as u64;
    let thermo = thermo.max(1);
    raw.div_ceil(thermo).max(1) * thermo
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_percent_of_strain_lands_on_the_trace_grid() {
        assert_eq!(sample_steps(0.01, 0.001, 0.001, 100), 10_000);
        assert_eq!(sample_steps(0.01, 0.01, 0.001, 100), 1_000);
        assert_eq!(sample_steps(0.01, 0.03, 0.001, 100), 400);
    }
}
