//! The rupture check's search for stretched bonds over the lattice's slots: a vectorised pass
//! over contiguous rows instead of a gather per bond of the bond list. It only narrows the
//! search: it finds every bond whose length could exceed the threshold (with a margin far above
//! rounding), and the breaking rule then measures those bonds exactly as it measures every bond
//! of the list ([`crate::protocol::breaking::Breaker::check_listed`]), so the bonds that break
//! are the same, bit for bit.

use super::super::bond_pass::{fold, BondConsts};
use super::super::BondList;
use super::{partner_offset, LatticeForces, DIRECTIONS};
use crate::cell::Cell;
use crate::parallel::{Threads, MIN_RANGE};

/// Relative margin of the narrowing: r^2 computed here and by the exact check differ by a few
/// ulps (1e-15 relative), far below it.
const MARGIN: f64 = 1e-9;

/// What the narrowing compares.
#[derive(Clone, Copy)]
struct Bound {
    box_consts: BondConsts,
    /// (1 - MARGIN) times the squared break length (length^2).
    rsq: f64,
}

impl Bound {
    /// Whether a present slot of raw separation (dx, dy) may be longer than the threshold, or
    /// is beyond the minimum image of one fold (then the exact check decides too).
    #[inline(always)]
    fn may_break(&self, dx: f64, dy: f64, present: u8) -> bool {
        let c = &self.box_consts;
        let (dx, dy) = (fold(dx, c.len[0], c.half[0]), fold(dy, c.len[1], c.half[1]));
        let unusual =
            (dx * dx + dy * dy > self.rsq) | (dx.abs() > c.half[0]) | (dy.abs() > c.half[1]);
        (present != 0) & unusual
    }
}

crate::simd::multiversion! {
    /// Flags the slots with ends side by side (x_i, y_i, x_j, y_j) that may break (1, else 0),
    /// and counts them (a loop without branches, so that it vectorises).
    fn flag_may_break(bound: &Bound, ends: [&[f64]; 4], present: &[u8], flags: &mut [u8]) -> usize => flag_may_break_generic
}

#[inline(always)]
fn flag_may_break_generic(
    bound: &Bound,
    ends: [&[f64]; 4],
    present: &[u8],
    flags: &mut [u8],
) -> usize {
    let [xi, yi, xj, yj] = ends;
    let m = flags.len();
    let (xi, yi, xj, yj, present) = (&xi[..m], &yi[..m], &xj[..m], &yj[..m], &present[..m]);
    let mut count = 0usize;
    for b in 0..m {
        let flag = bound.may_break(xi[b] - xj[b], yi[b] - yj[b], present[b]) as u8;
        flags[b] = flag;
        count += flag as usize;
    }
    count
}

impl LatticeForces {
    /// The list positions (increasing) of the intact bonds of `bonds` that may be longer than
    /// sqrt(`max_length_sq`) at positions `x`, `y` in `cell`: a superset of those that are.
    /// `None` if the list is not in the slot order that lets a slot find its bond (each owner
    /// storing its bonds, owners in node order: every generated network), for which the caller
    /// measures the whole list. Rows in ranges on `threads`; the positions found are sorted, so
    /// the answer does not depend on the split.
    pub fn stretched_bonds(
        &mut self,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        bonds: &BondList,
        max_length_sq: f64,
        threads: &Threads,
    ) -> Option<&[usize]> {
        if !self.owners_store {
            return None;
        }
        let l = self.size;
        let spring = crate::forces::Spring {
            k: 0.0,
            rest_length: 0.0,
        };
        let bound = Bound {
            box_consts: BondConsts::new(spring, cell),
            rsq: (1.0 - MARGIN) * max_length_sq,
        };
        let mut found = std::mem::take(&mut self.stretched);
        found.clear();
        let this = &*self;
        let parts = threads.map_blocks(l, (MIN_RANGE / l).max(1), |first, last| {
            let mut mine = Vec::new();
            let mut flags = vec![0u8; l];
            for r in first..last {
                this.stretched_in_row(r, &bound, [x, y], bonds, &mut flags, &mut mine);
            }
            mine
        });
        found.extend(parts.into_iter().flatten());
        found.sort_unstable();
        self.stretched = found;
        Some(&self.stretched)
    }

    /// Appends to `found` the list positions of row `r`'s slots that may break, with `flags` (L
    /// long) as scratch.
    fn stretched_in_row(
        &self,
        r: usize,
        bound: &Bound,
        [x, y]: [&[f64]; 2],
        bonds: &BondList,
        flags: &mut [u8],
        found: &mut Vec<usize>,
    ) {
        let l = self.size;
        let odd = r % 2 == 1;
        for d in 0..DIRECTIONS {
            let partner_row = if d == 0 { r } else { (r + 1) % l };
            let offset = partner_offset(d, odd);
            let present = &self.present[d][r * l..(r + 1) * l];
            // Columns lo..hi, whose partners need no wrap, side by side; the one that does
            // (offset -1: column 0, +1: column L - 1), alone.
            let (lo, hi) = (offset.min(0).unsigned_abs(), l - offset.max(0) as usize);
            let (mine, theirs) = (
                r * l + lo,
                (partner_row * l + lo).wrapping_add_signed(offset),
            );
            let span = hi - lo;
            let ends = [
                &x[mine..mine + span],
                &y[mine..mine + span],
                &x[theirs..theirs + span],
                &y[theirs..theirs + span],
            ];
            if flag_may_break(bound, ends, &present[lo..hi], &mut flags[..span]) > 0 {
                for (k, _) in flags[..span].iter().enumerate().filter(|(_, &f)| f != 0) {
                    found.push(self.list_position(bonds, mine + k, d));
                }
            }
            if offset != 0 {
                let c = if offset < 0 { 0 } else { l - 1 };
                let (owner, partner) = (r * l + c, self.partner(r * l + c, d));
                if bound.may_break(x[owner] - x[partner], y[owner] - y[partner], present[c]) {
                    found.push(self.list_position(bonds, owner, d));
                }
            }
        }
    }

    /// Where the intact bond of slot (`owner`, `d`) sits in `bonds` (owners store their bonds,
    /// the list is sorted by owner).
    fn list_position(&self, bonds: &BondList, owner: usize, d: usize) -> usize {
        let partner = self.partner(owner, d) as u32;
        let first = bonds.i.partition_point(|&i| (i as usize) < owner);
        (first..bonds.len())
            .take_while(|&k| bonds.i[k] as usize == owner)
            .find(|&k| bonds.j[k] == partner)
            .expect("an intact slot has its bond in the list")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::breaking::Breaker;

    #[test]
    fn the_narrowed_check_breaks_the_bonds_of_the_full_check() {
        for (size, p, seed) in [(8, 0.9, 1), (16, 0.7, 2), (64, 0.65, 3), (128, 0.65, 4)] {
            let net = super::super::tests::jiggled(size, p, seed, 0.06);
            let n = net.n_nodes();
            for break_length in [1.0, 1.02, 1.04] {
                let (mut full, mut narrowed) = (
                    BondList::from_bonds(&net.bonds),
                    BondList::from_bonds(&net.bonds),
                );
                let mut kernel = LatticeForces::new(n, &narrowed).unwrap();
                let (mut a, mut b) = (Vec::new(), Vec::new());
                Breaker::new(1, break_length).check(&net.cell, &net.x, &net.y, &mut full, &mut a);
                let mut breaker = Breaker::new(1, break_length);
                let stretched = |kernel: &mut LatticeForces, threads: usize| {
                    let threads = crate::parallel::Threads::new(threads);
                    let (x, y, max) = (&net.x, &net.y, breaker.max_length_sq);
                    kernel
                        .stretched_bonds(&net.cell, x, y, &narrowed, max, &threads)
                        .expect("a generated network")
                        .to_vec()
                };
                let maybe = stretched(&mut kernel, 1);
                assert_eq!(stretched(&mut kernel, 2), maybe, "L {size}: two threads");
                let one = crate::parallel::Threads::new(1);
                breaker.check_listed(
                    &net.cell,
                    &net.x,
                    &net.y,
                    &maybe,
                    &mut narrowed,
                    &mut b,
                    &one,
                );
                assert!(
                    !a.is_empty() || break_length > 1.03,
                    "L {size}: nothing broke at {break_length}"
                );
                assert_eq!(a, b, "L {size}, break length {break_length}");
                assert_eq!(full, narrowed);
            }
        }
    }
}
