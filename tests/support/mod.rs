//! What the integration tests share: running the springnet binary cargo built for them, reading
//! what it wrote, and signalling it. Each test file declares `mod support;` and uses what it
//! needs; the LAMMPS builds and the process finder are submodules.

// Not every test binary uses every helper.
#![allow(dead_code)]

pub mod lammps_builds;
pub mod processes;

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Child, Command, Output};

/// The springnet binary cargo built for the integration tests.
const BIN: &str = env!("CARGO_BIN_EXE_springnet");

/// A `Command` for the springnet binary, for a test that adds pipes, a working directory or
/// arguments of several kinds before it runs or spawns it.
pub fn command() -> Command {
    Command::new(BIN)
}

/// Runs springnet with `args` and waits for it: its exit status, stdout and stderr.
pub fn springnet<S: AsRef<OsStr>>(args: &[S]) -> Output {
    command().args(args).output().expect("springnet runs")
}

/// stdout then stderr, decoded lossily.
pub fn text(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr)
}

/// stderr alone, decoded lossily.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A JSON file the binary wrote (summary.json, analysis.json, modulus.json, ...), parsed.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The L x L lattice at bond probability p (network seed `seed`) as `dir/typed.data`, with two
/// bond types taken in turn (K = 500, r0 = 1 and K = 300, r0 = 1.02) and mass 2.
pub fn two_type_network_file(dir: &Path, size: usize, p: f64, seed: u64) -> std::path::PathBuf {
    use springnet::lammps::data::{write_data_with, DataLayout};
    use springnet::network::{Harmonic, Network};
    let net = Network::triangular(size, p, seed).unwrap();
    let kinds: Vec<u32> = (0..net.bonds.len() as u32).map(|b| b % 2).collect();
    let coeffs = [
        Harmonic { k: 500.0, r0: 1.0 },
        Harmonic { k: 300.0, r0: 1.02 },
    ];
    let layout = DataLayout {
        bond_kind: &kinds,
        bond_types: 2,
        mass: 2.0,
        coeffs: &coeffs,
    };
    let file = dir.join("typed.data");
    std::fs::write(&file, write_data_with(&net, "typed", &layout)).unwrap();
    file
}

/// A column of `dir/trace.csv`, as numbers.
pub fn trace_column(dir: &Path, name: &str) -> Vec<f64> {
    let mut r = csv::Reader::from_path(dir.join("trace.csv")).unwrap();
    let k = r.headers().unwrap().iter().position(|h| h == name).unwrap();
    r.records()
        .map(|row| row.unwrap()[k].parse().unwrap())
        .collect()
}

/// Lines of `dir/trace.csv`, its header included; 0 while there is no such file.
pub fn trace_lines(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("trace.csv"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
}

/// The lines of a results.csv without its last column, the wall time, which no rerun repeats.
pub fn results_without_wall_time(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

/// Sends `signal` (`libc::SIGTERM`, ...) to a child the test started; kill(2)'s return value.
pub fn signal(child: &Child, signal: libc::c_int) -> libc::c_int {
    // SAFETY: kill(2) on the pid of our own child, which has not been waited for.
    unsafe { libc::kill(child.id() as libc::pid_t, signal) }
}
