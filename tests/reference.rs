//! The committed LAMMPS reference runs (reference_data/, made by `make reference`) against fresh
//! native runs of the library on the same scenes: with LAMMPS's noise the same trajectory, and as
//! ensembles the same statistics (a wrong model is caught), without running LAMMPS.

use springnet::lammps::data::read_data_file;
use springnet::protocol::fracture::run;
use springnet::protocol::sink::MemorySink;
use springnet::rundir::Summary;
use std::path::Path;
use std::process::Command;

/// A native run into `out` of the true model or, for the validation of the comparison, of the
/// wrong one `perturbation`.
fn run_native_model(
    cfg: &springnet::scene::RunConfig,
    network: &springnet::network::Network,
    out: &Path,
    perturbation: &springnet::protocol::fracture::Perturbation,
) {
    let options = springnet::rundir::NativeRun::default();
    if *perturbation == springnet::protocol::fracture::Perturbation::NONE {
        let network = std::borrow::Cow::Borrowed(network);
        springnet::rundir::run_native(cfg, network, out, options).unwrap();
    } else {
        springnet::rundir::run_native_perturbed(cfg, network, perturbation, out, options).unwrap();
    }
}

#[test]
fn native_runs_reproduce_the_committed_lammps_trajectories() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_data");
    let mut checked = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        if !dir.join("summary.json").exists() {
            continue;
        }
        let summary = Summary::read(&dir).unwrap();
        assert_eq!(summary.engine, "lammps");
        let mut cfg = summary.scene.clone();
        cfg.noise = springnet::scene::NoiseKind::Lammps;
        let network = read_data_file(&dir.join("network.data")).unwrap().network;
        let mut sink = MemorySink::default();
        run(&cfg, &network, &mut sink).unwrap();
        let reference = springnet::observe::files::read_trace(&dir.join("trace.csv")).unwrap();
        assert_eq!(reference.len(), sink.rows.len(), "{}", dir.display());
        for (r, n) in reference.iter().zip(&sink.rows) {
            assert_eq!(
                (r.step, r.strain, r.broken),
                (n.step, n.strain, n.broken),
                "{} step {}",
                dir.display(),
                r.step
            );
            for (a, b, what) in [
                (r.stress, n.stress, "stress"),
                (r.temperature, n.temperature, "temperature"),
            ] {
                let ok = (a - b).abs() <= 1e-8 * a.abs().max(b.abs()) || (a - b).abs() <= 1e-12;
                assert!(
                    ok,
                    "{} step {}: {what} LAMMPS {a} native {b}",
                    dir.display(),
                    r.step
                );
            }
        }
        let broken = springnet::observe::files::read_broken(&dir.join("broken.csv")).unwrap();
        assert_eq!(broken, sink.broken, "{}", dir.display());
        checked += 1;
    }
    assert!(
        checked >= 9,
        "only {checked} reference runs found in {}",
        root.display()
    );
}

/// Fresh native runs of the reference ensemble's networks (independent noise, `--noise fast`)
/// into a run set; `wrong` perturbs the native model.
fn native_set_like_the_reference(
    dir: &Path,
    wrong: &springnet::protocol::fracture::Perturbation,
) -> std::path::PathBuf {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_data/ensemble_T1e-4");
    let set = dir.join("native");
    let mut runs: Vec<_> = std::fs::read_dir(&reference)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    runs.sort();
    for run_dir in runs {
        let summary = Summary::read(&run_dir).unwrap();
        let mut cfg = summary.scene.clone();
        cfg.noise = springnet::scene::NoiseKind::Fast;
        cfg.noise_seed = springnet::scene::derived_noise_seed(cfg.seed + 5_000_000);
        let network = springnet::network::Network::triangular(cfg.size, cfg.p, cfg.seed).unwrap();
        assert_eq!(
            network.bonds.len(),
            summary.n_bonds,
            "the seed rebuilds the reference network"
        );
        let out = set.join(run_dir.file_name().unwrap());
        run_native_model(&cfg, &network, &out, wrong);
    }
    set
}

#[test]
fn native_ensemble_agrees_statistically_with_the_committed_lammps_ensemble() {
    let tmp = tempfile::tempdir().unwrap();
    let native = native_set_like_the_reference(tmp.path(), &Default::default());
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_data/ensemble_T1e-4");
    let cmp =
        springnet::compare::report::compare_sets(&reference, &native, &Default::default()).unwrap();
    let differing: Vec<String> = cmp
        .differing()
        .map(springnet::compare::report::quantity_label)
        .collect();
    assert!(
        cmp.agree(),
        "native differs from the LAMMPS reference in {differing:?}"
    );
}

#[test]
fn a_wrong_native_model_is_caught_against_the_committed_lammps_ensemble() {
    let tmp = tempfile::tempdir().unwrap();
    let wrong = springnet::protocol::fracture::Perturbation {
        break_stretch: Some(0.035),
        ..Default::default()
    };
    let native = native_set_like_the_reference(tmp.path(), &wrong);
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_data/ensemble_T1e-4");
    let cmp =
        springnet::compare::report::compare_sets(&reference, &native, &Default::default()).unwrap();
    assert!(!cmp.agree(), "lambda = 0.035 went unnoticed");
}

/// The committed LAMMPS runs at the paper's size (reference_data/`name`/lammps: L = 128, the
/// paper's scheme) in a temporary run set, their broken.csv unpacked.
fn paper_size_lammps_set(name: &str, dir: &Path) -> std::path::PathBuf {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference_data")
        .join(name)
        .join("lammps");
    let set = dir.join(name);
    for run in std::fs::read_dir(&committed)
        .unwrap()
        .map(|e| e.unwrap().path())
    {
        let to = set.join(run.file_name().unwrap());
        std::fs::create_dir_all(&to).unwrap();
        for f in ["trace.csv", "summary.json", "status.json"] {
            std::fs::copy(run.join(f), to.join(f)).unwrap();
        }
        let unpacked = Command::new("gunzip")
            .arg("-c")
            .arg(run.join("broken.csv.gz"))
            .output()
            .unwrap();
        assert!(unpacked.status.success(), "gunzip {}", run.display());
        std::fs::write(to.join("broken.csv"), unpacked.stdout).unwrap();
    }
    set
}

/// The fast path ([`springnet::scene::FAST_SCHEME`]) on the same networks, with independent noise, as
/// `springnet crosscheck --scheme fast` runs them.
fn fast_path_set_like(
    lammps_set: &Path,
    dir: &Path,
    wrong: &springnet::protocol::fracture::Perturbation,
) -> std::path::PathBuf {
    let set = dir.join("native");
    for run in std::fs::read_dir(lammps_set)
        .unwrap()
        .map(|e| e.unwrap().path())
    {
        let summary = Summary::read(&run).unwrap();
        let fast = springnet::scene::FAST_SCHEME;
        let mut cfg = summary.scene.at_timestep(fast.integrator, fast.dt).unwrap();
        cfg.noise = springnet::scene::NoiseKind::Fast;
        cfg.noise_seed = springnet::scene::derived_noise_seed(cfg.seed ^ 0x0005_eed0_0000_0000);
        let network = springnet::network::Network::triangular(cfg.size, cfg.p, cfg.seed).unwrap();
        run_native_model(&cfg, &network, &set.join(run.file_name().unwrap()), wrong);
    }
    set
}

#[test]
fn the_fast_path_agrees_with_the_committed_lammps_runs_at_the_papers_size_and_a_wrong_model_does_not(
) {
    let tmp = tempfile::tempdir().unwrap();
    // T* = 1e-5 (to strain 0.15) and 1e-4 (to 0.12): the two cross-checks of reference_data/.
    for name in ["crosscheck_L128_T1e-5", "crosscheck_L128_T1e-4"] {
        let lammps = paper_size_lammps_set(name, tmp.path());
        let native = fast_path_set_like(
            &lammps,
            &tmp.path().join(format!("{name}_fast")),
            &Default::default(),
        );
        let cmp = springnet::compare::report::compare_sets(&lammps, &native, &Default::default())
            .unwrap();
        let differing: Vec<String> = cmp
            .differing()
            .map(springnet::compare::report::quantity_label)
            .collect();
        assert!(
            cmp.agree(),
            "{name}: the fast path differs from LAMMPS at L = 128 in {differing:?}"
        );
    }
    let lammps = tmp.path().join("crosscheck_L128_T1e-4");
    let wrong = springnet::protocol::fracture::Perturbation {
        break_stretch: Some(0.033),
        ..Default::default()
    };
    let native = fast_path_set_like(&lammps, &tmp.path().join("wrong"), &wrong);
    let cmp =
        springnet::compare::report::compare_sets(&lammps, &native, &Default::default()).unwrap();
    assert!(
        !cmp.agree(),
        "lambda = 0.033 instead of 0.03 went unnoticed at L = 128"
    );
}
