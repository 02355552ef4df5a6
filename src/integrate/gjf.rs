//! Gronbech-Jensen-Farago (GJF, 2013) in its velocity-Verlet form, as LAMMPS's
//! `fix langevin ... gjf vfull`: with a = (1 - g)/(1 + g), b = 1/(1 + g), g = gamma dt / (2m) and
//! a Gaussian beta of variance 2 gamma kT dt per component,
//! x' = x + b dt v + b dt^2/(2m) f + b dt/(2m) beta, v' = a v + dt/(2m) (a f + f') + (b/m) beta.
//! Its configurational sampling is exact for harmonic forces at any stable dt. Temperature and
//! kinetic stress are reported from the half-step velocity u = (x' - x) / (sqrt(b) dt), as
//! LAMMPS's `gjf vhalf` does (exact kinetic temperature for harmonic forces).

use super::lammps::VelocityVerlet;
use super::{normal_pair, Integrator, Nodes};
use crate::noise::{IsSilent, Noise};
use crate::parallel::Threads;
use crate::units::MASS;

/// GJF for friction gamma = m / damp and thermal energy kT.
#[derive(Clone, Debug, PartialEq)]
pub struct Gjf {
    dt: f64,
    a: f64,
    b: f64,
    /// Standard deviation of beta, sqrt(2 gamma kT dt) (momentum).
    beta: f64,
    /// Half-step velocities of the last step (the reported ones).
    ux: Vec<f64>,
    uy: Vec<f64>,
}

impl Gjf {
    /// For timestep `dt`, damping time `damp` (tau) and thermal energy `kt`.
    pub fn new(dt: f64, damp: f64, kt: f64) -> Self {
        let gamma = MASS / damp;
        let g = gamma * dt / (2.0 * MASS);
        Gjf { dt, a: (1.0 - g) / (1.0 + g), b: 1.0 / (1.0 + g), beta: (2.0 * gamma * kt * dt).sqrt(), ux: Vec::new(), uy: Vec::new() }
    }
}

impl Integrator for Gjf {
    fn first_half<N: Noise + IsSilent>(&mut self, nodes: &mut Nodes, noise: &mut N, _threads: &Threads) {
        let (dt, a, b) = (self.dt, self.a, self.b);
        let h = 0.5 * dt / MASS;
        if !N::SILENT {
            noise.begin_call();
        }
        let Nodes { x, y, vx, vy, fx, fy } = nodes;
        self.ux.resize(x.len(), 0.0);
        self.uy.resize(x.len(), 0.0);
        let root_b = b.sqrt();
        for k in 0..x.len() {
            let (zx, zy) = normal_pair(noise, k);
            let (bx, by) = (self.beta * zx, self.beta * zy);
            let (drift_x, drift_y) = (vx[k] + h * fx[k] + bx / (2.0 * MASS), vy[k] + h * fy[k] + by / (2.0 * MASS));
            x[k] += b * dt * drift_x;
            y[k] += b * dt * drift_y;
            self.ux[k] = root_b * drift_x;
            self.uy[k] = root_b * drift_y;
            vx[k] = a * vx[k] + h * a * fx[k] + b / MASS * bx;
            vy[k] = a * vy[k] + h * a * fy[k] + b / MASS * by;
        }
    }

    fn post_force<N: Noise + IsSilent>(&mut self, _nodes: &mut Nodes, _noise: &mut N, _threads: &Threads) {}

    fn reported_velocities(&self) -> Option<(&[f64], &[f64])> {
        // Before the first step there is no half-step velocity yet: report the full-step one.
        (!self.ux.is_empty()).then_some((&self.ux[..], &self.uy[..]))
    }

    fn second_half(&mut self, nodes: &mut Nodes, threads: &Threads) {
        // The closing half kick is velocity Verlet's.
        VelocityVerlet::new(self.dt).second_half(nodes, threads);
    }
}
