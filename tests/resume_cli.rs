//! Resume through the real binary: a `springnet run` killed (SIGKILL) or stopped (SIGINT,
//! SIGTERM) at any point and resumed with `springnet run --resume DIR` writes the same trace.csv
//! and broken.csv, byte for byte, as the run that was never interrupted, with either noise
//! generator; a resume it cannot continue exits 2. (tests/resume_library.rs resumes the library
//! from every checkpoint a run takes.)

mod support;

use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};
use support::{command, springnet, trace_lines};

/// A small scene that breaks bonds early and often: about 250 trace rows, a second or so.
fn scene(noise: &str) -> Vec<String> {
    [
        "--size",
        "16",
        "--p",
        "0.8",
        "--erate",
        "0.01",
        "--max-strain",
        "0.25",
        "--equilibrate",
        "2",
        "--full-strain",
        "--quiet",
        "--noise",
        noise,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn spawn(args: &[String]) -> Child {
    command()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("springnet starts")
}

fn run_args(noise: &str, out: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec!["run".to_string()];
    args.extend(scene(noise));
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(["--out".to_string(), out.display().to_string()]);
    args
}

fn resume(dir: &Path) -> Output {
    springnet(&[
        "run".into(),
        "--resume".into(),
        dir.display().to_string(),
        "--quiet".into(),
    ])
}

/// Waits until the run has written `min_rows` trace lines (or has ended).
fn wait_for_rows(child: &mut Child, dir: &Path, min_rows: usize) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while trace_lines(dir) < min_rows
        && child.try_wait().unwrap().is_none()
        && Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn uninterrupted(noise: &str, root: &Path) -> std::path::PathBuf {
    uninterrupted_with(noise, root, &[])
}

fn uninterrupted_with(noise: &str, root: &Path, extra: &[&str]) -> std::path::PathBuf {
    let out = root.join(format!("full-{noise}"));
    let o = springnet(&run_args(
        noise,
        &out,
        &[extra, &["--checkpoint-every", "0"]].concat(),
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !out.join("checkpoint.bin").exists(),
        "a finished run keeps no checkpoint"
    );
    out
}

fn assert_same_outputs(full: &Path, resumed: &Path, what: &str) {
    for file in ["trace.csv", "broken.csv"] {
        let (a, b) = (
            std::fs::read(full.join(file)).unwrap(),
            std::fs::read(resumed.join(file)).unwrap(),
        );
        assert!(
            a == b,
            "{what}: {file} differs from the uninterrupted run ({} vs {} bytes)",
            a.len(),
            b.len()
        );
    }
    let summary = |dir: &Path| -> serde_json::Value {
        let mut v = support::read_json(&dir.join("summary.json"));
        for volatile in ["wall_seconds", "ns_per_atom_step"] {
            v.as_object_mut().unwrap().remove(volatile);
        }
        v
    };
    assert_eq!(
        summary(full),
        summary(resumed),
        "{what}: summary.json differs beyond wall time"
    );
    assert!(
        std::fs::read_to_string(resumed.join("status.json"))
            .unwrap()
            .contains("finished"),
        "{what}"
    );
}

/// Kill points in trace rows: pseudo-random per test run (printed on failure), early to late.
fn kill_points(count: usize) -> Vec<usize> {
    let mut z = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64;
    (0..count)
        .map(|k| {
            z = z
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Rows 2..200 of about 250, spread over the run.
            2 + (k * 200 / count) + (z >> 33) as usize % (200 / count)
        })
        .collect()
}

fn kill_and_resume(noise: &str, points: &[usize]) {
    kill_and_resume_with(noise, points, &[]);
}

fn kill_and_resume_with(noise: &str, points: &[usize], extra: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let full = uninterrupted_with(noise, tmp.path(), extra);
    let mut mid_run = 0;
    for &at in points {
        let dir = tmp.path().join(format!("killed-{noise}-{at}"));
        let mut child = spawn(&run_args(
            noise,
            &dir,
            &[extra, &["--checkpoint-every", "0.5"]].concat(),
        ));
        wait_for_rows(&mut child, &dir, at);
        let finished_first = child.try_wait().unwrap().is_some();
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        if !finished_first {
            mid_run += 1;
            assert!(
                dir.join("checkpoint.bin").exists(),
                "killed at row {at}: no checkpoint"
            );
            let o = resume(&dir);
            assert!(
                o.status.success(),
                "resume after SIGKILL at row {at}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        assert_same_outputs(
            &full,
            &dir,
            &format!("{noise} noise, SIGKILL at trace row {at}"),
        );
    }
    assert!(
        2 * mid_run >= points.len(),
        "only {mid_run} of the kills at rows {points:?} hit a running process"
    );
}

#[test]
fn sigkill_at_random_points_then_resume_is_byte_identical_fast_noise() {
    kill_and_resume("fast", &kill_points(4));
}

#[test]
fn sigkill_at_random_points_then_resume_is_byte_identical_lammps_noise() {
    kill_and_resume("lammps", &kill_points(2));
}

#[test]
fn sigkill_then_resume_is_byte_identical_with_two_threads() {
    // The threaded gather kernel is rebuilt from the restored bond list.
    kill_and_resume_with("fast", &kill_points(2), &["--threads", "2"]);
}

#[test]
fn killed_twice_and_resumed_twice_is_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let full = uninterrupted("fast", tmp.path());
    let dir = tmp.path().join("twice");
    let mut child = spawn(&run_args("fast", &dir, &["--checkpoint-every", "0.5"]));
    wait_for_rows(&mut child, &dir, 40);
    child.kill().unwrap();
    child.wait().unwrap();
    // The resumed run is killed too, after it appended rows beyond its first checkpoint.
    let mut child = spawn(&[
        "run".into(),
        "--resume".into(),
        dir.display().to_string(),
        "--quiet".into(),
    ]);
    wait_for_rows(&mut child, &dir, 120);
    child.kill().unwrap();
    child.wait().unwrap();
    let o = resume(&dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_outputs(&full, &dir, "killed twice");
}

fn signal_and_resume(noise: &str, signal: i32, code: i32, name: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let full = uninterrupted(noise, tmp.path());
    let dir = tmp.path().join(format!("signalled-{noise}"));
    // No periodic checkpoints: the one written on the signal is all there is.
    let mut child = spawn(&run_args(noise, &dir, &["--checkpoint-every", "0"]));
    wait_for_rows(&mut child, &dir, 30);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before the signal"
    );
    assert_eq!(support::signal(&child, signal), 0);
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{name}: {stderr}");
    let resume_hint = format!("springnet run --resume {}", dir.display());
    assert!(
        stderr.contains(&resume_hint) && stderr.contains(name),
        "{name}: {stderr}"
    );
    let status = std::fs::read_to_string(dir.join("status.json")).unwrap();
    assert!(
        status.contains("interrupted") && status.contains(&resume_hint),
        "{status}"
    );
    assert!(!dir.join("summary.json").exists());
    let o = resume(&dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_outputs(&full, &dir, &format!("{noise} noise, {name} then resume"));
}

#[test]
fn sigint_writes_a_checkpoint_exits_130_and_resumes_byte_identical() {
    signal_and_resume("fast", libc::SIGINT, 130, "SIGINT");
    signal_and_resume("lammps", libc::SIGINT, 130, "SIGINT");
}

#[test]
fn a_run_with_dumps_writes_its_checkpoint_when_stopped_and_resumes_byte_identical() {
    // A dump writer in front of the run's sink once swallowed its checkpoints: a stopped run
    // with --dump left nothing to resume from.
    let tmp = tempfile::tempdir().unwrap();
    let full = uninterrupted_with("fast", tmp.path(), &["--dump", "100"]);
    let dir = tmp.path().join("dumped");
    let mut child = spawn(&run_args(
        "fast",
        &dir,
        &["--checkpoint-every", "0", "--dump", "100"],
    ));
    wait_for_rows(&mut child, &dir, 30);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before the signal"
    );
    assert_eq!(support::signal(&child, libc::SIGINT), 0);
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        dir.join("checkpoint.bin").exists(),
        "a stopped run with --dump keeps its checkpoint"
    );
    let o = resume(&dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_outputs(&full, &dir, "fast noise with dumps, SIGINT then resume");
}

#[test]
fn sigterm_writes_a_checkpoint_exits_143_and_resumes_byte_identical() {
    signal_and_resume("fast", libc::SIGTERM, 143, "SIGTERM");
}

#[test]
fn a_run_on_a_data_file_resumes_without_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let deck = tmp.path().join("deck");
    let o = springnet(&[
        "deck".into(),
        "--size".into(),
        "16".into(),
        "--p".into(),
        "0.8".into(),
        "--seed".into(),
        "5".into(),
        "--out".into(),
        deck.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The data file moves away after the start: the checkpoint holds the whole network.
    let data = tmp.path().join("moved.data");
    std::fs::rename(deck.join("network.data"), &data).unwrap();
    let on_file = |out: &Path, every: &str| {
        run_args(
            "fast",
            out,
            &[
                "--network",
                data.to_str().unwrap(),
                "--checkpoint-every",
                every,
            ],
        )
    };
    let full = tmp.path().join("full");
    let o = springnet(&on_file(&full, "0"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = tmp.path().join("killed");
    let mut child = spawn(&on_file(&dir, "0.5"));
    wait_for_rows(&mut child, &dir, 60);
    child.kill().unwrap();
    child.wait().unwrap();
    std::fs::remove_file(&data).unwrap();
    let o = resume(&dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same_outputs(&full, &dir, "--network run killed and resumed");
}

#[test]
fn resume_refuses_what_it_cannot_continue() {
    let tmp = tempfile::tempdir().unwrap();
    let full = uninterrupted("fast", tmp.path());
    let expect_2 = |o: Output, fragment: &str| {
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{fragment}: {stderr}");
        assert!(
            stderr.contains(fragment),
            "expected '{fragment}' in: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    };
    expect_2(resume(&full), "already finished");
    expect_2(resume(&tmp.path().join("nowhere")), "checkpoint.bin");
    // A checkpoint, then a damaged one.
    let dir = tmp.path().join("stopped");
    let mut child = spawn(&run_args("fast", &dir, &["--checkpoint-every", "0.5"]));
    wait_for_rows(&mut child, &dir, 20);
    child.kill().unwrap();
    child.wait().unwrap();
    let mut with_flags = vec![
        "run".to_string(),
        "--resume".into(),
        dir.display().to_string(),
        "--size".into(),
        "32".into(),
    ];
    expect_2(springnet(&with_flags), "drop the scene flags");
    with_flags.truncate(3);
    with_flags.extend(["--checkpoint-every".into(), "-1".into()]);
    expect_2(springnet(&with_flags), "--checkpoint-every -1");
    let path = dir.join("checkpoint.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x40;
    std::fs::write(&path, &bytes).unwrap();
    expect_2(resume(&dir), "checksum");
    std::fs::write(&path, b"").unwrap();
    expect_2(resume(&dir), "not a springnet checkpoint");
}

#[test]
fn bad_checkpoint_interval_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    for bad in ["-1", "nan", "inf", "soon"] {
        let out = tmp.path().join(format!("out-{bad}"));
        let o = springnet(&run_args("fast", &out, &["--checkpoint-every", bad]));
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(2),
            "--checkpoint-every {bad}: {stderr}"
        );
        assert!(stderr.contains("--checkpoint-every"), "{stderr}");
        assert!(
            !out.exists(),
            "--checkpoint-every {bad} created {}",
            out.display()
        );
    }
}

/// An uninterrupted run to compare with, and the same run started into `again/` and still
/// running at trace row 60 (with its command).
fn started_again() -> (
    tempfile::TempDir,
    std::path::PathBuf,
    std::path::PathBuf,
    Vec<String>,
    Child,
) {
    let tmp = tempfile::tempdir().unwrap();
    let full = uninterrupted("fast", tmp.path());
    let dir = tmp.path().join("again");
    let command = run_args("fast", &dir, &["--checkpoint-every", "0.5"]);
    let mut child = spawn(&command);
    wait_for_rows(&mut child, &dir, 60);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before row 60"
    );
    (tmp, full, dir, command, child)
}

#[test]
fn the_same_command_again_resumes_a_killed_run_and_refuses_another_scene_or_a_finished_run() {
    let (_tmp, full, dir, command, mut child) = started_again();
    child.kill().unwrap(); // SIGKILL: status.json still says running
    child.wait().unwrap();
    assert!(dir.join("checkpoint.bin").exists());
    // Another scene over it: refused, naming the key, and the checkpoint kept.
    let other = run_args("lammps", &dir, &["--checkpoint-every", "0.5"]);
    let o = springnet(&other);
    assert_eq!(o.status.code(), Some(2), "{}", support::stderr(&o));
    assert!(
        support::stderr(&o).contains("interrupted run of another scene (noise: \"fast\" there"),
        "{}",
        support::stderr(&o)
    );
    assert!(
        dir.join("checkpoint.bin").exists(),
        "the refusal kept the checkpoint"
    );
    // The same command: resumed, and the outputs are those of the uninterrupted run.
    let o = springnet(&command);
    assert!(o.status.success(), "{}", support::stderr(&o));
    assert!(
        support::stderr(&o).contains("resuming it from its checkpoint"),
        "{}",
        support::stderr(&o)
    );
    assert_same_outputs(&full, &dir, "the same command again after SIGKILL");
    // Once more over the finished run: refused; with --overwrite, run again from the start.
    let o = springnet(&command);
    assert_eq!(o.status.code(), Some(2), "{}", support::stderr(&o));
    assert!(support::stderr(&o).contains("holds a finished run"));
    let o = springnet(&[command.clone(), vec!["--overwrite".to_string()]].concat());
    assert!(o.status.success(), "{}", support::stderr(&o));
    assert_same_outputs(&full, &dir, "--overwrite over the finished run");
}

#[test]
fn a_killed_run_without_its_status_is_resumed_and_a_running_one_is_left_alone() {
    let (_tmp, full, dir, command, mut child) = started_again();
    // While it runs, the same command is refused, and an --overwrite deletes nothing.
    for extra in [&[][..], &["--overwrite"][..]] {
        let o = springnet(
            &[
                command.clone(),
                extra.iter().map(|s| s.to_string()).collect(),
            ]
            .concat(),
        );
        assert_eq!(o.status.code(), Some(2), "{}", support::stderr(&o));
        assert!(
            support::stderr(&o).contains("another springnet process is running"),
            "{}",
            support::stderr(&o)
        );
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // A folder that lost its status.json but kept its checkpoint is resumed, not wiped.
    std::fs::remove_file(dir.join("status.json")).unwrap();
    let o = springnet(&command);
    assert!(o.status.success(), "{}", support::stderr(&o));
    assert!(
        support::stderr(&o).contains("resuming"),
        "{}",
        support::stderr(&o)
    );
    assert_same_outputs(
        &full,
        &dir,
        "the same command after SIGKILL and a lost status.json",
    );
    // Bad flags are refused before --overwrite removes anything.
    let o = springnet(
        &[
            command.clone(),
            vec!["--overwrite".into(), "--dump".into(), "7".into()],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", support::stderr(&o));
    assert!(
        dir.join("summary.json").exists(),
        "the finished run is kept"
    );
}
