//! The fast spring kernel: bond forces in one vectorisable pass over the bonds, then each node
//! sums its bonds' forces in a fixed order (its bonds by list position). No scatter, so the bond
//! pass and the node pass split over threads, and the result does not depend on the thread count.
//! The sums run in another order than LAMMPS's, and the bond pass avoids the divider
//! ([`super::bond_pass`]), so forces differ from [`super::springs`] in the last bits; the exact
//! LAMMPS mirror (`--noise lammps`) keeps [`super::springs`].

use super::bond_pass::{gathered, gathered_by_kind, BondConsts};
use super::{BondList, Spring};
use crate::cell::Cell;
use crate::parallel::{Shared, Threads};
use crate::simd::Isa;

/// Per-bond forces and the node-to-bond incidence, allocated once and reindexed after breaks.
/// It keeps its own copy of the bond ends it indexed, so the forces always come from the bonds
/// the incidence describes.
#[derive(Clone, Debug, Default)]
pub struct GatherForces {
    /// (dx, dy) fbond of each bond: the force on its storing node i (the partner gets minus
    /// it); one extra zero pair at the end that padding points to.
    p: Vec<[f64; 2]>,
    /// The storing and partner node of each indexed bond.
    bi: Vec<u32>,
    bj: Vec<u32>,
    /// The spring kind of each indexed bond.
    kind: Vec<u32>,
    /// The constants of each spring kind for the current box (reused, not reallocated).
    consts: Vec<BondConsts>,
    /// Each node's bonds as `bond << 1 | is_partner`, in list order.
    incidence: Incidence,
    n_nodes: usize,
}

/// Node n's bond entries.
#[derive(Clone, Debug)]
enum Incidence {
    /// incident[n * stride..(n + 1) * stride], padded with the zero entry: a fixed trip count,
    /// so no branch depends on the dilution. For networks whose largest degree is small.
    Padded { stride: usize, incident: Vec<u32> },
    /// incident[start[n]..start[n + 1]]: for networks with a hub, where a padded table of
    /// nodes x largest degree would not fit (one atom of 1e5 bonds among 1e5 atoms: 40 GB).
    Compact {
        start: Vec<usize>,
        incident: Vec<u32>,
    },
}

impl Default for Incidence {
    fn default() -> Self {
        Incidence::Padded {
            stride: 0,
            incident: Vec::new(),
        }
    }
}

/// The largest degree that gets a padded table (the triangular lattice has 6).
const PADDED_MAX_DEGREE: usize = 12;

impl GatherForces {
    /// The workspace for `n_nodes` nodes and `bonds`.
    pub fn new(n_nodes: usize, bonds: &BondList) -> Self {
        let mut g = GatherForces {
            n_nodes,
            ..Default::default()
        };
        g.reindex(bonds);
        g
    }

    /// Rebuilds the incidence after bonds were removed. Panics if a bond names a node beyond
    /// the node count (the kernels rely on it).
    pub fn reindex(&mut self, bonds: &BondList) {
        let n = self.n_nodes;
        let mut degree = vec![0usize; n];
        for (&i, &j) in bonds.i.iter().zip(&bonds.j) {
            assert!(
                (i as usize) < n && (j as usize) < n,
                "bond ({i}, {j}) names a node beyond {n}"
            );
            degree[i as usize] += 1;
            degree[j as usize] += 1;
        }
        let largest = degree.iter().copied().max().unwrap_or(0);
        let pad = (bonds.len() as u32) << 1;
        // A padded table keeps its stride once chosen unless a node outgrows it (bonds only
        // ever go away); a hub makes the table compact for good.
        let stride = match &self.incidence {
            Incidence::Padded { stride, .. } => {
                Some(largest.max(*stride).max(1)).filter(|&s| s <= PADDED_MAX_DEGREE)
            }
            Incidence::Compact { .. } => None,
        };
        let start: Vec<usize> = match stride {
            Some(s) => (0..=n).map(|k| k * s).collect(),
            None => std::iter::once(0)
                .chain(degree.iter().scan(0, |end, &d| {
                    *end += d;
                    Some(*end)
                }))
                .collect(),
        };
        let mut incident = vec![pad; start[n]];
        degree.fill(0);
        for (k, (&i, &j)) in bonds.i.iter().zip(&bonds.j).enumerate() {
            for (node, end) in [(i as usize, 0), (j as usize, 1)] {
                incident[start[node] + degree[node]] = ((k as u32) << 1) | end;
                degree[node] += 1;
            }
        }
        self.incidence = match stride {
            Some(stride) => Incidence::Padded { stride, incident },
            None => Incidence::Compact { start, incident },
        };
        self.bi.clone_from(&bonds.i);
        self.bj.clone_from(&bonds.j);
        self.kind.clone_from(&bonds.kind);
        self.p.resize(bonds.len() + 1, [0.0; 2]);
        self.p[bonds.len()] = [0.0; 2];
    }

    /// Whether the workspace was indexed for a bond list of this length (bonds change only
    /// by removal, so the count tells whether it is current).
    pub fn matches(&self, bonds: &BondList) -> bool {
        self.p.len() == bonds.len() + 1
    }

    /// Spring forces on every node into `fx`, `fy` (overwritten), from the bonds last indexed;
    /// each bond's spring is `springs[its kind]` (one entry: every bond alike, on the vector
    /// unit).
    #[allow(clippy::too_many_arguments)]
    pub fn forces(
        &mut self,
        springs: &[Spring],
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        fx: &mut [f64],
        fy: &mut [f64],
        threads: &Threads,
    ) {
        let n = x.len();
        assert!(y.len() == n && fx.len() == n && fy.len() == n && self.n_nodes == n);
        let isa = Isa::detect();
        self.consts.clear();
        self.consts
            .extend(springs.iter().map(|&s| BondConsts::new(s, cell)));
        let (bi, bj, kind, consts) = (&self.bi, &self.bj, &self.kind, &self.consts);
        let p = Shared::new(&mut self.p);
        threads.for_ranges(bi.len(), |lo, hi| {
            // SAFETY: ranges are disjoint, every node index of our own copy was checked at
            // reindex, and the ISA is this CPU's.
            unsafe {
                let (bi, bj, p) = (&bi[lo..hi], &bj[lo..hi], p.slice(lo, hi));
                match consts.as_slice() {
                    [one] => gathered(isa, one, x, y, bi, bj, p),
                    table => gathered_by_kind(table, x, y, bi, bj, &kind[lo..hi], p),
                }
            }
        });
        let (incidence, p) = (&self.incidence, &self.p);
        let (gx, gy) = (Shared::new(fx), Shared::new(fy));
        threads.for_ranges(n, |lo, hi| {
            // SAFETY: disjoint node ranges; incident entries index p (padding included).
            unsafe {
                let (fx, fy) = (gx.slice(lo, hi), gy.slice(lo, hi));
                match incidence {
                    Incidence::Padded {
                        stride: 6,
                        incident,
                    } => node_pass::<6>(&incident[lo * 6..hi * 6], p, fx, fy),
                    Incidence::Padded {
                        stride: 4,
                        incident,
                    } => node_pass::<4>(&incident[lo * 4..hi * 4], p, fx, fy),
                    &Incidence::Padded {
                        stride,
                        ref incident,
                    } => node_pass_any(stride, &incident[lo * stride..hi * stride], p, fx, fy),
                    Incidence::Compact { start, incident } => {
                        for (m, node) in (lo..hi).enumerate() {
                            let [sx, sy] = node_sum(&incident[start[node]..start[node + 1]], p);
                            *fx.get_unchecked_mut(m) = sx;
                            *fy.get_unchecked_mut(m) = sy;
                        }
                    }
                }
            }
        });
    }

    /// Entries in the incidence table (padding included).
    pub fn incidence_len(&self) -> usize {
        match &self.incidence {
            Incidence::Padded { incident, .. } | Incidence::Compact { incident, .. } => {
                incident.len()
            }
        }
    }
}

/// The node's share of bond entry `e` (`bond << 1 | is_partner`): the partner's is minus the
/// stored force, by flipping the sign bits (exact, and branch-free, since which end of its bonds
/// a node is follows no pattern).
#[inline(always)]
unsafe fn share(p: &[[f64; 2]], e: u32) -> [f64; 2] {
    let [fx, fy] = *p.get_unchecked((e >> 1) as usize);
    let sign = ((e & 1) as u64) << 63;
    [
        f64::from_bits(fx.to_bits() ^ sign),
        f64::from_bits(fy.to_bits() ^ sign),
    ]
}

/// Sums each node's `S` bond shares (a fixed trip count the compiler unrolls), in slot order.
#[inline(never)]
unsafe fn node_pass<const S: usize>(
    incident: &[u32],
    p: &[[f64; 2]],
    fx: &mut [f64],
    fy: &mut [f64],
) {
    node_pass_any(S, incident, p, fx, fy)
}

/// Sums each node's `stride` bond shares in slot order.
#[inline(always)]
unsafe fn node_pass_any(
    stride: usize,
    incident: &[u32],
    p: &[[f64; 2]],
    fx: &mut [f64],
    fy: &mut [f64],
) {
    for (m, slots) in incident.chunks_exact(stride).enumerate() {
        let [sx, sy] = node_sum(slots, p);
        *fx.get_unchecked_mut(m) = sx;
        *fy.get_unchecked_mut(m) = sy;
    }
}

/// One node's force: its bond shares summed in slot order.
#[inline(always)]
unsafe fn node_sum(slots: &[u32], p: &[[f64; 2]]) -> [f64; 2] {
    let (mut sx, mut sy) = (0.0, 0.0);
    for &e in slots {
        let [ex, ey] = share(p, e);
        sx += ex;
        sy += ey;
    }
    [sx, sy]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Network;

    #[test]
    fn a_hub_atom_gets_a_compact_incidence_and_the_same_forces() {
        // One node bonded to every other: a padded table would be nodes x degree entries.
        let n = 2000;
        let cell = Cell::from_bounds([0.0, 0.0], [100.0, 100.0]);
        let x: Vec<f64> = (0..n)
            .map(|k| 50.0 + 3.0 * ((k as f64) * 0.37).sin())
            .collect();
        let y: Vec<f64> = (0..n)
            .map(|k| 50.0 + 3.0 * ((k as f64) * 0.53).cos())
            .collect();
        let hub: Vec<crate::network::Bond> = (1..n as u32)
            .map(|j| crate::network::Bond {
                i: 0,
                j,
                id: j as u64,
                kind: 0,
            })
            .collect();
        let bonds = BondList::from_bonds(&hub);
        let mut g = GatherForces::new(n, &bonds);
        assert!(
            g.incidence_len() <= 2 * bonds.len(),
            "{} entries for {} bonds",
            g.incidence_len(),
            bonds.len()
        );
        let spring = Spring {
            k: 500.0,
            rest_length: 1.0,
        };
        let (mut gx, mut gy, mut sx, mut sy) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        g.forces(&[spring], &cell, &x, &y, &mut gx, &mut gy, &Threads::new(2));
        crate::forces::springs::<false, _>(&spring, &cell, &x, &y, &bonds, &mut sx, &mut sy);
        for k in 0..n {
            assert!(
                (gx[k] - sx[k]).abs() <= 1e-9 * (1.0 + sx[k].abs())
                    && (gy[k] - sy[k]).abs() <= 1e-9 * (1.0 + sy[k].abs()),
                "node {k}"
            );
        }
    }

    #[test]
    fn gather_forces_equal_scatter_forces_to_rounding_for_any_thread_count() {
        let mut net = Network::triangular(16, 0.7, 2).unwrap();
        for k in 0..net.n_nodes() {
            net.x[k] += 0.1 * ((k * 7919 % 101) as f64 / 101.0 - 0.5);
            net.y[k] += 0.1 * ((k * 104729 % 97) as f64 / 97.0 - 0.5);
        }
        let bonds = BondList::from_bonds(&net.bonds);
        let spring = Spring {
            k: 500.0,
            rest_length: 1.0,
        };
        let n = net.n_nodes();
        let (mut ax, mut ay) = (vec![0.0; n], vec![0.0; n]);
        super::super::springs::<false, _>(
            &spring, &net.cell, &net.x, &net.y, &bonds, &mut ax, &mut ay,
        );
        assert_gather_gives(&[spring], &net, &bonds, (&ax, &ay));
    }

    #[test]
    fn bonds_of_several_springs_take_each_their_own_on_any_thread_count() {
        let mut net = Network::triangular(16, 0.7, 4).unwrap();
        for k in 0..net.n_nodes() {
            net.x[k] += 0.1 * ((k * 7919 % 101) as f64 / 101.0 - 0.5);
        }
        let mut bonds = BondList::from_bonds(&net.bonds);
        bonds.kind = (0..bonds.len() as u32).map(|b| b % 3).collect();
        let table = [
            Spring {
                k: 500.0,
                rest_length: 1.0,
            },
            Spring {
                k: 120.0,
                rest_length: 1.1,
            },
            Spring {
                k: 900.0,
                rest_length: 0.95,
            },
        ];
        let n = net.n_nodes();
        let (mut ax, mut ay) = (vec![0.0; n], vec![0.0; n]);
        super::super::springs::<false, [Spring]>(
            &table, &net.cell, &net.x, &net.y, &bonds, &mut ax, &mut ay,
        );
        // One spring for all gives other forces: the kinds are looked at.
        let (mut ux, mut uy) = (vec![0.0; n], vec![0.0; n]);
        super::super::springs::<false, _>(
            &table[0], &net.cell, &net.x, &net.y, &bonds, &mut ux, &mut uy,
        );
        assert!(ax.iter().zip(&ux).any(|(a, u)| (a - u).abs() > 1.0));
        assert_gather_gives(&table, &net, &bonds, (&ax, &ay));
    }

    /// The gather kernel on 1, 2 and 3 threads gives `want` to rounding, and the same bits on
    /// every thread count.
    fn assert_gather_gives(
        springs: &[Spring],
        net: &Network,
        bonds: &BondList,
        want: (&[f64], &[f64]),
    ) {
        let n = net.n_nodes();
        let mut results = Vec::new();
        for t in [1, 2, 3] {
            let mut g = GatherForces::new(n, bonds);
            let (mut bx, mut by) = (vec![0.0; n], vec![0.0; n]);
            let threads = Threads::new(t);
            g.forces(
                springs, &net.cell, &net.x, &net.y, &mut bx, &mut by, &threads,
            );
            for k in 0..n {
                assert!((want.0[k] - bx[k]).abs() < 1e-10 && (want.1[k] - by[k]).abs() < 1e-10);
            }
            results.push((bx, by));
        }
        assert!(
            results.windows(2).all(|w| w[0] == w[1]),
            "thread count changed the forces"
        );
    }
}
