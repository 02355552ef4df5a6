//! [`RunConfig`], a validated scene: what the solver and the deck writer run. Its checks for a
//! config read back from a file the tool wrote, its move to another timestep with every time
//! kept in tau, and the noise seed derived from the network seed.

use super::error::{bad, SceneError};
use super::intervals::{check_whole_steps, deformation_steps, steps_of, BREAK, THERMO};
use super::memory::{available_memory, check_lattice_fits};
use super::schemes::Scheme;
use serde::{Deserialize, Serialize};

/// Which random numbers drive the Langevin force.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NoiseKind {
    /// Counter-based generator, two uniforms per node per step, thread-count independent.
    Fast,
    /// LAMMPS's RanMars in `fix langevin`'s order: reproduces a serial LAMMPS trajectory.
    Lammps,
}

/// Where each bond's rest length r0 comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum RestLength {
    /// Its bond type's: the data file's `Bond Coeffs` r0, else l0 = 1.
    #[default]
    Coeffs,
    /// Its own length in the network as given (a data file's geometry): a network at rest as
    /// built, the way a disordered network from a packing is.
    Initial,
}

/// Which protocol drives the box and the bonds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ProtocolKind {
    /// Langevin dynamics: equilibrate, then extend at the strain rate (the paper's protocol).
    #[default]
    Dynamics,
    /// Athermal quasi-static: strain steps, each followed by a FIRE minimisation and the
    /// rupture rule ([`crate::protocol::aqs`]). T* = 0 only.
    Aqs,
}

/// The settings of the athermal quasi-static protocol.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quasistatic {
    /// Strain added per step, (Ly - Ly0) / Ly0 (scene key `aqs_strain_step`).
    pub strain_step: f64,
    /// FIRE stops when no node feels a force above this (energy / length; scene key
    /// `fire_force_tolerance`).
    pub force_tolerance: f64,
}

impl Quasistatic {
    /// Default strain step *(ours)*: 0.1 % strain, the strain resolution of a 1 tau trace at
    /// the paper's strain rate 0.001.
    pub const STRAIN_STEP: f64 = 1e-3;
    /// Default force tolerance *(ours)*, energy / length: 1e-7 of mu l0 at mu = 1000, so a
    /// residual displacement of about 1e-7 l0 on a bond.
    pub const FORCE_TOLERANCE: f64 = 1e-4;

    /// Strain steps to reach `max_strain` (the last one may pass it by less than a step).
    pub fn steps(&self, max_strain: f64) -> u64 {
        (max_strain / self.strain_step - 1e-9).ceil().max(0.0) as u64
    }
}

/// The noise seed used when none is given: a hash of the network seed into RanMars's range.
pub fn derived_noise_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    z % 900_000_000 + 1
}

/// A validated scene: what the solver and the deck writer run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Nodes per side L.
    pub size: usize,
    /// Bond probability p.
    pub p: f64,
    /// Reduced temperature T* = kT / (mu l0^2).
    pub tstar: f64,
    /// Rupture stretch lambda (length); `None` when unbreakable.
    pub break_stretch: Option<f64>,
    /// Engineering strain rate (1 / tau).
    pub strain_rate: f64,
    /// Final strain (Ly - Ly0) / Ly0.
    pub max_strain: f64,
    /// Equilibration steps before the deformation.
    pub equilibrate_steps: u64,
    /// Steps of the deformation run (max strain / (rate dt)).
    pub deform_steps: u64,
    /// Timestep (tau).
    pub dt: f64,
    /// Langevin damping time (tau); friction gamma = m / damp.
    pub damp: f64,
    /// Spring constant mu (energy / length^2): the unit of the stress (-P_yy / mu) and of T*.
    pub mu: f64,
    /// LAMMPS's harmonic coefficient K of the scene's spring (E = K (r - r0)^2, energy /
    /// length^2) when it is not mu / 2; `None`: K = mu / 2, the force constant mu.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bond_coeff: Option<f64>,
    /// Break checks every N steps (derived from `break_interval` and dt, or given explicitly).
    pub break_every: u64,
    /// Trace rows every N steps (derived from `thermo_interval` and dt, or given explicitly).
    pub thermo: u64,
    /// Time between rupture checks (tau), `break_every` x dt. 0 in files written before
    /// springnet recorded it (read it as break_every x dt).
    #[serde(default)]
    pub break_interval: f64,
    /// Time between trace rows (tau), `thermo` x dt. 0 in files written before springnet
    /// recorded it.
    #[serde(default)]
    pub thermo_interval: f64,
    /// Network seed.
    pub seed: u64,
    /// Thermal-noise seed (also the LAMMPS `fix langevin` seed).
    pub noise_seed: u64,
    /// Noise generator.
    pub noise: NoiseKind,
    /// Stop once the network no longer percolates in y.
    pub until_failure: bool,
    /// Rupture checks during the equilibration too (false: from the deformation's first step
    /// on). Bonds broken then are in broken.csv at steps -equilibrate_steps..=0 and strain 0,
    /// and in the trace's cumulative broken count from its first row.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub break_during_equilibration: bool,
    /// The athermal quasi-static protocol's settings (`protocol = "aqs"`); `None`: Langevin
    /// dynamics, the paper's protocol.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aqs: Option<Quasistatic>,
    /// Worker threads for one run.
    pub threads: usize,
    /// Integrator.
    #[serde(default)]
    pub integrator: crate::integrate::IntegratorKind,
    /// The named scheme that `integrator` at `dt` is (paper, fast), if any.
    #[serde(default)]
    pub scheme: Option<Scheme>,
    /// Rupture stretch by bond type (the data file's bond type, 1-based: lambda in length
    /// units), replacing `break_stretch` for the types it names.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub break_stretch_by_type: std::collections::BTreeMap<u64, f64>,
    /// Where each bond's rest length comes from.
    #[serde(default, skip_serializing_if = "RestLength::is_default")]
    pub rest_length: RestLength,
    /// Node mass m (mass units): 1, or the mass of every node that a data file's `Masses` give.
    /// Not a scene key: it comes with the network.
    #[serde(default = "unit_mass", skip_serializing_if = "is_unit_mass")]
    pub mass: f64,
}

fn unit_mass() -> f64 {
    crate::units::MASS
}

fn is_unit_mass(m: &f64) -> bool {
    *m == crate::units::MASS
}

impl RestLength {
    fn is_default(&self) -> bool {
        *self == RestLength::Coeffs
    }
}

impl RunConfig {
    /// Refuses a timestep above the integrator's stability limit on the full lattice (the
    /// stiffest network: dilution cannot raise it). Runs check it unless told to try anyway.
    pub fn check_timestep(&self) -> Result<(), SceneError> {
        self.check_timestep_for(self.force_constant())
    }

    /// LAMMPS's K of the scene's spring (energy / length^2): `bond_coeff`, or mu / 2.
    pub fn spring_k(&self) -> f64 {
        self.bond_coeff
            .unwrap_or_else(|| crate::units::lammps_bond_k(self.mu))
    }

    /// The scene's spring's force constant 2 K (energy / length^2): mu by default.
    pub fn force_constant(&self) -> f64 {
        2.0 * self.spring_k()
    }

    /// The scene's spring: K = [`RunConfig::spring_k`], r0 = l0. Every bond of a generated
    /// lattice, and of a data file without Bond Coeffs, is this spring.
    pub fn spring(&self) -> crate::forces::Spring {
        crate::forces::Spring {
            k: self.spring_k(),
            rest_length: crate::units::REST_LENGTH,
        }
    }

    /// [`RunConfig::check_timestep`] for a network whose stiffest spring constant (2 K of its
    /// stiffest bond type, energy / length^2) is `stiffest`, on nodes of mass `self.mass`.
    pub fn check_timestep_for(&self, stiffest: f64) -> Result<(), SceneError> {
        // The limits scale with the spring constant per mass (friction per mass: 1 / damp).
        let friction_per_mass = crate::units::friction_from_damp(self.damp) / crate::units::MASS;
        let limit = self
            .integrator
            .stability_limit(stiffest / self.mass, friction_per_mass);
        if self.dt > limit {
            return Err(SceneError::AboveStabilityLimit {
                dt: self.dt,
                limit,
                integrator: self.integrator,
                mu: stiffest,
            });
        }
        Ok(())
    }

    /// A warning when T* is at or above the melting temperature lambda^2 / 2 of a breakable
    /// scene: springs then break without strain.
    pub fn melting_warning(&self) -> Option<String> {
        let lambda = self.break_stretch?;
        // kT against the spring's K lambda^2: lambda^2 / 2 at K = mu / 2.
        let melt = crate::units::melting_tstar(lambda) * self.force_constant() / self.mu;
        (self.tstar >= melt).then(|| {
            format!(
                "T* = {} is at or above the melting temperature (K / mu) lambda^2 = {melt:.3e}: \
                    springs break spontaneously, without strain",
                self.tstar
            )
        })
    }

    /// Steps of the whole run: the equilibration and the deformation.
    pub fn total_steps(&self) -> u64 {
        self.equilibrate_steps + self.deform_steps
    }

    /// kT = T* mu l0^2 (energy).
    pub fn kt(&self) -> f64 {
        crate::units::kt_from_tstar(self.tstar, self.mu)
    }

    /// Break length l0 + lambda (length), if bonds can break.
    pub fn break_length(&self) -> Option<f64> {
        self.break_stretch.map(|l| crate::units::REST_LENGTH + l)
    }

    /// The rupture stretch lambda of bonds of the data file's `bond_type` (1-based), if bonds
    /// can break: `break_stretch_by_type`'s, else `break_stretch`.
    pub fn break_stretch_of(&self, bond_type: u64) -> Option<f64> {
        self.break_stretch
            .map(|l| *self.break_stretch_by_type.get(&bond_type).unwrap_or(&l))
    }

    /// Checks a scene read back from a file the tool wrote (checkpoint.bin, plan.json,
    /// summary.json), which an edit may have broken: every value [`Scene::validate`] would have
    /// refused is refused here too, naming the key, before anything divides by it.
    pub fn check(&self) -> Result<(), SceneError> {
        let fail = |flag: &'static str, value: &dyn std::fmt::Display, why: &'static str| {
            Err(bad(flag, value, why))
        };
        let positive = |v: f64| v > 0.0 && v.is_finite();
        if self.size < 4 || !self.size.is_multiple_of(2) {
            return fail(
                "size",
                &self.size,
                "the periodic triangular lattice needs an even L of at least 4",
            );
        }
        if !(0.0..=1.0).contains(&self.p) {
            return fail("p", &self.p, "the bond probability must lie in [0, 1]");
        }
        if !(self.tstar >= 0.0 && self.tstar.is_finite()) {
            return fail(
                "tstar",
                &self.tstar,
                "the reduced temperature must be finite and >= 0",
            );
        }
        if let Some(aqs) = &self.aqs {
            if self.tstar != 0.0 {
                return fail(
                    "tstar",
                    &self.tstar,
                    "the quasi-static protocol (protocol = \"aqs\") is athermal: T* must be 0",
                );
            }
            if !(positive(aqs.strain_step) && positive(aqs.force_tolerance)) {
                return fail(
                    "aqs",
                    &format!("{aqs:?}"),
                    "the strain step and force tolerance must be finite and > 0",
                );
            }
        }
        if let Some(lambda) = self.break_stretch.filter(|&l| !positive(l)) {
            return fail(
                "break_stretch",
                &lambda,
                "the rupture stretch must be finite and > 0",
            );
        }
        for (key, v) in [
            ("strain_rate", self.strain_rate),
            ("dt", self.dt),
            ("damp", self.damp),
            ("mu", self.mu),
            ("bond_coeff", self.spring_k()),
        ] {
            if !positive(v) {
                return fail(key, &v, "must be finite and > 0");
            }
        }
        if !(self.max_strain >= 0.0 && self.max_strain.is_finite()) {
            return fail("max_strain", &self.max_strain, "must be finite and >= 0");
        }
        for (key, v) in [
            ("break_every", self.break_every),
            ("thermo", self.thermo),
            ("threads", self.threads as u64),
        ] {
            if v == 0 {
                return fail(key, &v, "must be at least 1");
            }
        }
        if !(1..=900_000_000).contains(&self.noise_seed) {
            return fail(
                "noise_seed",
                &self.noise_seed,
                "must lie in 1..=900000000 (LAMMPS's RanMars range)",
            );
        }
        if self.deform_steps > 10u64.pow(13) || self.equilibrate_steps > 10u64.pow(13) {
            return fail(
                "deform_steps",
                &self.deform_steps.max(self.equilibrate_steps),
                "more than 1e13 steps",
            );
        }
        if !positive(self.mass) {
            return fail("mass", &self.mass, "must be finite and > 0");
        }
        if let Some((t, l)) = self
            .break_stretch_by_type
            .iter()
            .find(|(&t, &l)| t == 0 || !positive(l))
        {
            return fail(
                "break_stretch_by_type",
                &format!("{t} = {l}"),
                "types are >= 1 and stretches finite and > 0",
            );
        }
        check_lattice_fits(self.size, self.p, available_memory())
    }

    /// The same scene run by `integrator` at `dt`: every time (rupture-check and trace
    /// intervals, equilibration, deformation) stays in tau and its step count is derived again,
    /// so the physics does not change. A `dt` that does not divide the intervals is refused as
    /// in [`Scene::validate`].
    pub fn at_timestep(
        &self,
        integrator: crate::integrate::IntegratorKind,
        dt: f64,
    ) -> Result<RunConfig, SceneError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(bad("--dt", dt, "must be finite and > 0"));
        }
        let tau = |recorded: f64, steps: u64| {
            if recorded > 0.0 {
                recorded
            } else {
                steps as f64 * self.dt
            }
        };
        let (break_interval, thermo_interval) = (
            tau(self.break_interval, self.break_every),
            tau(self.thermo_interval, self.thermo),
        );
        let mut derived = vec![(&THERMO, thermo_interval)];
        if self.break_stretch.is_some() {
            derived.insert(0, (&BREAK, break_interval));
        }
        check_whole_steps(dt, &derived)?;
        Ok(RunConfig {
            dt,
            integrator,
            scheme: Scheme::matching(integrator, dt, self.damp, self.force_constant()),
            break_every: steps_of(break_interval, dt),
            thermo: steps_of(thermo_interval, dt),
            break_interval,
            thermo_interval,
            equilibrate_steps: (self.equilibrate_steps as f64 * self.dt / dt).round() as u64,
            deform_steps: deformation_steps(self.max_strain, self.strain_rate, dt) as u64,
            ..self.clone()
        })
    }
}
