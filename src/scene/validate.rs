//! [`Scene::validate`]: every value checked and the built-in defaults filled in, into a
//! [`RunConfig`].

use super::config::{derived_noise_seed, NoiseKind, ProtocolKind, Quasistatic, RunConfig};
use super::error::{bad, SceneError};
use super::intervals::{
    check_whole_steps, deformation_steps, steps_of, BREAK, DEFAULT_BREAK_INTERVAL,
    DEFAULT_THERMO_INTERVAL, THERMO,
};
use super::layers::Scene;
use super::memory::{available_memory, check_lattice_fits};
use super::schemes::{gjf_defined, Scheme, PAPER_SCHEME};

impl Scene {
    /// Checks every value and fills the built-in defaults.
    pub fn validate(&self) -> Result<RunConfig, SceneError> {
        let size = self.size.unwrap_or(128);
        if size < 4 || !size.is_multiple_of(2) {
            return Err(bad(
                "--size",
                size,
                "the periodic triangular lattice needs an even L of at least 4",
            ));
        }
        let p = self.p.unwrap_or(0.65);
        if !(0.0..=1.0).contains(&p) {
            return Err(bad("--p", p, "the bond probability must lie in [0, 1]"));
        }
        // Before anything is allocated or written: a network that cannot fit is refused.
        check_lattice_fits(size, p, available_memory())?;
        let tstar = self.tstar.unwrap_or(1e-4);
        if !(tstar >= 0.0 && tstar.is_finite()) {
            return Err(bad(
                "--tstar",
                tstar,
                "the reduced temperature must be finite and >= 0",
            ));
        }
        let lambda = self.lambda.unwrap_or(0.03);
        if !(lambda > 0.0 && lambda.is_finite()) {
            return Err(bad(
                "--lambda",
                lambda,
                "the rupture stretch must be finite and > 0",
            ));
        }
        let unbreakable = self.unbreakable.unwrap_or(false);
        let positive = |flag: &'static str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(bad(flag, v, "must be finite and > 0"))
            }
        };
        let erate = self.erate.unwrap_or(0.001);
        if !(erate > 0.0 && erate.is_finite()) {
            // At 0 the deformation would have no steps and the run would end after the
            // equilibration with an empty trace; holding the box is what --equilibrate is for.
            return Err(bad(
                "--erate",
                erate,
                "the strain rate must be finite and > 0 (to hold the box at rest, use \
                    --equilibrate TAU)",
            ));
        }
        let max_strain = self.max_strain.unwrap_or(1.0);
        if !(max_strain >= 0.0 && max_strain.is_finite()) {
            return Err(bad("--max-strain", max_strain, "must be finite and >= 0"));
        }
        if let Some((first, second)) = self.conflict() {
            return Err(SceneError::Conflict { first, second });
        }
        let damp = positive("--damp", self.damp.unwrap_or(0.1))?;
        let mu = positive("--mu", self.mu.unwrap_or(1000.0))?;
        let bond_coeff = match self.bond_coeff {
            Some(k) => Some(positive("--bond-coeff", k)?),
            None => None,
        }
        // K = mu / 2 given explicitly is the default scene spring, recorded as such.
        .filter(|&k| k != crate::units::lammps_bond_k(mu));
        let force_constant = bond_coeff.map_or(mu, |k| 2.0 * k);
        let (integrator, dt) = match self.scheme {
            Some(scheme) => {
                let spec = scheme.spec();
                let too_stiff = || {
                    let (flag, value) = match bond_coeff {
                        Some(k) => ("--bond-coeff", k),
                        None => ("--mu", mu),
                    };
                    bad(
                        flag,
                        value,
                        "too stiff for every step of the fast path: dt < 2 / sqrt(9 mu) keeps a \
                            step stable on every network (docs/accuracy.md); give --integrator \
                            gjf and a smaller --dt, or --scheme paper",
                    )
                };
                let dt = match spec.dt_at(damp, force_constant) {
                    Some(dt) => dt,
                    None if spec.dt_at_friction(damp).is_some() => return Err(too_stiff()),
                    None => {
                        return Err(SceneError::BelowSchemesFriction {
                            damp,
                            scheme: spec.name,
                            min_damp: spec.min_damp(),
                        })
                    }
                };
                (spec.integrator, dt)
            }
            None => (
                self.integrator.unwrap_or_default(),
                self.dt.unwrap_or(PAPER_SCHEME.dt),
            ),
        };
        let dt = positive("--dt", dt)?;
        let equilibrate = self.equilibrate.unwrap_or(50.0);
        if !(equilibrate >= 0.0 && equilibrate.is_finite()) {
            return Err(bad(
                "--equilibrate",
                equilibrate,
                "must be finite and >= 0 (tau)",
            ));
        }
        if integrator == crate::integrate::IntegratorKind::Gjf && !gjf_defined(dt, damp) {
            return Err(bad(
                "--damp",
                damp,
                "too small for GJF at this dt: LAMMPS's GJF divides by a = (1 - dt/(2 damp)) / (1 \
                    + dt/(2 damp)), so it needs dt < 2 damp; give a smaller --dt, or --integrator \
                    lammps (--scheme paper)",
            ));
        }
        let break_interval = positive(
            "--break-interval",
            self.break_interval.unwrap_or(DEFAULT_BREAK_INTERVAL),
        )?;
        let thermo_interval = positive(
            "--thermo-interval",
            self.thermo_interval.unwrap_or(DEFAULT_THERMO_INTERVAL),
        )?;
        // The intervals whose step counts come from dt (and must therefore be whole).
        let mut derived = Vec::new();
        if self.break_every.is_none() && !unbreakable {
            derived.push((&BREAK, break_interval));
        }
        if self.thermo.is_none() {
            derived.push((&THERMO, thermo_interval));
        }
        check_whole_steps(dt, &derived)?;
        let break_every = match self.break_every {
            Some(0) => return Err(bad("--break-every", 0, "must be at least 1 step")),
            Some(n) => n,
            None => steps_of(break_interval, dt),
        };
        let thermo = match self.thermo {
            Some(0) => return Err(bad("--thermo", 0, "must be at least 1 step")),
            Some(n) => n,
            None => steps_of(thermo_interval, dt),
        };
        let seed = self.seed.unwrap_or(1);
        let noise_seed = self.noise_seed.unwrap_or_else(|| derived_noise_seed(seed));
        if !(1..=900_000_000).contains(&noise_seed) {
            return Err(bad(
                "--noise-seed",
                noise_seed,
                "must lie in 1..=900000000 (LAMMPS's RanMars range)",
            ));
        }
        let threads = self.threads.unwrap_or(1);
        if threads == 0 {
            return Err(bad("--threads", 0, "must be at least 1"));
        }
        let deform_steps = deformation_steps(max_strain, erate, dt);
        if deform_steps > 1e13 {
            return Err(bad(
                "--max-strain",
                max_strain,
                "needs more than 1e13 steps at this --erate and --dt",
            ));
        }
        let equilibrate_steps = (equilibrate / dt).round();
        let break_during_equilibration = self.break_during_equilibration.unwrap_or(false);
        if break_during_equilibration && unbreakable {
            return Err(bad(
                "--break-during-equilibration",
                true,
                "a scene without rupture (--unbreakable, or the modulus protocol) has none to \
                 switch on",
            ));
        }
        // The deck's timestep then runs on through the deformation (no reset under the bond
        // dump): its checks and trace rows fall where they would after a reset only when the
        // equilibration is a whole number of both intervals.
        let whole = |every: u64| (equilibrate_steps as u64).is_multiple_of(every);
        if break_during_equilibration && !(whole(break_every) && whole(thermo)) {
            return Err(bad(
                "--equilibrate",
                format!(
                    "{equilibrate} ({equilibrate_steps} steps; rupture checks every {break_every}, \
                     trace rows every {thermo})"
                ),
                "with --break-during-equilibration the equilibration must be a whole number of \
                 rupture intervals and of trace intervals",
            ));
        }
        let aqs = self.quasistatic(tstar, break_during_equilibration)?;
        if equilibrate_steps > 1e13 {
            return Err(bad(
                "--equilibrate",
                equilibrate,
                "needs more than 1e13 steps at this --dt",
            ));
        }
        Ok(RunConfig {
            size,
            p,
            tstar,
            break_stretch: if unbreakable { None } else { Some(lambda) },
            strain_rate: erate,
            max_strain,
            equilibrate_steps: equilibrate_steps as u64,
            deform_steps: deform_steps as u64,
            dt,
            damp,
            mu,
            bond_coeff,
            break_every,
            thermo,
            break_interval: if self.break_every.is_some() {
                break_every as f64 * dt
            } else {
                break_interval
            },
            thermo_interval: if self.thermo.is_some() {
                thermo as f64 * dt
            } else {
                thermo_interval
            },
            seed,
            noise_seed,
            noise: self.noise.unwrap_or(NoiseKind::Fast),
            until_failure: self.until_failure.unwrap_or(false),
            break_during_equilibration,
            aqs,
            threads,
            integrator,
            scheme: Scheme::matching(integrator, dt, damp, force_constant),
            break_stretch_by_type: self.break_stretch_by_type(unbreakable)?,
            rest_length: self.rest_length.unwrap_or_default(),
            mass: crate::units::MASS,
        })
    }

    /// The AQS settings when `protocol = "aqs"` (T* = 0 only; its keys only with it).
    fn quasistatic(
        &self,
        tstar: f64,
        break_during_equilibration: bool,
    ) -> Result<Option<Quasistatic>, SceneError> {
        let aqs = self.protocol == Some(ProtocolKind::Aqs);
        if !aqs {
            let stray = [
                ("--aqs-strain-step", self.aqs_strain_step),
                ("--fire-force-tolerance", self.fire_force_tolerance),
            ];
            if let Some((flag, Some(value))) = stray.into_iter().find(|(_, v)| v.is_some()) {
                return Err(bad(flag, value, "applies only to --protocol aqs"));
            }
            return Ok(None);
        }
        if tstar != 0.0 {
            return Err(bad(
                "--tstar",
                tstar,
                "the quasi-static protocol (--protocol aqs) is athermal: give --tstar 0",
            ));
        }
        if break_during_equilibration {
            return Err(bad(
                "--break-during-equilibration",
                true,
                "the quasi-static protocol (--protocol aqs) has no equilibration",
            ));
        }
        let in_range = |flag: &'static str, v: f64, why: &'static str| {
            if v > 0.0 && v.is_finite() && v < 0.5 {
                Ok(v)
            } else {
                Err(bad(flag, v, why))
            }
        };
        let strain_step = in_range(
            "--aqs-strain-step",
            self.aqs_strain_step.unwrap_or(Quasistatic::STRAIN_STEP),
            "the strain step must be finite, > 0 and < 0.5",
        )?;
        let force_tolerance = self
            .fire_force_tolerance
            .unwrap_or(Quasistatic::FORCE_TOLERANCE);
        if !(force_tolerance > 0.0 && force_tolerance.is_finite()) {
            return Err(bad(
                "--fire-force-tolerance",
                force_tolerance,
                "the force tolerance must be finite and > 0 (energy / length)",
            ));
        }
        Ok(Some(Quasistatic {
            strain_step,
            force_tolerance,
        }))
        .and_then(|aqs| match aqs {
            Some(a) if self.max_strain.unwrap_or(1.0) < a.strain_step => Err(bad(
                "--max-strain",
                self.max_strain.unwrap_or(1.0),
                "the quasi-static protocol needs at least one strain step: give a --max-strain of \
                 at least --aqs-strain-step",
            )),
            other => Ok(other),
        })
    }

    /// The `[break_stretch_by_type]` table, its keys read as bond types (whole numbers >= 1)
    /// and its values held to lambda's rules.
    fn break_stretch_by_type(
        &self,
        unbreakable: bool,
    ) -> Result<std::collections::BTreeMap<u64, f64>, SceneError> {
        let Some(table) = &self.break_stretch_by_type else {
            return Ok(Default::default());
        };
        if unbreakable && !table.is_empty() {
            return Err(bad(
                "break_stretch_by_type",
                table.keys().cloned().collect::<Vec<_>>().join(", "),
                "an unbreakable scene has no rupture stretch to set per type",
            ));
        }
        table
            .iter()
            .map(|(key, &lambda)| {
                let bond_type = key
                    .trim()
                    .parse::<u64>()
                    .ok()
                    .filter(|&t| t >= 1)
                    .ok_or_else(|| {
                        bad(
                            "break_stretch_by_type",
                            key,
                            "its keys are bond types, whole numbers >= 1",
                        )
                    })?;
                if !(lambda > 0.0 && lambda.is_finite()) {
                    return Err(bad(
                        "break_stretch_by_type",
                        format!("{key} = {lambda}"),
                        "a rupture stretch must be finite and > 0",
                    ));
                }
                Ok((bond_type, lambda))
            })
            .collect()
    }
}
