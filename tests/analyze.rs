//! Descriptors of run folders, at the library level and through `springnet analyze`: hand-made
//! traces with known answers, and the position-based series (kurtosis, non-affinity) computed
//! live and from dump files agreeing exactly.

mod support;

use springnet::network::Network;
use springnet::observe::descriptors::{sample_steps, DescriptorRow};
use springnet::observe::TraceRow;
use springnet::protocol::fracture;
use springnet::protocol::observers::{DescriptorSampler, DumpOptions, DumpWriter};
use springnet::protocol::tap::Tap;
use springnet::rundir::{self, FolderSink};
use springnet::scene::Scene;
use springnet::study::folder_analysis::{analyse, analyze_folder, stress_ratio, AnalyzeOptions};

fn rows(stress: &[f64], broken: &[u64]) -> Vec<TraceRow> {
    stress
        .iter()
        .zip(broken)
        .enumerate()
        .map(|(k, (&s, &b))| TraceRow {
            step: k as u64 * 100,
            time: k as f64 * 0.1,
            strain: k as f64 * 0.01,
            stress: s,
            temperature: 0.0,
            broken: b,
            stress_virial: s,
            ly: 1.0,
            bonds: 100 - b,
        })
        .collect()
}

#[test]
fn hand_made_folder_with_two_drops_gives_known_descriptors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let trace = rows(
        &[0.0, 0.2, 0.5, 0.4, 0.3, 0.45, 0.3, 0.05, 0.05],
        &[0, 0, 0, 2, 5, 5, 20, 40, 40],
    );
    let mut w = csv::Writer::from_path(dir.join("trace.csv")).unwrap();
    for r in &trace {
        w.serialize(r).unwrap();
    }
    w.flush().unwrap();
    std::fs::write(
        dir.join("broken.csv"),
        "step,strain,bond,i,j\n300,0.03,7,1,2\n",
    )
    .unwrap();
    // A kurtosis series: rises to 3 before the peak (0.02), smallest near it is 1 at 0.03.
    let series = [
        (0.0, 0.5),
        (0.01, 3.0),
        (0.02, 2.0),
        (0.03, 1.0),
        (0.06, -1.0),
    ];
    let desc: Vec<DescriptorRow> = series
        .iter()
        .enumerate()
        .map(|(k, &(e, kap))| DescriptorRow {
            step: k as u64,
            strain: e,
            bonds: 100,
            kurtosis: Some(kap),
            gamma: (e > 0.0).then_some(10.0 * e),
        })
        .collect();
    let mut w = csv::Writer::from_path(dir.join("descriptors.csv")).unwrap();
    for r in &desc {
        w.serialize(r).unwrap();
    }
    w.flush().unwrap();

    let out = support::command()
        .args([
            "analyze",
            dir.to_str().unwrap(),
            "--kappa-window",
            "0.01",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let a = support::read_json(&dir.join("analysis.json"));
    assert_eq!(a["peak_stress"], 0.5);
    assert_eq!(a["peak_strain"], 0.02);
    assert!((a["max_stress_drop"].as_f64().unwrap() - 0.4).abs() < 1e-12);
    assert_eq!(a["broken_fraction_at_peak"], 0.05);
    assert!((a["broken_fraction_post_peak"].as_f64().unwrap() - 0.35).abs() < 1e-12);
    assert_eq!(a["kappa_max"], 3.0);
    assert_eq!(
        a["kappa_min"], 1.0,
        "0.5 at strain 0 and -1 at 0.06 lie outside the +-0.01 window"
    );
    assert_eq!(a["positions_from"], "descriptors.csv");
    assert!((a["gamma_at_peak"].as_f64().unwrap() - 0.2).abs() < 1e-12);
    // Without a trace: exit 2.
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let out = support::command()
        .args(["analyze", empty.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn stress_ratio_interpolates_the_athermal_curve() {
    let thermal = rows(&[0.0, 0.1, 0.3], &[0, 0, 0]);
    let mut athermal = rows(&[0.0, 0.2, 0.4, 0.6], &[0; 4]);
    for (k, r) in athermal.iter_mut().enumerate() {
        r.strain = k as f64 * 0.02 / 3.0 * 1.5; // strains 0, 0.01, 0.02, 0.03
    }
    let ratio = stress_ratio(&thermal, &athermal);
    assert_eq!(ratio.len(), 2);
    assert!((ratio[0].ratio - 0.5).abs() < 1e-12);
    assert!((ratio[1].ratio - 0.75).abs() < 1e-12);
    assert!(analyse(&thermal, 10, &[], &AnalyzeOptions::default())
        .kappa_max
        .is_none());
}

#[test]
fn live_series_and_dump_series_agree_and_sample_every_percent() {
    let over = Scene {
        size: Some(16),
        p: Some(0.8),
        tstar: Some(1e-5),
        erate: Some(0.01),
        max_strain: Some(0.08),
        equilibrate: Some(1.0),
        until_failure: Some(false),
        ..Scene::default()
    };
    let cfg = Scene::default_scene().overlay(&over).validate().unwrap();
    let net = Network::triangular(cfg.size, cfg.p, cfg.seed).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let every = sample_steps(0.01, cfg.strain_rate, cfg.dt, cfg.thermo);
    assert_eq!(every, 1000);
    let mut folder = FolderSink::create(&dir).unwrap();
    let (outcome, live) = {
        let mut dump = Tap::new(
            &mut folder,
            DumpWriter::create(
                &dir,
                DumpOptions {
                    every,
                    equilibrates: cfg.equilibrate_steps > 0,
                    bonds_from: None,
                },
            )
            .unwrap(),
        );
        let (outcome, live) = {
            let mut sink = Tap::new(&mut dump, DescriptorSampler::new(every, every));
            let outcome = fracture::run(&cfg, &net, &mut sink).unwrap();
            (outcome, sink.observer.series.rows)
        };
        dump.observer.finish().unwrap();
        (outcome, live)
    };
    let any = folder.rows.last().unwrap().broken > 0;
    folder.finish(any).unwrap();
    let totals = rundir::RunTotals {
        wall_seconds: 0.0,
        ..(&outcome).into()
    };
    let summary = rundir::summarise("native", &cfg, totals, &folder.rows);
    rundir::write_summary(&dir, &summary).unwrap();

    // One sample at every percent of strain, 0 included; kurtosis defined, Gamma from 1 % on.
    assert_eq!(live.len(), 9);
    for (k, r) in live.iter().enumerate() {
        assert!((r.strain - 0.01 * k as f64).abs() < 1e-9, "{r:?}");
        assert!(r.kurtosis.is_some());
        assert_eq!(r.gamma.is_some(), k > 0);
    }
    let analysis = analyze_folder(&dir, None, None, &AnalyzeOptions::default()).unwrap();
    assert_eq!(analysis.positions_from, "dump");
    let mut r = csv::Reader::from_path(dir.join("descriptors.csv")).unwrap();
    let from_dump: Vec<DescriptorRow> = r.deserialize().collect::<Result<_, _>>().unwrap();
    assert_eq!(from_dump.len(), live.len());
    for (a, b) in from_dump.iter().zip(&live) {
        assert_eq!(a.bonds, b.bonds);
        let close = |x: Option<f64>, y: Option<f64>| match (x, y) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
            (None, None) => true,
            _ => false,
        };
        assert!(
            close(a.kurtosis, b.kurtosis) && close(a.gamma, b.gamma),
            "{a:?} vs {b:?}"
        );
    }
    assert!(analysis.kappa_max.is_some() && analysis.kappa_min.is_some());
}
