//! `springnet crosscheck` through the real binary, against LAMMPS: the statistical cross-check
//! must pass on the true model and fail on wrong ones, with the same seed count (16 networks,
//! L = 16, erate 0.01 to strain 0.3), for the paper's scheme, GJF and the fast path. Needs `lmp`
//! (`make test` installs Debian's lammps package).

mod support;

use std::path::Path;

fn crosscheck(extra: &[&str]) -> (Option<i32>, String) {
    assert!(
        springnet::lammps::runner::which("lmp").is_some(),
        "lmp is not installed: run `make lammps` first"
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cc");
    let mut args = vec![
        "crosscheck",
        "--size",
        "16",
        "--p",
        "0.65",
        "--lambda",
        "0.03",
        "--erate",
        "0.01",
        "--max-strain",
        "0.3",
        "--equilibrate",
        "0",
        "--full-strain",
        "--seeds",
        "16",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let out_s = out.display().to_string();
    args.extend_from_slice(&["--out", &out_s]);
    let o = support::command().args(&args).output().unwrap();
    let text = support::text(&o);
    assert!(
        out.join("report.md").exists(),
        "{extra:?}: no report\n{text}"
    );
    let svgs = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "svg"))
        .count();
    assert!(
        svgs >= 3,
        "{extra:?}: expected the stress, broken-fraction and difference charts"
    );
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

/// A cross-check across schemes: native `extra` against LAMMPS's default scheme at the paper's
/// dt = 0.001 (8 networks, L = 16, strain 0.15: a few seconds). Returns the exit code, the
/// output and the folder.
fn crosscheck_against_papers_lammps(extra: &[&str]) -> (Option<i32>, String, tempfile::TempDir) {
    assert!(
        springnet::lammps::runner::which("lmp").is_some(),
        "lmp is not installed: run `make lammps` first"
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cc").display().to_string();
    let mut args = vec![
        "crosscheck",
        "--size",
        "16",
        "--p",
        "0.65",
        "--erate",
        "0.01",
        "--max-strain",
        "0.15",
        "--equilibrate",
        "0",
        "--full-strain",
        "--seeds",
        "8",
        "--tstar",
        "1e-4",
    ];
    args.extend_from_slice(&[
        "--lammps-integrator",
        "lammps",
        "--lammps-dt",
        "0.001",
        "--quiet",
        "--out",
        &out,
    ]);
    args.extend_from_slice(extra);
    let o = support::command().args(&args).output().unwrap();
    let text = support::text(&o);
    (o.status.code(), text, tmp)
}

#[test]
fn the_fast_path_agrees_with_lammps_default_scheme_and_the_report_names_both_schemes() {
    let (code, text, tmp) = crosscheck_against_papers_lammps(&["--scheme", "fast"]);
    assert_eq!(code, Some(0), "{text}");
    let cc = tmp.path().join("cc");
    let sides = support::read_json(&cc.join("crosscheck.json"));
    let side = |name: &str| {
        (
            sides[name]["integrator"].as_str().unwrap().to_string(),
            sides[name]["dt"].as_f64().unwrap(),
            sides[name]["break_every"].as_u64().unwrap(),
            sides[name]["break_interval"].as_f64().unwrap(),
        )
    };
    let fast = springnet::scene::FAST_SCHEME;
    assert_eq!(
        side("native"),
        (
            "gjf".to_string(),
            fast.dt,
            (0.1 / fast.dt).round() as u64,
            0.1
        ),
        "{sides}"
    );
    assert_eq!(
        side("lammps"),
        ("lammps".to_string(), 0.001, 100, 0.1),
        "{sides}"
    );
    assert_eq!(sides["native"]["validated_fast_path"], true);
    assert_eq!(sides["agree"], true);
    // The LAMMPS that ran, by executable and by the version its runs printed.
    let binary = &sides["lammps_binary"];
    let executable = binary["executables"][0].as_str().unwrap();
    assert_eq!(
        binary["executables"].as_array().unwrap().len(),
        1,
        "{binary}"
    );
    assert_eq!(binary["ranks"][0], 1, "{binary}");
    assert!(
        Path::new(executable).is_absolute() && Path::new(executable).exists(),
        "{binary}"
    );
    let run = support::read_json(&cc.join("lammps/seed_0001/summary.json"));
    let printed = run["lammps_version"].as_str().unwrap().to_string();
    assert_eq!(run["lammps_executable"].as_str(), Some(executable), "{run}");
    assert_eq!(
        binary["versions"][0].as_str(),
        Some(printed.as_str()),
        "{binary}"
    );
    // What it could see: a resolution for the peak stress and the stress curve.
    let resolution = sides["resolution"].as_array().unwrap();
    let detectable = |name: &str| {
        resolution
            .iter()
            .find(|r| r["quantity"] == name)
            .and_then(|r| r["detectable"].as_f64())
    };
    assert!(
        detectable("peak_stress").is_some_and(|d| d > 0.0),
        "{resolution:?}"
    );
    assert!(
        detectable("stress_curve").is_some_and(|d| d > 0.0),
        "{resolution:?}"
    );
    let report = std::fs::read_to_string(cc.join("report.md")).unwrap();
    assert!(
        report.contains(&format!("LAMMPS executable: {executable}"))
            && report.contains(&printed)
            && report.contains("peak_stress: B - A = ")
            && report.contains("could detect"),
        "{report}"
    );
    assert!(
        report.contains("## Schemes")
            && report.contains(&format!("gjf, dt = {}", springnet::scene::FAST_SCHEME.dt))
            && report.contains("lammps, dt = 0.001"),
        "{report}"
    );
    assert!(
        text.contains(&format!(
            "native: scheme fast (gjf, dt = {})",
            springnet::scene::FAST_SCHEME.dt
        )) && text.contains("LAMMPS: scheme paper (lammps, dt = 0.001)"),
        "{text}"
    );
    // LAMMPS really ran its default scheme at dt = 0.001 with checks every 100 steps.
    let deck = std::fs::read_to_string(cc.join("lammps/seed_0001/in.springnet")).unwrap();
    assert!(
        deck.contains("timestep        0.001")
            && deck.contains("bond/break 100 1")
            && !deck.contains("gjf"),
        "{deck}"
    );
}

#[test]
fn across_schemes_catches_rupture_checks_every_100_steps_on_the_fast_path() {
    // The silent error that physical intervals remove: the fast path's GJF checking every 100
    // steps (2 tau at dt = 0.02) against LAMMPS checking every 0.1 tau.
    let (code, text, _tmp) =
        crosscheck_against_papers_lammps(&["--scheme", "fast", "--perturb-break-every", "100"]);
    assert_eq!(code, Some(1), "{text}");
}
