//! SIGTERM to the real binary during the commands that hold many runs, `sweep`, `crosscheck` and
//! `modulus` (native and `--engine lammps`): the runs under way stop (LAMMPS and its ranks with
//! them: no process is left), their status.json says interrupted, the command exits 143, and
//! running it again completes it with the same tables as an uninterrupted run, without redoing
//! the finished runs. (tests/resume_cli.rs stops and resumes a single `springnet run`.)

mod support;

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};
use support::{command, processes};

/// Run folders (`DIR/**/status.json`) whose status contains `what`.
fn statuses(dir: &Path, what: &str) -> usize {
    let mut count = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == "status.json")
                && std::fs::read_to_string(&p).unwrap().contains(what)
            {
                count += 1;
            }
        }
    }
    count
}

/// SIGTERM to `child` once `ready` holds; returns its exit code.
fn terminate_when(mut child: Child, ready: impl Fn() -> bool) -> Option<i32> {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !ready() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the command ended before it could be stopped"
        );
        assert!(Instant::now() < deadline, "the command never got going");
        std::thread::sleep(Duration::from_millis(10));
    }
    support::signal(&child, libc::SIGTERM);
    child.wait().unwrap().code()
}

/// results.csv without its wall-time column, and summary.csv.
fn tables(dir: &Path) -> (Vec<String>, String) {
    (
        support::results_without_wall_time(&dir.join("results.csv")),
        std::fs::read_to_string(dir.join("summary.csv")).unwrap(),
    )
}

fn sweep_stopped_and_rerun(engine: &str, size: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let grid = [
        "sweep",
        "--engine",
        engine,
        "--size",
        size,
        "--erate",
        "0.01",
        "--max-strain",
        "0.4",
        "--full-strain",
        "--equilibrate",
        "0",
        "--seeds",
        "4",
        "--jobs",
        "2",
        "--quiet",
        "--out",
    ];
    let reference = tmp.path().join("reference");
    let o = command().args(grid).arg(&reference).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let dir = tmp.path().join("stopped");
    let child = command()
        .args(grid)
        .arg(&dir)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = || {
        dir.exists()
            && statuses(&dir, "running") > 0
            && (engine == "native" || processes::under(&dir).iter().any(|p| p.contains("lmp")))
    };
    assert_eq!(
        terminate_when(child, started),
        Some(143),
        "{engine}: exit code after SIGTERM"
    );
    let left = processes::left_after(&dir, Duration::from_secs(5));
    assert!(left.is_empty(), "{engine}: left running: {:?}", left);
    assert!(
        statuses(&dir, "interrupted") > 0,
        "{engine}: no run says interrupted"
    );
    assert_eq!(
        statuses(&dir, "running"),
        0,
        "{engine}: a run still says running"
    );

    let o = command().args(grid).arg(&dir).output().unwrap();
    assert!(
        o.status.success(),
        "{engine}: rerun: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(statuses(&dir.join("runs"), "finished"), 4);
    assert_eq!(
        tables(&dir),
        tables(&reference),
        "{engine}: the resumed sweep's tables"
    );
}

#[test]
fn sigterm_stops_a_native_sweep_and_a_rerun_gives_the_same_tables() {
    sweep_stopped_and_rerun("native", "64");
}

#[test]
fn sigterm_stops_a_lammps_sweep_with_its_lammps_runs_and_a_rerun_gives_the_same_tables() {
    assert!(
        springnet::lammps::runner::which("lmp").is_some(),
        "lmp is not installed: run `make lammps`"
    );
    sweep_stopped_and_rerun("lammps", "16");
}

#[test]
fn sigterm_stops_a_crosscheck_with_its_lammps_runs_and_a_rerun_keeps_the_finished_ones() {
    assert!(
        springnet::lammps::runner::which("lmp").is_some(),
        "lmp is not installed: run `make lammps`"
    );
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("cc");
    let args = [
        "crosscheck",
        "--size",
        "16",
        "--erate",
        "0.01",
        "--max-strain",
        "0.4",
        "--full-strain",
        "--equilibrate",
        "0",
        "--seeds",
        "3",
        "--jobs",
        "2",
        "--quiet",
        "--out",
    ];
    let child = command()
        .args(args)
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Stopped once a LAMMPS run is under way and at least one run has finished.
    let ready = || {
        dir.exists()
            && statuses(&dir, "finished") > 0
            && processes::under(&dir).iter().any(|p| p.contains("lmp"))
    };
    assert_eq!(terminate_when(child, ready), Some(143));
    let left = processes::left_after(&dir, Duration::from_secs(5));
    assert!(left.is_empty(), "left running: {:?}", left);
    assert!(statuses(&dir, "interrupted") > 0, "no run says interrupted");
    assert!(
        !dir.join("report.md").exists(),
        "no comparison of an incomplete set"
    );
    // The runs that finished are kept as they are: their summaries are not written again.
    let finished: Vec<(std::path::PathBuf, String)> = ["native", "lammps"]
        .iter()
        .flat_map(|set| std::fs::read_dir(dir.join(set)).unwrap().flatten())
        .filter(|e| {
            std::fs::read_to_string(e.path().join("status.json"))
                .is_ok_and(|s| s.contains("finished"))
        })
        .map(|e| {
            (
                e.path(),
                std::fs::read_to_string(e.path().join("summary.json")).unwrap(),
            )
        })
        .collect();
    let o = command().args(args).arg(&dir).output().unwrap();
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "rerun: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(dir.join("report.md").exists());
    assert_eq!(statuses(&dir, "finished"), 6);
    for (run, summary) in finished {
        assert_eq!(
            std::fs::read_to_string(run.join("summary.json")).unwrap(),
            summary,
            "{} was run again",
            run.display()
        );
    }
}

#[test]
fn sigterm_stops_modulus_in_lammps_with_its_lammps_runs_and_a_rerun_gives_the_same_moduli() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = [
        "modulus",
        "--engine",
        "lammps",
        "--size",
        "16",
        "--p",
        "0.9",
        "--tstar",
        "1e-4",
        "--seeds",
        "2",
        "--jobs",
        "2",
        "--equilibrate",
        "1",
        "--average",
        "20",
        "--quiet",
        "--out",
    ];
    let reference = tmp.path().join("reference");
    let o = command().args(scene).arg(&reference).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = tmp.path().join("stopped");
    let child = command()
        .args(scene)
        .arg(&dir)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = || {
        dir.exists()
            && processes::under(&dir)
                .iter()
                .filter(|p| p.contains("lmp"))
                .count()
                == 2
    };
    assert_eq!(
        terminate_when(child, started),
        Some(143),
        "exit code after SIGTERM"
    );
    let left = processes::left_after(&dir, Duration::from_secs(5));
    assert!(left.is_empty(), "left running: {:?}", left);
    assert!(
        !dir.join("modulus.json").exists(),
        "no report from a stopped run"
    );
    let o = command().args(scene).arg(&dir).output().unwrap();
    assert!(
        o.status.success(),
        "rerun: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let runs = |d: &Path| support::read_json(&d.join("modulus.json"))["runs"].clone();
    assert_eq!(runs(&dir), runs(&reference), "the rerun's moduli");
}

#[test]
fn a_native_modulus_run_killed_part_way_keeps_its_finished_networks_and_the_rerun_reuses_them() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = [
        "modulus",
        "--size",
        "16",
        "--p",
        "0.9",
        "--tstar",
        "1e-4",
        "--seeds",
        "3",
        "--jobs",
        "1",
        "--equilibrate",
        "1",
        "--average",
        "100",
        "--quiet",
        "--reuse",
        "--out",
    ];
    let reference = tmp.path().join("reference");
    let o = command().args(scene).arg(&reference).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = tmp.path().join("stopped");
    // The networks written in full (a kill may leave a seed_NNNN.json.tmp behind).
    let kept = |d: &Path| -> Vec<(std::path::PathBuf, String)> {
        let mut v: Vec<_> = std::fs::read_dir(d.join("native"))
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
            .map(|e| (e.path(), std::fs::read_to_string(e.path()).unwrap()))
            .collect();
        v.sort();
        v
    };
    let child = command()
        .args(scene)
        .arg(&dir)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let code = terminate_when(child, || !kept(&dir).is_empty());
    // The native networks stop at their next step: exit 143, the folder says interrupted and
    // how to continue.
    assert_eq!(
        code,
        Some(143),
        "SIGTERM stops a native modulus run cleanly"
    );
    let status = std::fs::read_to_string(dir.join("status.json")).unwrap();
    assert!(
        status.contains("interrupted") && status.contains("--reuse"),
        "{status}"
    );
    assert!(
        !dir.join("modulus.json").exists(),
        "no report from a stopped run"
    );
    let finished = kept(&dir);
    assert!(
        (1..3).contains(&finished.len()),
        "{} networks kept",
        finished.len()
    );
    let o = command().args(scene).arg(&dir).output().unwrap();
    assert!(
        o.status.success(),
        "rerun: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    for (path, text) in &finished {
        assert_eq!(
            &std::fs::read_to_string(path).unwrap(),
            text,
            "{} was measured again",
            path.display()
        );
    }
    assert_eq!(kept(&dir).len(), 3);
    let runs = |d: &Path| support::read_json(&d.join("modulus.json"))["runs"].clone();
    assert_eq!(runs(&dir), runs(&reference), "the rerun's moduli");
}
