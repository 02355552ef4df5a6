//! Protocols: what happens to the box and the bonds during a run. The fracture and unbreakable
//! runs (equilibrate, then extend along y) live in [`fracture`]; their pieces are the engine's
//! timestep ([`engine`]), the deformation ([`deform`]), rupture ([`breaking`]) and LAMMPS's
//! rebuild schedule ([`rebuild`]).

pub mod bond_types;
pub mod breaking;
pub mod checkpoint;
pub mod deform;
pub mod engine;
pub mod fracture;
pub mod modulus;
pub mod observers;
pub mod outcome;
pub mod phase;
pub mod rebuild;
pub mod sink;
pub mod stability;
pub mod tap;
