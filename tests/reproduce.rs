//! `springnet reproduce FIGURE`: the library's grids follow the paper's captions, and through the
//! real binary a scaled-down figure runs end to end and says that it is scaled, a kill and a rerun
//! give the same tables, every figure draws its panels, and `--emit slurm` writes one array per
//! part (submitted for real in tests/slurm.rs).

mod support;

use springnet::study::paper::{Figure, Protocol};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use support::springnet;

#[test]
fn the_grids_follow_the_papers_captions() {
    let one = |f: Figure| f.parts();
    // Figure 2: L = 128, at least 10 networks, p = 0.55, 0.62, 0.70 in (b), the modulus protocol.
    let linear = &one(Figure::Linear)[0];
    assert_eq!(
        (linear.protocol, linear.sizes.as_slice(), linear.seeds),
        (Protocol::Modulus, &[128][..], 10)
    );
    assert!([0.55, 0.62, 0.70].iter().all(|p| linear.p.contains(p)));
    assert!(linear.tstar.contains(&1e-8) && linear.tstar.contains(&1e-2));
    // Figure 3: unbreakable p = 0.56 with the athermal reference T* = 1e-8; (e) at T* = 1e-3.
    let nonlinear = one(Figure::Nonlinear);
    assert!(nonlinear.iter().all(|p| p.protocol == Protocol::Unbreakable
        && p.sizes == [128]
        && p.seeds >= 10
        && p.lambda.is_none()));
    assert_eq!(nonlinear[0].p, [0.56]);
    assert!(nonlinear[0].tstar.contains(&1e-8));
    assert!(nonlinear[1].tstar.contains(&1e-3) && nonlinear[1].tstar.contains(&1e-8));
    // Figures 4, 5, 6, 8: the same L = 128, lambda = 0.03 fracture runs, at least 60 networks,
    // p = 0.50 ... 0.90 with 0.65 and 0.90, T* = 1e-7 and 5e-5 (figure 8) among them.
    let shared = one(Figure::Macro);
    assert_eq!(
        one(Figure::Damage),
        shared,
        "figure 5 draws on the runs of figure 4"
    );
    let fr = &shared[0];
    for (f, p, seeds) in [
        (Figure::Patterns, vec![0.65, 0.90], 1),
        (Figure::Heterogeneity, vec![0.65], 10),
    ] {
        let part = &one(f)[0];
        assert_eq!((&part.p, part.seeds), (&p, seeds), "{f:?}");
        assert_eq!(
            (
                &part.sizes,
                part.lambda,
                &part.tstar,
                part.strain_rate,
                part.damp
            ),
            (&fr.sizes, fr.lambda, &fr.tstar, fr.strain_rate, fr.damp),
            "{f:?} is a subset of figure 4's runs"
        );
        assert!(part.p.iter().all(|p| fr.p.contains(p)) && part.seeds <= fr.seeds);
    }
    let hetero = &one(Figure::Heterogeneity)[0];
    assert!(hetero.tstar.contains(&1e-7) && hetero.tstar.contains(&5e-5));
    assert_eq!(
        (fr.protocol, fr.sizes.as_slice(), fr.lambda, fr.seeds),
        (Protocol::Fracture, &[128][..], Some(0.03), 60)
    );
    assert!(
        fr.p.contains(&0.65)
            && fr.p.contains(&0.90)
            && fr.p.first() == Some(&0.50)
            && fr.p.last() == Some(&0.90)
    );
    assert!(
        fr.tstar.iter().all(|&t| t < 4.5e-4),
        "below melting, lambda^2 / 2"
    );
    // Figure 7: four (p, lambda) pairs, 60 / 30 / 10 / 5 networks for L = 8...128 / 192...256 /
    // 512 / 1024, T* below each pair's melting temperature.
    let size = one(Figure::Size);
    for (p, lambda) in [(0.56, 0.10), (0.65, 0.03), (0.80, 0.15), (0.90, 0.30)] {
        let of_pair: Vec<_> = size
            .iter()
            .filter(|q| q.p == [p] && q.lambda == Some(lambda))
            .collect();
        let seeds: Vec<(usize, u64)> = of_pair
            .iter()
            .flat_map(|q| q.sizes.iter().map(move |&l| (l, q.seeds)))
            .collect();
        assert_eq!(
            seeds,
            [
                (8, 60),
                (16, 60),
                (32, 60),
                (64, 60),
                (128, 60),
                (192, 30),
                (256, 30),
                (512, 10),
                (1024, 5)
            ],
            "p = {p}"
        );
        assert!(of_pair
            .iter()
            .all(|q| q.tstar.iter().all(|&t| t < lambda * lambda / 2.0)));
    }
    // S4: L = 1024, p = 0.65 and 0.90, T* = 1e-9 and 1e-5, strain rates around 0.001 at
    // zeta = 10 and zeta around 10 at 0.001.
    let driving = one(Figure::Driving);
    assert!(driving
        .iter()
        .all(|q| q.sizes == [1024] && q.p == [0.65, 0.90] && q.tstar == [1e-9, 1e-5]));
    let rates: Vec<f64> = driving
        .iter()
        .filter(|q| q.damp == 0.1)
        .map(|q| q.strain_rate)
        .collect();
    let damps: Vec<f64> = driving
        .iter()
        .filter(|q| q.strain_rate == 0.001)
        .map(|q| q.damp)
        .collect();
    assert!(rates.len() >= 3 && rates.contains(&0.001) && damps.len() >= 3 && damps.contains(&0.1));
}

/// results.csv without its wall-time column, and summary.csv, of every part.
fn tables(fig: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for k in 1.. {
        let part = fig.join(format!("part{k}"));
        if !part.exists() {
            break;
        }
        out.extend(support::results_without_wall_time(
            &part.join("results.csv"),
        ));
        out.push(std::fs::read_to_string(part.join("summary.csv")).unwrap());
    }
    out
}

#[test]
fn a_scaled_down_figure_runs_resumes_after_a_kill_with_the_same_tables_and_says_it_is_scaled() {
    let tmp = tempfile::tempdir().unwrap();
    let quick = [
        "reproduce",
        "macro",
        "--seeds",
        "2",
        "--sizes",
        "8",
        "--jobs",
        "1",
        "--quiet",
        "--out",
    ];
    let reference = tmp.path().join("reference");
    let o = springnet(&[&quick[..], &[reference.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let figures = reference.join("macro/figures");
    for panel in [
        "stress_strain_p0.65.svg",
        "stress_strain_p0.9.svg",
        "peak_stress_vs_tstar.svg",
        "peak_stress_ratio_vs_p.svg",
    ] {
        let svg =
            std::fs::read_to_string(figures.join(panel)).unwrap_or_else(|e| panic!("{panel}: {e}"));
        assert!(
            svg.contains("scaled down from the paper: 2 of 60 networks per point")
                && svg.contains("L = 8 instead of 128"),
            "{panel} does not say it is scaled"
        );
    }
    let record = support::read_json(&reference.join("macro/reproduce.json"));
    assert_eq!(record["paper_figure"], "4");
    assert!(
        record["wall_seconds"].as_f64().unwrap() > 0.0 && record["cores"].as_u64().unwrap() >= 1
    );

    // Killed with its whole process group (a crash, a lost node), then run again.
    let dir = tmp.path().join("killed");
    let mut cmd = support::command();
    cmd.args(quick)
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
    let mut child = cmd.spawn().unwrap();
    let finished = || {
        std::fs::read_dir(dir.join("macro/part1/runs"))
            .map(|d| {
                d.flatten()
                    .filter(|e| springnet::rundir::is_finished(&e.path()))
                    .count()
            })
            .unwrap_or(0)
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while finished() < 10 {
        assert!(
            Instant::now() < deadline && child.try_wait().unwrap().is_none(),
            "the figure finished before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // SAFETY: SIGKILL to the process group we created.
    unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
    let _ = child.wait();
    let o = springnet(&[&quick[..], &[dir.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(tables(&dir.join("macro")), tables(&reference.join("macro")));

    // Figure 5 draws on the same runs: nothing is run again.
    let started = Instant::now();
    let o = springnet(&[
        "reproduce",
        "damage",
        "--seeds",
        "2",
        "--sizes",
        "8",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("damage/figures/phi_p_vs_tstar.svg").exists());
    assert!(started.elapsed() < Duration::from_secs(30));
}

#[test]
fn every_figure_draws_its_panels_on_a_scaled_grid() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let panels: [(&str, &[&str]); 7] = [
        (
            "nonlinear",
            &[
                "part1/stress_strain_p0.56.svg",
                "part1/gamma_vs_strain_p0.56.svg",
                "part1/stress_ratio_vs_strain_p0.56.svg",
                "part2/stress_strain_p0.9.svg",
                "part2/stress_ratio_vs_strain_T1e-3.svg",
            ],
        ),
        (
            "macro",
            &[
                "stress_strain_p0.65.svg",
                "peak_stress_vs_tstar.svg",
                "peak_stress_ratio_vs_p.svg",
            ],
        ),
        ("damage", &["phi_vs_strain_p0.65.svg", "phi_p_vs_tstar.svg"]),
        (
            "patterns",
            &[
                "L8_p0.65_T1e-7_lam0.03_s0001",
                "L8_p0.9_T3e-4_lam0.03_s0001",
            ],
        ),
        (
            "heterogeneity",
            &[
                "kurtosis_vs_strain_p0.65.svg",
                "kappa_vs_tstar.svg",
                "L8_p0.65_T1e-7_lam0.03_s0001/network_extension.svg",
                "L8_p0.65_T5e-5_lam0.03_s0001/extension_histogram.svg",
            ],
        ),
        (
            "size",
            &[
                "size_p0.65_lam0.03.svg",
                "size_p0.9_lam0.3.svg",
                "l_min_vs_tstar.svg",
                "sigma_inf_ratio_vs_tstar.svg",
            ],
        ),
        (
            "driving",
            &[
                "part1/stress_strain_p0.65.svg",
                "part9/peak_stress_vs_tstar.svg",
                "peak_stress_vs_rate.svg",
                "peak_stress_vs_friction.svg",
            ],
        ),
    ];
    for (figure, files) in panels {
        // Figure 7's fit needs four sizes.
        let sizes = if figure == "size" { "8,16,24,32" } else { "8" };
        // The stress ratio's SEM needs two networks.
        let seeds = if figure == "nonlinear" { "2" } else { "1" };
        let o = springnet(&[
            "reproduce",
            figure,
            "--seeds",
            seeds,
            "--sizes",
            sizes,
            "--quiet",
            "--out",
            out,
        ]);
        assert!(
            o.status.success(),
            "{figure}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        for f in files {
            assert!(
                tmp.path().join(figure).join("figures").join(f).exists(),
                "{figure}: no {f}"
            );
        }
    }
    // Figure 3(c): at T* = 1e-2 the floppy network's stress at 0.1 % strain is several times
    // the athermal one (entropic stress); no fracture panel is drawn for unbreakable networks.
    let ratio = std::fs::read_to_string(tmp.path().join("nonlinear/tables/part1_stress_ratio.csv"))
        .unwrap();
    let mut reader = csv::Reader::from_reader(ratio.as_bytes());
    let first_at_1e2 = reader
        .deserialize::<std::collections::HashMap<String, f64>>()
        .map(Result::unwrap)
        .find(|r| r["tstar"] == 1e-2)
        .expect("a ratio at T* = 1e-2");
    assert!(
        first_at_1e2["strain"] < 2e-3 && first_at_1e2["ratio"] > 2.0 && first_at_1e2["n"] == 2.0,
        "{first_at_1e2:?}"
    );
    assert!(tmp
        .path()
        .join("nonlinear/tables/part1_transition_strain.csv")
        .exists());
    assert!(
        !tmp.path()
            .join("nonlinear/figures/part1/phi_vs_strain_p0.56.svg")
            .exists()
            && !tmp
                .path()
                .join("nonlinear/figures/part1/peak_stress_ratio_vs_p.svg")
                .exists()
    );
    // Figure S4(c, f): every (p, T*) at the 5 rates (zeta = 10) and the 5 frictions (rate
    // 0.001), the paper's own point once, where sigma_p over itself is 1.
    let mut reader =
        csv::Reader::from_path(tmp.path().join("driving/tables/driving_peak_stress.csv")).unwrap();
    let rows: Vec<std::collections::HashMap<String, f64>> =
        reader.deserialize().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4 * 9, "2 p x 2 T* x 9 (rate, friction) points");
    for r in &rows {
        assert!((r["zeta"] - 1.0 / r["damp"]).abs() < 1e-12, "{r:?}");
        let paper = r["strain_rate"] == 0.001 && r["damp"] == 0.1;
        assert_eq!(r["peak_stress_over_paper"] == 1.0, paper, "{r:?}");
        assert!(r["peak_stress"] > 0.0 && r["n"] == 1.0, "{r:?}");
    }
    // Figure 8(b, d): the extension histogram of the intact bonds is a probability density,
    // and at T* = 1e-7 and 10 % strain the bonds are stretched on average (mean extension > 0).
    let csv = std::fs::read_to_string(
        tmp.path()
            .join("heterogeneity/figures/L8_p0.65_T1e-7_lam0.03_s0001/extension_histogram.csv"),
    )
    .unwrap();
    let rows: Vec<(f64, u64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (
                v[0].parse().unwrap(),
                v[1].parse().unwrap(),
                v[2].parse().unwrap(),
            )
        })
        .collect();
    let width = rows[1].0 - rows[0].0;
    let (count, mass): (u64, f64) = (
        rows.iter().map(|r| r.1).sum(),
        rows.iter().map(|r| r.2 * width).sum(),
    );
    let mean = rows.iter().map(|r| r.0 * r.1 as f64).sum::<f64>() / count as f64;
    assert!(
        count > 50 && (mass - 1.0).abs() < 1e-3 && mean > 0.0,
        "count {count}, mass {mass}, mean {mean}"
    );
}

#[test]
fn the_linear_figure_draws_its_panels_and_tables_from_its_own_grid_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    // An earlier, other scaled-down grid leaves its points in the same pool: p = 0.9 at two
    // sizes, each drawn on its own.
    let o = springnet(&[
        "reproduce",
        "linear",
        "--seeds",
        "2",
        "--sizes",
        "8,12",
        "--p-values",
        "0.9",
        "--out",
        out,
    ]);
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    // Without a terminal (a batch job's log) each point says when it starts and what it found.
    assert_eq!(log.matches("part 1 of 1: ").count(), 1, "{log}");
    assert!(
        log.contains("point 1 of 14: L8_p0.9_T1e-8")
            && log.contains("point 14 of 14: L12_p0.9_T1e-2"),
        "{log}"
    );
    assert_eq!(log.matches("E / mu = ").count(), 14, "{log}");
    assert_eq!(
        log.matches(", 2 networks (2 percolating), ").count(),
        14,
        "{log}"
    );
    for size in ["L8", "L12"] {
        let fig = tmp.path().join("linear");
        assert!(
            fig.join("figures")
                .join(size)
                .join("modulus_vs_p.svg")
                .exists(),
            "{size}"
        );
        let table =
            std::fs::read_to_string(fig.join("tables").join(size).join("modulus.csv")).unwrap();
        assert_eq!(
            table.lines().count(),
            8,
            "{size}: a header and 7 T*: {table}"
        );
    }
    let o = springnet(&[
        "reproduce",
        "linear",
        "--seeds",
        "2",
        "--sizes",
        "8",
        "--p-values",
        "0.55,0.62,0.7",
        "--quiet",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fig = tmp.path().join("linear");
    for name in [
        "modulus_vs_p.svg",
        "modulus_vs_tstar.svg",
        "modulus_rescaled.svg",
        "gamma_mech_vs_p.svg",
        "dr_fluc_vs_p.svg",
    ] {
        let text = std::fs::read_to_string(fig.join("figures").join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            text.contains("<svg") && text.len() > 2000,
            "{name} looks empty"
        );
    }
    // Panel (b) names each p's exponent (or that it has none).
    let b = std::fs::read_to_string(fig.join("figures/modulus_vs_tstar.svg")).unwrap();
    assert_eq!(
        b.matches("alpha = ").count() + b.matches("no fit").count(),
        3,
        "one legend entry per p of (b)"
    );
    // The table holds this grid's 3 p x 7 T* points and nothing of the p = 0.9 grid.
    let mut table = csv::Reader::from_path(fig.join("tables/modulus.csv")).unwrap();
    let header = table.headers().unwrap().clone();
    for column in [
        "L",
        "p",
        "tstar",
        "networks",
        "percolating",
        "E_over_mu",
        "E_sem_over_mu",
        "gamma_mech",
        "gamma_mech_sem",
        "dr_fluc_l0",
        "revision",
    ] {
        assert!(header.iter().any(|h| h == column), "{column} in {header:?}");
    }
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = table.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 21);
    for r in &rows {
        assert!(
            ["0.55", "0.62", "0.7"].contains(&&r[col("p")])
                && &r[col("L")] == "8"
                && &r[col("networks")] == "2"
                && &r[col("revision")] == "2",
            "{r:?}"
        );
    }
    // The fit table has its header even when no p has three usable points.
    let fits = std::fs::read_to_string(fig.join("tables/modulus_power_law.csv")).unwrap();
    assert!(fits.starts_with("p,alpha,alpha_se,prefactor,tstar_min,tstar_max,points,left_out,reduced_chi2,alpha_equal_weights,alpha_equal_weights_se,alpha_se_networks,alpha_equal_weights_se_networks\n"), "{fits}");
    assert!(fig.join("tables/modulus_local_exponent.csv").exists());
    // reproduce.json counts the networks of this grid's 21 points and what they cost.
    let record = support::read_json(&fig.join("reproduce.json"));
    assert_eq!(record["runs_finished"], 42, "{record}");
    assert!(
        record["run_core_seconds"].as_f64().unwrap() > 0.0,
        "{record}"
    );
    // In LAMMPS every point is `springnet modulus --engine lammps` (tests/modulus.rs runs one
    // against the native protocol), in a pool of its own.
    let lammps = springnet(&[
        "reproduce",
        "linear",
        "--engine",
        "lammps",
        "--np",
        "2",
        "--dry-run",
        "--out",
        out,
    ]);
    assert!(
        lammps.status.success(),
        "{}",
        String::from_utf8_lossy(&lammps.stderr)
    );
    let plan = String::from_utf8_lossy(&lammps.stdout);
    for (what, count) in [
        ("modulus --size 128 ", 77),
        ("--engine lammps --np 2 --out ", 77),
        ("_lammps/L128_p", 77),
        ("_native/", 0),
    ] {
        assert_eq!(plan.matches(what).count(), count, "{what}: {plan}");
    }
}

#[test]
fn p_values_and_sizes_pick_part_of_a_figure_with_the_papers_network_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let o = springnet(&[
        "reproduce",
        "size",
        "--p-values",
        "0.65",
        "--sizes",
        "8,256",
        "--seeds",
        "40",
        "--dry-run",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = String::from_utf8_lossy(&o.stdout);
    // L = 8 with 40 of the 60 networks of L <= 128, L = 256 with the 30 of its group; only
    // the (0.65, 0.03) pair.
    assert!(
        plan.contains("--sizes 8 --p-values 0.65") && plan.contains("--lambdas 0.03 --seeds 40"),
        "{plan}"
    );
    assert!(
        plan.contains("--sizes 256 --p-values 0.65") && plan.contains("--lambdas 0.03 --seeds 30"),
        "{plan}"
    );
    assert_eq!(plan.matches("\n    sweep ").count(), 2, "{plan}");
    assert!(plan.contains("p = 0.65 of 0.56,0.65,0.8,0.9"), "{plan}");
    // A p the figure does not have: exit 2, naming it.
    let o = springnet(&[
        "reproduce",
        "size",
        "--p-values",
        "0.61",
        "--dry-run",
        "--out",
        out,
    ]);
    let err = refused(&o);
    assert!(err.contains("--p-values") && err.contains("0.61"), "{err}");
    // MPI ranks for native runs: refused before a calibration is made or cached.
    let fresh = tempfile::tempdir().unwrap();
    let o = springnet(&[
        "reproduce",
        "nonlinear",
        "--np",
        "2",
        "--dry-run",
        "--out",
        fresh.path().to_str().unwrap(),
    ]);
    let err = refused(&o);
    assert!(
        err.contains("--np and --lmp are for --engine lammps"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(fresh.path()).unwrap().count(),
        0,
        "something was written"
    );
}

/// The stderr of a command that must have been refused as bad input (exit 2).
fn refused(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    err
}

#[test]
fn emitting_slurm_writes_an_array_per_part_and_a_submit_script() {
    let tmp = tempfile::tempdir().unwrap();
    let o = springnet(&[
        "reproduce",
        "nonlinear",
        "--seeds",
        "1",
        "--sizes",
        "8",
        "--emit",
        "slurm",
        "--quiet",
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fig = tmp.path().join("nonlinear");
    let submit = std::fs::read_to_string(fig.join("submit.sh")).unwrap();
    // Two parts: p = 0.56 and the p list of panel (e), both on the fast path (validated for
    // unbreakable networks up to T* = 1e-2).
    for k in 1..=2 {
        let script = fig.join(format!("part{k}/sweep.slurm"));
        assert!(
            script.exists() && submit.contains(&script.display().to_string()),
            "part {k}: {submit}"
        );
    }
    assert!(
        !fig.join("part3").exists() && submit.matches("sbatch").count() == 2,
        "{submit}"
    );
    // The linear modulus protocol is validated on the fast path up to T* = 1e-2: one array, every
    // point on it.
    let o = springnet(&[
        "reproduce",
        "linear",
        "--seeds",
        "1",
        "--sizes",
        "4",
        "--emit",
        "slurm",
        "--quiet",
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let array = std::fs::read_to_string(tmp.path().join("linear/part1/modulus.slurm")).unwrap();
    assert!(
        array.contains("--scheme fast")
            && !array.contains("--scheme paper")
            && array.contains("--tstar 1e-2"),
        "{array}"
    );
    assert!(!tmp.path().join("linear/part2").exists());
    // Every friction of the supplement's figure S4 runs on the fast path, damp = 0.01 included
    // (at its smaller step, which the run folder's summary states).
    let o = springnet(&[
        "reproduce",
        "driving",
        "--seeds",
        "1",
        "--sizes",
        "8",
        "--dry-run",
        "--out",
        tmp.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = String::from_utf8_lossy(&o.stdout);
    let sweeps: Vec<&str> = plan
        .lines()
        .filter(|l| l.trim_start().starts_with("sweep "))
        .collect();
    assert!(
        sweeps.iter().any(|c| c.contains("--damp 0.01 "))
            && sweeps.iter().all(|c| c.contains("--scheme fast")),
        "{plan}"
    );
    assert!(!plan.contains("run on the paper's scheme"), "{plan}");
    assert!(
        !fig.join("figures").exists(),
        "nothing drawn before the arrays ran"
    );
}

/// `reproduce all --dry-run` prints every figure's parts with an estimate and one total line,
/// from a calibration it caches in --out and measures again for another binary; after a real
/// run the finished runs are counted as done, and reproduce.json holds the estimate made
/// before the runs next to what they cost.
#[test]
fn the_estimate_counts_every_figure_caches_its_calibration_and_learns_from_finished_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let scale = ["--seeds", "1", "--sizes", "8", "--p-values", "0.65"];
    let dry = |figure: &str, extra: &[&str]| {
        let mut args = vec!["reproduce", figure];
        args.extend(extra);
        args.extend(["--dry-run", "--out", out]);
        let o = springnet(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            String::from_utf8_lossy(&o.stdout).to_string(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (plan, notes) = dry("all", &["--seeds", "1", "--sizes", "8"]);
    for figure in Figure::ALL {
        assert!(
            plan.contains(&format!(
                "reproduce {} (figure {})",
                figure.name(),
                figure.number()
            )),
            "{plan}"
        );
    }
    // Figure 5 draws on figure 4's runs: counted once.
    let figure5 = plan
        .lines()
        .find(|l| l.starts_with("  figure 5: "))
        .unwrap();
    assert!(
        figure5.contains("counted in an earlier part") && figure5.contains(": 0 core-hours"),
        "{figure5}"
    );
    let parts = plan
        .lines()
        .filter(|l| l.contains(" runs (") && l.contains(" scheme): "))
        .count();
    let estimates = plan
        .lines()
        .filter(|l| l.trim_start().starts_with("estimate: "))
        .count();
    assert_eq!(parts, estimates, "{plan}");
    let total = plan.lines().last().unwrap();
    let hours: f64 = total
        .strip_prefix("total: ")
        .and_then(|t| t.split(" core-hours").next())
        .and_then(|h| h.parse().ok())
        .unwrap_or_else(|| panic!("no total line: {total}"));
    assert!(hours > 0.0, "{total}");
    assert!(
        notes.contains("calibrating: three pairs of short runs at L = 8"),
        "{notes}"
    );
    let calibration = tmp.path().join("calibration.json");
    let cached = std::fs::read_to_string(&calibration).unwrap();
    assert!(cached.contains("\"L8 fast\""), "{cached}");

    // Cached: no new measurement; another binary's calibration is measured again.
    let (_, notes) = dry("macro", &scale);
    assert!(!notes.contains("calibrating"), "{notes}");
    std::fs::write(
        &calibration,
        cached.replace("springnet ", "springnet-other "),
    )
    .unwrap();
    let (_, notes) = dry("macro", &scale);
    assert!(notes.contains("calibrating"), "{notes}");

    // A real run of part of the grid: its runs are finished in the estimate of a larger one.
    let mut args = vec!["reproduce", "macro"];
    args.extend(scale);
    args.extend(["--quiet", "--out", out]);
    let o = springnet(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let record: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("macro/reproduce.json")).unwrap(),
    )
    .unwrap();
    let estimate = &record["estimate"];
    assert_eq!(estimate["runs"], 7, "{record}");
    assert_eq!(estimate["finished"], 0, "{record}");
    assert!(estimate["core_seconds"].as_f64().unwrap() > 0.0, "{record}");
    assert!(
        record["run_core_seconds"].as_f64().unwrap() > 0.0,
        "{record}"
    );
    let (plan, _) = dry(
        "macro",
        &["--seeds", "2", "--sizes", "8", "--p-values", "0.65"],
    );
    assert!(plan.contains("14 runs (7 finished)"), "{plan}");
}

/// The rows of a CSV file as maps from column name to text.
fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|row| {
            header
                .iter()
                .cloned()
                .zip(row.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn the_quasistatic_reference_draws_figure_4d_against_both_references() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().to_str().unwrap();
    let scale = ["--seeds", "3", "--sizes", "16", "--p-values", "0.65,0.9"];
    let reproduce = |extra: &[&str]| {
        let mut args = vec!["reproduce", "macro", "--protocol", "aqs"];
        args.extend(scale);
        args.extend(extra);
        args.extend(["--out", out]);
        springnet(&args)
    };
    let o = reproduce(&["--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fig = tmp.path().join("macro");
    // The quasi-static runs: T* = 0, in a pool of their own whatever the scheme.
    let aqs = csv_rows(&fig.join("part2/results.csv"));
    assert!(
        !aqs.is_empty()
            && aqs
                .iter()
                .all(|r| r["tstar"].parse::<f64>().unwrap() == 0.0),
        "{aqs:?}"
    );
    assert!(tmp
        .path()
        .join("pool/aqs_lam0.03_step0.001_ftol0.0001_native/runs")
        .is_dir());
    let record = std::fs::read_to_string(fig.join("reproduce.json")).unwrap();
    assert!(
        record.contains("\"quasistatic_reference\": true")
            && record.contains("sweep --protocol aqs --sizes 16")
            && record.contains("--tstars 0e0"),
        "{record}"
    );
    // The recorded command is one a user can type: it finds its runs finished.
    let json: serde_json::Value = serde_json::from_str(&record).unwrap();
    let command = json["commands"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c.as_str())
        .find(|c| c.starts_with("sweep --protocol aqs"))
        .unwrap();
    let o = springnet(&command.split(' ').collect::<Vec<_>>());
    assert!(
        o.status.success(),
        "{command}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(csv_rows(&fig.join("part2/results.csv")), aqs, "{command}");
    for chart in [
        "peak_stress_ratio_vs_p_aqs.svg",
        "peak_stress_ratio_vs_p_lowest_tstar.svg",
    ] {
        assert!(fig.join("figures").join(chart).is_file(), "{chart}");
    }
    // Each ratio is the mean peak of the part's networks over the mean peak of the same
    // networks under the reference, recomputed here from the two parts' results.
    let dynamics = csv_rows(&fig.join("part1/results.csv"));
    let peak_mean = |rows: &[std::collections::HashMap<String, String>], p: f64, t: Option<f64>| {
        let peaks: Vec<f64> = rows
            .iter()
            .filter(|r| r["p"].parse::<f64>().unwrap() == p)
            .filter(|r| t.is_none_or(|t| r["tstar"].parse::<f64>().unwrap() == t))
            .map(|r| r["peak_stress"].parse::<f64>().unwrap())
            .collect();
        assert_eq!(peaks.len(), 3, "every network has a peak");
        peaks.iter().sum::<f64>() / 3.0
    };
    let ratios = csv_rows(&fig.join("tables/peak_stress_ratio.csv"));
    let by_reference = |name: &str| ratios.iter().filter(|r| r["reference"] == name).count();
    assert_eq!(by_reference("T* = 1e-7"), 14, "{ratios:?}");
    assert_eq!(by_reference("AQS (quasi-static, T* = 0)"), 14, "{ratios:?}");
    for row in &ratios {
        let (p, t): (f64, f64) = (row["p"].parse().unwrap(), row["tstar"].parse().unwrap());
        let reference = match row["reference"].as_str() {
            "T* = 1e-7" => peak_mean(&dynamics, p, Some(1e-7)),
            _ => peak_mean(&aqs, p, None),
        };
        let expected = peak_mean(&dynamics, p, Some(t)) / reference;
        let got: f64 = row["ratio"].parse().unwrap();
        assert!(
            (got - expected).abs() < 1e-12 * expected,
            "{row:?}: {expected}"
        );
        assert!(row["ratio_sem"].parse::<f64>().unwrap() >= 0.0);
    }
    // The lowest T* against itself is 1 exactly; against AQS it is a measurement.
    let at_lowest = |name: &str| {
        ratios
            .iter()
            .filter(|r| r["reference"] == name && r["tstar"] == "0.0000001")
            .map(|r| r["ratio"].parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(at_lowest("T* = 1e-7"), [1.0, 1.0]);
    assert!(at_lowest("AQS (quasi-static, T* = 0)")
        .iter()
        .all(|&r| r != 1.0));

    // Resumed: the estimate finds every run finished; at L = 32 the quasi-static runs are
    // costed from those at L = 16 times (32 / 16)^3, the rule's second step.
    let o = reproduce(&["--dry-run"]);
    let plan = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(plan.contains("figure 4: 48 runs (48 finished)"), "{plan}");
    let mut args = vec![
        "reproduce",
        "macro",
        "--protocol",
        "aqs",
        "--seeds",
        "3",
        "--sizes",
    ];
    args.extend(["32", "--p-values", "0.65,0.9", "--dry-run", "--out", out]);
    let o = springnet(&args);
    let plan = String::from_utf8_lossy(&o.stdout).to_string();
    let line = plan
        .lines()
        .skip_while(|l| !l.contains("(quasi-static, no time step)"))
        .nth(1)
        .unwrap_or_else(|| panic!("{plan}"));
    let hours: f64 = line
        .split("): ")
        .nth(1)
        .and_then(|h| h.split(" core-hours").next())
        .and_then(|h| h.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    let wall_at = |p: f64| {
        let w: Vec<f64> = aqs
            .iter()
            .filter(|r| r["p"].parse::<f64>().unwrap() == p)
            .map(|r| r["wall_seconds"].parse::<f64>().unwrap())
            .collect();
        w.iter().sum::<f64>() / w.len() as f64
    };
    let expected = 3.0 * 8.0 * (wall_at(0.65) + wall_at(0.9)) / 3600.0;
    assert!(
        (hours - expected).abs() <= 0.006 * expected,
        "{line}: {expected}"
    );
    assert!(!line.contains("an upper bound"), "{line}");

    // Drawn again without the reference: the figure is drawn anew, nothing of the quasi-static
    // drawing stays.
    let mut args = vec!["reproduce", "macro", "--plot-only", "--quiet"];
    args.extend(scale);
    args.extend(["--out", out]);
    let o = springnet(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(fig.join("figures/peak_stress_ratio_vs_p.svg").is_file());
    for gone in [
        "figures/part2",
        "figures/peak_stress_ratio_vs_p_aqs.svg",
        "tables/peak_stress_ratio.csv",
        "tables/part2_results.csv",
    ] {
        assert!(!fig.join(gone).exists(), "{gone}");
    }
    // --emit slurm says how to draw the figure it wrote, with the reference.
    let slurm = tempfile::tempdir().unwrap();
    let o = springnet(&[
        "reproduce",
        "macro",
        "--protocol",
        "aqs",
        "--seeds",
        "1",
        "--sizes",
        "8",
        "--p-values",
        "0.9",
        "--emit",
        "slurm",
        "--out",
        slurm.path().to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(
            "reproduce macro --plot-only --seeds 1 --sizes 8 --p-values 0.9 --protocol aqs"
        ),
        "{err}"
    );

    // Refused: a figure with no athermal reference drawn, every figure, and LAMMPS, which
    // breaks no bond inside minimize; nothing written.
    let fresh = tempfile::tempdir().unwrap();
    for (figure, extra, says) in [
        ("linear", &[][..], "figure linear draws nothing"),
        ("all", &[][..], "all (every figure) draws nothing"),
        ("macro", &["--engine", "lammps"][..], "native only"),
    ] {
        let mut args = vec!["reproduce", figure, "--protocol", "aqs"];
        args.extend(extra);
        args.extend(["--out", fresh.path().to_str().unwrap()]);
        let err = refused(&springnet(&args));
        assert!(
            err.contains("--protocol aqs") && err.contains(says),
            "{err}"
        );
    }
    assert_eq!(std::fs::read_dir(fresh.path()).unwrap().count(), 0);
}
