//! The percolation shortcut after breaks: whether the bonds that broke in one check provably
//! left the network's percolation as it was, from searches over the lattice's slots near each
//! broken bond (far cheaper than the full check over every bond, which runs only when this
//! cannot decide).
//!
//! [`partner_offset`]: super::partner_offset

use super::LatticeForces;
use crate::cell::Cell;
use crate::parallel::Threads;
use std::cell::RefCell;

/// Broken bonds per thread below which the searches are not split.
const MIN_BONDS: usize = 16;

thread_local! {
    /// Each thread's two search scratches (one from each end of a broken bond; 8 B per node
    /// each, of the network it last searched), kept between checks and runs for the thread's
    /// life.
    static SEARCH: RefCell<[Search; 2]> = RefCell::new(Default::default());
}

/// What a bounded search found.
#[derive(Debug, PartialEq)]
enum Reach {
    /// The target, by a path whose bond vectors (minimum image) add up to this (length).
    Found([f64; 2]),
    /// The whole component of the start (the nodes [`Search::visited`]), without the target.
    Closed,
    /// Neither within the bound: the component has at least that many nodes.
    Neither,
}

/// A breadth-first search's scratch, kept between checks: visit marks by epoch (no clearing),
/// the queue of visited nodes and the node each was reached from. A search stopped by its
/// bound can go on with a larger one.
#[derive(Clone, Debug, Default)]
struct Search {
    mark: Vec<u32>,
    epoch: u32,
    queue: Vec<usize>,
    /// The queue position of the next node to expand.
    head: usize,
    /// The node each visited node was reached from (the start: itself).
    parent: Vec<u32>,
    /// The path found, from its end back to the start.
    chain: Vec<usize>,
}

/// Where a search runs: the slots and the positions that give bond vectors.
struct Ground<'a> {
    lattice: &'a LatticeForces,
    cell: &'a Cell,
    x: &'a [f64],
    y: &'a [f64],
}

impl Ground<'_> {
    /// Whether removing `broken[k]` provably kept percolation
    /// ([`LatticeForces::breaks_keep_percolation`]).
    fn break_keeps(
        &self,
        [near, far]: &mut [Search; 2],
        broken: &[(usize, usize)],
        k: usize,
        caps: Caps,
    ) -> bool {
        let (i, j) = broken[k];
        let (cell, x, y) = (self.cell, self.x, self.y);
        let half = [0.5 * cell.len[0], 0.5 * cell.len[1]];
        // The removed bond's vector from j back to i closes the loop of a path from i to j:
        // whether that loop does not wind around the box.
        let back = cell.displacement(x[i], y[i], x[j], y[j]);
        let stays_home = |path: [f64; 2]| {
            (path[0] + back.0).abs() < half[0] && (path[1] + back.1).abs() < half[1]
        };
        // A piece that the last search closed, which no other removed bond touches.
        let alone = |search: &Search| {
            broken
                .iter()
                .enumerate()
                .all(|(m, &(a, b))| m == k || !(search.visited(a) || search.visited(b)))
        };
        // A short detour first. A search that closes i's piece without j has shown that the
        // bond was a bridge (no detour at all) and whether that piece is small.
        near.begin(self, i);
        let short = near.proceed(self, Some(j), caps.piece);
        match short {
            Reach::Found(path) => return stays_home(path),
            Reach::Closed if alone(near) => return true,
            _ => {}
        }
        far.begin(self, j);
        if matches!(far.proceed(self, None, caps.piece), Reach::Closed) && alone(far) {
            return true;
        }
        // A long detour (the costly search), going on from where the short one stopped.
        short == Reach::Neither
            && matches!(near.proceed(self, Some(j), caps.detour), Reach::Found(path) if stays_home(path))
    }
}

impl Search {
    /// A new search from `start`.
    fn begin(&mut self, on: &Ground, start: usize) {
        let n = on.x.len();
        if self.mark.len() != n || self.epoch == u32::MAX {
            *self = Search {
                mark: vec![0; n],
                parent: vec![0; n],
                ..Search::default()
            };
        }
        self.epoch += 1;
        self.queue.clear();
        self.queue.push(start);
        self.head = 0;
        self.mark[start] = self.epoch;
        self.parent[start] = start as u32;
    }

    /// Goes on breadth first over intact bonds until `cap` nodes are visited: with a `target`,
    /// until it is reached; without, through the whole component of the start. A search
    /// stopped by its cap goes on, with a larger one, exactly as one begun with it.
    fn proceed(&mut self, on: &Ground, target: Option<usize>, cap: usize) -> Reach {
        let start = self.queue[0];
        while let Some(&a) = self.queue.get(self.head) {
            for b in on.lattice.bonded_neighbours(a) {
                if self.mark[b] == self.epoch {
                    continue;
                }
                if Some(b) == target {
                    return Reach::Found(self.path_vector(on, start, a, b));
                }
                if self.queue.len() >= cap {
                    // `a` is expanded again from its first neighbour when the search goes on.
                    return Reach::Neither;
                }
                self.mark[b] = self.epoch;
                self.parent[b] = a as u32;
                self.queue.push(b);
            }
            self.head += 1;
        }
        Reach::Closed
    }

    /// The sum of the minimum-image bond vectors along the search's path from `start` to `a`
    /// and on to `b`, added from the start: positions are read only along the path found, not
    /// for every node the search visits.
    fn path_vector(&mut self, on: &Ground, start: usize, a: usize, b: usize) -> [f64; 2] {
        self.chain.clear();
        self.chain.push(b);
        let mut node = a;
        while node != start {
            self.chain.push(node);
            node = self.parent[node] as usize;
        }
        self.chain.push(start);
        self.chain.windows(2).rev().fold([0.0; 2], |path, step| {
            let (to, from) = (step[0], step[1]);
            let (dx, dy) = on
                .cell
                .displacement(on.x[to], on.y[to], on.x[from], on.y[from]);
            [path[0] + dx, path[1] + dy]
        })
    }

    /// Whether the last search visited `node`.
    fn visited(&self, node: usize) -> bool {
        self.mark.get(node) == Some(&self.epoch)
    }
}

/// The bounds of the searches: a detour's and a small piece's largest node count.
#[derive(Clone, Copy)]
struct Caps {
    detour: usize,
    piece: usize,
}

impl LatticeForces {
    /// Whether removing the bonds `broken` (lattice neighbour pairs, already cleared from the
    /// slots) provably left percolation as it was, for positions `x`, `y` in `cell`. Each
    /// removed bond must either
    /// - have its ends still joined by a path of intact bonds that closes, with the removed
    ///   bond, a loop that does not wind around the box (its bond vectors add up to less than
    ///   half the box): every loop through the removed bond then has a detour of the same
    ///   winding; or
    /// - have been the last link of a small piece (fewer nodes than the L rows or columns a
    ///   loop around the box passes) that no other removed bond touches: such a piece cannot
    ///   wrap, and its loss changes no loop of the rest.
    ///
    /// The searches for detours stop after an eighth of the nodes (then the full check
    /// decides). Below 8 x 8 never (a full check is cheap there). The broken bonds are searched
    /// over `threads` (the answer is whether every one keeps, in any grouping).
    pub fn breaks_keep_percolation(
        &self,
        broken: &[(usize, usize)],
        cell: &Cell,
        x: &[f64],
        y: &[f64],
        threads: &Threads,
    ) -> bool {
        if self.size < 8 {
            return false;
        }
        let caps = Caps {
            detour: (self.size * self.size / 8).max(64),
            piece: (self.size - 1).min(256),
        };
        let on = Ground {
            lattice: self,
            cell,
            x,
            y,
        };
        threads
            .map_blocks(broken.len(), MIN_BONDS, |lo, hi| {
                SEARCH.with_borrow_mut(|searches| {
                    (lo..hi).all(|k| on.break_keeps(searches, broken, k, caps))
                })
            })
            .into_iter()
            .all(|keeps| keeps)
    }

    /// The lattice neighbours of a node that an intact bond joins it to (one division, no
    /// modulo per neighbour: the search's inner loop).
    fn bonded_neighbours(&self, node: usize) -> impl Iterator<Item = usize> + '_ {
        let l = self.size;
        let (row, col) = (node / l, node % l);
        let (left, right) = (
            if col == 0 { l - 1 } else { col - 1 },
            if col + 1 == l { 0 } else { col + 1 },
        );
        let (here, up, down) = (
            row * l,
            if row + 1 == l { 0 } else { (row + 1) * l },
            if row == 0 { (l - 1) * l } else { (row - 1) * l },
        );
        // Columns of the upper-left and upper-right partners ([`partner_offset`]), and of the
        // nodes of row r - 1 whose upper-left and upper-right slots end here (see `node_forces`).
        let odd = row % 2 == 1;
        let (ul, ur) = if odd { (col, right) } else { (left, col) };
        let (ul_from, ur_from) = if odd { (right, col) } else { (col, left) };
        // Each neighbour with the slot (owner, direction) of the bond to it.
        let slots = [
            (here + right, node, 0),
            (up + ul, node, 1),
            (up + ur, node, 2),
            (here + left, here + left, 0),
            (down + ul_from, down + ul_from, 1),
            (down + ur_from, down + ur_from, 2),
        ];
        slots
            .into_iter()
            .filter(move |&(_, owner, d)| self.present[d][owner] != 0)
            .map(|(neighbour, _, _)| neighbour)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::BondList;

    #[test]
    fn a_search_gone_on_with_a_larger_cap_is_the_search_begun_with_it() {
        let net = super::super::tests::jiggled(32, 0.6, 5, 0.06);
        let kernel = LatticeForces::new(net.n_nodes(), &BondList::from_bonds(&net.bonds)).unwrap();
        let on = Ground {
            lattice: &kernel,
            cell: &net.cell,
            x: &net.x,
            y: &net.y,
        };
        let (mut fresh, mut staged) = (Search::default(), Search::default());
        let mut outcomes = [0; 3];
        // Searches for a far node, and through the whole piece of every node (some small).
        let targeted = (0..60).map(|k| (k * 17 % 1024, Some((k * 389 + 500) % 1024)));
        for (start, target) in targeted.chain((0..1024).map(|k| (k, None))) {
            fresh.begin(&on, start);
            let want = fresh.proceed(&on, target, 300);
            staged.begin(&on, start);
            let first = staged.proceed(&on, target, 7);
            let got = match first {
                Reach::Neither => staged.proceed(&on, target, 300),
                done => done,
            };
            assert_eq!(got, want, "from {start} to {target:?}");
            assert_eq!(staged.queue, fresh.queue, "from {start} to {target:?}");
            outcomes[match want {
                Reach::Found(_) => 0,
                Reach::Closed => 1,
                Reach::Neither => 2,
            }] += 1;
        }
        assert!(outcomes.iter().all(|&n| n > 0), "{outcomes:?}");
    }
}
