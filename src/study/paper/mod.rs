//! The paper's figures as grids of runs: for each figure that `springnet reproduce` makes, the
//! sizes, bond probabilities, rupture stretch, temperatures, protocol and networks per point that
//! its caption and the methods section state (Tauber, Kok, van der Gucht, Dussi). Where the paper
//! states no list (most T* and p lists), the grid spans the range its text names, on the points
//! the text singles out; each [`Part`] says which values are the paper's and which are ours.
//!
//! Methods common to every figure (section 2): L x L periodic triangular lattice, mu = 1000,
//! zeta = 10 (LAMMPS damp 0.1), dt = 0.001 tau, rupture checks every 0.1 tau, strain rate
//! 0.001 / tau with Lx fixed, 50 tau of equilibration before the deformation, runs up to 100 %
//! strain; the linear modulus from 100 tau + 1900 tau at 0 % and 1.5 % strain.

pub mod estimate;
pub mod jobs;
pub mod layout;
pub mod run;

use crate::scene::Scheme;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A figure that cannot be made as asked.
#[derive(Debug, Error, PartialEq)]
pub enum PaperError {
    /// `--p-values` names a p the figure's grid does not have.
    #[error("--p-values: p = {missing} is not in this figure's grid (p = {grid})")]
    NotInGrid {
        /// The p asked for.
        missing: f64,
        /// The grid's p, comma-separated.
        grid: String,
    },
    /// A scale that makes no runs.
    #[error("--seeds must be at least 1 and --sizes even and at least 4")]
    BadScale,
    /// A spring coefficient that is no spring.
    #[error("--bond-coeff {0}: must be finite and > 0")]
    BadBondCoeff(f64),
    /// LAMMPS's flags for runs on the native solver.
    #[error("--np and --lmp are for --engine lammps; native runs take --jobs")]
    LammpsFlagsForNative,
    /// `--protocol aqs` for a figure that draws nothing against a quasi-static reference.
    #[error(
        "--protocol aqs: {0} draws nothing against the athermal reference; only macro \
         (figure 4(d)) draws the quasi-static one"
    )]
    NoQuasistaticReference(String),
    /// `--protocol aqs` in LAMMPS, whose `fix bond/break` does not act inside `minimize`.
    #[error(
        "--protocol aqs with --engine lammps: LAMMPS breaks no bond inside minimize, so the \
         quasi-static fracture runs are native only"
    )]
    QuasistaticInLammps,
}

/// A figure of the paper, in its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Figure {
    /// Figure 2: E(p) and E(T*) with power-law fits, Gamma_mech(p) at 1.5 % strain.
    Linear,
    /// Figure 3: unbreakable p = 0.56, stress-strain, Gamma(strain), sigma / sigma_ath.
    Nonlinear,
    /// Figure 4: fracture stress-strain at p = 0.65 and 0.90, sigma_p(T*), sigma_p / sigma_p,ath(p).
    Macro,
    /// Figure 5: phi(strain), phi_p(T*), the broken fraction after the peak.
    Damage,
    /// Figure 6: the broken bonds before and after the peak, drawn on the rest lattice.
    Patterns,
    /// Figure 7: sigma_p and Delta sigma_max against L, sigma_p_inf / sigma_p_inf,ath, L_min.
    Size,
    /// Figure 8: excess kurtosis kappa_e(strain) and kappa_max, kappa_min against T*.
    Heterogeneity,
    /// Supplement figure S4: strain rate and friction.
    Driving,
}

/// How the runs of a part are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// Extension until the network fails (rupture every 0.1 tau).
    Fracture,
    /// Extension to 100 % strain with rupture switched off.
    Unbreakable,
    /// The linear modulus protocol on the pruned network (`springnet modulus`).
    Modulus,
    /// Athermal quasi-static fracture at T* = 0 (`--protocol aqs`, the scene's default strain
    /// step and FIRE tolerance): the second athermal reference of figure 4(d).
    Aqs,
}

/// One grid of runs: every combination of the lists, `seeds` networks each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// Protocol of every run.
    pub protocol: Protocol,
    /// Lattice sizes L.
    pub sizes: Vec<usize>,
    /// Bond probabilities p.
    pub p: Vec<f64>,
    /// Reduced temperatures T*.
    pub tstar: Vec<f64>,
    /// Rupture stretch lambda (length); `None` for the unbreakable and modulus protocols.
    pub lambda: Option<f64>,
    /// Networks per grid point (seeds 1, 2, ...).
    pub seeds: u64,
    /// Engineering strain rate (1 / tau).
    pub strain_rate: f64,
    /// Langevin damping time (tau); friction zeta = 1 / damp.
    pub damp: f64,
    /// What the paper states for this part, and what is our reading where it states nothing.
    pub source: String,
}

/// The paper's strain rate (1 / tau) and damping time (tau), those of every figure but the
/// supplement's driving one.
pub const RATE: f64 = 0.001;
pub const DAMP: f64 = 0.1;

/// T* of the fracture figures at lambda = 0.03, from the athermal plateau to near melting
/// (lambda^2 / 2 = 4.5e-4); the paper names 1e-7, 5e-5 and 1e-4 and the plateau below 1e-6.
const FRACTURE_TSTARS: [f64; 7] = [1e-7, 1e-6, 1e-5, 5e-5, 1e-4, 2e-4, 3e-4];

/// p of figures 4(c), 4(d), 5(c), 5(d): "a range of dilution factors p = 0.50-0.90", finer
/// around the isostatic point p ~ 0.66 where 4(d) rises sharply.
const FRACTURE_PS: [f64; 11] = [
    0.50, 0.55, 0.60, 0.62, 0.65, 0.68, 0.70, 0.75, 0.80, 0.85, 0.90,
];

/// Decades of T* of figures 2 and 3 (the text names 1e-8, 1e-6, 1e-4, 1e-3, 1e-2).
const DECADES: [f64; 7] = [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2];

/// The fracture runs that figures 4, 5, 6 and 8 share: L = 128, lambda = 0.03.
fn fracture_l128() -> Part {
    Part {
        protocol: Protocol::Fracture,
        sizes: vec![128],
        p: FRACTURE_PS.to_vec(),
        tstar: FRACTURE_TSTARS.to_vec(),
        lambda: Some(0.03),
        seeds: 60,
        strain_rate: RATE,
        damp: DAMP,
        source: "Figs 4, 5: L = 128, lambda = 0.03, 'at least 60 independent configurations' (4c, 5c), 'p = 0.50-0.90'; \
                 our reading: the p and T* lists (not stated)"
            .into(),
    }
}

/// The quasi-static reference of the fracture parts among `parts` (`reproduce --protocol aqs`):
/// one AQS part at T* = 0 per (sizes, p, lambda, networks), in their order. A quasi-static run
/// has no strain rate and no friction: every reference carries the paper's, so that parts
/// differing only in those share one.
pub fn quasistatic_references(parts: &[Part]) -> Vec<Part> {
    let mut out: Vec<Part> = Vec::new();
    for part in parts.iter().filter(|p| p.protocol == Protocol::Fracture) {
        let reference = Part {
            protocol: Protocol::Aqs,
            tstar: vec![0.0],
            strain_rate: RATE,
            damp: DAMP,
            source:
                "the athermal reference as quasi-static fracture (AQS: strain steps, FIRE, the \
                     rupture rule one bond at a time), the protocol of the athermal studies the \
                     paper builds on; not in the paper"
                    .into(),
            ..part.clone()
        };
        if !out.contains(&reference) {
            out.push(reference);
        }
    }
    out
}

impl Figure {
    /// Every figure, in the paper's order.
    pub const ALL: [Figure; 8] = [
        Figure::Linear,
        Figure::Nonlinear,
        Figure::Macro,
        Figure::Damage,
        Figure::Patterns,
        Figure::Size,
        Figure::Heterogeneity,
        Figure::Driving,
    ];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Linear => "linear",
            Figure::Nonlinear => "nonlinear",
            Figure::Macro => "macro",
            Figure::Damage => "damage",
            Figure::Patterns => "patterns",
            Figure::Size => "size",
            Figure::Heterogeneity => "heterogeneity",
            Figure::Driving => "driving",
        }
    }

    /// The bond-extension maps and histograms of figure 8(a-d): the first network at these T*,
    /// at this strain (the caption's 10 %).
    pub const HETEROGENEITY_MAPS: ([f64; 2], f64) = ([1e-7, 5e-5], 0.1);

    /// The p of figure 2(b), E against T* with its power laws: "below, around, and above the
    /// isostatic point" (the legend's 0.55, 0.62, 0.70, as the text quotes them).
    pub const LINEAR_PANEL_B: [f64; 3] = [0.55, 0.62, 0.70];

    /// Its number in the paper ("S4" in the supplement).
    pub fn number(self) -> &'static str {
        match self {
            Figure::Linear => "2",
            Figure::Nonlinear => "3",
            Figure::Macro => "4",
            Figure::Damage => "5",
            Figure::Patterns => "6",
            Figure::Size => "7",
            Figure::Heterogeneity => "8",
            Figure::Driving => "S4",
        }
    }

    /// The runs the figure needs, at the paper's scale.
    pub fn parts(self) -> Vec<Part> {
        match self {
            Figure::Linear => vec![Part {
                protocol: Protocol::Modulus,
                sizes: vec![128],
                p: vec![0.55, 0.58, 0.60, 0.62, 0.64, 0.66, 0.68, 0.70, 0.75, 0.80, 0.90],
                tstar: DECADES.to_vec(),
                lambda: None,
                seeds: 10,
                strain_rate: RATE,
                damp: DAMP,
                source: "Fig 2: L = 128, 'at least 10 independent configurations', 100 tau + 1900 tau at 0 % and 1.5 % strain, \
                         p = 0.55, 0.62, 0.70 in (b); our reading: the p list of (a), (d) and the T* decades (not stated)"
                    .into(),
            }],
            Figure::Nonlinear => vec![
                Part {
                    protocol: Protocol::Unbreakable,
                    sizes: vec![128],
                    p: vec![0.56],
                    tstar: DECADES.to_vec(),
                    lambda: None,
                    seeds: 10,
                    strain_rate: RATE,
                    damp: DAMP,
                    source: "Fig 3(a-c, f): unbreakable, L = 128, p = 0.56, sigma_ath at T* = 1e-8, 'at least 10 independent configurations'; \
                             our reading: the T* decades (not stated)"
                        .into(),
                },
                Part {
                    protocol: Protocol::Unbreakable,
                    sizes: vec![128],
                    p: vec![0.56, 0.60, 0.65, 0.70, 0.80, 0.90],
                    tstar: vec![1e-8, 1e-3],
                    lambda: None,
                    seeds: 10,
                    strain_rate: RATE,
                    damp: DAMP,
                    source: "Fig 3(e): the (strain, p) plane at T* = 1e-3 against T* = 1e-8; our \
                        reading: the p list (not stated)".into(),
                },
            ],
            Figure::Macro | Figure::Damage => vec![fracture_l128()],
            // The same runs (a subset of figure 4's, in the same pool): one network per
            // picture at p = 0.65 and 0.90 (text l.133), and figure 8's 10 networks at 0.65.
            Figure::Patterns => vec![Part {
                p: vec![0.65, 0.90],
                seeds: 1,
                source: "Fig 6: L = 128, p = 0.65 and 0.90, broken bonds before (red) and after (grey) the peak strain; our reading: \
                         lambda = 0.03, one network per picture, the T* list of figure 4"
                    .into(),
                ..fracture_l128()
            }],
            Figure::Heterogeneity => vec![Part {
                p: vec![0.65],
                seeds: 10,
                source: "Fig 8: p = 0.65, lambda = 0.03, L = 128, T* = 1e-7 and 5e-5 in (a-d), 'simulations of 10 independent \
                         configurations' in (f); our reading: the T* list of figure 4"
                    .into(),
                ..fracture_l128()
            }],
            Figure::Size => size_parts(),
            Figure::Driving => driving_parts(),
        }
    }
}

/// Figure 7: four (p, lambda) pairs over L = 8 ... 1024 with 60 / 30 / 10 / 5 networks, at T*
/// fractions of each pair's melting temperature lambda^2 / 2 (panel (e)'s axis).
fn size_parts() -> Vec<Part> {
    let pairs = [(0.56, 0.10), (0.65, 0.03), (0.80, 0.15), (0.90, 0.30)];
    let groups: [(&[usize], u64); 4] = [
        (&[8, 16, 32, 64, 128], 60),
        (&[192, 256], 30),
        (&[512], 10),
        (&[1024], 5),
    ];
    let mut parts = Vec::new();
    for (p, lambda) in pairs {
        let melting = lambda * lambda / 2.0;
        // Rounded to three digits, so that run names read 1.35e-2, not 1.3500000000000002e-2.
        let tstar: Vec<f64> = [1e-3, 1e-2, 0.1, 0.3, 0.6]
            .iter()
            .map(|f| format!("{:.2e}", f * melting).parse().expect("a number"))
            .collect();
        for (sizes, seeds) in groups {
            parts.push(Part {
                protocol: Protocol::Fracture,
                sizes: sizes.to_vec(),
                p: vec![p],
                tstar: tstar.clone(),
                lambda: Some(lambda),
                seeds,
                strain_rate: RATE,
                damp: DAMP,
                source: "Fig 7: (p, lambda) = (0.56, 0.10), (0.65, 0.03), (0.80, 0.15), (0.90, 0.30); 60 (L = 8...128), 30 (192...256), \
                         10 (512), 5 (1024) simulations per point; our reading: the L list within those ranges and T* / (lambda^2 / 2) = \
                         0.001, 0.01, 0.1, 0.3, 0.6 (not stated)"
                    .into(),
            });
        }
    }
    parts
}

/// Supplement S4: L = 1024, p = 0.65 and 0.90, a range of strain rates at zeta = 10 and a
/// range of zeta at the paper's rate, at T* = 1e-9 and 1e-5.
fn driving_parts() -> Vec<Part> {
    let mut parts = Vec::new();
    let source = "Fig S4: L = 1024, p = 0.65 and 0.90, T* = 1e-5 (a, b, d, e) and 1e-9, 1e-5 (c, f), zeta = 10 at a range of strain \
                  rates and a range of zeta at 0.001 / tau; our reading: lambda = 0.03, the rate and zeta lists and 5 networks (not stated)";
    let mut push = |strain_rate: f64, damp: f64| {
        parts.push(Part {
            protocol: Protocol::Fracture,
            sizes: vec![1024],
            p: vec![0.65, 0.90],
            tstar: vec![1e-9, 1e-5],
            lambda: Some(0.03),
            seeds: 5,
            strain_rate,
            damp,
            source: source.into(),
        })
    };
    for rate in [1e-4, 3e-4, 1e-3, 3e-3, 1e-2] {
        push(rate, DAMP);
    }
    for damp in [1.0, 0.3, 0.03, 0.01] {
        push(RATE, damp);
    }
    parts
}

/// A grid made smaller for a quick look: fewer networks per point, other sizes, fewer p.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scale {
    /// Networks per point, at most (the paper's count where smaller).
    pub seeds: Option<u64>,
    /// Lattice sizes instead of the paper's. A figure whose sizes come in groups with their own
    /// network counts (figure 7: 60 up to L = 128, 30 up to 256, ...) gives each size the count
    /// of the group whose range holds it; sizes above the largest group take its count.
    pub sizes: Option<Vec<usize>>,
    /// Only these bond probabilities of the figure's grid.
    pub p: Option<Vec<f64>>,
}

impl Scale {
    /// The parts of a figure at this scale, with identical parts merged, and the note that says
    /// what was scaled ("" at the paper's scale). A p that the figure's grid does not have is an
    /// error that names it and the grid's p.
    pub fn apply(&self, parts: &[Part]) -> Result<(Vec<Part>, String), PaperError> {
        let (mut notes, mut scope_notes) = (Vec::new(), Vec::new());
        let grid_p = unique_f64(parts.iter().flat_map(|part| part.p.iter().copied()));
        let mut chosen: Vec<Part> = parts.to_vec();
        if let Some(wanted) = &self.p {
            let has = |v: &[f64], x: f64| v.iter().any(|&y| (x - y).abs() < 1e-9);
            if let Some(&missing) = wanted.iter().find(|&&x| !has(&grid_p, x)) {
                return Err(PaperError::NotInGrid {
                    missing,
                    grid: join(&grid_p),
                });
            }
            for part in &mut chosen {
                part.p.retain(|&x| has(wanted, x));
            }
            chosen.retain(|part| !part.p.is_empty());
            let kept = unique_f64(chosen.iter().flat_map(|part| part.p.iter().copied()));
            if kept != grid_p {
                scope_notes.push(format!("p = {} of {}", join(&kept), join(&grid_p)));
            }
        }
        if let Some(sizes) = &self.sizes {
            let paper = unique_sizes(chosen.iter().flat_map(|part| part.sizes.iter().copied()));
            let given = unique_sizes(sizes.iter().copied());
            if given != paper {
                scope_notes.push(format!("L = {} instead of {}", join(&given), join(&paper)));
            }
            chosen = chosen
                .iter()
                .filter_map(|part| with_sizes(part, &chosen, &given))
                .collect();
        }
        let mut out: Vec<Part> = Vec::new();
        for part in chosen {
            let mut p = part.clone();
            if let Some(n) = self.seeds.filter(|&n| n < part.seeds) {
                notes.push(format!("{n} of {} networks per point", part.seeds));
                p.seeds = n;
            }
            if !out.contains(&p) {
                out.push(p);
            }
        }
        // Network counts first, then sizes, then p.
        notes.extend(scope_notes.into_iter().rev());
        let note = if notes.is_empty() {
            String::new()
        } else {
            format!("scaled down from the paper: {}", unique(notes).join("; "))
        };
        Ok((out, note))
    }
}

/// `part` with the sizes of `given` that fall in its range among its size groups (the parts of
/// `all` that differ from it only in sizes and network count): above the largest size of the
/// next smaller group, up to its own largest (the largest group takes every size above).
/// `None` when no size falls there.
fn with_sizes(part: &Part, all: &[Part], given: &[usize]) -> Option<Part> {
    let same_grid = |other: &Part| {
        Part {
            sizes: part.sizes.clone(),
            seeds: part.seeds,
            source: part.source.clone(),
            ..other.clone()
        } == *part
    };
    let top = |p: &Part| p.sizes.iter().copied().max().unwrap_or(0);
    let groups: Vec<usize> = all
        .iter()
        .filter(|other| same_grid(other))
        .map(top)
        .collect();
    let below = groups
        .iter()
        .copied()
        .filter(|&t| t < top(part))
        .max()
        .unwrap_or(0);
    let largest = groups.iter().all(|&t| t <= top(part));
    let sizes: Vec<usize> = given
        .iter()
        .copied()
        .filter(|&l| l > below && (l <= top(part) || largest))
        .collect();
    (!sizes.is_empty()).then(|| Part {
        sizes,
        ..part.clone()
    })
}

fn unique_sizes(v: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut out: Vec<usize> = v.collect();
    out.sort_unstable();
    out.dedup();
    out
}

fn unique_f64(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = v.collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

fn join<T: ToString>(v: &[T]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

fn unique(v: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in v {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

impl Part {
    /// The folder of its runs, shared by every figure whose grid draws on them: protocol,
    /// rupture stretch, strain rate and damping (what a run's name does not carry), and the
    /// scheme and engine that run it.
    pub fn pool(&self, scheme: &str, engine: &str) -> String {
        let lambda = self
            .lambda
            .map_or("unbreakable".to_string(), |l| format!("lam{l}"));
        let protocol = match self.protocol {
            Protocol::Fracture => "fracture",
            Protocol::Unbreakable => "unbreakable",
            Protocol::Modulus => "modulus",
            // No time step, rate or friction: one pool whatever the scheme, named for the
            // strain step and tolerance the runs take (the scene's defaults).
            Protocol::Aqs => {
                let (step, tolerance) = (
                    crate::scene::Quasistatic::STRAIN_STEP,
                    crate::scene::Quasistatic::FORCE_TOLERANCE,
                );
                return format!("aqs_{lambda}_step{step}_ftol{tolerance}_{engine}");
            }
        };
        format!(
            "{protocol}_{lambda}_rate{}_damp{}_{scheme}_{engine}",
            self.strain_rate, self.damp
        )
    }

    /// The kind of its runs, as a scheme's validated range sees it.
    pub fn kind(&self) -> crate::scene::RunKind {
        use crate::scene::RunKind;
        match (self.protocol, self.lambda) {
            (Protocol::Modulus, _) => RunKind::Modulus,
            (Protocol::Fracture | Protocol::Aqs, Some(lambda)) => RunKind::Fracture { lambda },
            (Protocol::Fracture | Protocol::Aqs, None) | (Protocol::Unbreakable, _) => {
                RunKind::Unbreakable
            }
        }
    }

    /// Runs in the part.
    pub fn runs(&self) -> u64 {
        (self.sizes.len() * self.p.len() * self.tstar.len()) as u64 * self.seeds
    }
}

/// The parts with the scheme each runs on: `wanted` where it is validated, the paper's scheme
/// for the temperatures above its validated range (a part is split in two there), and the note
/// that says so ("" when nothing was moved).
pub fn with_schemes(parts: &[Part], wanted: Scheme) -> (Vec<(Part, Scheme)>, String) {
    let spec = wanted.spec();
    let mut out = Vec::new();
    let mut moved = Vec::new();
    let mut too_damped = Vec::new();
    for part in parts {
        // A friction the scheme has no validated step for: the part runs wholly on the paper's.
        if spec.dt_at_friction(part.damp).is_none() {
            too_damped.push(format!("{}", part.damp));
            out.push((part.clone(), Scheme::Paper));
            continue;
        }
        let limit = spec.validated_up_to(part.kind());
        let (inside, outside): (Vec<f64>, Vec<f64>) = part.tstar.iter().partition(|&&t| t <= limit);
        if !inside.is_empty() {
            out.push((
                Part {
                    tstar: inside,
                    ..part.clone()
                },
                wanted,
            ));
        }
        if !outside.is_empty() {
            moved.extend(outside.iter().map(|t| (*t, limit)));
            out.push((
                Part {
                    tstar: outside,
                    ..part.clone()
                },
                Scheme::Paper,
            ));
        }
    }
    moved.sort_by(|a, b| a.0.total_cmp(&b.0));
    moved.dedup();
    too_damped.sort();
    too_damped.dedup();
    let mut notes = Vec::new();
    if !moved.is_empty() {
        let mut limits: Vec<f64> = moved.iter().map(|m| m.1).collect();
        limits.sort_by(f64::total_cmp);
        limits.dedup();
        let tstars: Vec<String> = moved.iter().map(|m| format!("{:e}", m.0)).collect();
        // Four significant digits (the limit carries a part in 1e9 of slack).
        let limits: Vec<String> = limits
            .iter()
            .map(|l| format!("{:e}", format!("{l:.4e}").parse::<f64>().unwrap_or(*l)))
            .collect();
        notes.push(format!(
            "T* = {} run on the paper's scheme (above {}, the {} scheme's validated range)",
            tstars.join(", "),
            limits.join(" / "),
            spec.name
        ));
    }
    if !too_damped.is_empty() {
        notes.push(format!(
            "damp = {} run on the paper's scheme (below the {} scheme's smallest validated \
                damping time, {})",
            too_damped.join(", "),
            spec.name,
            spec.min_damp()
        ));
    }
    (out, notes.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_friction_of_figure_s4_runs_on_the_fast_path_and_a_stronger_one_on_the_papers() {
        let (parts, note) = with_schemes(&Figure::Driving.parts(), Scheme::Fast);
        assert!(parts.iter().all(|(_, s)| *s == Scheme::Fast), "{parts:?}");
        assert!(note.is_empty(), "{note}");
        assert!(
            Figure::Driving.parts().iter().any(|p| p.damp == 0.01),
            "the grid has a damp of 0.01"
        );
        let stronger = Part {
            damp: 0.005,
            ..Figure::Driving.parts()[0].clone()
        };
        let (parts, note) = with_schemes(&[stronger], Scheme::Fast);
        assert_eq!(parts.len(), 1);
        assert_eq!(parts[0].1, Scheme::Paper);
        assert!(
            note.contains("damp = 0.005 run on the paper's scheme")
                && note.contains("damping time, 0.01"),
            "{note}"
        );
    }

    #[test]
    fn the_quasistatic_reference_is_one_athermal_part_per_fracture_grid() {
        // Figure S4's nine fracture parts differ only in rate and friction: one reference.
        let driving = quasistatic_references(&Figure::Driving.parts());
        assert_eq!(driving.len(), 1, "{driving:?}");
        let macro_parts = Figure::Macro.parts();
        let reference = &quasistatic_references(&macro_parts)[0];
        assert_eq!(reference.protocol, Protocol::Aqs);
        assert_eq!(reference.tstar, [0.0]);
        assert_eq!(
            (
                &reference.sizes,
                &reference.p,
                reference.lambda,
                reference.seeds
            ),
            (
                &macro_parts[0].sizes,
                &macro_parts[0].p,
                macro_parts[0].lambda,
                macro_parts[0].seeds
            )
        );
        // No fracture part, no reference; its pool names neither a scheme nor a rate.
        assert!(quasistatic_references(&Figure::Linear.parts()).is_empty());
        assert_eq!(
            reference.pool("fast", "native"),
            reference.pool("paper", "native")
        );
        assert_eq!(
            reference.pool("fast", "native"),
            "aqs_lam0.03_step0.001_ftol0.0001_native"
        );
    }

    #[test]
    fn a_scale_merges_the_size_groups_and_says_what_it_changed() {
        let (parts, note) = Scale {
            seeds: Some(2),
            sizes: Some(vec![16]),
            p: None,
        }
        .apply(&Figure::Size.parts())
        .unwrap();
        assert_eq!(parts.len(), 4, "one part per (p, lambda)");
        assert!(parts.iter().all(|p| p.seeds == 2 && p.sizes == [16]));
        assert!(
            note.contains("2 of 60 networks")
                && note.contains("L = 16 instead of 8,16,32,64,128,192,256,512,1024"),
            "{note}"
        );
        let (same, note) = Scale::default().apply(&Figure::Macro.parts()).unwrap();
        assert_eq!(same, Figure::Macro.parts());
        assert!(note.is_empty());
    }

    #[test]
    fn other_sizes_keep_the_network_count_of_the_paper_group_that_holds_them() {
        let scale = Scale {
            seeds: Some(20),
            sizes: Some(vec![8, 64, 256, 2048]),
            p: Some(vec![0.65]),
        };
        let (parts, note) = scale.apply(&Figure::Size.parts()).unwrap();
        let got: Vec<(Vec<usize>, u64)> =
            parts.iter().map(|p| (p.sizes.clone(), p.seeds)).collect();
        // 8 and 64 in the 60-network group (capped at 20), 256 in the 30-network group (capped),
        // 2048 above the largest group (1024, 5 networks) with its count; no size twice.
        assert_eq!(
            got,
            vec![(vec![8, 64], 20), (vec![256], 20), (vec![2048], 5)]
        );
        assert!(parts
            .iter()
            .all(|p| p.p == [0.65] && p.lambda == Some(0.03)));
        assert!(
            note.contains("p = 0.65 of 0.56,0.65,0.8,0.9")
                && note.contains("L = 8,64,256,2048 instead of"),
            "{note}"
        );
        let (one, _) = Scale {
            sizes: Some(vec![8]),
            ..Scale::default()
        }
        .apply(&Figure::Macro.parts())
        .unwrap();
        assert!(one.iter().all(|p| p.sizes == [8]) && !one.is_empty());
    }

    #[test]
    fn a_p_the_figure_does_not_have_is_refused_by_name() {
        let err = Scale {
            p: Some(vec![0.65, 0.61]),
            ..Scale::default()
        }
        .apply(&Figure::Size.parts())
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("p = 0.61") && err.contains("0.56,0.65,0.8,0.9"),
            "{err}"
        );
        let (macro_p, note) = Scale {
            p: Some(vec![0.9, 0.65]),
            ..Scale::default()
        }
        .apply(&Figure::Macro.parts())
        .unwrap();
        assert!(macro_p.iter().all(|p| p.p == [0.65, 0.9]), "{macro_p:?}");
        assert!(note.contains("p = 0.65,0.9 of 0.5,"), "{note}");
    }

    #[test]
    fn temperatures_beyond_the_fast_paths_validated_range_run_on_the_papers_scheme() {
        // Fracture at lambda = 0.03 above 2/3 of melting (3e-4) goes to the paper's scheme.
        let hotter = Part {
            tstar: vec![1e-4, 3e-4, 4e-4],
            ..Figure::Macro.parts()[0].clone()
        };
        let (split, note) = with_schemes(&[hotter], Scheme::Fast);
        assert_eq!(split.len(), 2);
        assert_eq!(
            (split[0].0.tstar.clone(), split[0].1),
            (vec![1e-4, 3e-4], Scheme::Fast)
        );
        assert_eq!(
            (split[1].0.tstar.clone(), split[1].1),
            (vec![4e-4], Scheme::Paper)
        );
        assert!(
            note.contains("T* = 4e-4") && note.contains("above 3e-4"),
            "{note}"
        );
        let (all, note) = with_schemes(&Figure::Macro.parts(), Scheme::Fast);
        assert_eq!(all.len(), 1);
        assert!(note.is_empty());
        // Figure 7's larger rupture stretches are validated to the same fraction of their
        // melting point: every part on the fast path.
        let (size, note) = with_schemes(&Figure::Size.parts(), Scheme::Fast);
        assert!(
            size.iter().all(|(_, s)| *s == Scheme::Fast) && note.is_empty(),
            "{note}"
        );
        // The linear modulus protocol is validated up to 1e-2: all of figure 2 on the fast path.
        let (linear, note) = with_schemes(&Figure::Linear.parts(), Scheme::Fast);
        assert!(
            linear.iter().all(|(_, s)| *s == Scheme::Fast) && note.is_empty(),
            "{note}"
        );
        assert!(Figure::Linear
            .parts()
            .iter()
            .flat_map(|p| p.tstar.clone())
            .any(|t| t == 1e-2));
        // Unbreakable runs are validated up to 1e-2: all of figure 3 runs on the fast path.
        let (nonlinear, note) = with_schemes(&Figure::Nonlinear.parts(), Scheme::Fast);
        assert!(
            nonlinear.iter().all(|(_, s)| *s == Scheme::Fast) && note.is_empty(),
            "{note}"
        );
        assert!(Figure::Nonlinear
            .parts()
            .iter()
            .flat_map(|p| p.tstar.clone())
            .any(|t| t == 1e-2));
    }
}
