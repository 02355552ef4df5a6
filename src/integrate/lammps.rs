//! The LAMMPS mirror: `fix nve` (velocity Verlet) with the force of `fix langevin` added after the
//! spring forces, so the drag uses the half-step velocity (the BBK-like scheme of LAMMPS).

use super::{Nodes, Watch};
use crate::cell::Remap;
use crate::noise::{CounterNoise, IsSilent, Noise};
use crate::parallel::{Shared, Threads};
use crate::units::MASS;
use std::sync::atomic::{AtomicBool, Ordering};

/// Velocity Verlet as `fix nve`: `v += dt/2 f/m; x += dt v` then, after the forces, `v += dt/2 f/m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityVerlet {
    /// Timestep dt (tau).
    pub dt: f64,
    /// Half-kick factor dt / (2 m), LAMMPS's dtf / mass.
    pub half_kick: f64,
}

impl VelocityVerlet {
    /// For timestep `dt` (tau), nodes of mass 1.
    pub fn new(dt: f64) -> Self {
        Self::with_mass(dt, MASS)
    }

    /// For timestep `dt` (tau) and nodes of mass `m` (mass units).
    pub fn with_mass(dt: f64, m: f64) -> Self {
        VelocityVerlet {
            dt,
            half_kick: 0.5 * dt / m,
        }
    }

    /// initial_integrate: half kick, then drift with the new velocity.
    pub fn first_half(&self, nodes: &mut Nodes, threads: &Threads) {
        self.first_half_remapped(nodes, threads, None);
    }

    /// [`VelocityVerlet::first_half`] on positions first carried by `remap` (the last step's
    /// box change), in the same pass.
    #[inline(never)]
    pub fn first_half_remapped(&self, nodes: &mut Nodes, threads: &Threads, remap: Option<&Remap>) {
        let (h, dt) = (self.half_kick, self.dt);
        let Nodes {
            x,
            y,
            vx,
            vy,
            fx,
            fy,
        } = nodes;
        let (x, y, vx, vy) = (
            Shared::new(x),
            Shared::new(y),
            Shared::new(vx),
            Shared::new(vy),
        );
        threads.for_ranges(fx.len(), |lo, hi| {
            // SAFETY: disjoint ranges of equally long columns.
            let (x, y, vx, vy) = unsafe {
                (
                    x.slice(lo, hi),
                    y.slice(lo, hi),
                    vx.slice(lo, hi),
                    vy.slice(lo, hi),
                )
            };
            drift(h, dt, [x, y], [vx, vy], [&fx[lo..hi], &fy[lo..hi]], remap);
        });
    }

    /// [`VelocityVerlet::first_half_remapped`] that also tells whether any node ends farther
    /// than sqrt(watch.limit) from its held position (the same arithmetic per node).
    #[inline(never)]
    pub fn first_half_watching(
        &self,
        nodes: &mut Nodes,
        threads: &Threads,
        watch: &Watch,
        remap: Option<&Remap>,
    ) -> bool {
        let (h, dt) = (self.half_kick, self.dt);
        let Nodes {
            x,
            y,
            vx,
            vy,
            fx,
            fy,
        } = nodes;
        let (x, y, vx, vy) = (
            Shared::new(x),
            Shared::new(y),
            Shared::new(vx),
            Shared::new(vy),
        );
        let beyond = AtomicBool::new(false);
        threads.for_ranges(fx.len(), |lo, hi| {
            // SAFETY: disjoint ranges of equally long columns.
            let (x, y, vx, vy) = unsafe {
                (
                    x.slice(lo, hi),
                    y.slice(lo, hi),
                    vx.slice(lo, hi),
                    vy.slice(lo, hi),
                )
            };
            let held = [&watch.held[0][lo..hi], &watch.held[1][lo..hi]];
            if drift_watching(
                h,
                dt,
                [x, y],
                [vx, vy],
                [&fx[lo..hi], &fy[lo..hi]],
                held,
                watch.limit,
                remap,
            ) {
                beyond.store(true, Ordering::Relaxed);
            }
        });
        beyond.into_inner()
    }

    /// [`VelocityVerlet::first_half_watching`] when there is a watch, else the plain first half
    /// (what [`super::Integrator::first_half_watching`] answers).
    pub fn first_half_if_watched(
        &self,
        nodes: &mut Nodes,
        threads: &Threads,
        watch: Option<&Watch>,
        remap: Option<&Remap>,
    ) -> Option<bool> {
        match watch {
            Some(watch) => Some(self.first_half_watching(nodes, threads, watch, remap)),
            None => {
                self.first_half_remapped(nodes, threads, remap);
                None
            }
        }
    }

    /// final_integrate: the second half kick.
    #[inline(never)]
    pub fn second_half(&self, nodes: &mut Nodes, threads: &Threads) {
        let Nodes { vx, vy, fx, fy, .. } = nodes;
        let (vx, vy) = (Shared::new(vx), Shared::new(vy));
        threads.for_ranges(fx.len(), |lo, hi| {
            // SAFETY: disjoint ranges.
            let (vx, vy) = unsafe { (vx.slice(lo, hi), vy.slice(lo, hi)) };
            self.second_half_block([vx, vy], [&fx[lo..hi], &fy[lo..hi]]);
        });
    }

    /// The second half kick `v += dt/2 f/m` on one block of nodes.
    #[inline]
    pub fn second_half_block(&self, v: [&mut [f64]; 2], f: [&[f64]; 2]) {
        let [vx, vy] = v;
        axpy(self.half_kick, f[0], vx);
        axpy(self.half_kick, f[1], vy);
    }
}

impl super::FinishRows for VelocityVerlet {
    /// The second half kick alone (integrators whose thermostat acts before the forces).
    fn finish_block(
        &self,
        _counter: Option<&CounterNoise>,
        _first: usize,
        v: [&mut [f64]; 2],
        f: [&mut [f64]; 2],
    ) {
        let [fx, fy] = f;
        self.second_half_block(v, [&*fx, &*fy]);
    }
}

crate::simd::multiversion! {
    /// The first half of velocity Verlet on one block: `v += h f; x += dt v`, with x first
    /// carried by `remap` if there is one.
    fn drift(h: f64, dt: f64, x: [&mut [f64]; 2], v: [&mut [f64]; 2], f: [&[f64]; 2], remap: Option<&Remap>) => drift_generic
}

#[inline(always)]
fn drift_generic(
    h: f64,
    dt: f64,
    x: [&mut [f64]; 2],
    v: [&mut [f64]; 2],
    f: [&[f64]; 2],
    remap: Option<&Remap>,
) {
    match remap {
        Some(remap) => drift_from(h, dt, x, v, f, |axis, x| remap.apply(axis, x)),
        None => drift_from(h, dt, x, v, f, |_, x| x),
    }
}

/// [`drift`] from the positions `start(axis, x)`: one loop per map, neither branching per node.
#[inline(always)]
fn drift_from(
    h: f64,
    dt: f64,
    x: [&mut [f64]; 2],
    v: [&mut [f64]; 2],
    f: [&[f64]; 2],
    start: impl Fn(usize, f64) -> f64,
) {
    for (axis, ((x, v), f)) in x.into_iter().zip(v).zip(f).enumerate() {
        for ((x, v), f) in x.iter_mut().zip(v.iter_mut()).zip(f) {
            *v += h * f;
            *x = start(axis, *x) + dt * *v;
        }
    }
}

crate::simd::multiversion! {
    /// [`drift`], counting the nodes that end farther than sqrt(limit) from `held`.
    fn drift_watching(h: f64, dt: f64, x: [&mut [f64]; 2], v: [&mut [f64]; 2], f: [&[f64]; 2], held: [&[f64]; 2], limit: f64, remap: Option<&Remap>) -> bool => drift_watching_generic
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn drift_watching_generic(
    h: f64,
    dt: f64,
    x: [&mut [f64]; 2],
    v: [&mut [f64]; 2],
    f: [&[f64]; 2],
    held: [&[f64]; 2],
    limit: f64,
    remap: Option<&Remap>,
) -> bool {
    match remap {
        Some(remap) => {
            drift_watching_from(h, dt, x, v, f, held, limit, |axis, x| remap.apply(axis, x))
        }
        None => drift_watching_from(h, dt, x, v, f, held, limit, |_, x| x),
    }
}

/// [`drift_watching`] from the positions `start(axis, x)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn drift_watching_from(
    h: f64,
    dt: f64,
    x: [&mut [f64]; 2],
    v: [&mut [f64]; 2],
    f: [&[f64]; 2],
    held: [&[f64]; 2],
    limit: f64,
    start: impl Fn(usize, f64) -> f64,
) -> bool {
    let ([x, y], [vx, vy], [fx, fy], [hx, hy]) = (x, v, f, held);
    let m = x
        .len()
        .min(y.len())
        .min(vx.len())
        .min(vy.len())
        .min(fx.len())
        .min(fy.len())
        .min(hx.len())
        .min(hy.len());
    let mut count = 0usize;
    for k in 0..m {
        vx[k] += h * fx[k];
        x[k] = start(0, x[k]) + dt * vx[k];
        vy[k] += h * fy[k];
        y[k] = start(1, y[k]) + dt * vy[k];
        count += super::beyond(x[k] - hx[k], y[k] - hy[k], limit);
    }
    count > 0
}

crate::simd::multiversion! {
    /// `y += a x`, element-wise.
    fn axpy(a: f64, x: &[f64], y: &mut [f64]) => axpy_generic
}

#[inline(always)]
fn axpy_generic(a: f64, x: &[f64], y: &mut [f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += a * x;
    }
}

/// The Langevin force of `fix langevin T T damp seed` (no keywords): drag -m/damp v and a
/// uniform random force gamma2 (U - 0.5) with gamma2 = sqrt(m) sqrt(24 kT / damp / dt), whose
/// variance 2 m gamma kT / dt is that of white noise of strength 2 m gamma kT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Langevin {
    /// LAMMPS's gfactor1 = -m / damp (mass / time).
    pub drag: f64,
    /// LAMMPS's gamma2 = gfactor2 sqrt(kT) (force).
    pub kick: f64,
}

impl Langevin {
    /// For thermal energy `kt`, damping time `damp` and timestep `dt`, computed in LAMMPS's
    /// operation order so the factors are the same doubles.
    pub fn new(kt: f64, damp: f64, dt: f64) -> Self {
        Self::with_mass(kt, damp, dt, MASS)
    }

    /// [`Langevin::new`] for nodes of mass `m` (mass units).
    pub fn with_mass(kt: f64, damp: f64, dt: f64, m: f64) -> Self {
        let gfactor1 = -m / damp;
        let gfactor2 = m.sqrt() * (24.0 / damp / dt).sqrt();
        Langevin {
            drag: gfactor1,
            kick: gfactor2 * kt.sqrt(),
        }
    }

    /// post_force: `f += drag v + kick (U - 0.5)` per node in node order (the sum of drag and
    /// random force is formed first, as in LAMMPS). With [`crate::noise::Silent`] only the drag;
    /// with counter-based noise split over `threads` (each node's numbers do not depend on the
    /// split); with RanMars serial, in LAMMPS's draw order.
    #[inline(never)]
    pub fn add_forces<N: Noise + IsSilent>(
        &self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
    ) {
        let Nodes { vx, vy, fx, fy, .. } = nodes;
        let (drag, kick) = (self.drag, self.kick);
        if !N::SILENT {
            noise.begin_call();
        }
        if N::SILENT || noise.as_counter().is_some() {
            let counter = noise.as_counter();
            let (fx, fy) = (Shared::new(fx), Shared::new(fy));
            threads.for_ranges(vx.len(), |lo, hi| {
                // SAFETY: disjoint ranges.
                let (fx, fy) = unsafe { (fx.slice(lo, hi), fy.slice(lo, hi)) };
                self.add_forces_block(counter, lo, [&vx[lo..hi], &vy[lo..hi]], [fx, fy]);
            });
            return;
        }
        for k in 0..vx.len() {
            let (ux, uy) = noise.centred_pair(k);
            fx[k] += drag * vx[k] + kick * ux;
            fy[k] += drag * vy[k] + kick * uy;
        }
    }
}

impl Langevin {
    /// post_force on the block of nodes first.. with velocities `v` and forces `f`: counter-based
    /// noise (each node's numbers its own) or, for `None`, the drag alone.
    #[inline]
    pub fn add_forces_block(
        &self,
        counter: Option<&CounterNoise>,
        first: usize,
        v: [&[f64]; 2],
        f: [&mut [f64]; 2],
    ) {
        let [vx, vy] = v;
        let [fx, fy] = f;
        match counter {
            Some(c) => counter_kicks(self.drag, self.kick, c, first, vx, vy, fx, fy),
            None => {
                axpy(self.drag, vx, fx);
                axpy(self.drag, vy, fy);
            }
        }
    }
}

crate::simd::multiversion! {
    /// The Langevin force with counter-based noise on nodes first.., vectorised for this CPU.
    fn counter_kicks(drag: f64, kick: f64, noise: &CounterNoise, first: usize, vx: &[f64], vy: &[f64], fx: &mut [f64], fy: &mut [f64]) => counter_kicks_generic
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn counter_kicks_generic(
    drag: f64,
    kick: f64,
    noise: &CounterNoise,
    first: usize,
    vx: &[f64],
    vy: &[f64],
    fx: &mut [f64],
    fy: &mut [f64],
) {
    let m = vx.len().min(vy.len()).min(fx.len()).min(fy.len());
    let mut counter = noise.counter(first);
    for k in 0..m {
        // = noise.pair_at(first + k), the counter stepped by addition rather than multiplied.
        let (ux, uy) = CounterNoise::pair_of_counter(counter);
        counter = counter.wrapping_add(CounterNoise::NODE_STRIDE);
        fx[k] += drag * vx[k] + kick * ux;
        fy[k] += drag * vy[k] + kick * uy;
    }
}

/// The LAMMPS scheme of our deck as one integrator: `fix nve` around `fix langevin`'s force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LammpsScheme {
    /// `fix nve`.
    pub verlet: VelocityVerlet,
    /// `fix langevin`.
    pub langevin: Langevin,
}

impl super::Integrator for LammpsScheme {
    type Rows<'a> = LammpsScheme;

    fn rows(&mut self) -> LammpsScheme {
        *self
    }

    fn first_half<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        _noise: &mut N,
        threads: &Threads,
    ) {
        self.verlet.first_half(nodes, threads);
    }

    fn first_half_watching<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        _noise: &mut N,
        threads: &Threads,
        watch: Option<&Watch>,
        remap: Option<&Remap>,
    ) -> Option<bool> {
        self.verlet
            .first_half_if_watched(nodes, threads, watch, remap)
    }

    fn folds_remap(&self) -> bool {
        true
    }

    fn post_force<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
    ) {
        self.langevin.add_forces(nodes, noise, threads);
    }

    fn second_half(&mut self, nodes: &mut Nodes, threads: &Threads) {
        self.verlet.second_half(nodes, threads);
    }

    fn blockwise<N: Noise + IsSilent>(&self, noise: &N) -> bool {
        N::SILENT || noise.as_counter().is_some()
    }
}

impl super::FinishRows for LammpsScheme {
    fn finish_block(
        &self,
        counter: Option<&CounterNoise>,
        first: usize,
        v: [&mut [f64]; 2],
        f: [&mut [f64]; 2],
    ) {
        let [vx, vy] = v;
        let [fx, fy] = f;
        self.langevin
            .add_forces_block(counter, first, [vx, vy], [&mut *fx, &mut *fy]);
        self.verlet.second_half_block([vx, vy], [fx, fy]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_watching_first_half_is_the_first_half_and_the_distance_check() {
        let n = 10_000;
        let wave = |k: usize, a: f64| (k as f64 * a).sin();
        let nodes = Nodes {
            x: (0..n).map(|k| wave(k, 0.1)).collect(),
            y: (0..n).map(|k| wave(k, 0.2)).collect(),
            vx: (0..n).map(|k| wave(k, 0.3)).collect(),
            vy: (0..n).map(|k| wave(k, 0.4)).collect(),
            fx: (0..n).map(|k| 100.0 * wave(k, 0.5)).collect(),
            fy: (0..n).map(|k| 100.0 * wave(k, 0.6)).collect(),
        };
        let held = (nodes.x.clone(), nodes.y.clone());
        let verlet = VelocityVerlet::new(0.01);
        for threads in [1, 2] {
            let threads = Threads::new(threads);
            let mut plain = nodes.clone();
            verlet.first_half(&mut plain, &threads);
            let largest = (0..n)
                .map(|k| (plain.x[k] - held.0[k]).powi(2) + (plain.y[k] - held.1[k]).powi(2))
                .fold(0.0, f64::max);
            for (limit, want) in [(0.5 * largest, true), (largest, false)] {
                let mut watched = nodes.clone();
                let watch = Watch {
                    held: [&held.0, &held.1],
                    limit,
                };
                assert_eq!(
                    verlet.first_half_watching(&mut watched, &threads, &watch, None),
                    want
                );
                assert_eq!(watched, plain);
            }
        }
    }

    #[test]
    fn every_vector_unit_gives_the_baseline_bits() {
        // The dispatched loops (AVX-512 or AVX2 here) against their baseline compilation.
        let n = 1003;
        let wave = |a: f64| (0..n).map(|k| (k as f64 * a).sin()).collect::<Vec<f64>>();
        let (f, g) = (wave(0.7), wave(0.9));
        let old = crate::cell::Cell::from_bounds([-1.0, -2.0], [40.0, 30.0]);
        let new = crate::cell::Cell::from_bounds([-1.0, -2.1], [40.0, 30.3]);
        let remap = crate::cell::Remap::between(&old, &new);
        for map in [None, Some(&remap)] {
            let (mut a, mut b) = ([wave(0.1), wave(0.2)], [wave(0.3), wave(0.4)]);
            let (mut a2, mut b2) = (a.clone(), b.clone());
            let [ax, ay] = &mut a;
            let [bx, by] = &mut b;
            drift(0.3, 0.01, [ax, ay], [bx, by], [&f, &g], map);
            let [ax, ay] = &mut a2;
            let [bx, by] = &mut b2;
            drift_generic(0.3, 0.01, [ax, ay], [bx, by], [&f, &g], map);
            assert_eq!((&a, &b), (&a2, &b2), "remap {map:?}");
            if map.is_some() {
                // Folded into the drift, the remap gives the bits of a pass of its own before it.
                let (mut a3, mut b3) = ([wave(0.1), wave(0.2)], [wave(0.3), wave(0.4)]);
                for (axis, x) in a3.iter_mut().enumerate() {
                    x.iter_mut().for_each(|x| *x = remap.apply(axis, *x));
                }
                let [ax, ay] = &mut a3;
                let [bx, by] = &mut b3;
                drift(0.3, 0.01, [ax, ay], [bx, by], [&f, &g], None);
                assert_eq!((a, b), (a3, b3), "folded against separate");
            }
        }
        let mut noise = CounterNoise::new(4);
        noise.begin_call();
        let (mut fx, mut fy) = (f.clone(), g.clone());
        let (mut gx, mut gy) = (f.clone(), g.clone());
        counter_kicks(-10.0, 400.0, &noise, 17, &f, &g, &mut fx, &mut fy);
        counter_kicks_generic(-10.0, 400.0, &noise, 17, &f, &g, &mut gx, &mut gy);
        assert_eq!((fx, fy), (gx, gy));
    }

    #[test]
    fn langevin_factors_are_lammps_doubles() {
        let l = Langevin::new(1.0, 0.1, 0.001);
        assert_eq!(l.drag, -10.0);
        assert_eq!(l.kick, 489.89794855663564);
    }
}
