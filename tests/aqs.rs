//! The athermal quasi-static protocol (`--protocol aqs`): the full lattice's analytic stress
//! from the minimised states, the native curve against LAMMPS's `minimize` deck on an
//! unbreakable L = 16 network (both builds), the rupture rule's order on a hand-made network
//! whose answer is known, and its refusals.

mod support;

use springnet::network::Network;
use springnet::protocol::fracture;
use springnet::protocol::sink::MemorySink;
use springnet::scene::{ProtocolKind, Scene};
use std::path::Path;
use support::{lammps_builds, springnet, stderr};

/// Secant modulus of the full lattice at finite strain e, Lx fixed (tests/modulus.rs): the
/// two inclined bonds per node have length l = sqrt(1/4 + 3/4 (1 + e)^2), and
/// sigma = sqrt(3) (l - 1) (1 + e) / l / e.
fn full_lattice_stress(e: f64) -> f64 {
    let l = (0.25 + 0.75 * (1.0 + e).powi(2)).sqrt();
    3f64.sqrt() * (l - 1.0) * (1.0 + e) / l
}

#[test]
fn the_full_lattice_gives_the_analytic_stress_at_every_strain_step() {
    let over = Scene {
        size: Some(8),
        p: Some(1.0),
        tstar: Some(0.0),
        unbreakable: Some(true),
        max_strain: Some(0.05),
        protocol: Some(ProtocolKind::Aqs),
        aqs_strain_step: Some(0.005),
        fire_force_tolerance: Some(1e-10),
        ..Scene::default()
    };
    let cfg = Scene::default_scene().overlay(&over).validate().unwrap();
    // The lattice shaken by up to 0.02 l0, so that FIRE has the affine state to find.
    let mut net = Network::triangular(8, 1.0, 1).unwrap();
    for k in 0..net.n_nodes() {
        net.x[k] += 0.02 * (1.7 * k as f64).sin();
        net.y[k] += 0.02 * (2.3 * k as f64).cos();
    }
    let mut sink = MemorySink::default();
    let outcome = fracture::run(&cfg, &net, &mut sink).unwrap();
    assert!(outcome.steps > 100, "FIRE iterations: {}", outcome.steps);
    assert_eq!(sink.rows.len(), 11, "rows at strain 0, 0.005, ..., 0.05");
    assert_eq!(outcome.failure_strain, None);
    for (k, row) in sink.rows.iter().enumerate() {
        assert_eq!(row.step, k as u64);
        assert!((row.strain - 0.005 * k as f64).abs() < 1e-12, "{row:?}");
        let want = full_lattice_stress(row.strain);
        assert!(
            (row.stress - want).abs() < 1e-9,
            "strain {}: {} against {want}",
            row.strain,
            row.stress
        );
        assert_eq!((row.temperature, row.broken, row.bonds), (0.0, 0, 192));
    }
}

/// `springnet run` and `springnet lammps` with the same AQS flags into `dir/native`,
/// `dir/lammps` (with `lmp`); their (strain, stress) columns.
fn aqs_curves(dir: &Path, lmp: &Path, flags: &[&str]) -> [Vec<(f64, f64)>; 2] {
    let read = |run: &Path| -> Vec<(f64, f64)> {
        let mut reader = csv::Reader::from_path(run.join("trace.csv")).unwrap();
        reader
            .deserialize::<std::collections::HashMap<String, f64>>()
            .map(|r| {
                let r = r.unwrap();
                (r["strain"], r["stress"])
            })
            .collect()
    };
    let native = dir.join("native");
    let lammps = dir.join("lammps");
    let mut run = vec!["run", "--quiet", "--out", native.to_str().unwrap()];
    run.extend(flags);
    let o = springnet(&run);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut on_lammps = vec![
        "lammps",
        "--quiet",
        "--lmp",
        lmp.to_str().unwrap(),
        "--out",
        lammps.to_str().unwrap(),
    ];
    on_lammps.extend(flags);
    let o = springnet(&on_lammps);
    assert!(o.status.success(), "{}", stderr(&o));
    [read(&native), read(&lammps)]
}

#[test]
fn the_native_curve_is_lammps_minimize_curve_to_the_minimisers_tolerance() {
    // Both minimise to a largest force of 1e-8 on any node, 1e-10 of the bond force mu * 0.1
    // at the last step: the two curves then differ only by where each minimiser stops, far
    // below 1e-7 of the stress.
    let flags = [
        "--protocol",
        "aqs",
        "--tstar",
        "0",
        "--size",
        "16",
        "--p",
        "0.8",
        "--seed",
        "3",
        "--unbreakable",
        "--max-strain",
        "0.1",
        "--aqs-strain-step",
        "0.002",
        "--fire-force-tolerance",
        "1e-8",
    ];
    for build in lammps_builds::all() {
        let dir = tempfile::tempdir().unwrap();
        let [native, lammps] = aqs_curves(dir.path(), &build.lmp, &flags);
        assert_eq!(native.len(), 51, "{}", build.name);
        assert_eq!(native.len(), lammps.len(), "{}", build.name);
        let peak = native.iter().map(|r| r.1).fold(0.0, f64::max);
        assert!(peak > 0.05, "{peak}");
        for (n, l) in native.iter().zip(&lammps) {
            assert!(
                (n.0 - l.0).abs() < 1e-12,
                "{}: strain {n:?} {l:?}",
                build.name
            );
            assert!(
                (n.1 - l.1).abs() < 1e-7 * peak,
                "{}: at strain {} native {} LAMMPS {}",
                build.name,
                n.0,
                n.1,
                l.1
            );
        }
    }
}

/// Two rings of three unit bonds along y (box 2 x 3), not joined in x. Ring A (bonds 1-3):
/// bond 1 of type 1, bonds 2 and 3 of type 4. Ring B (bonds 4-6): bond 4 of type 3, bond 5 of
/// type 2, bond 6 of type 1.
const TWO_RINGS: &str = "two rings of three bonds along y, not joined in x

6 atoms
6 bonds
1 atom types
4 bond types

0 2 xlo xhi
0 3 ylo yhi
-0.5 0.5 zlo zhi

Masses

1 1.0

Atoms # bond

1 1 1 0.5 0.5 0.0
2 1 1 0.5 1.5 0.0
3 1 1 0.5 2.5 0.0
4 1 1 1.5 0.5 0.0
5 1 1 1.5 1.5 0.0
6 1 1 1.5 2.5 0.0

Bonds

1 1 1 2
2 4 2 3
3 4 3 1
4 3 4 5
5 2 5 6
6 1 6 4
";

/// The rupture stretch of each type: 0.032 (type 1, the scene's lambda), 0.011, 0.013, 0.043,
/// none of them a multiple of the strain step (where rounding would decide).
const TWO_RINGS_SCENE: &str = "tstar = 0.0
lambda = 0.032
max_strain = 0.05
until_failure = false
protocol = \"aqs\"
aqs_strain_step = 0.005

[break_stretch_by_type]
2 = 0.011
3 = 0.013
4 = 0.043
";

#[test]
fn the_furthest_bond_beyond_its_length_breaks_and_the_rest_relax_before_the_next() {
    // Every bond of a ring is stretched alike. At strain 0.015 (step 3) bonds 5 (lambda 0.011)
    // and 4 (0.013) of ring B are both beyond their rupture lengths; 5 is further beyond and
    // breaks (not 4, the lower id), ring B opens and relaxes, so 4 never breaks (a rule that
    // broke every bond beyond its length at once would break both). At strain 0.035 (step 7) bond 1 of ring A
    // (lambda 0.032) breaks and its ring relaxes; bonds 2 and 3 (0.043) and bond 6 (0.032) stay.
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("rings.data");
    let scene = dir.path().join("rings.toml");
    std::fs::write(&data, TWO_RINGS).unwrap();
    std::fs::write(&scene, TWO_RINGS_SCENE).unwrap();
    let out = dir.path().join("run");
    let o = springnet(&[
        "run",
        "--quiet",
        "--scene",
        scene.to_str().unwrap(),
        "--network",
        data.to_str().unwrap(),
        "--protocol",
        "aqs",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let broken = std::fs::read_to_string(out.join("broken.csv")).unwrap();
    let rows: Vec<(i64, u64)> = broken
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[2].parse().unwrap())
        })
        .collect();
    assert_eq!(rows, vec![(3, 5), (7, 1)], "{broken}");
    // After each break the open ring carries no stress, up to the minimiser's tolerance: each
    // of the 4 bonds left pulls with at most about the default 1e-4 force over its length (< 1.1)
    // on a box of area 2 x 3.15, mu = 1000.
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let last = trace.lines().last().unwrap();
    let stress: f64 = last.split(',').nth(3).unwrap().parse().unwrap();
    assert!(
        stress.abs() < 4.0 * 1e-4 * 1.1 / (2.0 * 3.15 * 1000.0),
        "{last}"
    );
    // Ring A was the last one to span the box in y: the network fails at step 7.
    let row7 = trace.lines().nth(8).unwrap();
    let strain7: f64 = row7.split(',').nth(2).unwrap().parse().unwrap();
    let summary = support::read_json(&out.join("summary.json"));
    assert_eq!(summary["failure_strain"].as_f64(), Some(strain7), "{row7}");
    assert!((strain7 - 0.035).abs() < 1e-12);
}

#[test]
fn bad_aqs_scenes_are_refused_with_the_flag_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let aqs_scene = dir.path().join("aqs.toml");
    std::fs::write(&aqs_scene, "protocol = \"aqs\"\ntstar = 0.0\nsize = 8\n").unwrap();
    for (flags, names) in [
        ("run --protocol aqs", "--tstar"),
        ("run --tstar 0 --aqs-strain-step 0.01", "--aqs-strain-step"),
        (
            "run --protocol aqs --tstar 0 --aqs-strain-step 0",
            "--aqs-strain-step",
        ),
        (
            "run --protocol aqs --tstar 0 --fire-force-tolerance -1",
            "--fire-force-tolerance",
        ),
        ("lammps --protocol aqs --tstar 0", "fix bond/break"),
        ("deck --protocol aqs", "--tstar"),
        ("run --protocol aqs --tstar 0 --size 8 --dump 10", "--dump"),
        (
            "sweep --protocol aqs --tstar 0 --sizes 8 --tstars 0,1e-4",
            "--tstars 0",
        ),
        (
            "crosscheck --scene AQS --seeds 2",
            "crosscheck studies Langevin dynamics",
        ),
        ("modulus --scene AQS", "modulus studies Langevin dynamics"),
        (
            "accuracy --scene AQS --scan erate --values 0.01",
            "accuracy studies",
        ),
    ] {
        let line = flags.replace("AQS", aqs_scene.to_str().unwrap());
        let mut args: Vec<&str> = line.split(' ').collect();
        args.extend(["--out", out.to_str().unwrap()]);
        let r = springnet(&args);
        assert_eq!(r.status.code(), Some(2), "{flags}: {}", stderr(&r));
        assert!(stderr(&r).contains(names), "{flags}: {}", stderr(&r));
        assert!(!out.join("trace.csv").exists(), "{flags} wrote a trace");
    }
}

#[test]
fn a_sweep_runs_the_protocol_its_flag_names() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep");
    let run = dir.path().join("run");
    let scene = ["--protocol", "aqs", "--tstar", "0", "--max-strain", "0.3"];
    let mut flags = vec![
        "sweep",
        "--quiet",
        "--sizes",
        "8",
        "--p-values",
        "0.8",
        "--seeds",
        "1",
    ];
    flags.extend(scene);
    flags.extend(["--out", sweep.to_str().unwrap()]);
    let o = springnet(&flags);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut flags = vec!["run", "--quiet", "--size", "8", "--p", "0.8"];
    flags.extend(scene);
    flags.extend(["--out", run.to_str().unwrap()]);
    let o = springnet(&flags);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = support::read_json(&run.join("summary.json"));
    assert_eq!(summary["scene"]["aqs"]["strain_step"].as_f64(), Some(1e-3));
    let results = std::fs::read_to_string(sweep.join("results.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(results.as_bytes());
    let row: std::collections::HashMap<String, String> =
        reader.deserialize().next().unwrap().unwrap();
    let peak: f64 = row["peak_stress"].parse().unwrap();
    assert_eq!(Some(peak), summary["peak_stress"].as_f64(), "{results}");
}

#[test]
fn deck_protocol_aqs_writes_the_minimize_deck_of_the_unbreakable_curve() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("deck");
    let o = springnet(&[
        "deck",
        "--quiet",
        "--protocol",
        "aqs",
        "--tstar",
        "0",
        "--size",
        "8",
        "--max-strain",
        "0.02",
        "--aqs-strain-step",
        "0.005",
        "--fire-force-tolerance",
        "1e-6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let input = std::fs::read_to_string(out.join("in.springnet")).unwrap();
    for line in [
        "min_style       fire",
        "min_modify      norm max tmax 10",
        "minimize        0.0 1e-6 10000000 10000000",
        "variable        k loop 4",
        "change_box      all y final",
    ] {
        assert!(input.contains(line), "{line} not in:\n{input}");
    }
    let commands: Vec<&str> = input.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(
        !commands
            .iter()
            .any(|l| l.contains("bond/break") || l.contains("langevin")),
        "{input}"
    );
}

#[test]
fn a_minimisation_that_cannot_reach_its_tolerance_fails_natively_and_in_lammps() {
    // No minimiser brings a largest force to 1e-300: the native run stops with exit 3 (a
    // numerical failure), the LAMMPS deck with its own check (springnet lammps: exit 2, the
    // reason in status.json).
    let dir = tempfile::tempdir().unwrap();
    let flags = "--protocol aqs --tstar 0 --size 4 --p 0.8 --unbreakable --max-strain 0.02 \
                 --aqs-strain-step 0.01 --fire-force-tolerance 1e-300";
    let native = dir.path().join("native");
    let line = format!("run --quiet {flags}");
    let mut args: Vec<&str> = line.split_whitespace().collect();
    args.extend(["--out", native.to_str().unwrap()]);
    let o = springnet(&args);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("FIRE did not bring"), "{}", stderr(&o));
    let build = &lammps_builds::all()[0];
    let lammps = dir.path().join("lammps");
    let line = format!("lammps --quiet {flags}");
    let mut args: Vec<&str> = line.split_whitespace().collect();
    args.extend([
        "--lmp",
        build.lmp.to_str().unwrap(),
        "--out",
        lammps.to_str().unwrap(),
    ]);
    let o = springnet(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let status = support::read_json(&lammps.join("status.json"));
    assert_eq!(status["status"], "failed");
    assert!(
        status["reason"]
            .as_str()
            .unwrap()
            .contains("minimize stopped with a largest force"),
        "{status}"
    );
    assert!(!lammps.join("trace.csv").exists());
}
