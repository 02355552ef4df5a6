//! Checkpoints: the complete state of a fracture run between two steps, so that a killed run
//! continues exactly where it was (same doubles, same random numbers, same output bytes).
//!
//! Layout of the bytes (all little-endian):
//! ```text
//! "springnet checkpoint 1\n"                 magic and format version
//! u64 header length, header                 JSON: scene, driver progress, noise state, box,
//!                                           output marks, rebuild scalars, counts n and m
//! f64 x n, y, vx, vy, fx, fy, x_hold, y_hold node columns (the force is part of the Verlet state)
//! f64 x n per integrator column              the integrator's own memory (GJF: previous random
//!                                           force, reported velocity); none in older files
//! u64 x n tags                              atom ids
//! u32 x m bond i, u32 x m bond j, u64 x m bond id   intact bonds in bond-list order
//! u32 x m bond kind                         only when the header lists bond types
//! u64 FNV-1a 64 of everything before it
//! ```
//! Floats in the JSON header round-trip exactly (serde_json's `float_roundtrip`). This module
//! turns state into bytes and back; the run folder writes them atomically.

use super::bond_types::BondType;
use super::engine::KernelKind;
use super::phase::Phase;
use super::rebuild::RebuildState;
use crate::cell::Cell;
use crate::forces::BondList;
use crate::integrate::Nodes;
use crate::noise::NoiseState;
use crate::scene::RunConfig;
use serde::{Deserialize, Serialize};
use thiserror::Error;

const MAGIC: &[u8] = b"springnet checkpoint 1\n";

/// Where the run driver stands, and what it has accumulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Which run of the protocol.
    pub phase: Phase,
    /// Last step done within that run.
    pub step: u64,
    /// Steps done over both runs.
    pub steps_done: u64,
    /// Cumulative broken bonds.
    pub broken_total: u64,
    /// Strain of the check where the network stopped percolating in y.
    pub failure_strain: Option<f64>,
    /// The run stops at the next trace row (failure seen with `until_failure`).
    pub stop_at_next_row: bool,
    /// The network's bonds at the start of the run (before the equilibration).
    pub n_bonds: usize,
    /// Ly at the start of the deformation (length; 0 before it).
    pub ly0: f64,
    /// The y bounds at the start of the deformation (the box schedule is built from them).
    pub deform_y: [f64; 2],
    /// Wall seconds spent stepping so far, over every session of the run.
    pub wall_seconds: f64,
}

impl Progress {
    /// Before the first step.
    pub fn start() -> Self {
        Progress {
            phase: Phase::Equilibrate,
            step: 0,
            steps_done: 0,
            broken_total: 0,
            failure_strain: None,
            stop_at_next_row: false,
            n_bonds: 0,
            ly0: 0.0,
            deform_y: [0.0; 2],
            wall_seconds: 0.0,
        }
    }
}

/// How much of the run's output files a checkpoint covers; a resume truncates them to this.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OutputMarks {
    /// Rows in trace.csv.
    pub trace_rows: u64,
    /// Bytes of trace.csv.
    pub trace_bytes: u64,
    /// Rows in broken.csv.
    pub broken_rows: u64,
    /// Bytes of broken.csv.
    pub broken_bytes: u64,
}

/// The full state of a run between two steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The validated scene (a resume needs no flags).
    pub scene: RunConfig,
    /// Steps between periodic checkpoints (None: only on interrupt).
    pub checkpoint_every: Option<u64>,
    /// The driver's position and accumulators.
    pub progress: Progress,
    /// What the output files held when this was taken (filled by the sink).
    pub outputs: OutputMarks,
    /// The noise generator.
    pub noise: NoiseState,
    /// The current box.
    pub cell: Cell,
    /// Positions, velocities and forces.
    pub nodes: Nodes,
    /// Intact bonds.
    pub bonds: BondList,
    /// Atom ids of the nodes.
    pub tags: Vec<u64>,
    /// LAMMPS's rebuild schedule.
    pub rebuild: RebuildState,
    /// The spring kernel the run chose at its start (a resume keeps it: the choice depends on
    /// the bonds, which breaking changes). `None` in checkpoints of older builds.
    pub kernel: Option<KernelKind>,
    /// The integrator's own per-node memory ([`crate::integrate::Integrator::columns`]).
    pub integrator: Vec<Vec<f64>>,
    /// The vector unit the spring kernels ran on ([`crate::simd::Isa::name`]): a
    /// resume on another one continues the physics but not the same last bits. `None` in
    /// checkpoints of older builds.
    pub vector_unit: Option<String>,
    /// The run's bond types (the bonds' kinds index them), as the run started with them;
    /// `None` in checkpoints of older builds, whose bonds were all the scene's spring.
    pub bond_types: Option<Vec<BondType>>,
}

#[derive(Serialize, Deserialize)]
struct Header {
    scene: RunConfig,
    checkpoint_every: Option<u64>,
    progress: Progress,
    outputs: OutputMarks,
    noise: NoiseState,
    cell_lo: [f64; 2],
    cell_hi: [f64; 2],
    rebuild_ago: u64,
    rebuild_lo_hold: [f64; 2],
    rebuild_hi_hold: [f64; 2],
    rebuild_count: u64,
    #[serde(default)]
    rebuild_largest_move_sq: f64,
    #[serde(default)]
    kernel: Option<KernelKind>,
    /// How many integrator columns follow the node columns.
    #[serde(default)]
    integrator_columns: u64,
    #[serde(default)]
    vector_unit: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bond_types: Option<Vec<BondType>>,
    n_nodes: u64,
    n_bonds: u64,
}

/// A checkpoint that cannot be read.
#[derive(Debug, Error, PartialEq)]
#[error("{file}: {message}")]
pub struct CheckpointError {
    /// The file as given.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Checkpoint {
    /// The bytes of the file.
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = Header {
            scene: self.scene.clone(),
            checkpoint_every: self.checkpoint_every,
            progress: self.progress.clone(),
            outputs: self.outputs.clone(),
            noise: self.noise.clone(),
            cell_lo: self.cell.lo,
            cell_hi: self.cell.hi,
            rebuild_ago: self.rebuild.ago,
            rebuild_lo_hold: self.rebuild.lo_hold,
            rebuild_hi_hold: self.rebuild.hi_hold,
            rebuild_count: self.rebuild.count,
            rebuild_largest_move_sq: self.rebuild.largest_build_move_sq,
            kernel: self.kernel,
            integrator_columns: self.integrator.len() as u64,
            vector_unit: self.vector_unit.clone(),
            bond_types: self.bond_types.clone(),
            n_nodes: self.tags.len() as u64,
            n_bonds: self.bonds.len() as u64,
        };
        let json = serde_json::to_vec(&header).expect("checkpoint header serialises");
        let (n, m) = (self.tags.len(), self.bonds.len());
        let mut out = Vec::with_capacity(MAGIC.len() + 16 + json.len() + 80 * n + 16 * m);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(json.len() as u64).to_le_bytes());
        out.extend_from_slice(&json);
        let nodes = &self.nodes;
        let held = [
            &nodes.x,
            &nodes.y,
            &nodes.vx,
            &nodes.vy,
            &nodes.fx,
            &nodes.fy,
            &self.rebuild.x_hold,
            &self.rebuild.y_hold,
        ];
        for column in held.into_iter().chain(&self.integrator) {
            column
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        }
        self.tags
            .iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        self.bonds
            .i
            .iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        self.bonds
            .j
            .iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        self.bonds
            .id
            .iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        if self.bond_types.is_some() {
            self.bonds
                .kind
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        }
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Reads the bytes of a checkpoint file; `file` names it in errors.
    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Checkpoint, CheckpointError> {
        let fail = |message: String| CheckpointError {
            file: file.to_string(),
            message,
        };
        if !bytes.starts_with(MAGIC) {
            return Err(fail("not a springnet checkpoint (format 1)".into()));
        }
        if bytes.len() < MAGIC.len() + 16 {
            return Err(fail("truncated checkpoint".into()));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
            return Err(fail("checksum mismatch: the checkpoint is damaged".into()));
        }
        let mut reader = Reader {
            bytes: &body[MAGIC.len()..],
        };
        let header_len = reader
            .u64s(1)
            .map(|v| v[0])
            .ok_or_else(|| fail("truncated checkpoint".into()))?;
        let json = reader
            .take(header_len)
            .ok_or_else(|| fail("truncated checkpoint header".into()))?;
        let h: Header = serde_json::from_slice(json)
            .map_err(|e| fail(format!("bad checkpoint header: {e}")))?;
        // An edited header must not reach the run: a zero interval would divide by zero.
        h.scene.check().map_err(|e| fail(format!("scene: {e}")))?;
        if h.checkpoint_every == Some(0) {
            return Err(fail(
                "checkpoint_every = 0: must be at least 1 step (or null)".into(),
            ));
        }
        let (n, m) = (h.n_nodes, h.n_bonds);
        let short = || {
            fail(format!(
                "checkpoint shorter than its {n} nodes and {m} bonds"
            ))
        };
        if h.integrator_columns > 16 {
            return Err(fail(format!(
                "{} integrator columns: no integrator keeps more than 9",
                h.integrator_columns
            )));
        }
        let mut columns = Vec::with_capacity(8);
        for _ in 0..8 {
            columns.push(reader.f64s(n).ok_or_else(short)?);
        }
        let mut integrator = Vec::new();
        for _ in 0..h.integrator_columns {
            integrator.push(reader.f64s(n).ok_or_else(short)?);
        }
        let tags = reader.u64s(n).ok_or_else(short)?;
        let i = reader.u32s(m).ok_or_else(short)?;
        let j = reader.u32s(m).ok_or_else(short)?;
        let id = reader.u64s(m).ok_or_else(short)?;
        let kind = match &h.bond_types {
            Some(types) if types.is_empty() => {
                return Err(fail("the header lists no bond types".into()));
            }
            Some(types) => {
                let kind = reader.u32s(m).ok_or_else(short)?;
                if kind.iter().any(|&k| k as usize >= types.len()) {
                    return Err(fail(format!(
                        "a bond has a kind beyond the {} bond types of the header",
                        types.len()
                    )));
                }
                kind
            }
            None => vec![0; i.len()],
        };
        if !reader.bytes.is_empty() {
            return Err(fail("trailing bytes after the bonds".into()));
        }
        if i.iter().chain(&j).any(|&k| k as u64 >= n) {
            return Err(fail("a bond refers to a node that does not exist".into()));
        }
        let mut columns = columns.into_iter();
        let mut next = || columns.next().expect("eight columns");
        let nodes = Nodes {
            x: next(),
            y: next(),
            vx: next(),
            vy: next(),
            fx: next(),
            fy: next(),
        };
        let (x_hold, y_hold) = (next(), next());
        Ok(Checkpoint {
            scene: h.scene,
            checkpoint_every: h.checkpoint_every,
            progress: h.progress,
            outputs: h.outputs,
            noise: h.noise,
            cell: Cell::from_bounds(h.cell_lo, h.cell_hi),
            nodes,
            bonds: BondList { i, j, id, kind },
            tags,
            rebuild: RebuildState {
                ago: h.rebuild_ago,
                x_hold,
                y_hold,
                lo_hold: h.rebuild_lo_hold,
                hi_hold: h.rebuild_hi_hold,
                count: h.rebuild_count,
                largest_build_move_sq: h.rebuild_largest_move_sq,
            },
            kernel: h.kernel,
            vector_unit: h.vector_unit,
            integrator,
            bond_types: h.bond_types,
        })
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, len: u64) -> Option<&'a [u8]> {
        let len = usize::try_from(len).ok()?;
        if len > self.bytes.len() {
            return None;
        }
        let (head, rest) = self.bytes.split_at(len);
        self.bytes = rest;
        Some(head)
    }

    fn words<const W: usize, T>(&mut self, count: u64, from: fn([u8; W]) -> T) -> Option<Vec<T>> {
        let raw = self.take(count.checked_mul(W as u64)?)?;
        Some(
            raw.chunks_exact(W)
                .map(|c| from(c.try_into().expect("chunk of W bytes")))
                .collect(),
        )
    }

    fn f64s(&mut self, count: u64) -> Option<Vec<f64>> {
        self.words(count, f64::from_le_bytes)
    }

    fn u64s(&mut self, count: u64) -> Option<Vec<u64>> {
        self.words(count, u64::from_le_bytes)
    }

    fn u32s(&mut self, count: u64) -> Option<Vec<u32>> {
        self.words(count, u32::from_le_bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Network;
    use crate::scene::Scene;

    fn sample() -> Checkpoint {
        let net = Network::triangular(4, 0.8, 2).unwrap();
        let scene = Scene {
            size: Some(4),
            ..Default::default()
        }
        .validate()
        .unwrap();
        let n = net.n_nodes();
        let mut nodes = Nodes::new(net.x.clone(), net.y.clone(), vec![0.1; n], vec![-0.2; n]);
        nodes.fx[1] = 1.0 / 3.0;
        Checkpoint {
            scene,
            checkpoint_every: Some(500),
            progress: Progress {
                failure_strain: Some(0.1 + 0.2),
                ..Progress::start()
            },
            outputs: OutputMarks {
                trace_rows: 3,
                trace_bytes: 120,
                broken_rows: 0,
                broken_bytes: 0,
            },
            noise: crate::noise::RanMars::new(7).unwrap().state(),
            cell: Cell::from_bounds([0.0, -0.1], [4.0, 3.7]),
            nodes,
            bonds: BondList::from_bonds(&net.bonds),
            tags: net.tags.clone(),
            rebuild: RebuildState {
                ago: 3,
                x_hold: net.x.clone(),
                y_hold: net.y.clone(),
                lo_hold: [0.0; 2],
                hi_hold: [4.0, 3.5],
                count: 9,
                largest_build_move_sq: 0.25,
            },
            kernel: Some(KernelKind::Lattice),
            integrator: vec![vec![0.5; n], vec![-1.0 / 3.0; n]],
            vector_unit: Some("avx2".into()),
            bond_types: None,
        }
    }

    #[test]
    fn bytes_round_trip_exactly() {
        let cp = sample();
        assert_eq!(Checkpoint::from_bytes(&cp.to_bytes(), "c").unwrap(), cp);
    }

    #[test]
    fn bond_types_and_kinds_round_trip_and_a_kind_beyond_them_is_refused() {
        let mut cp = sample();
        let spring = |k| crate::forces::Spring {
            k,
            rest_length: 1.1,
        };
        cp.bond_types = Some(vec![
            BondType {
                spring: spring(500.0),
                break_length: Some(1.13),
                file_types: vec![1],
            },
            BondType {
                spring: spring(0.1 + 0.2),
                break_length: Some(1.1 + 0.05),
                file_types: vec![2, 3],
            },
        ]);
        cp.bonds.kind = (0..cp.bonds.len() as u32).map(|b| b % 2).collect();
        assert_eq!(Checkpoint::from_bytes(&cp.to_bytes(), "c").unwrap(), cp);
        cp.bonds.kind[0] = 2;
        let e = Checkpoint::from_bytes(&cp.to_bytes(), "c").unwrap_err();
        assert!(e.message.contains("beyond the 2 bond types"), "{e}");
    }

    #[test]
    fn damaged_or_truncated_checkpoints_are_refused() {
        let bytes = sample().to_bytes();
        for len in [0, 10, MAGIC.len() + 3, bytes.len() / 2, bytes.len() - 1] {
            assert!(
                Checkpoint::from_bytes(&bytes[..len], "c").is_err(),
                "length {len}"
            );
        }
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 1;
        let e = Checkpoint::from_bytes(&flipped, "c").unwrap_err();
        assert!(e.message.contains("checksum"), "{e}");
    }
}
