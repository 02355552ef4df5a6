//! `springnet import`: a deck that `springnet deck` wrote, run by hand with `lmp -in
//! in.springnet` (as a researcher runs it), read back into the files `springnet lammps` writes
//! for the same scene, byte for byte; a run that did not finish or lost its files is refused
//! by name. Needs `lmp` (`make test` installs Debian's lammps package).

mod support;

use std::path::Path;
use std::process::Command;
use support::{springnet, stderr};

const SCENE: [&str; 10] = [
    "--size",
    "16",
    "--tstar",
    "1e-4",
    "--erate",
    "0.01",
    "--max-strain",
    "0.2",
    "--equilibrate",
    "1",
];

/// `springnet deck` into `dir`, then `lmp -in in.springnet` there, as by hand.
fn deck_run_by_hand(dir: &Path) {
    deck_run_by_hand_with(dir, &[]);
}

/// [`deck_run_by_hand`] with more flags for `springnet deck`.
fn deck_run_by_hand_with(dir: &Path, extra: &[&str]) {
    let lmp = springnet::lammps::runner::which("lmp").expect("lmp is installed (make lammps)");
    let mut args = vec!["deck"];
    args.extend(SCENE);
    args.extend(extra);
    args.extend(["--quiet", "--out", dir.to_str().unwrap()]);
    let o = springnet(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = Command::new(lmp)
        .args(["-in", "in.springnet"])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
}

/// summary.json without the wall times and without the executable `springnet lammps` records
/// (a hand run's is not known).
fn summary_without_timing(dir: &Path) -> serde_json::Value {
    let mut v = support::read_json(&dir.join("summary.json"));
    for key in [
        "wall_seconds",
        "ns_per_atom_step",
        "lammps_executable",
        "lammps_ranks",
    ] {
        v.as_object_mut().unwrap().remove(key);
    }
    v
}

/// The imported hand run in `hand` and `springnet lammps`'s run in `auto` hold the same
/// trace.csv and broken.csv, byte for byte, and the same summary.json but for timing.
fn assert_same_run_files(hand: &Path, auto: &Path) {
    for file in ["trace.csv", "broken.csv"] {
        assert_eq!(
            std::fs::read(hand.join(file)).unwrap(),
            std::fs::read(auto.join(file)).unwrap(),
            "{file}"
        );
    }
    assert_eq!(summary_without_timing(hand), summary_without_timing(auto));
}

#[test]
fn a_deck_run_by_hand_imports_to_the_files_springnet_lammps_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let hand = tmp.path().join("hand");
    deck_run_by_hand(&hand);
    let o = springnet(&["import", hand.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let auto = tmp.path().join("auto");
    let mut args = vec!["lammps"];
    args.extend(SCENE);
    args.extend(["--quiet", "--out", auto.to_str().unwrap()]);
    let o = springnet(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run_files(&hand, &auto);
    // `springnet lammps` again over its finished run: refused; with --overwrite, run again.
    let o = springnet(&args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds a finished run"),
        "{}",
        stderr(&o)
    );
    let o = springnet(&[args.clone(), vec!["--overwrite"]].concat());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(hand.join("trace.csv")).unwrap(),
        std::fs::read(auto.join("trace.csv")).unwrap()
    );
    assert!(std::fs::read_to_string(hand.join("status.json"))
        .unwrap()
        .contains("finished"));
    // It enters analyze as any run folder.
    let o = springnet(&["analyze", hand.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_hand_run_that_did_not_finish_or_lost_its_files_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let hand = tmp.path().join("hand");
    deck_run_by_hand(&hand);
    let import = || springnet(&["import", hand.to_str().unwrap()]);
    // A broken-bond dump cut in the middle of a frame.
    let dump = std::fs::read_to_string(hand.join("bonds.dump")).unwrap();
    std::fs::write(hand.join("bonds.dump"), &dump[..dump.len() - 7]).unwrap();
    let o = import();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bonds.dump"), "{}", stderr(&o));
    std::fs::write(hand.join("bonds.dump"), &dump).unwrap();
    // A log without its loop time: LAMMPS was stopped before the end.
    let log = std::fs::read_to_string(hand.join("log.lammps")).unwrap();
    let cut: String = log
        .lines()
        .take_while(|l| !l.starts_with("Loop time of"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(hand.join("log.lammps"), cut).unwrap();
    let o = import();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("log.lammps: no \"Loop time of\" line"),
        "{}",
        stderr(&o)
    );
    std::fs::write(hand.join("log.lammps"), &log).unwrap();
    // A dump moved with -var bondfile, named as LAMMPS was told (from the deck's folder).
    std::fs::rename(hand.join("bonds.dump"), hand.join("moved.dump")).unwrap();
    let o = springnet(&[
        "import",
        hand.to_str().unwrap(),
        "--bonds",
        "moved.dump",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::rename(hand.join("moved.dump"), hand.join("bonds.dump")).unwrap();
    std::fs::remove_file(hand.join("summary.json")).unwrap();
    // A deck without its scene (written by another tool).
    std::fs::remove_file(hand.join("scene.json")).unwrap();
    let o = import();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("scene.json"), "{}", stderr(&o));
    assert!(!hand.join("summary.json").exists(), "nothing is written");
}

#[test]
fn a_hand_run_deck_of_a_network_with_its_own_springs_and_mass_imports_as_springnet_lammps() {
    let tmp = tempfile::tempdir().unwrap();
    let file = support::two_type_network_file(tmp.path(), 16, 0.65, 3);
    let f = file.to_str().unwrap();
    let hand = tmp.path().join("hand");
    deck_run_by_hand_with(&hand, &["--network", f]);
    let o = springnet(&["import", hand.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let auto = tmp.path().join("auto");
    let mut args = vec!["lammps"];
    args.extend(SCENE);
    args.extend(["--network", f, "--quiet", "--out", auto.to_str().unwrap()]);
    let o = springnet(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_run_files(&hand, &auto);
    assert_eq!(summary_without_timing(&auto)["network"]["mass"], 2.0);
    // The folder's network.data and scene.json replay the deck's physics for the pictures.
    let o = springnet(&[
        "plot",
        "--run",
        auto.to_str().unwrap(),
        "--out",
        tmp.path().join("figures").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
