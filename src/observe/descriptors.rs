//! Descriptors that need positions: the excess kurtosis of intact bond lengths and the
//! instantaneous non-affinity Gamma against the time-averaged rest positions, sampled along the
//! deformation. [`StrainSeries`] is fed frames (from a live run through [`DescriptorSampler`], or
//! from dump files by the analysis); it never touches the run.

use super::kurtosis::{bond_lengths, excess_kurtosis};
use super::nonaffinity::{gamma, PositionAverage};
use crate::cell::Cell;
use crate::forces::BondList;
use crate::observe::tap::{SnapshotObserver, Tap};
use crate::protocol::phase::Phase;
use crate::protocol::sink::Snapshot;
use serde::{Deserialize, Serialize};
use std::io;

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

/// Samples [`StrainSeries`] from a run's snapshots (every `rest_every` steps of the
/// equilibration, every `deform_every` steps of the deformation); put it in front of a sink with
/// [`Tap`].
pub struct DescriptorSampler {
    rest_every: u64,
    deform_every: u64,
    /// What was sampled.
    pub series: StrainSeries,
}

/// A run sink that also samples the descriptors.
pub type DescriptorSink<'a> = Tap<'a, DescriptorSampler>;

impl DescriptorSampler {
    /// A sampler with an empty series.
    pub fn new(rest_every: u64, deform_every: u64) -> Self {
        DescriptorSampler {
            rest_every: rest_every.max(1),
            deform_every: deform_every.max(1),
            series: StrainSeries::new(),
        }
    }
}

impl SnapshotObserver for DescriptorSampler {
    fn wants(&self, phase: Phase, step: u64) -> bool {
        match phase {
            Phase::Equilibrate => step.is_multiple_of(self.rest_every),
            Phase::Deform => step.is_multiple_of(self.deform_every),
        }
    }
    fn observe(&mut self, s: &Snapshot) -> io::Result<()> {
        match s.phase {
            Phase::Equilibrate => self.series.rest_frame(s.cell, s.x, s.y),
            Phase::Deform => self
                .series
                .deformed_frame(s.step, s.strain, s.cell, s.x, s.y, s.bonds),
        }
        Ok(())
    }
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
