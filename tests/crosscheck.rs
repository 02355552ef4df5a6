//! The cross-check against LAMMPS must pass on the true model and fail on wrong ones, with the
//! same seed count (16 networks, L = 16, erate 0.01 to strain 0.3). Needs `lmp` (`make test`
//! installs Debian's lammps package).

use std::process::Command;

fn crosscheck(extra: &[&str]) -> (Option<i32>, String) {
    assert!(springnet::lammps::runner::which("lmp").is_some(), "lmp is not installed: run `make lammps` first");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cc");
    let mut args = vec!["crosscheck", "--size", "16", "--p", "0.65", "--lambda", "0.03", "--erate", "0.01", "--max-strain", "0.3", "--equilibrate", "0", "--full-strain", "--seeds", "16", "--quiet"];
    args.extend_from_slice(extra);
    let out_s = out.display().to_string();
    args.extend_from_slice(&["--out", &out_s]);
    let o = Command::new(env!("CARGO_BIN_EXE_springnet")).args(&args).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(out.join("report.md").exists(), "{extra:?}: no report\n{text}");
    let svgs = std::fs::read_dir(&out).unwrap().filter_map(|e| e.ok()).filter(|e| e.path().extension().is_some_and(|x| x == "svg")).count();
    assert!(svgs >= 3, "{extra:?}: expected the stress, broken-fraction and difference charts");
    (o.status.code(), text)
}

#[test]
fn agrees_with_lammps_at_tstar_1e_5() {
    let (code, text) = crosscheck(&["--tstar", "1e-5"]);
    assert_eq!(code, Some(0), "{text}");
}

#[test]
fn agrees_with_lammps_at_tstar_1e_4() {
    let (code, text) = crosscheck(&["--tstar", "1e-4"]);
    assert_eq!(code, Some(0), "{text}");
}

#[test]
fn catches_a_spring_constant_five_percent_too_high() {
    let (code, text) = crosscheck(&["--tstar", "1e-4", "--perturb-spring", "1.05"]);
    assert_eq!(code, Some(1), "{text}");
}

#[test]
fn catches_a_rupture_threshold_of_0_035() {
    let (code, text) = crosscheck(&["--tstar", "1e-4", "--perturb-lambda", "0.035"]);
    assert_eq!(code, Some(1), "{text}");
}

#[test]
fn catches_twice_the_friction() {
    let (code, text) = crosscheck(&["--tstar", "1e-4", "--perturb-damp", "0.5"]);
    assert_eq!(code, Some(1), "{text}");
}

#[test]
fn catches_breaking_checked_every_step() {
    let (code, text) = crosscheck(&["--tstar", "1e-4", "--perturb-break-every", "1"]);
    assert_eq!(code, Some(1), "{text}");
}

#[test]
fn gjf_agrees_with_lammps_gjf() {
    // Native GJF against LAMMPS's `fix langevin ... gjf vfull` on the same deck.
    let (code, text) = crosscheck(&["--tstar", "1e-4", "--integrator", "gjf"]);
    assert_eq!(code, Some(0), "{text}");
}
