//! Resume at the library level, deterministically: a run keeps every checkpoint it takes (in the
//! equilibration and in the deformation), and the run resumed from each one must produce exactly
//! the rows of the uninterrupted run after it: same doubles, same broken bonds, same outcome.
//! (tests/resume_cli.rs kills and resumes the real binary.)

use springnet::network::Network;
use springnet::observe::{BrokenRow, TraceRow};
use springnet::protocol::checkpoint::{Checkpoint, OutputMarks};
use springnet::protocol::fracture::{self, Control};
use springnet::protocol::phase::Phase;
use springnet::protocol::sink::RunSink;
use springnet::scene::{NoiseKind, Scene};
use std::io;

#[derive(Default)]
struct Capture {
    rows: Vec<TraceRow>,
    broken: Vec<BrokenRow>,
    checkpoints: Vec<Checkpoint>,
}

impl RunSink for Capture {
    fn row(&mut self, row: &TraceRow) -> io::Result<()> {
        self.rows.push(row.clone());
        Ok(())
    }
    fn broken(&mut self, rows: &[BrokenRow]) -> io::Result<()> {
        self.broken.extend_from_slice(rows);
        Ok(())
    }
    fn checkpoint(&mut self, checkpoint: &mut Checkpoint) -> io::Result<()> {
        checkpoint.outputs = OutputMarks {
            trace_rows: self.rows.len() as u64,
            broken_rows: self.broken.len() as u64,
            ..Default::default()
        };
        // Through the bytes, as a resume from disk would see it.
        self.checkpoints
            .push(Checkpoint::from_bytes(&checkpoint.to_bytes(), "memory").unwrap());
        Ok(())
    }
}

fn check_every_resume(noise: NoiseKind, tstar: f64) {
    let (cfg, network) = scene_and_lattice(noise, tstar);
    check_resumes(&cfg, &network, &format!("{noise:?} T* = {tstar}"));
}

fn scene_and_lattice(noise: NoiseKind, tstar: f64) -> (springnet::scene::RunConfig, Network) {
    let scene = Scene {
        size: Some(16),
        p: Some(0.8),
        tstar: Some(tstar),
        erate: Some(0.01),
        max_strain: Some(0.12),
        equilibrate: Some(1.5),
        noise: Some(noise),
        until_failure: Some(true),
        ..Default::default()
    };
    let cfg = scene.validate().unwrap();
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed).unwrap();
    (cfg, network)
}

/// Every checkpoint of the run of `cfg` on `network` resumes to the uninterrupted run's rows.
fn check_resumes(cfg: &springnet::scene::RunConfig, network: &Network, label: &str) {
    let mut full = Capture::default();
    let control = Control {
        checkpoint_every: Some(700),
        stop: None,
    };
    let outcome =
        fracture::run_controlled(cfg, std::borrow::Cow::Borrowed(network), control, &mut full)
            .unwrap();
    assert!(full
        .checkpoints
        .iter()
        .any(|c| c.progress.phase == Phase::Equilibrate));
    assert!(full
        .checkpoints
        .iter()
        .any(|c| c.progress.phase == Phase::Deform));
    assert!(!full.broken.is_empty(), "the scene should break bonds");
    for cp in &full.checkpoints {
        let what = format!(
            "{label}, from the {:?} step {}",
            cp.progress.phase, cp.progress.step
        );
        let mut resumed = Capture {
            rows: full.rows[..cp.outputs.trace_rows as usize].to_vec(),
            broken: full.broken[..cp.outputs.broken_rows as usize].to_vec(),
            checkpoints: Vec::new(),
        };
        let again = fracture::resume(cp.clone(), Control::default(), &mut resumed).unwrap();
        assert!(resumed.rows == full.rows, "{what}: trace rows differ");
        assert!(resumed.broken == full.broken, "{what}: broken bonds differ");
        assert_eq!(
            (
                again.n_bonds,
                again.failure_strain,
                again.steps,
                again.rebuilds
            ),
            (
                outcome.n_bonds,
                outcome.failure_strain,
                outcome.steps,
                outcome.rebuilds
            ),
            "{what}"
        );
    }
}

#[test]
fn every_checkpoint_resumes_to_the_same_rows_with_fast_noise() {
    check_every_resume(NoiseKind::Fast, 1e-4);
}

#[test]
fn every_checkpoint_resumes_to_the_same_rows_with_lammps_noise() {
    check_every_resume(NoiseKind::Lammps, 1e-4);
}

#[test]
fn every_checkpoint_resumes_to_the_same_rows_at_zero_temperature() {
    check_every_resume(NoiseKind::Fast, 0.0);
}

#[test]
fn a_network_of_its_own_springs_resumes_with_them() {
    use springnet::network::Harmonic;
    // One bond type, not the scene's spring: a resume that fell back to K = mu / 2 would differ.
    let (cfg, mut network) = scene_and_lattice(NoiseKind::Fast, 1e-4);
    network.coeffs = vec![Harmonic { k: 350.0, r0: 1.01 }];
    check_resumes(&cfg, &network, "one type of its own");
    // Three types, their rest lengths from the (jiggled) geometry, a rupture stretch by type,
    // mass 2: a resume must not take rest lengths from the checkpoint's deformed geometry.
    let (mut cfg, mut network) = scene_and_lattice(NoiseKind::Lammps, 1e-4);
    for k in 0..network.n_nodes() {
        network.x[k] += 0.02 * (k as f64 * 0.37).sin();
    }
    for (b, bond) in network.bonds.iter_mut().enumerate() {
        bond.kind = (b % 3) as u32;
    }
    network.coeffs = vec![
        Harmonic { k: 500.0, r0: 1.0 },
        Harmonic { k: 300.0, r0: 1.0 },
        Harmonic { k: 700.0, r0: 1.0 },
    ];
    cfg.rest_length = springnet::scene::RestLength::Initial;
    cfg.break_stretch_by_type.insert(2, 0.04);
    cfg.mass = 2.0;
    check_resumes(&cfg, &network, "three types, initial rest lengths, mass 2");
}

/// Rupture on during the equilibration: checkpoints taken after bonds broke there resume to
/// the same rows, and the broken rows of the equilibration carry steps up to 0.
#[test]
fn every_checkpoint_resumes_with_rupture_during_the_equilibration() {
    for noise in [NoiseKind::Fast, NoiseKind::Lammps] {
        let (mut cfg, network) = scene_and_lattice(noise, 3e-4);
        (cfg.break_during_equilibration, cfg.until_failure) = (true, false);
        let mut full = Capture::default();
        fracture::run(&cfg, &network, &mut full).unwrap();
        let during = full.broken.iter().filter(|b| b.step <= 0).count();
        assert!(
            during > 0,
            "{noise:?}: nothing broke during the equilibration"
        );
        assert!(full.broken.iter().all(|b| b.step > 0 || b.strain == 0.0));
        assert_eq!(full.rows[0].broken, during as u64, "{noise:?}");
        check_resumes(
            &cfg,
            &network,
            &format!("{noise:?}, rupture in equilibration"),
        );
    }
}

/// A network that melts during the equilibration fails there: at strain 0, and a run to
/// failure stops at the deformation's first trace row.
#[test]
fn a_network_that_fails_during_the_equilibration_stops_at_the_first_row() {
    let (mut cfg, network) = scene_and_lattice(NoiseKind::Fast, 3e-3);
    cfg.break_during_equilibration = true;
    let mut capture = Capture::default();
    let outcome = fracture::run(&cfg, &network, &mut capture).unwrap();
    assert_eq!(outcome.failure_strain, Some(0.0));
    assert_eq!(capture.rows.len(), 1);
    assert!(capture.broken.iter().all(|b| b.step <= 0));
    assert_eq!(outcome.n_bonds, network.bonds.len());
}
