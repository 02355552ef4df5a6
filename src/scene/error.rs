//! Why a scene cannot run: each variant names the flag or scene key, the value and the fix.

use thiserror::Error;

/// A scene that cannot run.
#[derive(Debug, Error, PartialEq)]
pub enum SceneError {
    #[error("{file}:{line}: {message}")]
    File {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{origin}: {message}")]
    Keys { origin: String, message: String },
    #[error("--size {size}: the network of {nodes} nodes needs about {} of memory, more than this \
        machine has available ({}); use a smaller --size", gigabytes(*needed), gigabytes(*available))]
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
    #[error(
        "--damp {damp}: below the {scheme} scheme's smallest validated damping time, {min_damp} \
            tau (docs/accuracy.md, \"Other frictions\"); give --scheme paper, or --integrator \
            and a --dt of your own"
    )]
    BelowSchemesFriction {
        damp: f64,
        scheme: &'static str,
        min_damp: f64,
    },
    #[error(
        "--noise-seed {seed} (scene key noise_seed): {study} gives each of its networks the \
         noise seed derived from its own network seed, so one noise seed would not be used; \
         leave it out, or run one network (`springnet run`)"
    )]
    NoiseSeedPerNetwork { seed: u64, study: &'static str },
    #[error(
        "protocol aqs: {study} studies Langevin dynamics; run the quasi-static protocol with \
         `springnet run`, `sweep` or `lammps` (its LAMMPS deck: `springnet deck --protocol aqs`)"
    )]
    QuasistaticStudy { study: &'static str },
    #[error("{first} and {second} set the same thing; give one of them")]
    Conflict {
        first: &'static str,
        second: &'static str,
    },
    #[error(
        "--dt {dt}: above the stability limit {limit:.4} tau of the {integrator:?} integrator on \
            this network (mu = {mu}, omega_max^2 = 6 mu / m); use a smaller --dt, or --force to \
            try anyway"
    )]
    AboveStabilityLimit {
        dt: f64,
        limit: f64,
        integrator: crate::integrate::IntegratorKind,
        mu: f64,
    },
}

/// Bytes as "12.3 GB".
pub(super) fn gigabytes(bytes: f64) -> String {
    format!("{:.3} GB", bytes / 1e9)
}

pub(super) fn bad(flag: &'static str, value: impl ToString, why: &'static str) -> SceneError {
    SceneError::Value {
        flag,
        value: value.to_string(),
        why,
    }
}
