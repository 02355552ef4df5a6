//! Gronbech-Jensen-Farago (GJF) as LAMMPS runs it: `fix langevin T T damp seed gjf vhalf`
//! defined before `fix nve`. With g = dt / (2 damp), a = (1 - g) / (1 + g) (LAMMPS's `gjfa`) and
//! sib = sqrt(1 + g) (`gjfsib`), per node and component, in LAMMPS's order of operations:
//!
//! - post_force (after the spring forces f_s, with the half-step velocity v):
//!   R = gamma2 z (z standard normal, gamma2 = sqrt(2 m kT / (damp dt))),
//!   f = a f_s + (a (-m/damp) v + a (R + R_prev) / 2), R_prev = R, and the reported velocity
//!   u = sib v (what `gjf vhalf` shows to thermo: the exact kinetic temperature);
//! - final_integrate (fix nve): v += dt/(2m) f;
//! - next initial_integrate: fix langevin divides f by a, then fix nve's v += dt/(2m) f,
//!   x += dt v. The division is done here right after the kick, so that the first half is
//!   velocity Verlet's and `nodes.fx` always holds the force the next first half kicks with;
//! - setup (every run): v = (u - dt/(2m) f_s) / (a sib sib), post_force, v += dt/(2m) f, u = v.
//!
//! LAMMPS keeps z in 2D, and under gjf it is not zero: fix enforce2d zeroes v_z and f_z after
//! the thermostat, but not the stored velocity that setup leaves (its z part holds this run's
//! first z noise), so at the first step of every run z moves by dt times it, and the reported
//! v_z is nonzero at that step. From then on z stays put (rounded once by fix deform's remap),
//! and every bond length includes its z difference, O(1e-5) at dt = 0.001 and O(1e-4) at 0.01.
//! The exact mirror (LAMMPS's noise) follows that z ([`ZState`]); the fast path stays in the plane.
//!
//! The noise enters as the mean of this step's and the last step's random force, which is what
//! makes this velocity-Verlet form the GJF scheme: configurational sampling exact for harmonic
//! forces at any stable dt. With RanMars ([`crate::noise::RanMarsNoise`]) the normals are LAMMPS's
//! (x, y, z per atom) and the trajectory is serial LAMMPS's; with the counter-based generator
//! every node's normals are its own, so the update runs block by block inside the lattice
//! kernel's row pass, on any thread count, vectorised.

use super::lammps::VelocityVerlet;
use super::{FinishRows, Integrator, Nodes, Watch};
use crate::cell::Remap;
use crate::noise::{CounterNoise, IsSilent, Noise};
use crate::parallel::{Shared, Threads};
use crate::units::MASS;

/// How much GJF's reported velocity overcounts kinetic energy that is not thermal:
/// 1 + dt / (2 damp).
///
/// The reported velocity is u = sib v with sib = sqrt(1 + dt/(2 damp)), where v is the
/// half-step velocity the positions move with. For thermal fluctuations u is exact: its kinetic
/// temperature is kT for harmonic forces at any stable dt. A velocity that the dynamics carries
/// is read sib times too fast, though. Examples are the non-affine drift of a deformed network
/// and the ringing of a snapped bond's neighbours, which v follows correctly. So that kinetic
/// energy counts 1 + dt/(2 damp) times in the reported temperature: +10 % at dt = 0.02,
/// damp = 0.1.
///
/// With T_u the reported temperature, the kinetic temperature with that energy counted once is
/// kT + (T_u - kT) / (1 + dt/(2 damp)). At T* = 0 under extension, GJF's reported temperature
/// is this factor times the mirror's (tests/kinetic.rs). That a velocity with the exact
/// Maxwell-Boltzmann statistics is not the positions' rate of change is a known property of the
/// GJ methods (Gronbech-Jensen, J. Stat. Phys. 191, 137 (2024)).
pub fn reported_excess_weight(dt: f64, damp: f64) -> f64 {
    1.0 + dt / (2.0 * damp)
}

/// The constants of the scheme, as LAMMPS computes them (the same doubles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GjfConsts {
    /// dt / (2 m), fix nve's dtfm.
    pub half_kick: f64,
    /// a = (1 - dt/2/damp) / (1 + dt/2/damp), LAMMPS's gjfa.
    pub a: f64,
    /// sqrt(1 + dt/2/damp), LAMMPS's gjfsib.
    pub sib: f64,
    /// 1 / a.
    pub inv_a: f64,
    /// -m / damp, LAMMPS's gfactor1 (mass / time).
    pub drag: f64,
    /// sqrt(m) sqrt(2 kT / damp / dt): the standard deviation of one step's random force.
    pub kick: f64,
    /// The node mass m (mass units).
    pub mass: f64,
}

impl GjfConsts {
    /// For timestep `dt`, damping time `damp` (tau), thermal energy `kt` and node mass `m`.
    pub fn new(dt: f64, damp: f64, kt: f64, m: f64) -> Self {
        let a = (1.0 - dt / 2.0 / damp) / (1.0 + dt / 2.0 / damp);
        GjfConsts {
            half_kick: 0.5 * dt / m,
            a,
            inv_a: 1.0 / a,
            sib: (1.0 + dt / 2.0 / damp).sqrt(),
            drag: -m / damp,
            kick: m.sqrt() * (2.0 / damp / dt).sqrt() * kt.sqrt(),
            mass: m,
        }
    }

    /// post_force on one component of one node: the random force of normal `z`, the drag of
    /// the half-step velocity `v`, the previous random force `prev` (updated) and the total
    /// force `f` (spring force in, GJF force out); returns the reported velocity u = sib v.
    #[inline(always)]
    fn thermostat(&self, z: f64, v: f64, f: &mut f64, prev: &mut f64) -> f64 {
        let random = self.kick * z;
        let drag = self.drag * v;
        let mean = 0.5 * (random + *prev);
        *prev = random;
        *f = *f * self.a + (drag * self.a + mean * self.a);
        self.sib * v
    }

    /// final_integrate on one component, and LAMMPS's division of the force by a at the
    /// next initial_integrate.
    #[inline(always)]
    fn kick_and_unscale(&self, v: &mut f64, f: &mut f64) {
        *v += self.half_kick * *f;
        *f *= self.inv_a;
    }
}

/// GJF with its per-node memory: the previous random force and the reported velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Gjf {
    verlet: VelocityVerlet,
    consts: GjfConsts,
    /// LAMMPS's franprev (force), x and y: zero before the first thermostat call.
    prev: [Vec<f64>; 2],
    /// The reported velocities u (LAMMPS's v as thermo sees it); empty before the first setup.
    reported: [Vec<f64>; 2],
    /// LAMMPS's z, with the exact mirror's noise.
    z: Option<ZState>,
}

/// The out-of-plane part of a serial LAMMPS gjf run, per node.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ZState {
    /// z (length).
    pub z: Vec<f64>,
    /// The z velocity the next first half drifts with (length / tau): setup's, then 0.
    pub drift: Vec<f64>,
    /// The reported v_z.
    pub reported: Vec<f64>,
    /// The previous z random force.
    pub prev: Vec<f64>,
    /// The z spring force of the last force pass.
    pub fz: Vec<f64>,
}

impl ZState {
    fn new(n: usize) -> Self {
        ZState {
            z: vec![0.0; n],
            drift: vec![0.0; n],
            reported: vec![0.0; n],
            prev: vec![0.0; n],
            fz: vec![0.0; n],
        }
    }
}

impl Gjf {
    /// For timestep `dt`, damping time `damp` (tau) and thermal energy `kt`; nodes of mass 1.
    pub fn new(dt: f64, damp: f64, kt: f64) -> Self {
        Self::with_mass(dt, damp, kt, MASS)
    }

    /// [`Gjf::new`] for nodes of mass `m` (mass units).
    pub fn with_mass(dt: f64, damp: f64, kt: f64, m: f64) -> Self {
        Gjf {
            verlet: VelocityVerlet::with_mass(dt, m),
            consts: GjfConsts::new(dt, damp, kt, m),
            prev: Default::default(),
            reported: Default::default(),
            z: None,
        }
    }

    /// The constants.
    pub fn consts(&self) -> &GjfConsts {
        &self.consts
    }

    fn ensure_columns<N: Noise + IsSilent>(&mut self, nodes: &Nodes, noise: &N) {
        let n = nodes.len();
        // Only LAMMPS's own noise makes z move (and only it is meant to follow LAMMPS bit by bit).
        if !N::SILENT
            && noise.as_counter().is_none()
            && self.z.as_ref().is_none_or(|z| z.z.len() != n)
        {
            self.z = Some(ZState::new(n));
        }
        for p in &mut self.prev {
            p.resize(n, 0.0);
        }
        if self.reported[0].len() != n {
            // Before any step the reported velocities are the velocities given.
            self.reported = [nodes.vx.clone(), nodes.vy.clone()];
        }
    }

    /// post_force on every node (`setup`: the one inside LAMMPS's setup, which keeps v_z):
    /// block by block over `threads` with counter-based noise (or none), else serially in node
    /// order with the generator's own draw order.
    fn thermostat<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
        setup: bool,
    ) {
        self.ensure_columns(nodes, noise);
        if !N::SILENT {
            noise.begin_call();
        }
        if N::SILENT || noise.as_counter().is_some() {
            let counter = noise.as_counter();
            let rows = self.rows();
            let Nodes { vx, vy, fx, fy, .. } = nodes;
            let (vx, vy, fx, fy) = (
                Shared::new(vx),
                Shared::new(vy),
                Shared::new(fx),
                Shared::new(fy),
            );
            threads.for_ranges(rows.len, |lo, hi| {
                // SAFETY: disjoint ranges of equally long columns.
                let (v, f) = unsafe {
                    (
                        [vx.slice(lo, hi), vy.slice(lo, hi)],
                        [fx.slice(lo, hi), fy.slice(lo, hi)],
                    )
                };
                rows.thermostat_block(counter, lo, v, f, false);
            });
            return;
        }
        self.thermostat_all(nodes, noise, setup);
    }

    /// fix nve's z drift (its z force is 0, zeroed by enforce2d).
    fn drift_z(&mut self) {
        if let Some(z) = self.z.as_mut() {
            let dt = self.verlet.dt;
            for (z, v) in z.z.iter_mut().zip(&z.drift) {
                *z += dt * *v;
            }
        }
    }

    /// post_force on every node, serially in node order with the generator's own draws.
    fn thermostat_all<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        setup: bool,
    ) {
        let c = self.consts;
        let Nodes { vx, vy, fx, fy, .. } = nodes;
        let ([px, py], [ux, uy]) = (&mut self.prev, &mut self.reported);
        for k in 0..vx.len() {
            let (zx, zy, zz) = if N::SILENT {
                (0.0, 0.0, 0.0)
            } else {
                noise.normal_triple(k)
            };
            ux[k] = c.thermostat(zx, vx[k], &mut fx[k], &mut px[k]);
            uy[k] = c.thermostat(zy, vy[k], &mut fy[k], &mut py[k]);
            if let Some(z) = self.z.as_mut() {
                // v_z is the drift velocity; the z force is zeroed by enforce2d, and so is v_z
                // (the next drift) once the end of the step has swapped it into the report.
                let mut fz = z.fz[k];
                z.reported[k] = c.thermostat(zz, z.drift[k], &mut fz, &mut z.prev[k]);
                z.fz[k] = fz;
                if !setup {
                    z.drift[k] = 0.0;
                }
            }
        }
    }
}

impl Integrator for Gjf {
    type Rows<'a> = GjfRows<'a>;

    fn setup<N: Noise + IsSilent>(&mut self, nodes: &mut Nodes, noise: &mut N, threads: &Threads) {
        self.ensure_columns(nodes, noise);
        let c = self.consts;
        // LAMMPS's setup starts from the velocities thermo last saw.
        let divisor = c.a * c.sib * c.sib;
        let unkick = |v: &mut [f64], u: &[f64], f: &[f64]| {
            for ((v, u), f) in v.iter_mut().zip(u).zip(f) {
                *v = (*u - c.half_kick * *f) / divisor;
            }
        };
        unkick(&mut nodes.vx, &self.reported[0], &nodes.fx);
        unkick(&mut nodes.vy, &self.reported[1], &nodes.fy);
        if let Some(z) = self.z.as_mut() {
            unkick(&mut z.drift, &z.reported, &z.fz);
        }
        self.thermostat(nodes, noise, threads, true);
        let Nodes { vx, vy, fx, fy, .. } = nodes;
        let kick = |v: &mut [f64], f: &mut [f64]| {
            v.iter_mut()
                .zip(f.iter_mut())
                .for_each(|(v, f)| c.kick_and_unscale(v, f))
        };
        kick(vx, fx);
        kick(vy, fy);
        if let Some(z) = self.z.as_mut() {
            // Not the post_force of a step: its v_z is kept (fix enforce2d zeroes the atoms'
            // v_z, not the stored copy), and it is what z drifts with at the next step.
            kick(&mut z.drift, &mut z.fz);
            z.reported.fill(0.0);
        }
        self.reported = [nodes.vx.clone(), nodes.vy.clone()];
    }

    fn first_half<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        _noise: &mut N,
        threads: &Threads,
    ) {
        self.drift_z();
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
        self.drift_z();
        self.verlet
            .first_half_if_watched(nodes, threads, watch, remap)
    }

    /// Not with LAMMPS's z, which the engine remaps with x and y at the end of the step.
    fn folds_remap(&self) -> bool {
        self.z.is_none()
    }

    fn post_force<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
    ) {
        self.thermostat(nodes, noise, threads, false);
    }

    fn second_half(&mut self, nodes: &mut Nodes, threads: &Threads) {
        let c = self.consts;
        let Nodes { vx, vy, fx, fy, .. } = nodes;
        let n = vx.len();
        let (vx, vy, fx, fy) = (
            Shared::new(vx),
            Shared::new(vy),
            Shared::new(fx),
            Shared::new(fy),
        );
        threads.for_ranges(n, |lo, hi| {
            // SAFETY: disjoint ranges.
            let (v, f) = unsafe {
                (
                    [vx.slice(lo, hi), vy.slice(lo, hi)],
                    [fx.slice(lo, hi), fy.slice(lo, hi)],
                )
            };
            kick_block(&c, v, f);
        });
    }

    fn reported_velocities(&self) -> Option<(&[f64], &[f64])> {
        (!self.reported[0].is_empty()).then_some((&self.reported[0][..], &self.reported[1][..]))
    }

    fn blockwise<N: Noise + IsSilent>(&self, noise: &N) -> bool {
        N::SILENT || noise.as_counter().is_some()
    }

    fn rows(&mut self) -> GjfRows<'_> {
        self.rows_reporting(true)
    }

    fn rows_reporting(&mut self, report: bool) -> GjfRows<'_> {
        let len = self.prev[0].len();
        let [px, py] = &mut self.prev;
        let [ux, uy] = &mut self.reported;
        GjfRows {
            consts: self.consts,
            len,
            prev: [Shared::new(px), Shared::new(py)],
            reported: [Shared::new(ux), Shared::new(uy)],
            report,
            _borrow: std::marker::PhantomData,
        }
    }

    fn columns(&self) -> Vec<Vec<f64>> {
        let mut columns: Vec<Vec<f64>> = [
            &self.prev[0],
            &self.prev[1],
            &self.reported[0],
            &self.reported[1],
        ]
        .into_iter()
        .cloned()
        .collect();
        if let Some(z) = &self.z {
            columns.extend([&z.z, &z.drift, &z.reported, &z.prev, &z.fz].map(Vec::clone));
        }
        columns
    }

    fn restore_columns(&mut self, columns: Vec<Vec<f64>>) -> Result<(), String> {
        if columns.len() != 4 && columns.len() != 9 {
            return Err(format!(
                "GJF keeps 4 node columns (9 with LAMMPS's z), the checkpoint has {}",
                columns.len()
            ));
        }
        let mut columns = columns.into_iter();
        let mut next = || columns.next().expect("counted");
        self.prev = [next(), next()];
        self.reported = [next(), next()];
        let rest: Vec<Vec<f64>> = columns.collect();
        self.z = match <[Vec<f64>; 5]>::try_from(rest) {
            Ok([z, drift, reported, prev, fz]) => Some(ZState {
                z,
                drift,
                reported,
                prev,
                fz,
            }),
            Err(_) => None,
        };
        Ok(())
    }

    fn height(&mut self) -> Option<crate::forces::Height<'_>> {
        self.z.as_mut().map(|z| crate::forces::Height {
            z: &mut z.z,
            fz: &mut z.fz,
        })
    }

    fn reported_z_kinetic(&self) -> f64 {
        self.z.as_ref().map_or(0.0, |z| {
            z.reported.iter().map(|v| self.consts.mass * v * v).sum()
        })
    }
}

/// GJF's per-node memory lent to the blocks of one pass (each block touches its own nodes).
pub struct GjfRows<'a> {
    consts: GjfConsts,
    len: usize,
    prev: [Shared<f64>; 2],
    reported: [Shared<f64>; 2],
    /// Whether the fused pass writes the reported velocities (only a tallying step reads them).
    report: bool,
    _borrow: std::marker::PhantomData<&'a mut Gjf>,
}

impl GjfRows<'_> {
    /// post_force on nodes first..first + v[0].len() with counter-based noise (`None`: none),
    /// and with `kick` final_integrate too, node by node (the same arithmetic as a separate pass).
    fn thermostat_block(
        &self,
        counter: Option<&CounterNoise>,
        first: usize,
        v: Columns,
        f: Columns,
        kick: bool,
    ) {
        let hi = first + v[0].len();
        // SAFETY: the caller hands each node range to one block at a time.
        let (prev, reported) = unsafe {
            (
                [self.prev[0].slice(first, hi), self.prev[1].slice(first, hi)],
                [
                    self.reported[0].slice(first, hi),
                    self.reported[1].slice(first, hi),
                ],
            )
        };
        match counter {
            Some(c) => thermostat_counter(
                &self.consts,
                c,
                first,
                v,
                f,
                prev,
                reported,
                kick,
                kick && !self.report,
            ),
            None => {
                let [vx, vy] = v;
                let [fx, fy] = f;
                thermostat_silent(
                    &self.consts,
                    [&*vx, &*vy],
                    [&mut *fx, &mut *fy],
                    prev,
                    reported,
                );
                if kick {
                    kick_block(&self.consts, [vx, vy], [fx, fy]);
                }
            }
        }
    }
}

impl FinishRows for GjfRows<'_> {
    fn finish_block(
        &self,
        counter: Option<&CounterNoise>,
        first: usize,
        v: [&mut [f64]; 2],
        f: [&mut [f64]; 2],
    ) {
        self.thermostat_block(counter, first, v, f, true);
    }
}

type Columns<'a> = [&'a mut [f64]; 2];

crate::simd::multiversion! {
    /// post_force with the counter's normals on one block (with `kick`, and final_integrate;
    /// with `unreported`, the reported velocities left as they were), vectorised for this CPU.
    fn thermostat_counter(c: &GjfConsts, noise: &CounterNoise, first: usize, v: Columns, f: Columns, prev: Columns, reported: Columns, kick: bool, unreported: bool) => thermostat_counter_generic
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn thermostat_counter_generic(
    c: &GjfConsts,
    noise: &CounterNoise,
    first: usize,
    v: Columns,
    f: Columns,
    prev: Columns,
    reported: Columns,
    kick: bool,
    unreported: bool,
) {
    use crate::noise::normal::{normal_pair_of_uniforms, uniforms_of_bits};
    let ([vx, vy], [fx, fy], [px, py], [ux, uy]) = (v, f, prev, reported);
    let m = vx
        .len()
        .min(vy.len())
        .min(fx.len())
        .min(fy.len())
        .min(px.len())
        .min(py.len())
        .min(ux.len())
        .min(uy.len());
    // In chunks of nodes: the hash into two uniforms, Box-Muller in a loop of single-precision
    // arithmetic only (twice as many lanes as a loop that also holds doubles), then the update.
    // The same numbers as `normal_pair_from_bits` node by node.
    const CHUNK: usize = 64;
    let (mut a, mut b) = ([0.0f32; CHUNK], [0.0f32; CHUNK]);
    let mut counter = noise.counter(first);
    for lo in (0..m).step_by(CHUNK) {
        let len = CHUNK.min(m - lo);
        for (a, b) in a[..len].iter_mut().zip(&mut b[..len]) {
            // The word of node first + lo + j, the counter stepped by addition.
            (*a, *b) = uniforms_of_bits(CounterNoise::word_of_counter(counter));
            counter = counter.wrapping_add(CounterNoise::NODE_STRIDE);
        }
        for (a, b) in a[..len].iter_mut().zip(&mut b[..len]) {
            (*a, *b) = normal_pair_of_uniforms(*a, *b);
        }
        let nodes = lo..lo + len;
        let x = (
            &a[..len],
            &mut vx[nodes.clone()],
            &mut fx[nodes.clone()],
            &mut px[nodes.clone()],
            &mut ux[nodes.clone()],
        );
        let y = (
            &b[..len],
            &mut vy[nodes.clone()],
            &mut fy[nodes.clone()],
            &mut py[nodes.clone()],
            &mut uy[nodes],
        );
        // Direct calls (not through a function pointer), so that they inline into this CPU's
        // variant and vectorise.
        match (kick, unreported) {
            (false, false) => update_both::<false, true>(c, x, y),
            (false, true) => update_both::<false, false>(c, x, y),
            (true, false) => update_both::<true, true>(c, x, y),
            (true, true) => update_both::<true, false>(c, x, y),
        }
    }
}

/// One chunk's columns of one component: normals, v, f, previous random force, reported v.
type Chunk<'a> = (
    &'a [f32],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [f64],
);

/// [`update`] on the x and the y columns of a chunk.
#[inline(always)]
fn update_both<const KICK: bool, const REPORT: bool>(c: &GjfConsts, x: Chunk, y: Chunk) {
    for (z, v, f, prev, reported) in [x, y] {
        update::<KICK, REPORT>(c, z, v, f, prev, reported);
    }
}

/// The thermostat of one component over a chunk of nodes, from their normals `z`, with `KICK`
/// the second half kick, with `REPORT` the reported velocities: columns of one length as
/// separate arguments, so that the loop has no bounds checks and no overlap checks and runs in
/// vector lanes to its end.
#[inline(always)]
fn update<const KICK: bool, const REPORT: bool>(
    c: &GjfConsts,
    z: &[f32],
    v: &mut [f64],
    f: &mut [f64],
    prev: &mut [f64],
    reported: &mut [f64],
) {
    for ((((z, v), f), prev), u) in z
        .iter()
        .zip(v.iter_mut())
        .zip(f.iter_mut())
        .zip(prev.iter_mut())
        .zip(reported.iter_mut())
    {
        let reported = c.thermostat(*z as f64, *v, f, prev);
        if REPORT {
            *u = reported;
        }
        if KICK {
            c.kick_and_unscale(v, f);
        }
    }
}

crate::simd::multiversion! {
    /// post_force without noise (T* = 0) on one block.
    fn thermostat_silent(c: &GjfConsts, v: [&[f64]; 2], f: Columns, prev: Columns, reported: Columns) => thermostat_silent_generic
}

#[inline(always)]
fn thermostat_silent_generic(
    c: &GjfConsts,
    v: [&[f64]; 2],
    f: Columns,
    prev: Columns,
    reported: Columns,
) {
    for (((v, f), prev), u) in v.into_iter().zip(f).zip(prev).zip(reported) {
        for (((v, f), prev), u) in v
            .iter()
            .zip(f.iter_mut())
            .zip(prev.iter_mut())
            .zip(u.iter_mut())
        {
            *u = c.thermostat(0.0, *v, f, prev);
        }
    }
}

crate::simd::multiversion! {
    /// final_integrate and the division by a on one block.
    fn kick_block(c: &GjfConsts, v: Columns, f: Columns) => kick_block_generic
}

#[inline(always)]
fn kick_block_generic(c: &GjfConsts, v: Columns, f: Columns) {
    for (v, f) in v.into_iter().zip(f) {
        for (v, f) in v.iter_mut().zip(f.iter_mut()) {
            c.kick_and_unscale(v, f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_are_lammps_doubles() {
        // As fix langevin computes them for dt = 0.001, damp = 0.1, kT = 0.1.
        let c = GjfConsts::new(0.001, 0.1, 0.1, 1.0);
        assert_eq!(c.a, (1.0 - 0.001 / 2.0 / 0.1) / (1.0 + 0.001 / 2.0 / 0.1));
        assert_eq!(c.sib, (1.0f64 + 0.005).sqrt());
        assert_eq!(c.drag, -10.0);
        assert_eq!(c.kick, (2.0f64 / 0.1 / 0.001).sqrt() * 0.1f64.sqrt());
    }

    #[test]
    fn every_vector_unit_gives_the_baseline_bits() {
        let n = 1003;
        let wave = |a: f64| (0..n).map(|k| (k as f64 * a).sin()).collect::<Vec<f64>>();
        let c = GjfConsts::new(0.01, 0.1, 0.1, 1.0);
        let mut noise = CounterNoise::new(9);
        noise.begin_call();
        let (vx, vy) = (wave(0.1), wave(0.2));
        let start = [
            wave(0.3),
            wave(0.4),
            wave(0.5),
            wave(0.6),
            wave(0.7),
            wave(0.8),
        ];
        // (dispatched or generic, the kick in the thermostat's loop or in a pass of its own)
        let run = |dispatched: bool, fused: bool| {
            let [mut fx, mut fy, mut px, mut py, mut ux, mut uy] = start.clone();
            let (mut wx, mut wy) = (vx.clone(), vy.clone());
            let thermostat = if dispatched {
                thermostat_counter
            } else {
                thermostat_counter_generic
            };
            thermostat(
                &c,
                &noise,
                17,
                [&mut wx, &mut wy],
                [&mut fx, &mut fy],
                [&mut px, &mut py],
                [&mut ux, &mut uy],
                fused,
                false,
            );
            if !fused {
                let kick = if dispatched {
                    kick_block
                } else {
                    kick_block_generic
                };
                kick(&c, [&mut wx, &mut wy], [&mut fx, &mut fy]);
            }
            [fx, fy, px, py, ux, uy, wx, wy]
                .map(|col| col.iter().map(|v| v.to_bits()).collect::<Vec<u64>>())
        };
        let baseline = run(false, false);
        assert_eq!(run(true, false), baseline, "the vector units differ");
        assert_eq!(
            run(true, true),
            baseline,
            "the kick inside the thermostat's loop changed the bits"
        );
        assert_eq!(run(false, true), baseline);
    }
}
