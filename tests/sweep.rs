//! `springnet sweep` through the real binary: resuming after a kill without redoing finished
//! runs, the Slurm array script's tasks run locally (no Slurm), and the LAMMPS engine (needs
//! `lmp`).

mod support;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};
use support::command;

const GRID: &[&str] = &[
    "sweep",
    "--size",
    "16",
    "--erate",
    "0.01",
    "--max-strain",
    "0.3",
    "--full-strain",
    "--equilibrate",
    "1",
    "--p-values",
    "0.7,0.8",
    "--tstars",
    "1e-6,1e-5",
    "--seeds",
    "2",
];

fn finished(dir: &Path) -> Vec<(String, SystemTime)> {
    let Ok(entries) = std::fs::read_dir(dir.join("runs")) else {
        return Vec::new();
    };
    let mut out: Vec<(String, SystemTime)> = entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            std::fs::read_to_string(e.path().join("status.json"))
                .is_ok_and(|s| s.contains("finished"))
        })
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::metadata(e.path().join("summary.json"))
                    .unwrap()
                    .modified()
                    .unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

fn data_lines(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

#[test]
fn sweep_resumes_after_a_kill_without_redoing_finished_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let mut child = command()
        .args(GRID)
        .args(["--jobs", "1", "--quiet", "--out", dir.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while finished(&dir).is_empty() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = finished(&dir);
    assert!(
        !before.is_empty() && before.len() < 8,
        "killed after {} of 8 runs",
        before.len()
    );

    let o = command()
        .args(GRID)
        .args(["--jobs", "2", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains(&format!("{} of 8 runs already finished", before.len())),
        "{stderr}"
    );
    let after = finished(&dir);
    assert_eq!(after.len(), 8);
    for (name, time) in &before {
        let again = after.iter().find(|(n, _)| n == name).expect("kept");
        assert_eq!(&again.1, time, "{name} was redone");
    }
    assert_eq!(data_lines(&dir.join("results.csv")), 8);
    assert_eq!(
        data_lines(&dir.join("summary.csv")),
        4,
        "one row per grid point"
    );
    let summary = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    assert!(
        summary
            .lines()
            .skip(1)
            .all(|l| l.split(',').nth(4) == Some("2")),
        "two seeds per point:\n{summary}"
    );
}

#[test]
fn slurm_array_tasks_run_locally_and_are_idempotent() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("array");
    let small = [
        "sweep",
        "--size",
        "8",
        "--erate",
        "0.01",
        "--max-strain",
        "0.1",
        "--equilibrate",
        "0.5",
        "--tstars",
        "0,1e-5",
        "--seeds",
        "2",
    ];
    let o = command()
        .args(small)
        .args(["--emit", "slurm", "--quiet", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let script = dir.join("sweep.slurm");
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=0-3"), "{text}");
    assert!(
        !dir.join("runs").read_dir().unwrap().any(|_| true),
        "emitting runs nothing"
    );
    for task in 0..4 {
        let o = Command::new("bash")
            .arg(&script)
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "task {task}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let done = finished(&dir);
    assert_eq!(done.len(), 4);
    // A resubmitted task skips its finished run.
    let o = Command::new("bash")
        .arg(&script)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(finished(&dir), done);
    // Without the variable the script refuses; an out-of-range task is bad input.
    assert!(!Command::new("bash")
        .arg(&script)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap()
        .status
        .success());
    let o = command()
        .args(["sweep", "--task", "4", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = command()
        .args(["sweep", "--collect", "--quiet", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(data_lines(&dir.join("results.csv")), 4);
    assert_eq!(data_lines(&dir.join("summary.csv")), 2);
}

#[test]
fn lammps_engine_sweep_writes_the_same_tables() {
    if springnet::lammps::runner::which("lmp").is_none() {
        panic!("lmp is not installed: `make test` installs Debian's lammps");
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("lmp");
    let o = command()
        .args([
            "sweep",
            "--size",
            "8",
            "--erate",
            "0.01",
            "--max-strain",
            "0.05",
            "--equilibrate",
            "0.5",
            "--tstars",
            "1e-5",
            "--seeds",
            "2",
            "--engine",
            "lammps",
            "--quiet",
        ])
        .args(["--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let results = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(results.lines().count(), 3, "{results}");
    assert!(results.lines().skip(1).all(|l| l.contains(",lammps,")));
}
