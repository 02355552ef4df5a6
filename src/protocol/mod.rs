//! Protocols: what happens to the box and the bonds during a run. The fracture and unbreakable
//! runs (equilibrate, then extend along y) live in [`fracture`]; their pieces are the engine's
//! timestep ([`engine`]), the deformation ([`deform`]), rupture ([`breaking`]) and LAMMPS's
//! rebuild schedule ([`rebuild`]). The athermal quasi-static protocol (strain steps, each
//! followed by a FIRE minimisation and the rupture rule) is [`aqs`], its minimiser [`fire`].

pub mod aqs;
pub mod bond_types;
pub mod breaking;
pub mod checkpoint;
pub mod deform;
pub mod engine;
pub mod fire;
pub mod fracture;
pub mod modulus;
pub mod observers;
pub mod outcome;
pub mod phase;
pub mod rebuild;
pub mod sink;
pub mod stability;
pub mod tap;
