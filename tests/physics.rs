//! Physics invariants of the library with known answers: the full lattice's modulus,
//! equipartition, energy conservation without friction, and the rupture rule in a running
//! simulation.

use springnet::forces::{self, Spring};
use springnet::integrate::lammps::{Langevin, VelocityVerlet};
use springnet::network::Network;
use springnet::noise::{CounterNoise, Silent};
use springnet::protocol::engine::Engine;
use springnet::protocol::fracture::run;
use springnet::protocol::sink::MemorySink;
use springnet::scene::Scene;

const SPRING: Spring = Spring {
    k: 500.0,
    rest_length: 1.0,
};

#[test]
fn full_lattice_modulus_is_the_p_wave_modulus() {
    // p = 1, T* = 0, unbreakable, quasi-static small strain: sigma / eps -> 3 sqrt(3) / 4.
    let scene = Scene {
        size: Some(8),
        p: Some(1.0),
        tstar: Some(0.0),
        unbreakable: Some(true),
        erate: Some(0.001),
        max_strain: Some(0.002),
        equilibrate: Some(0.0),
        ..Default::default()
    };
    let cfg = scene.validate().unwrap();
    let net = Network::triangular(8, 1.0, 1).unwrap();
    let mut sink = MemorySink::default();
    run(&cfg, &net, &mut sink).unwrap();
    let last = sink.rows.last().unwrap();
    let modulus = last.stress / last.strain;
    let expected = 3.0 * 3f64.sqrt() / 4.0;
    assert!(
        (modulus / expected - 1.0).abs() < 0.01,
        "modulus {modulus} vs {expected}"
    );
    // And the kinetic part is negligible at T = 0 in this quasi-static pull.
    assert!((last.stress - last.stress_virial).abs() < 1e-3 * last.stress);
}

#[test]
fn equipartition_at_rest() {
    // p = 1, T* = 1e-4 (kT = 0.1), at rest: the time-averaged kinetic temperature is kT.
    // 256 nodes: one sample fluctuates by sqrt(1/(N-1)) ~ 6 %; 2000 tau of samples every
    // 0.05 tau (about the velocity correlation time 1/gamma = 0.1) bring that to ~0.15 %.
    let net = Network::triangular(16, 1.0, 1).unwrap();
    let kt = 0.1;
    let mut engine = Engine::new(
        &net,
        SPRING,
        VelocityVerlet::new(0.001),
        Langevin::new(kt, 0.1, 0.001),
        CounterNoise::new(42),
    );
    engine.setup();
    for _ in 0..5_000 {
        engine.step(None, false);
    }
    let (mut sum, mut count) = (0.0, 0.0);
    for n in 0..200_000 {
        engine.step(None, false);
        if n % 50 == 0 {
            sum += engine.nodes.temperature();
            count += 1.0;
        }
    }
    let mean = sum / count;
    assert!(
        (mean / kt - 1.0).abs() < 0.01,
        "mean kinetic temperature {mean} vs kT {kt}"
    );
}

/// Total energy (kinetic + springs) along a frictionless, noiseless run from a jiggled lattice.
fn energy_history(dt: f64, steps: usize) -> Vec<f64> {
    let mut net = Network::triangular(8, 0.9, 5).unwrap();
    let mut s = 7u64;
    for k in 0..net.n_nodes() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        net.x[k] += 0.05 * (((s >> 33) as f64 / (1u64 << 31) as f64) - 0.5);
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        net.y[k] += 0.05 * (((s >> 33) as f64 / (1u64 << 31) as f64) - 0.5);
    }
    let frictionless = Langevin {
        drag: 0.0,
        kick: 0.0,
    };
    let mut engine = Engine::new(&net, SPRING, VelocityVerlet::new(dt), frictionless, Silent);
    engine.setup();
    let mut energies = Vec::with_capacity(steps);
    for _ in 0..steps {
        engine.step(None, true);
        let (kxx, kyy) = engine.nodes.kinetic_tensor();
        energies.push(0.5 * (kxx + kyy) + engine.tally.energy);
    }
    energies
}

#[test]
fn energy_is_conserved_without_friction_and_its_error_is_second_order() {
    let coarse = energy_history(0.002, 10_000);
    let fine = energy_history(0.001, 20_000);
    let e0 = coarse[0];
    let spread = |e: &[f64]| e.iter().fold(0.0f64, |m, &v| m.max((v - e0).abs())) / e0;
    let drift = |e: &[f64]| {
        let q = e.len() / 4;
        let first: f64 = e[..q].iter().sum::<f64>() / q as f64;
        let last: f64 = e[e.len() - q..].iter().sum::<f64>() / q as f64;
        (last - first).abs() / e0
    };
    assert!(spread(&coarse) < 1e-2, "energy error {}", spread(&coarse));
    // No drift: the late-time mean equals the early-time mean far below the oscillation size.
    assert!(
        drift(&fine) < 0.1 * spread(&fine),
        "drift {} vs fluctuation {}",
        drift(&fine),
        spread(&fine)
    );
    // Velocity Verlet's energy error is O(dt^2): halving dt cuts it about 4x.
    let ratio = spread(&coarse) / spread(&fine);
    assert!((3.0..5.5).contains(&ratio), "error ratio {ratio}");
}

#[test]
fn rupture_in_a_run_never_takes_two_bonds_of_one_node_per_check_or_a_short_bond() {
    let scene = Scene {
        size: Some(16),
        tstar: Some(1e-4),
        erate: Some(0.01),
        max_strain: Some(0.3),
        equilibrate: Some(0.0),
        ..Default::default()
    };
    let cfg = scene.validate().unwrap();
    let net = Network::triangular(16, 0.65, 3).unwrap();
    let scheme = springnet::integrate::lammps::LammpsScheme {
        verlet: springnet::integrate::lammps::VelocityVerlet::new(cfg.dt),
        langevin: springnet::integrate::lammps::Langevin::new(cfg.kt(), cfg.damp, cfg.dt),
    };
    let mut engine =
        springnet::protocol::fracture::engine_for(&cfg, &net, CounterNoise::new(9), scheme)
            .expect("the lattice has bond types");
    engine.breaker = Some(springnet::protocol::breaking::Breaker::new(100, 1.03));
    let deform = springnet::protocol::deform::Deform::new(
        &engine.cell,
        cfg.strain_rate,
        cfg.dt,
        cfg.deform_steps,
    );
    engine.setup();
    let mut total = 0;
    for _ in 0..cfg.deform_steps {
        engine.step(Some(&deform), false);
        let mut seen = std::collections::HashSet::new();
        for b in &engine.broken_now {
            assert!(
                b.length > 1.03,
                "bond {} broke at length {}",
                b.id,
                b.length
            );
            assert!(
                seen.insert(b.i) && seen.insert(b.j),
                "a node lost two bonds in one check"
            );
            total += 1;
        }
        if !engine.broken_now.is_empty() {
            assert_eq!(engine.step % 100, 0, "a break off the check schedule");
        }
    }
    assert!(total > 10, "the test must see breaks ({total})");
    // Forces after all that are still a sum of pair forces: zero total.
    let (mut fx, mut fy) = (vec![0.0; net.n_nodes()], vec![0.0; net.n_nodes()]);
    forces::springs::<false, _>(
        &SPRING,
        &engine.cell,
        &engine.nodes.x,
        &engine.nodes.y,
        &engine.bonds,
        &mut fx,
        &mut fy,
    );
    assert!(fx.iter().sum::<f64>().abs() < 1e-8);
}
