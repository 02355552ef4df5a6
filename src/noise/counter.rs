//! Counter-based uniform noise: the numbers for (call, node) are a hash of the seed and those two
//! counters, so any node can be computed independently (threads, vector lanes) and the stream
//! never depends on how the work is split.

use super::{Noise, NoiseState};

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
#[inline(always)]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Two centred uniforms, each with 32 random bits, from one 64-bit word.
#[inline(always)]
pub fn centred_pair_from_bits(bits: u64) -> (f64, f64) {
    const SCALE: f64 = 1.0 / 4_294_967_296.0;
    // Each half read as a signed 32-bit k: (k + 0.5) / 2^32 lies strictly inside (-0.5, 0.5),
    // the centred uniform U - 0.5. Signed 32-bit to double converts in vector registers on
    // every x86-64 (unsigned 64-bit does not).
    let ux = (((bits >> 32) as u32 as i32) as f64 + 0.5) * SCALE;
    let uy = ((bits as u32 as i32) as f64 + 0.5) * SCALE;
    (ux, uy)
}

/// Counter-based generator keyed by a seed.
#[derive(Clone, Debug)]
pub struct CounterNoise {
    seed: u64,
    key: u64,
    calls: u64,
    call_base: u64,
}

impl CounterNoise {
    /// A generator for `seed`, at call 0.
    pub fn new(seed: u64) -> Self {
        Self::resume(seed, 0)
    }

    /// A generator that continues after `calls` thermostat calls.
    pub fn resume(seed: u64, calls: u64) -> Self {
        let key = mix64(seed ^ 0x5851_f42d_4c95_7f2d);
        CounterNoise {
            seed,
            key,
            calls,
            call_base: 0,
        }
    }

    /// How far apart consecutive nodes' counters are (the golden-ratio increment).
    pub const NODE_STRIDE: u64 = 0x9e37_79b9_7f4a_7c15;

    /// The counter of `node` in the current call; node + 1's is NODE_STRIDE further (mod 2^64),
    /// so a loop over nodes can step it by addition.
    #[inline(always)]
    pub fn counter(&self, node: usize) -> u64 {
        self.call_base
            .wrapping_add((node as u64).wrapping_mul(Self::NODE_STRIDE))
    }

    /// The word for `node` in the current call.
    #[inline(always)]
    pub fn bits(&self, node: usize) -> u64 {
        mix64(self.counter(node))
    }

    /// The pair of the node whose [`CounterNoise::counter`] is `counter`.
    #[inline(always)]
    pub fn pair_of_counter(counter: u64) -> (f64, f64) {
        centred_pair_from_bits(mix64(counter))
    }

    /// The random word of the node whose [`CounterNoise::counter`] is `counter` (its normal
    /// pair is [`super::normal::normal_pair_from_bits`] of it).
    #[inline(always)]
    pub fn word_of_counter(counter: u64) -> u64 {
        mix64(counter)
    }
}

impl CounterNoise {
    /// The pair for `node` in the current call, without touching the generator (any order, any thread).
    #[inline(always)]
    pub fn pair_at(&self, node: usize) -> (f64, f64) {
        centred_pair_from_bits(self.bits(node))
    }
}

impl Noise for CounterNoise {
    fn begin_call(&mut self) {
        self.calls += 1;
        self.call_base = mix64(self.key ^ mix64(self.calls));
    }

    #[inline(always)]
    fn centred_pair(&mut self, node: usize) -> (f64, f64) {
        self.pair_at(node)
    }

    #[inline(always)]
    fn normal_pair(&mut self, node: usize) -> (f64, f64) {
        super::normal::normal_pair_from_bits(self.bits(node))
    }

    fn as_counter(&self) -> Option<&CounterNoise> {
        Some(self)
    }

    fn state(&self) -> NoiseState {
        NoiseState::Counter {
            seed: self.seed,
            calls: self.calls,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_are_those_of_a_centred_uniform() {
        let mut noise = CounterNoise::new(3);
        let (mut s1, mut s2, mut s4, mut cross, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..200 {
            noise.begin_call();
            for node in 0..1000 {
                let (a, b) = noise.centred_pair(node);
                assert!(a > -0.5 && a < 0.5 && b > -0.5 && b < 0.5);
                s1 += a + b;
                s2 += a * a + b * b;
                s4 += a.powi(4) + b.powi(4);
                cross += a * b;
                n += 2.0;
            }
        }
        // Mean 0, variance 1/12, fourth moment 1/80, uncorrelated components: six standard
        // errors of each sample mean (variances of x, x^2, x^4 and xy for a centred uniform).
        let six_se = |var: f64, count: f64| 6.0 * (var / count).sqrt();
        assert!((s1 / n).abs() < six_se(1.0 / 12.0, n));
        assert!((s2 / n - 1.0 / 12.0).abs() < six_se(1.0 / 80.0 - 1.0 / 144.0, n));
        assert!((s4 / n - 1.0 / 80.0).abs() < six_se(1.0 / 2304.0 - 1.0 / 6400.0, n));
        assert!((cross / (n / 2.0)).abs() < six_se(1.0 / 144.0, n / 2.0));
    }

    #[test]
    fn stepping_the_counter_gives_each_nodes_own_pair() {
        let mut noise = CounterNoise::new(11);
        noise.begin_call();
        let mut counter = noise.counter(1000);
        for node in 1000..1100 {
            assert_eq!(CounterNoise::pair_of_counter(counter), noise.pair_at(node));
            counter = counter.wrapping_add(CounterNoise::NODE_STRIDE);
        }
    }

    #[test]
    fn streams_differ_between_calls_seeds_and_nodes_and_repeat_on_resume() {
        let mut a = CounterNoise::new(1);
        a.begin_call();
        let first = a.centred_pair(0);
        assert_ne!(first, a.centred_pair(1));
        a.begin_call();
        assert_ne!(first, a.centred_pair(0));
        let mut b = CounterNoise::new(2);
        b.begin_call();
        assert_ne!(first, b.centred_pair(0));
        let mut c = CounterNoise::resume(1, 0);
        c.begin_call();
        assert_eq!(first, c.centred_pair(0));
    }
}
