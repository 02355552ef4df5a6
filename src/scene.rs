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

/// A named pair of integrator and timestep: `paper` (what LAMMPS users compare with) or `fast`
/// (the validated large-step path). [`Scheme::spec`] holds the values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// The paper's scheme: LAMMPS's fix nve + fix langevin at dt = 0.001 tau (the mirror).
    Paper,
    /// The validated fast path: GJF at dt = 0.02 tau ([`FAST_SCHEME`], docs/accuracy.md).
    Fast,
}

/// What a [`Scheme`] selects, and what says it gives the paper's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchemeSpec {
    /// Its name in scene files and on the command line.
    pub name: &'static str,
    /// Integrator.
    pub integrator: crate::integrate::IntegratorKind,
    /// Timestep (tau).
    pub dt: f64,
    /// What validated it (or why it is the reference).
    pub validated_by: &'static str,
    /// The highest T* at which it was validated for the linear modulus protocol (infinite for
    /// the reference): above it, the scheme is not known to give the paper's answer.
    pub max_validated_tstar_modulus: f64,
    /// For runs whose bonds break: the highest validated T* as a fraction of the melting
    /// temperature lambda^2 / 2 (where kT equals a bond's energy at rupture), and the largest
    /// lambda validated; a larger lambda is held to that lambda's T*.
    pub max_validated_melting_fraction: f64,
    pub max_validated_lambda: f64,
    /// The highest validated T* for unbreakable runs (no rupture statistics to get right).
    pub max_validated_tstar_unbreakable: f64,
}

/// What a scheme's validated range depends on: the kind of run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RunKind {
    /// Bonds break beyond l0 + lambda (length).
    Fracture { lambda: f64 },
    /// No rupture.
    Unbreakable,
    /// The linear modulus protocol (`springnet modulus`).
    Modulus,
}

impl SchemeSpec {
    /// The highest T* at which this scheme is validated for `kind`.
    pub fn validated_up_to(&self, kind: RunKind) -> f64 {
        match kind {
            RunKind::Fracture { lambda } => {
                let lambda = lambda.min(self.max_validated_lambda);
                // One part in 1e9 of slack: the grid's own points (3e-4 at lambda = 0.03)
                // stay inside whatever the last bit of the product.
                self.max_validated_melting_fraction * lambda * lambda / 2.0 * (1.0 + 1e-9)
            }
            RunKind::Unbreakable => self.max_validated_tstar_unbreakable,
            RunKind::Modulus => self.max_validated_tstar_modulus,
        }
    }
}

/// The paper's scheme, the default: fix nve + fix langevin at dt = 0.001 tau. Serial LAMMPS on
/// the deck follows the native mirror of it to 1e-8 (tests/lammps_mirror.rs).
pub const PAPER_SCHEME: SchemeSpec = SchemeSpec {
    name: "paper",
    integrator: crate::integrate::IntegratorKind::Lammps,
    dt: 0.001,
    validated_by: "the reference: the paper's settings; serial LAMMPS follows it to 1e-8 (tests/lammps_mirror.rs)",
    max_validated_tstar_modulus: f64::INFINITY,
    max_validated_melting_fraction: f64::INFINITY,
    max_validated_lambda: f64::INFINITY,
    max_validated_tstar_unbreakable: f64::INFINITY,
};

/// The validated fast path: GJF at dt = 0.02 tau (20x fewer steps than the paper's scheme),
/// rupture checks and trace rows every 0.1 tau (5 steps) as in the paper. Validated by
/// `springnet accuracy --grid` against the paper's scheme at dt = 0.001 (peak stress, phi_p and
/// failure strain over T* = 1e-7 ... 3e-4 and p = 0.55 ... 0.9 at L = 16, 32 networks per point:
/// docs/accuracy.md, "The fast path"; unbreakable: the stress at 10 to 100 % strain over
/// T* = 1e-8 ... 1e-2 and p = 0.56 ... 0.9, "Unbreakable networks"; the linear modulus protocol: E and
/// Gamma_mech over T* = 1e-6 ... 1e-2, "The linear modulus protocol"), and against LAMMPS's own default scheme in
/// `springnet crosscheck --lammps-integrator lammps --lammps-dt 0.001` (docs/crosscheck.md,
/// reference_data/crosscheck_L128_T1e-4). Stable on every network of the triangular lattice at
/// mu = 1000 ([`stable_on_any_network`]). The one place these values live.
pub const FAST_SCHEME: SchemeSpec = SchemeSpec {
    name: "fast",
    integrator: crate::integrate::IntegratorKind::Gjf,
    dt: 0.02,
    validated_by: "docs/accuracy.md, \"The fast path\": springnet accuracy --grid against the paper's scheme at dt = 0.001 (peak stress, phi_p, failure strain; T* = 1e-7 ... 3e-4, p = 0.55 ... 0.9, L = 16, 32 networks per point; lambda = 0.1, 0.15, 0.3 up to 2/3 of lambda^2 / 2; unbreakable: the stress along the curve, T* = 1e-8 ... 1e-2; the modulus protocol's E and Gamma_mech, T* = 1e-6 ... 1e-2, 12 networks per point); docs/crosscheck.md and reference_data/crosscheck_L128_T1e-4, crosscheck_L128_T1e-5 against LAMMPS",
    // The modulus grid: E and Gamma_mech over T* = 1e-6 ... 1e-2, p = 0.55 ... 0.9 (docs/accuracy.md,
    // "The linear modulus protocol").
    max_validated_tstar_modulus: 1e-2,
    // T* = 3e-4 at lambda = 0.03 (2/3 of lambda^2 / 2), and the same fraction at lambda = 0.1,
    // 0.15 and 0.3 (docs/accuracy.md, "Other rupture stretches").
    max_validated_melting_fraction: 2.0 / 3.0,
    max_validated_lambda: 0.3,
    max_validated_tstar_unbreakable: 1e-2,
};

/// The mu (energy / length^2) at which the fast path was validated; the physics in reduced units
/// (T* = kT / (mu l0^2), tau_relax = zeta / mu) is that of this value.
pub const FAST_SCHEME_MU: f64 = 1000.0;

/// Whether GJF in LAMMPS's formulation is defined at `dt` and Langevin damping time `damp`
/// (tau): it divides by a = (1 - g) / (1 + g), g = dt / (2 damp), so it needs a > 0, dt < 2 damp.
pub fn gjf_defined(dt: f64, damp: f64) -> bool {
    dt < 2.0 * damp
}

/// Whether a Verlet-type step (GJF, BAOAB, the LAMMPS scheme) of `dt` is linearly stable on every
/// configuration of harmonic springs of constant `mu` on the triangular lattice, masses 1.
///
/// The Hessian of one spring is mu [u u^T + (1 - l0 / l) (1 - u u^T)] on its two ends, at most
/// mu times the unit tensor whatever its stretch, so the whole Hessian is at most mu times the
/// graph Laplacian of the bonds, which is at most that of the full lattice, whose largest
/// eigenvalue is 9 (at the Brillouin zone's corner). omega_max^2 <= 9 mu, and these steps are
/// stable for omega dt < 2 at any friction: dt < 2 / sqrt(9 mu) (0.0211 at mu = 1000). Near the
/// rest length the bound is 6 mu (dt < 0.0258, the measured ladder in docs/accuracy.md).
pub fn stable_on_any_network(dt: f64, mu: f64) -> bool {
    dt * (9.0 * mu).sqrt() < 2.0
}

impl Scheme {
    /// The integrator and timestep it selects.
    pub fn spec(self) -> &'static SchemeSpec {
        match self {
            Scheme::Paper => &PAPER_SCHEME,
            Scheme::Fast => &FAST_SCHEME,
        }
    }

    /// The named scheme that `integrator` at `dt` is, if any.
    pub fn matching(integrator: crate::integrate::IntegratorKind, dt: f64) -> Option<Scheme> {
        [Scheme::Paper, Scheme::Fast]
            .into_iter()
            .find(|s| s.spec().integrator == integrator && s.spec().dt == dt)
    }
}

/// Rupture checks every 0.1 tau by default: the paper's 100 steps at dt = 0.001.
pub const DEFAULT_BREAK_INTERVAL: f64 = 0.1;
/// Trace rows every 0.1 tau by default.
pub const DEFAULT_THERMO_INTERVAL: f64 = 0.1;
/// Relative tolerance on interval / dt being a whole number of steps.
const WHOLE_STEPS: f64 = 1e-9;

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
    #[error("--size {size}: the network of {nodes} nodes needs about {} of memory, more than this machine has available ({}); use a smaller --size", gigabytes(*needed), gigabytes(*available))]
    Memory {
        size: usize,
        nodes: u128,
        /// Estimated bytes of one run.
        needed: f64,
        /// MemAvailable + SwapFree of /proc/meminfo (bytes).
        available: f64,
    },
    #[error("{flag} {value}: {why}")]
    Value {
        flag: &'static str,
        value: String,
        why: &'static str,
    },
    #[error(
        "--dt {dt}: does not divide {flag} {interval} tau ({ratio} steps), and {what} must fall on a step. \
         Timesteps that fit: {fits}; or give the steps explicitly with {steps_flag} N"
    )]
    Indivisible {
        flag: &'static str,
        steps_flag: &'static str,
        what: &'static str,
        interval: f64,
        dt: f64,
        ratio: String,
        fits: String,
    },
    #[error("{first} and {second} set the same thing; give one of them")]
    Conflict {
        first: &'static str,
        second: &'static str,
    },
    #[error(
        "--dt {dt}: above the stability limit {limit:.4} tau of the {integrator:?} integrator on this network (mu = {mu}, omega_max^2 = 6 mu / m); use a smaller --dt, or --force to try anyway"
    )]
    AboveStabilityLimit {
        dt: f64,
        limit: f64,
        integrator: crate::integrate::IntegratorKind,
        mu: f64,
    },
}

/// Bytes as "12.3 GB".
fn gigabytes(bytes: f64) -> String {
    format!("{:.3} GB", bytes / 1e9)
}

/// Estimated peak memory of one native run on an L x L lattice at bond probability p (bytes):
/// the node columns, the network it is built from, the bond list and the lattice kernel's slots,
/// with the run's scratch (measured: 124-141 B per node at p = 0.65 from L = 512, docs/performance.md)
/// and a margin for the output buffers.
pub fn estimated_run_bytes(size: usize, p: f64) -> f64 {
    let nodes = size as f64 * size as f64;
    let bonds = 3.0 * p * nodes;
    const PER_NODE: f64 = 160.0;
    const PER_BOND: f64 = 40.0;
    const FIXED: f64 = 64e6;
    nodes * PER_NODE + bonds * PER_BOND + FIXED
}

/// What this machine can still give a process (bytes): MemAvailable plus SwapFree of
/// /proc/meminfo; `None` where that cannot be read.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| {
        text.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
    };
    Some((field("MemAvailable:")? + field("SwapFree:").unwrap_or(0.0)) * 1024.0)
}

/// Refuses a lattice that cannot fit: more nodes than the 32-bit node index holds, or more
/// memory than `available` (bytes; `None`: not known, only the index limit applies).
pub fn check_lattice_fits(size: usize, p: f64, available: Option<f64>) -> Result<(), SceneError> {
    let nodes = size as u128 * size as u128;
    let needed = estimated_run_bytes(size, p);
    if nodes > u32::MAX as u128 {
        return Err(SceneError::Memory {
            size,
            nodes,
            needed,
            available: available.unwrap_or(f64::NAN),
        });
    }
    match available {
        Some(available) if needed > available => Err(SceneError::Memory {
            size,
            nodes,
            needed,
            available,
        }),
        _ => Ok(()),
    }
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
        if let Some((first, second)) = scene.conflict() {
            let key = |flag: &str| flag.trim_start_matches("--").replace('-', "_");
            let (a, b) = (key(first), key(second));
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
                message: format!("{b} and {a} set the same thing; keep one of them"),
            });
        }
        Ok(scene)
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
            break_interval,
            thermo_interval,
            break_every,
            thermo,
            scheme,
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

    /// Keys of one layer that set the same thing twice: (first, second) flag names.
    fn conflict(&self) -> Option<(&'static str, &'static str)> {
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
                "the strain rate must be finite and > 0 (to hold the box at rest, use --equilibrate TAU)",
            ));
        }
        let max_strain = self.max_strain.unwrap_or(1.0);
        if !(max_strain >= 0.0 && max_strain.is_finite()) {
            return Err(bad("--max-strain", max_strain, "must be finite and >= 0"));
        }
        if let Some((first, second)) = self.conflict() {
            return Err(SceneError::Conflict { first, second });
        }
        let (integrator, dt) = match self.scheme {
            Some(scheme) => (scheme.spec().integrator, scheme.spec().dt),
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
        let damp = positive("--damp", self.damp.unwrap_or(0.1))?;
        if integrator == crate::integrate::IntegratorKind::Gjf && !gjf_defined(dt, damp) {
            return Err(bad(
                "--damp",
                damp,
                "too small for GJF at this dt: LAMMPS's GJF divides by a = (1 - dt/(2 damp)) / (1 + dt/(2 damp)), so it needs dt < 2 damp; give a smaller --dt, or --integrator lammps (--scheme paper)",
            ));
        }
        let mu = positive("--mu", self.mu.unwrap_or(1000.0))?;
        if self.scheme == Some(Scheme::Fast) && !stable_on_any_network(dt, mu) {
            return Err(bad(
                "--mu",
                mu,
                "too stiff for the fast path's dt: dt < 2 / sqrt(9 mu) keeps it stable on every network (docs/accuracy.md); give --integrator gjf and a smaller --dt, or --scheme paper",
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
            threads,
            integrator,
            scheme: Scheme::matching(integrator, dt),
        })
    }
}

/// One of the two intervals a scene states in tau, for messages.
struct IntervalKind {
    flag: &'static str,
    steps_flag: &'static str,
    what: &'static str,
}

const BREAK: IntervalKind = IntervalKind {
    flag: "--break-interval",
    steps_flag: "--break-every",
    what: "every rupture check",
};
const THERMO: IntervalKind = IntervalKind {
    flag: "--thermo-interval",
    steps_flag: "--thermo",
    what: "every trace row",
};

/// Refuses a `dt` that does not divide every interval (tau) of `derived`, listing the
/// timesteps near it that divide them all.
fn check_whole_steps(dt: f64, derived: &[(&IntervalKind, f64)]) -> Result<(), SceneError> {
    let Some(&(kind, interval)) = derived.iter().find(|(_, i)| !divides(dt, *i)) else {
        return Ok(());
    };
    let values: Vec<f64> = derived.iter().map(|&(_, i)| i).collect();
    let fits: Vec<String> = fitting_timesteps(&values, dt)
        .iter()
        .map(|d| format!("{}", (d * 1e12).round() / 1e12))
        .collect();
    Err(SceneError::Indivisible {
        flag: kind.flag,
        steps_flag: kind.steps_flag,
        what: kind.what,
        interval,
        dt,
        ratio: format!("{:.4}", interval / dt),
        fits: fits.join(", "),
    })
}

/// Whether `interval` is a whole number (>= 1) of steps `dt`, to a relative 1e-9.
fn divides(dt: f64, interval: f64) -> bool {
    let n = interval / dt;
    n.round() >= 1.0 && (n - n.round()).abs() <= WHOLE_STEPS * n
}

/// Steps of `interval` at `dt` (a whole number when `dt` divides it; else the nearest, at
/// least 1).
pub fn steps_of(interval: f64, dt: f64) -> u64 {
    ((interval / dt).round() as u64).max(1)
}

/// Steps of the deformation to `max_strain` at `strain_rate` (1/tau) and `dt` (0 without a
/// rate), rounded to the nearest: the last step lands within dt / 2 of the intended time.
fn deformation_steps(max_strain: f64, strain_rate: f64, dt: f64) -> f64 {
    if strain_rate > 0.0 {
        (max_strain / (strain_rate * dt)).round()
    } else {
        0.0
    }
}

/// Up to two timesteps below `dt` and two above it that divide every one of `intervals` (the
/// divisors interval / k of the first one, k = 1, 2, ..., that divide the others too).
fn fitting_timesteps(intervals: &[f64], dt: f64) -> Vec<f64> {
    let fits: Vec<f64> = (1..=100_000u32)
        .map(|k| intervals[0] / k as f64)
        .filter(|&d| intervals.iter().all(|&i| divides(d, i)))
        .collect();
    // `fits` decreases: the smallest two above dt end its first part, the largest two below
    // begin its second.
    let above: Vec<f64> = fits.iter().copied().filter(|&d| d > dt).collect();
    let below = fits.iter().copied().filter(|&d| d < dt).take(2);
    let mut out: Vec<f64> = above[above.len().saturating_sub(2)..]
        .iter()
        .copied()
        .chain(below)
        .collect();
    out.sort_by(f64::total_cmp);
    out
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
    /// Worker threads for one run.
    pub threads: usize,
    /// Integrator.
    #[serde(default)]
    pub integrator: crate::integrate::IntegratorKind,
    /// The named scheme that `integrator` at `dt` is (paper, fast), if any.
    #[serde(default)]
    pub scheme: Option<Scheme>,
}

impl RunConfig {
    /// Refuses a timestep above the integrator's stability limit on the full lattice (the
    /// stiffest network: dilution cannot raise it). Runs check it unless told to try anyway.
    pub fn check_timestep(&self) -> Result<(), SceneError> {
        let friction = crate::units::friction_from_damp(self.damp);
        let limit = self.integrator.stability_limit(self.mu, friction);
        if self.dt > limit {
            return Err(SceneError::AboveStabilityLimit {
                dt: self.dt,
                limit,
                integrator: self.integrator,
                mu: self.mu,
            });
        }
        Ok(())
    }

    /// A warning when T* is at or above the melting temperature lambda^2 / 2 of a breakable
    /// scene: springs then break without strain.
    pub fn melting_warning(&self) -> Option<String> {
        let lambda = self.break_stretch?;
        let melt = crate::units::melting_tstar(lambda);
        (self.tstar >= melt).then(|| {
            format!(
                "T* = {} is at or above the melting temperature lambda^2/2 = {melt:.3e}: springs break spontaneously, without strain",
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
            scheme: Scheme::matching(integrator, dt),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_paths_validated_range_follows_the_kind_of_run() {
        let fast = Scheme::Fast.spec();
        let at = |lambda: f64| fast.validated_up_to(RunKind::Fracture { lambda });
        // The grid's top point at lambda = 0.03 is inside, the next decade's 4.5e-4 is not.
        assert!(at(0.03) >= 3e-4 && at(0.03) < 3.001e-4);
        // 2/3 of lambda^2 / 2 at the other validated stretches, held at lambda = 0.3 above.
        approx::assert_relative_eq!(at(0.3), 0.03, max_relative = 1e-8);
        assert_eq!(at(1.0), at(0.3));
        assert!(
            at(0.3) >= 2.7e-2 && at(0.1) >= 3e-3 && at(0.15) >= 6.75e-3,
            "figure 7's T* / (lambda^2 / 2) = 0.6"
        );
        assert_eq!(fast.validated_up_to(RunKind::Unbreakable), 1e-2);
        assert_eq!(fast.validated_up_to(RunKind::Modulus), 1e-2);
        assert_eq!(
            Scheme::Paper.spec().validated_up_to(RunKind::Modulus),
            f64::INFINITY
        );
    }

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

    fn scene(toml: &str) -> Scene {
        Scene::from_toml(toml, "s.toml").unwrap()
    }

    #[test]
    fn intervals_are_times_and_their_steps_follow_dt() {
        for (dt, steps) in [(0.001, 100), (0.002, 50), (0.005, 20), (0.01, 10), (0.1, 1)] {
            let c = scene(&format!("size = 8\ndt = {dt}\n")).validate().unwrap();
            assert_eq!((c.break_every, c.thermo), (steps, steps), "dt = {dt}");
            assert_eq!(
                (c.break_interval, c.thermo_interval),
                (0.1, 0.1),
                "dt = {dt}"
            );
        }
        let c = scene("size = 8\ndt = 0.01\nbreak_interval = 0.5\nthermo_interval = 0.2\n")
            .validate()
            .unwrap();
        assert_eq!((c.break_every, c.thermo), (50, 20));
        // The embedded scene too: --dt alone keeps 0.1 tau.
        let c = Scene::default_scene()
            .overlay(&Scene {
                dt: Some(0.01),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!((c.break_every, c.thermo, c.break_interval), (10, 10, 0.1));
    }

    #[test]
    fn a_dt_that_does_not_divide_an_interval_is_refused_with_the_dts_that_fit() {
        let err = scene("size = 8\ndt = 0.03\n").validate().unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(
                err,
                SceneError::Indivisible {
                    flag: "--break-interval",
                    ..
                }
            ),
            "{text}"
        );
        for fit in ["0.025", "0.033333333333", "0.05", "0.02"] {
            assert!(text.contains(fit), "{text} lacks {fit}");
        }
        assert!(
            text.contains("--dt 0.03") && text.contains("--break-every N"),
            "{text}"
        );
        // The trace interval too, and only intervals whose steps are derived.
        let err = scene("size = 8\nunbreakable = true\ndt = 0.03\n")
            .validate()
            .unwrap_err();
        assert!(
            matches!(
                err,
                SceneError::Indivisible {
                    flag: "--thermo-interval",
                    ..
                }
            ),
            "{err}"
        );
        scene("size = 8\nunbreakable = true\ndt = 0.03\nthermo = 7\n")
            .validate()
            .unwrap();
        // With a trace every 0.15 tau the fits divide both intervals: 0.05 / k, not 0.02.
        let err = scene("size = 8\ndt = 0.04\nthermo_interval = 0.15\n")
            .validate()
            .unwrap_err()
            .to_string();
        assert!(err.contains("fit: 0.016666666667, 0.025, 0.05;"), "{err}");
        // A dt above the interval.
        assert!(scene("size = 8\ndt = 0.2\n").validate().is_err());
    }

    #[test]
    fn explicit_steps_override_the_interval_and_do_not_follow_dt() {
        let c = scene("size = 8\ndt = 0.01\nbreak_every = 100\nthermo = 5\n")
            .validate()
            .unwrap();
        assert_eq!((c.break_every, c.thermo), (100, 5));
        assert!((c.break_interval - 1.0).abs() < 1e-12 && (c.thermo_interval - 0.05).abs() < 1e-12);
        // Flags over a file: the upper layer's form wins, whichever it is.
        let file = scene("size = 8\nbreak_every = 100\n");
        let c = file
            .clone()
            .overlay(&Scene {
                break_interval: Some(0.2),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(c.break_every, 200);
        let file = scene("size = 8\nbreak_interval = 0.2\n");
        let c = file
            .overlay(&Scene {
                break_every: Some(7),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(c.break_every, 7);
    }

    #[test]
    fn a_step_count_and_an_interval_of_one_thing_in_one_file_are_refused() {
        let err = Scene::from_toml(
            "size = 8\nbreak_every = 100\nbreak_interval = 0.1\n",
            "s.toml",
        )
        .unwrap_err();
        assert!(matches!(err, SceneError::File { line: 3, .. }), "{err}");
        let err =
            Scene::from_toml("size = 8\nscheme = \"fast\"\ndt = 0.001\n", "s.toml").unwrap_err();
        assert!(
            matches!(err, SceneError::File { line: 3, .. })
                && err.to_string().contains("dt and scheme"),
            "{err}"
        );
        let both = Scene {
            thermo: Some(10),
            thermo_interval: Some(0.1),
            ..Default::default()
        };
        assert!(matches!(
            both.validate(),
            Err(SceneError::Conflict {
                first: "--thermo",
                ..
            })
        ));
    }

    #[test]
    fn schemes_select_integrator_and_dt_and_a_lower_layers_scheme_can_be_refined() {
        use crate::integrate::IntegratorKind;
        let c = Scene::default_scene()
            .overlay(&Scene {
                scheme: Some(Scheme::Fast),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(
            (c.integrator, c.dt, c.scheme),
            (FAST_SCHEME.integrator, FAST_SCHEME.dt, Some(Scheme::Fast))
        );
        assert_eq!(
            c.break_every,
            (DEFAULT_BREAK_INTERVAL / FAST_SCHEME.dt).round() as u64
        );
        let c = Scene::default_scene().validate().unwrap();
        assert_eq!(
            (c.integrator, c.dt, c.scheme),
            (IntegratorKind::Lammps, 0.001, Some(Scheme::Paper))
        );
        // A file's scheme, refined by a flag: the scheme's integrator at the flag's dt, unnamed.
        let c = scene("size = 8\nscheme = \"fast\"\n")
            .overlay(&Scene {
                dt: Some(0.005),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(
            (c.integrator, c.dt, c.scheme, c.break_every),
            (IntegratorKind::Gjf, 0.005, None, 20)
        );
        // An integrator and dt that are a scheme's are named as that scheme.
        let c = scene(&format!(
            "size = 8\nintegrator = \"gjf\"\ndt = {}\n",
            FAST_SCHEME.dt
        ))
        .validate()
        .unwrap();
        assert_eq!(c.scheme, Some(Scheme::Fast));
        let clash = Scene {
            scheme: Some(Scheme::Fast),
            integrator: Some(IntegratorKind::Baoab),
            ..Default::default()
        };
        assert!(matches!(
            clash.validate(),
            Err(SceneError::Conflict {
                first: "--scheme",
                second: "--integrator"
            })
        ));
    }

    #[test]
    fn gjf_needs_dt_below_twice_the_damping_time_and_the_fast_path_a_stable_mu() {
        let err = scene("size = 8\nscheme = \"fast\"\ndamp = 0.01\n")
            .validate()
            .unwrap_err();
        assert!(
            err.to_string().contains("--damp") && err.to_string().contains("dt < 2 damp"),
            "{err}"
        );
        assert!(scene("size = 8\nscheme = \"fast\"\ndamp = 0.03\n")
            .validate()
            .is_ok());
        assert!(
            scene("size = 8\nintegrator = \"gjf\"\ndt = 0.005\ndamp = 0.01\n")
                .validate()
                .is_ok()
        );
        // The paper's scheme has no such limit.
        assert!(scene("size = 8\ndamp = 0.0004\n").validate().is_ok());
        // The fast path refuses a mu at which dt = 0.02 exceeds the bound of every network.
        assert!(
            stable_on_any_network(FAST_SCHEME.dt, 1000.0)
                && !stable_on_any_network(FAST_SCHEME.dt, 1200.0)
        );
        let err = scene("size = 8\nscheme = \"fast\"\nmu = 1200.0\n")
            .validate()
            .unwrap_err();
        assert!(err.to_string().contains("--mu"), "{err}");
        assert!(
            scene("size = 8\nintegrator = \"gjf\"\ndt = 0.01\nmu = 1200.0\n")
                .validate()
                .is_ok()
        );
    }

    #[test]
    fn at_timestep_keeps_every_time_in_tau() {
        use crate::integrate::IntegratorKind;
        let paper = scene("size = 8\nequilibrate = 2.0\nerate = 0.01\nmax_strain = 0.1\n")
            .validate()
            .unwrap();
        let gjf = paper.at_timestep(IntegratorKind::Gjf, 0.01).unwrap();
        assert_eq!(
            (
                gjf.break_every,
                gjf.thermo,
                gjf.equilibrate_steps,
                gjf.deform_steps
            ),
            (10, 10, 200, 1000)
        );
        assert_eq!(
            (gjf.break_interval, gjf.thermo_interval, gjf.scheme),
            (0.1, 0.1, None)
        );
        // At the fast path's integrator and dt the scene is named the fast scheme.
        let fast = paper
            .at_timestep(FAST_SCHEME.integrator, FAST_SCHEME.dt)
            .unwrap();
        let steps = |tau: f64| (tau / FAST_SCHEME.dt).round() as u64;
        assert_eq!(
            (
                fast.break_every,
                fast.thermo,
                fast.equilibrate_steps,
                fast.deform_steps
            ),
            (steps(0.1), steps(0.1), steps(2.0), steps(10.0))
        );
        assert_eq!(fast.scheme, Some(Scheme::Fast));
        assert_eq!(
            fast.at_timestep(IntegratorKind::Lammps, 0.001).unwrap(),
            paper
        );
        assert!(matches!(
            paper.at_timestep(IntegratorKind::Gjf, 0.03),
            Err(SceneError::Indivisible { .. })
        ));
        // Explicit steps become their time, which then follows dt.
        let literal = scene("size = 8\nbreak_every = 50\n").validate().unwrap();
        assert_eq!(
            literal
                .at_timestep(IntegratorKind::Gjf, 0.01)
                .unwrap()
                .break_every,
            5
        );
    }

    #[test]
    fn run_configs_without_intervals_or_scheme_still_read() {
        let mut json = serde_json::to_value(Scene::default_scene().validate().unwrap()).unwrap();
        for key in ["break_interval", "thermo_interval", "scheme"] {
            json.as_object_mut().unwrap().remove(key);
        }
        let old: RunConfig = serde_json::from_value(json).unwrap();
        assert_eq!(
            (old.break_every, old.break_interval, old.scheme),
            (100, 0.0, None)
        );
        // A config read that way still moves to another dt by its steps.
        assert_eq!(
            old.at_timestep(crate::integrate::IntegratorKind::Gjf, 0.01)
                .unwrap()
                .break_every,
            10
        );
    }

    #[test]
    fn a_lattice_too_large_for_the_machine_is_refused_with_the_estimate() {
        let err = check_lattice_fits(20_000, 0.65, Some(24e9)).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("--size 20000") && text.contains("GB") && text.contains("24.000 GB"),
            "{text}"
        );
        // More nodes than a 32-bit index: refused whatever the memory.
        assert!(check_lattice_fits(1_000_000, 0.65, None).is_err());
        assert!(check_lattice_fits(1024, 0.65, Some(24e9)).is_ok());
        assert!(check_lattice_fits(1024, 0.65, None).is_ok());
    }

    #[test]
    fn a_zero_strain_rate_is_refused_rather_than_running_no_deformation() {
        let err = Scene {
            erate: Some(0.0),
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert!(
            err.to_string().starts_with("--erate 0:") && err.to_string().contains("--equilibrate"),
            "{err}"
        );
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
