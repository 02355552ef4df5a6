//! Reduced Lennard-Jones units and the conventions shared by the native solver and the LAMMPS decks.
//!
//! Length is measured in rest lengths l0 = 1, mass in node masses m = 1, energy in units of the
//! energy scale (kB = 1), time in tau = sqrt(m l0^2 / energy). The spring constant mu is in
//! energy / length^2; LAMMPS's `bond_style harmonic` writes the energy as K (r - r0)^2, so it takes
//! K = mu / 2. The reduced temperature is T* = kT / (mu l0^2).

/// Rest length l0 of every spring (length unit).
pub const REST_LENGTH: f64 = 1.0;

/// Node mass m (mass unit).
pub const MASS: f64 = 1.0;

/// Spacing between lattice rows of the triangular lattice, sqrt(3)/2 l0.
pub const ROW_SPACING: f64 = 0.866_025_403_784_438_6;

/// LAMMPS `bond_style harmonic` coefficient K for a spring constant mu: E = K (r - r0)^2 = mu/2 (r - r0)^2.
pub fn lammps_bond_k(mu: f64) -> f64 {
    mu / 2.0
}

/// Thermal energy kT (energy units) for a reduced temperature T* = kT / (mu l0^2).
pub fn kt_from_tstar(tstar: f64, mu: f64) -> f64 {
    tstar * mu * REST_LENGTH * REST_LENGTH
}

/// Friction coefficient gamma = m / damp (mass / time); LAMMPS's `fix langevin` takes damp.
pub fn friction_from_damp(damp: f64) -> f64 {
    MASS / damp
}

/// Reduced melting temperature T*_melt = lambda^2 / 2: above it springs break spontaneously.
pub fn melting_tstar(break_stretch: f64) -> f64 {
    break_stretch * break_stretch / 2.0
}

/// Largest stable velocity-Verlet timestep 2 / omega_max for the triangular lattice, where
/// omega_max^2 = 6 mu / m (full lattice; dilution cannot raise it).
pub fn verlet_stability_limit(mu: f64) -> f64 {
    2.0 / (6.0 * mu / MASS).sqrt()
}
