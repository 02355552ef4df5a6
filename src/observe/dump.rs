//! Snapshots in LAMMPS's text dump format (`dump custom id type x y z ix iy iz`: wrapped
//! positions and image flags), which OVITO and VMD read: a writer that taps a run's snapshots
//! (deformation frames in `dump.lammpstrj`, equilibration frames in
//! `dump.equilibrate.lammpstrj`, each run numbered from its own step 0 as LAMMPS's
//! `reset_timestep 0` does), the intact bonds of each frame as a LAMMPS `dump local`
//! (`dump.bonds.lammpstrj`: the two atom ids, the length, the extension beyond the rupture
//! length), and a reader for the analysis.

use crate::cell::Cell;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::Path;

/// Dump of the deformation run.
pub const DUMP_FILE: &str = "dump.lammpstrj";
/// Dump of the equilibration run.
pub const EQUILIBRATE_DUMP_FILE: &str = "dump.equilibrate.lammpstrj";
/// The intact bonds of each deformation frame (`--dump-bonds`).
pub const BONDS_DUMP_FILE: &str = "dump.bonds.lammpstrj";

/// Image flags: how many box lengths each node has crossed since the first frame it was seen,
/// counted from the jumps of its fractional coordinates between frames (a node moves far less
/// than half a box between frames). Unwrapped position = x + ix Lx, y + iy Ly.
#[derive(Clone, Debug, Default)]
pub struct ImageFlags {
    fraction: Vec<[f64; 2]>,
    /// Per node, (ix, iy).
    pub image: Vec<[i64; 2]>,
}

impl ImageFlags {
    /// Updates the flags with the positions of a new frame.
    pub fn update(&mut self, cell: &Cell, x: &[f64], y: &[f64]) {
        let fraction = |k: usize| [cell.to_fraction(0, x[k]), cell.to_fraction(1, y[k])];
        if self.fraction.len() != x.len() {
            self.fraction = (0..x.len()).map(fraction).collect();
            self.image = vec![[0, 0]; x.len()];
            return;
        }
        for (k, (before, image)) in self.fraction.iter_mut().zip(&mut self.image).enumerate() {
            let now = fraction(k);
            for ((was, is), flag) in before.iter().zip(now).zip(image.iter_mut()) {
                // Wrapped down by a box length (from near 1 to near 0): one box further up.
                let jump = is - was;
                if jump < -0.5 {
                    *flag += 1;
                } else if jump > 0.5 {
                    *flag -= 1;
                }
            }
            *before = now;
        }
    }
}
/// Writes one frame: positions of every node with its atom id and image flags, z = 0, box z from
/// -0.5 to 0.5 (as LAMMPS's 2D default).
pub fn write_frame(
    out: &mut impl Write,
    step: u64,
    cell: &Cell,
    tags: &[u64],
    x: &[f64],
    y: &[f64],
    images: &ImageFlags,
) -> io::Result<()> {
    write_header(out, step, "ATOMS", x.len(), cell)?;
    writeln!(out, "ITEM: ATOMS id type x y z ix iy iz")?;
    for k in 0..x.len() {
        let [ix, iy] = images.image.get(k).copied().unwrap_or([0, 0]);
        writeln!(out, "{} 1 {:?} {:?} 0 {ix} {iy} 0", tags[k], x[k], y[k])?;
    }
    Ok(())
}

/// A frame's header: its step, its count of `what` (ATOMS, ENTRIES) and the periodic box, z
/// from -0.5 to 0.5 (LAMMPS's 2D default).
fn write_header(
    out: &mut impl Write,
    step: u64,
    what: &str,
    count: usize,
    cell: &Cell,
) -> io::Result<()> {
    writeln!(
        out,
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {what}\n{count}\nITEM: BOX BOUNDS pp pp pp\n{:?} \
         {:?}\n{:?} {:?}\n-0.5 0.5",
        cell.lo[0], cell.hi[0], cell.lo[1], cell.hi[1]
    )
}

/// Writes the intact bonds of one frame as a LAMMPS `dump local` (OVITO's dump local reader loads
/// it with the Load trajectory modifier): per bond the two atom ids, the minimum-image length
/// and its extension `length - reference[its kind]` (length units; the reference is the bond's
/// rupture length r0 + lambda, or r0 when unbreakable: a bond breaks when its extension turns
/// positive).
#[allow(clippy::too_many_arguments)]
pub fn write_bond_frame(
    out: &mut impl Write,
    step: u64,
    cell: &Cell,
    tags: &[u64],
    x: &[f64],
    y: &[f64],
    bonds: &crate::forces::BondList,
    reference: &[f64],
) -> io::Result<()> {
    write_header(out, step, "ENTRIES", bonds.len(), cell)?;
    writeln!(out, "ITEM: ENTRIES batom1 batom2 length extension")?;
    for k in 0..bonds.len() {
        let (i, j) = (bonds.i[k] as usize, bonds.j[k] as usize);
        let (dx, dy) = cell.displacement(x[i], y[i], x[j], y[j]);
        let length = dx.hypot(dy);
        writeln!(
            out,
            "{} {} {length:?} {:?}",
            tags[i],
            tags[j],
            length - reference[bonds.kind[k] as usize]
        )?;
    }
    Ok(())
}

/// One frame read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Timestep of its run.
    pub step: u64,
    /// The box.
    pub cell: Cell,
    /// Atom ids.
    pub ids: Vec<u64>,
    /// Positions (length).
    pub x: Vec<f64>,
    /// Positions (length).
    pub y: Vec<f64>,
}

/// Atoms a frame reserves room for up front: the count comes from the file, which may lie; a
/// longer frame grows as its lines arrive, and a count beyond the lines there are is an error.
const PREALLOCATED_ATOMS: usize = 1 << 20;

/// Reads every frame of a dump written by [`write_frame`] (or by LAMMPS with the same columns).
pub fn read_frames(path: &Path) -> Result<Vec<Frame>, String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = BufReader::new(file).lines().enumerate();
    let mut frames = Vec::new();
    let bad = |n: usize, what: &str| format!("{}:{}: {what}", path.display(), n + 1);
    let mut next = |what: &str| -> Result<(usize, String), String> {
        match lines.next() {
            Some((n, Ok(l))) => Ok((n, l)),
            Some((n, Err(e))) => Err(bad(n, &e.to_string())),
            None => Err(format!(
                "{}: ends inside a frame (expected {what})",
                path.display()
            )),
        }
    };
    // The end of the file between frames ends the dump.
    while let Ok((n, head)) = next("ITEM: TIMESTEP") {
        if head.trim().is_empty() {
            continue;
        }
        if head.trim() != "ITEM: TIMESTEP" {
            return Err(bad(n, "expected ITEM: TIMESTEP"));
        }
        let (n, l) = next("the timestep")?;
        let step = l.trim().parse().map_err(|_| bad(n, "bad timestep"))?;
        next("ITEM: NUMBER OF ATOMS")?;
        let (n, l) = next("the atom count")?;
        let count: usize = l.trim().parse().map_err(|_| bad(n, "bad atom count"))?;
        next("ITEM: BOX BOUNDS")?;
        let mut bounds = [[0.0; 2]; 2];
        for b in &mut bounds {
            let (n, l) = next("box bounds")?;
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|t| t.parse().ok())
                .collect();
            if v.len() < 2 {
                return Err(bad(n, "bad box bounds"));
            }
            *b = [v[0], v[1]];
        }
        next("z bounds")?;
        let (n, l) = next("ITEM: ATOMS")?;
        if l.split_whitespace().skip(2).take(3).collect::<Vec<_>>() != ["id", "type", "x"] {
            return Err(bad(n, "expected ITEM: ATOMS id type x y z"));
        }
        let mut frame = Frame {
            step,
            cell: Cell::from_bounds([bounds[0][0], bounds[1][0]], [bounds[0][1], bounds[1][1]]),
            ids: Vec::with_capacity(count.min(PREALLOCATED_ATOMS)),
            x: Vec::with_capacity(count.min(PREALLOCATED_ATOMS)),
            y: Vec::with_capacity(count.min(PREALLOCATED_ATOMS)),
        };
        for _ in 0..count {
            let (n, l) = next("an atom line")?;
            let t: Vec<&str> = l.split_whitespace().collect();
            let parse = |k: usize| {
                t.get(k)
                    .and_then(|v| v.parse::<f64>().ok())
                    .ok_or_else(|| bad(n, "bad atom line"))
            };
            frame.ids.push(
                t.first()
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| bad(n, "bad atom id"))?,
            );
            frame.x.push(parse(2)?);
            frame.y.push(parse(3)?);
        }
        frames.push(frame);
    }
    Ok(frames)
}

/// Checks a dump interval: snapshots are offered on trace-row steps only.
pub fn check_every(every: u64, thermo: u64) -> Result<(), String> {
    if every == 0 || !every.is_multiple_of(thermo.max(1)) {
        return Err(format!(
            "--dump {every}: must be a positive multiple of --thermo {thermo} \
            (snapshots are taken on trace rows)"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dump_whose_atom_count_lies_is_an_error_not_an_abort() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("dump.lammpstrj");
        let frame = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1000000000000000000\nITEM: BOX \
            BOUNDS pp pp pp\n0 4\n0 4\n-0.5 0.5\nITEM: ATOMS id type x y z\n1 1 0.5 0.5 0\n2 1 \
            1.5 0.5 0\n";
        std::fs::write(&path, frame).unwrap();
        let e = read_frames(&path).unwrap_err();
        assert!(e.contains("ends inside a frame"), "{e}");
    }

    #[test]
    fn image_flags_count_the_box_crossings() {
        let cell = Cell::new(4.0, 4.0);
        let mut images = ImageFlags::default();
        // Node 0 walks right across x = 4 (wrapped to 0.1), node 1 down across y = 0.
        images.update(&cell, &[3.9, 1.0], &[1.0, 0.1]);
        images.update(&cell, &[0.1, 1.0], &[1.0, 3.9]);
        assert_eq!(images.image, vec![[1, 0], [0, -1]]);
        images.update(&cell, &[3.95, 1.0], &[1.0, 0.2]);
        assert_eq!(images.image, vec![[0, 0], [0, 0]]);
    }

    #[test]
    fn frames_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d.lammpstrj");
        let cell = Cell::from_bounds([0.0, -0.1], [4.0, 3.6]);
        let mut f = File::create(&path).unwrap();
        let images = ImageFlags::default();
        write_frame(
            &mut f,
            0,
            &cell,
            &[1, 2],
            &[0.1, 1.0 / 3.0],
            &[0.5, 2.25],
            &images,
        )
        .unwrap();
        write_frame(
            &mut f,
            100,
            &cell,
            &[1, 2],
            &[0.2, 1.0],
            &[0.6, 2.0],
            &images,
        )
        .unwrap();
        drop(f);
        let frames = read_frames(&path).unwrap();
        assert_eq!(frames.len(), 2);
        assert_eq!(frames[0].x[1], 1.0 / 3.0);
        assert_eq!(frames[1].step, 100);
        assert_eq!(frames[1].cell, cell);
        assert_eq!(frames[0].ids, vec![1, 2]);
    }
}
