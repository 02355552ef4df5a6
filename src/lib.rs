//! springnet: a reference solver for the thermal fracture of diluted spring networks (the model
//! of Tauber, Kok, van der Gucht and Dussi, arXiv:2006.04642), with LAMMPS deck generation and a
//! differential cross-check against LAMMPS. Conventions: docs/model.md.
//!
//! Layers, each using only those before it in this list (tests/architecture.rs holds the code
//! to it):
//! - foundations: [`units`] (reduced units and the deck's conventions), [`cell`] (the periodic
//!   box), [`simd`] (the CPU's vector unit), [`parallel`] (threads over node ranges), [`noise`]
//!   (the thermostat's random numbers);
//! - the network: [`network`] (the lattice and its bonds), [`forces`] (the spring kernels),
//!   [`observe`] (what a run records and what is computed from it: trace rows, descriptors,
//!   kurtosis, non-affinity, dump frames);
//! - how it is stepped: [`integrate`] (the LAMMPS-mirroring integrators), [`scene`] (a run's
//!   validated configuration, which names its integrator), [`protocol`] (the timestep,
//!   deformation, rupture, the fracture and modulus protocols, checkpoints, the observers a run
//!   carries);
//! - [`rundir`]: the run folder, its lifecycle, the native run into a folder;
//! - [`lammps`]: data files, decks, running `lmp`, reading its output into run folders;
//! - [`compare`]: ensemble statistics, verdicts and the text of reports;
//! - [`study`]: sweeps, modulus points, the accuracy studies, size fits, the paper's grids;
//! - [`figures`]: the chart kit and every figure, drawn from tables and runs;
//! - [`workflow`]: what each command does end to end, for the command line and other front
//!   ends.
//!
//! The command line lives in the binary (src/main.rs, src/cli/): it parses flags, calls one
//! function of this library and prints.

pub mod cell;
pub mod compare;
pub mod figures;
pub mod forces;
pub mod integrate;
pub mod lammps;
pub mod network;
pub mod noise;
pub mod observe;
pub mod parallel;
pub mod protocol;
pub mod rundir;
pub mod scene;
pub mod simd;
pub mod study;
pub mod units;
pub mod workflow;
