//! `springnet run --dump N` through the real binary: LAMMPS dump-format snapshots of native runs,
//! readable back by the library, usable by `springnet analyze`, and the same trajectory as
//! without dumps.

mod support;

use springnet::observe::dump::read_frames;
use support::springnet;

const SMALL: &[&str] = &[
    "run",
    "--size",
    "8",
    "--erate",
    "0.01",
    "--max-strain",
    "0.05",
    "--equilibrate",
    "1",
    "--full-strain",
    "--quiet",
];

#[test]
fn dump_frames_follow_the_lammps_format_and_feed_the_analysis() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = springnet(&[SMALL, &["--dump", "1000", "--out", out.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("dump.lammpstrj")).unwrap();
    let head: Vec<&str> = text.lines().take(10).collect();
    assert_eq!(head[0], "ITEM: TIMESTEP");
    assert_eq!(head[1], "0");
    assert_eq!(head[2], "ITEM: NUMBER OF ATOMS");
    assert_eq!(head[3], "64");
    assert_eq!(head[4], "ITEM: BOX BOUNDS pp pp pp");
    assert_eq!(head[7], "-0.5 0.5");
    assert_eq!(head[8], "ITEM: ATOMS id type x y z ix iy iz");
    assert!(head[9].starts_with("1 1 "));
    let frames = read_frames(&out.join("dump.lammpstrj")).unwrap();
    assert_eq!(
        frames.iter().map(|f| f.step).collect::<Vec<_>>(),
        vec![0, 1000, 2000, 3000, 4000, 5000]
    );
    // The box grows by 1 % of strain per frame.
    let ly0 = frames[0].cell.len[1];
    assert!((frames[5].cell.len[1] / ly0 - 1.05).abs() < 1e-9);
    assert_eq!(
        read_frames(&out.join("dump.equilibrate.lammpstrj"))
            .unwrap()
            .len(),
        1
    );
    let o = springnet(&["analyze", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = support::read_json(&out.join("analysis.json"));
    assert_eq!(a["positions_from"], "dump");
    assert_eq!(a["n_position_samples"], 6);
    // The trajectory is the same with and without dumps.
    let plain = tmp.path().join("plain");
    assert!(
        springnet(&[SMALL, &["--out", plain.to_str().unwrap()]].concat())
            .status
            .success()
    );
    assert_eq!(
        std::fs::read_to_string(plain.join("trace.csv")).unwrap(),
        std::fs::read_to_string(out.join("trace.csv")).unwrap()
    );
}

#[test]
fn dump_interval_off_the_trace_grid_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("bad");
    let o = springnet(&[SMALL, &["--dump", "150", "--out", out.to_str().unwrap()]].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("multiple of --thermo"));
    assert!(!out.exists(), "nothing is written on bad input");
}

#[test]
fn no_equilibration_leaves_no_empty_equilibration_dump() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = springnet(&[
        "run",
        "--size",
        "8",
        "--erate",
        "0.01",
        "--max-strain",
        "0.005",
        "--equilibrate",
        "0",
        "--dump",
        "100",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("dump.lammpstrj").exists());
    assert!(
        !out.join("dump.equilibrate.lammpstrj").exists(),
        "an equilibration dump of a run without equilibration"
    );
}
