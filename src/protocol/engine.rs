//! The simulation engine: the state of one run and LAMMPS's timestep as a fixed sequence of
//! phases (initial_integrate, post_integrate, neighbour decision, forces, post_force,
//! final_integrate, end_of_step).

use super::breaking::{Breaker, BrokenBond};
use super::deform::Deform;
use super::rebuild::Rebuild;
use crate::cell::Cell;
use crate::forces::{self, BondList, Spring, SpringTally};
use crate::integrate::lammps::{Langevin, LammpsScheme, VelocityVerlet};
use crate::integrate::{Integrator, Nodes};
use crate::network::Network;
use crate::noise::{IsSilent, Noise};

/// Everything that evolves during a run; `I` is the integrator (LAMMPS's scheme by default).
pub struct Engine<N: Noise + IsSilent, I: Integrator = LammpsScheme> {
    /// Node positions, velocities, forces.
    pub nodes: Nodes,
    /// Intact bonds in bond-list order.
    pub bonds: BondList,
    /// The current box.
    pub cell: Cell,
    /// Spring parameters.
    pub spring: Spring,
    /// The integrator (for LAMMPS's scheme: `fix nve` and `fix langevin`).
    pub integrator: I,
    /// Random numbers for the Langevin force.
    pub noise: N,
    /// Rupture rule, if bonds can break in this phase.
    pub breaker: Option<Breaker>,
    /// LAMMPS's rebuild schedule (positions are wrapped at rebuilds).
    pub rebuild: Rebuild,
    /// Step counter of the current run (LAMMPS's `ntimestep`; reset to 0 at the deformation).
    pub step: u64,
    /// Bonds broken in the last step.
    pub broken_now: Vec<BrokenBond>,
    /// Spring tally of the last step that asked for one.
    pub tally: SpringTally,
    /// The mu that stresses are divided by (the scene's; the springs may differ in validation runs).
    pub stress_unit: f64,
    /// The thread-count-independent gather kernel, or `None` for LAMMPS's bond-order sums
    /// (the exact mirror). Tallying steps always use the bond-order kernel.
    pub gather: Option<forces::gather::GatherForces>,
    /// Threads for the gather kernel and the per-node loops.
    pub threads: crate::parallel::Threads,
}

impl<N: Noise + IsSilent> Engine<N, LammpsScheme> {
    /// An engine at rest on `network` with LAMMPS's scheme.
    pub fn new(network: &Network, spring: Spring, verlet: VelocityVerlet, langevin: Langevin, noise: N) -> Self {
        Engine::with_integrator(network, spring, LammpsScheme { verlet, langevin }, noise)
    }
}

impl<N: Noise + IsSilent, I: Integrator> Engine<N, I> {
    /// An engine at rest on `network` with any integrator.
    pub fn with_integrator(network: &Network, spring: Spring, integrator: I, noise: N) -> Self {
        let n = network.n_nodes();
        Engine {
            nodes: Nodes::new(
                network.x.clone(),
                network.y.clone(),
                network.vx.clone(),
                network.vy.clone(),
            ),
            bonds: BondList::from_bonds(&network.bonds),
            cell: network.cell.clone(),
            spring,
            integrator,
            noise,
            breaker: None,
            rebuild: Rebuild::lammps_defaults(n),
            step: 0,
            broken_now: Vec::new(),
            tally: SpringTally::default(),
            stress_unit: 2.0 * spring.k,
            gather: None,
            threads: crate::parallel::Threads::new(1),
        }
    }

    /// Switches to the gather kernel on `threads` threads (results independent of the count;
    /// not LAMMPS's summation order, so not for the exact mirror).
    pub fn use_gather_kernel(&mut self, threads: usize) {
        self.gather = Some(forces::gather::GatherForces::new(self.nodes.len(), &self.bonds));
        self.threads = crate::parallel::Threads::new(threads);
    }

    fn spring_forces(&mut self, tally: bool) {
        let Nodes { x, y, fx, fy, .. } = &mut self.nodes;
        match (&mut self.gather, tally) {
            (Some(g), false) => {
                if !g.matches(&self.bonds) {
                    g.reindex(&self.bonds); // bonds were replaced wholesale (a restored checkpoint)
                }
                g.forces(self.spring, &self.cell, x, y, &self.bonds, fx, fy, &self.threads)
            }
            (_, true) => self.tally = forces::springs::<true>(self.spring, &self.cell, x, y, &self.bonds, fx, fy),
            (None, false) => {
                forces::springs::<false>(self.spring, &self.cell, x, y, &self.bonds, fx, fy);
            }
        }
    }

    /// The setup at the start of every LAMMPS `run`: wrap and build, spring forces with the
    /// virial, then the thermostat's force (which draws one set of random numbers).
    pub fn setup(&mut self) {
        self.rebuild.build(&self.cell, &mut self.nodes);
        self.spring_forces(true);
        self.integrator.post_force(&mut self.nodes, &mut self.noise, &self.threads);
    }

    /// One timestep. `tally` asks for energy and virial of this step's forces (output steps).
    pub fn step(&mut self, deform: Option<&Deform>, tally: bool) {
        self.step += 1;
        self.integrator.first_half(&mut self.nodes, &mut self.noise, &self.threads); // initial_integrate (fix nve)
        self.broken_now.clear();
        if let Some(breaker) = self.breaker.as_mut().filter(|b| b.is_check_step(self.step)) {
            // post_integrate (fix bond/break)
            breaker.check(
                &self.cell,
                &self.nodes.x,
                &self.nodes.y,
                &mut self.bonds,
                &mut self.broken_now,
            );
            if let Some(g) = self.gather.as_mut().filter(|_| !self.broken_now.is_empty()) {
                g.reindex(&self.bonds);
            }
        }
        if self
            .rebuild
            .decide(!self.broken_now.is_empty(), &self.cell, &self.nodes)
        {
            self.rebuild.build(&self.cell, &mut self.nodes);
        }
        self.spring_forces(tally); // force (bond_style harmonic)
        self.integrator.post_force(&mut self.nodes, &mut self.noise, &self.threads); // post_force (fix langevin)
        self.integrator.second_half(&mut self.nodes, &self.threads); // final_integrate (fix nve)
        if let Some(deform) = deform {
            deform.apply_on(self.step, &mut self.cell, &mut self.nodes, &self.threads); // end_of_step (fix deform)
        }
    }

    /// The velocities that temperature and stress report: the integrator's own, or its
    /// reporting velocities (GJF's half-step ones).
    pub fn reported_velocities(&self) -> (&[f64], &[f64]) {
        self.integrator.reported_velocities().unwrap_or((&self.nodes.vx, &self.nodes.vy))
    }

    /// Kinetic temperature (energy units) of the reported velocities.
    pub fn temperature(&self) -> f64 {
        let (vx, vy) = self.reported_velocities();
        crate::integrate::temperature_of(vx, vy)
    }

    /// The tensile stress -P_yy / mu of the last tallied step, with the kinetic part, and its
    /// virial-only part (both dimensionless, positive under tension). P_yy = (sum m vy^2 +
    /// sum r_y f_y) / (Lx Ly), evaluated as LAMMPS does: the virial of this step's forces, the
    /// velocities after the step, the area after the step's deformation.
    pub fn stress(&self) -> (f64, f64) {
        let (vx, vy) = self.reported_velocities();
        let (_, kyy) = crate::integrate::kinetic_tensor_of(vx, vy);
        let inv_area = 1.0 / (self.cell.len[0] * self.cell.len[1]);
        let mu = self.stress_unit;
        let pyy = (kyy + self.tally.virial_yy) * inv_area;
        let pyy_virial = self.tally.virial_yy * inv_area;
        (-pyy / mu, -pyy_virial / mu)
    }
}
