//! `springnet.Network`: a network given as arrays (or read from a data file), held as the
//! LAMMPS data file it amounts to, so that it is checked, run and recorded exactly as
//! `--network FILE` is.

use crate::errors::bad_input;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use springnet::cell::Cell;
use springnet::lammps::data::{parse_data, read_data_file, write_data_with, DataFile, DataLayout};
use springnet::network::{Bond, Harmonic, Network as CoreNetwork};
use springnet::workflow::run::NetworkSource;
use std::path::PathBuf;

/// What records of a run on an array network call it.
const ARRAYS: &str = "springnet.Network";

/// A network of nodes and harmonic bonds in a periodic box, in reduced LJ units.
///
/// Network(positions, bonds, box, bond_types=None, bond_coeffs=None, mass=1.0,
/// velocities=None): positions (N, 2), lengths in l0; bonds (M, 2), 0-based indices into
/// positions; box (lx, ly) with its lower corner at 0, or ((xlo, xhi), (ylo, yhi)); bond_types
/// (M,), LAMMPS bond types from 1 (default all 1); bond_coeffs {bond type: (K, r0)} in
/// LAMMPS's harmonic convention E = K (r - r0)^2, so the spring constant is 2 K (default: the
/// scene's spring, K = mu / 2, r0 = 1); mass of every node; velocities (N, 2), l0 / tau.
/// Checked as a LAMMPS data file is (errors are ValueError).
#[pyclass(module = "springnet", frozen)]
pub struct Network {
    /// The data file's name in records and messages.
    name: String,
    /// The data file's bytes.
    bytes: Vec<u8>,
    /// The data file read.
    file: DataFile,
}

impl Network {
    /// Where a run takes this network from.
    pub fn source(&self) -> NetworkSource {
        NetworkSource::Text {
            name: self.name.clone(),
            bytes: self.bytes.clone(),
        }
    }
}

fn array2<'py, T: numpy::Element + Copy>(
    value: &Bound<'py, PyAny>,
    dtype: &str,
    name: &str,
    rows: Option<usize>,
) -> PyResult<Vec<[T; 2]>> {
    let np = value.py().import("numpy")?;
    let given = np.call_method1("asarray", (value,))?;
    if dtype == "int64" {
        check_integers(&given, name)?;
    }
    // An empty list is no rows of two.
    let given = match given.getattr("size")?.extract::<usize>()? {
        0 => np.call_method1("zeros", ((0, 2), dtype))?,
        _ => given,
    };
    let array = np
        .call_method1("asarray", (given, dtype))
        .map_err(|e| PyValueError::new_err(format!("{name}: not an array of {dtype}: {e}")))?;
    let array = array.cast_into::<PyArray2<T>>().map_err(|_| {
        PyValueError::new_err(format!("{name}: must be a 2-D array of shape (n, 2)"))
    })?;
    let view = array.readonly();
    let a = view.as_array();
    if a.ncols() != 2 || rows.is_some_and(|n| a.nrows() != n) {
        return Err(PyValueError::new_err(format!(
            "{name}: shape ({}, {}); must be ({}, 2)",
            a.nrows(),
            a.ncols(),
            rows.map_or("n".to_string(), |n| n.to_string())
        )));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// Refuses an array of `name` whose values are not integers (floats would be truncated).
fn check_integers(array: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    let empty = array.getattr("size")?.extract::<usize>()? == 0;
    match kind.as_str() {
        "i" | "u" => Ok(()),
        _ if empty => Ok(()),
        _ => Err(PyValueError::new_err(format!(
            "{name}: must hold integers (its dtype is {})",
            array.getattr("dtype")?.str()?
        ))),
    }
}

fn box_bounds(value: &Bound<'_, PyAny>) -> PyResult<([f64; 2], [f64; 2])> {
    if let Ok((lx, ly)) = value.extract::<(f64, f64)>() {
        return Ok(([0.0, 0.0], [lx, ly]));
    }
    if let Ok(((xlo, xhi), (ylo, yhi))) = value.extract::<((f64, f64), (f64, f64))>() {
        return Ok(([xlo, ylo], [xhi, yhi]));
    }
    Err(PyValueError::new_err(
        "box: give (lx, ly) or ((xlo, xhi), (ylo, yhi))",
    ))
}

#[pymethods]
impl Network {
    #[new]
    #[pyo3(signature = (positions, bonds, r#box, bond_types=None, bond_coeffs=None, mass=1.0, velocities=None))]
    fn new(
        positions: &Bound<'_, PyAny>,
        bonds: &Bound<'_, PyAny>,
        r#box: &Bound<'_, PyAny>,
        bond_types: Option<&Bound<'_, PyAny>>,
        bond_coeffs: Option<&Bound<'_, PyDict>>,
        mass: f64,
        velocities: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Network> {
        let xy = array2::<f64>(positions, "float64", "positions", None)?;
        let n = xy.len();
        let pairs = array2::<i64>(bonds, "int64", "bonds", None)?;
        let v = match velocities {
            Some(v) => array2::<f64>(v, "float64", "velocities", Some(n))?,
            None => vec![[0.0, 0.0]; n],
        };
        let (lo, hi) = box_bounds(r#box)?;
        let types: Vec<i64> = match bond_types {
            Some(t) => {
                let np = t.py().import("numpy")?;
                let t = np.call_method1("asarray", (t,))?;
                check_integers(&t, "bond_types")?;
                let t = np.call_method1("asarray", (t, "int64"))?;
                let t = t.cast_into::<PyArray1<i64>>().map_err(|_| {
                    PyValueError::new_err("bond_types: must be a 1-D array of ints")
                })?;
                t.readonly().as_slice()?.to_vec()
            }
            None => vec![1; pairs.len()],
        };
        if types.len() != pairs.len() {
            return Err(PyValueError::new_err(format!(
                "bond_types: {} values for {} bonds",
                types.len(),
                pairs.len()
            )));
        }
        if let Some((k, t)) = types.iter().enumerate().find(|(_, &t)| t < 1) {
            return Err(PyValueError::new_err(format!(
                "bond_types[{k}] = {t}: LAMMPS bond types start at 1"
            )));
        }
        // Types declared by a coefficient and used by no bond count too, as in a data file.
        let declared = match bond_coeffs {
            Some(d) => d
                .keys()
                .iter()
                .map(|k| k.extract::<i64>())
                .collect::<PyResult<Vec<i64>>>()
                .map_err(|_| PyValueError::new_err("bond_coeffs: keys must be bond types (int)"))?,
            None => Vec::new(),
        };
        if let Some(t) = declared.iter().find(|&&t| t < 1) {
            return Err(PyValueError::new_err(format!(
                "bond_coeffs: bond type {t}: LAMMPS bond types start at 1"
            )));
        }
        let n_types = types.iter().chain(&declared).copied().max().unwrap_or(1) as usize;
        let mut bond_list = Vec::with_capacity(pairs.len());
        for (k, (&[i, j], &t)) in pairs.iter().zip(&types).enumerate() {
            for node in [i, j] {
                if node < 0 || node as usize >= n {
                    return Err(PyValueError::new_err(format!(
                        "bonds[{k}] = ({i}, {j}): node {node} is not an index of the {n} positions"
                    )));
                }
            }
            bond_list.push(Bond {
                i: i as u32,
                j: j as u32,
                id: k as u64 + 1,
                kind: (t - 1) as u32,
            });
        }
        let coeffs: Vec<Harmonic> = match bond_coeffs {
            None => Vec::new(),
            Some(d) => (1..=n_types)
                .map(|t| {
                    let entry = d.get_item(t)?.ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "bond_coeffs: no (K, r0) for bond type {t} (give every type from 1 to {n_types})"
                        ))
                    })?;
                    let (k, r0): (f64, f64) = entry.extract().map_err(|_| {
                        PyValueError::new_err(format!("bond_coeffs[{t}]: give (K, r0)"))
                    })?;
                    Ok(Harmonic { k, r0 })
                })
                .collect::<PyResult<_>>()?,
        };
        let network = CoreNetwork {
            cell: Cell::from_bounds(lo, hi),
            x: xy.iter().map(|p| p[0]).collect(),
            y: xy.iter().map(|p| p[1]).collect(),
            vx: v.iter().map(|p| p[0]).collect(),
            vy: v.iter().map(|p| p[1]).collect(),
            tags: (1..=n as u64).collect(),
            bonds: bond_list,
            coeffs: coeffs.clone(),
        };
        let kinds: Vec<u32> = network.bonds.iter().map(|b| b.kind).collect();
        let layout = DataLayout {
            bond_kind: &kinds,
            bond_types: n_types,
            mass,
            coeffs: &coeffs,
        };
        let text = write_data_with(&network, &format!("{ARRAYS} (atom_style bond)"), &layout);
        let bytes = text.into_bytes();
        let file = parse_data(&bytes, ARRAYS).map_err(|e| array_error(&text_of(&bytes), e))?;
        Ok(Network {
            name: ARRAYS.to_string(),
            bytes,
            file,
        })
    }

    /// A LAMMPS data file (atom_style bond), read as `--network FILE` reads it.
    #[staticmethod]
    fn from_data(path: PathBuf) -> PyResult<Network> {
        let file = read_data_file(&path).map_err(bad_input)?;
        let bytes = std::fs::read(&path).map_err(bad_input)?;
        Ok(Network {
            name: path.display().to_string(),
            bytes,
            file,
        })
    }

    /// Writes the network as a LAMMPS data file (what LAMMPS's read_data and OVITO read).
    fn to_data(&self, path: PathBuf) -> PyResult<()> {
        std::fs::write(&path, &self.bytes)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", path.display())))
    }

    /// Node positions, (N, 2) float64 (l0).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let net = &self.file.network;
        positions_array(py, &net.x, &net.y)
    }

    /// Bonds, (M, 2) int64: 0-based indices into positions.
    #[getter]
    fn bonds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        bonds_array(py, &self.file.network.bonds)
    }

    /// Each bond's LAMMPS bond type (from 1), (M,) int64.
    #[getter]
    fn bond_types<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let t: Vec<i64> = self
            .file
            .network
            .bonds
            .iter()
            .map(|b| b.kind as i64 + 1)
            .collect();
        t.into_pyarray(py)
    }

    /// The box, ((xlo, xhi), (ylo, yhi)) (l0).
    #[getter]
    fn r#box(&self) -> ((f64, f64), (f64, f64)) {
        let c = &self.file.network.cell;
        ((c.lo[0], c.hi[0]), (c.lo[1], c.hi[1]))
    }

    /// The mass of every node.
    #[getter]
    fn mass(&self) -> f64 {
        self.file.mass
    }

    /// Nodes.
    #[getter]
    fn n_nodes(&self) -> usize {
        self.file.network.n_nodes()
    }

    /// Bonds.
    #[getter]
    fn n_bonds(&self) -> usize {
        self.file.network.bonds.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "springnet.Network({} nodes, {} bonds, {} bond types, from {})",
            self.n_nodes(),
            self.n_bonds(),
            self.file.bond_types,
            self.name
        )
    }
}

fn text_of(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A data-file error of the file an array network is written as, told by the arrays: the row
/// of `positions`, `velocities` or `bonds` its line holds (atom and bond ids in the message are
/// those rows + 1), or the box.
fn array_error(text: &str, e: springnet::lammps::data::DataError) -> PyErr {
    let lines: Vec<&str> = text.lines().collect();
    let what = lines.get(e.line.wrapping_sub(1)).copied().unwrap_or("");
    let arrays = [
        ("Atoms", "positions"),
        ("Velocities", "velocities"),
        ("Bonds", "bonds"),
    ];
    // The 1-based line of each section's first row: its header, a blank line, then the rows.
    let row_of = arrays.iter().filter_map(|(section, name)| {
        let header = lines.iter().position(|l| l.starts_with(section))?;
        let first = header + 3;
        (e.line >= first).then_some((first, *name))
    });
    let place = match row_of.max_by_key(|(first, _)| *first) {
        Some((first, name)) => format!("{name}[{}]", e.line - first),
        None if what.contains("xlo") || what.contains("ylo") => "box".to_string(),
        None => ARRAYS.to_string(),
    };
    PyValueError::new_err(format!("{ARRAYS}: {place}: {}", e.message))
}

/// (N, 2) float64 from x and y columns.
pub fn positions_array<'py>(py: Python<'py>, x: &[f64], y: &[f64]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = x.iter().zip(y).flat_map(|(&a, &b)| [a, b]).collect();
    Array2::from_shape_vec((x.len(), 2), flat)
        .expect("two columns")
        .into_pyarray(py)
}

/// (M, 2) int64 of 0-based node indices.
pub fn bonds_array<'py>(py: Python<'py>, bonds: &[Bond]) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = bonds
        .iter()
        .flat_map(|b| [b.i as i64, b.j as i64])
        .collect();
    Array2::from_shape_vec((bonds.len(), 2), flat)
        .expect("two columns")
        .into_pyarray(py)
}
