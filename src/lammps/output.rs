//! LAMMPS's output turned into the run-folder files the native solver writes: the fix-print
//! trace (step, P_yy, Ly, T, cumulative breaks, virial-only P_yy) and the broken bonds, found as
//! the difference between consecutive frames of the intact-bond dump.

use super::deck::deformation_start;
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
    Malformed {
        file: String,
        line: usize,
        message: String,
    },
    #[error(
        "{file}: LAMMPS output is truncated: {found} trace rows where the deck writes \
        {expected} (was LAMMPS killed?)"
    )]
    Truncated {
        file: String,
        found: usize,
        expected: usize,
    },
    #[error("{0}: missing; LAMMPS did not write its trace (see log.lammps beside it)")]
    Missing(String),
}

/// Bonds that disappeared between consecutive dump frames: (check step, atom id, atom id).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BondFrames {
    /// Broken bonds, in step order (LAMMPS's timestep), atom ids with the smaller first.
    pub broken: Vec<(u64, u64, u64)>,
    /// Frames read.
    pub frames: usize,
}

impl BondFrames {
    /// Streams a `dump local` of (batom1, batom2), keeping only two frames in memory. A frame
    /// whose entries do not match its NUMBER OF ENTRIES (a truncated last frame, say) or an
    /// entry line that is not two ids is an error, never data: a missing entry would read as a
    /// broken bond.
    pub fn read(reader: impl BufRead) -> std::io::Result<BondFrames> {
        let bad = |message: String| std::io::Error::new(std::io::ErrorKind::InvalidData, message);
        let mut out = BondFrames::default();
        let mut previous: Option<HashSet<(u64, u64)>> = None;
        let mut current: HashSet<(u64, u64)> = HashSet::new();
        let (mut step, mut declared, mut seen) = (0u64, None::<usize>, 0usize);
        #[derive(PartialEq)]
        enum State {
            Header,
            Timestep,
            Count,
            Entries,
        }
        let mut state = State::Header;
        let mut in_frame = false;
        let finish = |previous: &mut Option<HashSet<(u64, u64)>>,
                      current: &mut HashSet<(u64, u64)>,
                      step: u64,
                      declared: Option<usize>,
                      seen: usize,
                      out: &mut BondFrames|
         -> std::io::Result<()> {
            match declared {
                Some(n) if n == seen => {}
                Some(n) => {
                    return Err(bad(format!(
                        "the frame of step {step} has {seen} of its {n} entries (truncated?)"
                    )))
                }
                None => {
                    return Err(bad(format!(
                        "the frame of step {step} has no NUMBER OF ENTRIES"
                    )))
                }
            }
            if let Some(prev) = previous.as_ref() {
                let mut gone: Vec<(u64, u64)> = prev.difference(current).copied().collect();
                gone.sort_unstable();
                out.broken
                    .extend(gone.into_iter().map(|(a, b)| (step, a, b)));
            }
            out.frames += 1;
            *previous = Some(std::mem::take(current));
            Ok(())
        };
        for (number, line) in reader.lines().enumerate() {
            let line = line?;
            if line.starts_with("ITEM: TIMESTEP") {
                if in_frame {
                    finish(&mut previous, &mut current, step, declared, seen, &mut out)?;
                }
                (state, in_frame, declared, seen) = (State::Timestep, true, None, 0);
                continue;
            }
            if line.starts_with("ITEM: NUMBER OF ENTRIES") {
                state = State::Count;
                continue;
            }
            if line.starts_with("ITEM: ENTRIES") {
                state = State::Entries;
                continue;
            }
            if line.starts_with("ITEM:") {
                state = State::Header;
                continue;
            }
            match state {
                State::Timestep => {
                    step = line.trim().parse().map_err(|_| {
                        bad(format!("line {}: bad dump timestep '{line}'", number + 1))
                    })?;
                    state = State::Header;
                }
                State::Count => {
                    declared = Some(line.trim().parse().map_err(|_| {
                        bad(format!(
                            "line {}: bad NUMBER OF ENTRIES '{line}'",
                            number + 1
                        ))
                    })?);
                    state = State::Header;
                }
                State::Entries => {
                    let mut w = line.split_whitespace().map(|t| {
                        t.parse::<f64>()
                            .ok()
                            .filter(|v| v.fract() == 0.0 && *v >= 1.0)
                            .map(|v| v as u64)
                    });
                    match (w.next(), w.next()) {
                        (Some(Some(a)), Some(Some(b))) => {
                            current.insert((a.min(b), a.max(b)));
                            seen += 1;
                        }
                        _ => {
                            return Err(bad(format!(
                                "line {}: '{line}' is not a pair of atom ids",
                                number + 1
                            )))
                        }
                    }
                }
                State::Header => {}
            }
        }
        if in_frame {
            finish(&mut previous, &mut current, step, declared, seen, &mut out)?;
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
    let start = deformation_start(cfg);
    for (k, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let bad = |message: String| OutputError::Malformed {
            file: file.clone(),
            line: k + 1,
            message,
        };
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() != 6 {
            return Err(bad(format!(
                "expected 6 fields (step pyy ly temp broken pyy_virial), found {}",
                w.len()
            )));
        }
        let f = |i: usize| {
            w[i].parse::<f64>()
                .map_err(|_| bad(format!("'{}' is not a number", w[i])))
        };
        let step = w[0]
            .parse::<u64>()
            .ok()
            .and_then(|s| s.checked_sub(start))
            .ok_or_else(|| bad(format!("'{}' is not a step of the deformation", w[0])))?;
        let (pyy, ly, temp, broken, pv) = (f(1)?, f(2)?, f(3)?, f(4)?, f(5)?);
        let ly0 = *ly0.get_or_insert(ly);
        let strain = (ly - ly0) / ly0;
        rows.push(TraceRow {
            step,
            // AQS: the nominal time at the scene's strain rate, as the native trace gives it.
            time: match cfg.aqs {
                Some(_) => strain / cfg.strain_rate,
                None => step as f64 * cfg.dt,
            },
            strain,
            stress: -pyy / cfg.mu,
            temperature: temp,
            broken: broken as u64,
            stress_virial: -pv / cfg.mu,
            ly,
            bonds: 0,
        });
    }
    let expected = match &cfg.aqs {
        Some(aqs) => aqs.steps(cfg.max_strain) + 1,
        None => cfg.deform_steps / cfg.thermo + 1,
    } as usize;
    if rows.len() < expected {
        return Err(OutputError::Truncated {
            file,
            found: rows.len(),
            expected,
        });
    }
    Ok(rows)
}

/// What [`to_run_files`] makes of a LAMMPS run: trace rows, broken rows, the failure strain.
pub type RunFiles = (Vec<TraceRow>, Vec<BrokenRow>, Option<f64>);

/// Turns LAMMPS's trace and broken-bond frames into what `springnet run` writes: trace rows
/// (cut after failure when the scene stops there), broken rows with bond ids, failure strain.
pub fn to_run_files(
    cfg: &RunConfig,
    network: &Network,
    mut rows: Vec<TraceRow>,
    frames: &BondFrames,
) -> Result<RunFiles, String> {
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
    // Check steps from the deformation's start: before it, when bonds break in the
    // equilibration too.
    let start = deformation_start(cfg) as i64;
    let step_of = |k: usize| frames.broken[k].0 as i64 - start;
    let mut k = 0;
    while k < frames.broken.len() {
        let step = step_of(k);
        // A check sees the box of the step before it; the equilibration's box is the rest box.
        let (lo, hi) = deform.bounds_at((step - 1).max(0) as u64);
        let strain = (hi - lo - ly0) / ly0;
        while k < frames.broken.len() && step_of(k) == step {
            let (_, a, c) = frames.broken[k];
            let bond = by_pair
                .get(&(a, c))
                .and_then(|list| list.iter().copied().find(|&b| alive[b]))
                .ok_or_else(|| {
                    format!(
                        "LAMMPS broke bond {a}-{c} at step {step}, which the network does not have"
                    )
                })?;
            alive[bond] = false;
            let b = network.bonds[bond];
            broken.push(BrokenRow {
                step,
                strain,
                bond: b.id,
                i: network.tags[b.i as usize],
                j: network.tags[b.j as usize],
            });
            k += 1;
        }
        let first = broken.len()
            - broken
                .iter()
                .rev()
                .take_while(|r: &&BrokenRow| r.step == step)
                .count();
        broken[first..].sort_by_key(|r| r.bond);
        if failure.is_none() {
            let left: Vec<Bond> = network
                .bonds
                .iter()
                .zip(&alive)
                .filter(|(_, &a)| a)
                .map(|(b, _)| *b)
                .collect();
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
        if let Some(pos) = rows.iter().position(|r| r.step as i64 >= fail_step) {
            rows.truncate(pos + 1);
        }
        broken.retain(|b| rows.last().is_some_and(|r| b.step <= r.step as i64));
    }
    Ok((rows, broken, failure.map(|(_, strain)| strain)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `dump local` frame of `pairs` at `step`, with `declared` as its NUMBER OF ENTRIES.
    fn frame(step: u64, declared: usize, pairs: &[(u64, u64)]) -> String {
        let mut s = format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{declared}\nITEM: \
            BOX BOUNDS pp pp pp\n0 1\n0 1\n-0.5 0.5\nITEM: ENTRIES c_bl[1] c_bl[2]\n"
        );
        for (a, b) in pairs {
            s += &format!("{a} {b}\n");
        }
        s
    }

    #[test]
    fn bonds_gone_between_frames_are_the_broken_ones() {
        let text = frame(0, 3, &[(1, 2), (2, 3), (3, 4)]) + &frame(100, 2, &[(2, 1), (3, 4)]);
        let frames = BondFrames::read(text.as_bytes()).unwrap();
        assert_eq!((frames.frames, frames.broken), (2, vec![(100, 2, 3)]));
    }

    #[test]
    fn a_truncated_last_frame_is_an_error_not_broken_bonds() {
        let text = frame(0, 3, &[(1, 2), (2, 3), (3, 4)]) + &frame(100, 3, &[(1, 2)]);
        let err = BondFrames::read(text.as_bytes()).unwrap_err();
        assert!(
            err.to_string().contains("step 100 has 1 of its 3 entries"),
            "{err}"
        );
    }

    #[test]
    fn an_entry_that_is_not_two_atom_ids_is_an_error() {
        let text = frame(0, 2, &[(1, 2)]) + "3 x\n";
        let err = BondFrames::read(text.as_bytes()).unwrap_err();
        assert!(
            err.to_string().contains("is not a pair of atom ids"),
            "{err}"
        );
    }
}
