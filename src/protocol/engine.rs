//! The simulation engine: the state of one run and LAMMPS's timestep as a fixed sequence of
//! phases (initial_integrate, post_integrate, neighbour decision, forces, post_force,
//! final_integrate, end_of_step).

use super::breaking::{Breaker, BrokenBond};
use super::deform::Deform;
use super::rebuild::Rebuild;
use crate::cell::Cell;
use crate::cell::Remap;
use crate::forces::gather::GatherForces;
use crate::forces::lattice::LatticeForces;
use crate::forces::{self, BondList, Spring, SpringTally};
use crate::integrate::lammps::{LammpsScheme, Langevin, VelocityVerlet};
use crate::integrate::{remap_positions, FinishRows, Integrator, KineticSums, Nodes};
use crate::network::Network;
use crate::noise::{IsSilent, Noise};
use crate::parallel::Shared;

/// Everything that evolves during a run; `I` is the integrator (LAMMPS's scheme by default).
pub struct Engine<N: Noise + IsSilent, I: Integrator = LammpsScheme> {
    /// Node positions, velocities, forces.
    pub nodes: Nodes,
    /// Intact bonds in bond-list order.
    pub bonds: BondList,
    /// The current box.
    pub cell: Cell,
    /// The spring of each bond kind ([`BondList::kind`]); one entry when every bond is alike.
    springs: Vec<Spring>,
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
    /// Node mass m (mass units), for the kinetic temperature and stress; the integrator holds
    /// its own copy.
    pub mass: f64,
    /// The spring kernel (tallying steps of the gather kernel sum in bond order; the lattice
    /// kernel tallies in its row pass).
    pub kernel: Kernel,
    /// Threads for the fast kernels and the per-node loops.
    pub threads: crate::parallel::Threads,
    /// With the lattice kernel and an integrator that allows it, run the thermostat and the
    /// second half kick on each row inside the force pass (the same arithmetic as separate
    /// passes; false only to test that).
    pub fuse: bool,
    /// Leave each step's remap (fix deform's, at end_of_step) to the next step's first half,
    /// which folds it into its own pass over the nodes where the integrator can
    /// ([`Integrator::folds_remap`]): the same arithmetic, one pass fewer. Between steps the
    /// positions are then those before the remap, the box the one after, until
    /// [`Engine::settle`]: for a driver that settles before it reads positions.
    pub defer_remap: bool,
    /// The remap left to the next step.
    pending_remap: Option<Remap>,
}

/// Which kind of kernel a run uses (what a checkpoint records).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KernelKind {
    /// [`Kernel::BondOrder`].
    BondOrder,
    /// [`Kernel::Gather`].
    Gather,
    /// [`Kernel::Lattice`].
    Lattice,
}

/// Which spring kernel a run uses.
#[derive(Clone, Debug)]
pub enum Kernel {
    /// LAMMPS's sums in bond-list order: the exact mirror (serial).
    BondOrder,
    /// Per-bond forces, then per-node sums in a fixed order: any network, any thread count.
    Gather(GatherForces),
    /// Row by row over the triangular lattice's slots: networks in the lattice's node order.
    Lattice(LatticeForces),
}

impl<N: Noise + IsSilent> Engine<N, LammpsScheme> {
    /// An engine at rest on `network` with LAMMPS's scheme.
    pub fn new(
        network: &Network,
        spring: Spring,
        verlet: VelocityVerlet,
        langevin: Langevin,
        noise: N,
    ) -> Self {
        Engine::with_integrator(network, spring, LammpsScheme { verlet, langevin }, noise)
    }
}

impl<N: Noise + IsSilent, I: Integrator> Engine<N, I> {
    /// An engine at rest on `network` with any integrator.
    pub fn with_integrator(network: &Network, spring: Spring, integrator: I, noise: N) -> Self {
        let nodes = Nodes::new(
            network.x.clone(),
            network.y.clone(),
            network.vx.clone(),
            network.vy.clone(),
        );
        Self::from_parts(
            network.cell.clone(),
            nodes,
            BondList::from_bonds(&network.bonds),
            spring,
            integrator,
            noise,
        )
    }

    /// An engine that takes over the network's columns (no copy), and the network's atom tags.
    pub fn from_network(
        network: Network,
        spring: Spring,
        integrator: I,
        noise: N,
    ) -> (Self, Vec<u64>) {
        let Network {
            cell,
            x,
            y,
            vx,
            vy,
            tags,
            bonds,
            ..
        } = network;
        let bonds = BondList::from_bonds(&bonds);
        (
            Self::from_parts(
                cell,
                Nodes::new(x, y, vx, vy),
                bonds,
                spring,
                integrator,
                noise,
            ),
            tags,
        )
    }

    fn from_parts(
        cell: Cell,
        nodes: Nodes,
        bonds: BondList,
        spring: Spring,
        integrator: I,
        noise: N,
    ) -> Self {
        let n = nodes.len();
        Engine {
            nodes,
            bonds,
            cell,
            springs: vec![spring],
            integrator,
            noise,
            breaker: None,
            rebuild: Rebuild::lammps_defaults(n),
            step: 0,
            broken_now: Vec::new(),
            tally: SpringTally::default(),
            stress_unit: 2.0 * spring.k,
            mass: crate::units::MASS,
            kernel: Kernel::BondOrder,
            threads: crate::parallel::Threads::new(1),
            fuse: true,
            defer_remap: false,
            pending_remap: None,
        }
    }

    /// Gives the bonds several springs: bond b gets `springs[bonds.kind[b]]` (the bond list's
    /// kinds must index the table). One spring makes every bond alike again.
    ///
    /// # Panics
    /// If `springs` is empty or a bond's kind is beyond it.
    pub fn set_springs(&mut self, springs: Vec<Spring>) {
        assert!(
            !springs.is_empty()
                && self
                    .bonds
                    .kind
                    .iter()
                    .all(|&k| (k as usize) < springs.len()),
            "every bond kind needs a spring"
        );
        self.springs = springs;
        if self.springs.len() > 1 && matches!(self.kernel, Kernel::Lattice(_)) {
            self.kernel = Kernel::Gather(GatherForces::new(self.nodes.len(), &self.bonds));
        }
    }

    /// The springs by bond kind.
    pub fn springs(&self) -> &[Spring] {
        &self.springs
    }

    /// Switches to the fastest kernel for this network on `threads` threads: the lattice
    /// kernel when the network is the triangular lattice in its node order and its bonds are
    /// alike, else the gather kernel (results independent of the count; not LAMMPS's summation
    /// order, so not for the exact mirror).
    pub fn use_fast_kernel(&mut self, threads: usize) {
        let threads = Self::useful_threads(threads, self.nodes.len());
        let lattice = match self.springs.len() {
            1 => LatticeForces::new(self.nodes.len(), &self.bonds),
            _ => None,
        };
        self.kernel = match lattice {
            Some(lattice) => Kernel::Lattice(lattice),
            None => Kernel::Gather(GatherForces::new(self.nodes.len(), &self.bonds)),
        };
        self.threads = crate::parallel::Threads::new(threads);
    }

    /// Switches to the gather kernel on `threads` threads, whatever the network.
    pub fn use_gather_kernel(&mut self, threads: usize) {
        self.kernel = Kernel::Gather(GatherForces::new(self.nodes.len(), &self.bonds));
        self.threads =
            crate::parallel::Threads::new(Self::useful_threads(threads, self.nodes.len()));
    }

    /// Helper threads only where a loop will split (a spinning helper with nothing to do
    /// costs the caller).
    fn useful_threads(threads: usize, nodes: usize) -> usize {
        threads.min(nodes / crate::parallel::MIN_RANGE).max(1)
    }

    /// The kind of kernel in use.
    pub fn kernel_kind(&self) -> KernelKind {
        match self.kernel {
            Kernel::BondOrder => KernelKind::BondOrder,
            Kernel::Gather(_) => KernelKind::Gather,
            Kernel::Lattice(_) => KernelKind::Lattice,
        }
    }

    /// Keeps the kernel a run started with (a resumed run): the gather kernel where the
    /// lattice kernel would now be taken but was not at the start.
    pub fn keep_kernel(&mut self, kind: KernelKind) {
        if kind == KernelKind::Gather && self.kernel_kind() == KernelKind::Lattice {
            self.kernel = Kernel::Gather(GatherForces::new(self.nodes.len(), &self.bonds));
        }
    }

    /// Brings the kernel's index up to date with the bond list (after breaks, or bonds
    /// replaced wholesale by a restored checkpoint).
    fn reindex(&mut self) {
        let lattice_holds = match &mut self.kernel {
            Kernel::Gather(g) if !g.matches(&self.bonds) => {
                g.reindex(&self.bonds);
                true
            }
            Kernel::Lattice(l) if !l.matches(&self.bonds) => l.reindex(&self.bonds),
            _ => true,
        };
        if !lattice_holds {
            // Bonds that are not lattice bonds (cannot come from breaking).
            self.kernel = Kernel::Gather(GatherForces::new(self.nodes.len(), &self.bonds));
        }
    }

    fn spring_forces(&mut self, tally: bool) {
        self.reindex();
        let Nodes { x, y, fx, fy, .. } = &mut self.nodes;
        let height = self.integrator.height();
        let (cell, bonds) = (&self.cell, &self.bonds);
        let t = match (&mut self.kernel, tally, self.springs.as_slice()) {
            // The lattice kernel tallies in its row pass (it never runs with LAMMPS's z).
            (Kernel::Lattice(l), _, &[spring]) if height.is_none() => l.forces(
                spring,
                cell,
                x,
                y,
                fx,
                fy,
                &self.threads,
                tally,
                &|_, _, _, _| {},
            ),
            (Kernel::Gather(g), false, springs) => {
                g.forces(springs, cell, x, y, fx, fy, &self.threads);
                SpringTally::default()
            }
            (_, true, [spring]) => {
                forces::springs_with_height::<true, _>(spring, cell, x, y, height, bonds, fx, fy)
            }
            (_, false, [spring]) => {
                forces::springs_with_height::<false, _>(spring, cell, x, y, height, bonds, fx, fy)
            }
            (_, true, springs) => {
                forces::springs_with_height::<true, _>(springs, cell, x, y, height, bonds, fx, fy)
            }
            (_, false, springs) => {
                forces::springs_with_height::<false, _>(springs, cell, x, y, height, bonds, fx, fy)
            }
        };
        if tally {
            self.tally = t;
        }
    }

    /// Spring forces (with the tally if asked), post_force and final_integrate in one pass:
    /// each row's thermostat and second half kick right after its forces. Only for the lattice
    /// kernel and a blockwise integrator.
    fn fused_forces_and_finish(&mut self, tally: bool) {
        if !N::SILENT {
            self.noise.begin_call();
        }
        let counter = self.noise.as_counter();
        let Nodes {
            x,
            y,
            vx,
            vy,
            fx,
            fy,
        } = &mut self.nodes;
        let (vx, vy) = (Shared::new(vx), Shared::new(vy));
        let rows = self.integrator.rows_reporting(tally);
        let finish = |lo: usize, hi: usize, fx: &mut [f64], fy: &mut [f64]| {
            // SAFETY: the kernel hands out each row once, rows are disjoint.
            let v = unsafe { [vx.slice(lo, hi), vy.slice(lo, hi)] };
            rows.finish_block(counter, lo, v, [fx, fy]);
        };
        let t = match &mut self.kernel {
            Kernel::Lattice(l) => l.forces(
                self.springs[0],
                &self.cell,
                x,
                y,
                fx,
                fy,
                &self.threads,
                tally,
                &finish,
            ),
            _ => unreachable!("fused only with the lattice kernel"),
        };
        if tally {
            self.tally = t;
        }
    }

    /// The setup at the start of every LAMMPS `run`: wrap and build, spring forces with the
    /// virial, then the thermostat's force (which draws one set of random numbers).
    pub fn setup(&mut self) {
        self.settle();
        self.rebuild
            .build(&self.cell, &mut self.nodes, &self.threads);
        self.spring_forces(true);
        self.integrator
            .setup(&mut self.nodes, &mut self.noise, &self.threads);
    }

    /// One timestep. `tally` asks for energy and virial of this step's forces (output steps).
    pub fn step(&mut self, deform: Option<&Deform>, tally: bool) {
        self.step += 1;
        let watch = self.rebuild.upcoming_check(&self.cell);
        // initial_integrate (fix nve), with the rebuild's distance check in the same pass if the
        // integrator can
        let seen = self.integrator.first_half_watching(
            &mut self.nodes,
            &mut self.noise,
            &self.threads,
            watch.as_ref(),
            self.pending_remap.take().as_ref(),
        );
        self.broken_now.clear();
        if let Some(breaker) = self.breaker.as_mut().filter(|b| b.is_check_step(self.step)) {
            // post_integrate (fix bond/break)
            let z = self.integrator.height().map(|h| &*h.z);
            let (cell, x, y) = (&self.cell, &self.nodes.x, &self.nodes.y);
            // The lattice kernel narrows the check to the bonds its slots find stretched.
            let maybe = match &mut self.kernel {
                Kernel::Lattice(l) if z.is_none() && !breaker.is_by_kind() => l.stretched_bonds(
                    cell,
                    x,
                    y,
                    &self.bonds,
                    breaker.max_length_sq,
                    &self.threads,
                ),
                _ => None,
            };
            match maybe {
                Some(maybe) => {
                    let (bonds, broken) = (&mut self.bonds, &mut self.broken_now);
                    breaker.check_listed(cell, x, y, maybe, bonds, broken, &self.threads)
                }
                None => {
                    let (bonds, broken) = (&mut self.bonds, &mut self.broken_now);
                    breaker.check_with_height(cell, x, y, z, bonds, broken, &self.threads)
                }
            };
            if let Kernel::Lattice(l) = &mut self.kernel {
                // A bond it cannot place leaves the count short: reindex() below starts over.
                l.remove(self.broken_now.iter().map(|b| (b.i, b.j)));
            }
        }
        if self.rebuild.decide(
            !self.broken_now.is_empty(),
            &self.cell,
            &self.nodes,
            &self.threads,
            seen,
        ) {
            self.rebuild
                .build(&self.cell, &mut self.nodes, &self.threads);
        }
        self.reindex();
        let fused = self.fuse
            && matches!(self.kernel, Kernel::Lattice(_))
            && self.integrator.blockwise(&self.noise);
        if fused {
            self.fused_forces_and_finish(tally); // force, post_force and final_integrate, row by row
        } else {
            self.spring_forces(tally); // force (bond_style harmonic)
            self.integrator
                .post_force(&mut self.nodes, &mut self.noise, &self.threads); // post_force (fix langevin)
            self.integrator.second_half(&mut self.nodes, &self.threads); // final_integrate (fix nve)
        }
        if let Some(deform) = deform {
            let remap = deform.advance(self.step, &mut self.cell); // end_of_step (fix deform)
            if self.defer_remap && self.integrator.folds_remap() {
                self.pending_remap = Some(remap);
            } else {
                remap_positions(&remap, &mut self.nodes, &self.threads);
                if let Some(mut height) = self.integrator.height() {
                    height.remap(); // fix deform remaps z too
                }
            }
        }
    }

    /// Carries the positions by the remap a step left pending ([`Engine::defer_remap`]), so
    /// that they are the step's; nothing if none is.
    pub fn settle(&mut self) {
        if let Some(remap) = self.pending_remap.take() {
            remap_positions(&remap, &mut self.nodes, &self.threads);
        }
    }

    /// Whether this step's breaks provably left percolation as it was (lattice kernel only:
    /// [`LatticeForces::breaks_keep_percolation`]).
    pub fn breaks_keep_percolation(&mut self) -> bool {
        self.settle();
        match &self.kernel {
            Kernel::Lattice(l) => {
                let pairs: Vec<(usize, usize)> = self
                    .broken_now
                    .iter()
                    .map(|b| (b.i as usize, b.j as usize))
                    .collect();
                let (x, y) = (&self.nodes.x, &self.nodes.y);
                l.breaks_keep_percolation(&pairs, &self.cell, x, y, &self.threads)
            }
            _ => false,
        }
    }

    /// The velocities that temperature and stress report: the integrator's own, or its
    /// reporting velocities (GJF's half-step ones, which the fused pass writes on tallying steps
    /// only: read them after a tallying step or a setup).
    pub fn reported_velocities(&self) -> (&[f64], &[f64]) {
        self.integrator
            .reported_velocities()
            .unwrap_or((&self.nodes.vx, &self.nodes.vy))
    }

    /// Kinetic temperature (energy units) of the reported velocities.
    pub fn temperature(&self) -> f64 {
        self.temperature_from(&self.kinetic_sums())
    }

    /// The tensile stress -P_yy / mu of the last tallied step, with the kinetic part, and its
    /// virial-only part (both dimensionless, positive under tension). P_yy = (sum m vy^2 +
    /// sum r_y f_y) / (Lx Ly), evaluated as LAMMPS does: the virial of this step's forces, the
    /// velocities after the step, the area after the step's deformation.
    pub fn stress(&self) -> (f64, f64) {
        self.stress_from(&self.kinetic_sums())
    }

    /// [`Engine::stress`] and [`Engine::temperature`] from one pass over the velocities (the
    /// same numbers as the two calls).
    pub fn stress_and_temperature(&self) -> ((f64, f64), f64) {
        let sums = self.kinetic_sums();
        (self.stress_from(&sums), self.temperature_from(&sums))
    }

    fn kinetic_sums(&self) -> KineticSums {
        let (vx, vy) = self.reported_velocities();
        KineticSums::of(vx, vy, self.mass)
    }

    fn temperature_from(&self, sums: &KineticSums) -> f64 {
        let z_part = self.integrator.reported_z_kinetic();
        let dof = 2.0 * sums.nodes as f64 - 2.0;
        sums.temperature() + if dof > 0.0 { z_part / dof } else { 0.0 }
    }

    fn stress_from(&self, sums: &KineticSums) -> (f64, f64) {
        (
            self.tensile(sums.yy + self.tally.virial_yy),
            self.tensile(self.tally.virial_yy),
        )
    }

    /// [`Engine::stress`] with the kinetic part of `nodes` only: the other nodes are bond-free
    /// bystanders that belong to no network (the whole-lattice layout of the modulus
    /// protocol), so neither their motion nor their count enters P_yy.
    pub fn stress_of(&self, nodes: &[usize]) -> f64 {
        let (_, vy) = self.reported_velocities();
        let m = self.mass;
        let kyy = nodes.iter().fold(0.0, |s, &k| s + m * vy[k] * vy[k]);
        self.tensile(kyy + self.tally.virial_yy)
    }

    /// -P_yy / mu of P_yy Lx Ly = `pyy_area` (energy).
    fn tensile(&self, pyy_area: f64) -> f64 {
        let inv_area = 1.0 / (self.cell.len[0] * self.cell.len[1]);
        -(pyy_area * inv_area) / self.stress_unit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::CounterNoise;

    /// A stretched, breaking run of `integrator` on the lattice kernel: the final nodes, bonds,
    /// the number broken and the reported velocities.
    fn run<I: Integrator>(
        integrator: I,
        fuse: bool,
        threads: usize,
    ) -> (Nodes, BondList, usize, Vec<f64>) {
        run_deferring(integrator, fuse, threads, false)
    }

    /// [`run`], with the remap left to the next step (`defer`) and the positions settled at
    /// every tallying step and at the end.
    fn run_deferring<I: Integrator>(
        integrator: I,
        fuse: bool,
        threads: usize,
        defer: bool,
    ) -> (Nodes, BondList, usize, Vec<f64>) {
        let net = Network::triangular(128, 0.7, 3).unwrap();
        let spring = Spring {
            k: 500.0,
            rest_length: 1.0,
        };
        let mut e = Engine::with_integrator(&net, spring, integrator, CounterNoise::new(7));
        e.breaker = Some(Breaker::new(1, 1.01));
        e.use_fast_kernel(threads);
        e.fuse = fuse;
        e.defer_remap = defer;
        assert!(matches!(e.kernel, Kernel::Lattice(_)));
        e.setup();
        let deform = Deform::new(&e.cell, 0.02, 0.001, 1000);
        let mut broken = 0;
        for n in 1..=1000 {
            e.step(Some(&deform), n % 100 == 0);
            broken += e.broken_now.len();
            if n % 100 == 0 {
                e.settle();
            }
        }
        e.settle();
        let (ux, uy) = e.reported_velocities();
        let reported = ux.iter().chain(uy).copied().collect();
        (e.nodes, e.bonds, broken, reported)
    }

    fn lammps_scheme() -> LammpsScheme {
        LammpsScheme {
            verlet: VelocityVerlet::new(0.001),
            langevin: Langevin::new(0.1, 0.1, 0.001),
        }
    }

    #[test]
    fn rows_finished_inside_the_force_pass_give_the_bits_of_separate_passes_on_any_thread_count() {
        let fused = run(lammps_scheme(), true, 1);
        assert!(
            fused.2 > 100,
            "the run should break bonds, broke {}",
            fused.2
        );
        assert!(
            fused == run(lammps_scheme(), false, 1),
            "fusing changed the trajectory"
        );
        assert!(
            fused == run(lammps_scheme(), true, 2),
            "two threads changed the trajectory"
        );
    }

    #[test]
    fn gjf_rows_finished_inside_the_force_pass_give_the_bits_of_separate_passes_on_any_thread_count(
    ) {
        let gjf = || crate::integrate::gjf::Gjf::new(0.001, 0.1, 0.1);
        let fused = run(gjf(), true, 1);
        assert!(
            fused.2 > 100,
            "the run should break bonds, broke {}",
            fused.2
        );
        assert!(
            fused == run(gjf(), false, 1),
            "fusing changed the GJF trajectory"
        );
        assert!(
            fused == run(gjf(), true, 2),
            "two threads changed the GJF trajectory"
        );
    }

    #[test]
    fn a_remap_left_to_the_next_first_half_gives_the_bits_of_its_own_pass() {
        let gjf = || crate::integrate::gjf::Gjf::new(0.001, 0.1, 0.1);
        let plain = run(gjf(), true, 1);
        for threads in [1, 2] {
            assert!(
                plain == run_deferring(gjf(), true, threads, true),
                "GJF on {threads} threads: the folded remap changed the trajectory"
            );
        }
        let plain = run(lammps_scheme(), true, 1);
        assert!(
            plain == run_deferring(lammps_scheme(), false, 2, true),
            "LAMMPS's scheme: the folded remap changed the trajectory"
        );
        // Nothing left pending by a settled engine, and positions differ while one is.
        let net = Network::triangular(16, 0.8, 1).unwrap();
        let spring = Spring {
            k: 500.0,
            rest_length: 1.0,
        };
        let mut e = Engine::with_integrator(&net, spring, gjf(), CounterNoise::new(7));
        e.defer_remap = true;
        e.setup();
        let deform = Deform::new(&e.cell, 0.02, 0.001, 10);
        e.step(Some(&deform), false);
        let before = e.nodes.y.clone();
        e.settle();
        assert_ne!(
            before, e.nodes.y,
            "the settle should carry y into the new box"
        );
        let settled = e.nodes.y.clone();
        e.settle();
        assert_eq!(settled, e.nodes.y, "a second settle has nothing to do");
    }

    #[test]
    fn the_stress_of_some_nodes_leaves_out_only_the_others_kinetic_part() {
        let net = Network::triangular(8, 0.8, 1).unwrap();
        let mut e = Engine::with_integrator(
            &net,
            Spring {
                k: 500.0,
                rest_length: 1.0,
            },
            lammps_scheme(),
            CounterNoise::new(3),
        );
        e.stress_unit = 1000.0;
        e.setup();
        for n in 1..=20 {
            e.step(None, n == 20);
        }
        let all: Vec<usize> = (0..e.nodes.len()).collect();
        assert_eq!(
            e.stress_of(&all),
            e.stress().0,
            "all nodes: the same number, bit for bit"
        );
        let (_, vy) = e.reported_velocities();
        let area = e.cell.len[0] * e.cell.len[1];
        let without_first = e.stress_of(&all[1..]);
        let expected = e.stress().0 + crate::units::MASS * vy[0] * vy[0] / area / 1000.0;
        assert!(
            (without_first - expected).abs() < 1e-15 * expected.abs().max(1e-12),
            "{without_first} against {expected}"
        );
    }
}
