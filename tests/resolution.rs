//! What a comparison says it could see: the smallest difference its t-tests detect 80 % of the
//! time, checked against the textbook value and against the tests themselves on simulated pairs
//! (a claimed power that is wrong fails here), and the networks a resolution needs.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use springnet::compare::stats::{detectable_difference, networks_for, paired_t, RESOLUTION_POWER};
use statrs::distribution::Normal;

#[test]
fn the_detectable_difference_is_the_textbook_one_with_many_degrees_of_freedom() {
    // t_{0.975} + t_{0.8} at 1000 degrees of freedom, 1.962339 + 0.841981, near the normal's
    // 1.959964 + 0.841621; at 10^7 degrees of freedom the normal's.
    let d = detectable_difference(1.0, 1e3, 0.05, 0.8).unwrap();
    assert!((d - 2.804320).abs() < 1e-4, "{d}");
    let d = detectable_difference(1.0, 1e7, 0.05, 0.8).unwrap();
    assert!((d - 2.801585).abs() < 1e-4, "{d}");
    // Fewer degrees of freedom widen it; no spread, no statement.
    assert!(detectable_difference(1.0, 5.0, 0.05, 0.8).unwrap() > 3.0);
    assert_eq!(detectable_difference(0.0, 10.0, 0.05, 0.8), None);
    assert_eq!(detectable_difference(f64::NAN, 10.0, 0.05, 0.8), None);
}

/// The share of paired t-tests on `n` pairs with true difference `delta` (B = A + delta + a
/// unit normal) that reject at `level`.
fn rejection_rate(n: usize, delta: f64, level: f64, trials: usize, seed: u64) -> f64 {
    use rand::distributions::Distribution;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut rejected = 0;
    for _ in 0..trials {
        let a: Vec<f64> = (0..n).map(|_| normal.sample(&mut rng)).collect();
        let b: Vec<f64> = a
            .iter()
            .map(|x| x + delta + normal.sample(&mut rng))
            .collect();
        if paired_t(&a, &b, 0.0).p_value < level {
            rejected += 1;
        }
    }
    rejected as f64 / trials as f64
}

#[test]
fn a_difference_it_could_detect_is_detected_80_percent_of_the_time() {
    // 20 pairs whose differences have unit spread: se = 1 / sqrt(20). At Holm's strictest level
    // of a family of 40 tests.
    let (n, level) = (20usize, 0.05 / 40.0);
    let se = 1.0 / (n as f64).sqrt();
    let delta = detectable_difference(se, n as f64 - 1.0, level, RESOLUTION_POWER).unwrap();
    let trials = 4000;
    let rate = rejection_rate(n, delta, level, trials, 7);
    // Binomial SEM at 0.8 over 4000 trials is 0.0063; the approximation is a little optimistic
    // at 19 degrees of freedom.
    assert!(
        (0.74..=0.83).contains(&rate),
        "power {rate} at the claimed resolution"
    );
    // Half that difference is detected far less often: the statement is not vacuous.
    let half = rejection_rate(n, 0.5 * delta, level, trials, 8);
    assert!(half < 0.3, "power {half} at half the resolution");
}

#[test]
fn the_networks_a_resolution_needs_are_the_fewest_that_reach_it() {
    let (se, n, level) = (0.01, 16, 0.05 / 60.0);
    let target = 0.005;
    let m = networks_for(se, n, target, level, RESOLUTION_POWER).unwrap();
    let spread = se * (n as f64).sqrt();
    let at = |k: usize| {
        detectable_difference(spread / (k as f64).sqrt(), k as f64 - 1.0, level, 0.8).unwrap()
    };
    assert!(
        at(m) <= target && at(m - 1) > target,
        "{m}: {} {}",
        at(m),
        at(m - 1)
    );
    // A resolution already reached needs no more than the networks at hand.
    let now = detectable_difference(se, n as f64 - 1.0, level, 0.8).unwrap();
    assert!(networks_for(se, n, now, level, 0.8).unwrap() <= n);
}
