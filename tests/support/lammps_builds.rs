//! The LAMMPS builds the mirror and deck tests run against: Debian's `lmp` on the PATH (`make
//! lammps`) and today's stable release from PyPI in the project's virtual environment (`make
//! lammps-pypi`). Both must be there: a missing build fails the test, it is not skipped.

use std::path::PathBuf;

/// One LAMMPS to test against.
pub struct Build {
    /// Who built it, for messages.
    pub name: &'static str,
    /// The `lmp` to run.
    pub lmp: PathBuf,
    /// What the version banner must contain, where the build is pinned.
    pub version: Option<&'static str>,
}

/// Debian's and PyPI's LAMMPS.
pub fn all() -> Vec<Build> {
    let debian = springnet::lammps::runner::which("lmp").expect(
        "lmp is not installed: run `make lammps` (Debian's lammps package) before these tests",
    );
    let pypi = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".lammps-venv/bin/lmp");
    assert!(pypi.is_file(), "{} is missing: run `make lammps-pypi` (PyPI's LAMMPS 22 Jul 2025 in a virtual environment) before these tests", pypi.display());
    vec![
        Build {
            name: "Debian",
            lmp: debian,
            version: None,
        },
        Build {
            name: "PyPI",
            lmp: pypi,
            version: Some("22 Jul 2025"),
        },
    ]
}
