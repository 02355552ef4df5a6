//! How a run ends: its [`RunOutcome`] when it finishes, its [`RunError`] when it cannot.

use super::phase::Phase;
use crate::noise::RanMarsError;
use std::io;
use thiserror::Error;

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Nodes simulated.
    pub n_nodes: usize,
    /// The network's bonds at the start of the run (before the equilibration).
    pub n_bonds: usize,
    /// Strain at the check where the network stopped percolating in y, if it did.
    pub failure_strain: Option<f64>,
    /// Steps simulated (equilibration plus deformation).
    pub steps: u64,
    /// Wall-clock seconds of the time stepping.
    pub wall_seconds: f64,
    /// Neighbour-list rebuilds LAMMPS would have done.
    pub rebuilds: u64,
}

impl RunOutcome {
    /// Nanoseconds of wall time per node per step.
    pub fn ns_per_atom_step(&self) -> f64 {
        self.wall_seconds * 1e9 / (self.steps.max(1) as f64 * self.n_nodes.max(1) as f64)
    }
}

/// A run that could not finish.
#[derive(Debug, Error)]
pub enum RunError {
    #[error(
        "integration became unstable at step {step} (strain {strain:.6}): {why}; the longest bond was \
         {max_length:.4} l0. Use a smaller --dt (the velocity-Verlet limit of this network is about {limit:.4} tau)"
    )]
    Unstable {
        step: u64,
        strain: f64,
        max_length: f64,
        why: &'static str,
        limit: f64,
    },
    #[error("the minimisation after strain step {step} failed: {source}")]
    Minimisation {
        step: u64,
        source: super::fire::FireError,
    },
    #[error(
        "the cross-check's perturbed models are Langevin dynamics: the quasi-static protocol has \
         none"
    )]
    PerturbedQuasistatic,
    #[error(
        "stopped after strain step {step} of the quasi-static run (it keeps no checkpoint: \
             run it again with --overwrite)"
    )]
    StoppedQuasistatic { step: u64 },
    #[error("interrupted after step {step} of the {phase:?} run; a checkpoint was written")]
    Interrupted { phase: Phase, step: u64 },
    #[error("cannot resume from this checkpoint: {0}")]
    Checkpoint(String),
    #[error(transparent)]
    Noise(#[from] RanMarsError),
    #[error(transparent)]
    BondTypes(#[from] super::bond_types::BondTypesError),
    #[error("writing the run's output: {0}")]
    Io(#[from] io::Error),
}
