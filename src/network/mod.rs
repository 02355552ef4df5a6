//! The spring network: node positions, initial velocities, bonds and box, with the diluted
//! triangular lattice of the paper, percolation and pruning.
//!
//! Node order and bond order matter: they are LAMMPS's atom order and bond-list order, so they fix
//! which node receives which random numbers and how forces are summed. A generated lattice numbers
//! node (i, j) as `j * L + i` (row-major, as the `Atoms` section of the deck); each node owns, in
//! this order, the bond to its right neighbour, to its upper-left and to its upper-right neighbour.

pub mod geometry;

use crate::cell::Cell;
use crate::units::{REST_LENGTH, ROW_SPACING};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// One spring between node `i` (LAMMPS's atom1, the atom that stores the bond) and node `j`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bond {
    /// Index of the storing node (atom1 of the `Bonds` line).
    pub i: u32,
    /// Index of the other node (atom2).
    pub j: u32,
    /// Bond id as in the data file (1-based); generated lattices number bonds 1.. in order.
    pub id: u64,
    /// The bond's type, 0-based (a data file's bond type minus 1); 0 in generated lattices.
    pub kind: u32,
}

/// A spring as LAMMPS's `bond_style harmonic` states it: E = K (r - r0)^2, so the spring
/// constant is 2 K.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Harmonic {
    /// K (energy / length^2), LAMMPS's convention: half the spring constant.
    pub k: f64,
    /// Rest length r0 (length).
    pub r0: f64,
}

/// A network ready to simulate: nodes in LAMMPS atom order, bonds in LAMMPS bond-list order.
#[derive(Clone, Debug)]
pub struct Network {
    /// The periodic box at rest (length units).
    pub cell: Cell,
    /// Node x coordinates (length units).
    pub x: Vec<f64>,
    /// Node y coordinates (length units).
    pub y: Vec<f64>,
    /// Initial velocities (length / tau); zero for generated lattices.
    pub vx: Vec<f64>,
    /// Initial velocities (length / tau).
    pub vy: Vec<f64>,
    /// Atom ids (LAMMPS tags, 1-based).
    pub tags: Vec<u64>,
    /// Bonds in bond-list order.
    pub bonds: Vec<Bond>,
    /// The spring of each bond type (index = [`Bond::kind`]) where a data file states them;
    /// empty: every bond is the scene's spring (K = mu / 2, r0 = l0).
    pub coeffs: Vec<Harmonic>,
}

/// Invalid lattice parameters.
#[derive(Debug, Error, PartialEq)]
pub enum LatticeError {
    #[error("--size {0}: the periodic triangular lattice needs an even L of at least 4")]
    BadSize(usize),
    #[error("--p {0}: the bond probability must lie in [0, 1]")]
    BadProbability(f64),
}

impl Network {
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.x.len()
    }

    /// Whether any initial velocity is non-zero.
    pub fn has_velocities(&self) -> bool {
        self.vx.iter().chain(self.vy.iter()).any(|&v| v != 0.0)
    }

    /// The periodic triangular lattice of L x L nodes with each of its 3 L^2 bonds kept
    /// independently with probability `p`, drawn from ChaCha8 seeded with `seed` (one uniform per
    /// candidate bond, in bond order), so the same seed gives the same network on every machine.
    pub fn triangular(size: usize, p: f64, seed: u64) -> Result<Network, LatticeError> {
        if size < 4 || !size.is_multiple_of(2) {
            return Err(LatticeError::BadSize(size));
        }
        if !(0.0..=1.0).contains(&p) {
            return Err(LatticeError::BadProbability(p));
        }
        let l = size;
        let n = l * l;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = Vec::with_capacity(n);
        let mut y = Vec::with_capacity(n);
        for j in 0..l {
            for i in 0..l {
                x.push(i as f64 * REST_LENGTH + if j % 2 == 1 { 0.5 * REST_LENGTH } else { 0.0 });
                y.push(j as f64 * ROW_SPACING * REST_LENGTH);
            }
        }
        let index = |i: usize, j: usize| ((j % l) * l + (i % l)) as u32;
        let mut bonds = Vec::with_capacity((3.0 * n as f64 * p) as usize + 16);
        for j in 0..l {
            for i in 0..l {
                // Rows with odd j are shifted right by half a spacing.
                let (upper_left, upper_right) = if j % 2 == 0 {
                    (index(i + l - 1, j + 1), index(i, j + 1))
                } else {
                    (index(i, j + 1), index(i + 1, j + 1))
                };
                for partner in [index(i + 1, j), upper_left, upper_right] {
                    if rng.gen::<f64>() < p {
                        let id = bonds.len() as u64 + 1;
                        bonds.push(Bond {
                            i: index(i, j),
                            j: partner,
                            id,
                            kind: 0,
                        });
                    }
                }
            }
        }
        Ok(Network {
            cell: Cell::new(l as f64 * REST_LENGTH, l as f64 * ROW_SPACING * REST_LENGTH),
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            tags: (1..=n as u64).collect(),
            x,
            y,
            bonds,
            coeffs: Vec::new(),
        })
    }

    /// Number of bonds at each node.
    pub fn degrees(&self) -> Vec<u32> {
        degrees(self.n_nodes(), &self.bonds)
    }
}

/// Number of bonds at each of `n` nodes.
pub fn degrees(n: usize, bonds: &[Bond]) -> Vec<u32> {
    let mut deg = vec![0u32; n];
    for b in bonds {
        deg[b.i as usize] += 1;
        deg[b.j as usize] += 1;
    }
    deg
}

/// Integer image shift (sx, sy) that the minimum-image convention applies to bond (i, j): the
/// bond vector is (x_i - x_j) - s L.
fn image_shift(cell: &Cell, x: &[f64], y: &[f64], b: &Bond) -> (i64, i64) {
    image_shift_of(cell, x, y, b.i as usize, b.j as usize)
}

fn image_shift_of(cell: &Cell, x: &[f64], y: &[f64], i: usize, j: usize) -> (i64, i64) {
    let (dx, dy) = cell.displacement(x[i], y[i], x[j], y[j]);
    // The nearest integer, half away from zero (as f64::round, without a libm call: the
    // values are within rounding of an integer).
    let nearest = |v: f64| (v + 0.5f64.copysign(v)) as i64;
    (
        nearest(((x[i] - x[j]) - dx) * cell.inv[0]),
        nearest(((y[i] - y[j]) - dy) * cell.inv[1]),
    )
}

/// Connected clusters and their periodic wrapping.
#[derive(Clone, Debug)]
pub struct Clusters {
    /// Cluster label of each node (nodes without bonds form their own cluster).
    pub label: Vec<u32>,
    /// For each cluster: does it wrap around the periodic box in x, in y.
    pub wraps: Vec<[bool; 2]>,
}

impl Clusters {
    /// Whether any cluster wraps in y, i.e. the network percolates along the pulling axis.
    pub fn percolates_y(&self) -> bool {
        self.wraps.iter().any(|w| w[1])
    }
}

/// Labels the connected clusters and finds which wrap the torus: a breadth-first search that
/// gives each node an image offset; a bond that closes a loop with a non-zero net offset shows a
/// loop around the box.
pub fn clusters(cell: &Cell, x: &[f64], y: &[f64], bonds: &[Bond]) -> Clusters {
    let n = x.len();
    let mut adjacency_start = vec![0usize; n + 1];
    for b in bonds {
        adjacency_start[b.i as usize + 1] += 1;
        adjacency_start[b.j as usize + 1] += 1;
    }
    for k in 0..n {
        adjacency_start[k + 1] += adjacency_start[k];
    }
    let mut fill = adjacency_start.clone();
    // (neighbour, shift to add to the neighbour's offset)
    let mut adjacency = vec![(0u32, 0i64, 0i64); adjacency_start[n]];
    for b in bonds {
        let (sx, sy) = image_shift(cell, x, y, b);
        // x_i - x_j - s L is the short vector, so image(j) = image(i) + s.
        adjacency[fill[b.i as usize]] = (b.j, sx, sy);
        fill[b.i as usize] += 1;
        adjacency[fill[b.j as usize]] = (b.i, -sx, -sy);
        fill[b.j as usize] += 1;
    }
    let unset = u32::MAX;
    let mut label = vec![unset; n];
    let mut offset = vec![(0i64, 0i64); n];
    let mut wraps = Vec::new();
    let mut queue = Vec::new();
    for start in 0..n {
        if label[start] != unset {
            continue;
        }
        let cluster = wraps.len() as u32;
        let mut wrap = [false; 2];
        label[start] = cluster;
        offset[start] = (0, 0);
        queue.clear();
        queue.push(start);
        while let Some(a) = queue.pop() {
            for &(b, sx, sy) in &adjacency[adjacency_start[a]..adjacency_start[a + 1]] {
                let b = b as usize;
                let expected = (offset[a].0 + sx, offset[a].1 + sy);
                if label[b] == unset {
                    label[b] = cluster;
                    offset[b] = expected;
                    queue.push(b);
                } else {
                    wrap[0] |= offset[b].0 != expected.0;
                    wrap[1] |= offset[b].1 != expected.1;
                }
            }
        }
        wraps.push(wrap);
    }
    Clusters { label, wraps }
}

/// Whether some cluster wraps the box in y (the network percolates along the pulling axis), as
/// [`clusters`]`(..).percolates_y()` but lean enough to run after every break check: a
/// union-find that keeps each node's image offset relative to its root (12 bytes per node, no
/// adjacency), where a bond inside one cluster with a non-zero net y offset closes a loop
/// around the box. Bonds are the columns (i[k], j[k]).
pub fn percolates_y(cell: &Cell, x: &[f64], y: &[f64], i: &[u32], j: &[u32]) -> bool {
    let n = x.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    // Image of a node minus the image of its parent.
    let mut offset = vec![[0i32; 2]; n];
    let mut wraps_y = vec![false; n];
    let find = |parent: &mut [u32], offset: &mut [[i32; 2]], a: usize| -> (usize, [i32; 2]) {
        let (mut root, mut total) = (a, [0i32; 2]);
        while parent[root] as usize != root {
            total = [total[0] + offset[root][0], total[1] + offset[root][1]];
            root = parent[root] as usize;
        }
        // Path compression: every node on the way points at the root, with its own offset.
        let (mut k, mut to_root) = (a, total);
        while parent[k] as usize != root && k != root {
            let (next, own) = (parent[k] as usize, offset[k]);
            parent[k] = root as u32;
            offset[k] = to_root;
            to_root = [to_root[0] - own[0], to_root[1] - own[1]];
            k = next;
        }
        (root, total)
    };
    for (&a, &b) in i.iter().zip(j) {
        let (a, b) = (a as usize, b as usize);
        let (sx, sy) = image_shift_of(cell, x, y, a, b);
        let shift = [sx as i32, sy as i32];
        // image(b) = image(a) + shift.
        let (ra, oa) = find(&mut parent, &mut offset, a);
        let (rb, ob) = find(&mut parent, &mut offset, b);
        if ra == rb {
            wraps_y[ra] |= oa[1] + shift[1] != ob[1];
        } else {
            parent[rb] = ra as u32;
            offset[rb] = [oa[0] + shift[0] - ob[0], oa[1] + shift[1] - ob[1]];
            wraps_y[ra] |= wraps_y[rb];
        }
    }
    (0..n).any(|k| parent[k] as usize == k && wraps_y[k])
}

/// Result of pruning: which nodes and bonds of the original network remain.
#[derive(Clone, Debug, PartialEq)]
pub struct Pruned {
    /// Indices of the kept nodes, in original order.
    pub nodes: Vec<usize>,
    /// Indices (into the original bond list) of the kept bonds, in original order.
    pub bonds: Vec<usize>,
}

/// Prunes a network for the linear-modulus protocol: removes nodes with a single bond until none
/// is left, then keeps only the clusters that wrap in y (the load-bearing, percolating part).
pub fn prune(cell: &Cell, x: &[f64], y: &[f64], bonds: &[Bond]) -> Pruned {
    let n = x.len();
    let mut alive_bond = vec![true; bonds.len()];
    let mut deg = degrees(n, bonds);
    let mut incident: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, b) in bonds.iter().enumerate() {
        incident[b.i as usize].push(k);
        incident[b.j as usize].push(k);
    }
    let mut stack: Vec<usize> = (0..n).filter(|&a| deg[a] == 1).collect();
    while let Some(a) = stack.pop() {
        if deg[a] != 1 {
            continue;
        }
        let k = *incident[a]
            .iter()
            .find(|&&k| alive_bond[k])
            .expect("degree 1 has a live bond");
        alive_bond[k] = false;
        let other = if bonds[k].i as usize == a {
            bonds[k].j
        } else {
            bonds[k].i
        } as usize;
        deg[a] = 0;
        deg[other] -= 1;
        if deg[other] == 1 {
            stack.push(other);
        }
    }
    let live: Vec<Bond> = bonds
        .iter()
        .zip(&alive_bond)
        .filter(|(_, &a)| a)
        .map(|(b, _)| *b)
        .collect();
    let cl = clusters(cell, x, y, &live);
    let keep_node = |a: usize| deg[a] > 0 && cl.wraps[cl.label[a] as usize][1];
    Pruned {
        nodes: (0..n).filter(|&a| keep_node(a)).collect(),
        bonds: (0..bonds.len())
            .filter(|&k| alive_bond[k] && keep_node(bonds[k].i as usize))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lean_percolation_check_agrees_with_the_cluster_labels() {
        let (mut yes, mut no) = (0, 0);
        for seed in 0..60 {
            let p = 0.30 + 0.15 * (seed % 6) as f64 / 5.0;
            let mut net = Network::triangular(16, p, seed).unwrap();
            // Jiggle and wrap, as positions are after rebuilds.
            for k in 0..net.n_nodes() {
                let jiggle = 0.3 * (((k as u64 * 7919 + seed) % 101) as f64 / 101.0 - 0.5);
                net.x[k] = net.cell.wrap(0, net.x[k] + jiggle);
                net.y[k] = net.cell.wrap(1, net.y[k] - jiggle);
            }
            let bonds = crate::forces::BondList::from_bonds(&net.bonds);
            let want = clusters(&net.cell, &net.x, &net.y, &net.bonds).percolates_y();
            assert_eq!(
                percolates_y(&net.cell, &net.x, &net.y, &bonds.i, &bonds.j),
                want,
                "seed {seed}, p {p}"
            );
            if want {
                yes += 1
            } else {
                no += 1
            }
        }
        assert!(
            yes > 5 && no > 5,
            "both outcomes should occur: {yes} percolating, {no} not"
        );
    }

    #[test]
    fn full_lattice_has_three_bonds_per_node_and_degree_six() {
        let net = Network::triangular(8, 1.0, 1).unwrap();
        assert_eq!(net.bonds.len(), 3 * 64);
        assert!(net.degrees().iter().all(|&d| d == 6));
        for b in &net.bonds {
            let (i, j) = (b.i as usize, b.j as usize);
            let (dx, dy) = net
                .cell
                .displacement(net.x[i], net.y[i], net.x[j], net.y[j]);
            assert!(((dx * dx + dy * dy).sqrt() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn same_seed_same_network_and_other_seed_other_network() {
        let a = Network::triangular(16, 0.65, 7).unwrap();
        let b = Network::triangular(16, 0.65, 7).unwrap();
        let c = Network::triangular(16, 0.65, 8).unwrap();
        assert_eq!(a.bonds, b.bonds);
        assert_ne!(a.bonds, c.bonds);
    }

    #[test]
    fn invalid_sizes_and_probabilities_are_rejected() {
        assert_eq!(
            Network::triangular(5, 0.5, 1).unwrap_err(),
            LatticeError::BadSize(5)
        );
        assert_eq!(
            Network::triangular(2, 0.5, 1).unwrap_err(),
            LatticeError::BadSize(2)
        );
        assert!(Network::triangular(4, 1.5, 1).is_err());
        assert!(Network::triangular(4, f64::NAN, 1).is_err());
    }

    #[test]
    fn full_lattice_wraps_both_ways_and_empty_does_not() {
        let full = Network::triangular(6, 1.0, 1).unwrap();
        let cl = clusters(&full.cell, &full.x, &full.y, &full.bonds);
        assert_eq!(cl.wraps, vec![[true, true]]);
        let empty = Network::triangular(6, 0.0, 1).unwrap();
        let cl = clusters(&empty.cell, &empty.x, &empty.y, &empty.bonds);
        assert!(!cl.percolates_y());
        assert_eq!(cl.wraps.len(), 36);
    }

    #[test]
    fn a_single_vertical_chain_wraps_in_y_only() {
        // Column of nodes i = 0 in an 8 x 8 lattice, joined by upper-right / upper-left bonds.
        let full = Network::triangular(8, 1.0, 1).unwrap();
        let chain: Vec<Bond> = full
            .bonds
            .iter()
            .copied()
            .filter(|b| {
                let (xi, xj) = (full.x[b.i as usize], full.x[b.j as usize]);
                b.i / 8 != b.j / 8 && xi.max(xj) < 0.6
            })
            .collect();
        let cl = clusters(&full.cell, &full.x, &full.y, &chain);
        assert!(cl.percolates_y());
        assert!(!cl.wraps.iter().any(|w| w[0]));
        // Remove one link: no more wrapping.
        let cut: Vec<Bond> = chain[1..].to_vec();
        assert!(!clusters(&full.cell, &full.x, &full.y, &cut).percolates_y());
    }

    #[test]
    fn pruning_removes_dangling_chains_and_non_wrapping_clusters() {
        let full = Network::triangular(8, 1.0, 1).unwrap();
        let mut bonds = full.bonds.clone();
        // Add nothing; full lattice prunes to itself.
        let pruned = prune(&full.cell, &full.x, &full.y, &bonds);
        assert_eq!(pruned.nodes.len(), 64);
        assert_eq!(pruned.bonds.len(), bonds.len());
        // Isolate node 0 except one bond: it dangles and must go, with its bond.
        let keep_one = bonds.iter().position(|b| b.i == 0 || b.j == 0).unwrap();
        bonds = bonds
            .iter()
            .enumerate()
            .filter(|(k, b)| *k == keep_one || (b.i != 0 && b.j != 0))
            .map(|(_, b)| *b)
            .collect();
        let pruned = prune(&full.cell, &full.x, &full.y, &bonds);
        assert_eq!(pruned.nodes.len(), 63);
        assert!(!pruned.nodes.contains(&0));
        assert_eq!(pruned.bonds.len(), bonds.len() - 1);
    }
}
