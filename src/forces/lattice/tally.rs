//! The spring tally of the lattice kernel's tallying steps (energy, virial, longest bond), summed
//! from the slot forces of each row while the row is in cache, so that a trace row needs no
//! separate pass over the bond list.
//!
//! Per intact slot with bond vector d (minimum image) and force f = d fbond on its owner:
//! energy K (r - r0)^2 = |f|^2 / (4K) (|f| = 2K |r - r0|, no square root), virial d_x f_x and
//! d_y f_y (LAMMPS's `virial[0]`, `virial[1]`), and r^2. Absent slots have f = 0 and add
//! nothing. The sums run in [`LANES`] fixed lanes over the row, then lane by lane, then row by
//! row in row order: the same additions in the same order on every vector unit and for any
//! split of the rows over threads. They differ from the bond-order pass's sums only in
//! summation order and rounding.

use super::super::bond_pass::{fold, BondConsts};
use super::super::SpringTally;

/// Partial sums per lane.
const LANES: usize = 8;

/// One row's partial sums, lane by lane.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct RowSums {
    energy: [f64; LANES],
    virial_xx: [f64; LANES],
    virial_yy: [f64; LANES],
    max_length_sq: [f64; LANES],
}

impl RowSums {
    /// The row's tally: the lanes added in lane order.
    pub(super) fn total(&self) -> SpringTally {
        let add = |lanes: &[f64; LANES]| lanes.iter().fold(0.0, |sum, v| sum + v);
        SpringTally {
            energy: add(&self.energy),
            virial_xx: add(&self.virial_xx),
            virial_yy: add(&self.virial_yy),
            max_length_sq: self.max_length_sq.iter().fold(0.0f64, |m, &v| m.max(v)),
        }
    }
}

/// The sum of row tallies in row order.
pub(super) fn sum_rows(rows: &[SpringTally]) -> SpringTally {
    rows.iter()
        .fold(SpringTally::default(), |t, r| SpringTally {
            energy: t.energy + r.energy,
            virial_xx: t.virial_xx + r.virial_xx,
            virial_yy: t.virial_yy + r.virial_yy,
            max_length_sq: t.max_length_sq.max(r.max_length_sq),
        })
}

crate::simd::multiversion! {
    /// Adds one direction's slots of a row to `sums`: slot b joins (ends[0][b], ends[1][b]) to
    /// (ends[2][b], ends[3][b]), present if `present[b]` is non-zero, with force (px[b], py[b]).
    pub(super) fn add_slots(c: &BondConsts, ends: [&[f64]; 4], present: &[u8], px: &[f64], py: &[f64], sums: &mut RowSums) => add_slots_generic
}

#[inline(always)]
fn add_slots_generic(
    c: &BondConsts,
    ends: [&[f64]; 4],
    present: &[u8],
    px: &[f64],
    py: &[f64],
    sums: &mut RowSums,
) {
    let m = px.len();
    assert!(
        py.len() == m && present.len() >= m && ends.iter().all(|e| e.len() >= m),
        "columns shorter than the slots"
    );
    let whole = m / LANES * LANES;
    for lo in (0..whole).step_by(LANES) {
        let lanes = |column: &[f64]| -> [f64; LANES] {
            column[lo..lo + LANES].try_into().expect("a full block")
        };
        let [xi, yi, xj, yj] = ends.map(lanes);
        let (fx, fy) = (lanes(px), lanes(py));
        let keep: [u8; LANES] = present[lo..lo + LANES].try_into().expect("a full block");
        for k in 0..LANES {
            add_slot(
                c,
                [xi[k], yi[k], xj[k], yj[k]],
                keep[k],
                [fx[k], fy[k]],
                k,
                sums,
            );
        }
    }
    for b in whole..m {
        add_slot(
            c,
            ends.map(|e| e[b]),
            present[b],
            [px[b], py[b]],
            b - whole,
            sums,
        );
    }
}

/// Adds one slot with ends (x_i, y_i, x_j, y_j), presence flag and force to `lane`.
#[inline(always)]
fn add_slot(
    c: &BondConsts,
    ends: [f64; 4],
    present: u8,
    force: [f64; 2],
    lane: usize,
    sums: &mut RowSums,
) {
    let [xi, yi, xj, yj] = ends;
    let [fx, fy] = force;
    let dx = fold(xi - xj, c.len[0], c.half[0]);
    let dy = fold(yi - yj, c.len[1], c.half[1]);
    // 1 / (4K) = -1 / (2 k2), k2 = -2K.
    sums.energy[lane] += (fx * fx + fy * fy) * (-0.5 / c.k2);
    sums.virial_xx[lane] += dx * fx;
    sums.virial_yy[lane] += dy * fy;
    let rsq = if present != 0 { dx * dx + dy * dy } else { 0.0 };
    sums.max_length_sq[lane] = sums.max_length_sq[lane].max(rsq);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::forces::Spring;

    #[test]
    fn every_vector_unit_gives_the_baseline_bits() {
        let m = 203;
        let wave = |a: f64, scale: f64| {
            (0..m)
                .map(|k| (k as f64 * a).sin() * scale)
                .collect::<Vec<f64>>()
        };
        let (xi, yi, xj, yj) = (
            wave(0.1, 60.0),
            wave(0.2, 50.0),
            wave(0.3, 60.0),
            wave(0.4, 50.0),
        );
        let (px, py) = (wave(0.5, 30.0), wave(0.6, 30.0));
        let present: Vec<u8> = (0..m).map(|k| (k % 3 != 1) as u8).collect();
        let c = BondConsts::new(
            Spring {
                k: 500.0,
                rest_length: 1.0,
            },
            &Cell::new(128.0, 110.0),
        );
        let (mut a, mut b) = (RowSums::default(), RowSums::default());
        add_slots(&c, [&xi, &yi, &xj, &yj], &present, &px, &py, &mut a);
        add_slots_generic(&c, [&xi, &yi, &xj, &yj], &present, &px, &py, &mut b);
        let bits = |t: SpringTally| {
            [t.energy, t.virial_xx, t.virial_yy, t.max_length_sq].map(f64::to_bits)
        };
        assert_eq!(bits(a.total()), bits(b.total()));
    }
}
