//! Uniaxial extension along y at a constant engineering strain rate, with the x size fixed and
//! positions remapped affinely every step: LAMMPS's `fix deform 1 y erate R remap x`.

use crate::cell::{Cell, Remap};
use crate::integrate::{remap_positions, Nodes};
use crate::parallel::Threads;

/// The box schedule of one deformation run of `steps` steps (LAMMPS computes it from the run
/// length, so the same doubles need the same `steps`).
#[derive(Clone, Debug, PartialEq)]
pub struct Deform {
    lo_start: f64,
    hi_start: f64,
    lo_stop: f64,
    hi_stop: f64,
    steps: u64,
}

impl Deform {
    /// Extension of `cell` along y at engineering strain rate `rate` (1/tau) for `steps` steps of
    /// `dt`: Ly(n) = Ly0 (1 + rate n dt), growing symmetrically about the box centre.
    pub fn new(cell: &Cell, rate: f64, dt: f64, steps: u64) -> Self {
        let (lo_start, hi_start) = (cell.lo[1], cell.hi[1]);
        let delt = steps as f64 * dt;
        let half_growth = 0.5 * delt * rate * (hi_start - lo_start);
        Deform {
            lo_start,
            hi_start,
            lo_stop: lo_start - half_growth,
            hi_stop: hi_start + half_growth,
            steps,
        }
    }

    /// Number of steps of the run this schedule was made for.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The y bounds after step `n` of the run (n counted from the start of the run).
    pub fn bounds_at(&self, n: u64) -> (f64, f64) {
        let mut delta = n as f64;
        if delta != 0.0 {
            delta /= self.steps as f64;
        }
        (
            self.lo_start + delta * (self.lo_stop - self.lo_start),
            self.hi_start + delta * (self.hi_stop - self.hi_start),
        )
    }

    /// end_of_step of step `n`: map every node to fractional coordinates in the old box (x and
    /// y, as LAMMPS's remap does), set the new box, map back. Velocities are not touched.
    pub fn apply(&self, n: u64, cell: &mut Cell, nodes: &mut Nodes) {
        remap_positions(&self.advance(n, cell), nodes, &Threads::new(1));
    }

    /// The box part of [`Deform::apply`]: sets the box after step `n` and returns the map that
    /// carries the positions into it.
    pub fn advance(&self, n: u64, cell: &mut Cell) -> Remap {
        let (ylo, yhi) = self.bounds_at(n);
        let old = cell.clone();
        cell.set_bounds([old.lo[0], ylo], [old.hi[0], yhi]);
        Remap::between(&old, cell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_grows_linearly_and_ends_at_the_target_strain() {
        let cell = Cell::new(16.0, 13.856406460551018);
        let d = Deform::new(&cell, 0.01, 0.001, 30_000);
        let (lo, hi) = d.bounds_at(30_000);
        assert!(((hi - lo) / cell.len[1] - 1.3).abs() < 1e-12);
        let (lo, hi) = d.bounds_at(10_000);
        assert!(((hi - lo) / cell.len[1] - 1.1).abs() < 1e-12);
        assert_eq!(d.bounds_at(0), (0.0, 13.856406460551018));
    }

    #[test]
    fn remap_is_affine() {
        let mut cell = Cell::new(4.0, 4.0);
        let mut nodes = Nodes::new(vec![1.0, 3.0], vec![1.0, 3.0], vec![0.0; 2], vec![0.0; 2]);
        let d = Deform::new(&cell, 0.1, 1.0, 1);
        d.apply(1, &mut cell, &mut nodes);
        assert!((cell.len[1] - 4.4).abs() < 1e-12);
        assert!((nodes.y[0] - (-0.2 + 1.1)).abs() < 1e-12);
        assert!((nodes.y[1] - (-0.2 + 3.3)).abs() < 1e-12);
        assert_eq!(nodes.x, vec![1.0, 3.0]);
    }
}
