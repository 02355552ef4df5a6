//! The spring kernel: forces, and on request energy, virial and the longest bond, in one pass
//! over the bonds (LAMMPS `bond_style harmonic`, E = K (r - r0)^2 with K = mu / 2).

pub mod bond_pass;
pub mod gather;
pub mod lattice;

use crate::cell::Cell;
use crate::parallel::Threads;
use std::sync::Mutex;

/// Bonds as columns: storing node, partner node, data-file id (bond-list order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BondList {
    /// Storing node (LAMMPS atom1) of each bond.
    pub i: Vec<u32>,
    /// Partner node (atom2).
    pub j: Vec<u32>,
    /// Bond id of the data file (1-based).
    pub id: Vec<u64>,
    /// Each bond's spring, as an index into the run's spring table (all 0 where every bond is
    /// alike).
    pub kind: Vec<u32>,
}

impl BondList {
    /// From network bonds.
    pub fn from_bonds(bonds: &[crate::network::Bond]) -> Self {
        BondList {
            i: bonds.iter().map(|b| b.i).collect(),
            j: bonds.iter().map(|b| b.j).collect(),
            id: bonds.iter().map(|b| b.id).collect(),
            kind: bonds.iter().map(|b| b.kind).collect(),
        }
    }

    /// Number of intact bonds.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// Whether no bond is left.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Back to network bonds.
    pub fn to_bonds(&self) -> Vec<crate::network::Bond> {
        (0..self.len())
            .map(|k| crate::network::Bond {
                i: self.i[k],
                j: self.j[k],
                id: self.id[k],
                kind: self.kind[k],
            })
            .collect()
    }

    /// Removes the bonds at the list positions `gone` (strictly increasing), keeping the order of the
    /// others (as LAMMPS shifts later entries down when bond/break deletes one).
    pub fn remove_at(&mut self, gone: &[usize]) {
        self.remove_at_on(gone, &Threads::new(1));
    }

    /// [`BondList::remove_at`] with the four columns compacted side by side on `threads` (a
    /// large list loses a few bonds at every check that breaks some: one pass over the list).
    pub fn remove_at_on(&mut self, gone: &[usize], threads: &Threads) {
        if gone.is_empty() {
            return;
        }
        let BondList { i, j, id, kind } = self;
        let serial = id.len() < 4 * crate::parallel::MIN_RANGE;
        let (i, j, id, kind) = (
            Mutex::new(i),
            Mutex::new(j),
            Mutex::new(id),
            Mutex::new(kind),
        );
        let compact = |lo: usize, hi: usize| {
            for column in lo..hi {
                match column {
                    0 => retain_except_in(&i, gone),
                    1 => retain_except_in(&j, gone),
                    2 => retain_except_in(&id, gone),
                    _ => retain_except_in(&kind, gone),
                }
            }
        };
        if serial {
            compact(0, 4);
        } else {
            threads.for_blocks(4, 1, compact);
        }
    }

    /// Whether every bond has spring 0.
    pub fn is_uniform(&self) -> bool {
        self.kind.iter().all(|&k| k == 0)
    }
}

/// [`retain_except`] on a column that one thread at a time holds.
fn retain_except_in<T: Copy>(column: &Mutex<&mut Vec<T>>, gone: &[usize]) {
    retain_except(&mut column.lock().unwrap_or_else(|e| e.into_inner()), gone);
}

/// Drops the entries at positions `gone` (increasing) in place, moving each run of kept
/// entries down once.
fn retain_except<T: Copy>(v: &mut Vec<T>, gone: &[usize]) {
    let mut write = gone.first().copied().unwrap_or(v.len());
    for (k, &g) in gone.iter().enumerate() {
        let end = gone.get(k + 1).copied().unwrap_or(v.len());
        v.copy_within(g + 1..end, write);
        write += end - g - 1;
    }
    v.truncate(write);
}

/// The spring parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spring {
    /// LAMMPS's harmonic coefficient K = mu / 2 (energy / length^2).
    pub k: f64,
    /// Rest length r0 (length).
    pub rest_length: f64,
}

impl Spring {
    /// The scene's spring of spring constant `mu`: K = mu / 2, r0 = l0.
    pub fn of_mu(mu: f64) -> Spring {
        Spring {
            k: crate::units::lammps_bond_k(mu),
            rest_length: crate::units::REST_LENGTH,
        }
    }
}

/// A bond's spring: one for all ([`Spring`]) or looked up by the bond's kind (`[Spring]`, a
/// table by [`BondList::kind`]).
pub trait SpringOf {
    /// Whether the spring depends on the kind (else the kernels never read the kinds).
    const BY_KIND: bool;
    /// The spring of a bond of kind `kind`.
    fn of(&self, kind: u32) -> Spring;
}

impl SpringOf for Spring {
    const BY_KIND: bool = false;
    #[inline(always)]
    fn of(&self, _: u32) -> Spring {
        *self
    }
}

impl SpringOf for [Spring] {
    const BY_KIND: bool = true;
    #[inline(always)]
    fn of(&self, kind: u32) -> Spring {
        self[kind as usize]
    }
}

/// What a tallying force pass measures besides the forces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpringTally {
    /// Potential energy sum K (r - r0)^2 (energy); non-finite if any position is.
    pub energy: f64,
    /// Virial sum r_x f_x over bonds (energy); as LAMMPS's `virial[0]`.
    pub virial_xx: f64,
    /// Virial sum r_y f_y over bonds (energy); as LAMMPS's `virial[1]`. Negative under tension.
    pub virial_yy: f64,
    /// Largest squared bond length (length^2).
    pub max_length_sq: f64,
}

/// The out-of-plane coordinate z that LAMMPS keeps even in 2D, where it is nonzero (GJF's z
/// noise reaches z at the first step of each run: see [`crate::integrate::gjf`]), and its force
/// column. z lives in LAMMPS's z box of our data files, [`Height::LO`]..[`Height::HI`]; |z| stays
/// far below half of it, so no image is needed.
pub struct Height<'a> {
    /// z of every node (length).
    pub z: &'a mut [f64],
    /// The z spring force of every node (energy / length), written by [`springs_with_height`].
    pub fz: &'a mut [f64],
}

impl Height<'_> {
    /// zlo of our data files.
    pub const LO: f64 = -0.5;
    /// zhi of our data files.
    pub const HI: f64 = 0.5;

    /// fix deform's remap of z (a dimension it does not change): z to the box fraction and
    /// back, which rounds z as LAMMPS does.
    pub fn remap(&mut self) {
        let (lo, len) = (Self::LO, Self::HI - Self::LO);
        let inv = 1.0 / len;
        for z in self.z.iter_mut() {
            let s = inv * (*z - lo);
            *z = len * s + lo;
        }
    }
}

/// Spring forces on every node, overwriting `fx`, `fy`; each bond's spring is `spring.of(its
/// kind)`. With `TALLY` it also returns energy,
/// virial and the longest bond; without, the tally is all zero and costs nothing.
///
/// Per bond (i, j), in list order, as LAMMPS does: d = x_i - x_j (minimum image), r = |d|,
/// fbond = -2 K (r - r0) / r, f_i += d fbond, f_j -= d fbond.
#[inline(never)]
pub fn springs<const TALLY: bool, S: SpringOf + ?Sized>(
    spring: &S,
    cell: &Cell,
    x: &[f64],
    y: &[f64],
    bonds: &BondList,
    fx: &mut [f64],
    fy: &mut [f64],
) -> SpringTally {
    springs_with_height::<TALLY, S>(spring, cell, x, y, None, bonds, fx, fy)
}

/// [`springs`] in three dimensions when `height` is given: d includes z_i - z_j, and the z
/// forces go to `height.fz`.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub fn springs_with_height<const TALLY: bool, S: SpringOf + ?Sized>(
    spring: &S,
    cell: &Cell,
    x: &[f64],
    y: &[f64],
    mut height: Option<Height>,
    bonds: &BondList,
    fx: &mut [f64],
    fy: &mut [f64],
) -> SpringTally {
    fx.fill(0.0);
    fy.fill(0.0);
    if let Some(h) = height.as_mut() {
        h.fz.fill(0.0);
    }
    let mut tally = SpringTally::default();
    let n = x.len();
    assert!(
        y.len() == n && fx.len() == n && fy.len() == n,
        "node columns differ in length"
    );
    assert!(
        !S::BY_KIND || bonds.kind.len() == bonds.len(),
        "bond kinds differ in length from the bonds"
    );
    for (b, (&bi, &bj)) in bonds.i.iter().zip(&bonds.j).enumerate() {
        let (i, j) = (bi as usize, bj as usize);
        let spring = spring.of(if S::BY_KIND { bonds.kind[b] } else { 0 });
        let (dx, dy) = cell.displacement(x[i], y[i], x[j], y[j]);
        let dz = height.as_ref().map_or(0.0, |h| h.z[i] - h.z[j]);
        // LAMMPS's (dx dx + dy dy) + dz dz; adding 0 * 0 in 2D changes no bit.
        let rsq = dx * dx + dy * dy + dz * dz;
        let r = rsq.sqrt();
        let stretch = r - spring.rest_length;
        let rk = spring.k * stretch;
        let fbond = if r > 0.0 { (-2.0 * rk) / r } else { 0.0 };
        fx[i] += dx * fbond;
        fy[i] += dy * fbond;
        fx[j] -= dx * fbond;
        fy[j] -= dy * fbond;
        if let Some(h) = height.as_mut() {
            h.fz[i] += dz * fbond;
            h.fz[j] -= dz * fbond;
        }
        if TALLY {
            tally.energy += rk * stretch;
            tally.virial_xx += dx * dx * fbond;
            tally.virial_yy += dy * dy * fbond;
            tally.max_length_sq = tally.max_length_sq.max(rsq);
        }
    }
    tally
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::Network;

    fn jiggled(l: usize, p: f64, amplitude: f64) -> (Network, BondList) {
        let mut net = Network::triangular(l, p, 3).unwrap();
        let mut s = 1u64;
        for k in 0..net.n_nodes() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            net.x[k] += amplitude * (((s >> 20) % 1000) as f64 / 1000.0 - 0.5);
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            net.y[k] += amplitude * (((s >> 20) % 1000) as f64 / 1000.0 - 0.5);
        }
        let bonds = BondList::from_bonds(&net.bonds);
        (net, bonds)
    }

    const SPRING: Spring = Spring {
        k: 500.0,
        rest_length: 1.0,
    };

    #[test]
    fn force_is_minus_the_energy_gradient() {
        let (mut net, bonds) = jiggled(6, 0.8, 0.2);
        let n = net.n_nodes();
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        springs::<true, _>(&SPRING, &net.cell, &net.x, &net.y, &bonds, &mut fx, &mut fy);
        let h = 1e-6;
        let energy = |net: &Network| {
            let (mut gx, mut gy) = (vec![0.0; n], vec![0.0; n]);
            springs::<true, _>(&SPRING, &net.cell, &net.x, &net.y, &bonds, &mut gx, &mut gy).energy
        };
        for k in [0, 5, 17, n - 1] {
            net.x[k] += h;
            let up = energy(&net);
            net.x[k] -= 2.0 * h;
            let down = energy(&net);
            net.x[k] += h;
            assert!((-(up - down) / (2.0 * h) - fx[k]).abs() < 1e-4 * (1.0 + fx[k].abs()));
            net.y[k] += h;
            let up = energy(&net);
            net.y[k] -= 2.0 * h;
            let down = energy(&net);
            net.y[k] += h;
            assert!((-(up - down) / (2.0 * h) - fy[k]).abs() < 1e-4 * (1.0 + fy[k].abs()));
        }
    }

    #[test]
    fn removing_bonds_keeps_the_order_of_the_rest_on_any_thread_count() {
        // Lists below and above the size that splits the columns over threads.
        for (n, threads) in [(10u32, 1), (10, 2), (50_000, 1), (50_000, 2)] {
            let threads = crate::parallel::Threads::new(threads);
            let last = n as usize - 1;
            for gone in [
                vec![],
                vec![0],
                vec![last],
                vec![0, 1, 2],
                vec![3, 5, last],
                vec![0, last],
            ] {
                let mut bonds = BondList {
                    i: (0..n).collect(),
                    j: (n..2 * n).collect(),
                    id: (1..n as u64 + 1).collect(),
                    kind: (0..n).map(|k| k % 3).collect(),
                };
                bonds.remove_at_on(&gone, &threads);
                let kept: Vec<u32> = (0..n).filter(|k| !gone.contains(&(*k as usize))).collect();
                assert_eq!(bonds.i, kept, "removing {gone:?} of {n}");
                assert_eq!(bonds.j, kept.iter().map(|k| k + n).collect::<Vec<_>>());
                assert_eq!(
                    bonds.id,
                    kept.iter().map(|&k| k as u64 + 1).collect::<Vec<_>>()
                );
                assert_eq!(bonds.kind, kept.iter().map(|k| k % 3).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn total_force_vanishes() {
        let (net, bonds) = jiggled(8, 0.7, 0.3);
        let n = net.n_nodes();
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        springs::<false, _>(&SPRING, &net.cell, &net.x, &net.y, &bonds, &mut fx, &mut fy);
        assert!(fx.iter().sum::<f64>().abs() < 1e-9);
        assert!(fy.iter().sum::<f64>().abs() < 1e-9);
        assert!(fx.iter().any(|f| f.abs() > 1.0));
    }

    #[test]
    fn virial_is_the_strain_derivative_of_the_energy() {
        // Under an affine strain e along y, dU/de = -W_yy (W = sum r_y f_y with f = -dU/dr).
        let (net, bonds) = jiggled(8, 0.9, 0.1);
        let n = net.n_nodes();
        let energy_at = |e: f64| {
            let mut cell = net.cell.clone();
            cell.set_bounds(cell.lo, [cell.hi[0], cell.lo[1] + cell.len[1] * (1.0 + e)]);
            let y: Vec<f64> = net
                .y
                .iter()
                .map(|&y| net.cell.lo[1] + (y - net.cell.lo[1]) * (1.0 + e))
                .collect();
            let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
            springs::<true, _>(&SPRING, &cell, &net.x, &y, &bonds, &mut fx, &mut fy)
        };
        let h = 1e-6;
        let derivative = (energy_at(h).energy - energy_at(-h).energy) / (2.0 * h);
        let w = energy_at(0.0).virial_yy;
        assert!(
            (derivative + w).abs() < 1e-5 * w.abs().max(1.0),
            "{derivative} vs {w}"
        );
    }
}
