//! Standard normal numbers from one 64-bit word of the counter-based generator, by Box-Muller
//! written with nothing but IEEE additions, multiplications, divisions, square roots and bit
//! operations, so that a loop over nodes vectorises (AVX-512, AVX2, SSE2) and every vector unit
//! gives the same bits.
//!
//! `std`'s `ln`, `cos` and `sin` are calls into the platform's libm: they do not vectorise and
//! their last bits are the libm's. The two polynomials here (ln on [sqrt(1/2), sqrt(2)) by the
//! atanh series, sin and cos on [-pi/4, pi/4] by Taylor series after an exact quarter-turn
//! reduction) run in single precision, accurate to a few f32 ulp (the tests hold them to 1e-6 of
//! libm): the Gaussian is a random number, and its shape at 1e-7 is far below anything an
//! ensemble can resolve, while f32's divider and square root cost a fraction of f64's (measured
//! in `cargo bench --bench kernels`). The uniforms have 32 bits each, so the radius is at most
//! sqrt(2 ln 2^33) = 6.77 standard deviations: the tail beyond that has probability 1.4e-11 per
//! draw, which a run of 1e9 draws misses with probability 0.99 (measured tails in
//! docs/performance.md and the tests).

/// 2^-32.
#[cfg(test)]
const SCALE: f64 = 1.0 / 4_294_967_296.0;

/// ln x for a normal positive single-precision x, to a few ulp of f32.
#[inline(always)]
pub fn ln_poly(x: f32) -> f32 {
    const MANTISSA: u32 = (1 << 23) - 1;
    let bits = x.to_bits();
    // x = 2^e m with m in [1, 2); the biased exponent read as a float without an int -> float
    // conversion (2^23 + field, minus 2^23).
    let field = f32::from_bits(0x4b00_0000 | (bits >> 23)) - 8_388_608.0;
    let m = f32::from_bits((bits & MANTISSA) | 0x3f80_0000);
    // Move m into [sqrt(1/2), sqrt(2)) so that |s| <= 0.1716 below (halving is exact).
    let high = m > std::f32::consts::SQRT_2;
    let m = if high { m * 0.5 } else { m };
    let e = field - 127.0 + if high { 1.0 } else { 0.0 };
    // ln m = 2 atanh(s) = 2 (s + s^3/3 + ... + s^11/11 + ...), s = (m - 1) / (m + 1); s^2 <= 0.0295,
    // so the terms after s^11 leave < 1e-10.
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series = 1.0 / 11.0;
    let series = series * s2 + 1.0 / 9.0;
    let series = series * s2 + 1.0 / 7.0;
    let series = series * s2 + 1.0 / 5.0;
    let series = series * s2 + 1.0 / 3.0;
    let ln_m = 2.0 * s + 2.0 * s * (s2 * series);
    e * std::f32::consts::LN_2 + ln_m
}

/// (cos, sin) of 2 pi c for c in [-0.5, 0.5], to a few ulp of f32.
#[inline(always)]
pub fn cos_sin_turns(c: f32) -> (f32, f32) {
    // Quarter turns q in {-2, ..., 2}, rounded to nearest by the 1.5 * 2^23 trick (no libm
    // round); r = c - q/4 is exact (Sterbenz) and |2 pi r| <= pi/4.
    const ROUND: f32 = 12_582_912.0;
    let q = (4.0 * c + ROUND) - ROUND;
    let r = c - 0.25 * q;
    let t = std::f32::consts::TAU * r;
    let t2 = t * t;
    // Taylor series through t^9 (sin) and t^10 (cos): the next terms are below 2e-9 at pi/4.
    let sin = 1.0 / 362_880.0;
    let sin = sin * t2 - 1.0 / 5_040.0;
    let sin = sin * t2 + 1.0 / 120.0;
    let sin = sin * t2 - 1.0 / 6.0;
    let sin_t = t + t * (t2 * sin);
    let cos = -1.0 / 3_628_800.0;
    let cos = cos * t2 + 1.0 / 40_320.0;
    let cos = cos * t2 - 1.0 / 720.0;
    let cos = cos * t2 + 1.0 / 24.0;
    let cos = cos * t2 - 0.5;
    let cos_t = 1.0 + t2 * cos;
    // Rotate by q quarter turns: odd q swaps cos and sin; the signs follow the quadrant.
    let odd = q == 1.0 || q == -1.0;
    let half = q == 2.0 || q == -2.0;
    let (a, b) = if odd { (sin_t, cos_t) } else { (cos_t, sin_t) };
    let cos_sign = if q == 1.0 || half { -1.0 } else { 1.0 };
    let sin_sign = if q == -1.0 || half { -1.0 } else { 1.0 };
    (cos_sign * a, sin_sign * b)
}

/// The two uniforms of a 64-bit word in single precision: U1 = (k1 + 1/2) / 2^32 in (0, 1] from
/// its high half (exact where it matters, near 0: the radius's tail) and the centred
/// C2 = (k2 + 1/2) / 2^32 in [-1/2, 1/2] from its low half (k2 signed).
#[inline(always)]
pub fn uniforms_of_bits(bits: u64) -> (f32, f32) {
    const SCALE_F32: f32 = 1.0 / 4_294_967_296.0;
    let k1 = (bits >> 32) as u32;
    let k2 = bits as u32 as i32;
    ((k1 as f32 + 0.5) * SCALE_F32, (k2 as f32 + 0.5) * SCALE_F32)
}

/// Box-Muller on two single-precision uniforms from [`uniforms_of_bits`]: the radius
/// sqrt(-2 ln U1) and the angle 2 pi C2.
#[inline(always)]
pub fn normal_pair_of_uniforms(u1: f32, c2: f32) -> (f32, f32) {
    let radius = (-2.0 * ln_poly(u1)).sqrt();
    let (cos, sin) = cos_sin_turns(c2);
    (radius * cos, radius * sin)
}

/// Two independent standard normal numbers from a 64-bit word: Box-Muller on its two 32-bit
/// halves ([`uniforms_of_bits`], [`normal_pair_of_uniforms`]). The transcendental part runs in
/// single precision (its divider and square root are several times faster than double's, and
/// a pure single-precision loop runs 16 lanes wide on AVX-512); the normals are good to ~1e-7
/// relative, which no ensemble statistic can see.
#[inline(always)]
pub fn normal_pair_from_bits(bits: u64) -> (f64, f64) {
    let (u1, c2) = uniforms_of_bits(bits);
    let (a, b) = normal_pair_of_uniforms(u1, c2);
    (a as f64, b as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The relative error of `got` against `want`, measured in units of |want| (or 1 near 0).
    fn rel(got: f64, want: f64) -> f64 {
        (got - want).abs() / want.abs().max(1e-300)
    }

    #[test]
    fn ln_matches_libm_to_1e_6() {
        let mut worst = 0.0f64;
        for k in 0..200_000u64 {
            // Every 32-bit uniform's range (0, 1), plus values near 1 where ln is small.
            let x = (((k.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 32) as f64 + 0.5) * SCALE) as f32;
            worst = worst.max(rel(ln_poly(x) as f64, (x as f64).ln()));
            let near_one = 1.0 - (k as f32 + 1.0) * 6e-8;
            worst = worst.max(rel(ln_poly(near_one) as f64, (near_one as f64).ln()));
        }
        for x in [
            (SCALE * 0.5) as f32,
            0.5,
            0.75,
            std::f32::consts::FRAC_1_SQRT_2,
            2.0,
            1e30,
            1e-30,
        ] {
            worst = worst.max(rel(ln_poly(x) as f64, (x as f64).ln()));
        }
        assert_eq!(ln_poly(1.0), 0.0);
        assert!(worst < 1e-6, "worst relative error of ln {worst:e}");
    }

    #[test]
    fn cos_and_sin_match_libm_to_1e_6_absolute_over_the_whole_turn() {
        let mut worst = 0.0f64;
        for k in (i32::MIN as i64..=i32::MAX as i64)
            .step_by(9_973)
            .chain([i32::MAX as i64])
        {
            let c = ((k as f64 + 0.5) * SCALE) as f32;
            let (cos, sin) = cos_sin_turns(c);
            let angle = std::f64::consts::TAU * c as f64;
            worst = worst
                .max((cos as f64 - angle.cos()).abs())
                .max((sin as f64 - angle.sin()).abs());
        }
        assert!(worst < 1e-6, "worst absolute error of cos/sin {worst:e}");
    }

    #[test]
    fn normals_have_the_moments_and_tails_of_a_standard_normal() {
        use statrs::distribution::{ContinuousCDF, Normal};
        let noise = crate::noise::CounterNoise::new(5);
        let draws = 2_000_000usize;
        let (mut s1, mut s2, mut s4, mut cross) = (0.0, 0.0, 0.0, 0.0);
        let thresholds = [1.0, 2.0, 3.0, 4.0];
        let mut beyond = [0usize; 4];
        for k in 0..draws / 2 {
            let (a, b) = normal_pair_from_bits(noise.bits(k));
            for z in [a, b] {
                s1 += z;
                s2 += z * z;
                s4 += z.powi(4);
                for (count, t) in beyond.iter_mut().zip(thresholds) {
                    *count += (z.abs() > t) as usize;
                }
            }
            cross += a * b;
        }
        let n = draws as f64;
        // Six standard errors of each sample mean (variances of z, z^2, z^4, z1 z2: 1, 2, 96, 1).
        let six = |var: f64, count: f64| 6.0 * (var / count).sqrt();
        assert!((s1 / n).abs() < six(1.0, n), "mean {}", s1 / n);
        assert!((s2 / n - 1.0).abs() < six(2.0, n), "variance {}", s2 / n);
        assert!(
            (s4 / n - 3.0).abs() < six(96.0, n),
            "fourth moment {}",
            s4 / n
        );
        assert!(
            (cross / (n / 2.0)).abs() < six(1.0, n / 2.0),
            "correlation {}",
            cross / (n / 2.0)
        );
        let normal = Normal::new(0.0, 1.0).unwrap();
        for (count, t) in beyond.iter().zip(thresholds) {
            let p = 2.0 * normal.sf(t);
            let expected = p * n;
            // Binomial count: six standard deviations.
            let sd = (n * p * (1.0 - p)).sqrt();
            assert!(
                (*count as f64 - expected).abs() < 6.0 * sd,
                "P(|z| > {t}): {count} of {draws}, expected {expected:.0}"
            );
        }
    }
}
