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
use support::{read_json, springnet, stderr};

/// The full 8 x 8 lattice as a data file, with `edit` applied to its text.
fn data_file(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let net = Network::triangular(8, 1.0, 1).unwrap();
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

#[test]
fn bond_coeffs_other_than_the_scenes_springs_are_refused_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    // K = 50, r0 = 1: the message gives the --mu that runs these springs.
    let soft = data_file(
        dir.path(),
        "soft.data",
        with_coeffs("Bond Coeffs # harmonic\n\n1 50 1.0"),
    );
    let o = run(&soft, &dir.path().join("soft"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let line = std::fs::read_to_string(&soft)
        .unwrap()
        .lines()
        .position(|l| l == "1 50 1.0")
        .unwrap()
        + 1;
    assert!(
        stderr(&o).contains(&format!("soft.data:{line}: Bond Coeffs 1 50 1: K = 50"))
            && stderr(&o).contains("--mu 100"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("soft").exists(), "nothing is written");
    // With that --mu the same file runs, and its deck carries K = 50.
    let o = run(
        &soft,
        &dir.path().join("soft_mu"),
        &["--mu", "100", "--dt", "0.001"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let deck = dir.path().join("soft_deck");
    let o = springnet(&[
        "deck",
        "--network",
        soft.to_str().unwrap(),
        "--mu",
        "100",
        "--out",
        deck.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    assert!(input.contains("bond_coeff      1 50.0 1.0"), "{input}");
    // A rest length other than 1, another bond style, another count of numbers: refused.
    for (name, section, says) in [
        (
            "long.data",
            "Bond Coeffs\n\n1 500 1.2",
            "rest length r0 = 1.2",
        ),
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
    let plain = data_file(dir.path(), "plain.data", |t| t);
    let (a, b) = (dir.path().join("same"), dir.path().join("plain"));
    assert_eq!(run(&same, &a, &[]).status.code(), Some(0));
    assert_eq!(run(&plain, &b, &[]).status.code(), Some(0));
    assert_eq!(
        std::fs::read(a.join("trace.csv")).unwrap(),
        std::fs::read(b.join("trace.csv")).unwrap()
    );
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
            && err.contains(
                "192 of 192 bonds start longer than their rupture length l0 + lambda = 1.03"
            )
            && err.contains("the first: bond 1, atoms 1-2, length 1.5000"),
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
    // A second type with another spring is refused on its own line; a missing one too.
    let other = data_file(dir.path(), "other.data", |t| {
        with_coeffs("Bond Coeffs # harmonic\n\n1 500.0 1.0\n2 250.0 1.0")(two_types(t))
    });
    let o = run(&other, &dir.path().join("other"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("Bond Coeffs 2 250 1: K = 250"),
        "{}",
        stderr(&o)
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
