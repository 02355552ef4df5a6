//! The linear-modulus protocol (docs/model.md, "The linear modulus protocol"): prune the network (dangling ends
//! removed, only the cluster that percolates in y kept), then at strain 0 and at a small strain
//! (one affine step of box and positions, then held) equilibrate and average the stress.
//! E = (<sigma>_strain - <sigma>_0) / strain, in units of mu.
//!
//! As LAMMPS runs its deck: one trajectory; at the rest box `run` (equilibrate) and `run`
//! (average), an affine `change_box y ... remap`, then `run` (equilibrate) and `run` (average)
//! again; every run starts at step 0 with the engine's setup. Nothing breaks.

use super::bond_types::BondTypes;
use super::deform::Deform;
use super::engine::Engine;
use super::fracture::engine_with;
use crate::cell::Cell;
use crate::integrate::with_integrator;
use crate::integrate::Integrator;
use crate::network::{prune, Bond, Network, Pruned};
use crate::noise::{CounterNoise, IsSilent, Noise, RanMars, RanMarsError, RanMarsNoise, Silent};
use crate::observe::nonaffinity::{
    affine_image, mean_deviation, mean_squared_deviation, PositionAverage,
};
use crate::scene::{NoiseKind, RunConfig};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// What the protocol measures, numbered: a result of another revision is not reused
/// (`springnet modulus --reuse`). 1: dr_fluc with the centre of mass's wandering; 2: without it
/// ([`PositionAverage::fluctuation`]). CHANGELOG.md says when each changed.
pub const MODULUS_REVISION: u32 = 2;

/// Time between samples of stress and positions, tau *(ours; the paper does not say)*. Longer
/// than a bond's vibration period (2 pi / sqrt(6 mu / m) = 0.08 tau), shorter than the network's
/// slow modes, which with the spread from network to network set the averages' error: denser
/// samples add nothing.
pub const SAMPLE_INTERVAL_TAU: f64 = 0.1;

/// Sparser sample intervals, tau, at which the same trajectory's Gamma_mech is also reported
/// ([`ModulusRun::thinned`]): a time average of N nearly independent samples keeps a residual
/// variance of about dr_fluc^2 / N per node, which adds to Gamma_mech, so the thinned values
/// show how much of Gamma_mech a sparser sampling (the paper does not state its own) would add.
pub const THINNED_SAMPLE_INTERVALS_TAU: [f64; 2] = [10.0, 100.0];

/// Lengths of the linear protocol, in steps.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModulusProtocol {
    /// Steps to equilibrate at each strain before averaging (paper: 100 tau).
    pub equilibrate_steps: u64,
    /// Steps to average over at each strain (paper: 1900 tau).
    pub average_steps: u64,
    /// The applied strain (paper: 0.015).
    pub strain: f64,
    /// Steps between samples of stress and positions.
    pub sample_every: u64,
}

/// The linear modulus protocol's lengths in tau, so that each scheme runs the same times at its
/// own dt (docs/model.md, "The linear modulus protocol").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModulusTimes {
    /// Equilibration at each strain (tau; paper 100).
    pub equilibrate_tau: f64,
    /// Averaging at each strain (tau; paper 1900).
    pub average_tau: f64,
    /// The applied strain (paper 0.015).
    pub strain: f64,
    /// Time between samples of stress and positions (tau; at least one step).
    pub sample_interval_tau: f64,
}

impl ModulusTimes {
    /// The paper's: 100 tau to equilibrate and 1900 tau to average at 0 and at 1.5 % strain,
    /// samples every [`SAMPLE_INTERVAL_TAU`].
    pub const PAPER: ModulusTimes = ModulusTimes {
        equilibrate_tau: 100.0,
        average_tau: 1900.0,
        strain: 0.015,
        sample_interval_tau: SAMPLE_INTERVAL_TAU,
    };

    /// Refuses times that measure nothing: a strain that is not small and non-zero, or an
    /// averaging time or sample interval that is not a positive time. Names the flag.
    pub fn check(&self) -> Result<(), ModulusError> {
        let bad = |flag: &'static str, value: f64, why: &'static str| ModulusError::Times {
            flag,
            value,
            why,
        };
        if !(self.strain.is_finite() && self.strain != 0.0 && self.strain.abs() < 0.5) {
            return Err(bad(
                "--strain",
                self.strain,
                "give a small non-zero strain such as 0.015",
            ));
        }
        if !(self.sample_interval_tau > 0.0 && self.sample_interval_tau.is_finite()) {
            let why = "give a positive time in tau";
            return Err(bad("--sample-interval", self.sample_interval_tau, why));
        }
        if !(self.average_tau > 0.0 && self.average_tau.is_finite()) {
            let why = "give a positive averaging time in tau";
            return Err(bad("--average", self.average_tau, why));
        }
        if !(self.equilibrate_tau >= 0.0 && self.equilibrate_tau.is_finite()) {
            let why = "give a time in tau, finite and >= 0";
            return Err(bad("--equilibrate", self.equilibrate_tau, why));
        }
        Ok(())
    }

    /// The protocol in steps of `dt`.
    pub fn protocol(&self, dt: f64) -> ModulusProtocol {
        ModulusProtocol {
            equilibrate_steps: (self.equilibrate_tau / dt).round() as u64,
            average_steps: crate::scene::steps_of(self.average_tau, dt),
            strain: self.strain,
            sample_every: crate::scene::steps_of(self.sample_interval_tau, dt),
        }
    }
}

/// What one network gives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModulusRun {
    /// Network seed.
    pub seed: u64,
    /// Nodes after pruning.
    pub n_nodes_pruned: usize,
    /// Bonds after pruning.
    pub n_bonds_pruned: usize,
    /// <sigma> at strain 0 (stress / mu, kinetic part included).
    pub stress_rest: f64,
    /// <sigma> at the applied strain.
    pub stress_strained: f64,
    /// Young's modulus E = (<sigma>_strain - <sigma>_0) / strain (units of mu).
    pub youngs_modulus: f64,
    /// Gamma_mech: non-affinity of the time-averaged strained positions against the affine image
    /// of the time-averaged rest positions (length^2 / strain^2).
    pub gamma_mech: f64,
    /// dr_fluc: thermal fluctuation size at rest (length).
    pub dr_fluc: f64,
    /// Mean distance of the time-averaged rest positions from the lattice sites (length).
    pub rest_displacement: f64,
    /// Gamma_mech and dr_fluc of the same trajectory from every k-th sample only, at the
    /// intervals of [`THINNED_SAMPLE_INTERVALS_TAU`] that are a multiple of two or more sample
    /// intervals (empty where none is, and from LAMMPS, whose deck samples once).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub thinned: Vec<Thinned>,
}

/// Gamma_mech of a trajectory from a sparser subset of its samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Thinned {
    /// Time between the samples used (tau).
    pub interval_tau: f64,
    /// Samples in each held strain's average.
    pub samples: u64,
    /// Gamma_mech from those samples (length^2 / strain^2).
    pub gamma_mech: f64,
    /// dr_fluc at rest from those samples (length).
    pub dr_fluc: f64,
}

/// Why the protocol cannot run on a network.
#[derive(Debug, Error)]
pub enum ModulusError {
    #[error(
        "seed {seed}: after pruning nothing percolates in y (p = {p} is below connectivity \
        percolation for this network); E = 0 and there is nothing to simulate"
    )]
    NothingPercolates { seed: u64, p: f64 },
    #[error("seed {seed}: the integration became unstable ({what}); use a smaller --dt")]
    Unstable { seed: u64, what: String },
    #[error(transparent)]
    Noise(#[from] RanMarsError),
    #[error("seed {seed}: stopped before the protocol finished")]
    Interrupted { seed: u64 },
    #[error(
        "the modulus protocol runs the scene's spring (K = mu / 2, r0 = l0) and mass 1; this \
         network has {what} (`springnet run --network` honours them)"
    )]
    OwnPhysics { what: String },
    #[error(transparent)]
    BondTypes(#[from] crate::protocol::bond_types::BondTypesError),
    #[error("{flag} {value}: {why}")]
    Times {
        flag: &'static str,
        value: f64,
        why: &'static str,
    },
}

/// The network restricted to the nodes and bonds kept by [`prune`], renumbered: nodes 0.. (tags
/// 1..) in original order, bonds with ids 1.. in original order.
pub fn pruned_network(network: &Network) -> Network {
    renumbered(
        network,
        &prune(&network.cell, &network.x, &network.y, &network.bonds),
    )
}

fn renumbered(network: &Network, kept: &Pruned) -> Network {
    let mut new_index = vec![u32::MAX; network.n_nodes()];
    for (k, &a) in kept.nodes.iter().enumerate() {
        new_index[a] = k as u32;
    }
    let pick = |v: &[f64]| kept.nodes.iter().map(|&a| v[a]).collect::<Vec<f64>>();
    Network {
        cell: network.cell.clone(),
        x: pick(&network.x),
        y: pick(&network.y),
        vx: pick(&network.vx),
        vy: pick(&network.vy),
        tags: (1..=kept.nodes.len() as u64).collect(),
        bonds: kept
            .bonds
            .iter()
            .enumerate()
            .map(|(k, &b)| {
                let bond = network.bonds[b];
                Bond {
                    i: new_index[bond.i as usize],
                    j: new_index[bond.j as usize],
                    id: k as u64 + 1,
                    kind: bond.kind,
                }
            })
            .collect(),
        coeffs: network.coeffs.clone(),
    }
}

/// Which of the engine's nodes make up the pruned network, in its order.
enum Members {
    /// All: the engine runs the renumbered pruned network, as LAMMPS runs the deck (the
    /// exact mirror keeps its atom order and noise stream).
    All,
    /// These nodes of the whole lattice, which the engine runs with only the pruned network's
    /// bonds, so that the lattice kernel serves (a quarter of the gather kernel's cost per
    /// node). The other nodes are bond-free: they feel only the thermostat and enter no force,
    /// stress or average. With counter-based noise every node draws its own numbers, so the
    /// members move as they would alone (in law; the numbers are other draws).
    Lattice(Vec<usize>),
}

impl Members {
    fn stress<N: Noise + IsSilent, I: Integrator>(&self, engine: &Engine<N, I>) -> f64 {
        match self {
            Members::All => engine.stress().0,
            Members::Lattice(nodes) => engine.stress_of(nodes),
        }
    }

    /// The members' coordinates `v`.
    fn pick<'a>(&self, v: &'a [f64]) -> std::borrow::Cow<'a, [f64]> {
        match self {
            Members::All => v.into(),
            Members::Lattice(nodes) => nodes.iter().map(|&k| v[k]).collect::<Vec<f64>>().into(),
        }
    }
}

/// Runs the linear protocol of `protocol` on the pruned `network` with the integrator, noise
/// and thermostat of `cfg`.
pub fn measure(
    cfg: &RunConfig,
    network: &Network,
    protocol: &ModulusProtocol,
) -> Result<ModulusRun, ModulusError> {
    measure_until(cfg, network, protocol, None)
}

/// [`measure`] that ends with [`ModulusError::Interrupted`] at the first step after `stop` is
/// set.
pub fn measure_until(
    cfg: &RunConfig,
    network: &Network,
    protocol: &ModulusProtocol,
    stop: Option<&AtomicBool>,
) -> Result<ModulusRun, ModulusError> {
    let kept = prune(&network.cell, &network.x, &network.y, &network.bonds);
    let pruned = renumbered(network, &kept);
    if pruned.bonds.is_empty() {
        return Err(ModulusError::NothingPercolates {
            seed: cfg.seed,
            p: cfg.p,
        });
    }
    // The fast kernels serve only the fast noise (the mirror keeps LAMMPS's summation order).
    let (engine_network, members) = match cfg.noise {
        NoiseKind::Fast => (
            Network {
                bonds: kept.bonds.iter().map(|&b| network.bonds[b]).collect(),
                ..network.clone()
            },
            Members::Lattice(kept.nodes),
        ),
        NoiseKind::Lammps => (pruned.clone(), Members::All),
    };
    let layout = Layout {
        engine_network: &engine_network,
        pruned: &pruned,
        members: &members,
        stop,
    };
    if cfg.tstar == 0.0 {
        return measure_with(cfg, layout, Silent, protocol);
    }
    match cfg.noise {
        NoiseKind::Fast => measure_with(cfg, layout, CounterNoise::new(cfg.noise_seed), protocol),
        NoiseKind::Lammps => measure_with(
            cfg,
            layout,
            RanMarsNoise(RanMars::new(cfg.noise_seed)?),
            protocol,
        ),
    }
}

/// The network the engine runs, the pruned network it stands for, and which nodes are whose.
#[derive(Clone, Copy)]
struct Layout<'a> {
    engine_network: &'a Network,
    pruned: &'a Network,
    members: &'a Members,
    /// Ends the protocol when set.
    stop: Option<&'a AtomicBool>,
}

/// Averages of one held strain.
struct Held {
    stress: f64,
    positions: PositionAverage,
    /// The positions averaged over every k-th sample, one per thinning factor k.
    thinned: Vec<PositionAverage>,
}

/// One held strain as the deck runs it: `run` (equilibrate), `reset_timestep 0`, `run`
/// (average). Each `run` starts with the engine's setup (a neighbour rebuild and, in LAMMPS, an
/// atom sort and the thermostat's setup forces, which draw noise), so the averaging window gets
/// a setup of its own.
fn hold<N: Noise + IsSilent, I: Integrator>(
    engine: &mut Engine<N, I>,
    layout: Layout,
    protocol: &ModulusProtocol,
    thinning: &[(f64, u64)],
    seed: u64,
) -> Result<Held, ModulusError> {
    let members = layout.members;
    let stopped = || layout.stop.is_some_and(|s| s.load(Ordering::Relaxed));
    engine.step = 0;
    engine.setup();
    for _ in 0..protocol.equilibrate_steps {
        engine.step(None, false);
        if stopped() {
            return Err(ModulusError::Interrupted { seed });
        }
    }
    engine.step = 0;
    engine.setup();
    let mut positions = PositionAverage::new(
        &members.pick(&engine.nodes.x),
        &members.pick(&engine.nodes.y),
    );
    let mut thinned = vec![positions.clone(); thinning.len()];
    let (mut sum, mut samples) = (0.0, 0u64);
    let every = protocol.sample_every.max(1);
    for n in 1..=protocol.average_steps {
        let sample = n % every == 0;
        engine.step(None, sample);
        if stopped() {
            return Err(ModulusError::Interrupted { seed });
        }
        if sample {
            let stress = members.stress(engine);
            if !stress.is_finite() {
                return Err(ModulusError::Unstable {
                    seed,
                    what: format!("stress {stress} at step {n}"),
                });
            }
            sum += stress;
            samples += 1;
            let (x, y) = (members.pick(&engine.nodes.x), members.pick(&engine.nodes.y));
            positions.sample(&engine.cell, &x, &y);
            for (average, &(_, k)) in thinned.iter_mut().zip(thinning) {
                if samples % k == 0 {
                    average.sample(&engine.cell, &x, &y);
                }
            }
        }
    }
    Ok(Held {
        stress: sum / samples.max(1) as f64,
        positions,
        thinned,
    })
}

/// The integrator is chosen once per run, like the noise.
fn measure_with<N: Noise + IsSilent>(
    cfg: &RunConfig,
    layout: Layout,
    noise: N,
    protocol: &ModulusProtocol,
) -> Result<ModulusRun, ModulusError> {
    check_scene_physics(cfg, layout.engine_network)?;
    let types = BondTypes::of(cfg, layout.engine_network)?;
    with_integrator!(cfg, cfg.damp, integrator => measure_on(engine_with(cfg, layout.engine_network, &types, noise, integrator), cfg, layout, protocol))
}

/// Refuses a network whose springs or mass are not the scene's (its deck and its modulus are
/// those of one spring).
pub fn check_scene_physics(cfg: &RunConfig, network: &Network) -> Result<(), ModulusError> {
    let scene = cfg.spring();
    let what = if cfg.mass != crate::units::MASS {
        Some(format!("nodes of mass {}", cfg.mass))
    } else if cfg.rest_length != crate::scene::RestLength::Coeffs {
        Some("rest lengths taken from its geometry".to_string())
    } else {
        network
            .coeffs
            .iter()
            .find(|c| c.k != scene.k || c.r0 != scene.rest_length)
            .map(|c| format!("a bond type with K = {}, r0 = {}", c.k, c.r0))
    };
    match what {
        Some(what) => Err(ModulusError::OwnPhysics { what }),
        None => Ok(()),
    }
}

fn measure_on<N: Noise + IsSilent, I: Integrator>(
    mut engine: Engine<N, I>,
    cfg: &RunConfig,
    layout: Layout,
    protocol: &ModulusProtocol,
) -> Result<ModulusRun, ModulusError> {
    let thinning = thinning_factors(protocol, cfg.dt);
    let rest = hold(&mut engine, layout, protocol, &thinning, cfg.seed)?;
    let rest_cell = engine.cell.clone();

    // The affine step: one deformation step of the whole strain, the same remap as fix deform.
    Deform::new(&engine.cell, protocol.strain / cfg.dt, cfg.dt, 1).apply(
        1,
        &mut engine.cell,
        &mut engine.nodes,
    );
    let strained = hold(&mut engine, layout, protocol, &thinning, cfg.seed)?;

    let (rest_x, rest_y) = rest.positions.mean();
    let (strained_x, strained_y) = strained.positions.mean();
    let averages = HeldAverages {
        rest_stress: rest.stress,
        strained_stress: strained.stress,
        rest_x,
        rest_y,
        strained_x,
        strained_y,
        dr_fluc: rest.positions.fluctuation(),
    };
    let mut run = ModulusRun::from_averages(
        cfg.seed,
        layout.pruned,
        &rest_cell,
        &engine.cell,
        protocol.strain,
        &averages,
    );
    run.thinned = (thinning.iter().zip(rest.thinned).zip(strained.thinned))
        .map(|((&(interval_tau, _), rest), strained)| {
            let (rest_x, rest_y) = rest.mean();
            let (strained_x, strained_y) = strained.mean();
            Thinned {
                interval_tau,
                samples: rest.samples,
                gamma_mech: non_affinity(
                    &rest_cell,
                    &engine.cell,
                    protocol.strain,
                    (&rest_x, &rest_y),
                    (&strained_x, &strained_y),
                ),
                dr_fluc: rest.fluctuation(),
            }
        })
        .collect();
    Ok(run)
}

/// For each of [`THINNED_SAMPLE_INTERVALS_TAU`] that is k >= 2 sample intervals of `protocol`
/// at `dt` (to the step) and leaves at least two samples: the interval and k.
fn thinning_factors(protocol: &ModulusProtocol, dt: f64) -> Vec<(f64, u64)> {
    let every = protocol.sample_every.max(1);
    THINNED_SAMPLE_INTERVALS_TAU
        .iter()
        .map(|&tau| (tau, crate::scene::steps_of(tau, dt)))
        .filter(|&(_, steps)| steps % every == 0 && steps / every >= 2)
        .map(|(tau, steps)| (tau, steps / every))
        .filter(|&(_, k)| protocol.average_steps / every / k >= 2)
        .collect()
}

/// Gamma_mech: the mean squared deviation of the strained positions from the affine image of
/// the rest positions, per strain^2 (length^2 / strain^2).
fn non_affinity(
    rest_cell: &Cell,
    strained_cell: &Cell,
    strain: f64,
    rest: (&[f64], &[f64]),
    strained: (&[f64], &[f64]),
) -> f64 {
    let (ax, ay) = affine_image(rest_cell, strained_cell, rest.0, rest.1);
    mean_squared_deviation(strained_cell, strained.0, strained.1, &ax, &ay) / strain.powi(2)
}

/// The time averages of the two held strains, whichever engine took them (this protocol, or
/// LAMMPS on the modulus deck of the `lammps` module).
#[derive(Clone, Debug, PartialEq)]
pub struct HeldAverages {
    /// <sigma> at strain 0 (stress / mu, kinetic part included).
    pub rest_stress: f64,
    /// <sigma> at the applied strain.
    pub strained_stress: f64,
    /// Time-averaged unwrapped positions at rest (length), in the rest box.
    pub rest_x: Vec<f64>,
    /// Time-averaged unwrapped positions at rest (length).
    pub rest_y: Vec<f64>,
    /// Time-averaged unwrapped positions at the applied strain (length), in the strained box.
    pub strained_x: Vec<f64>,
    /// Time-averaged unwrapped positions at the applied strain (length).
    pub strained_y: Vec<f64>,
    /// dr_fluc at rest (length): see [`PositionAverage::fluctuation`].
    pub dr_fluc: f64,
}

impl ModulusRun {
    /// E, Gamma_mech and the rest displacement of network `seed` (pruned to `pruned`, whose
    /// positions are the lattice sites) from the averages of its two held strains, in boxes
    /// `rest_cell` and `strained_cell`.
    pub fn from_averages(
        seed: u64,
        pruned: &Network,
        rest_cell: &Cell,
        strained_cell: &Cell,
        strain: f64,
        a: &HeldAverages,
    ) -> ModulusRun {
        let gamma_mech = non_affinity(
            rest_cell,
            strained_cell,
            strain,
            (&a.rest_x, &a.rest_y),
            (&a.strained_x, &a.strained_y),
        );
        ModulusRun {
            seed,
            n_nodes_pruned: pruned.n_nodes(),
            n_bonds_pruned: pruned.bonds.len(),
            stress_rest: a.rest_stress,
            stress_strained: a.strained_stress,
            youngs_modulus: (a.strained_stress - a.rest_stress) / strain,
            gamma_mech,
            dr_fluc: a.dr_fluc,
            rest_displacement: mean_deviation(
                rest_cell, &a.rest_x, &a.rest_y, &pruned.x, &pruned.y,
            ),
            thinned: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{NoiseKind, RunConfig};

    #[test]
    fn pruned_network_is_renumbered_and_keeps_bond_geometry() {
        let net = Network::triangular(8, 0.8, 3).unwrap();
        let pruned = pruned_network(&net);
        assert!(pruned.n_nodes() <= net.n_nodes());
        assert_eq!(
            pruned.tags,
            (1..=pruned.n_nodes() as u64).collect::<Vec<_>>()
        );
        for (k, b) in pruned.bonds.iter().enumerate() {
            assert_eq!(b.id, k as u64 + 1);
            let (dx, dy) = pruned.cell.displacement(
                pruned.x[b.i as usize],
                pruned.y[b.i as usize],
                pruned.x[b.j as usize],
                pruned.y[b.j as usize],
            );
            assert!(((dx * dx + dy * dy).sqrt() - 1.0).abs() < 1e-12);
        }
        // No dangling node is left.
        assert!(pruned.degrees().iter().all(|&d| d >= 2));
    }

    #[test]
    fn the_whole_lattice_layout_measures_what_the_pruned_network_does() {
        // At T* = 0 nothing is random: on the fast noise the pruned network's nodes run inside
        // the whole lattice (lattice kernel, bond-free bystanders), on LAMMPS's noise as the
        // renumbered network of the deck (gather order); both give the same numbers to
        // rounding.
        let network = Network::triangular(16, 0.7, 2).unwrap();
        let kept = prune(&network.cell, &network.x, &network.y, &network.bonds);
        assert!(
            kept.nodes.len() < network.n_nodes(),
            "the test needs bystanders"
        );
        let base = crate::scene::Scene {
            size: Some(16),
            p: Some(0.7),
            tstar: Some(0.0),
            ..Default::default()
        }
        .validate()
        .unwrap();
        let protocol = ModulusProtocol {
            equilibrate_steps: 200,
            average_steps: 400,
            strain: 0.015,
            sample_every: 1,
        };
        let on = |noise| {
            measure(
                &RunConfig {
                    noise,
                    ..base.clone()
                },
                &network,
                &protocol,
            )
            .unwrap()
        };
        let (fast, mirror) = (on(NoiseKind::Fast), on(NoiseKind::Lammps));
        assert_eq!(
            (fast.n_nodes_pruned, fast.n_bonds_pruned),
            (mirror.n_nodes_pruned, mirror.n_bonds_pruned)
        );
        assert!(mirror.youngs_modulus > 0.1, "{mirror:?}");
        for (a, b) in [
            (fast.youngs_modulus, mirror.youngs_modulus),
            (fast.stress_strained, mirror.stress_strained),
            (fast.gamma_mech, mirror.gamma_mech),
            (fast.rest_displacement, mirror.rest_displacement),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12,
                "fast layout {a}, mirror layout {b}"
            );
        }
    }

    #[test]
    fn bystanders_stay_out_of_the_kinetic_stress() {
        // At T* = 1e-2 the kinetic part of the stress is large: the bond-free bystanders of the
        // whole-lattice layout, were their motion counted, would raise the rest stress by
        // about n_bystanders T* / area. Both layouts give the same rest stress well within that.
        let network = Network::triangular(16, 0.6, 4).unwrap();
        let kept = prune(&network.cell, &network.x, &network.y, &network.bonds);
        let bystanders = (network.n_nodes() - kept.nodes.len()) as f64;
        let base = crate::scene::Scene {
            size: Some(16),
            p: Some(0.6),
            tstar: Some(1e-2),
            unbreakable: Some(true),
            ..Default::default()
        }
        .validate()
        .unwrap();
        let cfg = base
            .at_timestep(crate::integrate::IntegratorKind::Gjf, 0.02)
            .unwrap();
        let protocol = ModulusProtocol {
            equilibrate_steps: 1000,
            average_steps: 10_000,
            strain: 0.015,
            sample_every: 5,
        };
        let on = |noise| {
            measure(
                &RunConfig {
                    noise,
                    ..cfg.clone()
                },
                &network,
                &protocol,
            )
            .unwrap()
            .stress_rest
        };
        let (fast, mirror) = (on(NoiseKind::Fast), on(NoiseKind::Lammps));
        let leak = bystanders * 1e-2 / (network.cell.len[0] * network.cell.len[1]);
        assert!(
            leak > 5e-4,
            "the test needs bystanders enough to show: {bystanders}"
        );
        assert!(
            (fast - mirror).abs() < leak / 3.0,
            "whole lattice {fast}, pruned network {mirror}, a leak would be {leak}"
        );
    }

    #[test]
    fn the_protocol_runs_the_scenes_integrator() {
        // The same scene, network, noise and dt with two integrators gives two trajectories,
        // hence two moduli: the protocol does not fall back to one integrator (it once ran
        // LAMMPS's for every scheme, the fast path's GJF included).
        let cfg = crate::scene::Scene {
            size: Some(8),
            p: Some(0.9),
            tstar: Some(1e-4),
            ..Default::default()
        }
        .validate()
        .unwrap();
        let protocol = ModulusProtocol {
            equilibrate_steps: 200,
            average_steps: 400,
            strain: 0.015,
            sample_every: 1,
        };
        let network = Network::triangular(8, 0.9, 1).unwrap();
        let on =
            |kind| measure(&cfg.at_timestep(kind, 0.01).unwrap(), &network, &protocol).unwrap();
        let (lammps, gjf) = (
            on(crate::integrate::IntegratorKind::Lammps),
            on(crate::integrate::IntegratorKind::Gjf),
        );
        assert_ne!(lammps.stress_strained, gjf.stress_strained);
        // Both are still the modulus of the same rigid network.
        assert!(
            (lammps.youngs_modulus - gjf.youngs_modulus).abs() < 0.2,
            "{} against {}",
            lammps.youngs_modulus,
            gjf.youngs_modulus
        );
    }
}
