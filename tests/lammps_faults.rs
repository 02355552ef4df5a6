//! LAMMPS faults through the real binary give clear errors and exit code 2: `lmp` missing, LAMMPS
//! stopping with an ERROR line, dying without one, truncated output, an unreadable bond dump, an
//! integrator LAMMPS lacks. Fake `lmp` scripts stand in for the real one; the SIGTERM test (LAMMPS
//! stopped with the command, status interrupted, a rerun completes) needs the real `lmp`.

mod support;

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use support::processes;

fn lammps_with(lmp: &str, out: &Path) -> (Option<i32>, String) {
    let o = support::command()
        .args([
            "lammps",
            "--size",
            "8",
            "--erate",
            "0.01",
            "--max-strain",
            "0.01",
            "--equilibrate",
            "0",
            "--quiet",
            "--lmp",
            lmp,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    (o.status.code(), support::stderr(&o))
}

fn fake(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path.display().to_string()
}

#[test]
fn a_missing_lmp_says_how_to_install_it() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, err) = lammps_with("/nonexistent/lmp", &tmp.path().join("run"));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("not found") && err.contains("apt-get install lammps"),
        "{err}"
    );
}

#[test]
fn an_error_line_is_shown_with_the_log() {
    let tmp = tempfile::tempdir().unwrap();
    let lmp = fake(tmp.path(), "lmp-error", "echo 'LAMMPS (fake)'; echo 'ERROR: Bond atoms missing at step 7 (src/ntopo.cpp:64)'; exit 1");
    let out = tmp.path().join("run");
    let (code, err) = lammps_with(&lmp, &out);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("ERROR: Bond atoms missing at step 7") && err.contains("log.lammps"),
        "{err}"
    );
    assert!(std::fs::read_to_string(out.join("status.json"))
        .unwrap()
        .contains("failed"));
    assert!(!out.join("summary.json").exists());
}

#[test]
fn a_killed_lammps_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let lmp = fake(tmp.path(), "lmp-killed", "echo 'LAMMPS (fake)'; kill -9 $$");
    let (code, err) = lammps_with(&lmp, &tmp.path().join("run"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("killed or crashed"), "{err}");
}

#[test]
fn truncated_output_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    // Exits cleanly but its trace stops after two rows.
    let lmp = fake(tmp.path(), "lmp-short", "printf '# Fix print output\\n0 0 13.85 0 0 0\\n100 -1 13.87 0.1 0 -1\\n' > trace.txt; exit 0");
    let (code, err) = lammps_with(&lmp, &tmp.path().join("run"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("truncated"), "{err}");
}

#[test]
fn integrators_lammps_lacks_are_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = support::command()
        .args(["deck", "--size", "8", "--integrator", "baoab", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--integrator baoab"), "{err}");
    assert!(!out.exists());
}

#[test]
fn an_unreadable_bond_dump_is_an_error_not_a_run_without_breaks() {
    let tmp = tempfile::tempdir().unwrap();
    // Its bond dump (the path after `-var bondfile`) stops inside the first frame.
    let lmp = fake(tmp.path(), "lmp-bonds", "printf 'ITEM: TIMESTEP\\n0\\nITEM: NUMBER OF ENTRIES\\n3\\nITEM: ENTRIES c_bl[1] c_bl[2]\\n1 2\\n' > \"$7\"; exit 0");
    let out = tmp.path().join("run");
    let (code, err) = lammps_with(&lmp, &out);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("broken-bond dump cannot be read") && err.contains("1 of its 3 entries"),
        "{err}"
    );
    assert!(!out.join("summary.json").exists());
}

#[test]
fn sigterm_stops_lammps_too_records_interrupted_and_a_rerun_completes() {
    assert!(
        springnet::lammps::runner::which("lmp").is_some(),
        "lmp is not installed: run `make lammps`"
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    // A real LAMMPS run of several seconds (L = 32, 50000 steps).
    let args = [
        "lammps",
        "--size",
        "32",
        "--erate",
        "0.01",
        "--max-strain",
        "0.5",
        "--equilibrate",
        "0",
        "--full-strain",
        "--quiet",
        "--out",
    ];
    let mut child = support::command().args(args).arg(&out).spawn().unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while !(out.exists() && processes::under(&out).iter().any(|p| p.contains("lmp"))) {
        assert!(std::time::Instant::now() < deadline, "LAMMPS did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    support::signal(&child, libc::SIGTERM);
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "exit code after SIGTERM");
    let left = processes::left_after(&out, std::time::Duration::from_secs(5));
    assert!(left.is_empty(), "left running: {left:?}");
    let recorded = std::fs::read_to_string(out.join("status.json")).unwrap();
    assert!(recorded.contains("interrupted"), "{recorded}");
    assert!(!out.join("summary.json").exists());
    let o = support::command().args(args).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read_to_string(out.join("status.json"))
        .unwrap()
        .contains("finished"));
}
