//! What a run records and what is computed from it, shared by native and LAMMPS runs: the
//! trace rows and the broken-bond log and their files (`trace.csv`, `broken.csv`), the
//! descriptors of a trace (peak, drops, broken fractions), bond-length kurtosis, non-affinity,
//! and LAMMPS dump frames. The observers that sample these during a run are
//! [`crate::protocol::observers`].

pub mod descriptors;
pub mod dump;
pub mod files;
pub mod kurtosis;
pub mod nonaffinity;
pub mod trace_descriptors;

use serde::{Deserialize, Serialize};

/// One row of `trace.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceRow {
    /// Step of the deformation run (0 = start of deformation).
    pub step: u64,
    /// Time since the start of the deformation (tau).
    pub time: f64,
    /// Engineering strain (Ly - Ly0) / Ly0.
    pub strain: f64,
    /// Tensile stress -P_yy / mu including the kinetic part (dimensionless).
    pub stress: f64,
    /// Kinetic temperature kT = sum m v^2 / (2N - 2), in energy units (kB = 1): T* mu, so 0.1
    /// at T* = 1e-4 with mu = 1000; not T*.
    pub temperature: f64,
    /// Cumulative number of broken bonds.
    pub broken: u64,
    /// Virial-only part of the stress, -W_yy / (A mu).
    pub stress_virial: f64,
    /// Box length along y (length).
    pub ly: f64,
    /// Intact bonds.
    pub bonds: u64,
}

/// One row of `broken.csv`: a bond that broke at a check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BrokenRow {
    /// Check step, numbered from the start of the deformation: a bond broken during the
    /// equilibration (`break_during_equilibration`) has a step in -equilibrate_steps..=0.
    pub step: i64,
    /// Strain at the check (of the box the check saw).
    pub strain: f64,
    /// Bond id (data-file numbering, 1-based).
    pub bond: u64,
    /// Atom id of the storing atom (1-based).
    pub i: u64,
    /// Atom id of the partner (1-based).
    pub j: u64,
}
