//! When LAMMPS rebuilds its neighbour and bond lists, and what the rebuild does to positions:
//! `neigh_modify delay 10 every 1 check yes` with skin 0.3 (this version's defaults), and the
//! periodic wrap of every atom at each rebuild. The physics does not depend on this; the
//! rounding does (positions are remapped and differenced in the wrapped frame), so the mirror
//! follows LAMMPS's schedule.

use crate::cell::Cell;
use crate::integrate::{beyond, Nodes, Watch};
use crate::parallel::{Shared, Threads, MIN_RANGE};
use std::sync::atomic::{AtomicBool, Ordering};

crate::simd::multiversion! {
    /// Whether any node moved farther than sqrt(limit) from where it was held (no early exit,
    /// so the loop vectorises).
    pub fn moved_beyond(now: [&[f64]; 2], held: [&[f64]; 2], limit: f64) -> bool => moved_beyond_generic
}

#[inline(always)]
fn moved_beyond_generic(now: [&[f64]; 2], held: [&[f64]; 2], limit: f64) -> bool {
    let [x, y] = now;
    let [hx, hy] = held;
    let mut count = 0usize;
    for k in 0..x.len().min(y.len()).min(hx.len()).min(hy.len()) {
        count += beyond(x[k] - hx[k], y[k] - hy[k], limit);
    }
    count > 0
}

/// The largest squared distance of a node from where it was held (0 for no node; a NaN
/// distance is passed over, in any grouping).
fn farthest_sq(now: [&[f64]; 2], held: [&[f64]; 2]) -> f64 {
    let ([x, y], [hx, hy]) = (now, held);
    let moved = x.iter().zip(y).zip(hx.iter().zip(hy));
    moved.fold(0.0f64, |m, ((x, y), (hx, hy))| {
        m.max((x - hx) * (x - hx) + (y - hy) * (y - hy))
    })
}

/// LAMMPS's rebuild decision and the state it keeps between builds.
#[derive(Clone, Debug)]
pub struct Rebuild {
    /// Neighbour skin (length); 0.3 in lj units.
    pub skin: f64,
    /// Steps since the last build before the distance check starts (10).
    pub delay: u64,
    ago: u64,
    x_hold: Vec<f64>,
    y_hold: Vec<f64>,
    lo_hold: [f64; 2],
    hi_hold: [f64; 2],
    /// Number of rebuilds so far (for diagnostics).
    pub count: u64,
    /// Largest squared move of a node between two builds so far (length^2).
    largest_build_move_sq: f64,
}

/// Everything a [`Rebuild`] carries from step to step, for checkpoints.
#[derive(Clone, Debug, PartialEq)]
pub struct RebuildState {
    /// Steps since the last build.
    pub ago: u64,
    /// Positions at the last build (length).
    pub x_hold: Vec<f64>,
    /// Positions at the last build (length).
    pub y_hold: Vec<f64>,
    /// Box lower bounds at the last build.
    pub lo_hold: [f64; 2],
    /// Box upper bounds at the last build.
    pub hi_hold: [f64; 2],
    /// Builds so far.
    pub count: u64,
    /// Largest squared move of a node between two builds so far (length^2; the jump detector).
    pub largest_build_move_sq: f64,
}

impl Rebuild {
    /// LAMMPS's defaults for lj units.
    pub fn lammps_defaults(n_nodes: usize) -> Self {
        Rebuild {
            skin: 0.3,
            delay: 10,
            ago: 0,
            x_hold: vec![0.0; n_nodes],
            y_hold: vec![0.0; n_nodes],
            lo_hold: [0.0; 2],
            hi_hold: [0.0; 2],
            count: 0,
            largest_build_move_sq: 0.0,
        }
    }

    /// The state a checkpoint keeps.
    pub fn state(&self) -> RebuildState {
        RebuildState {
            ago: self.ago,
            x_hold: self.x_hold.clone(),
            y_hold: self.y_hold.clone(),
            lo_hold: self.lo_hold,
            hi_hold: self.hi_hold,
            count: self.count,
            largest_build_move_sq: self.largest_build_move_sq,
        }
    }

    /// Continues from a [`Rebuild::state`] (the skin and delay stay LAMMPS's defaults).
    pub fn restore(&mut self, state: RebuildState) {
        self.ago = state.ago;
        self.x_hold = state.x_hold;
        self.y_hold = state.y_hold;
        self.lo_hold = state.lo_hold;
        self.hi_hold = state.hi_hold;
        self.count = state.count;
        self.largest_build_move_sq = state.largest_build_move_sq;
    }

    /// The distance check this step's [`Rebuild::decide`] will make unless a break forces the
    /// rebuild, so the first half kick can make it in its own pass (the box does not change in
    /// between); `None` while the delay runs.
    pub fn upcoming_check(&self, cell: &Cell) -> Option<Watch<'_>> {
        (self.ago + 1 >= self.delay).then(|| Watch {
            held: [&self.x_hold, &self.y_hold],
            limit: self.limit(cell),
        })
    }

    /// The squared distance beyond which a node triggers a rebuild: half the skin, less the
    /// box corners' moves since the build.
    fn limit(&self, cell: &Cell) -> f64 {
        let shift = |a: [f64; 2], b: [f64; 2]| {
            let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
            (dx * dx + dy * dy + 0.0).sqrt()
        };
        let delta1 = shift(cell.lo, self.lo_hold);
        let delta2 = shift(cell.hi, self.hi_hold);
        let delta = (0.5 * (self.skin - (delta1 + delta2))).max(0.0);
        delta * delta
    }

    /// `Neighbor::decide` after post_integrate; `forced` when a bond broke this step. `seen`
    /// is the answer of the [`Rebuild::upcoming_check`] if the integrator made it; else the
    /// distance check runs here, split over `threads` (any node beyond the limit decides it).
    pub fn decide(
        &mut self,
        forced: bool,
        cell: &Cell,
        nodes: &Nodes,
        threads: &Threads,
        seen: Option<bool>,
    ) -> bool {
        if forced {
            return true;
        }
        self.ago += 1;
        if self.ago < self.delay {
            return false;
        }
        if let Some(seen) = seen {
            return seen;
        }
        let limit = self.limit(cell);
        let beyond = AtomicBool::new(false);
        threads.for_ranges(nodes.len(), |lo, hi| {
            let now = [&nodes.x[lo..hi], &nodes.y[lo..hi]];
            if moved_beyond(now, [&self.x_hold[lo..hi], &self.y_hold[lo..hi]], limit) {
                beyond.store(true, Ordering::Relaxed);
            }
        });
        beyond.into_inner()
    }

    /// Largest squared displacement of a node between two builds (length^2): since the last
    /// build, or between any two earlier ones (so a check right after a build still sees a
    /// jump before it).
    pub fn largest_move_sq(&self, nodes: &Nodes, threads: &Threads) -> f64 {
        self.move_since_build_sq(nodes, threads)
            .max(self.largest_build_move_sq)
    }

    /// The largest squared move since the last build, over node ranges on `threads` (a maximum
    /// is the same in any grouping).
    fn move_since_build_sq(&self, nodes: &Nodes, threads: &Threads) -> f64 {
        let parts = threads.map_blocks(nodes.len(), MIN_RANGE, |lo, hi| {
            farthest_sq(
                [&nodes.x[lo..hi], &nodes.y[lo..hi]],
                [&self.x_hold[lo..hi], &self.y_hold[lo..hi]],
            )
        });
        parts.into_iter().fold(0.0, f64::max)
    }

    /// A build: wrap every node into the box (LAMMPS `Domain::pbc`) and remember positions and
    /// box; node by node, over ranges on `threads`, in one pass with the largest move since the
    /// last build.
    pub fn build(&mut self, cell: &Cell, nodes: &mut Nodes, threads: &Threads) {
        let n = nodes.len();
        let (xs, ys) = (Shared::new(&mut nodes.x), Shared::new(&mut nodes.y));
        let (hx, hy) = (Shared::new(&mut self.x_hold), Shared::new(&mut self.y_hold));
        let moved = threads.map_blocks(n, MIN_RANGE, |lo, hi| {
            // SAFETY: disjoint ranges of four columns of n nodes each.
            let (xs, ys, hx, hy) = unsafe {
                (
                    xs.slice(lo, hi),
                    ys.slice(lo, hi),
                    hx.slice(lo, hi),
                    hy.slice(lo, hi),
                )
            };
            let moved = farthest_sq([xs, ys], [hx, hy]);
            for (x, held) in xs.iter_mut().zip(hx.iter_mut()) {
                *x = cell.wrap(0, *x);
                *held = *x;
            }
            for (y, held) in ys.iter_mut().zip(hy.iter_mut()) {
                *y = cell.wrap(1, *y);
                *held = *y;
            }
            moved
        });
        if self.count > 0 {
            let moved = moved.into_iter().fold(0.0, f64::max);
            self.largest_build_move_sq = self.largest_build_move_sq.max(moved);
        }
        self.lo_hold = cell.lo;
        self.hi_hold = cell.hi;
        self.ago = 0;
        self.count += 1;
    }
}
