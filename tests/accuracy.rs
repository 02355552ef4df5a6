//! `springnet accuracy` through the real binary. On a small ladder the CSV and chart are written,
//! and the known failures show: Brownian dynamics overstates the spring energy at dt = 0.001 and
//! blows up above its limit 2 gamma / (6 mu) = 0.0033, while the LAMMPS scheme stays stable there.
//! The bisected stability limits match the analytic ones, the scheme, unbreakable and modulus
//! grids pass the fast path and can fail, and `accuracy` and `bench` take --quiet.

mod support;

#[test]
fn accuracy_ladder_shows_where_brownian_dynamics_fails() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("acc");
    let o = support::command()
        .args([
            "accuracy",
            "--size",
            "8",
            "--p",
            "0.8",
            "--tstar",
            "1e-4",
            "--erate",
            "0.01",
            "--max-strain",
            "0.1",
            "--equilibrate",
            "0",
            "--integrators",
            "lammps,bd",
            "--dt-ladder",
            "0.0005,0.001,0.004",
            "--seeds",
            "3",
            "--rest-tau",
            "20",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("accuracy.svg").exists());
    let mut reader = csv::Reader::from_path(out.join("accuracy.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    for col in [
        "integrator",
        "dt",
        "ns_per_atom_step",
        "seconds_per_tau",
        "temperature_error",
        "config_error",
        "peak_stress_error",
        "stable",
    ] {
        assert!(header.iter().any(|h| h == col), "accuracy.csv lacks {col}");
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let get = |integrator: &str, dt: &str, col: &str| -> String {
        let c = header.iter().position(|h| h == col).unwrap();
        rows.iter()
            .find(|r| &r[0] == integrator && &r[1] == dt)
            .unwrap()[c]
            .to_string()
    };
    assert_eq!(get("lammps", "0.004", "stable"), "true");
    assert_eq!(get("bd", "0.001", "stable"), "true");
    assert_eq!(get("bd", "0.004", "stable"), "false");
    let bd_config: f64 = get("bd", "0.001", "config_error").parse().unwrap();
    let lammps_config: f64 = get("lammps", "0.001", "config_error").parse().unwrap();
    assert!(
        bd_config > 0.05,
        "Euler-Maruyama should overstate the spring energy: {bd_config}"
    );
    assert!(
        lammps_config.abs() < 0.03,
        "the LAMMPS scheme at dt = 0.001: {lammps_config}"
    );
}

#[test]
fn bisected_stability_limits_match_the_analytic_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("stab");
    let o = support::command()
        .args([
            "accuracy",
            "--size",
            "16",
            "--p",
            "0.65",
            "--tstar",
            "1e-4",
            "--erate",
            "0.01",
            "--max-strain",
            "0.05",
            "--equilibrate",
            "0",
            "--stability",
            "--integrators",
            "lammps,bd",
            "--rest-tau",
            "5",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut reader = csv::Reader::from_path(out.join("stability.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    for r in &rows {
        let (p, ratio): (f64, f64) = (r[1].parse().unwrap(), r[5].parse().unwrap());
        // Full lattice: the analytic limit of its stiffest mode, within 10 %. Diluted: never
        // below it (dilution cannot raise omega_max), and not far above.
        if p == 1.0 {
            assert!(
                (0.9..1.1).contains(&ratio),
                "{:?}: full-lattice limit ratio {ratio}",
                r
            );
        } else {
            assert!(
                (0.95..1.5).contains(&ratio),
                "{:?}: diluted limit ratio {ratio}",
                r
            );
        }
    }
    assert_eq!(rows.len(), 4);
}

/// `springnet accuracy --grid` on one grid point of scenes/small.toml: (code, stdout, folder).
fn grid(scheme: &[&str], tstar: &str, p: &str) -> (Option<i32>, String, tempfile::TempDir) {
    grid_with(scheme, tstar, p, &[])
}

/// The same with more flags (`--unbreakable`, another `--max-strain`).
fn grid_with(
    scheme: &[&str],
    tstar: &str,
    p: &str,
    more: &[&str],
) -> (Option<i32>, String, tempfile::TempDir) {
    let tmp = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/small.toml");
    let o = support::command()
        .args([
            "accuracy",
            "--scene",
            scene,
            "--grid",
            "--tstars",
            tstar,
            "--p-values",
            p,
            "--seeds",
            "6",
            "--out",
        ])
        .arg(tmp.path().join("grid"))
        .args(scheme)
        .args(more)
        .output()
        .unwrap();
    (o.status.code(), support::text(&o), tmp)
}

#[test]
fn the_scheme_grid_passes_the_fast_path_and_catches_brownian_dynamics_near_melting() {
    let (code, text, tmp) = grid(&["--scheme", "fast"], "1e-5,3e-4", "0.9");
    assert_eq!(code, Some(0), "{text}");
    let mut reader = csv::Reader::from_path(tmp.path().join("grid/grid.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    for col in [
        "tstar",
        "p",
        "observable",
        "reference",
        "reference_sem",
        "scheme",
        "scheme_sem",
        "z",
        "p_holm",
        "within_one_sem",
        "pairs",
    ] {
        assert!(header.iter().any(|h| h == col), "grid.csv lacks {col}");
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(
        rows.len(),
        2 * 3,
        "two grid points x peak stress, phi_p, failure strain"
    );
    let md = std::fs::read_to_string(tmp.path().join("grid/grid.md")).unwrap();
    assert!(
        md.contains(&format!(
            "fast (gjf at dt = {})",
            springnet::scene::FAST_SCHEME.dt
        )) && md.contains("agrees with the paper's scheme"),
        "{md}"
    );
    // Overdamped dynamics at dt = 0.002 near melting overstates the bond stretch: the
    // network fails far too early.
    let (code, text, _tmp) = grid(&["--integrator", "bd", "--dt", "0.002"], "3e-4", "0.9");
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("differs"), "{text}");
}

#[test]
fn the_unbreakable_grid_compares_the_stress_along_the_curve_and_can_fail() {
    // Figure 3's hottest point: a floppy network at T* = 1e-2 (the fast path's thermal reach
    // per neighbour-list delay is beyond one rest length there; it must run, not trip the jump
    // detector).
    let unbreakable = ["--unbreakable", "--max-strain", "0.5"];
    let (code, text, tmp) = grid_with(&["--scheme", "fast"], "1e-2", "0.56", &unbreakable);
    assert_eq!(code, Some(0), "{text}");
    let mut reader = csv::Reader::from_path(tmp.path().join("grid/grid.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let names: Vec<&str> = rows.iter().map(|r| r.get(2).unwrap()).collect();
    assert_eq!(
        names,
        [
            "stress_at_0.05",
            "stress_at_0.15",
            "stress_at_0.3",
            "stress_at_0.5"
        ],
        "{text}"
    );
    let pairs = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "pairs")
        .unwrap();
    let stopped = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "scheme_errors")
        .unwrap();
    assert!(
        rows.iter()
            .all(|r| r.get(pairs) == Some("6") && r.get(stopped) == Some("0")),
        "six pairs in every row, no run stopped: {text}"
    );
    // The paper's integrator at the fast path's step (velocity Verlet with LAMMPS's drag at
    // dt = 0.02) runs hot: its stress differs.
    let (code, text, _tmp) = grid_with(
        &["--integrator", "lammps", "--dt", "0.02"],
        "1e-2",
        "0.56",
        &unbreakable,
    );
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("differs"), "{text}");
}

#[test]
fn the_modulus_grid_compares_e_and_gamma_mech_of_the_linear_protocol() {
    // The linear protocol at 100 + 20 tau per strain, on a rigid network at T* = 1e-2 (figure
    // 2's hottest decade): E and Gamma_mech, six pairs each.
    let (code, text, tmp) = grid_with(
        &["--scheme", "fast"],
        "1e-2",
        "0.9",
        &["--modulus", "--modulus-average", "20"],
    );
    assert_eq!(code, Some(0), "{text}");
    let mut reader = csv::Reader::from_path(tmp.path().join("grid/grid.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let names: Vec<&str> = rows.iter().map(|r| r.get(2).unwrap()).collect();
    assert_eq!(names, ["youngs_modulus", "gamma_mech"], "{text}");
    let pairs = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "pairs")
        .unwrap();
    let stopped = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "scheme_errors")
        .unwrap();
    assert!(
        rows.iter()
            .all(|r| r.get(pairs) == Some("6") && r.get(stopped) == Some("0")),
        "six pairs in every row, no run stopped: {text}"
    );
    // E of the p = 0.9 network is near the full lattice's 3 sqrt(3) / 4 = 1.30, well above 0.
    let e: f64 = rows[0].get(3).unwrap().parse().unwrap();
    assert!(e > 0.7 && e < 1.3, "E = {e}: {text}");
    // --modulus-average needs --modulus, and --modulus needs --grid: exit 2.
    let (code, text, _tmp) = grid_with(
        &["--scheme", "fast"],
        "1e-2",
        "0.9",
        &["--modulus-average", "20"],
    );
    assert_eq!(code, Some(2), "{text}");
}

#[test]
fn a_grid_row_without_pairs_is_untested_not_agreed() {
    // At 0.1 % strain no network fails, so failure strain has nothing to compare.
    let (code, text, _tmp) = grid_with(
        &["--scheme", "fast"],
        "1e-5",
        "0.9",
        &["--max-strain", "0.001"],
    );
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("untested") && !text.contains("agrees with the paper's scheme everywhere"),
        "{text}"
    );
}

#[test]
fn accuracy_and_bench_take_quiet() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ladder");
    let o = support::command()
        .args([
            "accuracy",
            "--scene",
            "scenes/small.toml",
            "--integrators",
            "lammps",
            "--dt-ladder",
            "0.001,0.002",
            "--seeds",
            "2",
            "--rest-tau",
            "1",
            "--max-strain",
            "0.02",
            "--full-strain",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        stdout.lines().count(),
        1,
        "--quiet prints only the files written: {stdout}"
    );
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let help = support::command()
        .args(["bench", "--help"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&help.stdout).contains("--quiet"));
}

#[test]
fn bench_times_the_answer_in_alternating_rounds_against_real_lammps() {
    springnet::lammps::runner::which("lmp")
        .expect("lmp is not installed: run `make lammps` (Debian's lammps package) first");
    let zero = support::springnet(&["bench", "--answer-rounds", "0"]);
    assert_eq!(zero.status.code(), Some(2), "{}", support::stderr(&zero));
    assert!(support::stderr(&zero).contains("--answer-rounds"));
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("performance.md");
    let o = support::command()
        .args([
            "bench",
            "--sizes",
            "16",
            "--atom-steps",
            "1e6",
            "--answer-sizes",
            "16",
            "--answer-rounds",
            "3",
            "--strong-friction-sizes",
            "--thread-sizes",
            "--quiet",
            "--report",
        ])
        .arg(&report)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", support::stderr(&o));
    let text = std::fs::read_to_string(&report).unwrap();
    let row = text
        .lines()
        .find(|l| l.starts_with("| 16 | 20 |"))
        .unwrap_or_else(|| panic!("no time-to-answer row at L = 16:\n{text}"));
    let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
    assert_eq!(cells[2], "3", "rounds: {row}");
    let ratio = |cell: &str| -> f64 { cell.trim_end_matches('x').parse().unwrap() };
    // LAMMPS ran (a number, not NaN) in every round, and the lead is the rounds' median.
    let mut by_round: Vec<f64> = cells[8].split(", ").map(ratio).collect();
    assert_eq!(by_round.len(), 3, "round by round: {row}");
    assert!(by_round.iter().all(|r| r.is_finite() && *r > 1.0), "{row}");
    by_round.sort_by(f64::total_cmp);
    assert!(
        (ratio(cells[7]) - by_round[1]).abs() <= 0.051,
        "median: {row}"
    );
    // The ratio of the medians is not the median of the ratios, but it lies within the rounds'
    // range (a_i <= r b_i in every round gives median(a) <= r median(b)); 1 % for the rounding.
    let seconds = |k: usize| -> f64 { cells[k].parse().unwrap() };
    let of_medians = seconds(3) / seconds(6);
    assert!(
        of_medians >= by_round[0] * 0.99 && of_medians <= by_round[2] * 1.01,
        "{of_medians} outside the rounds' range: {row}"
    );
}
