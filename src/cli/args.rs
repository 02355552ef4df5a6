//! Command-line flags, mirrored one to one from the scene fields; [`SceneArgs::scene`] layers
//! them over the scene file (or the embedded default scene).

use clap::Args;
use springnet::scene::{NoiseKind, Scene, SceneError};
use std::path::PathBuf;

/// Scene flags shared by every command that runs or writes a scene.
#[derive(Args, Debug, Clone, Default, PartialEq)]
pub struct SceneArgs {
    /// Scene file (TOML); flags override it. Default: the embedded figure-1(b) scene.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Nodes per side L of the L x L triangular lattice (even, >= 4) [default: 128].
    #[arg(long, value_name = "L", allow_hyphen_values = true)]
    pub size: Option<usize>,
    /// Probability that each lattice bond is kept [default: 0.65].
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    pub p: Option<f64>,
    /// Reduced temperature T* = kT / (mu l0^2) [default: 1e-4].
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub tstar: Option<f64>,
    /// Rupture stretch: bonds break beyond l0 + lambda [default: 0.03].
    #[arg(
        long,
        value_name = "X",
        allow_hyphen_values = true,
        conflicts_with = "unbreakable"
    )]
    pub lambda: Option<f64>,
    /// No rupture (non-linear elasticity).
    #[arg(long)]
    pub unbreakable: bool,
    /// Engineering strain rate along y, 1/tau [default: 0.001].
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub erate: Option<f64>,
    /// Final strain (Ly - Ly0) / Ly0 [default: 1.0].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub max_strain: Option<f64>,
    /// Equilibration at the rest box before pulling, tau [default: 50].
    #[arg(long, value_name = "TAU", allow_hyphen_values = true)]
    pub equilibrate: Option<f64>,
    /// Timestep, tau [default: 0.001, or the --scheme's]. Must divide --break-interval and
    /// --thermo-interval; changing it keeps every time of the scene (intervals, equilibration,
    /// deformation) in tau. Over a scene file's `scheme` it replaces the scheme's dt.
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Langevin damping time m/gamma, tau [default: 0.1].
    #[arg(long, value_name = "D", allow_hyphen_values = true)]
    pub damp: Option<f64>,
    /// Spring constant mu [default: 1000]: the unit of the stress and of T* = kT / mu.
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    pub mu: Option<f64>,
    /// LAMMPS's bond_coeff K of the scene's spring, E = K (r - r0)^2, force constant 2 K
    /// [default: mu / 2]; mu stays the unit of stress and T*. A data file's Bond Coeffs win.
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub bond_coeff: Option<f64>,
    /// Time between rupture checks, tau [default: 0.1, the paper's 100 steps at dt = 0.001];
    /// the step count is interval / dt, and a --dt that does not divide it is refused.
    #[arg(
        long,
        value_name = "TAU",
        allow_hyphen_values = true,
        conflicts_with = "break_every"
    )]
    pub break_interval: Option<f64>,
    /// Time between trace rows, tau [default: 0.1]; the step count is interval / dt.
    #[arg(
        long,
        value_name = "TAU",
        allow_hyphen_values = true,
        conflicts_with = "thermo"
    )]
    pub thermo_interval: Option<f64>,
    /// Steps between rupture checks, as LAMMPS's bond/break Nevery: an explicit override of
    /// --break-interval that does not follow --dt (LAMMPS-literal scenes); not together with
    /// --break-interval (over a scene file's break_interval it replaces it, and vice versa).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub break_every: Option<u64>,
    /// Steps between trace rows: an explicit override of --thermo-interval that does not follow
    /// --dt; not together with --thermo-interval.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub thermo: Option<u64>,
    /// Network seed [default: 1].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub seed: Option<u64>,
    /// Thermal-noise seed, 1..=900000000 [default: derived from --seed].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub noise_seed: Option<u64>,
    /// Noise generator: fast (default) or lammps (LAMMPS's RanMars, for exact agreement).
    #[arg(long, value_enum)]
    pub noise: Option<NoiseKind>,
    /// Stop once the network no longer percolates in y [default scene: on].
    #[arg(long, conflicts_with = "full_strain")]
    pub until_failure: bool,
    /// Run to --max-strain even after failure.
    #[arg(long)]
    pub full_strain: bool,
    /// Rupture checks during the equilibration too (by default bonds break only once the
    /// deformation starts). Bonds broken then are in broken.csv at negative steps (step 0 is the
    /// start of the deformation), strain 0.
    #[arg(long)]
    pub break_during_equilibration: bool,
    /// Worker threads for one run [default: 1]. The trace does not depend on the count; worth it
    /// from about L = 256. `--noise lammps` (the exact mirror) always runs on one thread.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Integrator: lammps (the mirror, default), gjf, baoab, bd (overdamped). Over a scene
    /// file's `scheme` it replaces the scheme's integrator.
    #[arg(long, value_enum)]
    pub integrator: Option<springnet::integrate::IntegratorKind>,
    /// Integrator and timestep by name: paper (lammps at dt = 0.001, the default: what LAMMPS
    /// users compare with) or fast (gjf at dt = 0.02, 0.01 below damp = 0.02; the validated
    /// fast path: docs/accuracy.md).
    /// Not together with --integrator or --dt (to refine a scheme, give those two instead).
    #[arg(long, value_enum, conflicts_with_all = ["integrator", "dt"])]
    pub scheme: Option<springnet::scene::Scheme>,
    /// Where each bond's rest length r0 comes from: coeffs (its type's Bond Coeffs r0, else
    /// l0 = 1; the default) or initial (its length in the --network data file: a network at
    /// rest as built). Per-type rupture stretches are a scene table, [break_stretch_by_type].
    #[arg(long, value_enum, value_name = "FROM")]
    pub rest_length: Option<springnet::scene::RestLength>,
    /// The scene's protocol, set by the commands that take `--protocol` ([`ProtocolFlag`]; `deck`'s
    /// own `--protocol` names its deck).
    #[arg(skip)]
    pub protocol: Option<springnet::scene::ProtocolKind>,
    /// AQS: strain added per step [default: 1e-3].
    #[arg(long, value_name = "STRAIN", allow_hyphen_values = true)]
    pub aqs_strain_step: Option<f64>,
    /// AQS: FIRE stops when no node feels a force above this, energy / length [default: 1e-4].
    #[arg(long, value_name = "FORCE", allow_hyphen_values = true)]
    pub fire_force_tolerance: Option<f64>,
}

/// `--protocol` of the commands that run a scene (run, sweep, lammps).
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct ProtocolFlag {
    /// The protocol: dynamics (Langevin dynamics at --erate, the paper's; the default) or aqs
    /// (athermal quasi-static: strain steps of --aqs-strain-step, each followed by a FIRE
    /// minimisation to --fire-force-tolerance and the rupture rule; needs --tstar 0).
    #[arg(long, value_enum, value_name = "NAME")]
    pub protocol: Option<springnet::scene::ProtocolKind>,
}

impl SceneArgs {
    /// These flags with `--protocol` laid over them.
    pub fn with(&self, protocol: &ProtocolFlag) -> SceneArgs {
        SceneArgs {
            protocol: protocol.protocol.or(self.protocol),
            ..self.clone()
        }
    }

    /// The scene file (or the embedded default) with the flags laid over it.
    pub fn scene(&self) -> Result<Scene, SceneError> {
        let base = match &self.scene {
            Some(path) => Scene::from_file(path)?,
            None => Scene::default_scene(),
        };
        let flags = Scene {
            size: self.size,
            p: self.p,
            tstar: self.tstar,
            lambda: self.lambda,
            unbreakable: self.unbreakable.then_some(true),
            erate: self.erate,
            max_strain: self.max_strain,
            equilibrate: self.equilibrate,
            dt: self.dt,
            damp: self.damp,
            mu: self.mu,
            bond_coeff: self.bond_coeff,
            break_interval: self.break_interval,
            thermo_interval: self.thermo_interval,
            break_every: self.break_every,
            thermo: self.thermo,
            scheme: self.scheme,
            seed: self.seed,
            noise_seed: self.noise_seed,
            noise: self.noise,
            until_failure: if self.until_failure {
                Some(true)
            } else if self.full_strain {
                Some(false)
            } else {
                None
            },
            break_during_equilibration: self.break_during_equilibration.then_some(true),
            threads: self.threads,
            integrator: self.integrator,
            break_stretch_by_type: None,
            rest_length: self.rest_length,
            protocol: self.protocol,
            aqs_strain_step: self.aqs_strain_step,
            fire_force_tolerance: self.fire_force_tolerance,
        };
        Ok(base.overlay(&flags))
    }
}

/// A percentage above 0 (`--resolve PCT`).
pub fn percent(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!(
            "'{text}' is not a percentage above 0 (e.g. 2 for 2 %)"
        )),
    }
}
