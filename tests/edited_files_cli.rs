//! The real binary reading back files it wrote that a user then edited (checkpoint.bin,
//! plan.json, summary.json): a value that would divide by zero or an emptied list is refused with
//! exit 2 naming the file and the key, never a panic. And a resume on another vector unit says so.

mod support;

use springnet::protocol::checkpoint::Checkpoint;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};
use support::{springnet, stderr};

/// A run stopped by SIGTERM after a few trace rows: its folder holds checkpoint.bin.
fn interrupted_run(root: &Path, extra: &[&str]) -> PathBuf {
    let dir = root.join("stopped");
    let args = [
        &[
            "run",
            "--size",
            "32",
            "--erate",
            "0.01",
            "--max-strain",
            "2",
            "--full-strain",
            "--equilibrate",
            "0",
            "--checkpoint-every",
            "0",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ],
        extra,
    ]
    .concat();
    let mut child = support::command()
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while support::trace_lines(&dir) < 5 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(support::signal(&child, libc::SIGTERM), 0);
    assert_eq!(
        child.wait().unwrap().code(),
        Some(143),
        "the run finished before the signal: make it longer"
    );
    assert!(dir.join("checkpoint.bin").exists());
    dir
}

fn edit_checkpoint(dir: &Path, edit: impl FnOnce(&mut Checkpoint)) {
    let mut cp = springnet::rundir::read_checkpoint(dir).unwrap();
    edit(&mut cp);
    std::fs::write(dir.join("checkpoint.bin"), cp.to_bytes()).unwrap();
}

#[test]
fn an_edited_checkpoint_with_a_zero_interval_is_refused_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = interrupted_run(tmp.path(), &[]);
    let original = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    type Edit = fn(&mut Checkpoint);
    let edits: [(&str, Edit); 4] = [
        ("thermo", |c| c.scene.thermo = 0),
        ("break_every", |c| c.scene.break_every = 0),
        ("checkpoint_every", |c| c.checkpoint_every = Some(0)),
        ("dt", |c| c.scene.dt = 0.0),
    ];
    for (key, edit) in edits {
        std::fs::write(dir.join("checkpoint.bin"), &original).unwrap();
        edit_checkpoint(&dir, edit);
        let o = springnet(&["run", "--resume", dir.to_str().unwrap(), "--quiet"]);
        assert_eq!(o.status.code(), Some(2), "{key}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("checkpoint.bin") && stderr(&o).contains(key),
            "{key}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn a_resume_on_another_vector_unit_warns_and_forcing_the_recorded_one_does_not() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = interrupted_run(tmp.path(), &["--isa", "portable"]);
    assert_eq!(
        springnet::rundir::read_checkpoint(&dir)
            .unwrap()
            .vector_unit
            .as_deref(),
        Some("portable")
    );
    let saved = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    // This CPU's best unit is not the baseline (on a CPU without AVX2 the warning cannot show).
    let o = springnet(&["run", "--resume", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let best = springnet::simd::Isa::best();
    if best.name() != "portable" {
        assert!(
            stderr(&o).contains("written by kernels on portable")
                && stderr(&o).contains("--isa portable"),
            "{}",
            stderr(&o)
        );
    }
    let summary = springnet::rundir::Summary::read(&dir).unwrap();
    assert_eq!(summary.vector_unit.as_deref(), Some(best.name()));
    // Resuming with the recorded unit: no warning, and the summary says portable.
    std::fs::write(dir.join("checkpoint.bin"), &saved).unwrap();
    std::fs::write(
        dir.join("status.json"),
        r#"{"status": "interrupted", "reason": "test", "resume": "test"}"#,
    )
    .unwrap();
    let o = springnet(&[
        "run",
        "--resume",
        dir.to_str().unwrap(),
        "--quiet",
        "--isa",
        "portable",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    assert_eq!(
        springnet::rundir::Summary::read(&dir)
            .unwrap()
            .vector_unit
            .as_deref(),
        Some("portable")
    );
}

fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut v = support::read_json(path);
    edit(&mut v);
    std::fs::write(path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

#[test]
fn an_edited_plan_is_refused_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let d = dir.to_str().unwrap();
    let o = springnet(&[
        "sweep",
        "--size",
        "8",
        "--erate",
        "0.01",
        "--max-strain",
        "0.05",
        "--equilibrate",
        "0",
        "--seeds",
        "2",
        "--quiet",
        "--out",
        d,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = dir.join("plan.json");
    let original = std::fs::read_to_string(&plan).unwrap();
    type Edit = (&'static str, fn(&mut serde_json::Value));
    let cases: [Edit; 3] = [
        ("thermo", |v| v["runs"][0]["scene"]["thermo"] = 0.into()),
        ("empty", |v| v["grid"]["sizes"] = serde_json::json!([])),
        ("empty", |v| v["runs"] = serde_json::json!([])),
    ];
    for (fragment, edit) in cases {
        std::fs::write(&plan, &original).unwrap();
        edit_json(&plan, edit);
        for args in [
            vec!["sweep", "--collect", d],
            vec!["plot", d, "--out", tmp.path().join("fig").to_str().unwrap()],
            vec!["sweep", "--task", "0", d],
        ] {
            let o = springnet(&args);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{args:?} after {fragment}: {}",
                stderr(&o)
            );
            assert!(
                stderr(&o).contains("plan.json") && stderr(&o).contains(fragment),
                "{args:?}: {}",
                stderr(&o)
            );
        }
    }
}

#[test]
fn an_edited_summary_is_refused_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = springnet(&[
        "run",
        "--size",
        "8",
        "--erate",
        "0.01",
        "--max-strain",
        "0.05",
        "--equilibrate",
        "0",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    edit_json(&dir.join("summary.json"), |v| {
        v["scene"]["break_every"] = 0.into()
    });
    let o = springnet(&[
        "plot",
        "--run",
        dir.to_str().unwrap(),
        "--out",
        tmp.path().join("fig").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("summary.json") && stderr(&o).contains("break_every"),
        "{}",
        stderr(&o)
    );
}
