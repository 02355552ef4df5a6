//! At the library level: the helper threads of a run cost no CPU while the run is in a serial
//! phase: they park once no loop comes for a while, and the next loop wakes them. Its own test
//! binary, so that no other test's threads are counted.

use springnet::parallel::Threads;
use std::time::{Duration, Instant};

/// CPU seconds this process has used (every thread).
fn cpu_seconds() -> f64 {
    // SAFETY: a zeroed rusage is a valid out-parameter.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) }, 0);
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

#[test]
fn idle_helper_threads_park_and_wake_for_the_next_loop() {
    let threads = Threads::new(2);
    let work = |threads: &Threads| {
        let total = std::sync::atomic::AtomicU64::new(0);
        threads.for_ranges(1 << 16, |lo, hi| {
            total.fetch_add(
                (lo..hi).map(|k| k as u64).sum(),
                std::sync::atomic::Ordering::Relaxed,
            );
        });
        total.into_inner()
    };
    let expected = ((1u64 << 16) - 1) * (1 << 16) / 2;
    assert_eq!(work(&threads), expected);
    // A serial phase of 0.5 s: a helper that spun or yielded through it would use about 0.5 s.
    let (cpu, wall) = (cpu_seconds(), Instant::now());
    std::thread::sleep(Duration::from_millis(500));
    let idle_cpu = cpu_seconds() - cpu;
    assert!(wall.elapsed() >= Duration::from_millis(500));
    assert!(
        idle_cpu < 0.1,
        "the idle helper used {idle_cpu:.3} s of CPU in 0.5 s"
    );
    // And the parked helper still takes its share of the next loops.
    for _ in 0..100 {
        assert_eq!(work(&threads), expected);
    }
}
