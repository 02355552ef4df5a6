//! CSV tables as Python dicts of columns: numbers as numpy arrays (float64, or int64 where every
//! value is an integer and the caller allows it), text as lists of str.

use numpy::IntoPyArray;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;

/// How a table's numeric columns come out.
#[derive(Clone, Copy, PartialEq)]
pub enum Numbers {
    /// Every numeric column float64 (a trace).
    Float,
    /// Integer columns int64, the others float64.
    Typed,
    /// The named columns int64 (also when the table has no rows), the others float64.
    Integers(&'static [&'static str]),
}

/// Reads `path` into {column: array or list}; an empty file (no header) is an empty dict.
pub fn read_table<'py>(
    py: Python<'py>,
    path: &Path,
    numbers: Numbers,
) -> PyResult<Bound<'py, PyDict>> {
    let failed = |e: &dyn std::fmt::Display| PyOSError::new_err(format!("{}: {e}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(|e| failed(&e))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| failed(&e))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut columns: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for record in reader.records() {
        let record = record.map_err(|e| failed(&e))?;
        for (k, column) in columns.iter_mut().enumerate() {
            column.push(record.get(k).unwrap_or("").to_string());
        }
    }
    let table = PyDict::new(py);
    for (name, column) in header.iter().zip(columns) {
        let column = match numbers {
            Numbers::Integers(names) if names.contains(&name.as_str()) => {
                integer_column(py, column, path, name)?
            }
            Numbers::Integers(_) => column_object(py, column, Numbers::Float)?,
            other => column_object(py, column, other)?,
        };
        table.set_item(name, column)?;
    }
    Ok(table)
}

/// A column that holds integers by its table's schema: int64, also when it has no rows.
fn integer_column(
    py: Python<'_>,
    column: Vec<String>,
    path: &Path,
    name: &str,
) -> PyResult<Py<PyAny>> {
    let ints = column
        .iter()
        .map(|v| v.parse::<i64>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| PyOSError::new_err(format!("{}: column {name}: {e}", path.display())))?;
    Ok(ints.into_pyarray(py).into_any().unbind())
}

fn column_object(py: Python<'_>, column: Vec<String>, numbers: Numbers) -> PyResult<Py<PyAny>> {
    if numbers == Numbers::Typed && !column.is_empty() {
        if let Ok(ints) = column
            .iter()
            .map(|v| v.parse::<i64>())
            .collect::<Result<Vec<_>, _>>()
        {
            return Ok(ints.into_pyarray(py).into_any().unbind());
        }
    }
    let floats: Result<Vec<f64>, _> = column
        .iter()
        .map(|v| match v.as_str() {
            "" => Ok(f64::NAN),
            v => v.parse::<f64>(),
        })
        .collect();
    match floats {
        Ok(f) => Ok(f.into_pyarray(py).into_any().unbind()),
        Err(_) => Ok(column.into_pyobject(py)?.into_any().unbind()),
    }
}

/// A JSON file as Python objects (through Python's json module).
pub fn read_json<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyAny>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
    py.import("json")?.call_method1("loads", (text,))
}
