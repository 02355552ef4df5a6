//! FIRE energy minimisation (Bitzek et al., Phys. Rev. Lett. 97, 170201 (2006), with the
//! semi-implicit Euler step and the half step back of FIRE 2.0, Guénolé et al., Comput. Mater.
//! Sci. 175, 109584 (2020)): damped dynamics whose velocity is steered along the force while the
//! power F.v stays positive, stopped and restarted with a shorter step when it turns negative.
//!
//! The minimiser moves node positions in a fixed box until no node feels a force larger than
//! the tolerance: max_i |F_i| <= tol (energy / length), LAMMPS's `min_modify norm max`.

use crate::cell::Cell;
use crate::forces::{springs, BondList, Spring, SpringTally};

/// FIRE's constants, Bitzek et al.'s (LAMMPS's `min_style fire` waits 20 steps and starts alpha at
/// 0.25: the path differs, the minimum it reaches does not).
const DELAY_STEPS: u32 = 5;
const DT_GROW: f64 = 1.1;
const DT_SHRINK: f64 = 0.5;
const ALPHA_START: f64 = 0.1;
const ALPHA_SHRINK: f64 = 0.99;
/// The step never shrinks below this fraction of the first (FIRE 2.0's dt_min).
const DT_MIN_FRACTION: f64 = 0.02;

/// Iteration budget of one minimisation (also each `minimize` of the LAMMPS deck).
pub const MAX_ITERATIONS: u64 = 10_000_000;

/// How a minimisation ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Minimised {
    /// Iterations taken (force evaluations after the first).
    pub iterations: u64,
    /// The largest force on a node at the end (energy / length).
    pub max_force: f64,
    /// Energy, virial and longest bond of the final positions (of [`springs`]'s tally).
    pub tally: SpringTally,
}

/// Why a minimisation did not reach its tolerance.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum FireError {
    /// Not converged within the iteration budget.
    #[error(
        "FIRE did not bring the largest force below {tolerance:e} within {iterations} iterations \
         (it is {max_force:e}); give a larger fire_force_tolerance"
    )]
    NotConverged {
        iterations: u64,
        max_force: f64,
        tolerance: f64,
    },
    /// A force or position became non-finite.
    #[error("FIRE diverged (a force became non-finite) after {iterations} iterations")]
    Diverged { iterations: u64 },
}

/// A FIRE minimiser for a spring network of nodes of mass `mass`, with the scratch columns it
/// reuses from one minimisation to the next.
pub struct Fire {
    /// Starting and largest step (tau-like units of the fictitious dynamics).
    dt_start: f64,
    dt_max: f64,
    /// Force tolerance (energy / length).
    pub tolerance: f64,
    /// Iteration budget of one minimisation.
    pub max_iterations: u64,
    mass: f64,
    vx: Vec<f64>,
    vy: Vec<f64>,
    fx: Vec<f64>,
    fy: Vec<f64>,
}

impl Fire {
    /// A minimiser for `n` nodes of mass `mass` held by springs of force constant at most
    /// `stiffest` (2 K, energy / length^2): its largest step is 0.9 of the explicit step's
    /// stability bound 2 / omega_max with omega_max^2 = 9 * stiffest / mass (the full triangular
    /// lattice's is 6 * stiffest / mass, which bounds every network cut from it; 9 leaves a
    /// margin for networks from data files), its first a tenth of that, its smallest 1/500.
    pub fn new(n: usize, mass: f64, stiffest: f64, tolerance: f64) -> Self {
        let dt_max = 0.9 * 2.0 / (9.0 * stiffest / mass).sqrt();
        Fire {
            dt_start: 0.1 * dt_max,
            dt_max,
            tolerance,
            max_iterations: MAX_ITERATIONS,
            mass,
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            fx: vec![0.0; n],
            fy: vec![0.0; n],
        }
    }

    /// The first step of each minimisation (its largest is ten times it).
    pub fn first_step(&self) -> f64 {
        self.dt_start
    }

    /// Moves `x`, `y` (the box `cell` fixed) to a minimum of the springs' energy, bond b's
    /// spring `springs_by_kind[kind[b]]`.
    pub fn minimise(
        &mut self,
        cell: &Cell,
        springs_by_kind: &[Spring],
        bonds: &BondList,
        x: &mut [f64],
        y: &mut [f64],
    ) -> Result<Minimised, FireError> {
        let n = x.len();
        self.vx.clear();
        self.vx.resize(n, 0.0);
        self.vy.clear();
        self.vy.resize(n, 0.0);
        self.fx.resize(n, 0.0);
        self.fy.resize(n, 0.0);
        let (mut dt, mut alpha, mut positive_steps) = (self.dt_start, ALPHA_START, 0u32);
        self.forces::<false>(cell, springs_by_kind, bonds, x, y);
        for iterations in 0.. {
            let Scan {
                max_force,
                power,
                force_norm,
            } = self.scan();
            if !max_force.is_finite() {
                return Err(FireError::Diverged { iterations });
            }
            if max_force <= self.tolerance {
                // The energy and virial of the minimum only: the same forces again, tallied.
                let tally = self.forces::<true>(cell, springs_by_kind, bonds, x, y);
                return Ok(Minimised {
                    iterations,
                    max_force,
                    tally,
                });
            }
            if iterations >= self.max_iterations {
                return Err(FireError::NotConverged {
                    iterations,
                    max_force,
                    tolerance: self.tolerance,
                });
            }
            if power > 0.0 {
                positive_steps += 1;
                if positive_steps > DELAY_STEPS {
                    dt = (dt * DT_GROW).min(self.dt_max);
                    alpha *= ALPHA_SHRINK;
                }
            } else {
                // Uphill (or at rest, as at the start): half a step back, stop, and go on more
                // carefully; during the first DELAY_STEPS the step keeps its size (FIRE 2.0's
                // initial delay).
                positive_steps = 0;
                if iterations >= u64::from(DELAY_STEPS) {
                    dt = (dt * DT_SHRINK).max(DT_MIN_FRACTION * self.dt_start);
                    alpha = ALPHA_START;
                }
                for k in 0..n {
                    x[k] -= 0.5 * dt * self.vx[k];
                    y[k] -= 0.5 * dt * self.vy[k];
                }
                self.vx.fill(0.0);
                self.vy.fill(0.0);
            }
            // Semi-implicit Euler, then the velocity turned towards the force. Each sum runs
            // over the nodes in order in its own accumulator (its bits do not depend on the
            // sums beside it in the loop).
            let kick = dt / self.mass;
            let (mut vxx, mut vyy) = (-0.0, -0.0);
            for k in 0..n {
                self.vx[k] += kick * self.fx[k];
                self.vy[k] += kick * self.fy[k];
                vxx += self.vx[k] * self.vx[k];
                vyy += self.vy[k] * self.vy[k];
            }
            let speed = (vxx + vyy).sqrt();
            let steer = if force_norm > 0.0 {
                alpha * speed / force_norm
            } else {
                0.0
            };
            for k in 0..n {
                self.vx[k] = (1.0 - alpha) * self.vx[k] + steer * self.fx[k];
                self.vy[k] = (1.0 - alpha) * self.vy[k] + steer * self.fy[k];
                x[k] += dt * self.vx[k];
                y[k] += dt * self.vy[k];
            }
            self.forces::<false>(cell, springs_by_kind, bonds, x, y);
        }
        unreachable!("the loop returns")
    }

    /// The spring forces at `x`, `y` into the minimiser's force columns, with their energy and
    /// virial when `TALLY` (the forces' bits do not depend on it).
    fn forces<const TALLY: bool>(
        &mut self,
        cell: &Cell,
        springs_by_kind: &[Spring],
        bonds: &BondList,
        x: &[f64],
        y: &[f64],
    ) -> SpringTally {
        let (fx, fy) = (&mut self.fx, &mut self.fy);
        // One kind: its spring for every bond, without a lookup per bond (the same numbers).
        match springs_by_kind {
            [one] => springs::<TALLY, Spring>(one, cell, x, y, bonds, fx, fy),
            _ => springs::<TALLY, [Spring]>(springs_by_kind, cell, x, y, bonds, fx, fy),
        }
    }

    /// One pass over the nodes after the forces: what FIRE reads of them.
    fn scan(&self) -> Scan {
        let (mut largest, mut fv_x, mut fv_y, mut ff_x, mut ff_y) =
            (0.0f64, -0.0, -0.0, -0.0, -0.0);
        for k in 0..self.fx.len() {
            let (fx, fy, vx, vy) = (self.fx[k], self.fy[k], self.vx[k], self.vy[k]);
            let f = fx * fx + fy * fy;
            if f > largest || f.is_nan() {
                largest = f;
            }
            fv_x += fx * vx;
            fv_y += fy * vy;
            ff_x += fx * fx;
            ff_y += fy * fy;
        }
        Scan {
            max_force: largest.sqrt(),
            power: fv_x + fv_y,
            force_norm: (ff_x + ff_y).sqrt(),
        }
    }
}

/// What FIRE reads of the forces at the start of an iteration.
struct Scan {
    /// The largest |F_i| over nodes (energy / length).
    max_force: f64,
    /// F . v, the power of the forces on the fictitious velocities.
    power: f64,
    /// |F|, the norm of the force vector over all nodes.
    force_norm: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two nodes 1.2 apart in a large box, one spring of rest length 1, and a minimiser for them.
    fn stretched_pair() -> (Cell, BondList, [Spring; 1], [Vec<f64>; 2], Fire) {
        let bond = crate::network::Bond {
            i: 0,
            j: 1,
            id: 1,
            kind: 0,
        };
        let spring = Spring {
            k: 500.0,
            rest_length: 1.0,
        };
        (
            Cell::new(10.0, 10.0),
            BondList::from_bonds(&[bond]),
            [spring],
            [vec![4.0, 5.2], vec![5.0, 5.0]],
            Fire::new(2, 1.0, 1000.0, 1e-10),
        )
    }

    #[test]
    fn a_stretched_pair_relaxes_to_its_rest_length() {
        let (cell, bonds, spring, [mut x, mut y], mut fire) = stretched_pair();
        let done = fire
            .minimise(&cell, &spring, &bonds, &mut x, &mut y)
            .unwrap();
        assert!(done.max_force <= 1e-10 && done.iterations > 0, "{done:?}");
        assert!(((x[1] - x[0]) - 1.0).abs() < 1e-12, "{x:?}");
        // The centre of mass does not move: the forces are internal.
        assert!(((x[0] + x[1]) / 2.0 - 4.6).abs() < 1e-12);
        assert!(done.tally.energy < 1e-20);
    }

    #[test]
    fn a_budget_too_small_is_reported() {
        let (cell, bonds, spring, [mut x, mut y], mut fire) = stretched_pair();
        fire.max_iterations = 3;
        let e = fire.minimise(&cell, &spring, &bonds, &mut x, &mut y);
        assert!(
            matches!(e, Err(FireError::NotConverged { iterations: 3, .. })),
            "{e:?}"
        );
    }
}
