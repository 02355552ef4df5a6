//! A researcher's own network through the command line: what a data file says of its springs is
//! honoured or refused by line, never ignored; bonds that start beyond rupture are named before
//! the run; a box larger than its network is refused as geometry; and the records of a
//! `--network` run (summary.json, network.data, the deck, `plot --run`) describe the network
//! that ran.

mod support;

use sha2::{Digest, Sha256};
use springnet::lammps::data::{parse_data, write_data};
use springnet::network::Network;
use std::path::{Path, PathBuf};
use support::{read_json, springnet, stderr, trace_column};

/// The full 8 x 8 lattice as a data file, with `edit` applied to its text.
fn data_file(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    lattice_file(dir, name, 8, 1.0, edit)
}

/// The L x L lattice at bond probability p (seed 1) as a data file, with `edit` applied.
fn lattice_file(
    dir: &Path,
    name: &str,
    size: usize,
    p: f64,
    edit: impl Fn(String) -> String,
) -> PathBuf {
    let net = Network::triangular(size, p, 1).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, edit(write_data(&net, "test network"))).unwrap();
    path
}

/// The same text with a Bond Coeffs section before the Atoms section.
fn with_coeffs(section: &str) -> impl Fn(String) -> String + '_ {
    move |text| text.replace("\nAtoms # bond", &format!("\n{section}\n\nAtoms # bond"))
}

/// Every coordinate and the box scaled by `f`.
fn scaled(f: f64) -> impl Fn(String) -> String {
    move |text| {
        let mut in_atoms = false;
        text.lines()
            .map(|line| {
                let w: Vec<&str> = line.split_whitespace().collect();
                if line.starts_with("Atoms") {
                    in_atoms = true;
                } else if line.starts_with("Bonds") || line.starts_with("Velocities") {
                    in_atoms = false;
                }
                let num = |s: &str| s.parse::<f64>().unwrap() * f;
                if w.len() == 4 && (w[2] == "xlo" || w[2] == "ylo") {
                    format!("{} {} {} {}", num(w[0]), num(w[1]), w[2], w[3])
                } else if in_atoms && w.len() == 6 {
                    format!("{} {} {} {} {} 0.0", w[0], w[1], w[2], num(w[3]), num(w[4]))
                } else {
                    line.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    }
}

fn run(network: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run".to_string(),
        "--network".into(),
        network.display().to_string(),
        "--tstar".into(),
        "1e-5".into(),
        "--max-strain".into(),
        "0.01".into(),
        "--quiet".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    springnet(&args)
}

/// An athermal run of `network` into `out`: no noise, so traces of equivalent physics can be
/// compared value by value.
fn run_athermal(network: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run".to_string(),
        "--network".into(),
        network.display().to_string(),
        "--tstar".into(),
        "0".into(),
        "--equilibrate".into(),
        "0".into(),
        "--erate".into(),
        "0.01".into(),
        "--max-strain".into(),
        "0.08".into(),
        "--full-strain".into(),
        "--quiet".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    springnet(&args)
}

#[test]
fn a_data_files_bond_coeffs_are_the_springs_that_run() {
    let dir = tempfile::tempdir().unwrap();
    // K = 250 under the scene's mu = 1000 is the plain lattice's force field at mu = 500: the
    // same trajectory, and a stress (-P_yy / mu with mu = 1000) exactly half of mu = 500's.
    let soft = data_file(
        dir.path(),
        "soft.data",
        with_coeffs("Bond Coeffs # harmonic\n\n1 250 1.0"),
    );
    let plain = data_file(dir.path(), "plain.data", |t| t);
    let (a, b) = (dir.path().join("soft"), dir.path().join("plain500"));
    let o = run_athermal(&soft, &a, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run_athermal(&plain, &b, &["--mu", "500"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for name in ["stress", "stress_virial"] {
        let (s, p) = (trace_column(&a, name), trace_column(&b, name));
        assert_eq!(s.len(), p.len());
        assert!(
            p.iter().any(|&v| v > 1e-4),
            "{name}: the network is stretched"
        );
        for (x, y) in s.iter().zip(&p) {
            assert_eq!(*x, 0.5 * y, "{name}");
        }
    }
    assert_eq!(trace_column(&a, "broken"), trace_column(&b, "broken"));
    let note = &read_json(&a.join("summary.json"))["network"];
    assert_eq!(note["bond_types"][0]["k"], 250.0);
    let deck = dir.path().join("soft_deck");
    let o = springnet(&[
        "deck",
        "--network",
        soft.to_str().unwrap(),
        "--out",
        deck.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    assert!(input.contains("bond_coeff      1 250.0 1.0"), "{input}");

    // r0 = 1.2 on a diluted lattice scaled by 1.2, lambda 1.2 x 0.03: the unscaled lattice's
    // physics in other length units, so the same stress and the same bonds broken at the same
    // checks (diluted, so that no two bonds reach rupture together, as in a full lattice).
    let long = lattice_file(dir.path(), "long.data", 12, 0.8, |t| {
        with_coeffs("Bond Coeffs # harmonic\n\n1 500 1.2")(scaled(1.2)(t))
    });
    let diluted = lattice_file(dir.path(), "diluted.data", 12, 0.8, |t| t);
    let (c, d) = (dir.path().join("long"), dir.path().join("plain"));
    let o = run_athermal(&long, &c, &["--lambda", "0.036"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let o = run_athermal(&diluted, &d, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (sl, sp) = (trace_column(&c, "stress"), trace_column(&d, "stress"));
    let scale = sp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, y) in sl.iter().zip(&sp) {
        assert!((x - y).abs() <= 1e-8 * scale, "{x} against {y}");
    }
    assert!(
        trace_column(&d, "broken").last() > Some(&0.0),
        "the plain run breaks"
    );
    assert_eq!(trace_column(&c, "broken"), trace_column(&d, "broken"));
    let step_and_bond = |dir: &Path| {
        let mut r = csv::Reader::from_path(dir.join("broken.csv")).unwrap();
        r.records()
            .map(|row| {
                let row = row.unwrap();
                (row[0].to_string(), row[2].to_string())
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(step_and_bond(&c), step_and_bond(&d));

    // Another bond style or another count of numbers: refused, naming the file.
    for (name, section, says) in [
        (
            "fene.data",
            "Bond Coeffs # fene\n\n1 30 1.5 1 1",
            "style 'fene'",
        ),
        ("four.data", "Bond Coeffs\n\n1 500 1.0 7", "not 4 fields"),
    ] {
        let file = data_file(dir.path(), name, with_coeffs(section));
        let o = run(&file, &dir.path().join(name).with_extension("out"), &[]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(name) && stderr(&o).contains(says),
            "{name}: {}",
            stderr(&o)
        );
    }
    // The scene's own springs, written out, run as without the section.
    let same = data_file(
        dir.path(),
        "same.data",
        with_coeffs("Bond Coeffs # harmonic\n\n1 500.0 1.0"),
    );
    let (e, f) = (dir.path().join("same"), dir.path().join("plain_t"));
    assert_eq!(run(&same, &e, &[]).status.code(), Some(0));
    assert_eq!(run(&plain, &f, &[]).status.code(), Some(0));
    assert_eq!(
        std::fs::read(e.join("trace.csv")).unwrap(),
        std::fs::read(f.join("trace.csv")).unwrap()
    );
}

#[test]
fn one_mass_for_all_atom_types_runs_and_masses_that_differ_are_refused_by_line() {
    let dir = tempfile::tempdir().unwrap();
    let heavy = data_file(dir.path(), "heavy.data", |t| {
        two_types(t).replace("\n1 1.0\n2 1.0", "\n1 2.5\n2 2.5")
    });
    let out = dir.path().join("heavy");
    let o = run(&heavy, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["network"]["mass"], 2.5);
    assert_eq!(summary["scene"]["mass"], 2.5);
    let data = std::fs::read_to_string(out.join("network.data")).unwrap();
    assert!(data.contains("Masses\n\n1 2.5\n"), "{data}");
    // The mass changes the dynamics (a heavier node answers the same force more slowly).
    let light = data_file(dir.path(), "light.data", |t| t);
    let o = run(&light, &dir.path().join("light"), &[]);
    assert_eq!(o.status.code(), Some(0));
    assert_ne!(
        trace_column(&out, "stress"),
        trace_column(&dir.path().join("light"), "stress")
    );
    let mixed = data_file(dir.path(), "mixed.data", |t| {
        two_types(t).replace("\n1 1.0\n2 1.0", "\n1 1.0\n2 3.0")
    });
    let o = run(&mixed, &dir.path().join("mixed"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let line = std::fs::read_to_string(&mixed)
        .unwrap()
        .lines()
        .position(|l| l == "2 3.0")
        .unwrap()
        + 1;
    assert!(
        stderr(&o).contains(&format!("mixed.data:{line}: atom type 2 has mass 3"))
            && stderr(&o).contains("one mass"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("mixed").exists(), "nothing is written");
}

#[test]
fn break_stretch_by_type_names_only_types_the_network_has() {
    let dir = tempfile::tempdir().unwrap();
    let two = data_file(dir.path(), "two.data", two_types);
    let scene = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.display().to_string()
    };
    let third = scene("third.toml", "[break_stretch_by_type]\n3 = 0.05\n");
    let o = run(&two, &dir.path().join("a"), &["--scene", &third]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("[break_stretch_by_type] names bond type 3")
            && stderr(&o).contains("2 bond types"),
        "{}",
        stderr(&o)
    );
    // A generated lattice has one bond type.
    let second = scene(
        "second.toml",
        "size = 8\n[break_stretch_by_type]\n2 = 0.05\n",
    );
    let o = springnet(&[
        "run",
        "--scene",
        &second,
        "--max-strain",
        "0.01",
        "--quiet",
        "--out",
        dir.path().join("b").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bond type 2"), "{}", stderr(&o));
    let bad = scene("bad.toml", "[break_stretch_by_type]\nx = 0.05\n");
    let o = run(&two, &dir.path().join("c"), &["--scene", &bad]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("whole numbers >= 1"), "{}", stderr(&o));
    let o = run(
        &two,
        &dir.path().join("d"),
        &["--scene", &third, "--unbreakable"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A type it has: its bonds break later (here: none of type 2 breaks at all).
    let late = scene("late.toml", "[break_stretch_by_type]\n2 = 0.5\n");
    let (e, f) = (dir.path().join("e"), dir.path().join("f"));
    assert_eq!(
        run_athermal(&two, &e, &["--scene", &late]).status.code(),
        Some(0)
    );
    assert_eq!(run_athermal(&two, &f, &[]).status.code(), Some(0));
    let even_broken = |dir: &Path| {
        let mut r = csv::Reader::from_path(dir.join("broken.csv")).unwrap();
        let k = r
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "bond")
            .unwrap();
        r.records()
            .filter(|row| row.as_ref().unwrap()[k].parse::<u64>().unwrap() % 2 == 0)
            .count()
    };
    assert!(even_broken(&f) > 0, "type-2 bonds break at lambda 0.03");
    assert_eq!(even_broken(&e), 0, "and not at 0.5");
}

#[test]
fn initial_rest_lengths_put_a_scaled_network_at_rest_and_a_deck_of_too_many_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // Scaled by 1.5, every bond starts beyond rupture at r0 = 1; at its own length it is at rest.
    let file = data_file(dir.path(), "scaled.data", scaled(1.5));
    let out = dir.path().join("rest");
    let o = run_athermal(&file, &out, &["--rest-length", "initial"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    assert_eq!(trace_column(&out, "stress")[0], 0.0);
    assert_eq!(
        read_json(&out.join("summary.json"))["scene"]["rest_length"],
        "initial"
    );
    // A disordered network: each bond its own length, so its own LAMMPS bond type; beyond the
    // deck's limit the deck is refused by name and the native run goes on.
    let net = {
        let mut net = Network::triangular(16, 1.0, 1).unwrap();
        for k in 0..net.n_nodes() {
            net.x[k] += 0.01 * (k as f64 * 0.37).sin();
            net.y[k] += 0.01 * (k as f64 * 0.53).cos();
        }
        net
    };
    let disordered = dir.path().join("disordered.data");
    std::fs::write(&disordered, write_data(&net, "disordered")).unwrap();
    let deck = dir.path().join("deck");
    let o = springnet(&[
        "deck",
        "--network",
        disordered.to_str().unwrap(),
        "--rest-length",
        "initial",
        "--out",
        deck.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("runs natively only") && stderr(&o).contains("--rest-length initial"),
        "{}",
        stderr(&o)
    );
    assert!(!deck.join("in.springnet").exists(), "no deck is written");
    let o = run_athermal(
        &disordered,
        &dir.path().join("native"),
        &["--rest-length", "initial"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn bonds_that_start_beyond_their_rupture_length_are_named_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = data_file(dir.path(), "scaled.data", scaled(1.5));
    let o = run(&file, &dir.path().join("out"), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: ")
            && err.contains("192 of 192 bonds start longer than their rupture length r0 + lambda")
            && err.contains("the first: bond 1, atoms 1-2, length 1.5000 against 1.03"),
        "{err}"
    );
    // The lattice as generated: no warning.
    let file = data_file(dir.path(), "plain.data", |t| t);
    let o = run(&file, &dir.path().join("plain"), &[]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn a_network_in_a_box_larger_than_itself_is_refused_as_geometry_naming_the_bond() {
    let dir = tempfile::tempdir().unwrap();
    // The 8 x 8 lattice in a box 1.6 times as wide: its wrap bonds span an empty strip.
    let file = data_file(dir.path(), "sheet.data", |t| {
        t.replace("0.0 8.0 xlo xhi", "0.0 12.8 xlo xhi")
    });
    let o = run(&file, &dir.path().join("out"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("sheet.data:")
            && err.contains("spans an empty strip x in (7.5, 12.8) of a box 12.8 long")
            && !err.contains("--dt"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists(), "nothing is written");
}

#[test]
fn a_network_file_run_records_the_file_it_ran_and_writes_its_network() {
    let dir = tempfile::tempdir().unwrap();
    let file = data_file(dir.path(), "tri8.data", |t| t);
    let out = dir.path().join("mine");
    let o = run(&file, &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = read_json(&out.join("summary.json"));
    let note = &summary["network"];
    let sha: String = Sha256::digest(std::fs::read(&file).unwrap())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(note["source"], "file");
    assert_eq!(note["path"], file.display().to_string());
    assert_eq!(note["sha256"], sha);
    assert_eq!(
        (note["n_nodes"].as_u64(), note["n_bonds"].as_u64()),
        (Some(64), Some(192))
    );
    assert_eq!(note["box_bounds"][0][1].as_f64(), Some(8.0));
    assert_eq!(note["bond_types"][0]["k"].as_f64(), Some(500.0));
    // network.data is the network that ran, and names its source.
    let written = std::fs::read_to_string(out.join("network.data")).unwrap();
    assert!(
        written.starts_with("springnet network: read from "),
        "{written}"
    );
    let back = parse_data(written.as_bytes(), "network.data")
        .unwrap()
        .network;
    let given = parse_data(&std::fs::read(&file).unwrap(), "tri8.data")
        .unwrap()
        .network;
    assert_eq!(
        (back.x, back.y, back.bonds),
        (given.x, given.y, given.bonds)
    );
    // A generated run has no note, and writes network.data only when asked.
    let generated_run = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "run",
            "--size",
            "8",
            "--tstar",
            "1e-5",
            "--max-strain",
            "0.01",
        ];
        args.extend(extra);
        args.extend(["--quiet", "--out", out.to_str().unwrap()]);
        springnet(&args)
    };
    let generated = dir.path().join("generated");
    let o = generated_run(&generated, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(read_json(&generated.join("summary.json"))
        .get("network")
        .is_none());
    assert!(!generated.join("network.data").exists());
    let asked = dir.path().join("asked");
    let o = generated_run(&asked, &["--write-network"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(asked.join("network.data")).unwrap();
    assert!(
        text.starts_with("springnet network: L = 8, p = 0.65, seed 1"),
        "{text}"
    );
}

#[test]
fn the_deck_of_a_network_file_names_the_file_not_a_generated_lattice() {
    let dir = tempfile::tempdir().unwrap();
    let file = data_file(dir.path(), "tri8.data", |t| t);
    let deck = dir.path().join("deck");
    let o = springnet(&[
        "deck",
        "--network",
        file.to_str().unwrap(),
        "--out",
        deck.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    assert!(input.contains("64 nodes, 192 bonds (read from "), "{input}");
    assert!(!input.contains("L = 128"), "{input}");
    let data = std::fs::read_to_string(deck.join("network.data")).unwrap();
    assert!(!data.lines().next().unwrap().contains("L = "), "{data}");
    // The generated lattice's deck written over it names no file.
    let o = springnet(&[
        "deck",
        "--size",
        "8",
        "--out",
        deck.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    assert!(input.contains("(L = 8, p = 0.65, seed 1)"), "{input}");
    assert!(!deck.join("network.json").exists());
}

#[test]
fn plot_run_draws_the_network_that_ran() {
    let dir = tempfile::tempdir().unwrap();
    let file = data_file(dir.path(), "tri8.data", |t| t);
    let out = dir.path().join("mine");
    // The scene says L = 128; the file has 64 nodes and 192 bonds.
    let o = run(&file, &out, &["--size", "128"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let pictures = dir.path().join("pictures");
    let o = springnet(&[
        "plot",
        "--run",
        out.to_str().unwrap(),
        "--out",
        pictures.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(pictures.join("network_broken.svg")).unwrap();
    let drawn = svg.matches("<polyline").count();
    // One polyline per bond (a bond across the boundary is drawn once), a few for the frame:
    // 192 bonds, against the 3 x 128^2 x 0.65 of the generated lattice.
    assert!((192..=220).contains(&drawn), "{drawn} polylines");
}

/// The text with atoms of even id given type 2 and bonds of even id type 2, and the header's
/// counts raised to 2.
fn two_types(text: String) -> String {
    let mut section = "";
    text.lines()
        .map(|line| {
            let w: Vec<&str> = line.split_whitespace().collect();
            if line.starts_with("Atoms") || line.starts_with("Bonds") || line.starts_with("Masses")
            {
                section = w[0];
            }
            let even = |id: &str| id.parse::<u64>().is_ok_and(|v| v % 2 == 0);
            match (section, w.len()) {
                _ if line == "1 atom types" => "2 atom types".to_string(),
                _ if line == "1 bond types" => "2 bond types".to_string(),
                ("Masses", 2) => format!("{line}\n2 1.0"),
                ("Atoms", 6) if even(w[0]) => {
                    format!("{} {} 2 {} {} {}", w[0], w[1], w[3], w[4], w[5])
                }
                ("Bonds", 4) if even(w[0]) => format!("{} 2 {} {}", w[0], w[2], w[3]),
                _ => line.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

#[test]
fn several_atom_and_bond_types_of_the_same_physics_run_as_one() {
    let dir = tempfile::tempdir().unwrap();
    let one = data_file(dir.path(), "one.data", |t| t);
    let two = data_file(dir.path(), "two.data", |t| {
        with_coeffs("Bond Coeffs # harmonic\n\n1 500.0 1.0\n2 500.0 1.0")(two_types(t))
    });
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    assert_eq!(run(&one, &a, &[]).status.code(), Some(0));
    let o = run(&two, &b, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(a.join("trace.csv")).unwrap(),
        std::fs::read(b.join("trace.csv")).unwrap()
    );
    let note = &read_json(&b.join("summary.json"))["network"];
    assert_eq!(note["atom_types"], 2);
    assert_eq!(note["bond_types"].as_array().unwrap().len(), 2);
    // A second type with another spring runs as a second type (its deck: two bond_coeff lines,
    // a fix bond/break each); a missing Bond Coeffs line is refused.
    let other = data_file(dir.path(), "other.data", |t| {
        with_coeffs("Bond Coeffs # harmonic\n\n1 500.0 1.0\n2 250.0 1.0")(two_types(t))
    });
    let o = run(&other, &dir.path().join("other"), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_ne!(
        std::fs::read(a.join("trace.csv")).unwrap(),
        std::fs::read(dir.path().join("other").join("trace.csv")).unwrap()
    );
    let deck = dir.path().join("other_deck");
    let o = springnet(&[
        "deck",
        "--network",
        other.to_str().unwrap(),
        "--out",
        deck.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    assert!(
        input.contains("bond_coeff      2 250.0 1.0")
            && input.contains("fix             5_2 all bond/break 100 2 1.03"),
        "{input}"
    );
    let missing = data_file(dir.path(), "missing.data", |t| {
        with_coeffs("Bond Coeffs # harmonic\n\n1 500.0 1.0")(two_types(t))
    });
    let o = run(&missing, &dir.path().join("missing"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no line for bond type 2"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_modulus_protocol_refuses_a_network_of_other_springs_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let soft = data_file(
        dir.path(),
        "soft.data",
        with_coeffs("Bond Coeffs # harmonic\n\n1 250 1.0"),
    );
    let out = dir.path().join("modulus");
    let o = springnet(&[
        "modulus",
        "--network",
        soft.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("K = 250")
            && stderr(&o).contains("modulus protocol runs the scene's spring"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn a_decks_data_file_and_scene_run_the_physics_of_the_network_it_was_written_from() {
    use springnet::lammps::data::NetworkOrigin;
    use springnet::network::Harmonic;
    use springnet::protocol::bond_types::BondTypes;
    // Three file types (two of one physics), a rupture stretch for the third, rest lengths from
    // a jiggled geometry: the deck renumbers the types, and its network.data and scene.json
    // must give every bond the same spring and rupture length, to the bit.
    let mut net = Network::triangular(8, 0.9, 2).unwrap();
    for k in 0..net.n_nodes() {
        net.y[k] += 0.01 * (k as f64 * 0.71).sin();
    }
    for (b, bond) in net.bonds.iter_mut().enumerate() {
        bond.kind = (b % 3) as u32;
    }
    net.coeffs = vec![
        Harmonic { k: 500.0, r0: 1.0 },
        Harmonic { k: 500.0, r0: 1.0 },
        Harmonic { k: 250.0, r0: 1.1 },
    ];
    for initial in [false, true] {
        let mut text = "size = 8\n[break_stretch_by_type]\n3 = 0.05\n".to_string();
        if initial {
            text = format!("rest_length = \"initial\"\n{text}");
        }
        let mut cfg = springnet::scene::Scene::from_toml(&text, "s.toml")
            .unwrap()
            .validate()
            .unwrap();
        cfg.mass = 1.5;
        let deck = springnet::lammps::deck::render(&cfg, &net, &NetworkOrigin::Lattice).unwrap();
        assert!(deck.data.contains("Bond Coeffs # harmonic"));
        assert!(deck.data.contains("Masses\n\n1 1.5\n"));
        let back = parse_data(deck.data.as_bytes(), "deck").unwrap();
        let (a, b) = (
            BondTypes::of(&cfg, &net).unwrap(),
            BondTypes::of(&deck.scene, &back.network).unwrap(),
        );
        let of = |types: &BondTypes, network: &Network| {
            let mut v: Vec<_> = network
                .bonds
                .iter()
                .zip(&types.kind)
                .map(|(bond, &k)| {
                    let t = &types.types[k as usize];
                    (
                        bond.id,
                        t.spring.k.to_bits(),
                        t.spring.rest_length.to_bits(),
                        t.break_length.map(f64::to_bits),
                    )
                })
                .collect();
            v.sort();
            v
        };
        assert_eq!(of(&a, &net), of(&b, &back.network), "initial = {initial}");
        assert_eq!(a.types.len(), b.types.len(), "initial = {initial}");
        assert!(initial || a.types.len() == 2, "types 1 and 2 share one");
    }
}
