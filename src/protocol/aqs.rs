//! The athermal quasi-static (AQS) protocol, the T* = 0 limit as the athermal fracture studies
//! the paper builds on run it (Zhang et al. 2016, Dussi et al. 2020): the box is stretched along
//! y in strain steps (x fixed, positions remapped affinely, as LAMMPS's `change_box ... remap`),
//! and after each step
//!
//! 1. the energy is minimised with FIRE ([`super::fire`]) until no node feels more than the force
//!    tolerance;
//! 2. the rupture rule: of the bonds longer than their rupture length r0 + lambda, the one
//!    furthest beyond it breaks (ties: the lowest bond id), the network is minimised again, and
//!    this repeats until no bond is beyond its rupture length;
//! 3. one trace row records the relaxed state.
//!
//! Rows are in the fracture schema: step is the strain step (0: the minimised network at rest),
//! time the time the scene's strain rate would take to that strain (nominal: nothing here is
//! dynamic), stress the virial stress -P_yy / mu (no kinetic part: nothing moves), temperature 0.
//! Broken bonds carry the strain step at which they broke, in the order they broke.

use super::bond_types::BondTypes;
use super::deform::Deform;
use super::fire::{Fire, Minimised};
use super::outcome::{RunError, RunOutcome};
use super::sink::{RunSink, Snapshot};
use crate::cell::Cell;
use crate::forces::BondList;
use crate::integrate::Nodes;
use crate::network::{percolates_y, Network};
use crate::observe::{BrokenRow, TraceRow};
use crate::scene::{Quasistatic, RunConfig};
use std::borrow::Cow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Runs the AQS protocol of `cfg` with its `settings` on `network` into `sink`; when `stop` is
/// set it ends after the strain step it is in ([`RunError::Interrupted`], no checkpoint: the
/// rows written so far stay).
pub fn run(
    cfg: &RunConfig,
    settings: &Quasistatic,
    network: Cow<'_, Network>,
    stop: Option<&AtomicBool>,
    sink: &mut dyn RunSink,
) -> Result<RunOutcome, RunError> {
    let started = Instant::now();
    let types = BondTypes::of(cfg, &network)?;
    let mut network = network.into_owned();
    types.assign(&mut network);
    let springs = types.springs();
    let break_lengths = types.break_lengths();
    let mut bonds = BondList::from_bonds(&network.bonds);
    let n_bonds = bonds.len();
    let tags = network.tags.clone();
    let n = network.n_nodes();
    let mut cell = network.cell.clone();
    let ly0 = cell.len[1];
    let mut nodes = Nodes::new(network.x, network.y, vec![0.0; n], vec![0.0; n]);
    let mut fire = Fire::new(n, cfg.mass, types.stiffest(), settings.force_tolerance);
    let steps = settings.steps(cfg.max_strain);
    let deform = Deform::new(&cell, settings.strain_step, 1.0, steps);
    let (mut broken, mut failure_strain, mut iterations) = (0u64, None, 0u64);

    for step in 0..=steps {
        if step > 0 {
            deform.apply(step, &mut cell, &mut nodes);
        }
        let strain = (cell.len[1] - ly0) / ly0;
        let mut relaxed = minimise(&mut fire, &cell, &springs, &bonds, &mut nodes, step)?;
        iterations += relaxed.iterations;
        if let Some(lengths) = &break_lengths {
            while let Some(at) = furthest_beyond(&cell, &nodes, &bonds, lengths) {
                sink.broken(&[BrokenRow {
                    step: step as i64,
                    strain,
                    bond: bonds.id[at],
                    i: tags[bonds.i[at] as usize],
                    j: tags[bonds.j[at] as usize],
                }])?;
                bonds.remove_at(&[at]);
                broken += 1;
                relaxed = minimise(&mut fire, &cell, &springs, &bonds, &mut nodes, step)?;
                iterations += relaxed.iterations;
            }
        }
        let stress = -relaxed.tally.virial_yy / (cell.area() * cfg.mu);
        sink.row(&TraceRow {
            step,
            time: strain / cfg.strain_rate,
            strain,
            stress,
            temperature: 0.0,
            broken,
            stress_virial: stress,
            ly: cell.len[1],
            bonds: bonds.len() as u64,
        })?;
        sink.progress(step, steps);
        if failure_strain.is_none()
            && broken > 0
            && !percolates_y(&cell, &nodes.x, &nodes.y, &bonds.i, &bonds.j)
        {
            failure_strain = Some(strain);
        }
        let stopped = stop.is_some_and(|s| s.load(Ordering::Relaxed));
        if (failure_strain.is_some() && cfg.until_failure) || stopped || step == steps {
            if stopped && step < steps {
                return Err(RunError::StoppedQuasistatic { step });
            }
            sink.finished(&Snapshot {
                phase: super::phase::Phase::Deform,
                step,
                strain,
                cell: &cell,
                x: &nodes.x,
                y: &nodes.y,
                vx: &nodes.vx,
                vy: &nodes.vy,
                bonds: &bonds,
                tags: &tags,
            })?;
            return Ok(RunOutcome {
                n_nodes: n,
                n_bonds,
                failure_strain,
                steps: iterations,
                wall_seconds: started.elapsed().as_secs_f64(),
                rebuilds: 0,
            });
        }
    }
    unreachable!("the last strain step returns")
}

fn minimise(
    fire: &mut Fire,
    cell: &Cell,
    springs: &[crate::forces::Spring],
    bonds: &BondList,
    nodes: &mut Nodes,
    step: u64,
) -> Result<Minimised, RunError> {
    fire.minimise(cell, springs, bonds, &mut nodes.x, &mut nodes.y)
        .map_err(|source| RunError::Minimisation { step, source })
}

/// The list position of the bond furthest beyond its rupture length (the lowest bond id of
/// those equally far), if any bond is beyond it.
fn furthest_beyond(
    cell: &Cell,
    nodes: &Nodes,
    bonds: &BondList,
    break_lengths: &[f64],
) -> Option<usize> {
    let mut best: Option<(f64, u64, usize)> = None;
    for b in 0..bonds.len() {
        let (i, j) = (bonds.i[b] as usize, bonds.j[b] as usize);
        let (dx, dy) = cell.displacement(nodes.x[i], nodes.y[i], nodes.x[j], nodes.y[j]);
        let beyond = (dx * dx + dy * dy).sqrt() - break_lengths[bonds.kind[b] as usize];
        let better = match best {
            None => beyond > 0.0,
            Some((far, id, _)) => beyond > far || (beyond == far && bonds.id[b] < id),
        };
        if better {
            best = Some((beyond, bonds.id[b], b));
        }
    }
    best.map(|(_, _, b)| b)
}
