//! `--bond-coeff K` (scene key `bond_coeff`): the scene's spring as LAMMPS's K, apart from mu,
//! which stays the unit of the stress and of T*. Against the same physics written with mu, in
//! the deck, against LAMMPS (both builds), under a data file's own Bond Coeffs, and in the
//! modulus protocol.

mod support;

use springnet::lammps::data::write_data;
use springnet::network::Network;
use std::path::Path;
use support::{lammps_builds, read_json, springnet, stderr, trace_column};

/// A small scene pulled without noise to strain 0.08, so that traces of equal physics compare
/// value by value.
const ATHERMAL: &[&str] = &[
    "--size",
    "16",
    "--p",
    "0.8",
    "--tstar",
    "0",
    "--equilibrate",
    "0",
    "--erate",
    "0.01",
    "--max-strain",
    "0.08",
    "--full-strain",
    "--quiet",
];

fn run(cmd: &str, base: &[&str], extra: &[&str], out: &Path) {
    let mut args: Vec<String> = vec![cmd.into()];
    args.extend(base.iter().chain(extra).map(|s| s.to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    let o = springnet(&args);
    assert!(o.status.success(), "springnet {args:?}: {}", stderr(&o));
}

#[test]
fn k_1000_at_mu_1000_is_mu_2000_with_the_stress_in_units_of_1000() {
    let tmp = tempfile::tempdir().unwrap();
    let (k, mu) = (tmp.path().join("k"), tmp.path().join("mu"));
    run("run", ATHERMAL, &["--bond-coeff", "1000"], &k);
    run("run", ATHERMAL, &["--mu", "2000"], &mu);
    // The same forces and trajectory; the stress divided by 1000 instead of 2000: exactly twice.
    let (sk, sm) = (trace_column(&k, "stress"), trace_column(&mu, "stress"));
    assert_eq!(sk.len(), sm.len());
    assert!(sk.iter().any(|&s| s != 0.0));
    for (a, b) in sk.iter().zip(&sm) {
        assert_eq!(*a, 2.0 * b);
    }
    assert_eq!(trace_column(&k, "broken"), trace_column(&mu, "broken"));
    assert!(
        trace_column(&k, "broken").last().unwrap() > &0.0,
        "bonds break in this scene"
    );
    let summary = read_json(&k.join("summary.json"));
    assert_eq!(summary["scene"]["bond_coeff"], 1000.0);
    assert_eq!(summary["scene"]["mu"], 1000.0);
    // The default K given explicitly is the default scene, recorded as such.
    let default = tmp.path().join("default");
    run("run", ATHERMAL, &["--bond-coeff", "500"], &default);
    assert!(read_json(&default.join("summary.json"))["scene"]
        .get("bond_coeff")
        .is_none());
}

#[test]
fn the_deck_states_the_coefficient_and_lammps_follows_it_step_by_step() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = [
        "--size",
        "16",
        "--p",
        "0.65",
        "--tstar",
        "1e-4",
        "--lambda",
        "0.04",
        "--equilibrate",
        "0",
        "--erate",
        "0.01",
        "--max-strain",
        "0.2",
        "--full-strain",
        "--bond-coeff",
        "1000",
        "--quiet",
    ];
    let deck = tmp.path().join("deck");
    run("deck", &scene, &[], &deck);
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    assert!(
        input.contains("bond_coeff      1 1000.0 1.0   # K = bond_coeff"),
        "{input}"
    );
    assert!(
        input.contains("mu = 1000 (bond_coeff K = 1000.0, not mu/2)"),
        "{input}"
    );

    let native = tmp.path().join("native");
    run("run", &scene, &["--noise", "lammps"], &native);
    for build in lammps_builds::all() {
        let out = tmp.path().join(format!("lammps-{}", build.name));
        let lmp = build.lmp.display().to_string();
        run("lammps", &scene, &["--lmp", &lmp], &out);
        for name in ["stress", "temperature"] {
            let (n, l) = (trace_column(&native, name), trace_column(&out, name));
            assert_eq!(n.len(), l.len(), "{}: rows", build.name);
            for (row, (a, b)) in n.iter().zip(&l).enumerate() {
                let scale = a.abs().max(b.abs()).max(1e-12);
                assert!(
                    (a - b).abs() <= 1e-8 * scale,
                    "{} {name} row {row}: native {a}, LAMMPS {b}",
                    build.name
                );
            }
        }
        let broken = |dir: &Path| std::fs::read_to_string(dir.join("broken.csv")).unwrap();
        assert_eq!(
            broken(&native),
            broken(&out),
            "{}: broken bonds",
            build.name
        );
        assert!(broken(&out).lines().count() > 1, "bonds break at K = 1000");
    }
}

#[test]
fn a_data_files_own_bond_coeffs_win_over_the_scenes() {
    let tmp = tempfile::tempdir().unwrap();
    let net = Network::triangular(8, 1.0, 1).unwrap();
    let text = write_data(&net, "test network").replace(
        "\nAtoms # bond",
        "\nBond Coeffs # harmonic\n\n1 250.0 1.0\n\nAtoms # bond",
    );
    let file = tmp.path().join("coeffs.data");
    std::fs::write(&file, text).unwrap();
    let network = file.display().to_string();
    let base = [&["--network", network.as_str()][..], &ATHERMAL[4..]].concat();
    let (plain, over) = (tmp.path().join("plain"), tmp.path().join("over"));
    run("run", &base, &[], &plain);
    run("run", &base, &["--bond-coeff", "2000"], &over);
    assert_eq!(
        trace_column(&plain, "stress"),
        trace_column(&over, "stress")
    );
    // Without coefficients in the file, the scene's K is every bond's.
    let bare = tmp.path().join("bare.data");
    std::fs::write(&bare, write_data(&net, "test network")).unwrap();
    let bare = bare.display().to_string();
    let base = [&["--network", bare.as_str()][..], &ATHERMAL[4..]].concat();
    let k250 = tmp.path().join("k250");
    run("run", &base, &["--bond-coeff", "250"], &k250);
    assert_eq!(
        trace_column(&plain, "stress"),
        trace_column(&k250, "stress")
    );
}

#[test]
fn the_fast_path_and_a_bad_coefficient_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x").display().to_string();
    for (flags, says) in [
        (
            vec!["--scheme", "fast", "--bond-coeff", "2500"],
            "--bond-coeff 2500: too stiff",
        ),
        (
            vec!["--bond-coeff", "0"],
            "--bond-coeff 0: must be finite and > 0",
        ),
        (vec!["--bond-coeff", "nan"], "--bond-coeff NaN"),
    ] {
        let mut args = vec!["run", "--size", "8", "--out", &out];
        args.extend(&flags);
        let o = springnet(&args);
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
        assert!(stderr(&o).contains(says), "{flags:?}: {}", stderr(&o));
    }
    // Both schemes take K = 1000: the fast path at its smaller step, validated there; the
    // paper's at its own (the velocity-Verlet limit 2 / sqrt(6 x 2000) = 0.018).
    for (scheme, dt, validated) in [("fast", 0.01, true), ("paper", 0.001, false)] {
        let o = springnet(&[
            "run",
            "--size",
            "8",
            "--bond-coeff",
            "1000",
            "--scheme",
            scheme,
            "--max-strain",
            "0.01",
            "--quiet",
            "--out",
            &out,
        ]);
        assert!(o.status.success(), "{scheme}: {}", stderr(&o));
        let s = read_json(&std::path::Path::new(&out).join("summary.json"));
        assert_eq!(
            (
                s["scheme"]["dt"].as_f64(),
                s["scheme"]["validated_fast_path"].as_bool()
            ),
            (Some(dt), Some(validated)),
            "{scheme}"
        );
        std::fs::remove_dir_all(&out).unwrap();
    }
}

#[test]
fn the_modulus_of_the_full_lattice_scales_with_the_coefficient() {
    let tmp = tempfile::tempdir().unwrap();
    let measure = |k: &str| {
        let out = tmp.path().join(format!("k{k}"));
        run(
            "modulus",
            &[
                "--size",
                "8",
                "--p",
                "1",
                "--tstar",
                "1e-7",
                "--equilibrate",
                "5",
                "--average",
                "10",
                "--quiet",
            ],
            &["--bond-coeff", k],
            &out,
        );
        read_json(&out.join("modulus.json"))["youngs_modulus"]
            .as_f64()
            .unwrap()
    };
    // Uniaxial strain with x held: the P-wave modulus 3 sqrt(3) / 4 x (2 K / mu) in units of mu.
    let p_wave = 3.0 * 3f64.sqrt() / 4.0;
    let (e500, e1000) = (measure("500"), measure("1000"));
    assert!((e500 / p_wave - 1.0).abs() < 0.02, "E = {e500} at K = 500");
    assert!(
        (e1000 / (2.0 * p_wave) - 1.0).abs() < 0.02,
        "E = {e1000} at K = 1000"
    );
}

#[test]
fn reproduce_runs_a_figure_at_another_coefficient_in_folders_of_its_own() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().display().to_string();
    let args = [
        "reproduce",
        "damage",
        "--bond-coeff",
        "1000",
        "--sizes",
        "8",
        "--seeds",
        "1",
        "--p-values",
        "0.65",
        "--quiet",
        "--out",
        &out,
    ];
    let o = springnet(&[&args[..], &["--dry-run"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = String::from_utf8_lossy(&o.stdout).to_string();
    // K = 1000 is validated on the fast path (at its smaller step).
    assert!(
        plan.contains("--scheme fast --quiet --bond-coeff 1000"),
        "{plan}"
    );
    assert!(!plan.contains("--scheme paper"), "{plan}");
    // A K it was not validated at runs the paper's scheme, and the plan says why.
    let other: Vec<&str> = args
        .iter()
        .map(|a| if *a == "1000" { "700" } else { a })
        .collect();
    let o = springnet(&[&other[..], &["--dry-run"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let plan700 = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        plan700.contains("--scheme paper --quiet --bond-coeff 700")
            && plan700.contains("validated at K = mu / 2 and 1000, not at --bond-coeff 700"),
        "{plan700}"
    );
    assert!(plan.contains("damage_K1000"), "{plan}");

    let o = springnet(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let fig = tmp.path().join("damage_K1000");
    assert!(fig.join("reproduce.json").exists());
    assert!(
        !tmp.path().join("damage").exists(),
        "K = mu / 2's folder left alone"
    );
    let mut summaries = Vec::new();
    let mut stack = vec![fig.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().unwrap() == "summary.json" {
                summaries.push(read_json(&path));
            }
        }
    }
    assert_eq!(summaries.len(), 7, "one run per T* of the figure");
    for s in &summaries {
        assert_eq!(s["scene"]["bond_coeff"], 1000.0);
        assert_eq!(
            (s["scene"]["integrator"].as_str(), s["scene"]["dt"].as_f64()),
            (Some("gjf"), Some(0.01))
        );
    }
    let o = springnet(&[
        "reproduce",
        "damage",
        "--bond-coeff",
        "-1",
        "--dry-run",
        "--out",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--bond-coeff -1: must be finite and > 0"),
        "{}",
        stderr(&o)
    );
}
