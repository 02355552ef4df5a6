//! The bond types of a run: which spring (K, r0) and which rupture length each bond has, from
//! the scene and what the network's data file states (`Bond Coeffs` by bond type,
//! `[break_stretch_by_type]`, `rest_length = "initial"`).
//!
//! Bonds of the same physics share one run type, whatever their file types: the types are
//! numbered in the order of the file's types (then of the bond list), so a network whose bonds
//! are alike has one type and runs as the generated lattice does. The run types are the kernels'
//! kinds ([`crate::forces::BondList::kind`]), the breaker's per-kind thresholds, and the bond
//! types of the decks written for LAMMPS (type t + 1, one `fix bond/break` each).

use crate::forces::Spring;
use crate::network::Network;
use crate::scene::{RestLength, RunConfig};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use thiserror::Error;

/// One run type: a spring and its rupture length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondType {
    /// The spring: LAMMPS's K (E = K (r - r0)^2, energy / length^2) and r0 (length).
    pub spring: Spring,
    /// Bonds break when longer than this (r0 + lambda, length); `None` when nothing breaks.
    pub break_length: Option<f64>,
    /// The data file's bond types (1-based) whose bonds have this type.
    pub file_types: Vec<u64>,
}

/// The run types of a network's bonds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondTypes {
    /// The types, in order (index = kind).
    pub types: Vec<BondType>,
    /// Each bond's type (index into `types`), in bond-list order.
    pub kind: Vec<u32>,
}

/// A scene that does not fit the network's bond types.
#[derive(Debug, Error, PartialEq)]
pub enum BondTypesError {
    /// `[break_stretch_by_type]` names a type other than 1 for the generated lattice.
    #[error(
        "[break_stretch_by_type] names bond type {bond_type}, but the generated lattice has one \
         bond type, 1"
    )]
    NotALatticeType {
        /// The type named.
        bond_type: u64,
    },
    /// A bond of zero length cannot take its length as rest length.
    #[error("bond {id} has length 0: --rest-length initial needs bonds of non-zero length")]
    ZeroLength {
        /// Its id.
        id: u64,
    },
}

impl BondTypes {
    /// The run types of `network`'s bonds under `cfg`: each file type's spring is its `Bond
    /// Coeffs` line (K, r0), or the scene's (K = mu / 2, r0 = l0) where the file has none; with
    /// `rest_length = initial` each bond's r0 is its length in `network`; each bond breaks
    /// beyond r0 + lambda of its file type. A `[break_stretch_by_type]` entry for a type no bond
    /// has changes nothing (a data file's declared types are checked against it where the file
    /// is read; [`BondTypes::check_lattice_table`] for the generated lattice).
    pub fn of(cfg: &RunConfig, network: &Network) -> Result<BondTypes, BondTypesError> {
        let scene_spring = cfg.spring();
        let spring_of_file_type = |kind: u32| {
            network
                .coeffs
                .get(kind as usize)
                .map_or(scene_spring, |c| Spring {
                    k: c.k,
                    rest_length: c.r0,
                })
        };
        // Bonds by file type, each in list order: the run types follow the file's type order.
        let mut order: Vec<usize> = (0..network.bonds.len()).collect();
        order.sort_by_key(|&b| network.bonds[b].kind);
        let mut types: Vec<BondType> = Vec::new();
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        let mut kind = vec![0u32; network.bonds.len()];
        let mut last: Option<([u64; 3], u32)> = None;
        for b in order {
            let bond = network.bonds[b];
            let mut spring = spring_of_file_type(bond.kind);
            if cfg.rest_length == RestLength::Initial {
                let length = network.bond_length(b);
                if length <= 0.0 {
                    return Err(BondTypesError::ZeroLength { id: bond.id });
                }
                spring.rest_length = length;
            }
            let file_type = bond.kind as u64 + 1;
            let break_length = cfg
                .break_stretch_of(file_type)
                .map(|lambda| spring.rest_length + lambda);
            let key = [
                spring.k.to_bits(),
                spring.rest_length.to_bits(),
                break_length.map_or(u64::MAX, f64::to_bits),
            ];
            // Bonds of one file type mostly share one run type: the last one found is looked
            // at before the map.
            let t = match last {
                Some((k, t)) if k == key => t,
                _ => *index.entry(key).or_insert_with(|| {
                    types.push(BondType {
                        spring,
                        break_length,
                        file_types: Vec::new(),
                    });
                    types.len() as u32 - 1
                }),
            };
            last = Some((key, t));
            let file_types = &mut types[t as usize].file_types;
            if file_types.last() != Some(&file_type) && !file_types.contains(&file_type) {
                file_types.push(file_type);
            }
            kind[b] = t;
        }
        if types.is_empty() {
            // No bonds: the scene's spring, so that a kernel has one.
            types.push(BondType {
                spring: spring_of_file_type(0),
                break_length: cfg
                    .break_stretch_of(1)
                    .map(|l| spring_of_file_type(0).rest_length + l),
                file_types: vec![1],
            });
        }
        Ok(BondTypes { types, kind })
    }

    /// Refuses a `[break_stretch_by_type]` entry for any type but 1 on the generated lattice.
    pub fn check_lattice_table(cfg: &RunConfig) -> Result<(), BondTypesError> {
        match cfg.break_stretch_by_type.keys().find(|&&t| t != 1) {
            Some(&bond_type) => Err(BondTypesError::NotALatticeType { bond_type }),
            None => Ok(()),
        }
    }

    /// Whether every bond is alike (one type).
    pub fn is_uniform(&self) -> bool {
        self.types.len() == 1
    }

    /// The largest spring constant 2 K of the types (energy / length^2).
    pub fn stiffest(&self) -> f64 {
        self.types
            .iter()
            .map(|t| 2.0 * t.spring.k)
            .fold(0.0, f64::max)
    }

    /// The largest rupture stretch (rupture length less rest length) of the types, if bonds
    /// break.
    pub fn largest_stretch(&self) -> Option<f64> {
        self.types
            .iter()
            .map(|t| t.break_length.map(|b| b - t.spring.rest_length))
            .try_fold(0.0f64, |m, s| s.map(|s| m.max(s)))
    }

    /// The springs by kind.
    pub fn springs(&self) -> Vec<Spring> {
        self.types.iter().map(|t| t.spring).collect()
    }

    /// The rupture lengths by kind, if bonds break.
    pub fn break_lengths(&self) -> Option<Vec<f64>> {
        self.types.iter().map(|t| t.break_length).collect()
    }

    /// Gives `network`'s bonds their run types as kinds (the network must be the one these
    /// types were made from).
    pub fn assign(&self, network: &mut Network) {
        for (b, &k) in network.bonds.iter_mut().zip(&self.kind) {
            b.kind = k;
        }
    }

    /// The types of a model made wrong on purpose (the validation of a cross-check): K times
    /// `spring_factor`, and each rupture length r0 + `break_stretch` where it is given.
    pub fn perturbed(&self, spring_factor: f64, break_stretch: Option<f64>) -> BondTypes {
        let mut out = self.clone();
        for t in &mut out.types {
            t.spring.k *= spring_factor;
            if let (Some(x), Some(_)) = (break_stretch, t.break_length) {
                t.break_length = Some(t.spring.rest_length + x);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Harmonic;
    use crate::scene::Scene;

    fn scene(toml: &str) -> RunConfig {
        Scene::from_toml(toml, "s.toml")
            .unwrap()
            .validate()
            .unwrap()
    }

    #[test]
    fn a_generated_lattice_has_one_type_the_scenes_spring() {
        let cfg = scene("size = 8\nmu = 1000\nlambda = 0.03\n");
        let net = Network::triangular(8, 0.7, 1).unwrap();
        let t = BondTypes::of(&cfg, &net).unwrap();
        assert_eq!(t.types.len(), 1);
        assert_eq!(t.types[0].spring.k, 500.0);
        assert_eq!(t.types[0].break_length, Some(1.03));
        assert!(t.kind.iter().all(|&k| k == 0));
    }

    #[test]
    fn file_types_of_one_physics_share_a_type_and_others_get_their_own() {
        let cfg = scene("size = 8\nlambda = 0.03\n[break_stretch_by_type]\n3 = 0.05\n");
        let mut net = Network::triangular(8, 1.0, 1).unwrap();
        for (b, bond) in net.bonds.iter_mut().enumerate() {
            bond.kind = (b % 4) as u32;
        }
        net.coeffs = vec![
            Harmonic { k: 500.0, r0: 1.0 },
            Harmonic { k: 500.0, r0: 1.0 },
            Harmonic { k: 500.0, r0: 1.0 },
            Harmonic { k: 250.0, r0: 1.0 },
        ];
        let t = BondTypes::of(&cfg, &net).unwrap();
        // Types 1 and 2 alike; 3 breaks later; 4 is softer.
        assert_eq!(t.types.len(), 3);
        assert_eq!(t.types[0].file_types, vec![1, 2]);
        assert_eq!(t.types[1].break_length, Some(1.05));
        assert_eq!(t.types[2].spring.k, 250.0);
        assert_eq!(
            t.kind[..4],
            [0, 0, 1, 2],
            "bonds take the type of their file type"
        );
        let beyond = scene("size = 8\n[break_stretch_by_type]\n5 = 0.05\n");
        assert_eq!(BondTypes::of(&beyond, &net).unwrap(), {
            let plain = scene("size = 8\n");
            BondTypes::of(&plain, &net).unwrap()
        });
        assert_eq!(
            BondTypes::check_lattice_table(&beyond),
            Err(BondTypesError::NotALatticeType { bond_type: 5 })
        );
    }

    #[test]
    fn initial_rest_lengths_are_each_bonds_length() {
        let cfg = scene("size = 8\nrest_length = \"initial\"\nlambda = 0.03\n");
        let mut net = Network::triangular(8, 1.0, 1).unwrap();
        net.x[0] += 0.1;
        let t = BondTypes::of(&cfg, &net).unwrap();
        for (b, &k) in t.kind.iter().enumerate() {
            let ty = &t.types[k as usize];
            assert_eq!(ty.spring.rest_length, net.bond_length(b));
            assert_eq!(ty.break_length, Some(net.bond_length(b) + 0.03));
        }
        // The unmoved bonds are alike (length 1 exactly, or the row spacing's sqrt rounding):
        // far fewer types than bonds.
        assert!(t.types.len() > 1 && t.types.len() < 20, "{}", t.types.len());
    }
}
