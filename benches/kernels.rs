//! Micro-benchmark of the per-step kernels at L = 128 (p = 0.65): ns per node per call.
//! `cargo bench --bench kernels`. Measures; asserts nothing.

use springnet::forces::gather::GatherForces;
use springnet::forces::lattice::LatticeForces;
use springnet::forces::{springs, BondList, Spring};
use springnet::integrate::gjf::Gjf;
use springnet::integrate::lammps::{Langevin, VelocityVerlet};
use springnet::integrate::{Integrator, Nodes};
use springnet::network::Network;
use springnet::noise::{CounterNoise, RanMars, RanMarsNoise};
use springnet::parallel::Threads;
use springnet::protocol::breaking::Breaker;
use springnet::protocol::deform::Deform;
use springnet::protocol::engine::Engine;
use std::time::Instant;

/// CPU time of the calling thread (seconds): robust to other processes on the machine.
fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The best of five timings of `reps` calls (the machine may be shared: the fastest trial is
/// the one least disturbed).
fn time(label: &str, nodes: usize, reps: usize, mut f: impl FnMut()) {
    f();
    let (mut wall_best, mut cpu_best) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        let (wall, cpu) = (Instant::now(), thread_cpu_seconds());
        for _ in 0..reps.div_ceil(5) {
            f();
        }
        wall_best = wall_best.min(wall.elapsed().as_secs_f64());
        cpu_best = cpu_best.min(thread_cpu_seconds() - cpu);
    }
    let per = |s: f64| s * 1e9 / (reps.div_ceil(5) * nodes) as f64;
    println!(
        "{label:<40} {:>7.2} ns/node wall {:>7.2} ns/node cpu (this thread)",
        per(wall_best),
        per(cpu_best)
    );
}

fn main() {
    let size: usize = std::env::var("L")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(128);
    let net = Network::triangular(size, 0.65, 1).unwrap();
    let n = net.n_nodes();
    let bonds = BondList::from_bonds(&net.bonds);
    let spring = Spring {
        k: 500.0,
        rest_length: 1.0,
    };
    let mut nodes = Nodes::new(net.x.clone(), net.y.clone(), vec![0.01; n], vec![0.02; n]);
    let reps = (200_000_000 / n).max(10) / 10;
    println!(
        "L = {size}: {n} nodes, {} bonds, {reps} repetitions",
        bonds.len()
    );
    time("springs (bond order, LAMMPS mirror)", n, reps, || {
        springs::<false, _>(
            &spring,
            &net.cell,
            &nodes.x,
            &nodes.y,
            &bonds,
            &mut nodes.fx,
            &mut nodes.fy,
        );
    });
    for t in [1, 2] {
        let threads = Threads::new(t);
        let mut g = GatherForces::new(n, &bonds);
        time(&format!("gather forces, {t} thread(s)"), n, reps, || {
            g.forces(
                &[spring],
                &net.cell,
                &nodes.x,
                &nodes.y,
                &mut nodes.fx,
                &mut nodes.fy,
                &threads,
            );
        });
    }
    for t in [1, 2] {
        let threads = Threads::new(t);
        let mut lattice = LatticeForces::new(n, &bonds).expect("a lattice network");
        let nothing = |_: usize, _: usize, _: &mut [f64], _: &mut [f64]| {};
        time(&format!("lattice forces, {t} thread(s)"), n, reps, || {
            lattice.forces(
                spring,
                &net.cell,
                &nodes.x,
                &nodes.y,
                &mut nodes.fx,
                &mut nodes.fy,
                &threads,
                false,
                &nothing,
            );
        });
    }
    let langevin = Langevin::new(0.1, 0.1, 0.001);
    let mut fast = CounterNoise::new(5);
    time("langevin, counter noise", n, reps, || {
        langevin.add_forces(&mut nodes, &mut fast, &Threads::new(1))
    });
    let mut exact = RanMarsNoise(RanMars::new(5).unwrap());
    time("langevin, RanMars noise", n, reps, || {
        langevin.add_forces(&mut nodes, &mut exact, &Threads::new(1))
    });
    let mut gjf = Gjf::new(0.001, 0.1, 0.1);
    time("gjf thermostat, counter normals", n, reps, || {
        gjf.post_force(&mut nodes, &mut fast, &Threads::new(1))
    });
    time("gjf second half (kick, 1/a)", n, reps, || {
        gjf.second_half(&mut nodes, &Threads::new(1))
    });
    let mut gjf_exact = Gjf::new(0.001, 0.1, 0.1);
    time("gjf thermostat, RanMars normals", n, reps, || {
        gjf_exact.post_force(&mut nodes, &mut exact, &Threads::new(1))
    });
    for t in [1, 2] {
        let mut engine = Engine::new(
            &net,
            spring,
            VelocityVerlet::new(0.001),
            Langevin::new(0.1, 0.1, 0.001),
            CounterNoise::new(3),
        );
        engine.breaker = Some(Breaker::new(100, 1.03)); // the scenes' default check interval
        engine.use_fast_kernel(t);
        engine.setup();
        let deform = Deform::new(&engine.cell, 0.001, 0.001, 10_000_000);
        time(
            &format!("whole step (no output), {t} thread(s)"),
            n,
            reps,
            || engine.step(Some(&deform), false),
        );
    }
    for t in [1, 2] {
        let mut engine = Engine::with_integrator(
            &net,
            spring,
            Gjf::new(0.001, 0.1, 0.1),
            CounterNoise::new(3),
        );
        engine.breaker = Some(Breaker::new(100, 1.03));
        engine.use_fast_kernel(t);
        engine.setup();
        let deform = Deform::new(&engine.cell, 0.001, 0.001, 10_000_000);
        time(
            &format!("whole GJF step (no output), {t} thread(s)"),
            n,
            reps,
            || engine.step(Some(&deform), false),
        );
    }
    normal_tails();
    let verlet = VelocityVerlet::new(0.001);
    time("verlet first half", n, reps, || {
        verlet.first_half(&mut nodes, &Threads::new(1))
    });
    time("verlet second half", n, reps, || {
        verlet.second_half(&mut nodes, &Threads::new(1))
    });
}

/// The tails of the counter-based normals against the exact Gaussian: observed and expected
/// counts of |z| > t over 4e8 normals, and the cost per normal pair.
fn normal_tails() {
    use statrs::distribution::{ContinuousCDF, Normal};
    let mut noise = CounterNoise::new(17);
    let thresholds = [1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 5.5, 6.0];
    let (mut beyond, mut libm_beyond) = ([0u64; 8], [0u64; 8]);
    let (calls, nodes) = (200u64, 1_000_000usize);
    let start = Instant::now();
    for _ in 0..calls {
        springnet::noise::Noise::begin_call(&mut noise);
        for node in 0..nodes {
            let bits = noise.bits(node);
            let (a, b) = springnet::noise::normal::normal_pair_from_bits(bits);
            // The same word through double-precision libm Box-Muller, for reference.
            let u1 = ((bits >> 32) as f64 + 0.5) / 4_294_967_296.0;
            let c2 = ((bits as u32 as i32) as f64 + 0.5) / 4_294_967_296.0;
            let r = (-2.0 * u1.ln()).sqrt();
            let angle = std::f64::consts::TAU * c2;
            for (z, zl) in [(a, r * angle.cos()), (b, r * angle.sin())] {
                for ((count, lc), t) in beyond
                    .iter_mut()
                    .zip(libm_beyond.iter_mut())
                    .zip(thresholds)
                {
                    *count += (z.abs() > t) as u64;
                    *lc += (zl.abs() > t) as u64;
                }
            }
        }
    }
    let draws = 2 * calls * nodes as u64;
    println!(
        "normal tails over {draws} counter-based normals ({:.1} s with the counting):",
        start.elapsed().as_secs_f64()
    );
    let normal = Normal::new(0.0, 1.0).unwrap();
    for ((count, lc), t) in beyond.iter().zip(libm_beyond).zip(thresholds) {
        let expected = 2.0 * normal.sf(t) * draws as f64;
        println!("  |z| > {t}: {count} observed ({lc} by libm from the same words), {expected:.1} expected, ratio {:.4} +- {:.4}", *count as f64 / expected, expected.sqrt() / expected);
    }
}
