//! `springnet run` and `springnet deck` through the real binary, in a temporary folder: the files
//! a run writes, byte-identical traces for a seed (whatever the thread count), exit codes 2 and
//! 3 with nothing written on bad input, `--help`, and each protocol's deck template.

mod support;

use std::path::Path;
use support::springnet;

const SMALL: &[&str] = &[
    "--size",
    "8",
    "--erate",
    "0.01",
    "--max-strain",
    "0.05",
    "--equilibrate",
    "0.1",
    "--quiet",
];

fn run_into(dir: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["run"];
    args.extend_from_slice(SMALL);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    springnet(&args)
}

#[test]
fn run_writes_trace_broken_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = run_into(&out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(trace.starts_with("step,time,strain,stress,temperature,broken"));
    assert_eq!(
        trace.lines().count(),
        1 + 51,
        "rows at steps 0, 100, ..., 5000"
    );
    let broken = std::fs::read_to_string(out.join("broken.csv")).unwrap();
    assert!(broken.starts_with("step,strain,bond,i,j"));
    let summary = support::read_json(&out.join("summary.json"));
    for key in [
        "scene",
        "n_nodes",
        "n_bonds",
        "peak_stress",
        "peak_strain",
        "max_stress_drop",
        "broken_fraction_at_peak",
        "failure_strain",
        "wall_seconds",
        "ns_per_atom_step",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["n_nodes"], 64);
    assert!(std::fs::read_to_string(out.join("status.json"))
        .unwrap()
        .contains("finished"));
}

#[test]
fn same_seed_gives_byte_identical_traces_and_another_seed_does_not() {
    let tmp = tempfile::tempdir().unwrap();
    for noise in ["fast", "lammps"] {
        let (a, b, c) = (
            tmp.path().join(format!("a{noise}")),
            tmp.path().join(format!("b{noise}")),
            tmp.path().join(format!("c{noise}")),
        );
        assert!(run_into(&a, &["--noise", noise, "--seed", "4"])
            .status
            .success());
        assert!(run_into(&b, &["--noise", noise, "--seed", "4"])
            .status
            .success());
        assert!(
            run_into(&c, &["--noise", noise, "--seed", "4", "--noise-seed", "77"])
                .status
                .success()
        );
        let read = |d: &Path| std::fs::read(d.join("trace.csv")).unwrap();
        assert_eq!(read(&a), read(&b));
        assert_ne!(read(&a), read(&c));
    }
}

#[test]
fn invalid_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let bad_scene = tmp.path().join("bad.toml");
    std::fs::write(&bad_scene, "size = 16\nwobble = 2\n").unwrap();
    let unreadable = tmp.path().join("missing.toml");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--size".into(), "7".into()], "--size 7"),
        (vec!["--size".into(), "2".into()], "--size 2"),
        (vec!["--p".into(), "1.5".into()], "--p 1.5"),
        (vec!["--p".into(), "-0.1".into()], "--p -0.1"),
        (vec!["--tstar".into(), "-1e-4".into()], "--tstar"),
        (vec!["--dt".into(), "0".into()], "--dt 0"),
        (vec!["--dt".into(), "-0.001".into()], "--dt"),
        (vec!["--lambda".into(), "0".into()], "--lambda 0"),
        (vec!["--lambda".into(), "-0.03".into()], "--lambda"),
        (vec!["--dt".into(), "0.05".into()], "stability limit"),
        (vec!["--size".into(), "big".into()], "--size"),
        (
            vec!["--scene".into(), bad_scene.display().to_string()],
            "bad.toml:2",
        ),
        (
            vec!["--scene".into(), unreadable.display().to_string()],
            "missing.toml",
        ),
        (
            vec!["--network".into(), unreadable.display().to_string()],
            "missing.toml",
        ),
        (vec!["--noise-seed".into(), "0".into()], "--noise-seed 0"),
    ];
    for (k, (flags, fragment)) in cases.iter().enumerate() {
        let out = tmp.path().join(format!("out{k}"));
        let mut args = vec!["run".to_string()];
        args.extend(flags.iter().cloned());
        args.extend(["--out".to_string(), out.display().to_string()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = springnet(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(
            stderr.contains(fragment),
            "{flags:?}: message '{stderr}' lacks '{fragment}'"
        );
        assert!(!stderr.contains("panicked"), "{flags:?}: {stderr}");
        assert!(!out.exists(), "{flags:?} wrote {}", out.display());
    }
}

#[test]
fn unstable_integration_exits_3_and_keeps_the_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("unstable");
    let o = run_into(&out, &["--dt", "0.05", "--force", "--tstar", "1e-4"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("unstable at step") && stderr.contains("smaller --dt"),
        "{stderr}"
    );
    assert!(out.join("trace.csv").exists());
    assert!(std::fs::read_to_string(out.join("status.json"))
        .unwrap()
        .contains("failed"));
    assert!(!out.join("summary.json").exists());
}

#[test]
fn help_lists_the_commands() {
    let o = springnet(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for cmd in ["run", "deck", "lammps"] {
        assert!(text.contains(cmd), "{text}");
    }
}

#[test]
fn one_and_two_threads_give_byte_identical_traces() {
    // L = 96 (9216 nodes) is large enough for the loops to split over two threads.
    let tmp = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = tmp.path().join(format!("t{threads}"));
        let o = springnet(&[
            "run",
            "--size",
            "96",
            "--erate",
            "0.01",
            "--max-strain",
            "0.02",
            "--equilibrate",
            "0.2",
            "--full-strain",
            "--quiet",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        outputs.push((
            std::fs::read(out.join("trace.csv")).unwrap(),
            std::fs::read(out.join("broken.csv")).unwrap(),
        ));
    }
    assert!(outputs[0].1.len() > 30, "the run should break bonds");
    assert!(
        outputs[0] == outputs[1],
        "the thread count changed the trace"
    );
}

#[test]
fn deck_writes_each_protocols_template() {
    let tmp = tempfile::tempdir().unwrap();
    let mut inputs = Vec::new();
    for protocol in ["fracture", "unbreakable", "modulus"] {
        let out = tmp.path().join(protocol);
        let o = springnet(&[
            "deck",
            "--size",
            "8",
            "--p",
            "0.8",
            "--protocol",
            protocol,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{protocol}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(out.join("network.data").exists());
        inputs.push(std::fs::read_to_string(out.join("in.springnet")).unwrap());
    }
    assert!(inputs[0].contains("fix             5 all bond/break"));
    assert!(!inputs[1].contains("bond/break"));
    assert!(
        inputs[2].contains("linear modulus") && !inputs[2].contains("bond/break"),
        "{}",
        &inputs[2][..200]
    );
}
