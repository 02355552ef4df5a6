//! The real binary against LAMMPS, trajectory by trajectory, with serial LAMMPS (Debian's and
//! today's stable release from PyPI): `springnet run --noise lammps` and `springnet lammps` (`lmp`
//! on the deck of the same scene) follow the same trajectory (stress and temperature to 1e-8
//! relative at every trace row, the same bonds broken at the same check steps), and the deck runs
//! under mpirun on two ranks. Needs both builds (`make test` installs them); these tests fail,
//! not skip, without them.

mod support;

use std::path::Path;
use support::{lammps_builds, springnet};

const SCENE: &[&str] = &[
    "--size",
    "16",
    "--p",
    "0.65",
    "--full-strain",
    "--erate",
    "0.01",
    "--max-strain",
    "0.3",
    "--quiet",
];

fn args(cmd: &str, extra: &[&str], out: &Path) -> Vec<String> {
    let mut v = vec![cmd.to_string()];
    v.extend(SCENE.iter().map(|s| s.to_string()));
    v.extend(extra.iter().map(|s| s.to_string()));
    v.extend(["--out".to_string(), out.display().to_string()]);
    v
}

fn read_csv(path: &Path) -> Vec<csv::StringRecord> {
    csv::Reader::from_path(path)
        .unwrap()
        .records()
        .map(|r| r.unwrap())
        .collect()
}

/// Runs the native mirror and every LAMMPS build on the same scene and asserts trajectory-level
/// agreement with each.
fn assert_mirror(extra: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let nat_dir = tmp.path().join("native");
    let mut native_extra = extra.to_vec();
    native_extra.extend(["--noise", "lammps"]);
    let o = springnet(&args("run", &native_extra, &nat_dir));
    assert!(
        o.status.success(),
        "springnet run {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    for build in lammps_builds::all() {
        let lmp_dir = tmp.path().join(format!("lammps-{}", build.name));
        let mut with_lmp = extra.to_vec();
        let lmp = build.lmp.display().to_string();
        with_lmp.extend(["--lmp", &lmp]);
        let o = springnet(&args("lammps", &with_lmp, &lmp_dir));
        assert!(
            o.status.success(),
            "springnet lammps ({} LAMMPS) {extra:?}: {}",
            build.name,
            String::from_utf8_lossy(&o.stderr)
        );
        let version = springnet::rundir::Summary::read(&lmp_dir)
            .unwrap()
            .lammps_version
            .expect("summary.json records the LAMMPS version");
        assert!(
            build.version.is_none_or(|v| version.contains(v)),
            "{} LAMMPS ran version {version}",
            build.name
        );
        assert_same_trajectory(
            extra,
            &format!("{} LAMMPS {version}", build.name),
            &lmp_dir,
            &nat_dir,
        );
    }
}

/// LAMMPS's run files in `lmp_dir` and the native mirror's in `nat_dir` agree row by row.
fn assert_same_trajectory(extra: &[&str], build: &str, lmp_dir: &Path, nat_dir: &Path) {
    let (lt, nt) = (
        read_csv(&lmp_dir.join("trace.csv")),
        read_csv(&nat_dir.join("trace.csv")),
    );
    let what = format!("{build}, {extra:?}");
    assert_eq!(lt.len(), nt.len(), "{what}: trace lengths differ");
    assert_eq!(lt.len(), 301);
    let close =
        |a: f64, b: f64| (a - b).abs() <= 1e-8 * a.abs().max(b.abs()) || (a - b).abs() <= 1e-12;
    for (l, n) in lt.iter().zip(&nt) {
        assert_eq!(l[0], n[0], "step column");
        assert_eq!(
            l[2], n[2],
            "strain at step {} (the box is the same double)",
            &l[0]
        );
        for (col, name) in [(3, "stress"), (4, "temperature"), (6, "stress_virial")] {
            let (a, b): (f64, f64) = (l[col].parse().unwrap(), n[col].parse().unwrap());
            assert!(
                close(a, b),
                "{what}: {name} at step {}: LAMMPS {a} native {b}",
                &l[0]
            );
        }
        assert_eq!(
            l[5], n[5],
            "{what}: cumulative broken bonds at step {}",
            &l[0]
        );
    }
    let (lb, nb) = (
        read_csv(&lmp_dir.join("broken.csv")),
        read_csv(&nat_dir.join("broken.csv")),
    );
    assert_eq!(lb, nb, "{what}: broken-bond histories differ");
    let tstar: f64 = extra
        .iter()
        .position(|&a| a == "--tstar")
        .map(|k| extra[k + 1].parse().unwrap())
        .unwrap_or(1e-4);
    let breakable = !extra.contains(&"--unbreakable");
    assert!(
        !lb.is_empty() || tstar == 0.0 || !breakable,
        "{what}: the scene should break bonds"
    );
    assert!(
        lb.is_empty() || breakable,
        "{what}: an unbreakable scene broke bonds"
    );

    // Only the warnings the deck cannot avoid (LAMMPS 2025 also says that fix langevin's gjf
    // keyword is deprecated; it still runs the same trajectory).
    let log = std::fs::read_to_string(lmp_dir.join("lmp.out")).unwrap();
    let expected = [
        "Inconsistent image flags",
        "Atom sorting therefore disabled",
        "GJF formulation in fix langevin is deprecated",
    ];
    for line in log.lines().filter(|l| l.contains("WARNING")) {
        assert!(
            expected.iter().any(|w| line.contains(w)),
            "{what}: unexpected warning: {line}"
        );
    }
}

#[test]
fn athermal_run_matches_lammps() {
    assert_mirror(&["--tstar", "0", "--equilibrate", "0", "--lambda", "0.03"]);
}

#[test]
fn thermal_run_at_1e_5_matches_lammps() {
    assert_mirror(&["--tstar", "1e-5", "--equilibrate", "0", "--seed", "2"]);
}

#[test]
fn thermal_run_at_1e_4_matches_lammps() {
    assert_mirror(&["--tstar", "1e-4", "--equilibrate", "0", "--seed", "3"]);
}

#[test]
fn equilibration_before_the_deformation_matches_lammps() {
    assert_mirror(&["--tstar", "1e-4", "--equilibrate", "2", "--seed", "4"]);
}

/// With rupture on during the equilibration, LAMMPS's bond dump spans both runs: the bonds
/// broken before the timestep reset are at negative steps on both sides, and the trace's
/// broken count starts from them.
#[test]
fn breaking_during_the_equilibration_matches_lammps() {
    let extra = [
        "--tstar",
        "3e-4",
        "--equilibrate",
        "2",
        "--seed",
        "5",
        "--break-during-equilibration",
    ];
    assert_mirror(&extra);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let mut native = extra.to_vec();
    native.extend(["--noise", "lammps"]);
    assert!(springnet(&args("run", &native, &dir)).status.success());
    let broken = read_csv(&dir.join("broken.csv"));
    let during: Vec<i64> = broken
        .iter()
        .map(|r| r[0].parse::<i64>().unwrap())
        .filter(|&step| step <= 0)
        .collect();
    assert!(!during.is_empty(), "no bond broke during the equilibration");
    assert!(during
        .iter()
        .all(|&s| (-2000..=0).contains(&s) && s % 100 == 0));
    let first_row = &read_csv(&dir.join("trace.csv"))[0];
    assert_eq!(first_row[5].parse::<usize>().unwrap(), during.len());
}

#[test]
fn unbreakable_run_matches_lammps() {
    assert_mirror(&[
        "--tstar",
        "1e-4",
        "--equilibrate",
        "0",
        "--seed",
        "5",
        "--unbreakable",
    ]);
}

/// What a hand-written data file states beyond the geometry.
#[derive(Clone, Copy)]
struct Physics {
    /// Two atom types of this mass, three bond types of other K and r0 (else one type each,
    /// mass 1, no Bond Coeffs).
    typed: Option<f64>,
    /// Each coordinate moved by up to this much (a disordered network).
    jitter: f64,
}

/// A data file the deck writer did not make: atoms in another order with other ids, bonds
/// shuffled with atom1 and atom2 swapped in some, image flags, comments, velocities; the
/// lattice of L = `size`, with `physics`.
fn foreign_data_file(path: &Path, size: usize, physics: Physics) {
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};
    let mut net = springnet::network::Network::triangular(size, 0.65, 11).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
    let n = net.n_nodes();
    for k in 0..n {
        net.x[k] += physics.jitter * rng.gen_range(-1.0..1.0);
        net.y[k] += physics.jitter * rng.gen_range(-1.0..1.0);
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut rng);
    let tag = |k: usize| 1000 + 3 * k as u64; // new ids, not 1..N
    let (atom_types, bond_types) = if physics.typed.is_some() {
        (2, 3)
    } else {
        (1, 1)
    };
    let mut s = String::from("LAMMPS data file written by hand for a springnet test\n\n");
    s += &format!(
        "{n} atoms\n{} bonds\n{atom_types} atom types\n{bond_types} bond types\n\n",
        net.bonds.len()
    );
    s += &format!(
        "0.0 {:?} xlo xhi\n0.0 {:?} ylo yhi\n-0.5 0.5 zlo zhi\n\nMasses\n\n",
        net.cell.hi[0], net.cell.hi[1]
    );
    match physics.typed {
        Some(m) => {
            s += &format!("1 {m:?}\n2 {m:?}\n\nBond Coeffs # harmonic\n\n");
            s += "1 500.0 1.0\n2 350.0 1.01\n3 650.0 0.99\n";
        }
        None => s += "1 1.0\n",
    }
    s += "\nAtoms # bond\n\n";
    for &k in &order {
        s += &format!(
            "{} 1 {} {:?} {:?} 0.0 0 0 0  # node {k}\n",
            tag(k),
            1 + k % atom_types,
            net.x[k],
            net.y[k]
        );
    }
    s += "\nVelocities\n\n";
    for &k in &order {
        s += &format!(
            "{} {:?} {:?} 0.0\n",
            tag(k),
            rng.gen_range(-0.3..0.3),
            rng.gen_range(-0.3..0.3)
        );
    }
    s += "\nBonds\n\n";
    let mut bonds = net.bonds.clone();
    bonds.shuffle(&mut rng);
    for (k, b) in bonds.iter().enumerate() {
        let (a, c) = if rng.gen_bool(0.5) {
            (b.i, b.j)
        } else {
            (b.j, b.i)
        };
        s += &format!(
            "{} {} {} {}\n",
            5 + 2 * k,
            1 + k % bond_types,
            tag(a as usize),
            tag(c as usize)
        );
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn foreign_network_file_matches_lammps() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("foreign.data");
    let plain = Physics {
        typed: None,
        jitter: 0.0,
    };
    foreign_data_file(&file, 16, plain);
    let f = file.display().to_string();
    assert_mirror(&[
        "--tstar",
        "1e-4",
        "--equilibrate",
        "1",
        "--seed",
        "6",
        "--network",
        &f,
    ]);
}

#[test]
fn three_bond_types_of_other_springs_two_atom_types_and_mass_2_5_match_lammps() {
    // K, r0 and the rupture stretch differ by type ([break_stretch_by_type] gives type 3 its
    // own); every node has mass 2.5.
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("typed.data");
    let typed = Physics {
        typed: Some(2.5),
        jitter: 0.0,
    };
    foreign_data_file(&file, 16, typed);
    let scene = tmp.path().join("typed.toml");
    std::fs::write(&scene, "[break_stretch_by_type]\n3 = 0.036\n").unwrap();
    let (f, s) = (file.display().to_string(), scene.display().to_string());
    for tstar in ["0", "1e-4"] {
        assert_mirror(&[
            "--scene",
            &s,
            "--tstar",
            tstar,
            "--equilibrate",
            "1",
            "--seed",
            "7",
            "--network",
            &f,
        ]);
    }
}

#[test]
fn rest_lengths_from_a_disordered_networks_geometry_match_lammps() {
    // Every bond at rest at its own length: one LAMMPS bond type per distinct length.
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("disordered.data");
    let disordered = Physics {
        typed: Some(1.5),
        jitter: 0.08,
    };
    foreign_data_file(&file, 8, disordered);
    let f = file.display().to_string();
    assert_mirror(&[
        "--rest-length",
        "initial",
        "--tstar",
        "1e-5",
        "--equilibrate",
        "1",
        "--seed",
        "8",
        "--network",
        &f,
    ]);
}

#[test]
fn deck_runs_under_mpirun_with_two_ranks() {
    for build in lammps_builds::all() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("np2");
        let lmp = build.lmp.display().to_string();
        let o = springnet(&args(
            "lammps",
            &[
                "--tstar",
                "1e-4",
                "--equilibrate",
                "1",
                "--np",
                "2",
                "--lmp",
                &lmp,
            ],
            &out,
        ));
        assert!(
            o.status.success(),
            "{} LAMMPS: {}",
            build.name,
            String::from_utf8_lossy(&o.stderr)
        );
        let log = std::fs::read_to_string(out.join("lmp.out")).unwrap();
        assert!(
            log.contains("2 by 1 by 1 MPI processor grid"),
            "{} LAMMPS ran on two ranks: {log}",
            build.name
        );
        let rows = read_csv(&out.join("trace.csv"));
        assert_eq!(rows.len(), 301);
        let broken: u64 = rows.last().unwrap()[5].parse().unwrap();
        assert!(broken > 0);
        assert_eq!(
            read_csv(&out.join("broken.csv")).len() as u64,
            broken,
            "every break identified"
        );
    }
}

/// `--integrator gjf --noise lammps` against `fix langevin ... gjf vhalf` at `dt`, with rupture
/// checks and trace rows every 0.1 tau.
fn assert_gjf_mirror(tstar: &str, dt: &str, seed: &str, equilibrate: &str) {
    let every = format!("{}", (0.1 / dt.parse::<f64>().unwrap()).round() as u64);
    assert_mirror(&[
        "--integrator",
        "gjf",
        "--dt",
        dt,
        "--thermo",
        &every,
        "--break-every",
        &every,
        "--tstar",
        tstar,
        "--equilibrate",
        equilibrate,
        "--seed",
        seed,
    ]);
}

#[test]
fn gjf_athermal_run_matches_lammps_at_dt_0_001() {
    assert_gjf_mirror("0", "0.001", "7", "0");
}

#[test]
fn gjf_thermal_run_at_1e_5_matches_lammps_at_dt_0_001() {
    assert_gjf_mirror("1e-5", "0.001", "8", "0");
}

#[test]
fn gjf_thermal_run_at_1e_4_matches_lammps_at_dt_0_001() {
    assert_gjf_mirror("1e-4", "0.001", "9", "1");
}

#[test]
fn gjf_athermal_run_matches_lammps_at_dt_0_01() {
    assert_gjf_mirror("0", "0.01", "10", "0");
}

#[test]
fn gjf_thermal_run_at_1e_5_matches_lammps_at_dt_0_01() {
    assert_gjf_mirror("1e-5", "0.01", "11", "0");
}

#[test]
fn gjf_thermal_run_at_1e_4_matches_lammps_at_dt_0_01_with_an_equilibration() {
    // The second run's setup starts from the reported half-step velocities and moves z again.
    assert_gjf_mirror("1e-4", "0.01", "12", "2");
}
