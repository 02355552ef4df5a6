//! The linear-modulus protocol (model.md, "Linear modulus"): prune the network (dangling ends
//! removed, only the cluster that percolates in y kept), then at strain 0 and at a small strain
//! (one affine step of box and positions, then held) equilibrate and average the stress.
//! E = (<sigma>_strain - <sigma>_0) / strain, in units of mu.
//!
//! As LAMMPS would run it: one trajectory, `run` at the rest box (equilibrate + average), an
//! affine `change_box y ... remap`, and a second `run` (equilibrate + average); every run starts
//! with the engine's setup. Nothing breaks.

use super::deform::Deform;
use super::engine::Engine;
use super::fracture::engine_for;
use crate::network::{prune, Bond, Network};
use crate::noise::{CounterNoise, IsSilent, Noise, RanMars, RanMarsError, RanMarsNoise, Silent};
use crate::observe::nonaffinity::{affine_image, mean_deviation, mean_squared_deviation, PositionAverage};
use crate::scene::{NoiseKind, RunConfig};
use serde::{Deserialize, Serialize};
use thiserror::Error;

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
}

/// Why the protocol cannot run on a network.
#[derive(Debug, Error)]
pub enum ModulusError {
    #[error("seed {seed}: after pruning nothing percolates in y (p = {p} is below rigidity percolation for this size); E = 0 and there is nothing to simulate")]
    NothingPercolates { seed: u64, p: f64 },
    #[error("seed {seed}: the integration became unstable ({what}); use a smaller --dt")]
    Unstable { seed: u64, what: String },
    #[error(transparent)]
    Noise(#[from] RanMarsError),
}

/// The network restricted to the nodes and bonds kept by [`prune`], renumbered: nodes 0.. (tags
/// 1..) in original order, bonds with ids 1.. in original order.
pub fn pruned_network(network: &Network) -> Network {
    let kept = prune(&network.cell, &network.x, &network.y, &network.bonds);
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
                Bond { i: new_index[bond.i as usize], j: new_index[bond.j as usize], id: k as u64 + 1 }
            })
            .collect(),
    }
}

/// Runs the linear protocol of `protocol` on the pruned `network` with the thermostat of `cfg`.
pub fn measure(cfg: &RunConfig, network: &Network, protocol: &ModulusProtocol) -> Result<ModulusRun, ModulusError> {
    let pruned = pruned_network(network);
    if pruned.bonds.is_empty() {
        return Err(ModulusError::NothingPercolates { seed: cfg.seed, p: cfg.p });
    }
    if cfg.tstar == 0.0 {
        return measure_with(cfg, &pruned, Silent, protocol);
    }
    match cfg.noise {
        NoiseKind::Fast => measure_with(cfg, &pruned, CounterNoise::new(cfg.noise_seed), protocol),
        NoiseKind::Lammps => measure_with(cfg, &pruned, RanMarsNoise(RanMars::new(cfg.noise_seed)?), protocol),
    }
}

/// Averages of one held strain.
struct Held {
    stress: f64,
    positions: PositionAverage,
}

fn hold<N: Noise + IsSilent>(engine: &mut Engine<N>, protocol: &ModulusProtocol, seed: u64) -> Result<Held, ModulusError> {
    engine.step = 0;
    engine.setup();
    for _ in 0..protocol.equilibrate_steps {
        engine.step(None, false);
    }
    let mut positions = PositionAverage::new(&engine.nodes.x, &engine.nodes.y);
    let (mut sum, mut samples) = (0.0, 0u64);
    let every = protocol.sample_every.max(1);
    for n in 1..=protocol.average_steps {
        let sample = n % every == 0;
        engine.step(None, sample);
        if sample {
            let (stress, _) = engine.stress();
            if !stress.is_finite() {
                return Err(ModulusError::Unstable { seed, what: format!("stress {stress} at step {n}") });
            }
            sum += stress;
            samples += 1;
            positions.sample(&engine.cell, &engine.nodes.x, &engine.nodes.y);
        }
    }
    Ok(Held { stress: sum / samples.max(1) as f64, positions })
}

fn measure_with<N: Noise + IsSilent>(
    cfg: &RunConfig,
    pruned: &Network,
    noise: N,
    protocol: &ModulusProtocol,
) -> Result<ModulusRun, ModulusError> {
    let mut engine = engine_for(cfg, pruned, noise);
    let rest = hold(&mut engine, protocol, cfg.seed)?;
    let rest_cell = engine.cell.clone();

    // The affine step: one deformation step of the whole strain, the same remap as fix deform.
    Deform::new(&engine.cell, protocol.strain / cfg.dt, cfg.dt, 1).apply(1, &mut engine.cell, &mut engine.nodes);
    let strained = hold(&mut engine, protocol, cfg.seed)?;

    let (rx, ry) = rest.positions.mean();
    let (sx, sy) = strained.positions.mean();
    let (ax, ay) = affine_image(&rest_cell, &engine.cell, &rx, &ry);
    let gamma_mech = mean_squared_deviation(&engine.cell, &sx, &sy, &ax, &ay) / protocol.strain.powi(2);
    Ok(ModulusRun {
        seed: cfg.seed,
        n_nodes_pruned: pruned.n_nodes(),
        n_bonds_pruned: pruned.bonds.len(),
        stress_rest: rest.stress,
        stress_strained: strained.stress,
        youngs_modulus: (strained.stress - rest.stress) / protocol.strain,
        gamma_mech,
        dr_fluc: rest.positions.fluctuation(),
        rest_displacement: mean_deviation(&rest_cell, &rx, &ry, &pruned.x, &pruned.y),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pruned_network_is_renumbered_and_keeps_bond_geometry() {
        let net = Network::triangular(8, 0.8, 3).unwrap();
        let pruned = pruned_network(&net);
        assert!(pruned.n_nodes() <= net.n_nodes());
        assert_eq!(pruned.tags, (1..=pruned.n_nodes() as u64).collect::<Vec<_>>());
        for (k, b) in pruned.bonds.iter().enumerate() {
            assert_eq!(b.id, k as u64 + 1);
            let (dx, dy) = pruned.cell.displacement(pruned.x[b.i as usize], pruned.y[b.i as usize], pruned.x[b.j as usize], pruned.y[b.j as usize]);
            assert!(((dx * dx + dy * dy).sqrt() - 1.0).abs() < 1e-12);
        }
        // No dangling node is left.
        assert!(pruned.degrees().iter().all(|&d| d >= 2));
    }
}
