//! BAOAB (Leimkuhler and Matthews): half kick, half drift, the exact Ornstein-Uhlenbeck
//! velocity update, half drift, and after the forces the second half kick. Known for accurate
//! configurational sampling at large timesteps.

use super::lammps::VelocityVerlet;
use super::{normal_pair, Integrator, Nodes};
use crate::noise::{IsSilent, Noise};
use crate::parallel::Threads;
use crate::units::MASS;

/// BAOAB for friction gamma = m / damp and thermal energy kT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Baoab {
    dt: f64,
    /// exp(-gamma dt / m): the velocity memory of one O step.
    decay: f64,
    /// sqrt(kT/m (1 - decay^2)): the O step's random velocity (length / tau).
    kick: f64,
    /// Node mass m (mass units).
    mass: f64,
}

impl Baoab {
    /// For timestep `dt`, damping time `damp` (tau) and thermal energy `kt`.
    pub fn new(dt: f64, damp: f64, kt: f64) -> Self {
        Self::with_mass(dt, damp, kt, MASS)
    }

    /// [`Baoab::new`] for nodes of mass `m` (mass units).
    pub fn with_mass(dt: f64, damp: f64, kt: f64, m: f64) -> Self {
        let decay = (-dt / damp).exp();
        Baoab {
            dt,
            decay,
            kick: (kt / m * (1.0 - decay * decay)).sqrt(),
            mass: m,
        }
    }
}

impl Integrator for Baoab {
    type Rows<'a> = VelocityVerlet;

    fn rows(&mut self) -> VelocityVerlet {
        VelocityVerlet::with_mass(self.dt, self.mass)
    }

    fn blockwise<N: Noise + IsSilent>(&self, _noise: &N) -> bool {
        // Its noise is drawn in the first half; what follows the forces is velocity Verlet's kick.
        true
    }

    fn first_half<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        _threads: &Threads,
    ) {
        let (h, half_dt) = (0.5 * self.dt / self.mass, 0.5 * self.dt);
        if !N::SILENT {
            noise.begin_call();
        }
        let Nodes {
            x,
            y,
            vx,
            vy,
            fx,
            fy,
        } = nodes;
        for k in 0..x.len() {
            vx[k] += h * fx[k];
            vy[k] += h * fy[k];
            x[k] += half_dt * vx[k];
            y[k] += half_dt * vy[k];
            let (zx, zy) = normal_pair(noise, k);
            vx[k] = self.decay * vx[k] + self.kick * zx;
            vy[k] = self.decay * vy[k] + self.kick * zy;
            x[k] += half_dt * vx[k];
            y[k] += half_dt * vy[k];
        }
    }

    fn post_force<N: Noise + IsSilent>(
        &mut self,
        _nodes: &mut Nodes,
        _noise: &mut N,
        _threads: &Threads,
    ) {
    }

    fn second_half(&mut self, nodes: &mut Nodes, threads: &Threads) {
        // The closing half kick is velocity Verlet's.
        VelocityVerlet::with_mass(self.dt, self.mass).second_half(nodes, threads);
    }
}
