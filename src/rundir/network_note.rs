//! `network.json`: which network a run ran when it was not the generated lattice its scene
//! describes (a `--network FILE` run). Written into the run folder before the run starts, with
//! `network.data` (the network at the start); summary.json carries it as `network`, so a resumed
//! run keeps it.

use crate::observe::files::write_atomic;
use serde::{Deserialize, Serialize};
use std::io;
use std::path::Path;

/// The note's file in a run folder.
pub const NETWORK_NOTE_FILE: &str = "network.json";

/// The network at the start of a run, as a LAMMPS data file (atom_style bond) that LAMMPS and
/// OVITO read.
pub const NETWORK_DATA_FILE: &str = "network.data";

/// A network read from a file: where it came from and what it held. The scene's size, p and
/// seed do not describe it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetworkNote {
    /// "file": a LAMMPS data file.
    pub source: String,
    /// The file's path as given.
    pub path: String,
    /// SHA-256 of the file's bytes (hex).
    pub sha256: String,
    /// Nodes.
    pub n_nodes: usize,
    /// Bonds in the file.
    pub n_bonds: usize,
    /// Box bounds [[xlo, xhi], [ylo, yhi]] (length units).
    pub box_bounds: [[f64; 2]; 2],
    /// Atom types in the file (all of mass `mass`).
    #[serde(default = "one")]
    pub atom_types: usize,
    /// The mass of every node (mass units).
    #[serde(default = "unit_mass")]
    pub mass: f64,
    /// The springs per bond type, `bond_style harmonic`: type, K (E = K (r - r0)^2, so the
    /// spring constant is 2 K) and r0. From the file's Bond Coeffs, or the scene's when it has
    /// none.
    pub bond_types: Vec<BondType>,
}

fn one() -> usize {
    1
}

fn unit_mass() -> f64 {
    crate::units::MASS
}

/// One bond type's harmonic coefficients.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondType {
    /// Bond type.
    #[serde(rename = "type")]
    pub bond_type: u64,
    /// K (energy / length^2), E = K (r - r0)^2.
    pub k: f64,
    /// Rest length (length units).
    pub r0: f64,
    /// Whether the file gave them (false: the scene's mu / 2 and l0 = 1).
    pub from_file: bool,
}

/// Writes `DIR/network.json`.
pub fn write_network_note(dir: &Path, note: &NetworkNote) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let text = serde_json::to_string_pretty(note).expect("the note serialises") + "\n";
    write_atomic(&dir.join(NETWORK_NOTE_FILE), text.as_bytes())
}

/// Reads `DIR/network.json`; `None` when the folder has none (a generated lattice).
pub fn read_network_note(dir: &Path) -> Result<Option<NetworkNote>, String> {
    let path = dir.join(NETWORK_NOTE_FILE);
    match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| format!("{}:{}: {e}", path.display(), e.line())),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}
