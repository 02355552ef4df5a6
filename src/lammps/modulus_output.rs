//! Reading back what LAMMPS writes on the modulus deck ([`super::modulus_deck`]): the two
//! `fix ave/time` stress files and the two `fix ave/atom` position dumps, turned into the same
//! [`ModulusRun`] as the native protocol.
//!
//! Units: LAMMPS writes P_yy (reduced LJ units, kinetic part included); sigma = -P_yy / mu.
//! Positions are unwrapped (length); the boxes are the dumps' own BOX BOUNDS, so the strained box
//! is the one `change_box` made.

use crate::cell::Cell;
use crate::network::Network;
use crate::observe::nonaffinity::fluctuation_of;
use crate::protocol::modulus::{HeldAverages, ModulusProtocol, ModulusRun};
use std::path::Path;
use thiserror::Error;

/// The stress average at rest.
pub const STRESS_REST_FILE: &str = "stress_rest.txt";
/// The stress average at the applied strain.
pub const STRESS_STRAINED_FILE: &str = "stress_strained.txt";
/// Time-averaged positions at rest, with the displacement moments for dr_fluc.
pub const POSITIONS_REST_FILE: &str = "positions_rest.dump";
/// The time averages of the mean displacement over nodes at rest (x, y, squared length).
pub const COM_REST_FILE: &str = "com_rest.txt";
/// Time-averaged positions at the applied strain.
pub const POSITIONS_STRAINED_FILE: &str = "positions_strained.dump";

/// A file LAMMPS should have written is missing or not what the deck asks for.
#[derive(Debug, Error, PartialEq)]
pub enum ModulusOutputError {
    #[error("{file}: missing; LAMMPS did not finish the modulus deck (see log.lammps beside it)")]
    Missing { file: String },
    #[error("{file}, line {line}: {message}")]
    Malformed {
        file: String,
        line: usize,
        message: String,
    },
}

/// One `fix ave/atom` dump frame: the box and, per atom id 1..=n, its averaged columns.
struct AtomAverages {
    cell: Cell,
    /// columns[k] holds the values of atom id k + 1.
    columns: Vec<Vec<f64>>,
}

fn read(path: &Path) -> Result<String, ModulusOutputError> {
    std::fs::read_to_string(path).map_err(|_| ModulusOutputError::Missing {
        file: path.display().to_string(),
    })
}

fn malformed(path: &Path, line: usize, message: impl Into<String>) -> ModulusOutputError {
    ModulusOutputError::Malformed {
        file: path.display().to_string(),
        line,
        message: message.into(),
    }
}

/// The `n_values` averages in a `fix ave/time` file whose window ends at step `last_step`: its
/// last data line, "step value ...".
fn read_time_averages(
    path: &Path,
    last_step: u64,
    n_values: usize,
) -> Result<Vec<f64>, ModulusOutputError> {
    let text = read(path)?;
    let (n, line) = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .last()
        .ok_or_else(|| {
            malformed(
                path,
                1,
                format!("no averaged value (the window ends at step {last_step})"),
            )
        })?;
    let mut fields = line.split_whitespace();
    let step: Option<u64> = fields.next().and_then(|f| f.parse().ok());
    let values: Vec<f64> = fields
        .filter_map(|f| f.parse().ok())
        .filter(|v: &f64| v.is_finite())
        .collect();
    match step {
        Some(s) if s != last_step => Err(malformed(
            path,
            n + 1,
            format!("the average is of step {s}, the window ends at step {last_step}"),
        )),
        Some(_) if values.len() == n_values && line.split_whitespace().count() == n_values + 1 => {
            Ok(values)
        }
        _ => Err(malformed(
            path,
            n + 1,
            format!("expected 'step' and {n_values} finite value(s), found '{line}'"),
        )),
    }
}

/// The last frame of a `dump custom id c1 c2 ...` of `n_atoms` atoms with `n_columns` values
/// each, which must be of step `last_step` (the end of the averaging window).
fn read_atom_averages(
    path: &Path,
    n_atoms: usize,
    n_columns: usize,
    last_step: u64,
) -> Result<AtomAverages, ModulusOutputError> {
    let text = read(path)?;
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .rposition(|l| l.starts_with("ITEM: TIMESTEP"))
        .ok_or_else(|| malformed(path, 1, "no 'ITEM: TIMESTEP' frame"))?;
    let at = |k: usize| {
        lines
            .get(start + k)
            .copied()
            .ok_or_else(|| malformed(path, start + k + 1, "the frame ends early"))
    };
    for (k, item) in [
        (2, "ITEM: NUMBER OF ATOMS"),
        (4, "ITEM: BOX BOUNDS"),
        (8, "ITEM: ATOMS id"),
    ] {
        if !at(k)?.starts_with(item) {
            return Err(malformed(
                path,
                start + k + 1,
                format!("expected '{item}' (a dump custom frame)"),
            ));
        }
    }
    if at(1)?.trim().parse::<u64>().ok() != Some(last_step) {
        return Err(malformed(
            path,
            start + 2,
            format!(
                "the frame is of step '{}', the window ends at step {last_step}",
                at(1)?.trim()
            ),
        ));
    }
    let count: usize = at(3)?
        .trim()
        .parse()
        .map_err(|_| malformed(path, start + 4, "expected the number of atoms"))?;
    if count != n_atoms {
        return Err(malformed(
            path,
            start + 4,
            format!("{count} atoms; the pruned network has {n_atoms}"),
        ));
    }
    let bounds = |k: usize| -> Result<(f64, f64), ModulusOutputError> {
        let mut f = at(k)?.split_whitespace().map(str::parse::<f64>);
        match (f.next(), f.next()) {
            (Some(Ok(lo)), Some(Ok(hi))) if lo < hi => Ok((lo, hi)),
            _ => Err(malformed(
                path,
                start + k + 1,
                "expected the box bounds 'lo hi'",
            )),
        }
    };
    let ((xlo, xhi), (ylo, yhi)) = (bounds(5)?, bounds(6)?);
    let mut columns = vec![Vec::new(); n_atoms];
    for k in 0..n_atoms {
        let row = at(9 + k)?;
        let values: Vec<f64> = row
            .split_whitespace()
            .map(str::parse::<f64>)
            .collect::<Result<_, _>>()
            .map_err(|_| malformed(path, start + 10 + k, format!("not numbers: '{row}'")))?;
        let id = values.first().copied().unwrap_or(0.0);
        if values.len() != n_columns + 1
            || id < 1.0
            || id > n_atoms as f64
            || id.fract() != 0.0
            || !values.iter().all(|v| v.is_finite())
        {
            return Err(malformed(
                path,
                start + 10 + k,
                format!(
                    "expected an atom id in \
                1..={n_atoms} and {n_columns} finite values, found '{row}'"
                ),
            ));
        }
        let slot = &mut columns[id as usize - 1];
        if !slot.is_empty() {
            return Err(malformed(
                path,
                start + 10 + k,
                format!("atom {id} appears twice"),
            ));
        }
        *slot = values[1..].to_vec();
    }
    Ok(AtomAverages {
        cell: Cell::from_bounds([xlo, ylo], [xhi, yhi]),
        columns,
    })
}

/// The [`ModulusRun`] of network `seed` from the files LAMMPS wrote in `dir` on the deck of
/// `pruned` under `protocol` (springs of stiffness `mu`).
pub fn read_modulus_run(
    dir: &Path,
    seed: u64,
    pruned: &Network,
    protocol: &ModulusProtocol,
    mu: f64,
) -> Result<ModulusRun, ModulusOutputError> {
    let every = protocol.sample_every.max(1);
    let last_step = (protocol.average_steps / every).max(1) * every;
    let sigma =
        |file: &str| read_time_averages(&dir.join(file), last_step, 1).map(|pyy| -pyy[0] / mu);
    let (rest_stress, strained_stress) = (sigma(STRESS_REST_FILE)?, sigma(STRESS_STRAINED_FILE)?);
    let n = pruned.n_nodes();
    let rest = read_atom_averages(&dir.join(POSITIONS_REST_FILE), n, 5, last_step)?;
    let strained = read_atom_averages(&dir.join(POSITIONS_STRAINED_FILE), n, 2, last_step)?;
    let column = |a: &AtomAverages, c: usize| a.columns.iter().map(|v| v[c]).collect::<Vec<f64>>();
    // dr_fluc^2 = node average of <d^2> - <dx>^2 - <dy>^2, d the displacement from the start of
    // the window, less the same variance of the centre of mass (as PositionAverage::fluctuation).
    let variance: f64 = rest
        .columns
        .iter()
        .map(|v| v[4] - v[2] * v[2] - v[3] * v[3])
        .sum();
    let com = read_time_averages(&dir.join(COM_REST_FILE), last_step, 3)?;
    let com_variance = com[2] - com[0] * com[0] - com[1] * com[1];
    let averages = HeldAverages {
        rest_stress,
        strained_stress,
        rest_x: column(&rest, 0),
        rest_y: column(&rest, 1),
        strained_x: column(&strained, 0),
        strained_y: column(&strained, 1),
        dr_fluc: fluctuation_of(variance / n.max(1) as f64, com_variance),
    };
    Ok(ModulusRun::from_averages(
        seed,
        pruned,
        &rest.cell,
        &strained.cell,
        protocol.strain,
        &averages,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) {
        std::fs::write(dir.join(name), text).unwrap();
    }

    fn dump(ids: &[u64], rows: &[&str], ylo: f64, yhi: f64) -> String {
        let mut s = format!(
            "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp \
            pp pp\n0 2\n{ylo} {yhi}\n-0.5 0.5\nITEM: ATOMS id a b\n",
            ids.len()
        );
        for (id, row) in ids.iter().zip(rows) {
            s += &format!("{id} {row}\n");
        }
        s
    }

    #[test]
    fn averages_are_read_by_atom_id_and_the_window_is_checked() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let net = Network {
            cell: Cell::new(2.0, 2.0),
            x: vec![0.0, 1.0],
            y: vec![0.0, 1.0],
            vx: vec![0.0; 2],
            vy: vec![0.0; 2],
            tags: vec![1, 2],
            bonds: vec![],
            coeffs: vec![],
        };
        let protocol = ModulusProtocol {
            equilibrate_steps: 10,
            average_steps: 100,
            strain: 0.1,
            sample_every: 10,
        };
        write(
            dir,
            STRESS_REST_FILE,
            "# Time-averaged data for fix s0\n# TimeStep c_pp[2]\n100 -1\n",
        );
        write(
            dir,
            STRESS_STRAINED_FILE,
            "# Time-averaged data for fix s1\n# TimeStep c_pp[2]\n100 -3\n",
        );
        // Atom 2 first, as LAMMPS's sorted atom order may put it; atom 1 fluctuates by 0.1 in x.
        write(
            dir,
            POSITIONS_REST_FILE,
            &dump(&[2, 1], &["1 1 0 0 0", "0 0 0 0 0.01"], 0.0, 2.0),
        );
        write(
            dir,
            POSITIONS_STRAINED_FILE,
            &dump(&[1, 2], &["0 -0.1", "1 1"], -0.1, 2.1),
        );
        // The centre of mass wandered by a variance of 0.0011 - 0.01^2 = 0.001.
        write(
            dir,
            COM_REST_FILE,
            "# TimeStep c_com0[1] c_com0[2] v_com0sq\n100 0.01 0 0.0011\n",
        );
        let run = read_modulus_run(dir, 7, &net, &protocol, 1.0).unwrap();
        assert_eq!((run.stress_rest, run.stress_strained), (1.0, 3.0));
        assert!((run.youngs_modulus - 20.0).abs() < 1e-12);
        // Affine motion about the box centre: no non-affinity.
        assert!(run.gamma_mech < 1e-20, "{}", run.gamma_mech);
        assert!(
            (run.dr_fluc - (0.01f64 / 2.0 - 0.001).sqrt()).abs() < 1e-15,
            "{}",
            run.dr_fluc
        );
        write(dir, COM_REST_FILE, "100 0.01 0\n");
        let e = read_modulus_run(dir, 7, &net, &protocol, 1.0).unwrap_err();
        assert!(
            e.to_string().contains("com_rest.txt, line 1")
                && e.to_string().contains("3 finite value(s)"),
            "{e}"
        );
        write(dir, COM_REST_FILE, "100 0.01 0 0.0011\n");

        write(dir, STRESS_STRAINED_FILE, "# TimeStep c_pp[2]\n90 -3\n");
        let e = read_modulus_run(dir, 7, &net, &protocol, 1.0).unwrap_err();
        assert!(
            e.to_string().contains("stress_strained.txt, line 2")
                && e.to_string().contains("step 90"),
            "{e}"
        );
        write(dir, STRESS_STRAINED_FILE, "100 -3\n");
        write(
            dir,
            POSITIONS_STRAINED_FILE,
            &dump(&[1, 1], &["0 -0.1", "1 1.1"], -0.1, 2.1),
        );
        let e = read_modulus_run(dir, 7, &net, &protocol, 1.0).unwrap_err();
        assert!(e.to_string().contains("atom 1 appears twice"), "{e}");
        std::fs::remove_file(dir.join(POSITIONS_STRAINED_FILE)).unwrap();
        assert!(matches!(
            read_modulus_run(dir, 7, &net, &protocol, 1.0),
            Err(ModulusOutputError::Missing { .. })
        ));
    }
}
