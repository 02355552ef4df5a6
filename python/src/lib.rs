//! springnet from Python: the module `springnet`, whose objects and functions are those of the
//! command line, with its validation and its messages, returning numpy arrays. Every call goes
//! through the core crate's library (`springnet::workflow`, `springnet::rundir`, ...); this crate
//! only converts between Python and Rust, releases the GIL while work runs, and turns Ctrl-C
//! into `KeyboardInterrupt`.

mod errors;
mod interrupt;
mod network;
mod run;
mod scene;
mod studies;
mod tables;

use pyo3::prelude::*;

/// springnet: thermal fracture of elastic spring networks (the model of Tauber, Kok, van der
/// Gucht and Dussi, arXiv:2006.04642), its LAMMPS decks and the statistical cross-check against
/// LAMMPS. Reduced LJ units throughout: lengths in l0 (the rest length), times in tau,
/// temperatures as T* = kT / (mu l0^2), stress as -P_yy / mu (kinetic part included), strain as
/// (Ly - Ly0) / Ly0.
#[pymodule]
#[pyo3(name = "springnet")]
fn springnet_python(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<network::Network>()?;
    m.add_class::<run::Run>()?;
    m.add_class::<studies::Comparison>()?;
    m.add_class::<studies::Sweep>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::load, m)?)?;
    m.add_function(wrap_pyfunction!(run::deck, m)?)?;
    m.add_function(wrap_pyfunction!(run::lammps, m)?)?;
    m.add_function(wrap_pyfunction!(studies::compare, m)?)?;
    m.add_function(wrap_pyfunction!(studies::crosscheck, m)?)?;
    m.add_function(wrap_pyfunction!(studies::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(studies::load_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(studies::modulus, m)?)?;
    Ok(())
}
