//! The lattice kernel: spring forces for networks that are a diluted triangular lattice in the
//! order [`crate::network::Network::triangular`] builds it (node = row * L + column, odd rows
//! shifted right by half a spacing), row by row, without gathers or scatters.
//!
//! Every node owns the slots of its three bonds east, upper-left and upper-right; a slot is
//! either an intact bond or absent. For row r the kernel
//! 1. computes the force of every slot of row r with [`super::bond_pass::side_by_side`]
//!    (absent slots give zero), reading the position columns in place: each slot's partner
//!    sits at a fixed offset (east: +1 in row r; upper-left: -1 or 0, upper-right: 0 or +1 in
//!    row r + 1, by the parity of r), and the one column whose partner wraps around the box is
//!    computed on its own;
//! 2. keeps the slot forces of rows r and r - 1 with one periodic column on each side;
//! 3. sums the node forces of row r in a fixed order: its own three slots, minus the east slot
//!    of its west neighbour and the upward slots of row r - 1 that end on it;
//! 4. hands the finished row to the caller (the thermostat and the second half kick run there,
//!    while the row is in cache).
//!
//! On a tallying step, step 1 also sums the row's energy, virial and longest bond from the
//! slots it has in registers ([`super::bond_pass::SlotSums`]); the rows' tallies add in row
//! order, so the sums are the same for any thread count and on every vector unit.
//!
//! Threads take blocks of whole rows and recompute the one row of slots below their block, so
//! every node's force is the same expression of the same numbers whatever the thread count.
//! Absent slots cost a bond evaluation each (a third of the slots at p = 0.65), which the
//! contiguous vector loads more than repay.

use super::bond_pass::{side_by_side, BondConsts, SlotSums, SUM_LANES};
use super::{BondList, Spring, SpringTally};
use crate::cell::Cell;
use crate::parallel::{Shared, Threads};
use crate::simd::Isa;
use std::cell::RefCell;

mod detours;
mod stretched;

/// What the caller runs on each finished row: nodes lo..hi and their forces (x, y).
pub type RowFinish<'a> = dyn Fn(usize, usize, &mut [f64], &mut [f64]) + Sync + 'a;

/// Slot directions: east, upper-left, upper-right.
const DIRECTIONS: usize = 3;

/// Which slots of an L x L triangular lattice hold intact bonds.
#[derive(Clone, Debug)]
pub struct LatticeForces {
    size: usize,
    /// present[d][node] != 0 if the node's bond in direction d is intact.
    present: [Vec<u8>; DIRECTIONS],
    bonds: usize,
    /// Each row's tally of the last tallying pass.
    row_tallies: Vec<SpringTally>,
    /// Whether every bond is stored by its slot's owner and the list runs in slot order (owner,
    /// then direction), as generated networks have it: then a slot finds its list position.
    owners_store: bool,
    /// Scratch of [`LatticeForces::stretched_bonds`]: the list positions found.
    stretched: Vec<usize>,
}

/// Column offset of the partner of direction `d` (0 east, 1 upper-left, 2 upper-right) in the
/// partner's row, for a node in a row of parity `odd`.
fn partner_offset(d: usize, odd: bool) -> isize {
    match (d, odd) {
        (0, _) => 1,
        (1, false) => -1,
        (1, true) | (2, false) => 0,
        _ => 1,
    }
}

impl LatticeForces {
    /// The kernel for `bonds` on `n_nodes` nodes, if they are the bonds of an L x L triangular
    /// lattice in its node order (each slot at most once, either end storing it); `None`
    /// otherwise (a data file's network, say), for which the gather kernel serves.
    pub fn new(n_nodes: usize, bonds: &BondList) -> Option<Self> {
        let size = (n_nodes as f64).sqrt().round() as usize;
        if size < 4 || !size.is_multiple_of(2) || size * size != n_nodes {
            return None;
        }
        let mut kernel = LatticeForces {
            size,
            present: Default::default(),
            bonds: 0,
            row_tallies: Vec::new(),
            owners_store: false,
            stretched: Vec::new(),
        };
        kernel.reindex(bonds).then_some(kernel)
    }

    /// The node of direction `d` from `node`.
    fn partner(&self, node: usize, d: usize) -> usize {
        let l = self.size;
        let (row, col) = (node / l, node % l);
        let up = if d == 0 { row } else { (row + 1) % l };
        let col = (col as isize + partner_offset(d, row % 2 == 1)).rem_euclid(l as isize) as usize;
        up * l + col
    }

    /// Marks the slots of `bonds` (after breaks); false if a bond is not a lattice bond or two
    /// bonds share a slot.
    pub fn reindex(&mut self, bonds: &BondList) -> bool {
        let n = self.size * self.size;
        for p in &mut self.present {
            p.clear();
            p.resize(n, 0);
        }
        let mut last_slot = None;
        self.owners_store = true;
        for (&i, &j) in bonds.i.iter().zip(&bonds.j) {
            match self.slot(i as usize, j as usize) {
                Some((owner, d)) if self.present[d][owner] == 0 => {
                    self.present[d][owner] = 1;
                    let key = owner * DIRECTIONS + d;
                    self.owners_store &= owner == i as usize && last_slot < Some(key);
                    last_slot = Some(key);
                }
                _ => return false,
            }
        }
        self.bonds = bonds.len();
        true
    }

    /// Clears the slots of bonds that broke (each (i, j) an intact lattice bond); false if one
    /// is not, and the slots must be marked anew with [`LatticeForces::reindex`].
    pub fn remove(&mut self, broken: impl IntoIterator<Item = (u32, u32)>) -> bool {
        for (i, j) in broken {
            let (i, j) = (i as usize, j as usize);
            match self.slot(i, j) {
                Some((owner, d)) if self.present[d][owner] != 0 => {
                    self.present[d][owner] = 0;
                    self.bonds -= 1;
                }
                _ => return false,
            }
        }
        true
    }

    /// The slot (owner, direction) of a bond between nodes i and j, if they are lattice
    /// neighbours.
    fn slot(&self, i: usize, j: usize) -> Option<(usize, usize)> {
        let n = self.size * self.size;
        if i >= n || j >= n {
            return None;
        }
        (0..DIRECTIONS)
            .find_map(|d| (self.partner(i, d) == j).then_some((i, d)))
            .or_else(|| (0..DIRECTIONS).find_map(|d| (self.partner(j, d) == i).then_some((j, d))))
    }

    /// Whether the slots were marked for a bond list of this length (bonds change only by
    /// removal, so the count tells whether [`LatticeForces::remove`] kept up).
    pub fn matches(&self, bonds: &BondList) -> bool {
        self.bonds == bonds.len()
    }

    /// Spring forces into `fx`, `fy` (overwritten), row by row; `finish(lo, hi, fx, fy)` is
    /// called on each finished row of nodes lo..hi with that row's forces. With `tally`, also
    /// energy, virial and the longest bond (the same for any thread count); else all zero.
    #[allow(clippy::too_many_arguments)]
    pub fn forces(
        &mut self,
        spring: Spring,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        fx: &mut [f64],
        fy: &mut [f64],
        threads: &Threads,
        tally: bool,
        finish: &RowFinish<'_>,
    ) -> SpringTally {
        let l = self.size;
        assert!(
            x.len() == l * l && y.len() == l * l && fx.len() == l * l && fy.len() == l * l,
            "node columns differ from the lattice"
        );
        let (isa, consts) = (Isa::detect(), BondConsts::new(spring, cell));
        let (gx, gy) = (Shared::new(fx), Shared::new(fy));
        let mut row_tallies = std::mem::take(&mut self.row_tallies);
        row_tallies.resize(if tally { l } else { 0 }, SpringTally::default());
        let tallies = Shared::new(&mut row_tallies);
        let min_rows = crate::parallel::MIN_RANGE.div_ceil(l);
        threads.for_blocks(l, min_rows, |first, last| {
            ROWS.with_borrow_mut(|rows| {
                rows.resize(l);
                let below = (first + l - 1) % l;
                self.slot_forces(isa, &consts, [x, y], &mut rows.slots, below, None);
                rows.step_up();
                for r in first..last {
                    let mut sums = SlotSums::default();
                    let sums_if_tally = tally.then_some(&mut sums);
                    self.slot_forces(isa, &consts, [x, y], &mut rows.slots, r, sums_if_tally);
                    if tally {
                        // SAFETY: each row belongs to one block, blocks are disjoint.
                        let row_tally = unsafe { tallies.slice(r, r + 1) };
                        row_tally[0] = sums.total();
                    }
                    // SAFETY: as above.
                    let (fx, fy) =
                        unsafe { (gx.slice(r * l, (r + 1) * l), gy.slice(r * l, (r + 1) * l)) };
                    node_forces(rows, r % 2 == 1, fx, fy);
                    finish(r * l, (r + 1) * l, fx, fy);
                    rows.step_up();
                }
            })
        });
        let total = sum_rows(&row_tallies);
        self.row_tallies = row_tallies;
        total
    }

    /// The forces of row r's slots into `slots` ([direction][component], padded), read from
    /// the position columns in place: the columns whose partner needs no periodic wrap side by
    /// side, the one that does (offset -1: column 0, +1: column L - 1) alone. The kernel runs
    /// every short run through its lane mask, so each slot gets the same bits either way. With
    /// `sums`, the row's tally too, in the same pass: slot c of each direction adds to lane
    /// c mod [`SUM_LANES`], directions in order, columns in increasing order within each.
    fn slot_forces(
        &self,
        isa: Isa,
        consts: &BondConsts,
        [x, y]: [&[f64]; 2],
        slots: &mut [[Vec<f64>; 2]; DIRECTIONS],
        r: usize,
        mut sums: Option<&mut SlotSums>,
    ) {
        let l = self.size;
        let odd = r % 2 == 1;
        let rows = r * l..(r + 1) * l;
        let (xr, yr) = (&x[rows.clone()], &y[rows]);
        for (d, [px, py]) in slots.iter_mut().enumerate() {
            let partner = if d == 0 { r } else { (r + 1) % l };
            let (xp, yp) = (
                &x[partner * l..(partner + 1) * l],
                &y[partner * l..(partner + 1) * l],
            );
            let present = &self.present[d][r * l..(r + 1) * l];
            // Runs of columns whose partners lie side by side, in column order: the wrapped
            // column (offset -1: column 0, partner L - 1; +1: column L - 1, partner 0) alone.
            let runs = match partner_offset(d, odd) {
                -1 => [(0..1, l - 1), (1..l, 0)],
                0 => [(0..l, 0), (l..l, 0)],
                _ => [(0..l - 1, 1), (l - 1..l, 0)],
            };
            for (columns, partner_first) in runs.into_iter().filter(|(c, _)| !c.is_empty()) {
                let partners = partner_first..partner_first + columns.len();
                let padded = 1 + columns.start..1 + columns.end;
                // SAFETY: the ISA is this CPU's.
                unsafe {
                    side_by_side(
                        isa,
                        consts,
                        [
                            &xr[columns.clone()],
                            &yr[columns.clone()],
                            &xp[partners.clone()],
                            &yp[partners],
                        ],
                        &present[columns.clone()],
                        &mut px[padded.clone()],
                        &mut py[padded],
                        sums.as_deref_mut().map(|s| (s, columns.start % SUM_LANES)),
                    )
                };
            }
            for p in [px, py] {
                p[0] = p[l];
                p[l + 1] = p[1];
            }
        }
    }
}

/// The sum of row tallies in row order.
fn sum_rows(rows: &[SpringTally]) -> SpringTally {
    rows.iter()
        .fold(SpringTally::default(), |t, r| SpringTally {
            energy: t.energy + r.energy,
            virial_xx: t.virial_xx + r.virial_xx,
            virial_yy: t.virial_yy + r.virial_yy,
            max_length_sq: t.max_length_sq.max(r.max_length_sq),
        })
}

/// One thread's rolling window: padded slot forces of rows r and r - 1 ([direction][component];
/// index k holds column k - 1, periodically).
#[derive(Default)]
struct Rows {
    size: usize,
    slots: [[Vec<f64>; 2]; DIRECTIONS],
    below: [[Vec<f64>; 2]; DIRECTIONS],
}

thread_local! {
    static ROWS: RefCell<Rows> = RefCell::new(Rows::default());
}

impl Rows {
    fn resize(&mut self, l: usize) {
        if self.size != l {
            let padded = || vec![0.0; l + 2];
            *self = Rows {
                size: l,
                slots: std::array::from_fn(|_| [padded(), padded()]),
                below: std::array::from_fn(|_| [padded(), padded()]),
            };
        }
    }

    /// Row r + 1 becomes row r: this row's slots become the row below.
    fn step_up(&mut self) {
        std::mem::swap(&mut self.slots, &mut self.below);
    }
}

/// f = east + upper-left + upper-right (own slots) - west's east - the upward slots of row
/// r - 1 ending here: for even r (row r - 1 odd) its upper-left at the same column and its
/// upper-right one column left; for odd r its upper-left one column right and its
/// upper-right at the same column. Element-wise, so the same bits at any vector width.
fn node_forces(rows: &Rows, odd: bool, fx: &mut [f64], fy: &mut [f64]) {
    let l = rows.size;
    let (a, b) = if odd { (2, 1) } else { (1, 0) };
    for (c, f) in [fx, fy].into_iter().enumerate() {
        let [e, ul, ur] = [0, 1, 2].map(|d| &rows.slots[d][c][1..l + 1]);
        let west = &rows.slots[0][c][0..l];
        let (from_ul, from_ur) = (&rows.below[1][c][a..a + l], &rows.below[2][c][b..b + l]);
        net_force(&mut f[..l], [e, ul, ur, west, from_ul, from_ur]);
    }
}

/// out = t[0] + t[1] + t[2] - t[3] - t[4] - t[5] element-wise, in that order (IEEE additions,
/// so the same bits in vector lanes and in the scalar tail).
fn net_force(out: &mut [f64], t: [&[f64]; 6]) {
    let m = out.len();
    assert!(
        t.iter().all(|t| t.len() >= m),
        "slot rows shorter than the node row"
    );
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F; every slice holds at least m elements.
            done = unsafe { net_force_avx512(out, t) };
        } else if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2; every slice holds at least m elements.
            done = unsafe { net_force_avx2(out, t) };
        }
    }
    for k in done..m {
        out[k] = t[0][k] + t[1][k] + t[2][k] - t[3][k] - t[4][k] - t[5][k];
    }
}

/// The full vector blocks of [`net_force`] for one vector unit; returns how many elements
/// it did.
macro_rules! net_force_blocks {
    ($name:ident, $features:literal, $w:literal, $load:ident, $add:ident, $sub:ident, $store:ident) => {
        /// # Safety
        /// The CPU has the features; every slice of `t` at least `out.len()` long.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $features)]
        unsafe fn $name(out: &mut [f64], t: [&[f64]; 6]) -> usize {
            use std::arch::x86_64::*;
            let whole = out.len() / $w * $w;
            for s in (0..whole).step_by($w) {
                let [a, b, c, d, e, f] = t.map(|t| $load(t.as_ptr().add(s)));
                $store(
                    out.as_mut_ptr().add(s),
                    $sub($sub($sub($add($add(a, b), c), d), e), f),
                );
            }
            whole
        }
    };
}

net_force_blocks!(
    net_force_avx512,
    "avx512f",
    8,
    _mm512_loadu_pd,
    _mm512_add_pd,
    _mm512_sub_pd,
    _mm512_storeu_pd
);
net_force_blocks!(
    net_force_avx2,
    "avx2",
    4,
    _mm256_loadu_pd,
    _mm256_add_pd,
    _mm256_sub_pd,
    _mm256_storeu_pd
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Network;

    /// A lattice network whose nodes sit off their sites by up to `amplitude` / 2 along each
    /// axis, some wrapped to the far side in x, as after a rebuild.
    pub(super) fn jiggled(size: usize, p: f64, seed: u64, amplitude: f64) -> Network {
        let mut net = Network::triangular(size, p, seed).unwrap();
        for k in 0..net.n_nodes() {
            net.x[k] += amplitude * ((k * 7919 % 101) as f64 / 101.0 - 0.5);
            net.y[k] += amplitude * ((k * 104729 % 97) as f64 / 97.0 - 0.5);
            if k % 13 == 0 {
                net.x[k] = net.cell.wrap(0, net.x[k] - 0.3);
            }
        }
        net
    }

    #[test]
    fn lattice_forces_and_tally_equal_bond_order_ones_to_rounding_for_any_thread_count() {
        for (size, p) in [(4, 1.0), (6, 0.7), (64, 0.65), (130, 0.6)] {
            let net = jiggled(size, p, 5, 0.1);
            let n = net.n_nodes();
            let mut bonds = BondList::from_bonds(&net.bonds);
            // Either end may store a bond.
            for b in (0..bonds.len()).step_by(3) {
                let (i, j) = (bonds.i[b], bonds.j[b]);
                (bonds.i[b], bonds.j[b]) = (j, i);
            }
            let spring = Spring {
                k: 500.0,
                rest_length: 1.0,
            };
            let (mut ax, mut ay) = (vec![0.0; n], vec![0.0; n]);
            let want = super::super::springs::<true, _>(
                &spring, &net.cell, &net.x, &net.y, &bonds, &mut ax, &mut ay,
            );
            let mut kernel = LatticeForces::new(n, &bonds).expect("a lattice");
            let mut results = Vec::new();
            for t in [1, 2, 3] {
                let (mut bx, mut by) = (vec![f64::NAN; n], vec![f64::NAN; n]);
                let rows_seen = std::sync::atomic::AtomicUsize::new(0);
                let finish = |lo: usize, hi: usize, _: &mut [f64], _: &mut [f64]| {
                    rows_seen.fetch_add(hi - lo, std::sync::atomic::Ordering::Relaxed);
                };
                let tally = kernel.forces(
                    spring,
                    &net.cell,
                    &net.x,
                    &net.y,
                    &mut bx,
                    &mut by,
                    &Threads::new(t),
                    true,
                    &finish,
                );
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
                assert!(
                    close(tally.energy, want.energy)
                        && close(tally.virial_xx, want.virial_xx)
                        && close(tally.virial_yy, want.virial_yy)
                        && close(tally.max_length_sq, want.max_length_sq),
                    "L {size}: tally {tally:?} vs bond order {want:?}"
                );
                assert_eq!(rows_seen.into_inner(), n);
                for k in 0..n {
                    assert!(
                        (ax[k] - bx[k]).abs() < 1e-10 && (ay[k] - by[k]).abs() < 1e-10,
                        "L {size} node {k}: {} {} vs {} {}",
                        ax[k],
                        ay[k],
                        bx[k],
                        by[k]
                    );
                }
                results.push((
                    bx,
                    by,
                    [
                        tally.energy,
                        tally.virial_xx,
                        tally.virial_yy,
                        tally.max_length_sq,
                    ]
                    .map(f64::to_bits),
                ));
            }
            assert!(
                results.windows(2).all(|w| w[0] == w[1]),
                "thread count changed the forces or the tally"
            );
        }
    }

    #[test]
    fn node_sums_give_the_same_bits_on_every_vector_unit() {
        let m = 37;
        let cols: Vec<Vec<f64>> = (0..6)
            .map(|c| {
                (0..m)
                    .map(|k| ((k * 7 + c * 13) as f64 * 0.37).sin() * 1e3)
                    .collect()
            })
            .collect();
        let t: [&[f64]; 6] = std::array::from_fn(|c| &cols[c][..]);
        let scalar: Vec<f64> = (0..m)
            .map(|k| t[0][k] + t[1][k] + t[2][k] - t[3][k] - t[4][k] - t[5][k])
            .collect();
        let mut out = vec![f64::NAN; m];
        net_force(&mut out, t);
        assert_eq!(out, scalar);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut out = scalar.iter().map(|_| f64::NAN).collect::<Vec<_>>();
            // SAFETY: the CPU has AVX2; the columns are m long.
            let done = unsafe { net_force_avx2(&mut out, t) };
            assert_eq!(out[..done], scalar[..done]);
        }
    }

    #[test]
    fn breaks_said_to_keep_percolation_keep_it() {
        use crate::network::percolates_y;
        let (mut skipped, mut changed, mut split) = (0, 0, 0);
        let (one, two) = (Threads::new(1), Threads::new(2));
        for (size, seed) in (0..8)
            .map(|s| (16, s))
            .chain((0..3).map(|s| (32, s)))
            .chain([(64, 0)])
        {
            let net = Network::triangular(size, 0.55, seed).unwrap();
            let mut bonds = BondList::from_bonds(&net.bonds);
            let mut kernel = LatticeForces::new(net.n_nodes(), &bonds).unwrap();
            let mut s = seed + 1;
            while !bonds.is_empty() {
                // Batches of 1 to 4 bonds, as one break check removes several, and now and then
                // one of 40, which two threads split.
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let count = if (s >> 56) % 8 == 0 {
                    40
                } else {
                    1 + (s >> 60) as usize % 4
                };
                let mut batch: Vec<usize> = (0..count)
                    .map(|m| ((s >> 20) as usize + 7919 * m) % bonds.len())
                    .collect();
                batch.sort_unstable();
                batch.dedup();
                let pairs: Vec<(usize, usize)> = batch
                    .iter()
                    .map(|&k| (bonds.i[k] as usize, bonds.j[k] as usize))
                    .collect();
                let before = percolates_y(&net.cell, &net.x, &net.y, &bonds.i, &bonds.j);
                bonds.remove_at(&batch);
                assert!(kernel.remove(pairs.iter().map(|&(i, j)| (i as u32, j as u32))));
                let after = percolates_y(&net.cell, &net.x, &net.y, &bonds.i, &bonds.j);
                let keeps = kernel.breaks_keep_percolation(&pairs, &net.cell, &net.x, &net.y, &one);
                if pairs.len() >= 32 {
                    let on_two =
                        kernel.breaks_keep_percolation(&pairs, &net.cell, &net.x, &net.y, &two);
                    assert_eq!(
                        keeps, on_two,
                        "L {size} seed {seed}: two threads decided otherwise"
                    );
                    split += 1;
                }
                if keeps {
                    assert_eq!(
                        before, after,
                        "L {size} seed {seed}: breaks said to keep percolation changed it"
                    );
                    skipped += 1;
                }
                changed += (before != after) as usize;
            }
        }
        assert!(
            skipped > 100 && changed > 0 && split > 10,
            "{skipped} detours, {changed} changes, {split} batches split over two threads"
        );
    }

    #[test]
    fn networks_that_are_not_the_lattice_are_refused() {
        let net = Network::triangular(8, 0.8, 1).unwrap();
        let bonds = BondList::from_bonds(&net.bonds);
        assert!(LatticeForces::new(64, &bonds).is_some());
        let mut doubled = bonds.clone();
        doubled.i.push(bonds.i[0]);
        doubled.j.push(bonds.j[0]);
        doubled.id.push(999);
        assert!(LatticeForces::new(64, &doubled).is_none(), "a slot twice");
        let mut long = bonds.clone();
        long.j[0] = (long.i[0] + 3) % 64;
        assert!(LatticeForces::new(64, &long).is_none(), "not a neighbour");
        assert!(
            LatticeForces::new(63, &BondList::default()).is_none(),
            "not square"
        );
        let mut shuffled = bonds.clone();
        shuffled
            .i
            .iter_mut()
            .chain(shuffled.j.iter_mut())
            .for_each(|v| *v = (*v * 5) % 64);
        assert!(
            LatticeForces::new(64, &shuffled).is_none(),
            "renumbered nodes"
        );
    }
}
