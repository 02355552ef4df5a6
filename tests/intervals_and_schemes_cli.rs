//! Physical intervals and the named schemes, through the real binary: rupture checks and trace
//! rows are times (0.1 tau), their steps follow --dt; a dt that does not divide them is refused
//! with exit 2 and nothing written; --scheme fast selects the validated fast path and
//! summary.json says so; and the physics of scenes/small.toml does not change with --dt (two
//! ensembles told apart, or not, by `springnet compare`).

mod support;

use std::path::Path;
use support::springnet;

fn summary(dir: &Path) -> serde_json::Value {
    support::read_json(&dir.join("summary.json"))
}

const TINY: &[&str] = &[
    "--size",
    "8",
    "--erate",
    "0.01",
    "--max-strain",
    "0.02",
    "--equilibrate",
    "0.5",
    "--quiet",
];

fn run(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["run"];
    args.extend_from_slice(TINY);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    springnet(&args)
}

#[test]
fn a_dt_that_does_not_divide_the_intervals_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = |s: &str| s.to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![o("run"), o("--dt"), o("0.03")], "--break-interval 0.1"),
        (
            vec![o("run"), o("--dt"), o("0.003"), o("--unbreakable")],
            "--thermo-interval 0.1",
        ),
        (
            vec![
                o("run"),
                o("--dt"),
                o("0.01"),
                o("--break-interval"),
                o("0.105"),
            ],
            "--break-interval 0.105",
        ),
        (
            vec![o("deck"), o("--dt"), o("0.03")],
            "--break-interval 0.1",
        ),
        (
            vec![o("lammps"), o("--dt"), o("0.03")],
            "--break-interval 0.1",
        ),
        (
            vec![
                o("sweep"),
                o("--dt"),
                o("0.03"),
                o("--sizes"),
                o("8"),
                o("--seeds"),
                o("1"),
            ],
            "--break-interval 0.1",
        ),
        (
            vec![o("crosscheck"), o("--dt"), o("0.03"), o("--seeds"), o("2")],
            "--break-interval 0.1",
        ),
        (
            vec![
                o("crosscheck"),
                o("--lammps-dt"),
                o("0.03"),
                o("--seeds"),
                o("2"),
            ],
            "--lammps-dt 0.03",
        ),
        (
            vec![o("accuracy"), o("--dt-ladder"), o("0.001,0.03")],
            "--dt-ladder 0.03",
        ),
        (
            vec![
                o("run"),
                o("--scheme"),
                o("fast"),
                o("--break-interval"),
                o("0.015"),
            ],
            "--break-interval 0.015",
        ),
    ];
    for (args, fragment) in &cases {
        let mut full: Vec<&str> = args.iter().map(String::as_str).collect();
        full.extend_from_slice(&["--size", "8", "--out", out.to_str().unwrap()]);
        let r = springnet(&full);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(fragment),
            "{args:?}: '{stderr}' lacks '{fragment}'"
        );
        assert!(
            stderr.contains("fit: "),
            "{args:?}: no timesteps that fit in '{stderr}'"
        );
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // The message lists dts that do fit, and they run.
    let r = springnet(&[
        "run",
        "--size",
        "8",
        "--dt",
        "0.03",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("0.025") && stderr.contains("0.033333333333"),
        "{stderr}"
    );
    assert!(run(&out, &["--dt", "0.025"]).status.success());
}

#[test]
fn dt_or_integrator_alone_keep_the_intervals_in_tau_and_the_summary_records_both() {
    let tmp = tempfile::tempdir().unwrap();
    for (flags, steps) in [
        (&["--dt", "0.001"][..], 100),
        (&["--integrator", "gjf", "--dt", "0.01"], 10),
        (&["--integrator", "baoab", "--dt", "0.005"], 20),
        (&["--integrator", "gjf"], 100),
    ] {
        let out = tmp.path().join(flags.join("_"));
        let o = run(&out, flags);
        assert!(
            o.status.success(),
            "{flags:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let s = summary(&out);
        for block in [&s["scene"], &s["scheme"]] {
            assert_eq!(block["break_interval"], 0.1, "{flags:?}: {block}");
            assert_eq!(block["thermo_interval"], 0.1, "{flags:?}: {block}");
            assert_eq!(block["break_every"], steps, "{flags:?}: {block}");
            assert_eq!(block["thermo"], steps, "{flags:?}: {block}");
        }
        // Trace rows every 0.1 tau whatever the step.
        let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
        let times: Vec<f64> = trace
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        assert_eq!(
            times.len(),
            21,
            "{flags:?}: 2 tau of deformation in rows of 0.1 tau"
        );
        assert!(
            times.windows(2).all(|w| (w[1] - w[0] - 0.1).abs() < 1e-9),
            "{flags:?}: {times:?}"
        );
        // The equilibration stays 0.5 tau.
        assert!(
            (s["scene"]["equilibrate_steps"].as_f64().unwrap()
                * s["scene"]["dt"].as_f64().unwrap()
                - 0.5)
                .abs()
                < 1e-12,
            "{flags:?}"
        );
    }
    // An explicit step count is kept as given, and its time recorded.
    let out = tmp.path().join("literal");
    assert!(run(
        &out,
        &[
            "--integrator",
            "gjf",
            "--dt",
            "0.01",
            "--break-every",
            "100",
            "--thermo",
            "20"
        ]
    )
    .status
    .success());
    let s = summary(&out);
    assert_eq!(
        (
            s["scene"]["break_every"].as_u64(),
            s["scene"]["thermo"].as_u64()
        ),
        (Some(100), Some(20))
    );
    assert!((s["scene"]["break_interval"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(
        s["scheme"]["validated_fast_path"], false,
        "rupture checks every 1 tau are not the validated path"
    );
}

#[test]
fn step_counts_and_intervals_of_one_thing_or_a_scheme_with_its_own_values_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let cases: &[&[&str]] = &[
        &["--break-every", "100", "--break-interval", "0.1"],
        &["--thermo", "100", "--thermo-interval", "0.1"],
        &["--scheme", "fast", "--dt", "0.005"],
        &["--scheme", "paper", "--integrator", "gjf"],
    ];
    for flags in cases {
        let o = run(&out, flags);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(
            stderr.contains("cannot be used with"),
            "{flags:?}: {stderr}"
        );
        assert!(!out.exists());
    }
    let file = tmp.path().join("both.toml");
    std::fs::write(&file, "size = 8\nscheme = \"fast\"\nintegrator = \"gjf\"\n").unwrap();
    let o = run(&out, &["--scene", file.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("both.toml:3") && stderr.contains("integrator and scheme"),
        "{stderr}"
    );
    assert!(!out.exists());
    // A file's scheme refined by a flag runs: gjf at the flag's dt.
    std::fs::write(&file, "size = 8\nscheme = \"fast\"\n").unwrap();
    let o = run(&out, &["--scene", file.to_str().unwrap(), "--dt", "0.005"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(
        (
            s["scene"]["integrator"].as_str(),
            s["scene"]["dt"].as_f64(),
            s["scheme"]["name"].as_str()
        ),
        (Some("gjf"), Some(0.005), Some("custom"))
    );
}

#[test]
fn scheme_fast_selects_gjf_at_the_validated_dt_and_says_so() {
    use springnet::scene::{FAST_SCHEME, PAPER_SCHEME};
    let tmp = tempfile::tempdir().unwrap();
    let fast = tmp.path().join("fast");
    let o = run(&fast, &["--scheme", "fast"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&fast);
    assert_eq!(s["scene"]["integrator"], "gjf");
    assert_eq!(s["scene"]["dt"], FAST_SCHEME.dt);
    assert_eq!(s["scene"]["scheme"], "fast");
    assert_eq!(s["scheme"]["name"], "fast");
    assert_eq!(s["scheme"]["validated_fast_path"], true);
    assert!(
        s["scheme"]["validated_by"]
            .as_str()
            .unwrap()
            .contains("docs/accuracy.md"),
        "{}",
        s["scheme"]
    );
    assert_eq!(
        s["scheme"]["break_every"],
        (0.1 / FAST_SCHEME.dt).round() as u64
    );
    // The default is the paper's scheme, and says so; it is not the fast path.
    let paper = tmp.path().join("paper");
    assert!(run(&paper, &[]).status.success());
    let s = summary(&paper);
    assert_eq!(
        (s["scheme"]["name"].as_str(), s["scheme"]["dt"].as_f64()),
        (Some("paper"), Some(PAPER_SCHEME.dt))
    );
    assert_eq!(s["scheme"]["validated_fast_path"], false);
    // The deck of the fast scheme: LAMMPS's gjf at the same dt and the derived steps.
    let deck = tmp.path().join("deck");
    let o = springnet(&[
        "deck",
        "--size",
        "8",
        "--scheme",
        "fast",
        "--quiet",
        "--out",
        deck.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let input = std::fs::read_to_string(deck.join("in.springnet")).unwrap();
    let steps = (0.1 / FAST_SCHEME.dt).round() as u64;
    assert!(
        input.contains(&format!("timestep        {}", FAST_SCHEME.dt)),
        "{input}"
    );
    assert!(input.contains("gjf vhalf"), "{input}");
    assert!(
        input.contains(&format!("bond/break {steps} 1 1.03")),
        "{input}"
    );
    assert!(
        input.contains(&format!(
            "run             {}",
            (50.0 / FAST_SCHEME.dt).round() as u64
        )),
        "{input}"
    );
    // And --dt alone on a deck keeps the 0.1 tau check.
    let o = springnet(&[
        "deck",
        "--size",
        "8",
        "--dt",
        "0.002",
        "--quiet",
        "--out",
        deck.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(std::fs::read_to_string(deck.join("in.springnet"))
        .unwrap()
        .contains("bond/break 50 1 1.03"));
}

/// `n` runs of scenes/small.toml (seeds 1..=n) into `set/seed_NNNN` with `extra` flags.
fn ensemble(set: &Path, n: u64, extra: &[&str]) {
    std::fs::create_dir_all(set).unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/small.toml");
    for seed in 1..=n {
        let out = set.join(format!("seed_{seed:04}"));
        let seed = seed.to_string();
        let mut args = vec![
            "run",
            "--scene",
            scene,
            "--seed",
            &seed,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = springnet(&args);
        assert!(
            o.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

fn compare(a: &Path, b: &Path, out: &Path) -> (Option<i32>, String) {
    let o = springnet(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

#[test]
fn the_physics_of_the_small_scene_does_not_change_with_dt() {
    // The paper's scheme at dt = 0.001 against GJF at dt = 0.01 (each with rupture checks every
    // 0.1 tau): the same networks, independent noise, the statistical comparison of
    // `springnet compare` (paired by seed, Holm over every bin). The old step-count behaviour
    // (checks every 100 steps = 1 tau at dt = 0.01) must fail the same comparison.
    let tmp = tempfile::tempdir().unwrap();
    let (paper, fast, literal) = (
        tmp.path().join("paper"),
        tmp.path().join("fast"),
        tmp.path().join("literal"),
    );
    ensemble(&paper, 12, &[]);
    ensemble(&fast, 12, &["--integrator", "gjf", "--dt", "0.01"]);
    let (code, text) = compare(&paper, &fast, &tmp.path().join("cmp"));
    assert_eq!(
        code,
        Some(0),
        "GJF at dt = 0.01 differs from the paper's scheme:\n{text}"
    );
    ensemble(
        &literal,
        12,
        &[
            "--integrator",
            "gjf",
            "--dt",
            "0.01",
            "--break-every",
            "100",
        ],
    );
    let (code, text) = compare(&paper, &literal, &tmp.path().join("cmp-literal"));
    assert_eq!(
        code,
        Some(1),
        "rupture checks every 1 tau should differ:\n{text}"
    );
}

#[test]
fn scheme_fast_against_a_strong_friction_takes_its_smaller_step_and_lammps_runs_its_deck() {
    use springnet::scene::FAST_SCHEME;
    let tmp = tempfile::tempdir().unwrap();
    let dt = FAST_SCHEME.dt_at_friction(0.01).unwrap();
    assert!(
        dt < FAST_SCHEME.dt,
        "a smaller step than at the paper's friction"
    );
    let fast = tmp.path().join("fast");
    let o = run(&fast, &["--scheme", "fast", "--damp", "0.01"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&fast);
    assert_eq!(
        (
            s["scheme"]["name"].as_str(),
            s["scheme"]["integrator"].as_str(),
            s["scheme"]["dt"].as_f64(),
            s["scheme"]["break_every"].as_u64()
        ),
        (
            Some("fast"),
            Some("gjf"),
            Some(dt),
            Some((0.1 / dt).round() as u64)
        )
    );
    // A stronger friction than validated is refused, naming the flag, with nothing written.
    let refused = tmp.path().join("refused");
    let o = run(&refused, &["--scheme", "fast", "--damp", "0.005"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--damp 0.005"), "{stderr}");
    assert!(!refused.exists());
    // The deck says which step it chose, and LAMMPS runs it with the same trace rows.
    let lmp = tmp.path().join("lmp");
    let mut args = vec!["lammps"];
    args.extend_from_slice(TINY);
    args.extend_from_slice(&["--scheme", "fast", "--damp", "0.01", "--out"]);
    args.push(lmp.to_str().unwrap());
    let o = springnet(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let input = std::fs::read_to_string(lmp.join("deck/in.springnet"))
        .or_else(|_| std::fs::read_to_string(lmp.join("in.springnet")))
        .unwrap();
    assert!(
        input.contains(&format!("timestep        {dt}"))
            && input.contains("gjf vhalf")
            && input.contains(&format!("scheme fast: Gjf integrator at dt = {dt} tau")),
        "{input}"
    );
    let rows = |dir: &Path| {
        let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(&lmp), rows(&fast), "the same trace rows (steps)");
}
