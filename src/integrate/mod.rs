//! Time integration: the node state and the integrators that advance it.
//!
//! [`lammps`] holds the mirror of LAMMPS's `fix nve` + `fix langevin` step (velocity Verlet with
//! the Langevin force added to the force, drag on the half-step velocity).

pub mod baoab;
pub mod brownian;
pub mod gjf;
pub mod lammps;

use crate::cell::Remap;
use crate::noise::{CounterNoise, IsSilent, Noise};
use crate::parallel::{Shared, Threads};

/// An integrator as the phases of LAMMPS's step: `first_half` (initial_integrate, before the
/// rupture check and the forces), `post_force` (forces beyond the springs) and `second_half`
/// (final_integrate), with `setup` at the start of every run. Chosen once per run as a type
/// parameter of the engine: no per-step dispatch.
pub trait Integrator: Send + Sync {
    /// What finishes the rows of the fused force pass ([`FinishRows`]).
    type Rows<'a>: FinishRows
    where
        Self: 'a;

    /// A run's setup, after its spring forces (LAMMPS's fix setup()): by default the
    /// thermostat's post_force.
    fn setup<N: Noise + IsSilent>(&mut self, nodes: &mut Nodes, noise: &mut N, threads: &Threads) {
        self.post_force(nodes, noise, threads);
    }
    /// initial_integrate. `nodes.fx`, `nodes.fy` hold the forces of the previous step.
    fn first_half<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
    );
    /// [`Integrator::first_half`] on positions first carried by `remap` (the last step's box
    /// change, where the engine left it pending: [`Integrator::folds_remap`]), also answering
    /// in the same pass whether any node ends farther than the watch's limit from its held
    /// position; `None` if it leaves that to the rebuild decision. The default remaps in a pass
    /// of its own and leaves the watch.
    fn first_half_watching<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
        _watch: Option<&Watch>,
        remap: Option<&Remap>,
    ) -> Option<bool> {
        if let Some(remap) = remap {
            remap_positions(remap, nodes, threads);
        }
        self.first_half(nodes, noise, threads);
        None
    }
    /// Whether [`Integrator::first_half_watching`] folds a remap into its own pass over the
    /// nodes (the same arithmetic as a pass of its own, one pass fewer).
    fn folds_remap(&self) -> bool {
        false
    }
    /// post_force: called after the spring forces of this step.
    fn post_force<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        threads: &Threads,
    );
    /// final_integrate, with this step's forces.
    fn second_half(&mut self, nodes: &mut Nodes, threads: &Threads);
    /// Velocities to report (temperature, the kinetic part of the stress) when they are not the
    /// integration velocities (GJF's half-step velocities, as LAMMPS's `gjf vhalf`).
    fn reported_velocities(&self) -> Option<(&[f64], &[f64])> {
        None
    }
    /// LAMMPS's z of the nodes where it is not zero (the exact GJF mirror), with its force
    /// column: the springs and the rupture check then measure bonds in three dimensions.
    fn height(&mut self) -> Option<crate::forces::Height<'_>> {
        None
    }
    /// sum m v_z^2 of the reported velocities (nonzero only with [`Integrator::height`]).
    fn reported_z_kinetic(&self) -> f64 {
        0.0
    }
    /// Whether `post_force` and `second_half` can run block by block inside the force pass
    /// ([`FinishRows::finish_block`]): per-node updates whose noise every node draws on its own.
    fn blockwise<N: Noise + IsSilent>(&self, _noise: &N) -> bool {
        false
    }
    /// The finisher of one fused pass (it may lend out the integrator's per-node memory).
    fn rows(&mut self) -> Self::Rows<'_>;
    /// [`Integrator::rows`] for a step whose reported velocities ([`Integrator::reported_velocities`])
    /// will be read (`report`: a tallying step) or not: on the other steps an integrator may
    /// leave them as they were, so that they are those of the last tallying step (or setup).
    fn rows_reporting(&mut self, _report: bool) -> Self::Rows<'_> {
        self.rows()
    }
    /// Per-node memory of the integrator beyond positions, velocities and forces (for
    /// checkpoints): columns of node length.
    fn columns(&self) -> Vec<Vec<f64>> {
        Vec::new()
    }
    /// Restores [`Integrator::columns`]; an error says what does not fit.
    fn restore_columns(&mut self, columns: Vec<Vec<f64>>) -> Result<(), String> {
        if columns.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "this integrator keeps no node columns, the checkpoint has {}",
                columns.len()
            ))
        }
    }
}

/// `post_force` then `second_half` on a block of nodes, inside the force pass.
pub trait FinishRows: Sync {
    /// The nodes first..first + v[0].len(), whose spring forces of this step `f` holds, with
    /// this step's noise `counter` (`None`: no noise, the noise call already begun). The same
    /// arithmetic per node as the two phases. Called only when [`Integrator::blockwise`] said so.
    fn finish_block(
        &self,
        counter: Option<&CounterNoise>,
        first: usize,
        v: [&mut [f64]; 2],
        f: [&mut [f64]; 2],
    );
}

/// The finisher of integrators that never fuse.
#[derive(Clone, Copy, Debug)]
pub struct Unfused;

impl FinishRows for Unfused {
    fn finish_block(
        &self,
        _counter: Option<&CounterNoise>,
        _first: usize,
        _v: [&mut [f64]; 2],
        _f: [&mut [f64]; 2],
    ) {
        unreachable!("finish_block is only called on blockwise integrators")
    }
}

/// What the rebuild decision checks after the first half: the positions held at the last
/// build and the squared distance a node may move from them (length^2).
#[derive(Clone, Copy, Debug)]
pub struct Watch<'a> {
    /// Held x and y.
    pub held: [&'a [f64]; 2],
    /// Squared limit.
    pub limit: f64,
}

/// 1 if a move (dx, dy) is farther than sqrt(limit), else 0 (LAMMPS's test in
/// `Neighbor::check_distance`, `+ 0.0` and all).
#[inline(always)]
pub fn beyond(dx: f64, dy: f64, limit: f64) -> usize {
    (dx * dx + dy * dy + 0.0 > limit) as usize
}

/// Which integrator a run uses.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
    Default,
)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// LAMMPS's fix nve + fix langevin: velocity Verlet with drag on the half-step velocity and
    /// uniform noise (the mirror).
    #[default]
    Lammps,
    /// Gronbech-Jensen-Farago, reporting half-step velocities as LAMMPS's `fix langevin ... gjf
    /// vhalf` (Gaussian noise).
    Gjf,
    /// BAOAB (Leimkuhler-Matthews): exact Ornstein-Uhlenbeck step between half drifts.
    Baoab,
    /// Overdamped Brownian dynamics (Euler-Maruyama); no inertia, velocities stay zero.
    Bd,
}

impl IntegratorKind {
    /// Its name in scene files, flags and tables (`lammps`, `gjf`, `baoab`, `bd`).
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Lammps => "lammps",
            IntegratorKind::Gjf => "gjf",
            IntegratorKind::Baoab => "baoab",
            IntegratorKind::Bd => "bd",
        }
    }

    /// Largest stable timestep of this integrator on a lattice of spring constant `mu` and
    /// friction `gamma` (analytic, for the stiffest mode omega_max^2 = 6 mu / m of the full
    /// triangular lattice; dilution cannot raise it).
    pub fn stability_limit(self, mu: f64, gamma: f64) -> f64 {
        let k_max = 6.0 * mu; // m omega_max^2
        match self {
            // Velocity-Verlet-type schemes: dt < 2 / omega_max.
            IntegratorKind::Lammps | IntegratorKind::Gjf | IntegratorKind::Baoab => {
                crate::units::verlet_stability_limit(mu)
            }
            // Euler on x' = -(k/gamma) x: dt < 2 gamma / k_max.
            IntegratorKind::Bd => 2.0 * gamma / k_max,
        }
    }
}

/// The normal pair of `node` for this call (zero for [`crate::noise::Silent`]).
#[inline(always)]
pub(crate) fn normal_pair<N: Noise + IsSilent>(noise: &mut N, node: usize) -> (f64, f64) {
    if N::SILENT {
        (0.0, 0.0)
    } else {
        noise.normal_pair(node)
    }
}

/// Node state as columns (structure of arrays), allocated once per run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Nodes {
    /// Positions (length), as LAMMPS stores them: wrapped into the box only at rebuilds.
    pub x: Vec<f64>,
    /// Positions (length).
    pub y: Vec<f64>,
    /// Velocities (length / tau).
    pub vx: Vec<f64>,
    /// Velocities (length / tau).
    pub vy: Vec<f64>,
    /// Total force of the last force evaluation, springs plus thermostat (energy / length).
    pub fx: Vec<f64>,
    /// Total force (energy / length).
    pub fy: Vec<f64>,
}

/// The kinetic sums of velocity columns of nodes of mass `m` (energy), each accumulated in node
/// order: the tensor's diagonal sum m vx vx and sum m vy vy, as LAMMPS's `compute temp` vector
/// forms it, and sum (vx vx + vy vy) m, as its scalar does. One pass, three independent sums.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KineticSums {
    /// sum m vx^2.
    pub xx: f64,
    /// sum m vy^2.
    pub yy: f64,
    /// sum (vx^2 + vy^2) m, which need not equal xx + yy in the last bits.
    pub both: f64,
    /// Number of nodes.
    pub nodes: usize,
}

impl KineticSums {
    /// Over the columns `vx`, `vy`.
    pub fn of(vx: &[f64], vy: &[f64], m: f64) -> Self {
        let (xx, yy, both) = vx
            .iter()
            .zip(vy)
            .fold((0.0, 0.0, 0.0), |(xx, yy, both), (a, b)| {
                (xx + m * a * a, yy + m * b * b, both + (a * a + b * b) * m)
            });
        KineticSums {
            xx,
            yy,
            both,
            nodes: vx.len(),
        }
    }

    /// Kinetic temperature (energy units): sum m v^2 / (2N - 2), LAMMPS's `temp` in 2D.
    pub fn temperature(&self) -> f64 {
        let dof = 2.0 * self.nodes as f64 - 2.0;
        if dof > 0.0 {
            self.both * (1.0 / dof)
        } else {
            0.0
        }
    }
}

/// Kinetic tensor (sum m vx^2, sum m vy^2) of velocity columns of nodes of mass `m`, in node
/// order ([`KineticSums`]).
pub fn kinetic_tensor_of(vx: &[f64], vy: &[f64], m: f64) -> (f64, f64) {
    let sums = KineticSums::of(vx, vy, m);
    (sums.xx, sums.yy)
}

/// Kinetic temperature sum m v^2 / (2N - 2) of velocity columns of nodes of mass `m`
/// ([`KineticSums::temperature`]).
pub fn temperature_of(vx: &[f64], vy: &[f64], m: f64) -> f64 {
    KineticSums::of(vx, vy, m).temperature()
}

/// Carries every node's position by `remap` (`fix deform`'s remap at end_of_step), over node
/// ranges on `threads`; velocities are not touched.
pub fn remap_positions(remap: &Remap, nodes: &mut Nodes, threads: &Threads) {
    let (xs, ys) = (Shared::new(&mut nodes.x), Shared::new(&mut nodes.y));
    threads.for_ranges(nodes.vx.len(), |lo, hi| {
        // SAFETY: disjoint ranges of two equally long columns.
        let (xs, ys) = unsafe { (xs.slice(lo, hi), ys.slice(lo, hi)) };
        remap_column(remap, 0, xs);
        remap_column(remap, 1, ys);
    });
}

crate::simd::multiversion! {
    /// One coordinate column (`axis`) carried by `remap`.
    fn remap_column(remap: &Remap, axis: usize, x: &mut [f64]) => remap_column_generic
}

#[inline(always)]
fn remap_column_generic(remap: &Remap, axis: usize, x: &mut [f64]) {
    for x in x {
        *x = remap.apply(axis, *x);
    }
}

impl Nodes {
    /// Nodes at the given positions and velocities, with zero force.
    pub fn new(x: Vec<f64>, y: Vec<f64>, vx: Vec<f64>, vy: Vec<f64>) -> Self {
        let n = x.len();
        Nodes {
            x,
            y,
            vx,
            vy,
            fx: vec![0.0; n],
            fy: vec![0.0; n],
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Kinetic tensor components (sum m vx^2, sum m vy^2) in node order, as LAMMPS's
    /// `thermo_temp` vector (no 1/2, no degrees of freedom).
    /// Nodes of mass 1.
    pub fn kinetic_tensor(&self) -> (f64, f64) {
        kinetic_tensor_of(&self.vx, &self.vy, crate::units::MASS)
    }

    /// Kinetic temperature sum m v^2 / (2 N - 2) (energy units, kB = 1), LAMMPS's `temp` in 2D;
    /// nodes of mass 1.
    pub fn temperature(&self) -> f64 {
        temperature_of(&self.vx, &self.vy, crate::units::MASS)
    }
}

/// Binds `$integrator` to the integrator `$cfg` names (damping time `$damp`) and evaluates
/// `$body` with it: the one place where the integrator type is chosen (the fracture and
/// modulus protocols both).
macro_rules! with_integrator {
    ($cfg:expr, $damp:expr, $integrator:ident => $body:expr) => {{
        use $crate::integrate::IntegratorKind;
        let (dt, damp, kt, m) = ($cfg.dt, $damp, $cfg.kt(), $cfg.mass);
        match $cfg.integrator {
            IntegratorKind::Lammps => {
                let $integrator = $crate::integrate::lammps::LammpsScheme {
                    verlet: $crate::integrate::lammps::VelocityVerlet::with_mass(dt, m),
                    langevin: $crate::integrate::lammps::Langevin::with_mass(kt, damp, dt, m),
                };
                $body
            }
            IntegratorKind::Gjf => {
                let $integrator = $crate::integrate::gjf::Gjf::with_mass(dt, damp, kt, m);
                $body
            }
            IntegratorKind::Baoab => {
                let $integrator = $crate::integrate::baoab::Baoab::with_mass(dt, damp, kt, m);
                $body
            }
            IntegratorKind::Bd => {
                let $integrator = $crate::integrate::brownian::Brownian::with_mass(dt, damp, kt, m);
                $body
            }
        }
    }};
}
pub(crate) use with_integrator;
