//! Checks of a network's geometry against its box and its springs, for networks that come from
//! a file: bonds that start stretched beyond their rupture length, and bonds that span an empty
//! strip of the box (a sheet placed in a larger periodic box, its wrap bonds stretched across
//! the gap). A generated lattice passes both.

use super::Network;

/// One bond of a network, as a reader of the data file names it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondAt {
    /// Bond id (the data file's).
    pub id: u64,
    /// Atom ids of its two ends (atom1, atom2).
    pub atoms: (u64, u64),
    /// Minimum-image length (length units).
    pub length: f64,
}

/// The bonds longer than a length: how many, and the first in bond order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LongBonds {
    /// How many bonds are longer.
    pub count: usize,
    /// The first of them.
    pub first: BondAt,
}

/// A bond that crosses an empty strip of the box along one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StripCrossing {
    /// 0 for x, 1 for y.
    pub axis: usize,
    /// The empty strip: no node has a coordinate strictly inside (lo, hi) (length units; hi may
    /// exceed the box's upper bound when the strip wraps round).
    pub strip: (f64, f64),
    /// The box's length along the axis.
    pub box_length: f64,
    /// The bond that crosses it.
    pub bond: BondAt,
}

impl Network {
    /// The minimum-image length of bond `k` (list position), as the spring kernel measures it:
    /// sqrt(dx dx + dy dy).
    pub fn bond_length(&self, k: usize) -> f64 {
        let b = self.bonds[k];
        let (i, j) = (b.i as usize, b.j as usize);
        let (dx, dy) = self
            .cell
            .displacement(self.x[i], self.y[i], self.x[j], self.y[j]);
        (dx * dx + dy * dy).sqrt()
    }

    fn bond_at(&self, k: usize) -> BondAt {
        let b = self.bonds[k];
        BondAt {
            id: b.id,
            atoms: (self.tags[b.i as usize], self.tags[b.j as usize]),
            length: self.bond_length(k),
        }
    }

    /// The bonds whose minimum-image length exceeds `limit(list position)`, or `None` when
    /// there are none.
    pub fn bonds_longer_than(&self, limit: impl Fn(usize) -> f64) -> Option<LongBonds> {
        let mut found: Option<LongBonds> = None;
        for k in 0..self.bonds.len() {
            let bond = self.bond_at(k);
            if bond.length > limit(k) {
                match &mut found {
                    Some(f) => f.count += 1,
                    None => {
                        found = Some(LongBonds {
                            count: 1,
                            first: bond,
                        })
                    }
                }
            }
        }
        found
    }

    /// A bond that crosses an empty strip wider than `min_gap` (length units), along x or y:
    /// the widest gap between consecutive node coordinates on the periodic axis, and the first
    /// bond whose minimum-image segment spans it. `None` when no such strip is crossed.
    pub fn bond_across_empty_strip(&self, min_gap: f64) -> Option<StripCrossing> {
        for axis in 0..2 {
            let coords = if axis == 0 { &self.x } else { &self.y };
            let (lo, hi) = widest_gap(coords, self.cell.len[axis])?;
            if hi - lo <= min_gap {
                continue;
            }
            let len = self.cell.len[axis];
            let centre = lo + 0.5 * (hi - lo);
            for k in 0..self.bonds.len() {
                let b = self.bonds[k];
                let (i, j) = (b.i as usize, b.j as usize);
                let (dx, dy) = self
                    .cell
                    .displacement(self.x[i], self.y[i], self.x[j], self.y[j]);
                let step = if axis == 0 { dx } else { dy };
                // The segment from node j by `step` along the periodic axis crosses the strip
                // when it passes the strip's centre (no node lies inside the strip).
                let ahead = (centre - coords[j]).rem_euclid(len);
                let crosses = if step >= 0.0 {
                    ahead < step
                } else {
                    ahead > len + step
                };
                if crosses {
                    return Some(StripCrossing {
                        axis,
                        strip: (lo, hi),
                        box_length: len,
                        bond: self.bond_at(k),
                    });
                }
            }
        }
        None
    }
}

/// The widest gap between consecutive coordinates on a periodic axis of length `len`: (lo, hi)
/// with hi - lo the gap (hi may exceed the largest coordinate by wrapping round). `None` for
/// fewer than two coordinates.
fn widest_gap(coords: &[f64], len: f64) -> Option<(f64, f64)> {
    if coords.len() < 2 {
        return None;
    }
    let mut sorted = coords.to_vec();
    sorted.sort_by(f64::total_cmp);
    let last = *sorted.last()?;
    let mut best = (last, sorted[0] + len);
    for w in sorted.windows(2) {
        if w[1] - w[0] > best.1 - best.0 {
            best = (w[0], w[1]);
        }
    }
    Some(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::network::Bond;

    /// A row of `n` nodes at spacing 1 along x, in a box `box_x` wide, bonded in a ring.
    fn ring(n: usize, box_x: f64) -> Network {
        let bonds = (0..n)
            .map(|k| Bond {
                i: k as u32,
                j: ((k + 1) % n) as u32,
                id: k as u64 + 1,
                kind: 0,
            })
            .collect();
        Network {
            cell: Cell::new(box_x, 10.0),
            x: (0..n).map(|k| k as f64).collect(),
            y: vec![5.0; n],
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            tags: (1..=n as u64).collect(),
            bonds,
            coeffs: Vec::new(),
        }
    }

    #[test]
    fn a_generated_lattice_has_no_long_bond_and_no_empty_strip() {
        let net = Network::triangular(16, 0.8, 3).unwrap();
        assert_eq!(net.bonds_longer_than(|_| 1.0 + 1e-9), None);
        assert_eq!(net.bond_across_empty_strip(2.0), None);
    }

    #[test]
    fn a_ring_that_fills_its_box_crosses_no_strip() {
        assert_eq!(ring(8, 8.0).bond_across_empty_strip(2.0), None);
    }

    #[test]
    fn a_sheet_in_a_larger_box_names_its_wrap_bond() {
        let net = ring(8, 12.0);
        let crossing = net.bond_across_empty_strip(2.0).unwrap();
        assert_eq!(crossing.axis, 0);
        assert_eq!(crossing.strip, (7.0, 12.0));
        assert_eq!(crossing.bond.id, 8);
        assert_eq!(crossing.bond.atoms, (8, 1));
        assert!((crossing.bond.length - 5.0).abs() < 1e-12);
        let long = net.bonds_longer_than(|_| 1.5).unwrap();
        assert_eq!((long.count, long.first.id), (1, 8));
    }
}
