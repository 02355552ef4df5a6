//! The fast spring kernel: bond forces in one vectorisable pass over the bonds, then each node
//! sums its bonds' forces in a fixed order (its bonds by list position). No scatter, so the bond
//! pass and the node pass split over threads, and the result does not depend on the thread count.
//! The sums run in another order than LAMMPS's, so forces differ from [`super::springs`] in the
//! last bits; the exact LAMMPS mirror (`--noise lammps`) keeps [`super::springs`].

use super::{BondList, Spring};
use crate::cell::Cell;
use crate::parallel::{Threads, Shared};

/// Per-bond forces and the node-to-bond incidence, allocated once and reindexed after breaks.
#[derive(Clone, Debug, Default)]
pub struct GatherForces {
    /// d fbond of each bond: the force on its storing node i (the partner gets minus it); one
    /// extra zero entry at the end that padding points to.
    px: Vec<f64>,
    py: Vec<f64>,
    /// Node n's bonds are incident[n * stride..(n + 1) * stride], each `bond << 1 | is_partner`,
    /// padded with the zero entry: a fixed trip count, so no branch depends on the dilution.
    stride: usize,
    incident: Vec<u32>,
    n_nodes: usize,
}

impl GatherForces {
    /// The workspace for `n_nodes` nodes and `bonds`.
    pub fn new(n_nodes: usize, bonds: &BondList) -> Self {
        let mut g = GatherForces { n_nodes, ..Default::default() };
        g.reindex(bonds);
        g
    }

    /// Rebuilds the incidence after bonds were removed. Panics if a bond names a node beyond
    /// the node count (the kernels rely on it).
    pub fn reindex(&mut self, bonds: &BondList) {
        let n = self.n_nodes;
        let mut degree = vec![0usize; n];
        for (&i, &j) in bonds.i.iter().zip(&bonds.j) {
            assert!((i as usize) < n && (j as usize) < n, "bond ({i}, {j}) names a node beyond {n}");
            degree[i as usize] += 1;
            degree[j as usize] += 1;
        }
        // Keep the stride once chosen unless a node outgrows it (bonds only ever go away).
        self.stride = self.stride.max(degree.iter().copied().max().unwrap_or(0)).max(1);
        let pad = (bonds.len() as u32) << 1;
        self.incident.clear();
        self.incident.resize(n * self.stride, pad);
        degree.fill(0);
        for (k, (&i, &j)) in bonds.i.iter().zip(&bonds.j).enumerate() {
            for (node, end) in [(i as usize, 0), (j as usize, 1)] {
                self.incident[node * self.stride + degree[node]] = ((k as u32) << 1) | end;
                degree[node] += 1;
            }
        }
        self.px.resize(bonds.len() + 1, 0.0);
        self.py.resize(bonds.len() + 1, 0.0);
        self.px[bonds.len()] = 0.0;
        self.py[bonds.len()] = 0.0;
    }

    /// Whether the workspace was indexed for a bond list of this length.
    pub fn matches(&self, bonds: &BondList) -> bool {
        self.px.len() == bonds.len() + 1
    }

    /// Spring forces on every node into `fx`, `fy` (overwritten).
    pub fn forces(&mut self, spring: Spring, cell: &Cell, x: &[f64], y: &[f64], bonds: &BondList, fx: &mut [f64], fy: &mut [f64], threads: &Threads) {
        let n = x.len();
        assert!(y.len() == n && fx.len() == n && fy.len() == n && self.n_nodes == n);
        assert!(bonds.len() + 1 == self.px.len(), "reindex after removing bonds");
        let (px, py) = (Shared::new(&mut self.px), Shared::new(&mut self.py));
        threads.for_ranges(bonds.len(), |lo, hi| {
            // SAFETY: ranges are disjoint, and every index is < the bond count.
            unsafe { bond_pass(spring, cell, x, y, &bonds.i[lo..hi], &bonds.j[lo..hi], px.slice(lo, hi), py.slice(lo, hi)) }
        });
        let (stride, incident, px, py) = (self.stride, &self.incident, &self.px, &self.py);
        let (gx, gy) = (Shared::new(fx), Shared::new(fy));
        threads.for_ranges(n, |lo, hi| {
            // SAFETY: disjoint node ranges; incident entries index px/py (padding included).
            unsafe {
                let (fx, fy) = (gx.slice(lo, hi), gy.slice(lo, hi));
                match stride {
                    6 => node_pass::<6>(&incident[lo * 6..hi * 6], px, py, fx, fy),
                    4 => node_pass::<4>(&incident[lo * 4..hi * 4], px, py, fx, fy),
                    _ => node_pass_any(stride, &incident[lo * stride..hi * stride], px, py, fx, fy),
                }
            }
        });
    }
}

/// The partner's share of a bond force is minus it: flip the sign bit (exact, and branch-free,
/// since which end of its bonds a node is does not follow a pattern).
#[inline(always)]
unsafe fn share(p: &[f64], e: u32) -> f64 {
    f64::from_bits(p.get_unchecked((e >> 1) as usize).to_bits() ^ (((e & 1) as u64) << 63))
}

/// Sums each node's `S` bond shares (a fixed trip count the compiler unrolls).
#[inline(never)]
unsafe fn node_pass<const S: usize>(incident: &[u32], px: &[f64], py: &[f64], fx: &mut [f64], fy: &mut [f64]) {
    for (m, slots) in incident.chunks_exact(S).enumerate() {
        let (mut sx, mut sy) = (0.0, 0.0);
        for &e in slots {
            sx += share(px, e);
            sy += share(py, e);
        }
        *fx.get_unchecked_mut(m) = sx;
        *fy.get_unchecked_mut(m) = sy;
    }
}

unsafe fn node_pass_any(stride: usize, incident: &[u32], px: &[f64], py: &[f64], fx: &mut [f64], fy: &mut [f64]) {
    for (m, slots) in incident.chunks_exact(stride).enumerate() {
        let (mut sx, mut sy) = (0.0, 0.0);
        for &e in slots {
            sx += share(px, e);
            sy += share(py, e);
        }
        fx[m] = sx;
        fy[m] = sy;
    }
}

/// The bond pass on one range, compiled for AVX2 when the CPU has it (runtime detection; the
/// arithmetic is the same IEEE operations either way, so results do not depend on the CPU).
///
/// # Safety
/// Every index in `bi`, `bj` must be < `x.len()` = `y.len()`.
#[allow(clippy::too_many_arguments)]
unsafe fn bond_pass(spring: Spring, cell: &Cell, x: &[f64], y: &[f64], bi: &[u32], bj: &[u32], px: &mut [f64], py: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            return bond_pass_avx2(spring, cell, x, y, bi, bj, px, py);
        }
    }
    bond_pass_generic(spring, cell, x, y, bi, bj, px, py)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn bond_pass_avx2(spring: Spring, cell: &Cell, x: &[f64], y: &[f64], bi: &[u32], bj: &[u32], px: &mut [f64], py: &mut [f64]) {
    bond_pass_generic(spring, cell, x, y, bi, bj, px, py)
}

/// Minimum image without branches: one box length off at most, as between rebuilds.
#[inline(always)]
fn fold(d: f64, len: f64, half: f64) -> f64 {
    let d = if d > half { d - len } else { d };
    if d < -half { d + len } else { d }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn bond_pass_generic(spring: Spring, cell: &Cell, x: &[f64], y: &[f64], bi: &[u32], bj: &[u32], px: &mut [f64], py: &mut [f64]) {
    let (lx, ly) = (cell.len[0], cell.len[1]);
    let (hx, hy) = (0.5 * lx, 0.5 * ly);
    let (k2, r0) = (-2.0 * spring.k, spring.rest_length);
    let m = bi.len().min(bj.len()).min(px.len()).min(py.len());
    for b in 0..m {
        let (i, j) = (*bi.get_unchecked(b) as usize, *bj.get_unchecked(b) as usize);
        let dx = fold(x.get_unchecked(i) - x.get_unchecked(j), lx, hx);
        let dy = fold(y.get_unchecked(i) - y.get_unchecked(j), ly, hy);
        let r = (dx * dx + dy * dy).sqrt();
        let fbond = if r > 0.0 { k2 * (r - r0) / r } else { 0.0 };
        *px.get_unchecked_mut(b) = dx * fbond;
        *py.get_unchecked_mut(b) = dy * fbond;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Network;

    #[test]
    fn gather_forces_equal_scatter_forces_to_rounding_for_any_thread_count() {
        let mut net = Network::triangular(16, 0.7, 2).unwrap();
        for k in 0..net.n_nodes() {
            net.x[k] += 0.1 * ((k * 7919 % 101) as f64 / 101.0 - 0.5);
            net.y[k] += 0.1 * ((k * 104729 % 97) as f64 / 97.0 - 0.5);
        }
        let bonds = BondList::from_bonds(&net.bonds);
        let spring = Spring { k: 500.0, rest_length: 1.0 };
        let n = net.n_nodes();
        let (mut ax, mut ay) = (vec![0.0; n], vec![0.0; n]);
        super::super::springs::<false>(spring, &net.cell, &net.x, &net.y, &bonds, &mut ax, &mut ay);
        let mut results = Vec::new();
        for t in [1, 2, 3] {
            let mut g = GatherForces::new(n, &bonds);
            let (mut bx, mut by) = (vec![0.0; n], vec![0.0; n]);
            g.forces(spring, &net.cell, &net.x, &net.y, &bonds, &mut bx, &mut by, &Threads::new(t));
            for k in 0..n {
                assert!((ax[k] - bx[k]).abs() < 1e-10 && (ay[k] - by[k]).abs() < 1e-10);
            }
            results.push((bx, by));
        }
        assert!(results.windows(2).all(|w| w[0] == w[1]), "thread count changed the forces");
    }
}
