//! The linear-modulus protocol: the library against the analytic full-lattice modulus and its
//! pruning; `springnet modulus` through the real binary (the ensemble file, bad input, `--reuse`);
//! and against LAMMPS (both builds): the modulus deck gives the native modulus, `--engine
//! lammps` follows the native mirror, a failed LAMMPS is reported.

mod support;

use springnet::network::Network;
use springnet::protocol::modulus::{measure, pruned_network, ModulusProtocol};
use springnet::scene::Scene;
use std::process::Command;
use support::lammps_builds;

/// P-wave modulus of the triangular lattice over mu (docs/model.md, "Forces": the full lattice's known answer).
const P_WAVE: f64 = 1.299_038_105_676_658; // 3 sqrt(3) / 4

/// Secant modulus of the full lattice at finite strain e, Lx fixed: the two inclined bonds per
/// node have length l = sqrt(1/4 + 3/4 (1 + e)^2), and sigma = sqrt(3) (l - 1) (1 + e) / l.
fn full_lattice_secant(e: f64) -> f64 {
    let l = (0.25 + 0.75 * (1.0 + e).powi(2)).sqrt();
    3f64.sqrt() * (l - 1.0) * (1.0 + e) / l / e
}

fn cfg(tstar: f64) -> springnet::scene::RunConfig {
    let over = Scene {
        size: Some(8),
        p: Some(1.0),
        tstar: Some(tstar),
        ..Scene::default()
    };
    Scene::default_scene().overlay(&over).validate().unwrap()
}

#[test]
fn full_lattice_at_zero_temperature_gives_the_analytic_secant_modulus() {
    let c = cfg(0.0);
    let net = Network::triangular(8, 1.0, 1).unwrap();
    let protocol = ModulusProtocol {
        equilibrate_steps: 10,
        average_steps: 100,
        strain: 0.015,
        sample_every: 10,
    };
    let run = measure(&c, &net, &protocol).unwrap();
    assert_eq!((run.n_nodes_pruned, run.n_bonds_pruned), (64, 192));
    assert!(
        (run.youngs_modulus - full_lattice_secant(0.015)).abs() < 1e-9,
        "{}",
        run.youngs_modulus
    );
    assert!(
        run.gamma_mech < 1e-16 && run.dr_fluc < 1e-10 && run.rest_displacement < 1e-10,
        "{run:?}"
    );
}

#[test]
fn full_lattice_at_low_temperature_gives_the_p_wave_modulus() {
    // Small strain, so the finite-strain correction (0.1 %) stays below the tolerance; T* = 1e-7
    // gives thermal stress noise far below it with 20 tau of averaging.
    let c = cfg(1e-7);
    let net = Network::triangular(8, 1.0, 1).unwrap();
    let protocol = ModulusProtocol {
        equilibrate_steps: 2_000,
        average_steps: 20_000,
        strain: 0.002,
        sample_every: 10,
    };
    let run = measure(&c, &net, &protocol).unwrap();
    assert!(
        (run.youngs_modulus / P_WAVE - 1.0).abs() < 0.01,
        "E = {} vs {P_WAVE}",
        run.youngs_modulus
    );
    // Equipartition-sized fluctuations: <u^2> ~ kT / (spring scale) is tiny but non-zero.
    assert!(run.dr_fluc > 0.0 && run.dr_fluc < 1e-2);
}

#[test]
fn pruning_a_dilute_network_keeps_only_a_percolating_core() {
    let net = Network::triangular(16, 0.6, 5).unwrap();
    let pruned = pruned_network(&net);
    assert!(
        pruned.n_nodes() < net.n_nodes() && pruned.n_nodes() > 0,
        "{} of {}",
        pruned.n_nodes(),
        net.n_nodes()
    );
    let cl = springnet::network::clusters(&pruned.cell, &pruned.x, &pruned.y, &pruned.bonds);
    assert!(
        cl.wraps.iter().all(|w| w[1]),
        "every kept cluster wraps in y"
    );
}

#[test]
fn modulus_command_writes_the_ensemble_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m");
    let o = support::command()
        .args([
            "modulus",
            "--size",
            "8",
            "--p",
            "0.8",
            "--tstar",
            "1e-5",
            "--equilibrate",
            "0.5",
            "--average",
            "1",
            "--seeds",
            "3",
            "--quiet",
        ])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = support::read_json(&out.join("modulus.json"));
    for key in [
        "youngs_modulus",
        "youngs_modulus_sem",
        "gamma_mech",
        "dr_fluc",
        "n_nodes_pruned",
        "n_bonds_pruned",
    ] {
        assert!(v[key].is_number(), "modulus.json lacks a number {key}: {v}");
    }
    assert_eq!(v["n_seeds"], 3);
    let unit = v["vector_unit"]
        .as_str()
        .expect("a native report names its vector unit");
    assert!(["avx512", "avx2", "portable"].contains(&unit), "{unit}");
    assert!(
        v["youngs_modulus"].as_f64().unwrap() < P_WAVE,
        "a diluted network is softer than the full lattice"
    );
    // Bad input: exit 2, nothing written.
    let o = support::command()
        .args([
            "modulus",
            "--size",
            "8",
            "--strain",
            "0",
            "--out",
            tmp.path().join("bad").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!tmp.path().join("bad").exists());
}

/// The averaged P_yy of a `fix ave/time` file (last line, second column).
fn lammps_average(path: &std::path::Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let last = text
        .lines()
        .rfind(|l| !l.starts_with('#'))
        .expect("a data line");
    last.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn lammps_modulus_deck_gives_the_native_modulus() {
    let tmp = tempfile::tempdir().unwrap();
    let deck = tmp.path().join("deck");
    let o = support::command()
        .args([
            "modulus",
            "--size",
            "8",
            "--p",
            "0.9",
            "--tstar",
            "0",
            "--equilibrate",
            "1",
            "--average",
            "1",
            "--strain",
            "0.01",
            "--quiet",
            "--deck",
            deck.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The same protocol natively: T* = 0, so both follow the same deterministic relaxation.
    let mut c = cfg(0.0);
    c.p = 0.9;
    // The deck samples every SAMPLE_INTERVAL_TAU, as the command's default.
    let sample_every =
        springnet::scene::steps_of(springnet::protocol::modulus::SAMPLE_INTERVAL_TAU, c.dt);
    let protocol = ModulusProtocol {
        equilibrate_steps: 1000,
        average_steps: 1000,
        strain: 0.01,
        sample_every,
    };
    let native = measure(&c, &Network::triangular(8, 0.9, c.seed).unwrap(), &protocol).unwrap();
    for build in lammps_builds::all() {
        let o = Command::new(&build.lmp)
            .args(["-in", "in.springnet", "-log", "log.lammps"])
            .current_dir(&deck)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{} LAMMPS: {}",
            build.name,
            String::from_utf8_lossy(&o.stdout)
        );
        let banner =
            springnet::lammps::runner::version_of_output(&String::from_utf8_lossy(&o.stdout))
                .expect("LAMMPS prints its version");
        assert!(
            build.version.is_none_or(|v| banner.contains(v)),
            "{} LAMMPS is {banner}",
            build.name
        );
        let mu = 1000.0;
        let e_lammps = (lammps_average(&deck.join("stress_strained.txt"))
            - lammps_average(&deck.join("stress_rest.txt")))
            / -mu
            / 0.01;
        assert!(
            (native.youngs_modulus - e_lammps).abs() < 1e-6 * native.youngs_modulus.abs(),
            "native {} vs {} LAMMPS {e_lammps}",
            native.youngs_modulus,
            build.name
        );
    }
}

fn modulus_runs(dir: &std::path::Path) -> (serde_json::Value, Vec<serde_json::Value>) {
    let v = support::read_json(&dir.join("modulus.json"));
    let runs = v["runs"].as_array().unwrap().clone();
    (v, runs)
}

#[test]
fn modulus_in_lammps_follows_the_native_mirror_at_finite_temperature() {
    // Two networks at T* = 1e-4 on the paper's scheme: `modulus --engine lammps` runs the deck
    // of each in LAMMPS and reads it back; the native protocol with LAMMPS's noise follows the
    // same trajectory through all four runs and the affine step, so every number agrees to
    // rounding.
    let tmp = tempfile::tempdir().unwrap();
    let scene = [
        "modulus",
        "--size",
        "8",
        "--p",
        "0.9",
        "--tstar",
        "1e-4",
        "--seeds",
        "2",
        "--equilibrate",
        "0.5",
        "--average",
        "1",
        "--strain",
        "0.01",
        "--scheme",
        "paper",
        "--quiet",
    ];
    let native = tmp.path().join("native");
    let o = support::command()
        .args(scene)
        .args(["--noise", "lammps", "--out", native.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, native_runs) = modulus_runs(&native);
    for build in lammps_builds::all() {
        let out = tmp.path().join(build.name);
        let run = || {
            support::command()
                .args(scene)
                .args([
                    "--engine",
                    "lammps",
                    "--lmp",
                    build.lmp.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                ])
                .output()
                .unwrap()
        };
        let o = run();
        assert!(
            o.status.success(),
            "{} LAMMPS: {}",
            build.name,
            String::from_utf8_lossy(&o.stderr)
        );
        let (report, runs) = modulus_runs(&out);
        assert_eq!(report["engine"], "lammps");
        assert!(
            build
                .version
                .is_none_or(|v| report["lammps_version"].as_str().unwrap().contains(v)),
            "{report}"
        );
        for (n, l) in native_runs.iter().zip(&runs) {
            for key in [
                "stress_rest",
                "stress_strained",
                "youngs_modulus",
                "gamma_mech",
                "dr_fluc",
                "rest_displacement",
            ] {
                let (a, b) = (n[key].as_f64().unwrap(), l[key].as_f64().unwrap());
                assert!(
                    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()),
                    "{} LAMMPS, seed {}, {key}: native {a}, LAMMPS {b}",
                    build.name,
                    n["seed"]
                );
            }
            assert!(
                n["dr_fluc"].as_f64().unwrap() > 1e-3,
                "thermal motion is measured: {n}"
            );
        }
        // Run again: the finished decks are read back, LAMMPS is not started.
        let log = out.join("lammps/seed_0001/log.lammps");
        let before = std::fs::metadata(&log).unwrap().modified().unwrap();
        assert!(run().status.success());
        assert_eq!(
            std::fs::metadata(&log).unwrap().modified().unwrap(),
            before,
            "{} LAMMPS ran again",
            build.name
        );
        assert_eq!(modulus_runs(&out).1, runs);
    }
}

#[test]
fn modulus_in_lammps_reports_a_failed_lammps_with_its_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // An executable that is not LAMMPS: it exits at once with status 1 and writes nothing.
    let o = support::command()
        .args([
            "modulus",
            "--size",
            "8",
            "--p",
            "0.9",
            "--tstar",
            "1e-4",
            "--equilibrate",
            "0.1",
            "--average",
            "0.1",
            "--engine",
            "lammps",
            "--lmp",
            "/bin/false",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a failed LAMMPS run is not a numerical failure: {err}"
    );
    assert!(
        err.contains("seed_0001") && err.matches("exited with status").count() == 1,
        "named once, with its folder: {err}"
    );
    assert!(!out.join("modulus.json").exists(), "nothing half-written");
    let o = support::command()
        .args([
            "modulus",
            "--size",
            "8",
            "--engine",
            "lammps",
            "--lmp",
            "/no/such/lmp",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn reuse_keeps_a_report_of_the_same_protocol_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let run = |seeds: &str| {
        let o = support::command()
            .args([
                "modulus",
                "--size",
                "8",
                "--p",
                "0.9",
                "--tstar",
                "1e-5",
                "--equilibrate",
                "0.1",
                "--average",
                "0.5",
                "--reuse",
                "--quiet",
                "--seeds",
                seeds,
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (v, _) = modulus_runs(&out);
        (
            v["n_seeds"].as_u64().unwrap(),
            std::fs::metadata(out.join("modulus.json"))
                .unwrap()
                .modified()
                .unwrap(),
        )
    };
    let (n1, t1) = run("1");
    assert_eq!(run("1"), (n1, t1), "the same protocol is kept");
    let (n2, t2) = run("2");
    assert_eq!(
        (n1, n2),
        (1, 2),
        "another number of networks is run, not reused"
    );
    // A report of an older revision of the protocol (dr_fluc with the centre of mass's
    // wandering) is measured again.
    let path = out.join("modulus.json");
    let old =
        std::fs::read_to_string(&path)
            .unwrap()
            .replacen("\"revision\": 2", "\"revision\": 1", 1);
    assert!(
        old.contains("\"revision\": 1"),
        "the report states its revision"
    );
    std::fs::write(&path, old).unwrap();
    // Each network's result is kept on its own: a network of an older revision is measured
    // again, the other read back.
    let network = |seed: u64| out.join("native").join(format!("seed_{seed:04}.json"));
    let second = std::fs::read_to_string(network(2)).unwrap();
    let first = std::fs::read_to_string(network(1)).unwrap();
    assert!(
        first.contains("\"revision\": 2") && first.contains("\"youngs_modulus\""),
        "{first}"
    );
    std::fs::write(
        network(1),
        first.replacen("\"revision\": 2", "\"revision\": 1", 1),
    )
    .unwrap();
    let (_, t3) = run("2");
    assert_ne!(t3, t2, "an older revision is not reused");
    assert_eq!(modulus_runs(&out).0["revision"], 2);
    assert!(
        std::fs::read_to_string(network(1))
            .unwrap()
            .contains("\"revision\": 2"),
        "measured again"
    );
    assert_eq!(
        std::fs::read_to_string(network(2)).unwrap(),
        second,
        "the current network is read back"
    );
    // An average shorter than one sample would average nothing: exit 2, naming the flag.
    let o = support::command()
        .args([
            "modulus",
            "--size",
            "8",
            "--average",
            "0.05",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--average 0.05"));
    // --reuse cannot vouch for a data file's contents.
    let o = support::command()
        .args([
            "modulus",
            "--network",
            "x.data",
            "--reuse",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn thinned_samples_give_what_a_run_sampling_that_often_gives() {
    // The same trajectory sampled every 0.1 tau (thinned to every 10 tau) and every 10 tau:
    // sampling does not touch the trajectory, so the thinned Gamma_mech is the sparse run's.
    let c = cfg(1e-5);
    let net = Network::triangular(8, 0.8, 2).unwrap();
    let steps = |tau: f64| (tau / c.dt).round() as u64;
    let dense = ModulusProtocol {
        equilibrate_steps: steps(1.0),
        average_steps: steps(20.0),
        strain: 0.015,
        sample_every: steps(0.1),
    };
    let sparse = ModulusProtocol {
        sample_every: steps(10.0),
        ..dense
    };
    let dense = measure(&c, &net, &dense).unwrap();
    let sparse = measure(&c, &net, &sparse).unwrap();
    // 10 tau is in, 100 tau leaves fewer than two samples of 20 tau and is left out.
    assert_eq!(dense.thinned.len(), 1, "{:?}", dense.thinned);
    let thinned = &dense.thinned[0];
    assert_eq!((thinned.interval_tau, thinned.samples), (10.0, 2));
    assert_eq!(thinned.gamma_mech, sparse.gamma_mech);
    assert_eq!(thinned.dr_fluc, sparse.dr_fluc);
    assert_ne!(thinned.gamma_mech, dense.gamma_mech);
    assert!(sparse.thinned.is_empty(), "{:?}", sparse.thinned);
}
