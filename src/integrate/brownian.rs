//! Overdamped Brownian dynamics by Euler-Maruyama: x' = x + dt/gamma f + sqrt(2 kT dt / gamma) xi.
//! The smallest model (no inertia, velocities stay zero, so the stress has no kinetic part). It
//! is wrong here on purpose: the stiffest modes are underdamped (omega_max ~ 77 against
//! gamma/2m = 5), and it is unstable above dt = 2 gamma / (6 mu) ~ 0.0033.

use super::{normal_pair, Integrator, Nodes};
use crate::noise::{IsSilent, Noise};
use crate::parallel::Threads;

/// Euler-Maruyama for friction gamma = m / damp and thermal energy kT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Brownian {
    /// dt / gamma (length / force).
    mobility_dt: f64,
    /// sqrt(2 kT dt / gamma) (length).
    step: f64,
}

impl Brownian {
    /// For timestep `dt`, damping time `damp` (tau) and thermal energy `kt`.
    pub fn new(dt: f64, damp: f64, kt: f64) -> Self {
        Self::with_mass(dt, damp, kt, crate::units::MASS)
    }

    /// [`Brownian::new`] for nodes of mass `m` (mass units): gamma = m / damp.
    pub fn with_mass(dt: f64, damp: f64, kt: f64, m: f64) -> Self {
        let gamma = m / damp;
        Brownian {
            mobility_dt: dt / gamma,
            step: (2.0 * kt * dt / gamma).sqrt(),
        }
    }
}

impl Integrator for Brownian {
    type Rows<'a> = super::Unfused;

    fn rows(&mut self) -> super::Unfused {
        super::Unfused
    }

    fn first_half<N: Noise + IsSilent>(
        &mut self,
        nodes: &mut Nodes,
        noise: &mut N,
        _threads: &Threads,
    ) {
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
            let (zx, zy) = normal_pair(noise, k);
            x[k] += self.mobility_dt * fx[k] + self.step * zx;
            y[k] += self.mobility_dt * fy[k] + self.step * zy;
            vx[k] = 0.0;
            vy[k] = 0.0;
        }
    }

    fn post_force<N: Noise + IsSilent>(
        &mut self,
        _nodes: &mut Nodes,
        _noise: &mut N,
        _threads: &Threads,
    ) {
    }

    fn second_half(&mut self, _nodes: &mut Nodes, _threads: &Threads) {}
}
