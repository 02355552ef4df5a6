//! `springnet compare` and the statistics under it, at the library level (the tests on known
//! inputs, two sets of the same model with different noise agree, a perturbed model differs) and
//! through the real binary (the same verdicts as exit codes 0 and 1, bad input exit 2). Every run
//! uses fixed network and noise seeds, so the verdicts are deterministic.

mod support;

use springnet::compare::comparison::{compare, CompareOptions, Design, RunData, Verdict};
use springnet::compare::report::compare_sets;
use springnet::compare::stats::{holm, kolmogorov_sf, ks_two_sample, paired_t, welch_t, TestKind};
use springnet::figures::comparison::write_report;
use springnet::network::Network;
use springnet::observe::TraceRow;
use springnet::rundir::{self, NativeRun, Status};
use springnet::scene::Scene;
use std::borrow::Cow;
use std::path::Path;

fn close(x: f64, y: f64, tol: f64) -> bool {
    (x - y).abs() <= tol
}

#[test]
fn holm_adjusts_step_down_and_keeps_order() {
    // Sorted: 0.005 * 4 = 0.02, 0.01 * 3 = 0.03, 0.03 * 2 = 0.06, max(0.04 * 1, 0.06) = 0.06.
    let adjusted = holm(&[0.01, 0.04, 0.03, 0.005]);
    let expected = [0.03, 0.06, 0.06, 0.02];
    for (a, e) in adjusted.iter().zip(expected) {
        assert!(close(*a, e, 1e-12), "{adjusted:?}");
    }
    // Monotone: a larger raw p-value never gets a smaller adjusted one (0.9 < 2 * 0.5).
    assert_eq!(holm(&[0.5, 0.9]), vec![1.0, 1.0]);
    assert_eq!(holm(&[0.2, 0.9]), vec![0.4, 0.9]);
}

#[test]
fn paired_t_and_tost_match_reference_values() {
    // Reference values: the t density integrated numerically (independent of statrs).
    let a = [1.0, 2.0, 3.0, 4.0, 5.0];
    let b = [1.1, 2.3, 2.9, 4.2, 5.0];
    let t = paired_t(&a, &b, 0.5);
    assert_eq!(t.test, TestKind::PairedT);
    assert!(close(t.difference, 0.1, 1e-12));
    assert!(close(t.statistic, 2f64.sqrt(), 1e-9));
    assert!(close(t.p_value, 0.230_199_641, 1e-6), "{t:?}");
    // TOST = the larger one-sided p: (0.1 - 0.5) / se -> 0.002406.
    assert!(
        close(t.p_equivalence.unwrap(), 0.002_406_339, 1e-6),
        "{t:?}"
    );
    // A margin inside the noise cannot be shown.
    assert!(paired_t(&a, &b, 0.05).p_equivalence.unwrap() > 0.5);
}

#[test]
fn welch_matches_reference_values() {
    let a = [3.1, 2.9, 3.4, 3.0, 3.3, 2.8];
    let b = [3.6, 3.9, 3.3, 4.1, 3.7];
    let t = welch_t(&a, &b, 0.0);
    assert_eq!(t.test, TestKind::WelchT);
    assert!(close(t.statistic, 3.850_149_208, 1e-8), "{t:?}");
    assert!(close(t.p_value, 0.005_613_859, 1e-6), "{t:?}");
}

#[test]
fn spread_free_sets_are_identical_or_different() {
    let same = welch_t(&[0.3, 0.3, 0.3], &[0.3, 0.3], 0.01);
    assert_eq!((same.test, same.p_value), (TestKind::Exact, 1.0));
    assert_eq!(same.p_equivalence, Some(0.0));
    let other = paired_t(&[0.3, 0.3], &[0.31, 0.31], 0.001);
    assert_eq!((other.test, other.p_value), (TestKind::Exact, 0.0));
}

#[test]
fn kolmogorov_smirnov_on_known_inputs() {
    // The classic 5 % critical value of the Kolmogorov distribution.
    assert!(close(kolmogorov_sf(1.36), 0.049_486, 1e-5));
    assert_eq!(kolmogorov_sf(0.0), 1.0);
    let disjoint = ks_two_sample(&[1.0, 2.0, 3.0, 4.0], &[5.0, 6.0, 7.0, 8.0]);
    assert_eq!(disjoint.statistic, 1.0);
    assert!(close(disjoint.p_value, 0.011_066, 1e-5), "{disjoint:?}");
    let same = ks_two_sample(&[1.0, 2.0, 2.0, 3.0], &[3.0, 2.0, 1.0, 2.0]);
    assert_eq!((same.statistic, same.p_value), (0.0, 1.0));
    // Half the mass shifted: D = 0.5.
    assert_eq!(
        ks_two_sample(&[1.0, 2.0, 3.0, 4.0], &[3.0, 4.0, 5.0, 6.0]).statistic,
        0.5
    );
}

/// A small native run (L = 16, p = 0.8, strain 0.1 at rate 0.01, T* = 1e-4) into `dir`.
fn run_into(dir: &Path, seed: u64, noise_seed: u64, lambda: f64) {
    run_at(dir, seed, noise_seed, lambda, 1e-4);
}

/// As [`run_into`] at reduced temperature `tstar`.
fn run_at(dir: &Path, seed: u64, noise_seed: u64, lambda: f64, tstar: f64) {
    let scene = Scene {
        tstar: Some(tstar),
        size: Some(16),
        p: Some(0.8),
        lambda: Some(lambda),
        erate: Some(0.01),
        max_strain: Some(0.1),
        equilibrate: Some(0.0),
        seed: Some(seed),
        noise_seed: Some(noise_seed),
        until_failure: Some(false),
        ..Default::default()
    };
    let cfg = scene.validate().unwrap();
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed).unwrap();
    rundir::run_native(&cfg, Cow::Borrowed(&network), dir, NativeRun::default()).unwrap();
}

/// A set of runs on network seeds `seeds`, noise seeds offset by `noise_offset`.
fn make_set(dir: &Path, seeds: std::ops::Range<u64>, noise_offset: u64, lambda: f64) {
    for seed in seeds {
        run_into(
            &dir.join(format!("seed{seed}")),
            seed,
            seed + noise_offset,
            lambda,
        );
    }
}

/// `springnet compare ARGS` through the real binary.
fn springnet_compare(args: &[&Path]) -> std::process::Output {
    support::springnet(&[&[Path::new("compare")], args].concat())
}

#[test]
fn same_model_with_other_noise_agrees_and_perturbed_model_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    make_set(&a, 1..7, 100, 0.03);
    make_set(&b, 1..7, 200, 0.03);
    // A 17 % larger rupture stretch: bonds survive longer, fewer break.
    make_set(&c, 1..7, 200, 0.035);

    let options = CompareOptions::default();
    let same = compare_sets(&a, &b, &options).unwrap();
    assert_eq!(same.design, Design::Paired);
    assert_eq!((same.n_a, same.n_b), (6, 6));
    assert_eq!(same.rows.iter().filter(|r| r.bin.is_some()).count(), 20);
    let differing: Vec<_> = same.differing().map(|r| r.quantity.clone()).collect();
    assert!(same.agree(), "same model differs in {differing:?}");
    // The noise-driven spread is real: the tests see some, and some quantities are equivalent.
    assert!(same.rows.iter().any(|r| r.verdict == Verdict::Equivalent));

    let perturbed = compare_sets(&a, &c, &options).unwrap();
    assert!(!perturbed.agree(), "lambda 0.03 vs 0.035 not told apart");
    let names: Vec<_> = perturbed.differing().map(|r| r.quantity.as_str()).collect();
    assert!(
        names.contains(&"peak_stress") || names.contains(&"stress"),
        "{names:?}"
    );

    // The report files, and the CLI's exit codes on the same sets.
    let out = tmp.path().join("report");
    let files = write_report(&same, "a", "b", &out).unwrap();
    assert!(files.iter().all(|f| f.exists()));
    let csv = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    assert!(
        csv.starts_with("quantity,family,bin_low,bin_high,a_mean"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), same.rows.len() + 1);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("VERDICT: AGREE") && md.contains("![stress_strain.svg]"));

    let agree = springnet_compare(&[&a, &b, Path::new("--out"), &tmp.path().join("cli_ab")]);
    assert_eq!(
        agree.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&agree.stderr)
    );
    assert!(String::from_utf8_lossy(&agree.stdout).contains("peak_stress"));
    let differ = springnet_compare(&[&a, &c, Path::new("--out"), &tmp.path().join("cli_ac")]);
    assert_eq!(differ.status.code(), Some(1));
    assert!(tmp.path().join("cli_ac/report.md").exists());

    // Different network seeds: unpaired, Welch.
    let d = tmp.path().join("d");
    make_set(&d, 11..17, 100, 0.03);
    let unpaired = compare_sets(&a, &d, &options).unwrap();
    assert_eq!(unpaired.design, Design::Unpaired);
    assert!(unpaired
        .rows
        .iter()
        .any(|r| r.outcome.test == TestKind::WelchT));
    assert!(
        unpaired.agree(),
        "{:?}",
        unpaired.differing().collect::<Vec<_>>()
    );
}

#[test]
fn bad_input_exits_2_and_unfinished_runs_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let missing = springnet_compare(&[
        &tmp.path().join("nope"),
        &tmp.path().join("nope2"),
        Path::new("--out"),
        &out,
    ]);
    assert_eq!(missing.status.code(), Some(2));

    // Set A: two runs, one of which never finished -> one usable run -> exit 2, named.
    let a = tmp.path().join("a");
    run_into(&a.join("good"), 1, 101, 0.03);
    run_into(&a.join("dead"), 2, 102, 0.03);
    rundir::write_status(&a.join("dead"), &Status::Running).unwrap();
    let b = tmp.path().join("b");
    make_set(&b, 1..3, 200, 0.03);
    let few = springnet_compare(&[&a, &b, Path::new("--out"), &out]);
    assert_eq!(few.status.code(), Some(2));
    let err = String::from_utf8_lossy(&few.stderr);
    assert!(err.contains("dead") && err.contains("at least 2"), "{err}");

    // A finished run with a malformed trace.
    std::fs::write(b.join("seed1/trace.csv"), "step,strain\nx,y\n").unwrap();
    let malformed = springnet_compare(&[&b, &b, Path::new("--out"), &out]);
    assert_eq!(malformed.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&malformed.stderr).contains("trace.csv"));
}

#[test]
fn deterministic_sets_without_spread_agree_when_identical_and_differ_otherwise() {
    // T* = 0 and one network (seed 1) in every run: no noise, so the runs of a set are copies of
    // each other, the sets have no spread, and every test is exact.
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    for k in 1..4 {
        run_at(&a.join(format!("r{k}")), 1, 10 + k, 0.03, 0.0);
        run_at(&b.join(format!("r{k}")), 1, 20 + k, 0.03, 0.0);
        run_at(&c.join(format!("r{k}")), 1, 20 + k, 0.035, 0.0);
    }
    let options = CompareOptions::default();
    let same = compare_sets(&a, &b, &options).unwrap();
    // The same seed three times cannot be paired one to one.
    assert_eq!(same.design, Design::Unpaired);
    assert!(same.agree() && same.equivalent());
    assert!(same
        .rows
        .iter()
        .filter(|r| r.margin.is_some())
        .all(|r| r.outcome.test == TestKind::Exact && r.outcome.p_value == 1.0));
    let other = compare_sets(&a, &c, &options).unwrap();
    assert!(
        !other.agree(),
        "{}",
        springnet::compare::report::text_table(&other)
    );
    assert!(other.differing().all(
        |r| r.outcome.test == TestKind::Exact || r.outcome.test == TestKind::KolmogorovSmirnov
    ));
}

#[test]
fn compare_without_out_prints_the_verdict_and_writes_the_report_beside_the_first_set() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    make_set(&a, 1..4, 100, 0.03);
    make_set(&b, 1..4, 200, 0.03);
    let o = springnet_compare(&[&a, &b, Path::new("--quiet")]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.to_lowercase().contains("agree") || stdout.to_lowercase().contains("differ"),
        "no verdict: {stdout}"
    );
    assert!(
        tmp.path().join("compare-a-vs-b").join("report.md").exists(),
        "{stdout}"
    );
}

/// Eight synthetic runs (network seeds 1..=8) of one stress curve, with a per-seed spread;
/// temperature `kt` + `dt_offset` + a per-run scatter of 1e-6.
fn synthetic_set(dt_offset: f64, noise_sign: f64) -> Vec<RunData> {
    (1..=8u64)
        .map(|seed| {
            let jitter = ((seed * 7919) % 13) as f64 / 13.0 - 0.5;
            let trace = (0..=20)
                .map(|k| {
                    let strain = k as f64 * 0.001;
                    let stress = strain * (0.1 + 1e-3 * jitter)
                        + noise_sign * 1e-6 * (k as f64 * 1.7 + seed as f64 * 2.3).sin();
                    TraceRow {
                        step: k * 100,
                        time: k as f64 * 0.1,
                        strain,
                        stress,
                        temperature: 0.01
                            + dt_offset
                            + 1e-6 * jitter
                            + noise_sign * 2e-7 * (seed as f64).cos(),
                        broken: 0,
                        stress_virial: stress,
                        ly: 1.0,
                        bonds: 100,
                    }
                })
                .collect();
            RunData {
                name: format!("s{seed}"),
                seed,
                n_bonds: 100,
                trace,
                broken: Vec::new(),
                failure_strain: None,
            }
        })
        .collect()
}

#[test]
fn a_detected_difference_smaller_than_the_margin_is_named_but_does_not_disagree() {
    let options = CompareOptions {
        bin: 0.01,
        ..Default::default()
    };
    let verdict = |cmp: &springnet::compare::comparison::Comparison| {
        cmp.rows
            .iter()
            .find(|r| r.quantity == "mean_temperature")
            .unwrap()
            .verdict
    };
    // 0.16 % hotter at an SEM of about 0.004 %: detected, and far inside the 5 % margin.
    let small = compare(
        synthetic_set(0.0, 1.0),
        synthetic_set(1.6e-5, -1.0),
        &options,
    )
    .unwrap();
    assert_eq!(
        verdict(&small),
        Verdict::DiffersWithinMargin,
        "{}",
        springnet::compare::report::text_table(&small)
    );
    assert!(small.agree() && small.different_within_margin().count() == 1);
    let text = springnet::compare::report::verdict_text(&small);
    assert!(
        text.contains("VERDICT: AGREE")
            && text.contains("Detected but within the margin: mean_temperature"),
        "{text}"
    );
    // 8 % hotter: beyond the margin, so the sets differ.
    let large = compare(synthetic_set(0.0, 1.0), synthetic_set(8e-4, -1.0), &options).unwrap();
    assert_eq!(verdict(&large), Verdict::Differs);
    assert!(!large.agree());
    assert_eq!(
        large
            .differing()
            .map(|r| r.quantity.as_str())
            .collect::<Vec<_>>(),
        ["mean_temperature"]
    );
}
