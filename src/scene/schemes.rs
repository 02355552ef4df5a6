//! The named schemes: `paper` (LAMMPS's fix nve + fix langevin at dt = 0.001 tau, the
//! reference) and `fast` (GJF at dt = 0.02 tau, 0.01 tau against a strong friction, the
//! validated fast path), what validated each and up to which T*, and the stability rules behind
//! them.

use serde::{Deserialize, Serialize};

/// A named pair of integrator and timestep: `paper` (what LAMMPS users compare with) or `fast`
/// (the validated large-step path). [`Scheme::spec`] holds the values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// The paper's scheme: LAMMPS's fix nve + fix langevin at dt = 0.001 tau (the mirror).
    Paper,
    /// The validated fast path: GJF at dt = 0.02 tau, 0.01 tau below damp = 0.02 tau
    /// ([`FAST_SCHEME`], docs/accuracy.md).
    Fast,
}

/// What a [`Scheme`] selects, and what says it gives the paper's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchemeSpec {
    /// Its name in scene files and on the command line.
    pub name: &'static str,
    /// Integrator.
    pub integrator: crate::integrate::IntegratorKind,
    /// Timestep (tau) at the paper's friction (damp = 0.1 tau); [`SchemeSpec::dt_at`] gives the
    /// one at any damp.
    pub dt: f64,
    /// The smaller timesteps (tau) it falls back to, largest first, when `dt` would take a
    /// larger step against the friction than validated (`max_damping_step`).
    pub smaller_dts: &'static [f64],
    /// The largest dt / (2 damp) at which it is validated (the friction's share of one step:
    /// GJF's a = (1 - g) / (1 + g) with g = dt / (2 damp) must stay above 0); infinite for a
    /// scheme whose step does not depend on the friction.
    pub max_damping_step: f64,
    /// Whether its step must be stable on every network of the scene's springs (a large-step
    /// scheme: a stiffer spring makes it take a smaller step of `smaller_dts`).
    pub stable_on_every_network: bool,
    /// LAMMPS bond coefficients K besides mu / 2 at which it was validated (at mu = 1000).
    pub validated_bond_coeffs: &'static [f64],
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
    /// The timestep (tau) this scheme takes at Langevin damping time `damp` (tau) with springs
    /// of force constant `force_constant` (2 K, energy / length^2): the largest of `dt` and
    /// `smaller_dts` whose dt / (2 damp) is at most `max_damping_step` and, for a scheme that
    /// needs it, that is stable on every network ([`stable_on_any_network`]); `None` if none is.
    pub fn dt_at(&self, damp: f64, force_constant: f64) -> Option<f64> {
        std::iter::once(self.dt)
            .chain(self.smaller_dts.iter().copied())
            .filter(|dt| {
                !self.stable_on_every_network || stable_on_any_network(*dt, force_constant)
            })
            .find(|dt| dt / (2.0 * damp) <= self.max_damping_step * (1.0 + 1e-9))
    }

    /// The timestep at damping time `damp` whatever the springs: [`SchemeSpec::dt_at`] on the
    /// friction's rule alone (`None`: the friction is stronger than validated).
    pub fn dt_at_friction(&self, damp: f64) -> Option<f64> {
        self.dt_at(damp, 0.0)
    }

    /// Whether `force_constant` (2 K) is one the scheme was validated at: the scene's default
    /// spring (mu) or one of `validated_bond_coeffs`.
    pub fn validated_at_force_constant(&self, force_constant: f64, mu: f64) -> bool {
        force_constant == mu
            || self
                .validated_bond_coeffs
                .iter()
                .any(|k| 2.0 * k == force_constant)
    }

    /// The smallest damping time (tau) at which the scheme has a validated step.
    pub fn min_damp(&self) -> f64 {
        let smallest = self.smaller_dts.iter().copied().fold(self.dt, f64::min);
        smallest / (2.0 * self.max_damping_step)
    }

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
    smaller_dts: &[],
    max_damping_step: f64::INFINITY,
    stable_on_every_network: false,
    validated_bond_coeffs: &[],
    validated_by: "the reference: the paper's settings; serial LAMMPS follows it to 1e-8 \
        (tests/lammps_mirror.rs)",
    max_validated_tstar_modulus: f64::INFINITY,
    max_validated_melting_fraction: f64::INFINITY,
    max_validated_lambda: f64::INFINITY,
    max_validated_tstar_unbreakable: f64::INFINITY,
};

/// The validated fast path: GJF at dt = 0.02 tau (20x fewer steps than the paper's scheme),
/// rupture checks and trace rows every 0.1 tau (5 steps) as in the paper; against a friction
/// stronger than damp = 0.02 tau (figure S4's damp = 0.01), dt = 0.01 tau (10 steps per
/// interval), validated down to damp = 0.01 tau. Validated by
/// `springnet accuracy --grid` against the paper's scheme at dt = 0.001 (peak stress, phi_p and
/// failure strain over T* = 1e-7 ... 3e-4 and p = 0.55 ... 0.9 at L = 16, 32 networks per point:
/// docs/accuracy.md, "The fast path"; unbreakable: the stress at 10 to 100 % strain over
/// T* = 1e-8 ... 1e-2 and p = 0.56 ... 0.9, "Unbreakable networks"; the linear modulus protocol: E and
/// Gamma_mech over T* = 1e-8 ... 1e-2, "The linear modulus protocol"), and against LAMMPS's own default scheme in
/// `springnet crosscheck --lammps-integrator lammps --lammps-dt 0.001` (docs/crosscheck.md,
/// reference_data/crosscheck_L128_T1e-4). Its step is stable on every network of the triangular
/// lattice ([`stable_on_any_network`]): dt = 0.02 at mu = 1000, dt = 0.01 for a stiffer spring
/// (K = 1000, validated on the fracture grid: docs/accuracy.md, "The spring constant K = 1000").
/// The one place these values live.
pub const FAST_SCHEME: SchemeSpec = SchemeSpec {
    name: "fast",
    integrator: crate::integrate::IntegratorKind::Gjf,
    dt: 0.02,
    // damp = 0.01 (figure S4's zeta = 100) at dt = 0.01, g = 0.5: docs/accuracy.md, "Other
    // frictions" (dt = 0.0125, g = 0.625, differs there). Below damp = 0.02, dt = 0.02 would take
    // a larger g than validated.
    smaller_dts: &[0.01],
    max_damping_step: 0.5,
    stable_on_every_network: true,
    // K = 1000 (force constant 2000), where dt = 0.02 is not stable on every network and the
    // fast path takes dt = 0.01: docs/accuracy.md, "The spring constant K = 1000".
    validated_bond_coeffs: &[1000.0],
    validated_by: "docs/accuracy.md, \"The fast path\": springnet accuracy --grid against the \
        paper's scheme at dt = 0.001 (peak stress, phi_p, failure strain; T* = 1e-7 ... 3e-4, p = \
        0.55 ... 0.9, L = 16, 32 networks per point; lambda = 0.1, 0.15, 0.3 up to 2/3 of \
        lambda^2 / 2; unbreakable: the stress along the curve, T* = 1e-8 ... 1e-2; the modulus \
        protocol's E and Gamma_mech, T* = 1e-8 ... 1e-2, 12 networks per point; the frictions \
        damp = 0.03 ... 1 at dt = 0.02 and damp = 0.01 at dt = 0.01, T* = 1e-9 and 1e-5, erate \
        0.001, \"Other frictions\"); docs/crosscheck.md and reference_data/crosscheck_L128_T1e-4, crosscheck_L128_T1e-5 \
        against LAMMPS",
    // The modulus grid: E and Gamma_mech over T* = 1e-8 ... 1e-2, p = 0.55 ... 0.9 (docs/accuracy.md,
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

    /// The named scheme that `integrator` at `dt` is at damping time `damp` (tau) with springs
    /// of force constant `force_constant` (2 K), if any.
    pub fn matching(
        integrator: crate::integrate::IntegratorKind,
        dt: f64,
        damp: f64,
        force_constant: f64,
    ) -> Option<Scheme> {
        [Scheme::Paper, Scheme::Fast].into_iter().find(|s| {
            s.spec().integrator == integrator && s.spec().dt_at(damp, force_constant) == Some(dt)
        })
    }
}
