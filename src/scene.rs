//! Scenes: every parameter of a run, from a TOML file and/or command-line flags, validated once
//! into a typed [`RunConfig`]. Nothing below this layer sees a raw string.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The paper's figure 1(b) case (p = 0.65, lambda = 0.03, T* = 1e-4, L = 128, to failure),
/// the default scene.
pub const DEFAULT_SCENE: &str = include_str!("../scenes/fig1b.toml");

/// Which random numbers drive the Langevin force.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NoiseKind {
    /// Counter-based generator, two uniforms per node per step, thread-count independent.
    Fast,
    /// LAMMPS's RanMars in `fix langevin`'s order: reproduces a serial LAMMPS trajectory.
    Lammps,
}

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
    /// Spring constant mu (energy / length^2).
    pub mu: Option<f64>,
    /// Break checks every N steps.
    pub break_every: Option<u64>,
    /// Trace rows every N steps.
    pub thermo: Option<u64>,
    /// Network seed.
    pub seed: Option<u64>,
    /// Thermal-noise seed (default derived from the network seed).
    pub noise_seed: Option<u64>,
    /// Noise generator.
    pub noise: Option<NoiseKind>,
    /// Stop once the network no longer percolates in y.
    pub until_failure: Option<bool>,
    /// Worker threads for one run.
    pub threads: Option<usize>,
    /// Integrator (lammps, gjf, baoab, bd).
    pub integrator: Option<crate::integrate::IntegratorKind>,
}

/// A scene that cannot run.
#[derive(Debug, Error, PartialEq)]
pub enum SceneError {
    #[error("{file}:{line}: {message}")]
    File {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{flag} {value}: {why}")]
    Value {
        flag: &'static str,
        value: String,
        why: &'static str,
    },
}

fn bad(flag: &'static str, value: impl ToString, why: &'static str) -> SceneError {
    SceneError::Value {
        flag,
        value: value.to_string(),
        why,
    }
}

impl Scene {
    /// Parses TOML text; errors name `file` and the line.
    pub fn from_toml(text: &str, file: &str) -> Result<Scene, SceneError> {
        toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(1);
            SceneError::File {
                file: file.to_string(),
                line,
                message: e.message().to_string(),
            }
        })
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
            break_every,
            thermo,
            seed,
            noise_seed,
            noise,
            until_failure,
            threads,
            integrator
        );
        // An explicit lambda means breakable, an explicit --unbreakable the opposite.
        if over.lambda.is_some() && over.unbreakable.is_none() {
            s.unbreakable = Some(false);
        }
        s
    }

    /// Checks every value and fills the built-in defaults.
    pub fn validate(&self) -> Result<RunConfig, SceneError> {
        let size = self.size.unwrap_or(128);
        if size < 4 || size % 2 != 0 {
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
        if !(erate >= 0.0 && erate.is_finite()) {
            return Err(bad(
                "--erate",
                erate,
                "the strain rate must be finite and >= 0",
            ));
        }
        let max_strain = self.max_strain.unwrap_or(1.0);
        if !(max_strain >= 0.0 && max_strain.is_finite()) {
            return Err(bad("--max-strain", max_strain, "must be finite and >= 0"));
        }
        let dt = positive("--dt", self.dt.unwrap_or(0.001))?;
        let equilibrate = self.equilibrate.unwrap_or(50.0);
        if !(equilibrate >= 0.0 && equilibrate.is_finite()) {
            return Err(bad(
                "--equilibrate",
                equilibrate,
                "must be finite and >= 0 (tau)",
            ));
        }
        let damp = positive("--damp", self.damp.unwrap_or(0.1))?;
        let mu = positive("--mu", self.mu.unwrap_or(1000.0))?;
        let break_every = self.break_every.unwrap_or(100);
        if break_every == 0 {
            return Err(bad("--break-every", 0, "must be at least 1 step"));
        }
        let thermo = self.thermo.unwrap_or(100);
        if thermo == 0 {
            return Err(bad("--thermo", 0, "must be at least 1 step"));
        }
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
        let deform_steps = if erate > 0.0 {
            (max_strain / (erate * dt)).round()
        } else {
            0.0
        };
        if deform_steps > 1e13 {
            return Err(bad(
                "--max-strain",
                max_strain,
                "needs more than 1e13 steps at this --erate and --dt",
            ));
        }
        let equilibrate_steps = (equilibrate / dt).round();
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
            break_every,
            thermo,
            seed,
            noise_seed,
            noise: self.noise.unwrap_or(NoiseKind::Fast),
            until_failure: self.until_failure.unwrap_or(false),
            threads,
            integrator: self.integrator.unwrap_or_default(),
        })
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
    /// Spring constant mu (energy / length^2).
    pub mu: f64,
    /// Break checks every N steps.
    pub break_every: u64,
    /// Trace rows every N steps.
    pub thermo: u64,
    /// Network seed.
    pub seed: u64,
    /// Thermal-noise seed (also the LAMMPS `fix langevin` seed).
    pub noise_seed: u64,
    /// Noise generator.
    pub noise: NoiseKind,
    /// Stop once the network no longer percolates in y.
    pub until_failure: bool,
    /// Worker threads for one run.
    pub threads: usize,
    /// Integrator.
    #[serde(default)]
    pub integrator: crate::integrate::IntegratorKind,
}

impl RunConfig {
    /// kT = T* mu l0^2 (energy).
    pub fn kt(&self) -> f64 {
        crate::units::kt_from_tstar(self.tstar, self.mu)
    }

    /// Break length l0 + lambda (length), if bonds can break.
    pub fn break_length(&self) -> Option<f64> {
        self.break_stretch.map(|l| crate::units::REST_LENGTH + l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_default_is_the_papers_figure_1b() {
        let c = Scene::default_scene().validate().unwrap();
        assert_eq!(
            (c.size, c.p, c.tstar, c.break_stretch, c.until_failure),
            (128, 0.65, 1e-4, Some(0.03), true)
        );
        assert_eq!(c.deform_steps, 1_000_000);
        assert_eq!(c.equilibrate_steps, 50_000);
    }

    #[test]
    fn unknown_keys_and_bad_values_name_the_line() {
        let err = Scene::from_toml("size = 16\nbogus = 3\n", "s.toml").unwrap_err();
        assert!(matches!(err, SceneError::File { line: 2, .. }), "{err}");
        let err = Scene::from_toml("size = \"big\"\n", "s.toml").unwrap_err();
        assert!(err.to_string().starts_with("s.toml:1:"), "{err}");
    }

    #[test]
    fn flags_override_file() {
        let file = Scene::from_toml("size = 16\np = 0.8\n", "s").unwrap();
        let flags = Scene {
            p: Some(0.5),
            ..Default::default()
        };
        let c = file.overlay(&flags).validate().unwrap();
        assert_eq!((c.size, c.p), (16, 0.5));
    }

    #[test]
    fn derived_noise_seeds_are_valid_and_differ() {
        for s in 0..1000 {
            let n = derived_noise_seed(s);
            assert!((1..=900_000_000).contains(&n));
        }
        assert_ne!(derived_noise_seed(1), derived_noise_seed(2));
    }
}
