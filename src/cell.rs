//! The periodic, orthogonal 2D simulation box and the one minimum-image displacement.
//!
//! The box is stored as LAMMPS stores it: lower and upper bounds per axis, the length
//! `hi - lo` and its reciprocal. Every bond vector in the crate goes through
//! [`Cell::displacement`], which mirrors the way LAMMPS forms `x[i] - x[ghost]` with the ghost
//! at `x[j] +- L` (the shift is added to the partner's coordinate, not subtracted from the
//! difference), so that rounding matches LAMMPS's ghost atoms.

/// A periodic box [lo, hi) in x and y (length units).
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Lower bounds (xlo, ylo).
    pub lo: [f64; 2],
    /// Upper bounds (xhi, yhi).
    pub hi: [f64; 2],
    /// Lengths hi - lo (Lx, Ly).
    pub len: [f64; 2],
    /// Reciprocal lengths 1 / L, as LAMMPS's `h_inv`.
    pub inv: [f64; 2],
}

/// The affine map that carries positions from one box to another as LAMMPS's remap does
/// (`fix deform ... remap x`): each coordinate to fractions of the old box (x2lamda) and back into
/// the new one (lamda2x), x -> len (inv (x - lo)) + new_lo per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Remap {
    /// The old box's reciprocal lengths (1 / length).
    pub inv: [f64; 2],
    /// The old box's lower bounds (length).
    pub lo: [f64; 2],
    /// The new box's lengths.
    pub len: [f64; 2],
    /// The new box's lower bounds.
    pub new_lo: [f64; 2],
}

impl Remap {
    /// From box `old` into box `new`.
    pub fn between(old: &Cell, new: &Cell) -> Self {
        Remap {
            inv: old.inv,
            lo: old.lo,
            len: new.len,
            new_lo: new.lo,
        }
    }

    /// Coordinate `x` along `axis`, carried into the new box.
    #[inline(always)]
    pub fn apply(&self, axis: usize, x: f64) -> f64 {
        let s = self.inv[axis] * (x - self.lo[axis]);
        self.len[axis] * s + self.new_lo[axis]
    }
}

impl Cell {
    /// A box from explicit bounds.
    pub fn from_bounds(lo: [f64; 2], hi: [f64; 2]) -> Self {
        let mut cell = Cell {
            lo,
            hi,
            len: [0.0; 2],
            inv: [0.0; 2],
        };
        cell.set_bounds(lo, hi);
        cell
    }

    /// A box [0, lx) x [0, ly).
    pub fn new(lx: f64, ly: f64) -> Self {
        Self::from_bounds([0.0, 0.0], [lx, ly])
    }

    /// Sets new bounds and recomputes length and reciprocal (LAMMPS `set_global_box`).
    pub fn set_bounds(&mut self, lo: [f64; 2], hi: [f64; 2]) {
        self.lo = lo;
        self.hi = hi;
        for d in 0..2 {
            self.len[d] = hi[d] - lo[d];
            self.inv[d] = 1.0 / self.len[d];
        }
    }

    /// Box area Lx * Ly (the "volume" LAMMPS divides the pressure by in 2D).
    pub fn area(&self) -> f64 {
        self.len[0] * self.len[1]
    }

    /// Minimum-image difference `a - b` along `axis`, with the image formed as `b +- L`.
    #[inline(always)]
    pub fn delta(&self, axis: usize, a: f64, b: f64) -> f64 {
        let l = self.len[axis];
        let d = a - b;
        if d > 0.5 * l {
            let d1 = a - (b + l);
            if d1 >= -0.5 * l {
                d1
            } else {
                d - l * (d / l).round()
            }
        } else if d < -0.5 * l {
            let d1 = a - (b - l);
            if d1 <= 0.5 * l {
                d1
            } else {
                d - l * (d / l).round()
            }
        } else {
            d
        }
    }

    /// Minimum-image bond vector from node j to node i, (xi - xj, yi - yj).
    #[inline(always)]
    pub fn displacement(&self, xi: f64, yi: f64, xj: f64, yj: f64) -> (f64, f64) {
        (self.delta(0, xi, xj), self.delta(1, yi, yj))
    }

    /// Wraps a coordinate into [lo, hi) the way LAMMPS's `Domain::pbc` does: one shift at most.
    #[inline]
    pub fn wrap(&self, axis: usize, x: f64) -> f64 {
        let (lo, hi, l) = (self.lo[axis], self.hi[axis], self.len[axis]);
        if x < lo {
            x + l
        } else if x >= hi {
            (x - l).max(lo)
        } else {
            x
        }
    }

    /// Fractional coordinate (x - lo) / L with the stored reciprocal (LAMMPS `x2lamda`).
    #[inline(always)]
    pub fn to_fraction(&self, axis: usize, x: f64) -> f64 {
        self.inv[axis] * (x - self.lo[axis])
    }

    /// Coordinate L s + lo from a fractional coordinate (LAMMPS `lamda2x`).
    #[inline(always)]
    pub fn from_fraction(&self, axis: usize, s: f64) -> f64 {
        self.len[axis] * s + self.lo[axis]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_equals_brute_force_search_over_images() {
        let cell = Cell::from_bounds([-0.3, 0.2], [9.7, 7.1]);
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..10_000 {
            for axis in 0..2 {
                let l = cell.len[axis];
                let a = cell.lo[axis] - 0.2 * l + 1.4 * l * next();
                let b = cell.lo[axis] - 0.2 * l + 1.4 * l * next();
                let brute = (-3..=3)
                    .map(|k| a - (b + k as f64 * l))
                    .min_by(|p, q| p.abs().partial_cmp(&q.abs()).unwrap())
                    .unwrap();
                assert!((cell.delta(axis, a, b) - brute).abs() < 1e-12, "{a} {b}");
            }
        }
    }

    #[test]
    fn wrap_puts_coordinates_in_the_box() {
        let cell = Cell::new(4.0, 3.0);
        assert_eq!(cell.wrap(0, -0.5), 3.5);
        assert_eq!(cell.wrap(0, 4.0), 0.0);
        assert_eq!(cell.wrap(1, 3.25), 0.25);
        assert_eq!(cell.wrap(1, 1.0), 1.0);
    }
}
