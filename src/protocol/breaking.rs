//! Bond rupture with LAMMPS's `fix bond/break` rule: every N steps, each node picks its longest
//! bond among those stretched beyond the threshold; a bond breaks when both its nodes picked it.
//! So a node loses at most one bond per check, and a bond exactly at the threshold survives.
//! Bonds of several kinds with their own thresholds are checked kind by kind, in kind order, as
//! one `fix bond/break` per bond type does (a node may lose one bond of each kind per check).

use crate::cell::Cell;
use crate::forces::BondList;
use crate::parallel::Threads;
use std::collections::HashMap;

/// One bond that broke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrokenBond {
    /// Bond id (data-file numbering, 1-based).
    pub id: u64,
    /// Storing node index.
    pub i: u32,
    /// Partner node index.
    pub j: u32,
    /// Length at the check (length units).
    pub length: f64,
}

/// The breaking rule and its scratch (sized by the candidates, not the network: a check where
/// nothing is stretched beyond the threshold touches no memory but the bond loop's).
#[derive(Clone, Debug)]
pub struct Breaker {
    /// Checks happen at steps that are multiples of this.
    pub every: u64,
    /// Squared break length (r0 + lambda)^2, the largest of the kinds'; a bond breaks only if
    /// r^2 is strictly larger than its kind's.
    pub max_length_sq: f64,
    /// Squared break length of each bond kind (one entry when the bonds are alike).
    by_kind_sq: Vec<f64>,
    /// Bonds beyond their threshold in this check: (list position, r^2), in list order.
    candidates: Vec<(usize, f64)>,
    /// Each candidate node's pick: (longest r^2, partner).
    picks: HashMap<u32, (f64, u32)>,
    /// List positions of the bonds that break in this check.
    gone: Vec<usize>,
}

impl Breaker {
    /// Checks every `every` steps for bonds longer than `break_length` (= l0 + lambda).
    pub fn new(every: u64, break_length: f64) -> Self {
        Breaker::by_kind(every, &[break_length])
    }

    /// Checks every `every` steps, kind by kind: a bond of kind t breaks beyond
    /// `break_lengths[t]` (its own r0 + lambda). One kind is [`Breaker::new`].
    ///
    /// # Panics
    /// If `break_lengths` is empty.
    pub fn by_kind(every: u64, break_lengths: &[f64]) -> Self {
        assert!(!break_lengths.is_empty(), "a breaker needs a break length");
        let by_kind_sq: Vec<f64> = break_lengths.iter().map(|l| l * l).collect();
        Breaker {
            every,
            max_length_sq: by_kind_sq.iter().copied().fold(0.0, f64::max),
            by_kind_sq,
            candidates: Vec::new(),
            picks: HashMap::new(),
            gone: Vec::new(),
        }
    }

    /// Whether the bond kinds have their own thresholds (no shortcut list serves then).
    pub fn is_by_kind(&self) -> bool {
        self.by_kind_sq.len() > 1
    }

    /// Whether step `n` (LAMMPS's step counter) is a check step.
    pub fn is_check_step(&self, n: u64) -> bool {
        n.is_multiple_of(self.every)
    }

    /// One check: removes the bonds that break (keeping the order of the rest) and appends them
    /// to `broken`. Returns how many broke.
    pub fn check(
        &mut self,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        bonds: &mut BondList,
        broken: &mut Vec<BrokenBond>,
    ) -> usize {
        self.check_with_height(cell, x, y, None, bonds, broken, &Threads::new(1))
    }

    /// [`Breaker::check`] with bond lengths that include z (see [`crate::forces::Height`]),
    /// the list compacted on `threads`.
    #[allow(clippy::too_many_arguments)]
    pub fn check_with_height(
        &mut self,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        z: Option<&[f64]>,
        bonds: &mut BondList,
        broken: &mut Vec<BrokenBond>,
        threads: &Threads,
    ) -> usize {
        self.candidates.clear();
        for k in 0..bonds.len() {
            self.measure(cell, x, y, z, bonds, k);
        }
        self.break_candidates(bonds, broken, threads)
    }

    /// [`Breaker::check`] where only the bonds at list positions `maybe` (increasing) can be
    /// beyond the threshold (a superset of those that are, e.g. from
    /// [`crate::forces::lattice::LatticeForces::stretched_bonds`]): the same bonds break.
    #[allow(clippy::too_many_arguments)]
    pub fn check_listed(
        &mut self,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        maybe: &[usize],
        bonds: &mut BondList,
        broken: &mut Vec<BrokenBond>,
        threads: &Threads,
    ) -> usize {
        assert!(!self.is_by_kind(), "a listed check has one threshold");
        self.candidates.clear();
        for &k in maybe {
            self.measure(cell, x, y, None, bonds, k);
        }
        self.break_candidates(bonds, broken, threads)
    }

    /// Adds the bond at list position k to the candidates if it is beyond its kind's threshold.
    #[inline(always)]
    fn measure(
        &mut self,
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        z: Option<&[f64]>,
        bonds: &BondList,
        k: usize,
    ) {
        let (i, j) = (bonds.i[k] as usize, bonds.j[k] as usize);
        let (dx, dy) = cell.displacement(x[i], y[i], x[j], y[j]);
        let dz = z.map_or(0.0, |z| z[i] - z[j]);
        let rsq = dx * dx + dy * dy + dz * dz;
        let threshold = match self.by_kind_sq.as_slice() {
            [one] => *one,
            by_kind => by_kind[bonds.kind[k] as usize],
        };
        if rsq > threshold {
            self.candidates.push((k, rsq));
        }
    }

    /// The rule on the candidates, kind by kind in kind order (each kind's in list order), as
    /// one `fix bond/break` per type: the positions do not move between them, so each kind's
    /// candidates are those of one measuring pass. Removes the bonds that break and appends
    /// them to `broken`; returns how many broke.
    fn break_candidates(
        &mut self,
        bonds: &mut BondList,
        broken: &mut Vec<BrokenBond>,
        threads: &Threads,
    ) -> usize {
        if self.candidates.is_empty() {
            return 0;
        }
        let Breaker {
            by_kind_sq,
            candidates,
            picks,
            gone,
            ..
        } = self;
        let before = broken.len();
        gone.clear();
        if by_kind_sq.len() == 1 {
            break_pairs(candidates, bonds, picks, broken, gone);
        } else {
            candidates.sort_by_key(|&(k, _)| bonds.kind[k]); // stable: list order within a kind
            for kind in candidates.chunk_by(|a, b| bonds.kind[a.0] == bonds.kind[b.0]) {
                break_pairs(kind, bonds, picks, broken, gone);
            }
        }
        gone.sort_unstable();
        bonds.remove_at_on(gone, threads);
        broken.len() - before
    }
}

/// The rule on one kind's candidates (in list order): each node picks its longest candidate
/// (strict comparison: on a tie the bond earlier in the list keeps the pick), and a pair breaks
/// when both its nodes picked it. As in LAMMPS, each of the two nodes then deletes the first
/// copy of the bond it stores: a pair stored twice by the same node loses one copy per check, a
/// pair stored once by each node loses both. Appends the breaks to `broken` and their list
/// positions to `gone`.
fn break_pairs(
    candidates: &[(usize, f64)],
    bonds: &BondList,
    picks: &mut HashMap<u32, (f64, u32)>,
    broken: &mut Vec<BrokenBond>,
    gone: &mut Vec<usize>,
) {
    picks.clear();
    for &(k, rsq) in candidates {
        let (i, j) = (bonds.i[k], bonds.j[k]);
        for (node, other) in [(i, j), (j, i)] {
            let pick = picks.entry(node).or_insert((0.0, NO_PARTNER));
            if rsq > pick.0 {
                *pick = (rsq, other);
            }
        }
    }
    let mut deleted = std::collections::HashSet::new();
    for &(k, rsq) in candidates {
        let (i, j) = (bonds.i[k], bonds.j[k]);
        if picks[&i].1 == j && picks[&j].1 == i && deleted.insert((i, j)) {
            gone.push(k);
            broken.push(BrokenBond {
                id: bonds.id[k],
                i,
                j,
                length: rsq.sqrt(),
            });
        }
    }
}

const NO_PARTNER: u32 = u32::MAX;

#[cfg(test)]
mod tests {
    use super::*;

    fn chain(lengths: &[f64]) -> (Cell, Vec<f64>, Vec<f64>, BondList) {
        let mut x = vec![1.0];
        for l in lengths {
            x.push(x.last().unwrap() + l);
        }
        let n = x.len();
        let bonds = BondList {
            i: (0..n as u32 - 1).collect(),
            j: (1..n as u32).collect(),
            id: (1..n as u64).collect(),
            kind: vec![0; n - 1],
        };
        (Cell::new(100.0, 100.0), x, vec![1.0; n], bonds)
    }

    #[test]
    fn a_node_with_two_long_bonds_loses_only_its_longest() {
        let (cell, x, y, mut bonds) = chain(&[1.05, 1.06]);
        let mut b = Breaker::new(100, 1.03);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
        assert_eq!(broken[0].id, 2);
        assert_eq!(bonds.id, vec![1]);
        // The next check takes the other one.
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
        assert!(bonds.is_empty());
    }

    #[test]
    fn a_pair_stored_twice_by_one_node_loses_one_copy_and_a_pair_stored_by_both_loses_both() {
        let cell = Cell::new(100.0, 100.0);
        let (x, y) = (vec![1.0, 2.1], vec![1.0, 1.0]);
        let mut b = Breaker::new(100, 1.03);
        let mut same = BondList {
            i: vec![0, 0],
            j: vec![1, 1],
            id: vec![1, 2],
            kind: vec![0; 2],
        };
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut same, &mut broken), 1);
        assert_eq!(same.id, vec![2]);
        let mut both = BondList {
            i: vec![0, 1],
            j: vec![1, 0],
            id: vec![1, 2],
            kind: vec![0; 2],
        };
        assert_eq!(b.check(&cell, &x, &y, &mut both, &mut broken), 2);
        assert!(both.is_empty());
    }

    #[test]
    fn kinds_are_checked_one_after_the_other_each_with_its_own_threshold() {
        // 0-1 (kind 0) and 1-2 (kind 1) both beyond their thresholds: one rule for both breaks
        // only the longer, a rule per kind breaks both (node 1 loses one bond of each kind).
        let (cell, x, y, mut bonds) = chain(&[1.05, 1.06, 1.0]);
        bonds.kind = vec![0, 1, 1];
        let mut broken = Vec::new();
        let mut by_kind = Breaker::by_kind(100, &[1.03, 1.04]);
        assert_eq!(by_kind.check(&cell, &x, &y, &mut bonds, &mut broken), 2);
        assert_eq!(broken.iter().map(|b| b.id).collect::<Vec<_>>(), vec![1, 2]);
        assert_eq!((bonds.id.clone(), bonds.kind.clone()), (vec![3], vec![1]));
        // Kind 1's threshold above 1.06: only the kind-0 bond breaks.
        let (cell, x, y, mut bonds) = chain(&[1.05, 1.06, 1.0]);
        bonds.kind = vec![0, 1, 1];
        let mut b = Breaker::by_kind(100, &[1.03, 1.07]);
        broken.clear();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
        assert_eq!(broken[0].id, 1);
        let (cell, x, y, mut bonds) = chain(&[1.05, 1.06, 1.0]);
        broken.clear();
        assert_eq!(
            Breaker::new(100, 1.03).check(&cell, &x, &y, &mut bonds, &mut broken),
            1
        );
    }

    #[test]
    fn equal_bonds_break_the_earlier_first() {
        let (cell, x, y, mut bonds) = chain(&[1.25, 1.25]);
        let mut b = Breaker::new(100, 1.03);
        let mut broken = Vec::new();
        b.check(&cell, &x, &y, &mut bonds, &mut broken);
        assert_eq!(broken.iter().map(|b| b.id).collect::<Vec<_>>(), vec![1]);
    }

    #[test]
    fn a_bond_exactly_at_the_threshold_does_not_break() {
        let (cell, _, y, mut bonds) = chain(&[1.0]);
        let x = vec![0.0, 1.03];
        let mut b = Breaker::new(100, 1.03);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 0);
        let x = vec![0.0, 1.03f64.next_up_approx()];
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
    }

    #[test]
    fn no_bond_below_threshold_ever_breaks() {
        let (cell, x, y, mut bonds) = chain(&[1.02, 1.01, 0.9, 1.029]);
        let mut b = Breaker::new(100, 1.03);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 0);
        assert_eq!(bonds.len(), 4);
    }

    #[test]
    fn a_bond_whose_partner_prefers_another_survives_this_check() {
        // 0-1 long, 1-2 longer: node 1 picks 1-2, node 0 picks 0-1: only 1-2 breaks.
        let (cell, x, y, mut bonds) = chain(&[1.1, 1.2, 1.0]);
        let mut b = Breaker::new(100, 1.03);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
        assert_eq!(broken[0].id, 2);
    }

    trait NextUp {
        fn next_up_approx(self) -> f64;
    }
    impl NextUp for f64 {
        fn next_up_approx(self) -> f64 {
            f64::from_bits(self.to_bits() + 1)
        }
    }
}
