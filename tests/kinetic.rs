//! At the library level: how a scheme's reported temperature counts kinetic energy that is not
//! thermal, such as the non-affine drift of a network under extension.
//!
//! - LAMMPS's scheme reports full-step velocities, which count it once.
//! - GJF reports half-step velocities, which count it 1 + dt / (2 damp) times
//!   (`springnet::integrate::gjf::reported_excess_weight`).
//!
//! That is why the fast path's mean temperature under extension sits a little above LAMMPS's
//! (docs/accuracy.md).

use springnet::integrate::gjf::reported_excess_weight;
use springnet::integrate::IntegratorKind;
use springnet::network::Network;
use springnet::observe::TraceRow;
use springnet::protocol::fracture;
use springnet::protocol::sink::MemorySink;
use springnet::scene::{RunConfig, Scene, Scheme};

fn scene(tstar: f64, scheme: Option<Scheme>, integrator: Option<(IntegratorKind, f64)>) -> Scene {
    Scene {
        tstar: Some(tstar),
        scheme,
        integrator: integrator.map(|i| i.0),
        dt: integrator.map(|i| i.1),
        ..Default::default()
    }
}

fn run(scene: Scene) -> (RunConfig, MemorySink, usize) {
    let cfg = scene.validate().unwrap();
    let network = Network::triangular(cfg.size, cfg.p, cfg.seed).unwrap();
    let mut sink = MemorySink::default();
    let outcome = fracture::run(&cfg, &network, &mut sink).unwrap();
    (cfg, sink, outcome.n_bonds)
}

/// The trace of a drift-only run: T* = 0 (no noise), unbreakable, L = 24, p = 0.65 (below the
/// rigidity threshold, so strongly non-affine), the paper's strain rate to strain 0.01.
fn drift_trace(integrator: Option<(IntegratorKind, f64)>) -> Vec<TraceRow> {
    let mut s = scene(0.0, None, integrator);
    s.size = Some(24);
    s.p = Some(0.65);
    s.unbreakable = Some(true);
    s.erate = Some(0.001);
    s.max_strain = Some(0.01);
    s.equilibrate = Some(0.0);
    s.seed = Some(3);
    run(s).1.rows
}

#[test]
fn gjf_counts_the_drift_kinetic_energy_one_plus_dt_over_two_damp_times() {
    let mirror = drift_trace(None);
    // After the start-up transient (1 tau), the drift carries a steady kinetic energy.
    let window = |t: &[TraceRow]| {
        t.iter()
            .filter(|r| r.strain > 0.001)
            .map(|r| r.temperature)
            .sum::<f64>()
    };
    let reference = window(&mirror);
    assert!(
        reference > 0.0,
        "no drift kinetic energy at T* = 0: the test would be empty"
    );
    for dt in [0.01, 0.02] {
        let gjf = drift_trace(Some((IntegratorKind::Gjf, dt)));
        assert_eq!(
            gjf.len(),
            mirror.len(),
            "trace rows are every 0.1 tau in both"
        );
        let ratio = window(&gjf) / reference;
        let weight = reported_excess_weight(dt, 0.1);
        assert!(
            (ratio / weight - 1.0).abs() < 0.005,
            "dt = {dt}: GJF / mirror drift temperature {ratio}, expected {weight}"
        );
    }
}
