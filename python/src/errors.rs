//! The module's exceptions and how the library's errors become them: bad input is `ValueError`
//! (the command line's exit 2) with the command line's message, an unstable integration
//! `NumericalError` (exit 3), a failed external run or file `SpringnetError`; a panic never
//! crosses into Python.

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

create_exception!(
    springnet,
    SpringnetError,
    PyException,
    "A springnet call that failed for another reason than bad input: a run or a file."
);
create_exception!(
    springnet,
    NumericalError,
    SpringnetError,
    "The integration became unstable (the command line's exit 3); the trace so far is kept in the run folder."
);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SpringnetError", py.get_type::<SpringnetError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    Ok(())
}

/// The message of an error and its causes, each once (as the command line prints it).
pub fn message(error: &anyhow::Error) -> String {
    springnet::workflow::front_end::error_message(error)
}

/// Bad input, as `ValueError`.
pub fn bad_input(error: impl Into<anyhow::Error>) -> PyErr {
    PyValueError::new_err(message(&error.into()))
}

/// A failed run or file, as `SpringnetError`.
pub fn failed(error: impl Into<anyhow::Error>) -> PyErr {
    SpringnetError::new_err(message(&error.into()))
}
