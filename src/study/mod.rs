//! The studies built on runs: parameter sweeps ([`sweep`]), the speed-accuracy ladder of the
//! integrators ([`accuracy`]), finite-size fits ([`fit_size`]) and the descriptors of a finished
//! run folder recomputed from its files ([`folder_analysis`]); the stress ratio sigma / sigma_ath
//! of unbreakable networks ([`stress_ratio`]); figure 2's table, power-law fits and rescaling
//! over a grid of modulus points ([`elasticity`]); the paper's figure grids ([`paper`]).

pub mod accuracy;
pub mod bench;
pub mod elasticity;
pub mod fit_size;
pub mod folder_analysis;
pub mod machine;
pub mod modulus_point;
pub mod paper;
pub mod stress_ratio;
pub mod sweep;

use serde::{Deserialize, Serialize};

/// Which solver runs a study's runs (a sweep's, a modulus point's, a reproduced figure's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// The native solver.
    Native,
    /// LAMMPS on the generated deck.
    Lammps,
}
