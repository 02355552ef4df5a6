//! Numerical faults through the real binary: a run whose integration blows up exits 3, keeps the
//! trace up to the failing step, and names the step, the strain and the longest bond;
//! status.json records the reason.

mod support;

#[test]
fn a_blow_up_keeps_the_trace_and_names_step_strain_and_longest_bond() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("blow-up");
    // dt far above the stability limit (and a divisor of the 0.1 tau rupture-check interval):
    // the deformation starts, then the positions diverge.
    let o = support::command()
        .args([
            "run",
            "--size",
            "16",
            "--p",
            "0.8",
            "--erate",
            "0.01",
            "--max-strain",
            "0.3",
            "--equilibrate",
            "0",
        ])
        .args([
            "--dt", "0.05", "--force", "--quiet", "--thermo", "10", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    let step: u64 = stderr
        .split("unstable at step ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in: {stderr}"));
    assert!(
        stderr.contains("(strain ") && stderr.contains("the longest bond was "),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("trace so far kept in {}", out.display())),
        "{stderr}"
    );
    // Every row up to the failing step is there, the last one at the failing step itself.
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let steps: Vec<u64> = trace
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(steps.first(), Some(&0));
    assert_eq!(steps.last(), Some(&step), "{trace}");
    assert!(steps.windows(2).all(|w| w[1] == w[0] + 10));
    let status = std::fs::read_to_string(out.join("status.json")).unwrap();
    assert!(
        status.contains("failed") && status.contains(&format!("step {step}")),
        "{status}"
    );
    assert!(!out.join("summary.json").exists());
}
