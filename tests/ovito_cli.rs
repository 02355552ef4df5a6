//! OVITO reads what a run writes for it, for real: `springnet run --dump N --dump-bonds
//! --write-network` gives network.data (the topology), dump.lammpstrj (positions with image
//! flags) and dump.bonds.lammpstrj (the intact bonds of each frame with their extension), and
//! OVITO's Python module (`make python` installs it in .venv/) loads the three and holds, at the
//! last frame, the run's bonds less the broken ones.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use support::{read_json, springnet, stderr};

fn python() -> PathBuf {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    assert!(
        python.exists(),
        "{} is missing: run `make python` (make test does)",
        python.display()
    );
    python
}

/// The last frame's lines of a dump, after its ITEM: ATOMS header.
fn last_frame_atoms(dump: &str) -> Vec<&str> {
    let start = dump.rfind("ITEM: ATOMS").unwrap();
    dump[start..].lines().skip(1).collect()
}

#[test]
fn ovito_loads_the_network_the_trajectory_and_the_bonds_of_each_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = springnet(&[
        "run",
        "--size",
        "16",
        "--tstar",
        "1e-4",
        "--erate",
        "0.01",
        "--max-strain",
        "0.2",
        "--equilibrate",
        "2",
        "--dump",
        "1000",
        "--dump-bonds",
        "--write-network",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ovito/read_run.py");
    let o = Command::new(python())
        .arg(&script)
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let seen: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let dump = std::fs::read_to_string(out.join("dump.lammpstrj")).unwrap();
    let frames = dump.matches("ITEM: TIMESTEP").count() as u64;
    assert_eq!(seen["frames"].as_u64(), Some(frames), "{seen}");
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(seen["particles"], summary["n_nodes"], "{seen}");
    // The bonds at the last frame: the run's bonds less those broken by that step.
    let step = seen["timestep"].as_u64().unwrap();
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let broken: u64 = trace
        .lines()
        .skip(1)
        .find(|l| l.split(',').next() == Some(&step.to_string()))
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .unwrap();
    assert!(broken > 0, "the run breaks bonds by its last frame");
    assert_eq!(
        seen["bonds"].as_u64(),
        Some(summary["n_bonds"].as_u64().unwrap() - broken),
        "{seen}"
    );
    let properties = seen["bond_properties"].as_array().unwrap();
    for name in ["Length", "Extension"] {
        assert!(properties.iter().any(|p| p == name), "{seen}");
    }
    // The image flags OVITO read are those of the dump, and some nodes crossed the box.
    let crossed = last_frame_atoms(&dump)
        .iter()
        .filter(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            w[5] != "0" || w[6] != "0"
        })
        .count() as u64;
    assert!(crossed > 0);
    assert_eq!(
        seen["nodes_with_image_flags"].as_u64(),
        Some(crossed),
        "{seen}"
    );
    // Run again from the start without dumps: no dump of the earlier run is left to be read as
    // this one's.
    let o = springnet(&[
        "run",
        "--size",
        "16",
        "--max-strain",
        "0.05",
        "--overwrite",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for file in [
        "dump.lammpstrj",
        "dump.equilibrate.lammpstrj",
        "dump.bonds.lammpstrj",
    ] {
        assert!(!out.join(file).exists(), "{file} survived --overwrite");
    }
}

#[test]
fn ovito_loads_a_network_file_with_bond_coeffs_and_each_bonds_extension_is_its_types() {
    let tmp = tempfile::tempdir().unwrap();
    let file = support::two_type_network_file(tmp.path(), 16, 0.7, 5);
    let net = springnet::lammps::data::read_data_file(&file)
        .unwrap()
        .network;
    let kinds: Vec<u32> = net.bonds.iter().map(|b| b.kind).collect();
    let coeffs = net.coeffs.clone();
    let out = tmp.path().join("run");
    let o = springnet(&[
        "run",
        "--network",
        file.to_str().unwrap(),
        "--tstar",
        "1e-4",
        "--erate",
        "0.01",
        "--max-strain",
        "0.2",
        "--equilibrate",
        "0",
        "--dump",
        "1000",
        "--dump-bonds",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The run folder's network.data keeps the file's Bond Coeffs section; OVITO reads it.
    let data = std::fs::read_to_string(out.join("network.data")).unwrap();
    assert!(data.contains("Bond Coeffs # harmonic"), "{data}");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ovito/read_run.py");
    let o = Command::new(python())
        .arg(&script)
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let seen: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        seen["particles"].as_u64(),
        Some(net.n_nodes() as u64),
        "{seen}"
    );
    // Each bond's extension is measured from its own type's rupture length r0 + lambda.
    let kind_of: std::collections::HashMap<(u64, u64), u32> = net
        .bonds
        .iter()
        .zip(&kinds)
        .map(|(b, &k)| ((net.tags[b.i as usize], net.tags[b.j as usize]), k))
        .collect();
    let bonds = std::fs::read_to_string(out.join("dump.bonds.lammpstrj")).unwrap();
    let last = &bonds[bonds.rfind("ITEM: ENTRIES").unwrap()..];
    let mut seen_kinds = [0usize; 2];
    for line in last.lines().skip(1) {
        let w: Vec<&str> = line.split_whitespace().collect();
        let (a, b): (u64, u64) = (w[0].parse().unwrap(), w[1].parse().unwrap());
        let (length, extension): (f64, f64) = (w[2].parse().unwrap(), w[3].parse().unwrap());
        let kind = kind_of[&(a, b)] as usize;
        seen_kinds[kind] += 1;
        let rupture = coeffs[kind].r0 + 0.03;
        assert!((length - rupture - extension).abs() < 1e-12, "{line}");
    }
    assert!(seen_kinds.iter().all(|&n| n > 0), "{seen_kinds:?}");
}
