//! Bond rupture with LAMMPS's `fix bond/break` rule: every N steps, each node picks its longest
//! bond among those stretched beyond the threshold; a bond breaks when both its nodes picked it.
//! So a node loses at most one bond per check, and a bond exactly at the threshold survives.

use crate::cell::Cell;
use crate::forces::BondList;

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

/// The breaking rule and its scratch arrays (allocated once).
#[derive(Clone, Debug)]
pub struct Breaker {
    /// Checks happen at steps that are multiples of this.
    pub every: u64,
    /// Squared break length (l0 + lambda)^2; a bond breaks only if r^2 is strictly larger.
    pub max_length_sq: f64,
    longest: Vec<f64>,
    partner: Vec<u32>,
    flagged: Vec<bool>,
}

const NO_PARTNER: u32 = u32::MAX;

impl Breaker {
    /// Checks every `every` steps for bonds longer than `break_length` (= l0 + lambda).
    pub fn new(every: u64, break_length: f64, n_nodes: usize) -> Self {
        Breaker {
            every,
            max_length_sq: break_length * break_length,
            longest: vec![0.0; n_nodes],
            partner: vec![NO_PARTNER; n_nodes],
            flagged: Vec::new(),
        }
    }

    /// Whether step `n` (LAMMPS's step counter) is a check step.
    pub fn is_check_step(&self, n: u64) -> bool {
        n % self.every == 0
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
        self.longest.fill(0.0);
        self.partner.fill(NO_PARTNER);
        let mut candidates = false;
        for k in 0..bonds.len() {
            let (i, j) = (bonds.i[k] as usize, bonds.j[k] as usize);
            let (dx, dy) = cell.displacement(x[i], y[i], x[j], y[j]);
            let rsq = dx * dx + dy * dy;
            if rsq <= self.max_length_sq {
                continue;
            }
            candidates = true;
            // Strict comparison: on a tie the bond earlier in the list keeps the pick.
            if rsq > self.longest[i] {
                self.longest[i] = rsq;
                self.partner[i] = j as u32;
            }
            if rsq > self.longest[j] {
                self.longest[j] = rsq;
                self.partner[j] = i as u32;
            }
        }
        if !candidates {
            return 0;
        }
        self.flagged.clear();
        self.flagged.resize(bonds.len(), false);
        let before = broken.len();
        for k in 0..bonds.len() {
            let (i, j) = (bonds.i[k], bonds.j[k]);
            if self.partner[i as usize] == j && self.partner[j as usize] == i {
                self.flagged[k] = true;
                // A duplicated bond (same pair twice) breaks once per check.
                self.partner[i as usize] = NO_PARTNER;
                broken.push(BrokenBond {
                    id: bonds.id[k],
                    i,
                    j,
                    length: self.longest[i as usize].sqrt(),
                });
            }
        }
        bonds.remove_flagged(&self.flagged);
        broken.len() - before
    }
}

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
        };
        (Cell::new(100.0, 100.0), x, vec![1.0; n], bonds)
    }

    #[test]
    fn a_node_with_two_long_bonds_loses_only_its_longest() {
        let (cell, x, y, mut bonds) = chain(&[1.05, 1.06]);
        let mut b = Breaker::new(100, 1.03, 3);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
        assert_eq!(broken[0].id, 2);
        assert_eq!(bonds.id, vec![1]);
        // The next check takes the other one.
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
        assert!(bonds.is_empty());
    }

    #[test]
    fn equal_bonds_break_the_earlier_first() {
        let (cell, x, y, mut bonds) = chain(&[1.25, 1.25]);
        let mut b = Breaker::new(100, 1.03, 3);
        let mut broken = Vec::new();
        b.check(&cell, &x, &y, &mut bonds, &mut broken);
        assert_eq!(broken.iter().map(|b| b.id).collect::<Vec<_>>(), vec![1]);
    }

    #[test]
    fn a_bond_exactly_at_the_threshold_does_not_break() {
        let (cell, _, y, mut bonds) = chain(&[1.0]);
        let x = vec![0.0, 1.03];
        let mut b = Breaker::new(100, 1.03, 2);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 0);
        let x = vec![0.0, 1.03f64.next_up_approx()];
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 1);
    }

    #[test]
    fn no_bond_below_threshold_ever_breaks() {
        let (cell, x, y, mut bonds) = chain(&[1.02, 1.01, 0.9, 1.029]);
        let mut b = Breaker::new(100, 1.03, 5);
        let mut broken = Vec::new();
        assert_eq!(b.check(&cell, &x, &y, &mut bonds, &mut broken), 0);
        assert_eq!(bonds.len(), 4);
    }

    #[test]
    fn a_bond_whose_partner_prefers_another_survives_this_check() {
        // 0-1 long, 1-2 longer: node 1 picks 1-2, node 0 picks 0-1: only 1-2 breaks.
        let (cell, x, y, mut bonds) = chain(&[1.1, 1.2, 1.0]);
        let mut b = Breaker::new(100, 1.03, 4);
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
