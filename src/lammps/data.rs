//! LAMMPS data files (atom_style bond, 2D): the writer the deck uses (one atom type, one bond
//! type) and a strict reader for `--network FILE` (any number of atom and bond types, as long as
//! their masses are 1 and their springs the scene's: the nodes and bonds are then alike, and the
//! decks written from the file use one type of each). The reader keeps the file's atom order (LAMMPS's
//! local order on one rank) and puts the bonds in LAMMPS's bond-list order: by storing atom
//! (atom1) in atom order, then in file order. What the file says of the physics (its `Bond
//! Coeffs`) is kept and held to the scene before a run ([`DataFile::check_against`]), with the
//! network's geometry: nothing in the file is ignored without a word.

use crate::cell::Cell;
use crate::network::{Bond, Harmonic, Network};
use crate::observe::files::write_atomic;
use crate::protocol::bond_types::BondTypes;
use crate::protocol::sink::Snapshot;
use crate::rundir::{
    write_network_note, BondType, EndHook, NetworkNote, FINAL_DATA_FILE, NETWORK_DATA_FILE,
};
use crate::scene::RunConfig;
use crate::units::REST_LENGTH;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;
use thiserror::Error;

/// A data file that cannot be used, with the file and line.
#[derive(Debug, Error, PartialEq)]
#[error("{file}{}: {message}", if *line > 0 { format!(":{line}") } else { String::new() })]
pub struct DataError {
    /// File name as given.
    pub file: String,
    /// 1-based line number (0 when the problem is the file as a whole).
    pub line: usize,
    /// What is wrong and what to do.
    pub message: String,
}

/// One `Bond Coeffs` line, read as `bond_style harmonic`: E = K (r - r0)^2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondCoeff {
    /// 1-based line number in the file.
    pub line: usize,
    /// Bond type.
    pub bond_type: u64,
    /// K (energy / length^2), LAMMPS's convention: the spring constant is 2 K.
    pub k: f64,
    /// Rest length r0 (length units).
    pub r0: f64,
}

/// A data file read: the network and what the file says of its springs.
#[derive(Clone, Debug)]
pub struct DataFile {
    /// File name as given.
    pub file: String,
    /// The network, in LAMMPS's atom and bond-list order.
    pub network: Network,
    /// The `Bond Coeffs` lines, in file order (empty when the file has none).
    pub bond_coeffs: Vec<BondCoeff>,
    /// The line of each bond of `network.bonds`, in the same order.
    pub bond_lines: Vec<usize>,
    /// SHA-256 of the file's bytes (hex).
    pub sha256: String,
    /// Atom types the header declares (their masses are all one, [`DataFile::mass`]).
    pub atom_types: usize,
    /// Bond types the header declares (each bond's type is its [`crate::network::Bond::kind`]
    /// + 1; their springs are in `network.coeffs`, or the scene's where the file has none).
    pub bond_types: usize,
    /// The mass of every node (mass units): the `Masses` section's one value, 1 without it.
    pub mass: f64,
}

/// Empty strips of the box narrower than this (length units, two rest lengths) are gaps of a
/// network, not a box larger than the network.
pub const EMPTY_STRIP: f64 = 2.0 * REST_LENGTH;

/// Bonds of an unbreakable scene stretched beyond this fraction of their rest length start with
/// enough stored energy to heat the network: they are named up front.
pub const STRETCHED_UNBREAKABLE: f64 = 0.1;

impl DataFile {
    /// The line of the bond with this id (0 when it has none).
    fn line_of_bond(&self, id: u64) -> usize {
        self.network
            .bonds
            .iter()
            .position(|b| b.id == id)
            .map_or(0, |k| self.bond_lines[k])
    }

    fn error(&self, line: usize, message: String) -> DataError {
        DataError {
            file: self.file.clone(),
            line,
            message,
        }
    }

    /// Holds the file to the scene before anything runs. Refused: a `[break_stretch_by_type]`
    /// type the file does not declare, and a bond across an empty strip of the box (a sheet in
    /// a larger box), with the line. Returned as warnings: bonds that start beyond their rupture
    /// length r0 + lambda (or, unbreakable, stretched by more than 10 % of r0), with their count
    /// and the first.
    pub fn check_against(&self, cfg: &RunConfig) -> Result<Vec<String>, DataError> {
        if let Some(t) = cfg
            .break_stretch_by_type
            .keys()
            .find(|&&t| t as usize > self.bond_types)
        {
            return Err(self.error(
                0,
                format!(
                    "the scene's [break_stretch_by_type] names bond type {t}; this file declares \
                     {} bond type{}",
                    self.bond_types,
                    if self.bond_types == 1 { "" } else { "s" }
                ),
            ));
        }
        let net = &self.network;
        if let Some(c) = net.bond_across_empty_strip(EMPTY_STRIP) {
            let axis = ["x", "y"][c.axis];
            return Err(self.error(
                self.line_of_bond(c.bond.id),
                format!(
                    "bond {} (atoms {}-{}) is {:.4} long and spans an empty strip {axis} in \
                     ({}, {}) of a box {} long: the box is larger than the network along {axis}, \
                     so its bonds across the boundary are stretched across the gap; give the box \
                     the network's period along {axis}, or remove the bonds across it",
                    c.bond.id,
                    c.bond.atoms.0,
                    c.bond.atoms.1,
                    c.bond.length,
                    c.strip.0,
                    c.strip.1,
                    c.box_length
                ),
            ));
        }
        let types = BondTypes::of(cfg, net).map_err(|e| self.error(0, e.to_string()))?;
        let type_of = |k: usize| &types.types[types.kind[k] as usize];
        let limit = |k: usize| match cfg.break_stretch {
            Some(_) => type_of(k).break_length.unwrap_or(f64::INFINITY),
            None => type_of(k).spring.rest_length * (1.0 + STRETCHED_UNBREAKABLE),
        };
        let what = match cfg.break_stretch {
            Some(_) => "their rupture length r0 + lambda; they break at the first check",
            None => {
                "1.1 r0 (10 % stretch); they start with stored elastic energy, which heats the \
                 network"
            }
        };
        Ok(net
            .bonds_longer_than(limit)
            .map(|long| {
                let first = net.bonds.iter().position(|b| b.id == long.first.id);
                format!(
                    "{}:{}: {} of {} bonds start longer than {what} (the first: bond {}, atoms \
                     {}-{}, length {:.4} against {})",
                    self.file,
                    self.line_of_bond(long.first.id),
                    long.count,
                    net.bonds.len(),
                    long.first.id,
                    long.first.atoms.0,
                    long.first.atoms.1,
                    long.first.length,
                    first.map_or(f64::NAN, limit)
                )
            })
            .into_iter()
            .collect())
    }
}

impl DataFile {
    /// What the records of a run on this file say of its network (`cfg`'s springs where the
    /// file gives none).
    pub fn note(&self, cfg: &RunConfig) -> NetworkNote {
        let cell = &self.network.cell;
        let bond_types = match self.bond_coeffs.as_slice() {
            [] => (1..=self.bond_types as u64)
                .map(|bond_type| BondType {
                    bond_type,
                    k: cfg.spring_k(),
                    r0: REST_LENGTH,
                    from_file: false,
                })
                .collect(),
            coeffs => coeffs
                .iter()
                .map(|c| BondType {
                    bond_type: c.bond_type,
                    k: c.k,
                    r0: c.r0,
                    from_file: true,
                })
                .collect(),
        };
        NetworkNote {
            source: "file".into(),
            path: self.file.clone(),
            sha256: self.sha256.clone(),
            n_nodes: self.network.n_nodes(),
            n_bonds: self.network.bonds.len(),
            box_bounds: [[cell.lo[0], cell.hi[0]], [cell.lo[1], cell.hi[1]]],
            atom_types: self.atom_types,
            mass: self.mass,
            bond_types,
        }
    }

    /// Where the network came from.
    pub fn origin(&self) -> NetworkOrigin {
        NetworkOrigin::File {
            path: self.file.clone(),
            sha256: self.sha256.clone(),
        }
    }

    /// Writes into the run folder `dir`, before the run: `network.data` (the network as read, in
    /// LAMMPS's order, for LAMMPS and OVITO) and `network.json` (its note).
    pub fn record_in(&self, dir: &Path, cfg: &RunConfig) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        let kinds: Vec<u32> = self.network.bonds.iter().map(|b| b.kind).collect();
        let layout = DataLayout {
            bond_kind: &kinds,
            bond_types: self.bond_types,
            mass: self.mass,
            coeffs: &self.network.coeffs,
        };
        let data = write_data_with(&self.network, &self.origin().title(cfg), &layout);
        write_atomic(&dir.join(NETWORK_DATA_FILE), data.as_bytes())?;
        write_network_note(dir, &self.note(cfg))
    }
}

/// Where a network came from, for a deck's header and the title of the data files written.
#[derive(Clone, Debug, PartialEq)]
pub enum NetworkOrigin {
    /// The generated lattice of the scene (its L, p and seed).
    Lattice,
    /// A data file, by path and SHA-256.
    File {
        /// The path as given.
        path: String,
        /// SHA-256 of its bytes (hex).
        sha256: String,
    },
}

impl NetworkOrigin {
    /// "L = 16, p = 0.65, seed 1" or "read from tri8.data, sha256 ab12...".
    pub fn describe(&self, cfg: &RunConfig) -> String {
        match self {
            NetworkOrigin::Lattice => format!("L = {}, p = {}, seed {}", cfg.size, cfg.p, cfg.seed),
            NetworkOrigin::File { path, sha256 } => format!("read from {path}, sha256 {sha256}"),
        }
    }

    /// The title line of a data file of this network.
    pub fn title(&self, cfg: &RunConfig) -> String {
        format!(
            "springnet network: {} (atom_style bond)",
            self.describe(cfg)
        )
    }
}

/// Records in the folder `dir` where its run's network comes from: a file's `network.data` and
/// `network.json` ([`DataFile::record_in`]), or, for the generated lattice, no `network.json`
/// (one left by an earlier run on a file is removed, so no record names a file that did not
/// run).
pub fn record_origin(dir: &Path, file: Option<&DataFile>, cfg: &RunConfig) -> std::io::Result<()> {
    match file {
        Some(file) => file.record_in(dir, cfg),
        None => match std::fs::remove_file(dir.join(crate::rundir::NETWORK_NOTE_FILE)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
            _ => Ok(()),
        },
    }
}

/// Writes the generated lattice of `cfg` as `DIR/network.data` (a run given `--write-network`).
pub fn record_lattice(network: &Network, cfg: &RunConfig, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let text = write_data(network, &NetworkOrigin::Lattice.title(cfg));
    write_atomic(&dir.join(NETWORK_DATA_FILE), text.as_bytes())
}

/// A hook for a native run ([`crate::rundir::NativeRun::on_finished`]) that writes the state at
/// the end of the run as `dir/final.data`: positions wrapped into the final box, velocities,
/// the intact bonds with their ids and atom ids, one bond type per run type of `types` with its
/// `Bond Coeffs`, and the nodes' `mass`. Written atomically, so a killed run leaves none.
pub fn final_network_hook(dir: &Path, types: &BondTypes, mass: f64) -> EndHook {
    let path = dir.join(FINAL_DATA_FILE);
    let coeffs: Vec<Harmonic> = types
        .types
        .iter()
        .map(|t| Harmonic {
            k: t.spring.k,
            r0: t.spring.rest_length,
        })
        .collect();
    Box::new(move |end: &Snapshot| {
        let cell = end.cell.clone();
        let wrap = |axis: usize, v: &[f64]| -> Vec<f64> {
            v.iter().map(|&c| cell.wrap(axis, c)).collect()
        };
        let b = end.bonds;
        let network = Network {
            x: wrap(0, end.x),
            y: wrap(1, end.y),
            vx: end.vx.to_vec(),
            vy: end.vy.to_vec(),
            tags: end.tags.to_vec(),
            bonds: (0..b.i.len())
                .map(|k| Bond {
                    i: b.i[k],
                    j: b.j[k],
                    id: b.id[k],
                    kind: b.kind[k],
                })
                .collect(),
            coeffs: coeffs.clone(),
            cell,
        };
        let layout = DataLayout {
            bond_kind: &b.kind,
            bond_types: coeffs.len().max(1),
            mass,
            coeffs: &coeffs,
        };
        let title = format!(
            "springnet network at the end of the run: step {} of the deformation, strain {:?} \
             (atom_style bond)",
            end.step, end.strain
        );
        write_atomic(&path, write_data_with(&network, &title, &layout).as_bytes())
    })
}

/// SHA-256 of `bytes` as lower-case hex.
fn hex_sha256(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Most atom or bond types a data file may declare.
pub const MAX_TYPES: usize = 1024;

/// Largest file the reader accepts (bytes); a network of 4096^2 nodes needs about 1.5 GB.
pub const MAX_DATA_FILE_BYTES: u64 = 4 << 30;

/// How a data file states its network's types: bond types, mass, coefficients.
#[derive(Clone, Copy, Debug)]
pub struct DataLayout<'a> {
    /// Each bond's type, 0-based, in list order (written + 1); empty: every bond type 1.
    pub bond_kind: &'a [u32],
    /// Bond types the header declares.
    pub bond_types: usize,
    /// The mass of every node (one atom type).
    pub mass: f64,
    /// A `Bond Coeffs # harmonic` section by type; empty: none (the deck's `bond_coeff` lines
    /// give them; a data file with the section needs `bond_style harmonic` before `read_data`).
    pub coeffs: &'a [Harmonic],
}

impl DataLayout<'static> {
    /// One bond type, mass 1, no coefficients: the generated lattice.
    pub const PLAIN: DataLayout<'static> = DataLayout {
        bond_kind: &[],
        bond_types: 1,
        mass: crate::units::MASS,
        coeffs: &[],
    };
}

/// Writes `network` as a data file; numbers are written so they read back as the same doubles.
/// One atom type of mass 1, one bond type.
pub fn write_data(network: &Network, title: &str) -> String {
    write_data_with(network, title, &DataLayout::PLAIN)
}

/// [`write_data`] with the types of `layout`.
pub fn write_data_with(network: &Network, title: &str, layout: &DataLayout) -> String {
    let mut s = String::with_capacity(64 * (network.n_nodes() + network.bonds.len()) + 512);
    let c = &network.cell;
    let _ = writeln!(s, "{}", title.replace('\n', " "));
    let _ = writeln!(s);
    let _ = writeln!(s, "{} atoms", network.n_nodes());
    let _ = writeln!(s, "{} bonds", network.bonds.len());
    let _ = writeln!(s, "1 atom types");
    let _ = writeln!(s, "{} bond types", layout.bond_types);
    let _ = writeln!(s);
    let _ = writeln!(s, "{:?} {:?} xlo xhi", c.lo[0], c.hi[0]);
    let _ = writeln!(s, "{:?} {:?} ylo yhi", c.lo[1], c.hi[1]);
    let _ = writeln!(s, "-0.5 0.5 zlo zhi");
    let _ = writeln!(s, "\nMasses\n\n1 {:?}", layout.mass);
    if !layout.coeffs.is_empty() {
        let _ = writeln!(s, "\nBond Coeffs # harmonic\n");
        for (t, c) in layout.coeffs.iter().enumerate() {
            let _ = writeln!(s, "{} {:?} {:?}", t + 1, c.k, c.r0);
        }
    }
    let _ = writeln!(s, "\nAtoms # bond\n");
    for k in 0..network.n_nodes() {
        let _ = writeln!(
            s,
            "{} 1 1 {:?} {:?} 0.0",
            network.tags[k], network.x[k], network.y[k]
        );
    }
    if network.has_velocities() {
        let _ = writeln!(s, "\nVelocities\n");
        for k in 0..network.n_nodes() {
            let _ = writeln!(
                s,
                "{} {:?} {:?} 0.0",
                network.tags[k], network.vx[k], network.vy[k]
            );
        }
    }
    let _ = writeln!(s, "\nBonds\n");
    for (k, b) in network.bonds.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} {} {}",
            b.id,
            layout.bond_kind.get(k).map_or(1, |t| t + 1),
            network.tags[b.i as usize],
            network.tags[b.j as usize]
        );
    }
    s
}

/// Reads a data file from disk.
pub fn read_data_file(path: &Path) -> Result<DataFile, DataError> {
    let file = path.display().to_string();
    let err = |message: String| DataError {
        file: file.clone(),
        line: 0,
        message,
    };
    let meta =
        std::fs::metadata(path).map_err(|e| err(format!("cannot read the data file: {e}")))?;
    if meta.is_dir() {
        return Err(err("is a directory, not a LAMMPS data file".into()));
    }
    if meta.len() > MAX_DATA_FILE_BYTES {
        return Err(err(format!(
            "{} bytes is larger than any network this tool runs ({} bytes at most)",
            meta.len(),
            MAX_DATA_FILE_BYTES
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read the data file: {e}")))?;
    parse_data(&bytes, &file)
}

struct Lines<'a> {
    file: &'a str,
    lines: Vec<(usize, &'a str)>,
    pos: usize,
}

impl<'a> Lines<'a> {
    fn error(&self, line: usize, message: impl Into<String>) -> DataError {
        DataError {
            file: self.file.to_string(),
            line,
            message: message.into(),
        }
    }
}

fn strip_comment(line: &str) -> &str {
    line.split('#').next().unwrap_or("").trim()
}

/// Parses data-file bytes; `file` names the source in errors.
pub fn parse_data(bytes: &[u8], file: &str) -> Result<DataFile, DataError> {
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let line = bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            return Err(DataError {
                file: file.into(),
                line,
                message: "not a text file (invalid UTF-8); expected a LAMMPS data file".into(),
            });
        }
    };
    if let Some(pos) = text.find('\0') {
        let line = text[..pos].matches('\n').count() + 1;
        return Err(DataError {
            file: file.into(),
            line,
            message: "binary data (NUL byte); expected a LAMMPS data file".into(),
        });
    }
    let mut lines = Lines {
        file,
        lines: text.lines().enumerate().map(|(k, l)| (k + 1, l)).collect(),
        pos: 1,
    };
    if lines.lines.is_empty() || text.trim().is_empty() {
        return Err(lines.error(
            1,
            "empty file; expected a LAMMPS data file (title line, header, \
            Atoms and Bonds sections)",
        ));
    }

    // Header: everything up to the first section keyword.
    let mut n_atoms: Option<usize> = None;
    let mut n_bonds: Option<usize> = None;
    let (mut n_atom_types, mut n_bond_types) = (1usize, 1usize);
    let mut bounds: [Option<(f64, f64)>; 3] = [None; 3];
    while lines.pos < lines.lines.len() {
        let (ln, raw) = lines.lines[lines.pos];
        let line = strip_comment(raw);
        if line.is_empty() {
            lines.pos += 1;
            continue;
        }
        if is_section(line) {
            break;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let count = |lines: &Lines, what: &str| -> Result<usize, DataError> {
            let v: u64 = words[0].parse().map_err(|_| {
                lines.error(
                    ln,
                    format!("'{}' is not a whole number of {what}", words[0]),
                )
            })?;
            if v > 1 << 31 {
                return Err(lines.error(
                    ln,
                    format!("{v} {what} is more than this tool supports (2^31)"),
                ));
            }
            Ok(v as usize)
        };
        let rest = if words.len() == 4 && words[2].ends_with("lo") {
            words[2..].join(" ")
        } else if words.len() == 6 && words[3] == "xy" {
            words[3..].join(" ")
        } else {
            words[1..].join(" ")
        };
        match rest.as_str() {
            "atoms" => n_atoms = Some(count(&lines, "atoms")?),
            "bonds" => n_bonds = Some(count(&lines, "bonds")?),
            "atom types" | "bond types" => {
                let n = count(&lines, &rest)?;
                if n == 0 {
                    return Err(lines.error(ln, format!("{line}: a network needs at least 1")));
                }
                if n > MAX_TYPES {
                    return Err(lines.error(
                        ln,
                        format!("{line}: more than this tool reads ({MAX_TYPES} at most)"),
                    ));
                }
                if rest == "atom types" {
                    n_atom_types = n;
                } else {
                    n_bond_types = n;
                }
            }
            "angles" | "dihedrals" | "impropers" | "angle types" | "dihedral types"
            | "improper types" => {
                if count(&lines, &rest)? != 0 {
                    return Err(
                        lines.error(ln, format!("{line}: springnet networks have bonds only"))
                    );
                }
            }
            "extra bond per atom"
            | "extra special per atom"
            | "ellipsoids"
            | "lines"
            | "triangles"
            | "bodies" => {}
            "xlo xhi" | "ylo yhi" | "zlo zhi" if words.len() == 4 => {
                let axis = "xyz".find(&words[2][..1]).unwrap_or(0);
                let lo = parse_f64(&lines, ln, words[0], "box bound")?;
                let hi = parse_f64(&lines, ln, words[1], "box bound")?;
                if hi.is_nan() || lo.is_nan() || hi <= lo {
                    return Err(lines.error(
                        ln,
                        format!("box bounds {lo} {hi}: the upper bound must exceed the lower"),
                    ));
                }
                bounds[axis] = Some((lo, hi));
            }
            "xy xz yz" => {
                return Err(lines.error(
                    ln,
                    "tilted (triclinic) boxes are not supported; use an orthogonal box",
                ))
            }
            _ => return Err(lines.error(ln, format!("unknown header line '{line}'"))),
        }
        lines.pos += 1;
    }
    let header_end = lines
        .lines
        .get(lines.pos)
        .map(|l| l.0)
        .unwrap_or(lines.lines.len());
    let n_atoms =
        n_atoms.ok_or_else(|| lines.error(header_end, "the header has no 'N atoms' line"))?;
    let n_bonds = n_bonds.unwrap_or(0);
    let (xlo, xhi) =
        bounds[0].ok_or_else(|| lines.error(header_end, "the header has no 'xlo xhi' line"))?;
    let (ylo, yhi) =
        bounds[1].ok_or_else(|| lines.error(header_end, "the header has no 'ylo yhi' line"))?;
    let cell = Cell::from_bounds([xlo, ylo], [xhi, yhi]);

    let mut atoms: Option<AtomColumns> = None;
    let mut velocities: Option<Vec<(usize, u64, f64, f64)>> = None;
    let mut bonds: Option<Vec<BondRow>> = None;
    let mut bond_coeffs: Option<Vec<BondCoeff>> = None;
    let mut mass: Option<f64> = None;
    while lines.pos < lines.lines.len() {
        let (ln, raw) = lines.lines[lines.pos];
        let line = strip_comment(raw);
        if line.is_empty() {
            lines.pos += 1;
            continue;
        }
        let section = line.split_whitespace().next().unwrap_or("");
        let style_hint = raw.split('#').nth(1).map(str::trim).unwrap_or("");
        lines.pos += 1;
        let repeated = match section {
            "Atoms" => atoms.is_some(),
            "Velocities" => velocities.is_some(),
            "Bonds" => bonds.is_some(),
            "Bond" => bond_coeffs.is_some(),
            "Masses" => mass.is_some(),
            _ => false,
        };
        if repeated {
            return Err(lines.error(
                ln,
                format!("a second {section} section; a data file has one"),
            ));
        }
        match section {
            "Masses" => {
                let mut first: Option<(u64, f64)> = None;
                let mut given = vec![false; n_atom_types];
                for (l, w) in section_rows(&mut lines, n_atom_types)? {
                    if w.len() < 2 {
                        return Err(lines.error(l, "a Masses line needs 'type mass'"));
                    }
                    let t = parse_type(&lines, l, w[0], "atom", n_atom_types)?;
                    given[t as usize - 1] = true;
                    let m = parse_f64(&lines, l, w[1], "mass")?;
                    if !(m > 0.0 && m.is_finite()) {
                        return Err(lines.error(l, format!("mass {m}: must be finite and > 0")));
                    }
                    match first {
                        None => first = Some((t, m)),
                        Some((t0, m0)) if m0 != m => {
                            return Err(lines.error(
                                l,
                                format!(
                                    "atom type {t} has mass {m}, atom type {t0} mass {m0}: \
                                     springnet gives every node one mass (a mass per type would \
                                     cost a lookup per node in every step); give the types one \
                                     mass"
                                ),
                            ))
                        }
                        Some(_) => {}
                    }
                }
                if let Some(t) = given.iter().position(|&g| !g) {
                    return Err(lines.error(
                        ln,
                        format!(
                            "the Masses section has no line for atom type {} (LAMMPS needs every \
                             type's mass)",
                            t + 1
                        ),
                    ));
                }
                mass = first.map(|(_, m)| m);
            }
            "Atoms" => {
                if !style_hint.is_empty() && style_hint != "bond" {
                    return Err(lines.error(
                        ln,
                        format!(
                            "Atoms section of style '{style_hint}'; \
                        springnet reads atom_style bond (id mol type x y z)"
                        ),
                    ));
                }
                let rows = section_rows(&mut lines, n_atoms)?;
                let (mut tags, mut x, mut y, mut at) =
                    (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                for (l, w) in rows {
                    if w.len() != 6 && w.len() != 9 {
                        return Err(lines.error(
                            l,
                            format!(
                                "an Atoms line (atom_style bond) has 6 \
                            or 9 fields 'id mol type x y z [ix iy iz]', not {}",
                                w.len()
                            ),
                        ));
                    }
                    let id = parse_id(&lines, l, w[0], "atom id")?;
                    parse_id(&lines, l, w[1], "molecule id").or_else(|_| {
                        if w[1] == "0" {
                            Ok(0)
                        } else {
                            Err(lines.error(l, format!("'{}' is not a molecule id", w[1])))
                        }
                    })?;
                    parse_type(&lines, l, w[2], "atom", n_atom_types)?;
                    let (mut px, mut py) = (
                        parse_f64(&lines, l, w[3], "x")?,
                        parse_f64(&lines, l, w[4], "y")?,
                    );
                    let pz = parse_f64(&lines, l, w[5], "z")?;
                    if pz != 0.0 {
                        return Err(lines.error(
                            l,
                            format!(
                                "z = {pz}: the network is 2D, z must be \
                            0"
                            ),
                        ));
                    }
                    for (axis, v) in [(0, &mut px), (1, &mut py)] {
                        let (lo, hi, len) = (cell.lo[axis], cell.hi[axis], cell.len[axis]);
                        if *v < lo - len || *v >= hi + len {
                            return Err(lines.error(
                                l,
                                format!(
                                    "atom {id} at {} = {v} lies more \
                                than a box length outside [{lo}, {hi})",
                                    ["x", "y"][axis]
                                ),
                            ));
                        }
                        *v = cell.wrap(axis, *v);
                    }
                    tags.push(id);
                    at.push(l);
                    x.push(px);
                    y.push(py);
                }
                atoms = Some((tags, x, y, at));
            }
            "Velocities" => {
                let rows = section_rows(&mut lines, n_atoms)?;
                let mut v = Vec::with_capacity(rows.len());
                for (l, w) in rows {
                    if w.len() != 4 {
                        return Err(lines.error(
                            l,
                            format!(
                                "a Velocities line has 4 fields 'id vx \
                            vy vz', not {}",
                                w.len()
                            ),
                        ));
                    }
                    v.push((
                        l,
                        parse_id(&lines, l, w[0], "atom id")?,
                        parse_f64(&lines, l, w[1], "vx")?,
                        parse_f64(&lines, l, w[2], "vy")?,
                    ));
                    parse_f64(&lines, l, w[3], "vz")?;
                }
                velocities = Some(v);
            }
            "Bonds" => {
                let rows = section_rows(&mut lines, n_bonds)?;
                let mut b = Vec::with_capacity(rows.len());
                for (l, w) in rows {
                    if w.len() != 4 {
                        return Err(lines.error(
                            l,
                            format!(
                                "a Bonds line has 4 fields 'id type \
                            atom1 atom2', not {}",
                                w.len()
                            ),
                        ));
                    }
                    let bond_type = parse_type(&lines, l, w[1], "bond", n_bond_types)?;
                    let (a1, a2) = (
                        parse_id(&lines, l, w[2], "atom id")?,
                        parse_id(&lines, l, w[3], "atom id")?,
                    );
                    if a1 == a2 {
                        return Err(lines.error(l, format!("bond from atom {a1} to itself")));
                    }
                    b.push(BondRow {
                        line: l,
                        id: parse_id(&lines, l, w[0], "bond id")?,
                        atoms: (a1, a2),
                        bond_type,
                    });
                }
                bonds = Some(b);
            }
            "Bond" if line.starts_with("Bond Coeffs") => {
                if !style_hint.is_empty() && style_hint != "harmonic" {
                    return Err(lines.error(
                        ln,
                        format!(
                            "Bond Coeffs of style '{style_hint}'; springnet's springs are \
                             harmonic (Bond Coeffs # harmonic: 'type K r0')"
                        ),
                    ));
                }
                let mut coeffs = Vec::new();
                for (l, w) in section_rows(&mut lines, n_bond_types)? {
                    if w.len() != 3 {
                        return Err(lines.error(
                            l,
                            format!(
                                "a Bond Coeffs line is read as harmonic 'type K r0' (E = K (r - \
                                 r0)^2, 3 fields), not {} fields",
                                w.len()
                            ),
                        ));
                    }
                    let bond_type = parse_type(&lines, l, w[0], "bond", n_bond_types)?;
                    if coeffs.iter().any(|c: &BondCoeff| c.bond_type == bond_type) {
                        return Err(lines.error(
                            l,
                            format!("a second Bond Coeffs line for bond type {bond_type}"),
                        ));
                    }
                    let k = parse_f64(&lines, l, w[1], "K")?;
                    let r0 = parse_f64(&lines, l, w[2], "r0")?;
                    if k <= 0.0 || r0 <= 0.0 {
                        return Err(lines.error(
                            l,
                            format!("Bond Coeffs K = {k}, r0 = {r0}: both must be > 0"),
                        ));
                    }
                    coeffs.push(BondCoeff {
                        line: l,
                        bond_type,
                        k,
                        r0,
                    });
                }
                bond_coeffs = Some(coeffs);
            }
            _ => {
                return Err(lines.error(
                    ln,
                    format!(
                        "unsupported section '{line}' (springnet \
                reads Masses, Atoms, Velocities, Bonds)"
                    ),
                ))
            }
        }
    }
    let last = lines.lines.len();
    if let Some(coeffs) = &bond_coeffs {
        if let Some(missing) =
            (1..=n_bond_types as u64).find(|t| !coeffs.iter().any(|c| c.bond_type == *t))
        {
            return Err(lines.error(
                coeffs.first().map_or(last, |c| c.line),
                format!("the Bond Coeffs section has no line for bond type {missing}"),
            ));
        }
    }
    let (tags, x, y, atom_lines) = atoms.ok_or_else(|| lines.error(last, "no Atoms section"))?;
    if tags.len() != n_atoms {
        return Err(lines.error(
            last,
            format!(
                "the header says {n_atoms} atoms, the Atoms section has {}",
                tags.len()
            ),
        ));
    }
    if n_atoms < 2 {
        return Err(lines.error(last, "a network needs at least 2 atoms"));
    }
    let mut index = HashMap::with_capacity(n_atoms);
    for (k, &t) in tags.iter().enumerate() {
        if index.insert(t, k).is_some() {
            return Err(lines.error(
                atom_lines[k],
                format!("atom id {t} appears twice in the Atoms section"),
            ));
        }
    }
    let (mut vx, mut vy) = (vec![0.0; n_atoms], vec![0.0; n_atoms]);
    if let Some(v) = velocities {
        for (l, id, a, b) in v {
            let k = *index
                .get(&id)
                .ok_or_else(|| lines.error(l, format!("velocity for unknown atom {id}")))?;
            vx[k] = a;
            vy[k] = b;
        }
    }
    let rows = bonds.unwrap_or_default();
    if rows.len() != n_bonds {
        return Err(lines.error(
            last,
            format!(
                "the header says {n_bonds} bonds, the file has {}",
                rows.len()
            ),
        ));
    }
    let mut list = Vec::with_capacity(rows.len());
    let mut seen_ids = std::collections::HashSet::with_capacity(rows.len());
    // Each pair of atoms once: the first bond id on each.
    let mut seen_pairs = std::collections::HashMap::with_capacity(rows.len());
    for BondRow {
        line: l,
        id,
        atoms: (a1, a2),
        bond_type,
    } in rows
    {
        let i = *index.get(&a1).ok_or_else(|| {
            lines.error(
                l,
                format!("bond {id} names atom {a1}, which the Atoms section does not have"),
            )
        })?;
        let j = *index.get(&a2).ok_or_else(|| {
            lines.error(
                l,
                format!("bond {id} names atom {a2}, which the Atoms section does not have"),
            )
        })?;
        if !seen_ids.insert(id) {
            return Err(lines.error(l, format!("bond id {id} appears twice")));
        }
        if let Some(first) = seen_pairs.insert((a1.min(a2), a1.max(a2)), id) {
            return Err(lines.error(
                l,
                format!(
                    "bond {id} joins atoms {a1} and {a2}, which bond {first} joins already: \
                     LAMMPS would run two springs on the pair; give each pair once"
                ),
            ));
        }
        let (dx, dy) = cell.displacement(x[i], y[i], x[j], y[j]);
        if dx.abs() >= 0.5 * cell.len[0] || dy.abs() >= 0.5 * cell.len[1] {
            return Err(lines.error(
                l,
                format!(
                    "bond {id} ({a1}-{a2}) is longer than half the box; no minimum image exists"
                ),
            ));
        }
        list.push((
            Bond {
                i: i as u32,
                j: j as u32,
                id,
                kind: (bond_type - 1) as u32,
            },
            l,
        ));
    }
    // LAMMPS's bond list: by storing atom in atom order, then in file order.
    list.sort_by_key(|(b, _)| b.i);
    let (list, bond_lines) = list.into_iter().unzip();
    let bond_coeffs = bond_coeffs.unwrap_or_default();
    let mut coeffs: Vec<&BondCoeff> = bond_coeffs.iter().collect();
    coeffs.sort_by_key(|c| c.bond_type);
    let coeffs = coeffs
        .into_iter()
        .map(|c| Harmonic { k: c.k, r0: c.r0 })
        .collect();
    Ok(DataFile {
        file: file.to_string(),
        network: Network {
            cell,
            x,
            y,
            vx,
            vy,
            tags,
            bonds: list,
            coeffs,
        },
        bond_coeffs,
        bond_lines,
        atom_types: n_atom_types,
        bond_types: n_bond_types,
        mass: mass.unwrap_or(crate::units::MASS),
        sha256: hex_sha256(bytes),
    })
}

/// One line of a Bonds section as read.
struct BondRow {
    line: usize,
    id: u64,
    atoms: (u64, u64),
    bond_type: u64,
}

fn is_section(line: &str) -> bool {
    matches!(
        line.split_whitespace().next(),
        Some(
            "Masses"
                | "Atoms"
                | "Velocities"
                | "Bonds"
                | "Angles"
                | "Dihedrals"
                | "Impropers"
                | "Pair"
                | "Bond"
                | "PairIJ"
                | "Angle"
                | "Dihedral"
                | "Improper"
                | "Ellipsoids"
                | "Lines"
                | "Triangles"
                | "Bodies"
        )
    )
}

/// The non-blank lines after a section keyword up to the next section (at most `limit` wanted;
/// more is an error naming the line).
fn section_rows<'a>(
    lines: &mut Lines<'a>,
    expected: usize,
) -> Result<Vec<(usize, Vec<&'a str>)>, DataError> {
    let mut rows = Vec::new();
    while lines.pos < lines.lines.len() {
        let (ln, raw) = lines.lines[lines.pos];
        let line = strip_comment(raw);
        if line.is_empty() {
            lines.pos += 1;
            continue;
        }
        if is_section(line) {
            break;
        }
        if rows.len() == expected.max(1) && expected > 0 && !line.is_empty() {
            // More rows than the header promised.
            return Err(lines.error(
                ln,
                format!("more lines than the {expected} the header announces"),
            ));
        }
        rows.push((ln, line.split_whitespace().collect()));
        lines.pos += 1;
    }
    Ok(rows)
}

/// An atom or bond type: a whole number from 1 to the header's count of them.
fn parse_type(
    lines: &Lines,
    ln: usize,
    word: &str,
    what: &str,
    count: usize,
) -> Result<u64, DataError> {
    match word.parse::<u64>() {
        Ok(t) if (1..=count as u64).contains(&t) => Ok(t),
        _ => Err(lines.error(
            ln,
            format!(
                "{what} type '{word}': the header declares {count} {what} type{} (1 to {count})",
                if count == 1 { "" } else { "s" }
            ),
        )),
    }
}

fn parse_f64(lines: &Lines, ln: usize, word: &str, what: &str) -> Result<f64, DataError> {
    let v: f64 = word
        .parse()
        .map_err(|_| lines.error(ln, format!("'{word}' is not a number ({what})")))?;
    if !v.is_finite() || v.abs() > 1e15 {
        return Err(lines.error(ln, format!("{what} = {word} is not a usable finite value")));
    }
    Ok(v)
}

/// The Atoms section as columns: atom ids, x, y, and the line of each atom.
type AtomColumns = (Vec<u64>, Vec<f64>, Vec<f64>, Vec<usize>);

fn parse_id(lines: &Lines, ln: usize, word: &str, what: &str) -> Result<u64, DataError> {
    match word.parse::<u64>() {
        Ok(v) if (1..1 << 53).contains(&v) => Ok(v),
        _ => Err(lines.error(
            ln,
            format!("'{word}' is not a valid {what} (a whole number from 1)"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_network_reads_back_identically() {
        let net = Network::triangular(8, 0.7, 4).unwrap();
        let text = write_data(&net, "test");
        let back = parse_data(text.as_bytes(), "t.data").unwrap().network;
        assert_eq!(back.x, net.x);
        assert_eq!(back.y, net.y);
        assert_eq!(back.bonds, net.bonds);
        assert_eq!(back.cell, net.cell);
        assert_eq!(back.tags, net.tags);
    }

    #[test]
    fn bonds_are_put_in_lammps_bond_list_order() {
        let text = "t\n\n3 atoms\n2 bonds\n1 atom types\n1 bond types\n0 10 xlo xhi\n0 10 ylo \
            yhi\n-0.5 0.5 zlo zhi\n\nAtoms # bond\n\n7 1 1 1 1 0\n3 1 1 2 1 0\n5 1 1 3 1 \
            0\n\nBonds\n\n1 1 3 5\n2 1 7 3\n";
        let net = parse_data(text.as_bytes(), "t").unwrap().network;
        // Atom 7 is first in local order, so its bond (id 2) comes first.
        assert_eq!(
            net.bonds.iter().map(|b| b.id).collect::<Vec<_>>(),
            vec![2, 1]
        );
        assert_eq!(net.tags, vec![7, 3, 5]);
    }

    #[test]
    fn a_type_count_beyond_the_limit_is_refused_with_its_line() {
        let text = "t\n\n2 atoms\n1 bonds\n2147483648 bond types\n0 10 xlo xhi\n0 10 ylo yhi\n";
        let e = parse_data(text.as_bytes(), "f.data").unwrap_err();
        assert_eq!(e.line, 5, "{e}");
        assert!(e.message.contains("1024 at most"), "{e}");
    }

    #[test]
    fn errors_name_the_line() {
        let text = "t\n\n2 atoms\n1 bonds\n1 atom types\n1 bond types\n0 10 xlo xhi\n0 10 ylo \
            yhi\n\nAtoms\n\n1 1 1 1 1 0\n2 1 1 x 1 0\n\nBonds\n\n1 1 1 2\n";
        let e = parse_data(text.as_bytes(), "f.data").unwrap_err();
        assert_eq!(e.line, 13, "{e}");
        assert!(e.to_string().starts_with("f.data:13:"));
    }
}
