//! LAMMPS's output turned into the run-folder files the native solver writes: the fix-print
//! trace (step, P_yy, Ly, T, cumulative breaks, virial-only P_yy) and the broken bonds, found as
//! the difference between consecutive frames of the intact-bond dump.

use crate::network::{clusters, Bond, Network};
use crate::observe::{BrokenRow, TraceRow};
use crate::protocol::deform::Deform;
use crate::scene::RunConfig;
use std::collections::{HashMap, HashSet};
use std::io::BufRead;
use std::path::Path;
use thiserror::Error;

/// LAMMPS output that cannot be used.
#[derive(Debug, Error, PartialEq)]
pub enum OutputError {
    #[error("{file}:{line}: {message}")]
    Malformed { file: String, line: usize, message: String },
    #[error("{file}: LAMMPS output is truncated: {found} trace rows where the deck writes {expected} (was LAMMPS killed?)")]
    Truncated { file: String, found: usize, expected: usize },
    #[error("{0}: missing; LAMMPS did not write its trace (see log.lammps beside it)")]
    Missing(String),
}

/// Bonds that disappeared between consecutive dump frames: (check step, atom id, atom id).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BondFrames {
    /// Broken bonds, in step order, atom ids with the smaller first.
    pub broken: Vec<(u64, u64, u64)>,
    /// Frames read.
    pub frames: usize,
}

impl BondFrames {
    /// Streams a `dump local` of (batom1, batom2), keeping only two frames in memory.
    pub fn read(reader: impl BufRead) -> std::io::Result<BondFrames> {
        let mut out = BondFrames::default();
        let mut previous: Option<HashSet<(u64, u64)>> = None;
        let mut current: HashSet<(u64, u64)> = HashSet::new();
        let mut step = 0u64;
        let mut state = 0u8; // 0 header, 1 timestep value, 2 entries
        let finish = |previous: &mut Option<HashSet<(u64, u64)>>, current: &mut HashSet<(u64, u64)>, step: u64, out: &mut BondFrames| {
            if let Some(prev) = previous.as_ref() {
                let mut gone: Vec<(u64, u64)> = prev.difference(current).copied().collect();
                gone.sort_unstable();
                out.broken.extend(gone.into_iter().map(|(a, b)| (step, a, b)));
            }
            out.frames += 1;
            *previous = Some(std::mem::take(current));
        };
        let mut in_frame = false;
        for line in reader.lines() {
            let line = line?;
            if line.starts_with("ITEM: TIMESTEP") {
                if in_frame {
                    finish(&mut previous, &mut current, step, &mut out);
                }
                state = 1;
                in_frame = true;
                continue;
            }
            if line.starts_with("ITEM: ENTRIES") {
                state = 2;
                continue;
            }
            if line.starts_with("ITEM:") {
                state = 0;
                continue;
            }
            match state {
                1 => {
                    step = line.trim().parse().map_err(|_| std::io::Error::other(format!("bad dump timestep '{line}'")))?;
                    state = 0;
                }
                2 => {
                    let mut w = line.split_whitespace().map(|t| t.parse::<f64>().map(|v| v as u64));
                    if let (Some(Ok(a)), Some(Ok(b))) = (w.next(), w.next()) {
                        current.insert((a.min(b), a.max(b)));
                    }
                }
                _ => {}
            }
        }
        if in_frame {
            finish(&mut previous, &mut current, step, &mut out);
        }
        Ok(out)
    }
}

/// Reads the deck's fix-print trace and converts it to trace rows (-P_yy / mu, strain from Ly).
pub fn read_trace_txt(path: &Path, cfg: &RunConfig) -> Result<Vec<TraceRow>, OutputError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|_| OutputError::Missing(file.clone()))?;
    let mut rows = Vec::new();
    let mut ly0 = None;
    for (k, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let bad = |message: String| OutputError::Malformed { file: file.clone(), line: k + 1, message };
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() != 6 {
            return Err(bad(format!("expected 6 fields (step pyy ly temp broken pyy_virial), found {}", w.len())));
        }
        let f = |i: usize| w[i].parse::<f64>().map_err(|_| bad(format!("'{}' is not a number", w[i])));
        let step = w[0].parse::<u64>().map_err(|_| bad(format!("'{}' is not a step", w[0])))?;
        let (pyy, ly, temp, broken, pv) = (f(1)?, f(2)?, f(3)?, f(4)?, f(5)?);
        let ly0 = *ly0.get_or_insert(ly);
        rows.push(TraceRow {
            step,
            time: step as f64 * cfg.dt,
            strain: (ly - ly0) / ly0,
            stress: -pyy / cfg.mu,
            temperature: temp,
            broken: broken as u64,
            stress_virial: -pv / cfg.mu,
            ly,
            bonds: 0,
        });
    }
    let expected = (cfg.deform_steps / cfg.thermo + 1) as usize;
    if rows.len() < expected {
        return Err(OutputError::Truncated { file, found: rows.len(), expected });
    }
    Ok(rows)
}

/// Turns LAMMPS's trace and broken-bond frames into what `springnet run` writes: trace rows
/// (cut after failure when the scene stops there), broken rows with bond ids, failure strain.
pub fn to_run_files(cfg: &RunConfig, network: &Network, mut rows: Vec<TraceRow>, frames: &BondFrames) -> Result<(Vec<TraceRow>, Vec<BrokenRow>, Option<f64>), String> {
    let n_bonds = network.bonds.len() as u64;
    let mut by_pair: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
    for (k, b) in network.bonds.iter().enumerate() {
        let (a, c) = (network.tags[b.i as usize], network.tags[b.j as usize]);
        by_pair.entry((a.min(c), a.max(c))).or_default().push(k);
    }
    let deform = Deform::new(&network.cell, cfg.strain_rate, cfg.dt, cfg.deform_steps);
    let ly0 = network.cell.len[1];
    let mut alive = vec![true; network.bonds.len()];
    let mut broken = Vec::with_capacity(frames.broken.len());
    let mut failure = None;
    let mut k = 0;
    while k < frames.broken.len() {
        let step = frames.broken[k].0;
        let (lo, hi) = deform.bounds_at(step.saturating_sub(1));
        let strain = (hi - lo - ly0) / ly0;
        while k < frames.broken.len() && frames.broken[k].0 == step {
            let (_, a, c) = frames.broken[k];
            let bond = by_pair
                .get(&(a, c))
                .and_then(|list| list.iter().copied().find(|&b| alive[b]))
                .ok_or_else(|| format!("LAMMPS broke bond {a}-{c} at step {step}, which the network does not have"))?;
            alive[bond] = false;
            let b = network.bonds[bond];
            broken.push(BrokenRow { step, strain, bond: b.id, i: network.tags[b.i as usize], j: network.tags[b.j as usize] });
            k += 1;
        }
        let first = broken.len() - broken.iter().rev().take_while(|r: &&BrokenRow| r.step == step).count();
        broken[first..].sort_by_key(|r| r.bond);
        if failure.is_none() {
            let left: Vec<Bond> = network.bonds.iter().zip(&alive).filter(|(_, &a)| a).map(|(b, _)| *b).collect();
            if !clusters(&network.cell, &network.x, &network.y, &left).percolates_y() {
                failure = Some((step, strain));
            }
        }
    }
    for r in rows.iter_mut() {
        r.bonds = n_bonds.saturating_sub(r.broken);
    }
    if let (Some((fail_step, _)), true) = (failure, cfg.until_failure) {
        // The native solver stops at the first trace row after the failing check.
        if let Some(pos) = rows.iter().position(|r| r.step >= fail_step) {
            rows.truncate(pos + 1);
        }
        broken.retain(|b| rows.last().is_some_and(|r| b.step <= r.step));
    }
    Ok((rows, broken, failure.map(|(_, strain)| strain)))
}
