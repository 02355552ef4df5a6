//! Each integrator of the library against known answers: a single spring with friction (the
//! variance of its extension, and Euler-Maruyama's known discrete bias), equipartition on a
//! lattice at rest, and the blow-up detector on either side of the stability limit.

use springnet::cell::Cell;
use springnet::forces::Spring;
use springnet::integrate::baoab::Baoab;
use springnet::integrate::brownian::Brownian;
use springnet::integrate::gjf::Gjf;
use springnet::integrate::lammps::{LammpsScheme, Langevin, VelocityVerlet};
use springnet::integrate::{Integrator, IntegratorKind};
use springnet::network::{Bond, Network};
use springnet::noise::CounterNoise;
use springnet::protocol::engine::Engine;

const MU: f64 = 1000.0;
const KT: f64 = 0.1; // T* = 1e-4
const DAMP: f64 = 0.1;
const DT: f64 = 0.001;

fn dimer() -> Network {
    Network {
        cell: Cell::new(10.0, 10.0),
        x: vec![4.5, 5.5],
        y: vec![5.0, 5.0],
        vx: vec![0.0; 2],
        vy: vec![0.0; 2],
        tags: vec![1, 2],
        bonds: vec![Bond {
            i: 0,
            j: 1,
            id: 1,
            kind: 0,
        }],
        coeffs: vec![],
    }
}

/// Variance of the extension of one spring over `tau` of simulated time.
fn extension_variance<I: Integrator>(integrator: I, tau: f64) -> f64 {
    let mut engine = Engine::with_integrator(
        &dimer(),
        Spring {
            k: MU / 2.0,
            rest_length: 1.0,
        },
        integrator,
        CounterNoise::new(3),
    );
    engine.setup();
    for _ in 0..2000 {
        engine.step(None, false);
    }
    let (mut s1, mut s2, mut n) = (0.0, 0.0, 0.0);
    for _ in 0..(tau / DT) as usize {
        engine.step(None, false);
        let (dx, dy) = engine.cell.displacement(
            engine.nodes.x[0],
            engine.nodes.y[0],
            engine.nodes.x[1],
            engine.nodes.y[1],
        );
        let e = (dx * dx + dy * dy).sqrt() - 1.0;
        s1 += e;
        s2 += e * e;
        n += 1.0;
    }
    s2 / n - (s1 / n) * (s1 / n)
}

// kT / mu: the extension variance of a harmonic spring. The relaxation time of the extension is
// ~ 2 m / gamma = 0.2 tau (underdamped: omega = sqrt(2 mu / m) ~ 45), so 4000 tau hold ~ 10^4
// independent samples: about 1.5 % statistical error on the variance.
const EXACT: f64 = KT / MU;

#[test]
fn single_spring_variance_lammps_scheme() {
    let v = extension_variance(
        LammpsScheme {
            verlet: VelocityVerlet::new(DT),
            langevin: Langevin::new(KT, DAMP, DT),
        },
        4000.0,
    );
    assert!((v / EXACT - 1.0).abs() < 0.05, "variance {v} vs {EXACT}");
}

#[test]
fn single_spring_variance_gjf() {
    let v = extension_variance(Gjf::new(DT, DAMP, KT), 4000.0);
    assert!((v / EXACT - 1.0).abs() < 0.05, "variance {v} vs {EXACT}");
}

#[test]
fn single_spring_variance_baoab() {
    let v = extension_variance(Baoab::new(DT, DAMP, KT), 4000.0);
    assert!((v / EXACT - 1.0).abs() < 0.05, "variance {v} vs {EXACT}");
}

#[test]
fn single_spring_variance_brownian_has_euler_maruyamas_bias() {
    // The extension obeys e' = (1 - a) e + noise with a = 2 mu dt / gamma = 0.2, whose
    // stationary variance is (kT / mu) / (1 - a / 2): 11 % above the exact value.
    let a = 2.0 * MU * DT / (1.0 / DAMP);
    let discrete = EXACT / (1.0 - a / 2.0);
    let v = extension_variance(Brownian::new(DT, DAMP, KT), 2000.0);
    assert!(
        (v / discrete - 1.0).abs() < 0.04,
        "variance {v} vs Euler-Maruyama {discrete}"
    );
    assert!(v / EXACT > 1.06, "the bias must show: {v} vs {EXACT}");
}

fn mean_kinetic_temperature<I: Integrator>(integrator: I, tau: f64, dt: f64) -> f64 {
    let net = Network::triangular(8, 1.0, 1).unwrap();
    let mut engine = Engine::with_integrator(
        &net,
        Spring {
            k: MU / 2.0,
            rest_length: 1.0,
        },
        integrator,
        CounterNoise::new(8),
    );
    engine.setup();
    for _ in 0..(2.0 / dt) as usize {
        engine.step(None, false);
    }
    let (mut sum, mut n) = (0.0, 0.0);
    for k in 0..(tau / dt) as usize {
        engine.step(None, false);
        if k % 20 == 0 {
            sum += engine.nodes.temperature();
            n += 1.0;
        }
    }
    sum / n
}

#[test]
fn equipartition_at_rest_for_the_inertial_integrators() {
    // 64 nodes: one sample fluctuates by 1/sqrt(63) ~ 13 %; 1000 tau of samples every 0.02 tau
    // (velocity correlation time 0.1 tau) average that to ~0.5 %.
    let dt = 0.0005;
    let schemes: [(&str, f64); 3] = [
        (
            "lammps",
            mean_kinetic_temperature(
                LammpsScheme {
                    verlet: VelocityVerlet::new(dt),
                    langevin: Langevin::new(KT, DAMP, dt),
                },
                1000.0,
                dt,
            ),
        ),
        (
            "gjf",
            mean_kinetic_temperature(Gjf::new(dt, DAMP, KT), 1000.0, dt),
        ),
        (
            "baoab",
            mean_kinetic_temperature(Baoab::new(dt, DAMP, KT), 1000.0, dt),
        ),
    ];
    for (name, t) in schemes {
        assert!(
            (t / KT - 1.0).abs() < 0.025,
            "{name}: kinetic temperature {t} vs kT {KT}"
        );
    }
}

fn runs_stably(integrator: IntegratorKind, dt: f64) -> bool {
    let scene = springnet::scene::Scene {
        size: Some(8),
        p: Some(1.0),
        tstar: Some(1e-4),
        unbreakable: Some(true),
        erate: Some(0.01),
        max_strain: Some(0.01),
        equilibrate: Some(5.0),
        dt: Some(dt),
        thermo: Some(50),
        integrator: Some(integrator),
        ..Default::default()
    };
    let cfg = scene.validate().unwrap();
    let net = Network::triangular(8, 1.0, 1).unwrap();
    let mut sink = springnet::protocol::sink::MemorySink::default();
    match springnet::protocol::fracture::run(&cfg, &net, &mut sink) {
        Ok(_) => true,
        Err(springnet::protocol::outcome::RunError::Unstable { .. }) => false,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn blow_up_detector_fires_above_the_stability_limit_and_not_below() {
    for kind in [
        IntegratorKind::Lammps,
        IntegratorKind::Baoab,
        IntegratorKind::Bd,
    ] {
        let limit = kind.stability_limit(MU, 1.0 / DAMP);
        assert!(
            runs_stably(kind, 0.8 * limit),
            "{kind:?} blew up at 0.8 x its limit {limit}"
        );
        assert!(
            !runs_stably(kind, 1.3 * limit),
            "{kind:?} survived 1.3 x its limit {limit}"
        );
    }
}
