//! springnet: a reference solver for the thermal fracture of diluted spring networks (Tauber,
//! Kok, van der Gucht and Dussi), with LAMMPS deck generation and a differential cross-check.
//!
//! Layers, dependencies pointing down: [`units`] and [`cell`] (conventions, periodic box),
//! [`network`] (lattice, dilution, percolation), [`forces`] (the spring kernel), [`noise`] and
//! [`integrate`] (thermostat noise, the LAMMPS-mirroring integrator), [`protocol`] (the
//! timestep, deformation, rupture, runs), [`observe`] and [`analysis`] (what a run records and
//! what is computed from it), [`lammps`] (decks, data files, running `lmp`), [`scene`] (the
//! validated configuration). The command line lives in the binary.

pub mod accuracy;
pub mod analysis;
pub mod analyze;
pub mod cell;
pub mod fit;
pub mod forces;
pub mod integrate;
pub mod lammps;
pub mod network;
pub mod noise;
pub mod observe;
pub mod parallel;
pub mod protocol;
pub mod report;
pub mod rundir;
pub mod scene;
pub mod simd;
pub mod stats;
pub mod sweep;
pub mod units;
