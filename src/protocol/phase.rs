//! The two runs of a protocol, as LAMMPS's two `run` commands: the equilibration at the rest box
//! and the deformation. Steps are counted from the start of each.

/// Which run of the protocol a snapshot comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// The equilibration at the rest box (steps counted from its start).
    Equilibrate,
    /// The deformation (step 0 = its start).
    Deform,
}
