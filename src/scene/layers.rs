//! [`Scene`], a scene as written: every field optional, so that the embedded default scene, a
//! TOML file and the command-line flags can be layered, the upper layer winning.

use super::config::NoiseKind;
use super::error::SceneError;
use super::schemes::Scheme;
use serde::{Deserialize, Serialize};

/// The paper's figure 1(b) case (p = 0.65, lambda = 0.03, T* = 1e-4, L = 128, to failure),
/// the default scene.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/fig1b.toml");

/// A scene as written: every field optional, so a file and flags can be layered.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Nodes per side L (even, >= 4).
    pub size: Option<usize>,
    /// Bond probability p in [0, 1].
    pub p: Option<f64>,
    /// Reduced temperature T* = kT / (mu l0^2).
    pub tstar: Option<f64>,
    /// Rupture stretch lambda (length): bonds break beyond l0 + lambda.
    pub lambda: Option<f64>,
    /// No rupture at all (non-linear elasticity).
    pub unbreakable: Option<bool>,
    /// Engineering strain rate (1 / tau).
    pub erate: Option<f64>,
    /// Final strain.
    pub max_strain: Option<f64>,
    /// Equilibration before the deformation (tau).
    pub equilibrate: Option<f64>,
    /// Timestep (tau).
    pub dt: Option<f64>,
    /// Langevin damping time m / gamma (tau).
    pub damp: Option<f64>,
    /// Spring constant mu (energy / length^2): the unit of the stress and of T*.
    pub mu: Option<f64>,
    /// LAMMPS's harmonic coefficient K of the scene's spring (E = K (r - r0)^2, so the force
    /// constant is 2 K; energy / length^2) [default mu / 2]. A data file's own Bond Coeffs win.
    pub bond_coeff: Option<f64>,
    /// Time between rupture checks (tau) [default 0.1]; the step count is derived from dt.
    pub break_interval: Option<f64>,
    /// Time between trace rows (tau) [default 0.1]; the step count is derived from dt.
    pub thermo_interval: Option<f64>,
    /// Rupture checks every N steps: an explicit override of `break_interval` (LAMMPS-literal
    /// scenes). Not together with `break_interval` in one file or on one command line.
    pub break_every: Option<u64>,
    /// Trace rows every N steps: an explicit override of `thermo_interval`.
    pub thermo: Option<u64>,
    /// Integrator and timestep by name (paper or fast); not together with `integrator` or `dt`
    /// in one file or on one command line.
    pub scheme: Option<Scheme>,
    /// Network seed.
    pub seed: Option<u64>,
    /// Thermal-noise seed (default derived from the network seed).
    pub noise_seed: Option<u64>,
    /// Noise generator.
    pub noise: Option<NoiseKind>,
    /// Stop once the network no longer percolates in y.
    pub until_failure: Option<bool>,
    /// Rupture checks during the equilibration too [default false: bonds break only once the
    /// deformation starts].
    pub break_during_equilibration: Option<bool>,
    /// Worker threads for one run.
    pub threads: Option<usize>,
    /// Integrator (lammps, gjf, baoab, bd).
    pub integrator: Option<crate::integrate::IntegratorKind>,
    /// Rupture stretch per bond type of the network's data file, a table of `type = lambda`
    /// (`[break_stretch_by_type]` with `2 = 0.05`); the other types keep `lambda`.
    pub break_stretch_by_type: Option<std::collections::BTreeMap<String, f64>>,
    /// Where each bond's rest length comes from: `coeffs` (its type's r0) or `initial` (its
    /// length in the data file).
    pub rest_length: Option<super::config::RestLength>,
    /// `dynamics` (Langevin dynamics at the strain rate, the paper's) or `aqs` (athermal
    /// quasi-static: strain steps, FIRE minimisation, the rupture rule; T* = 0 only).
    pub protocol: Option<super::config::ProtocolKind>,
    /// AQS strain step, (Ly - Ly0) / Ly0 per step [default 1e-3].
    pub aqs_strain_step: Option<f64>,
    /// AQS: FIRE stops when no node feels a force above this (energy / length) [default 1e-4].
    pub fire_force_tolerance: Option<f64>,
}

impl Scene {
    /// Refuses a noise seed for a study of several networks (`study`: the command, named in the
    /// message): each of its networks takes the noise seed derived from its own network seed,
    /// so a noise seed given for all would be dropped without a word.
    pub fn refuse_noise_seed(&self, study: &'static str) -> Result<(), SceneError> {
        match self.noise_seed {
            Some(seed) => Err(SceneError::NoiseSeedPerNetwork { seed, study }),
            None => Ok(()),
        }
    }

    /// Refuses the quasi-static protocol for a study built on Langevin dynamics (`study`, named
    /// in the message): its ensembles, perturbed models and modulus protocol are dynamics.
    pub fn refuse_quasistatic(&self, study: &'static str) -> Result<(), SceneError> {
        match self.protocol {
            Some(super::config::ProtocolKind::Aqs) => Err(SceneError::QuasistaticStudy { study }),
            _ => Ok(()),
        }
    }

    /// Parses TOML text; errors name `file` and the line.
    pub fn from_toml(text: &str, file: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(1);
            SceneError::File {
                file: file.to_string(),
                line,
                message: e.message().to_string(),
            }
        })?;
        if let Some((b, message)) = scene.conflict_message() {
            let line = text
                .lines()
                .position(|l| {
                    l.trim_start()
                        .strip_prefix(b.as_str())
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
                .map_or(1, |k| k + 1);
            return Err(SceneError::File {
                file: file.to_string(),
                line,
                message,
            });
        }
        Ok(scene)
    }

    /// Reads a scene file; errors name the file and the line.
    pub fn from_file(path: &std::path::Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::File {
            file: file.clone(),
            line: 0,
            message: format!("cannot read the scene file: {e}"),
        })?;
        Scene::from_toml(&text, &file)
    }

    /// A scene from keys another front end parsed (a Python call's keyword arguments), with
    /// the checks of a scene file; `origin` names them in errors.
    pub fn from_keys(keys: toml::Table, origin: &str) -> Result<Scene, SceneError> {
        let error = |message: String| SceneError::Keys {
            origin: origin.to_string(),
            message,
        };
        let scene =
            Scene::deserialize(toml::Value::Table(keys)).map_err(|e| error(e.to_string()))?;
        match scene.conflict_message() {
            Some((_, message)) => Err(error(message)),
            None => Ok(scene),
        }
    }

    /// The embedded default scene.
    pub fn default_scene() -> Scene {
        Scene::from_toml(DEFAULT_SCENE, "scenes/fig1b.toml").expect("the embedded scene parses")
    }

    /// Fields of `over` replace those of `self`.
    pub fn overlay(self, over: &Scene) -> Scene {
        macro_rules! pick {
            ($($f:ident),*) => { Scene { $($f: over.$f.clone().or(self.$f),)* } };
        }
        let mut s = pick!(
            size,
            p,
            tstar,
            lambda,
            unbreakable,
            erate,
            max_strain,
            equilibrate,
            dt,
            damp,
            mu,
            bond_coeff,
            break_interval,
            thermo_interval,
            break_every,
            thermo,
            scheme,
            seed,
            noise_seed,
            noise,
            until_failure,
            break_during_equilibration,
            threads,
            integrator,
            break_stretch_by_type,
            rest_length,
            protocol,
            aqs_strain_step,
            fire_force_tolerance
        );
        // An explicit lambda means breakable, an explicit --unbreakable the opposite.
        if over.lambda.is_some() && over.unbreakable.is_none() {
            s.unbreakable = Some(false);
        }
        // A step count and an interval of the same thing: the upper layer's choice replaces the
        // lower one's, whichever form either takes.
        if over.break_every.is_some() || over.break_interval.is_some() {
            (s.break_every, s.break_interval) = (over.break_every, over.break_interval);
        }
        if over.thermo.is_some() || over.thermo_interval.is_some() {
            (s.thermo, s.thermo_interval) = (over.thermo, over.thermo_interval);
        }
        // A scheme over an explicit integrator and dt replaces both; an integrator or dt over a
        // scheme refines it (the scheme's other value stays).
        if over.scheme.is_some() {
            (s.integrator, s.dt) = (over.integrator, over.dt);
        } else if let (Some(lower), true) =
            (self.scheme, over.integrator.is_some() || over.dt.is_some())
        {
            s.scheme = None;
            s.integrator = over.integrator.or(Some(lower.spec().integrator));
            s.dt = over.dt.or(Some(lower.spec().dt));
        }
        s
    }

    /// Keys of one layer that set the same thing twice, as scene-file keys: the second one and
    /// the message that names both.
    fn conflict_message(&self) -> Option<(String, String)> {
        let (first, second) = self.conflict()?;
        let key = |flag: &str| flag.trim_start_matches("--").replace('-', "_");
        let (a, b) = (key(first), key(second));
        let message = format!("{b} and {a} set the same thing; keep one of them");
        Some((b, message))
    }

    /// Keys of one layer that set the same thing twice: (first, second) flag names.
    pub(super) fn conflict(&self) -> Option<(&'static str, &'static str)> {
        if self.scheme.is_some() && self.integrator.is_some() {
            Some(("--scheme", "--integrator"))
        } else if self.scheme.is_some() && self.dt.is_some() {
            Some(("--scheme", "--dt"))
        } else if self.break_every.is_some() && self.break_interval.is_some() {
            Some(("--break-every", "--break-interval"))
        } else if self.thermo.is_some() && self.thermo_interval.is_some() {
            Some(("--thermo", "--thermo-interval"))
        } else {
            None
        }
    }
}
