//! The binary's outputs against the committed golden files of tests/golden/ (made on the
//! portable kernels, whose bits do not depend on the CPU): the traces and broken-bond logs of the
//! three schemes and of the quasi-static protocol, a sweep's tables, a modulus point, figure 7's table, fit and panel, and a
//! sweep's charts. Every byte must match (JSON files and results.csv without their timing and
//! version fields): a restructuring or a clean-up must not change what the solver computes.
//! tests/golden/README.md has the commands that regenerate the files on purpose.

mod support;

use std::path::{Path, PathBuf};
use support::springnet;

fn golden(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(rel)
}

fn scene() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes/small.toml")
        .display()
        .to_string()
}

/// Runs springnet on the portable kernels; panics with its output if it fails.
fn portable(args: &[&str]) {
    let mut all = vec!["--isa", "portable"];
    all.extend_from_slice(args);
    let o = springnet(&all);
    assert!(
        o.status.success(),
        "springnet {}: {}",
        all.join(" "),
        support::text(&o)
    );
}

fn same_bytes(made: &Path, rel: &str) {
    let want = std::fs::read(golden(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let got = std::fs::read(made).unwrap_or_else(|e| panic!("{}: {e}", made.display()));
    assert!(
        want == got,
        "{} differs from tests/golden/{rel} (see tests/golden/README.md)",
        made.display()
    );
}

/// A CSV table without the named columns.
fn csv_without(path: &Path, volatile: &[&str]) -> Vec<Vec<String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&k| !volatile.contains(&&header[k]))
        .collect();
    let mut rows = vec![keep.iter().map(|&k| header[k].to_string()).collect()];
    for r in reader.records() {
        let r = r.unwrap();
        rows.push(keep.iter().map(|&k| r[k].to_string()).collect());
    }
    rows
}

/// A JSON file without the named keys at its top level.
fn json_without(path: &Path, volatile: &[&str]) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    if let Some(map) = v.as_object_mut() {
        for key in volatile {
            map.remove(*key);
        }
    }
    v
}

#[test]
fn the_schemes_and_the_quasistatic_protocol_write_the_golden_traces() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene();
    for (name, extra) in [
        ("run_paper", &[][..]),
        ("run_mirror", &["--noise", "lammps"][..]),
        ("run_fast", &["--scheme", "fast"][..]),
        ("run_aqs", &["--protocol", "aqs", "--tstar", "0"][..]),
    ] {
        let out = tmp.path().join(name);
        let mut args = vec!["run", "--scene", &s, "--quiet"];
        args.extend_from_slice(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        portable(&args);
        for file in ["trace.csv", "broken.csv"] {
            same_bytes(&out.join(file), &format!("{name}/{file}"));
        }
    }
}

#[test]
fn a_sweep_and_its_charts_are_the_golden_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let (sweep, plot) = (tmp.path().join("sweep"), tmp.path().join("plot"));
    let s = scene();
    portable(&[
        "sweep",
        "--scene",
        &s,
        "--sizes",
        "8",
        "--p-values",
        "0.65,0.7",
        "--tstars",
        "1e-5,1e-4",
        "--seeds",
        "2",
        "--quiet",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    same_bytes(&sweep.join("summary.csv"), "sweep/summary.csv");
    assert_eq!(
        csv_without(&sweep.join("results.csv"), &["wall_seconds"]),
        csv_without(&golden("sweep/results.csv"), &["wall_seconds"])
    );
    portable(&[
        "plot",
        sweep.to_str().unwrap(),
        "--out",
        plot.to_str().unwrap(),
        "--quiet",
    ]);
    for chart in ["stress_strain_p0.65.svg", "peak_stress_vs_tstar.svg"] {
        same_bytes(&plot.join(chart), &format!("plot/{chart}"));
    }
}

/// The modulus point of tests/golden/modulus/: two networks of L = 8 at p = 0.7, T* = 1e-5.
fn measure_the_golden_modulus_point(out: &Path) {
    portable(&[
        "modulus",
        "--size",
        "8",
        "--p",
        "0.7",
        "--tstar",
        "1e-5",
        "--seeds",
        "2",
        "--average",
        "100",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
}

#[test]
fn a_modulus_point_is_the_golden_one() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("modulus");
    measure_the_golden_modulus_point(&out);
    let volatile = ["network_seconds", "springnet_version"];
    assert_eq!(
        json_without(&out.join("modulus.json"), &volatile),
        json_without(&golden("modulus/modulus.json"), &volatile)
    );
}

#[test]
fn figure_7_at_a_small_scale_is_the_golden_one() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("repro");
    portable(&[
        "reproduce",
        "size",
        "--p-values",
        "0.65",
        "--sizes",
        "8,12",
        "--seeds",
        "3",
        "--jobs",
        "1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let fig = out.join("size");
    for table in [
        "size_p0.65_lam0.03.csv",
        "fit_p0.65_lam0.03.json",
        "part1_summary.csv",
    ] {
        same_bytes(
            &fig.join("tables").join(table),
            &format!("reproduce_size/{table}"),
        );
    }
    same_bytes(
        &fig.join("figures/size_p0.65_lam0.03.svg"),
        "reproduce_size/size_p0.65_lam0.03.svg",
    );
}

#[test]
fn decks_are_the_golden_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene();
    let (paper, fast) = (tmp.path().join("deck"), tmp.path().join("deck_fast"));
    portable(&[
        "deck",
        "--scene",
        &s,
        "--quiet",
        "--out",
        paper.to_str().unwrap(),
    ]);
    portable(&[
        "deck",
        "--scene",
        &s,
        "--scheme",
        "fast",
        "--quiet",
        "--out",
        fast.to_str().unwrap(),
    ]);
    same_bytes(&paper.join("network.data"), "deck/network.data");
    same_bytes(&paper.join("in.springnet"), "deck/in.springnet");
    same_bytes(&fast.join("in.springnet"), "deck/in.springnet.fast");
}

#[test]
fn a_comparison_of_two_schemes_is_the_golden_one() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scene();
    let set = |name: &str, extra: &[&str]| {
        let out = tmp.path().join(name);
        let mut args = vec![
            "sweep", "--scene", &s, "--sizes", "8", "--tstars", "1e-4", "--seeds", "3", "--quiet",
        ];
        args.extend_from_slice(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        portable(&args);
        out.join("runs")
    };
    let (paper, fast) = (
        set("set_paper", &[]),
        set("set_fast", &["--scheme", "fast"]),
    );
    let report = tmp.path().join("compare");
    let o = springnet(&[
        "--isa",
        "portable",
        "compare",
        paper.to_str().unwrap(),
        fast.to_str().unwrap(),
        "--out",
        report.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        o.status.code().is_some_and(|c| c <= 1),
        "{}",
        support::text(&o)
    );
    for file in ["comparison.csv", "report.md", "stress_strain.svg"] {
        same_bytes(&report.join(file), &format!("compare/{file}"));
    }
}

#[test]
fn the_protocol_scan_is_the_golden_one() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("scan");
    let s = scene();
    portable(&[
        "accuracy",
        "--scene",
        &s,
        "--scan",
        "erate",
        "--values",
        "0.005,0.01",
        "--tstars",
        "1e-4",
        "--seeds",
        "2",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    for file in ["scan.csv", "scan.svg"] {
        same_bytes(&out.join(file), &format!("scan/{file}"));
    }
}

#[test]
fn figure_2_tables_and_one_runs_pictures_and_analysis_are_the_golden_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let point = tmp.path().join("modulus");
    measure_the_golden_modulus_point(&point);
    let panels = tmp.path().join("plot_modulus");
    portable(&[
        "plot",
        "--modulus",
        point.to_str().unwrap(),
        "--out",
        panels.to_str().unwrap(),
        "--quiet",
    ]);
    for file in [
        "modulus.csv",
        "modulus_power_law.csv",
        "modulus_local_exponent.csv",
        "modulus_vs_tstar.svg",
    ] {
        same_bytes(&panels.join(file), &format!("plot_modulus/{file}"));
    }
    let run = tmp.path().join("run_paper");
    let s = scene();
    portable(&[
        "run",
        "--scene",
        &s,
        "--quiet",
        "--out",
        run.to_str().unwrap(),
    ]);
    let pictures = tmp.path().join("plot_run");
    portable(&[
        "plot",
        "--run",
        run.to_str().unwrap(),
        "--out",
        pictures.to_str().unwrap(),
        "--quiet",
    ]);
    for file in ["extension_histogram.csv", "network_broken.svg"] {
        same_bytes(&pictures.join(file), &format!("plot_run/{file}"));
    }
    portable(&["analyze", run.to_str().unwrap(), "--quiet"]);
    same_bytes(&run.join("analysis.json"), "analyze/analysis.json");
}

#[test]
fn figure_2_drawn_from_the_committed_pool_gives_the_committed_tables() {
    // docs/paper/linear/ holds figure 2's 770 networks (the pool) and the tables drawn from
    // them; drawing again from the pool must give the same tables to the byte.
    let tmp = tempfile::tempdir().unwrap();
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/paper/linear");
    std::os::unix::fs::symlink(paper.join("pool"), tmp.path().join("pool")).unwrap();
    let o = springnet(&[
        "reproduce",
        "linear",
        "--plot-only",
        "--quiet",
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", support::text(&o));
    for table in [
        "modulus.csv",
        "modulus_power_law.csv",
        "modulus_local_exponent.csv",
    ] {
        let drawn = std::fs::read(tmp.path().join("linear/tables").join(table)).unwrap();
        let committed = std::fs::read(paper.join("tables").join(table)).unwrap();
        assert!(
            drawn == committed,
            "{table} differs from docs/paper/linear/tables/{table}"
        );
    }
}
