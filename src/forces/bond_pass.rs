//! The bond pass of the fast kernel: each bond's force on its storing node, without the divider.
//!
//! The harmonic bond force is d fbond with fbond = -2K (r - r0) / r = -2K (1 - r0 / r), so one
//! reciprocal square root 1 / r = rsq^(-1/2) is all a bond needs. The CPU's square root and
//! division share one unpipelined divider (about 4 cycles per bond for both, whatever the vector
//! width); the vector paths instead take the hardware estimate of rsq^(-1/2) (14 bits with
//! AVX-512, 12 with AVX2 through single precision) and refine it with Newton steps
//! y <- y (3/2 - rsq/2 y^2) on the fused multiply-add units to within a few ulps of the exact
//! value, so forces agree with the exact formula to about 1e-14 relative (see the tests). The
//! portable path keeps the exact sqrt and division.
//!
//! Every bond goes through the same vector code (the tail of a range is padded to a full
//! vector), so the result does not depend on how bonds are split over threads; it may differ in
//! the last bits between vector units (AVX-512, AVX2, portable).
//!
//! On a tallying step the side-by-side kernel also sums the spring tally of its slots while
//! they are in registers ([`SlotSums`]), in a fixed lane order that no vector unit changes.

use super::{Spring, SpringTally};
use crate::cell::Cell;
use crate::simd::Isa;

/// The constants of one pass: box lengths for the minimum image, the spring.
#[derive(Clone, Copy, Debug)]
pub struct BondConsts {
    /// Box lengths (length).
    pub(crate) len: [f64; 2],
    /// Half the box lengths (length).
    pub(crate) half: [f64; 2],
    /// -2K (force / length).
    pub(crate) k2: f64,
    /// Rest length r0 (length).
    pub(crate) r0: f64,
}

impl BondConsts {
    /// For the current box and spring.
    pub fn new(spring: Spring, cell: &Cell) -> Self {
        BondConsts {
            len: cell.len,
            half: [0.5 * cell.len[0], 0.5 * cell.len[1]],
            k2: -2.0 * spring.k,
            r0: spring.rest_length,
        }
    }
}

/// Per-bond forces on the storing nodes, `p[b] = (dx, dy) fbond` for bonds (bi[b], bj[b]),
/// the ends gathered from the position columns.
///
/// # Safety
/// Every index in `bi`, `bj` must be < `x.len()` = `y.len()` and < 2^31 (the vector gathers
/// take signed 32-bit offsets), and `isa` must be supported by this CPU (as [`Isa::detect`]
/// returns).
pub unsafe fn gathered(
    isa: Isa,
    c: &BondConsts,
    x: &[f64],
    y: &[f64],
    bi: &[u32],
    bj: &[u32],
    p: &mut [[f64; 2]],
) {
    let m = bi.len().min(bj.len()).min(p.len());
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => simd::gathered_avx512(c, x, y, &bi[..m], &bj[..m], &mut p[..m]),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => simd::gathered_avx2(c, x, y, &bi[..m], &bj[..m], &mut p[..m]),
        _ => {
            for b in 0..m {
                let (i, j) = (bi[b] as usize, bj[b] as usize);
                let (dx, dy) = (
                    fold(x[i] - x[j], c.len[0], c.half[0]),
                    fold(y[i] - y[j], c.len[1], c.half[1]),
                );
                p[b] = exact(c, dx, dy);
            }
        }
    }
}

/// [`gathered`] for bonds of several springs: bond b takes the constants `c[kind[b]]`. The
/// portable formula only (the vector paths hold one spring in their registers).
///
/// # Panics
/// If an index in `bi`, `bj` is out of the columns or a kind out of `c`.
pub fn gathered_by_kind(
    c: &[BondConsts],
    x: &[f64],
    y: &[f64],
    bi: &[u32],
    bj: &[u32],
    kind: &[u32],
    p: &mut [[f64; 2]],
) {
    for (b, out) in p.iter_mut().enumerate().take(bi.len().min(bj.len())) {
        let (i, j, c) = (bi[b] as usize, bj[b] as usize, &c[kind[b] as usize]);
        let (dx, dy) = (
            fold(x[i] - x[j], c.len[0], c.half[0]),
            fold(y[i] - y[j], c.len[1], c.half[1]),
        );
        *out = exact(c, dx, dy);
    }
}

/// Lanes of a [`SlotSums`].
pub const SUM_LANES: usize = 8;

/// The spring tally of runs of slots, summed lane by lane: slot s of a row adds to lane
/// s mod [`SUM_LANES`], in increasing s, so the sums are the same additions in the same order on
/// every vector unit and however a row is cut into runs.
///
/// Per slot with bond vector d (minimum image) and force f = d fbond on its owner: energy
/// K (r - r0)^2 = |f|^2 / (4K) (|f| = 2K |r - r0|, no square root), virial d_x f_x and d_y f_y
/// (LAMMPS's `virial[0]`, `virial[1]`) and, for present slots, r^2 (the largest kept). Absent
/// slots have f = 0 and add nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlotSums {
    /// Per lane: energy (energy), virial xx and yy (energy), largest r^2 (length^2).
    lanes: [[f64; SUM_LANES]; 4],
}

impl SlotSums {
    /// The tally: the lanes added in lane order.
    pub fn total(&self) -> SpringTally {
        let add = |lanes: &[f64; SUM_LANES]| lanes.iter().fold(0.0, |sum, v| sum + v);
        let [energy, xx, yy, longest] = &self.lanes;
        SpringTally {
            energy: add(energy),
            virial_xx: add(xx),
            virial_yy: add(yy),
            max_length_sq: longest.iter().fold(0.0f64, |m, &v| m.max(v)),
        }
    }

    /// Adds one slot of folded bond vector (dx, dy), force (fx, fy) and presence to `lane`.
    #[inline(always)]
    fn add(
        &mut self,
        lane: usize,
        c: &BondConsts,
        [dx, dy]: [f64; 2],
        [fx, fy]: [f64; 2],
        present: bool,
    ) {
        let [energy, xx, yy, longest] = &mut self.lanes;
        // 1 / (4K) = -1 / (2 k2), k2 = -2K.
        energy[lane] += (fx * fx + fy * fy) * (-0.5 / c.k2);
        xx[lane] += dx * fx;
        yy[lane] += dy * fy;
        let rsq = if present { dx * dx + dy * dy } else { 0.0 };
        longest[lane] = longest[lane].max(rsq);
    }

    /// The sums with lane k holding lane (k + by) mod [`SUM_LANES`] of these.
    fn rotated(&self, by: usize) -> Self {
        SlotSums {
            lanes: self
                .lanes
                .map(|q| std::array::from_fn(|k| q[(k + by) % SUM_LANES])),
        }
    }
}

/// Bond forces for bonds whose ends lie side by side in columns: bond b joins
/// (ends[0][b], ends[1][b]) to (ends[2][b], ends[3][b]) if `present[b]` is non-zero; absent
/// bonds get zero force. With `tally` = (sums, lane), bond b also adds to `sums` in lane
/// (lane + b) mod [`SUM_LANES`] (the lane of the run's first slot given).
///
/// # Safety
/// `isa` must be supported by this CPU.
pub unsafe fn side_by_side(
    isa: Isa,
    c: &BondConsts,
    ends: [&[f64]; 4],
    present: &[u8],
    px: &mut [f64],
    py: &mut [f64],
    tally: Option<(&mut SlotSums, usize)>,
) {
    let m = px.len();
    assert!(
        py.len() == m && present.len() >= m && ends.iter().all(|e| e.len() >= m),
        "columns shorter than the output"
    );
    let first = tally.as_ref().map_or(0, |(_, lane)| lane % SUM_LANES);
    match tally {
        None => side_by_side_summing::<false>(isa, c, ends, present, px, py, None),
        Some((sums, _)) if first == 0 => {
            side_by_side_summing::<true>(isa, c, ends, present, px, py, Some(sums))
        }
        Some((sums, _)) if m < SUM_LANES => {
            // A short run off lane 0 (a wrapped column, or a whole row of L < 8): the same
            // additions slot by slot.
            side_by_side_summing::<false>(isa, c, ends, present, px, py, None);
            let [xi, yi, xj, yj] = ends;
            for b in 0..m {
                let d = [
                    fold(xi[b] - xj[b], c.len[0], c.half[0]),
                    fold(yi[b] - yj[b], c.len[1], c.half[1]),
                ];
                sums.add(
                    (first + b) % SUM_LANES,
                    c,
                    d,
                    [px[b], py[b]],
                    present[b] != 0,
                );
            }
        }
        Some((sums, _)) => {
            let mut frame = sums.rotated(first);
            side_by_side_summing::<true>(isa, c, ends, present, px, py, Some(&mut frame));
            *sums = frame.rotated(SUM_LANES - first);
        }
    }
}

/// [`side_by_side`] with the sums (when `TALLY`) in lane b mod [`SUM_LANES`] for bond b.
///
/// # Safety
/// As [`side_by_side`]; the columns checked by it; `sums` given when `TALLY`.
#[inline(always)]
unsafe fn side_by_side_summing<const TALLY: bool>(
    isa: Isa,
    c: &BondConsts,
    ends: [&[f64]; 4],
    present: &[u8],
    px: &mut [f64],
    py: &mut [f64],
    sums: Option<&mut SlotSums>,
) {
    match isa {
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => simd::side_by_side_avx512::<TALLY>(c, ends, present, px, py, sums),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => simd::side_by_side_avx2::<TALLY>(c, ends, present, px, py, sums),
        _ => {
            let [xi, yi, xj, yj] = ends;
            let mut sums = sums;
            for b in 0..px.len() {
                let (dx, dy) = (
                    fold(xi[b] - xj[b], c.len[0], c.half[0]),
                    fold(yi[b] - yj[b], c.len[1], c.half[1]),
                );
                [px[b], py[b]] = if present[b] != 0 {
                    exact(c, dx, dy)
                } else {
                    [0.0; 2]
                };
                if let Some(sums) = sums.as_deref_mut() {
                    sums.add(b % SUM_LANES, c, [dx, dy], [px[b], py[b]], present[b] != 0);
                }
            }
        }
    }
}

/// Minimum image without branches: one box length off at most, as between rebuilds.
#[inline(always)]
pub(crate) fn fold(d: f64, len: f64, half: f64) -> f64 {
    let d = if d > half { d - len } else { d };
    if d < -half {
        d + len
    } else {
        d
    }
}

/// The exact formula for one bond of minimum-image separation (dx, dy).
#[inline(always)]
fn exact(c: &BondConsts, dx: f64, dy: f64) -> [f64; 2] {
    let r = (dx * dx + dy * dy).sqrt();
    let fbond = if r > 0.0 { c.k2 * (r - c.r0) / r } else { 0.0 };
    [dx * fbond, dy * fbond]
}

#[cfg(target_arch = "x86_64")]
mod simd {
    use super::{BondConsts, SlotSums, SUM_LANES};
    use std::arch::x86_64::*;

    /// Below this r^2 (r < 1e-15) the estimate is not used: the hardware takes subnormal
    /// inputs for zero, and single precision flushes them.
    const TINY_RSQ: f64 = 1e-30;
    /// Above this r^2 single precision would overflow (AVX2's estimate).
    const HUGE_RSQ: f64 = 1e30;

    /// Runs `full` for every block of `w` items below `m`, then `tail` with the start and
    /// length of what is left (which the kernels run as a vector with the other lanes zero, so
    /// every item sees the same vector arithmetic wherever a range starts or ends).
    macro_rules! for_blocks {
        ($m:expr, $w:expr, |$b:ident| $full:block, |$start:ident, $k:ident| $tail:block) => {{
            let whole = $m / $w * $w;
            for $b in (0..whole).step_by($w) $full
            let ($start, $k) = (whole, $m - whole);
            if $k > 0 $tail
        }};
    }

    /// The gathered-ends loop of one vector unit.
    macro_rules! gathered_loop {
        ($name:ident, $features:literal, $w:literal, $kernel:ident) => {
            #[target_feature(enable = $features)]
            pub unsafe fn $name(
                c: &BondConsts,
                x: &[f64],
                y: &[f64],
                bi: &[u32],
                bj: &[u32],
                p: &mut [[f64; 2]],
            ) {
                for_blocks!(
                    p.len(),
                    $w,
                    |b| {
                        $kernel(
                            c,
                            x,
                            y,
                            bi.as_ptr().add(b),
                            bj.as_ptr().add(b),
                            p.as_mut_ptr().add(b),
                        )
                    },
                    |b, k| {
                        // Padding bonds join node 0 to itself: zero length, zero force, dropped.
                        let (mut ti, mut tj, mut tp) = ([0u32; $w], [0u32; $w], [[0.0f64; 2]; $w]);
                        ti[..k].copy_from_slice(&bi[b..b + k]);
                        tj[..k].copy_from_slice(&bj[b..b + k]);
                        $kernel(c, x, y, ti.as_ptr(), tj.as_ptr(), tp.as_mut_ptr());
                        p[b..b + k].copy_from_slice(&tp[..k]);
                    }
                )
            }
        };
    }

    /// The side-by-side loop of one vector unit: whole vectors, then the rest through the
    /// kernel's lane mask (masked-off lanes load as zero and are not stored, so every bond sees
    /// the same vector arithmetic wherever a run starts or ends). With `TALLY` the sums ride in
    /// registers, `SUM_LANES / w` vectors per quantity, and vector k of the run adds to part
    /// k mod `SUM_LANES / w` (lane b mod `SUM_LANES` for bond b).
    macro_rules! side_by_side_loop {
        ($name:ident, $features:literal, $w:literal, $vector:ty, $load:ident, $store:ident, $zero:ident, $kernel:ident) => {
            #[target_feature(enable = $features)]
            #[allow(clippy::modulo_one)] // one part when the vector holds every lane
            pub unsafe fn $name<const TALLY: bool>(
                c: &BondConsts,
                ends: [&[f64]; 4],
                present: &[u8],
                px: &mut [f64],
                py: &mut [f64],
                mut sums: Option<&mut SlotSums>,
            ) {
                const PARTS: usize = SUM_LANES / $w;
                let mut acc: [[$vector; 4]; PARTS] = std::array::from_fn(|part| {
                    std::array::from_fn(|q| match sums.as_deref() {
                        Some(sums) if TALLY => $load(sums.lanes[q].as_ptr().add(part * $w)),
                        _ => $zero(),
                    })
                });
                for_blocks!(
                    px.len(),
                    $w,
                    |b| {
                        $kernel::<TALLY>(
                            c,
                            ends.map(|e| e.as_ptr().add(b)),
                            present.as_ptr().add(b),
                            px.as_mut_ptr().add(b),
                            py.as_mut_ptr().add(b),
                            $w,
                            &mut acc[b / $w % PARTS],
                        )
                    },
                    |b, k| {
                        $kernel::<TALLY>(
                            c,
                            ends.map(|e| e.as_ptr().add(b)),
                            present.as_ptr().add(b),
                            px.as_mut_ptr().add(b),
                            py.as_mut_ptr().add(b),
                            k,
                            &mut acc[b / $w % PARTS],
                        )
                    }
                );
                if let Some(sums) = sums.as_deref_mut().filter(|_| TALLY) {
                    for (part, vectors) in acc.iter().enumerate() {
                        for (q, &v) in vectors.iter().enumerate() {
                            $store(sums.lanes[q].as_mut_ptr().add(part * $w), v);
                        }
                    }
                }
            }
        };
    }

    gathered_loop!(gathered_avx512, "avx512f", 8, gathered8);
    gathered_loop!(gathered_avx2, "avx2,fma", 4, gathered4);
    side_by_side_loop!(
        side_by_side_avx512,
        "avx512f",
        8,
        __m512d,
        _mm512_loadu_pd,
        _mm512_storeu_pd,
        _mm512_setzero_pd,
        side_by_side8
    );
    side_by_side_loop!(
        side_by_side_avx2,
        "avx2,fma",
        4,
        __m256d,
        _mm256_loadu_pd,
        _mm256_storeu_pd,
        _mm256_setzero_pd,
        side_by_side4
    );

    /// The minimum image of eight separations.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn fold8(d: __m512d, len: f64, half: f64) -> __m512d {
        let (len, half) = (_mm512_set1_pd(len), _mm512_set1_pd(half));
        let d = _mm512_mask_sub_pd(d, _mm512_cmp_pd_mask::<_CMP_GT_OQ>(d, half), d, len);
        let minus_half = _mm512_sub_pd(_mm512_setzero_pd(), half);
        _mm512_mask_add_pd(d, _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d, minus_half), d, len)
    }

    /// Eight bond forces from minimum-image separations: rsq^(-1/2) by estimate and two Newton
    /// steps (exact for r < 1e-15), fbond = -2K (1 - r0 / r); zero where `keep` is clear or
    /// the bond has no length.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn spring8(c: &BondConsts, dx: __m512d, dy: __m512d, keep: __mmask8) -> (__m512d, __m512d) {
        let rsq = _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx));
        let half_rsq = _mm512_mul_pd(_mm512_set1_pd(0.5), rsq);
        let mut inv_r = _mm512_rsqrt14_pd(rsq);
        for _ in 0..2 {
            let t = _mm512_fnmadd_pd(half_rsq, _mm512_mul_pd(inv_r, inv_r), _mm512_set1_pd(1.5));
            inv_r = _mm512_mul_pd(inv_r, t);
        }
        // Bonds too short for the estimate (it takes subnormal rsq for zero): the exact 1/r
        // in those lanes; zero-length bonds get no force.
        let mut keep = keep;
        let tiny = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(rsq, _mm512_set1_pd(TINY_RSQ));
        if tiny != 0 {
            inv_r = _mm512_mask_div_pd(inv_r, tiny, _mm512_set1_pd(1.0), _mm512_sqrt_pd(rsq));
            keep &= _mm512_cmp_pd_mask::<_CMP_GT_OQ>(rsq, _mm512_setzero_pd());
        }
        let stretch = _mm512_fnmadd_pd(_mm512_set1_pd(c.r0), inv_r, _mm512_set1_pd(1.0)); // 1 - r0/r
        let fbond = _mm512_maskz_mul_pd(keep, _mm512_set1_pd(c.k2), stretch);
        (_mm512_mul_pd(dx, fbond), _mm512_mul_pd(dy, fbond))
    }

    /// Eight bonds with gathered ends, written as (fx, fy) pairs.
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn gathered8(
        c: &BondConsts,
        x: &[f64],
        y: &[f64],
        bi: *const u32,
        bj: *const u32,
        out: *mut [f64; 2],
    ) {
        let vi = _mm256_loadu_si256(bi as *const __m256i);
        let vj = _mm256_loadu_si256(bj as *const __m256i);
        let dx = _mm512_sub_pd(
            _mm512_i32gather_pd::<8>(vi, x.as_ptr()),
            _mm512_i32gather_pd::<8>(vj, x.as_ptr()),
        );
        let dy = _mm512_sub_pd(
            _mm512_i32gather_pd::<8>(vi, y.as_ptr()),
            _mm512_i32gather_pd::<8>(vj, y.as_ptr()),
        );
        let (dx, dy) = (
            fold8(dx, c.len[0], c.half[0]),
            fold8(dy, c.len[1], c.half[1]),
        );
        let (fx, fy) = spring8(c, dx, dy, 0xff);
        let first = _mm512_set_epi64(11, 3, 10, 2, 9, 1, 8, 0);
        let second = _mm512_set_epi64(15, 7, 14, 6, 13, 5, 12, 4);
        _mm512_storeu_pd(out as *mut f64, _mm512_permutex2var_pd(fx, first, fy));
        _mm512_storeu_pd(
            (out as *mut f64).add(8),
            _mm512_permutex2var_pd(fx, second, fy),
        );
    }

    /// The first `lanes` (at most eight) bonds with their ends side by side in columns (xi, yi,
    /// xj, yj); the other lanes are neither read nor written. With `TALLY` each bond also adds
    /// to its lane of `sums` (energy, virial xx, virial yy, largest r^2), the masked-off lanes
    /// adding zero.
    #[inline]
    #[target_feature(enable = "avx512f")]
    unsafe fn side_by_side8<const TALLY: bool>(
        c: &BondConsts,
        ends: [*const f64; 4],
        present: *const u8,
        px: *mut f64,
        py: *mut f64,
        lanes: usize,
        sums: &mut [__m512d; 4],
    ) {
        let (some, [xi, yi, xj, yj], keep) = if lanes == 8 {
            let keep = _mm512_cmpneq_epi64_mask(
                _mm512_cvtepu8_epi64(_mm_loadl_epi64(present as *const __m128i)),
                _mm512_setzero_si512(),
            );
            (0xff, ends.map(|e| _mm512_loadu_pd(e)), keep)
        } else {
            let some = (1u8 << lanes) - 1;
            let keep = (0..lanes).fold(0u8, |keep, b| {
                keep | (u8::from(present.add(b).read() != 0) << b)
            });
            (some, ends.map(|e| _mm512_maskz_loadu_pd(some, e)), keep)
        };
        let dx = fold8(_mm512_sub_pd(xi, xj), c.len[0], c.half[0]);
        let dy = fold8(_mm512_sub_pd(yi, yj), c.len[1], c.half[1]);
        let (fx, fy) = spring8(c, dx, dy, keep);
        if lanes == 8 {
            _mm512_storeu_pd(px, fx);
            _mm512_storeu_pd(py, fy);
        } else {
            _mm512_mask_storeu_pd(px, some, fx);
            _mm512_mask_storeu_pd(py, some, fy);
        }
        if TALLY {
            // The additions of `SlotSums::add`, lane by lane (no fused multiply-adds).
            let [energy, xx, yy, longest] = sums;
            let f_sq = _mm512_add_pd(_mm512_mul_pd(fx, fx), _mm512_mul_pd(fy, fy));
            *energy = _mm512_add_pd(*energy, _mm512_mul_pd(f_sq, _mm512_set1_pd(-0.5 / c.k2)));
            *xx = _mm512_add_pd(*xx, _mm512_mul_pd(dx, fx));
            *yy = _mm512_add_pd(*yy, _mm512_mul_pd(dy, fy));
            let rsq = _mm512_maskz_add_pd(keep, _mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            // As f64::max: a NaN r^2 leaves the lane as it was (maxpd returns its second operand).
            *longest = _mm512_max_pd(rsq, *longest);
        }
    }

    /// The minimum image of four separations.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn fold4(d: __m256d, len: f64, half: f64) -> __m256d {
        let (len, half) = (_mm256_set1_pd(len), _mm256_set1_pd(half));
        let above = _mm256_cmp_pd::<_CMP_GT_OQ>(d, half);
        let d = _mm256_blendv_pd(d, _mm256_sub_pd(d, len), above);
        let below = _mm256_cmp_pd::<_CMP_LT_OQ>(d, _mm256_sub_pd(_mm256_setzero_pd(), half));
        _mm256_blendv_pd(d, _mm256_add_pd(d, len), below)
    }

    /// As [`spring8`] for four bonds, with a single-precision estimate and three Newton steps;
    /// `keep` is all ones in the lanes to keep.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn spring4(c: &BondConsts, dx: __m256d, dy: __m256d, keep: __m256d) -> (__m256d, __m256d) {
        let rsq = _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx));
        let half_rsq = _mm256_mul_pd(_mm256_set1_pd(0.5), rsq);
        let mut inv_r = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(rsq)));
        for _ in 0..3 {
            let t = _mm256_fnmadd_pd(half_rsq, _mm256_mul_pd(inv_r, inv_r), _mm256_set1_pd(1.5));
            inv_r = _mm256_mul_pd(inv_r, t);
        }
        // Bonds beyond the single-precision estimate's range: the exact 1/r in those lanes;
        // zero-length bonds get no force.
        let outside = _mm256_or_pd(
            _mm256_cmp_pd::<_CMP_LT_OQ>(rsq, _mm256_set1_pd(TINY_RSQ)),
            _mm256_cmp_pd::<_CMP_GT_OQ>(rsq, _mm256_set1_pd(HUGE_RSQ)),
        );
        if _mm256_movemask_pd(outside) != 0 {
            inv_r = _mm256_blendv_pd(
                inv_r,
                _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(rsq)),
                outside,
            );
        }
        let stretch = _mm256_fnmadd_pd(_mm256_set1_pd(c.r0), inv_r, _mm256_set1_pd(1.0));
        let keep = _mm256_and_pd(keep, _mm256_cmp_pd::<_CMP_GT_OQ>(rsq, _mm256_setzero_pd()));
        let fbond = _mm256_and_pd(keep, _mm256_mul_pd(_mm256_set1_pd(c.k2), stretch));
        (_mm256_mul_pd(dx, fbond), _mm256_mul_pd(dy, fbond))
    }

    /// Four bonds with gathered ends, written as (fx, fy) pairs.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn gathered4(
        c: &BondConsts,
        x: &[f64],
        y: &[f64],
        bi: *const u32,
        bj: *const u32,
        out: *mut [f64; 2],
    ) {
        let vi = _mm_loadu_si128(bi as *const __m128i);
        let vj = _mm_loadu_si128(bj as *const __m128i);
        let dx = _mm256_sub_pd(
            _mm256_i32gather_pd::<8>(x.as_ptr(), vi),
            _mm256_i32gather_pd::<8>(x.as_ptr(), vj),
        );
        let dy = _mm256_sub_pd(
            _mm256_i32gather_pd::<8>(y.as_ptr(), vi),
            _mm256_i32gather_pd::<8>(y.as_ptr(), vj),
        );
        let all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        let (dx, dy) = (
            fold4(dx, c.len[0], c.half[0]),
            fold4(dy, c.len[1], c.half[1]),
        );
        let (fx, fy) = spring4(c, dx, dy, all);
        // (fx0 fy0 fx2 fy2), (fx1 fy1 fx3 fy3) -> (fx0 fy0 fx1 fy1), (fx2 fy2 fx3 fy3)
        let (even, odd) = (_mm256_unpacklo_pd(fx, fy), _mm256_unpackhi_pd(fx, fy));
        _mm256_storeu_pd(out as *mut f64, _mm256_permute2f128_pd::<0x20>(even, odd));
        _mm256_storeu_pd(
            (out as *mut f64).add(4),
            _mm256_permute2f128_pd::<0x31>(even, odd),
        );
    }

    /// The first `lanes` (at most four) bonds with their ends side by side in columns (xi, yi,
    /// xj, yj); the other lanes are neither read nor written. With `TALLY` as [`side_by_side8`].
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn side_by_side4<const TALLY: bool>(
        c: &BondConsts,
        ends: [*const f64; 4],
        present: *const u8,
        px: *mut f64,
        py: *mut f64,
        lanes: usize,
        sums: &mut [__m256d; 4],
    ) {
        let lane = |b: usize, on: bool| if b < lanes && on { -1 } else { 0 };
        let some = _mm256_set_epi64x(lane(3, true), lane(2, true), lane(1, true), lane(0, true));
        let (ends, keep) = if lanes == 4 {
            let bytes =
                _mm256_cvtepu8_epi64(_mm_cvtsi32_si128((present as *const i32).read_unaligned()));
            let absent = _mm256_cmpeq_epi64(bytes, _mm256_setzero_si256());
            let keep = _mm256_castsi256_pd(_mm256_xor_si256(absent, _mm256_set1_epi64x(-1)));
            (ends.map(|e| _mm256_loadu_pd(e)), keep)
        } else {
            let kept = |b: usize| lane(b, b < lanes && present.add(b).read() != 0);
            let keep = _mm256_castsi256_pd(_mm256_set_epi64x(kept(3), kept(2), kept(1), kept(0)));
            (ends.map(|e| _mm256_maskload_pd(e, some)), keep)
        };
        let [xi, yi, xj, yj] = ends;
        let dx = fold4(_mm256_sub_pd(xi, xj), c.len[0], c.half[0]);
        let dy = fold4(_mm256_sub_pd(yi, yj), c.len[1], c.half[1]);
        let (fx, fy) = spring4(c, dx, dy, keep);
        if lanes == 4 {
            _mm256_storeu_pd(px, fx);
            _mm256_storeu_pd(py, fy);
        } else {
            _mm256_maskstore_pd(px, some, fx);
            _mm256_maskstore_pd(py, some, fy);
        }
        if TALLY {
            let [energy, xx, yy, longest] = sums;
            let f_sq = _mm256_add_pd(_mm256_mul_pd(fx, fx), _mm256_mul_pd(fy, fy));
            *energy = _mm256_add_pd(*energy, _mm256_mul_pd(f_sq, _mm256_set1_pd(-0.5 / c.k2)));
            *xx = _mm256_add_pd(*xx, _mm256_mul_pd(dx, fx));
            *yy = _mm256_add_pd(*yy, _mm256_mul_pd(dy, fy));
            let rsq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            *longest = _mm256_max_pd(_mm256_and_pd(keep, rsq), *longest);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bonds of every length that occurs (compressed, stretched, across the boundary, zero).
    fn scene() -> (Cell, Vec<f64>, Vec<f64>, Vec<u32>, Vec<u32>) {
        let cell = Cell::new(10.0, 12.0);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        let mut s = 7u64;
        for _ in 0..203 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            x.push((s >> 11) as f64 / (1u64 << 53) as f64 * 10.0);
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            y.push((s >> 11) as f64 / (1u64 << 53) as f64 * 12.0);
        }
        let n = x.len() as u32;
        let bi: Vec<u32> = (0..n).collect();
        let mut bj: Vec<u32> = (0..n).map(|k| (k * 37 + 11) % n).collect();
        bj[5] = 5; // a zero-length bond
        (cell, x, y, bi, bj)
    }

    #[test]
    fn every_vector_path_agrees_with_the_exact_formula() {
        let (cell, x, y, bi, bj) = scene();
        let c = BondConsts::new(
            Spring {
                k: 500.0,
                rest_length: 1.0,
            },
            &cell,
        );
        let mut want_all = vec![[0.0; 2]; bi.len()];
        unsafe { gathered(Isa::Portable, &c, &x, &y, &bi, &bj, &mut want_all) };
        for isa in usable() {
            let mut p = vec![[f64::NAN; 2]; bi.len()];
            // SAFETY: indices < 203, and the ISA is available.
            unsafe { gathered(isa, &c, &x, &y, &bi, &bj, &mut p) };
            for (b, (got, want)) in p.iter().zip(&want_all).enumerate() {
                for k in 0..2 {
                    let scale = 1e-12 * (1.0 + want[k].abs());
                    assert!(
                        (got[k] - want[k]).abs() <= scale,
                        "{isa:?} bond {b}: {got:?} vs {want:?}"
                    );
                }
            }
            assert_eq!(p[5], [0.0, 0.0]);
            // Split in two at an odd point: every bond gets the same bits.
            let mut q = vec![[0.0; 2]; bi.len()];
            let (q1, q2) = q.split_at_mut(101);
            unsafe {
                gathered(isa, &c, &x, &y, &bi[..101], &bj[..101], q1);
                gathered(isa, &c, &x, &y, &bi[101..], &bj[101..], q2);
            }
            assert_eq!(p, q, "{isa:?}: the split changed the bits");
        }
    }

    /// The ISAs this CPU can run.
    fn usable() -> Vec<Isa> {
        match Isa::detect() {
            Isa::Avx512 => vec![Isa::Avx512, Isa::Avx2, Isa::Portable],
            Isa::Avx2 => vec![Isa::Avx2, Isa::Portable],
            Isa::Portable => vec![Isa::Portable],
        }
    }

    #[test]
    fn very_short_and_very_long_bonds_get_the_exact_force_on_every_vector_unit() {
        let cell = Cell::new(1e40, 1e40);
        let c = BondConsts::new(
            Spring {
                k: 500.0,
                rest_length: 1.0,
            },
            &cell,
        );
        let lengths = [3e-20, 1e-155, 1e-310, 0.0, 1e-10, 1.0, 1e16, 1e20, 2e39];
        let x: Vec<f64> = std::iter::once(0.0).chain(lengths).collect();
        let y = vec![0.0; x.len()];
        let bi = vec![0u32; lengths.len()];
        let bj: Vec<u32> = (1..=lengths.len() as u32).collect();
        let mut want = vec![[0.0; 2]; lengths.len()];
        unsafe { gathered(Isa::Portable, &c, &x, &y, &bi, &bj, &mut want) };
        for isa in usable() {
            let mut got = vec![[f64::NAN; 2]; lengths.len()];
            unsafe { gathered(isa, &c, &x, &y, &bi, &bj, &mut got) };
            for (b, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(
                    g[0].is_finite() && (g[0] - w[0]).abs() <= 1e-12 * w[0].abs().max(1.0),
                    "{isa:?} length {}: {g:?} vs {w:?}",
                    lengths[b]
                );
            }
        }
    }

    /// The scene's bonds with their ends side by side (x_i, y_i, x_j, y_j), every third one
    /// absent, and the constants of a spring in its box.
    fn side_by_side_scene() -> (BondConsts, [Vec<f64>; 4], Vec<u8>) {
        let (cell, x, y, bi, bj) = scene();
        let c = BondConsts::new(
            Spring {
                k: 500.0,
                rest_length: 1.0,
            },
            &cell,
        );
        let column =
            |v: &[f64], idx: &[u32]| idx.iter().map(|&k| v[k as usize]).collect::<Vec<_>>();
        let ends = [
            column(&x, &bi),
            column(&y, &bi),
            column(&x, &bj),
            column(&y, &bj),
        ];
        let present = (0..bi.len()).map(|b| (b % 3 != 1) as u8).collect();
        (c, ends, present)
    }

    #[test]
    fn side_by_side_bonds_agree_with_gathered_ones_and_absent_slots_give_zero() {
        let (_, x, y, bi, bj) = scene();
        let (c, [xi, yi, xj, yj], present) = side_by_side_scene();
        for isa in usable() {
            let mut want = vec![[0.0; 2]; bi.len()];
            unsafe { gathered(Isa::Portable, &c, &x, &y, &bi, &bj, &mut want) };
            let m = bi.len();
            let (mut px, mut py) = (vec![f64::NAN; m], vec![f64::NAN; m]);
            unsafe {
                side_by_side(
                    isa,
                    &c,
                    [&xi, &yi, &xj, &yj],
                    &present,
                    &mut px,
                    &mut py,
                    None,
                )
            };
            for b in 0..m {
                if present[b] == 0 {
                    assert_eq!([px[b], py[b]], [0.0, 0.0], "{isa:?}: absent slot {b}");
                } else {
                    for (got, want) in [px[b], py[b]].into_iter().zip(want[b]) {
                        assert!(
                            (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                            "{isa:?} bond {b}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_short_side_by_side_run_gives_the_bits_of_a_long_one_and_writes_only_its_own() {
        let (c, ends, present) = side_by_side_scene();
        let m = present.len();
        for isa in usable() {
            let (mut px, mut py) = (vec![0.0; m], vec![0.0; m]);
            let all = ends.each_ref().map(|e| &e[..]);
            unsafe { side_by_side(isa, &c, all, &present, &mut px, &mut py, None) };
            // Runs of every length up to two vectors and more, at odd starts.
            for (start, len) in (1..=19).map(|len| (3 + 7 * len, len)) {
                let run = start..start + len;
                let (mut qx, mut qy) = (vec![7.0; m], vec![7.0; m]);
                let part = ends.each_ref().map(|e| &e[run.clone()]);
                unsafe {
                    side_by_side(
                        isa,
                        &c,
                        part,
                        &present[run.clone()],
                        &mut qx[run.clone()],
                        &mut qy[run.clone()],
                        None,
                    )
                };
                for b in 0..m {
                    let want = if run.contains(&b) {
                        [px[b], py[b]]
                    } else {
                        [7.0, 7.0]
                    };
                    assert_eq!([qx[b], qy[b]], want, "{isa:?} run {run:?}, bond {b}");
                }
            }
        }
    }

    /// Every lane's bits (a -0 is not a +0 here).
    fn bits(sums: &SlotSums) -> [[u64; SUM_LANES]; 4] {
        sums.lanes.map(|q| q.map(f64::to_bits))
    }

    #[test]
    fn the_tally_of_a_run_is_the_slot_by_slot_sum_on_every_vector_unit_however_cut() {
        let (c, ends, present) = side_by_side_scene();
        let m = present.len();
        // A row's tally as the definition reads: slot s adds to lane s mod SUM_LANES, in order.
        let by_slot = |px: &[f64], py: &[f64], slots: std::ops::Range<usize>| {
            let mut sums = SlotSums::default();
            for s in slots {
                let d = [
                    fold(ends[0][s] - ends[2][s], c.len[0], c.half[0]),
                    fold(ends[1][s] - ends[3][s], c.len[1], c.half[1]),
                ];
                sums.add(s % SUM_LANES, &c, d, [px[s], py[s]], present[s] != 0);
            }
            sums
        };
        for isa in usable() {
            let (mut px, mut py) = (vec![0.0; m], vec![0.0; m]);
            let all = ends.each_ref().map(|e| &e[..]);
            let mut whole = SlotSums::default();
            unsafe {
                side_by_side(
                    isa,
                    &c,
                    all,
                    &present,
                    &mut px,
                    &mut py,
                    Some((&mut whole, 0)),
                )
            };
            assert_eq!(whole, by_slot(&px, &py, 0..m), "{isa:?}: one run");
            assert!(whole.total().energy > 0.0 && whole.total().max_length_sq > 0.0);
            // Cut into runs of every length from 1 to 19 (first lanes 0 to 7, short runs off
            // lane 0 and long ones), each adding to the same sums: the bits of one run.
            let (mut cut, mut start) = (SlotSums::default(), 0);
            for len in (1..=19).cycle() {
                let run = start..(start + len).min(m);
                let part = ends.each_ref().map(|e| &e[run.clone()]);
                let (mut qx, mut qy) = (vec![0.0; run.len()], vec![0.0; run.len()]);
                let tally = Some((&mut cut, run.start));
                unsafe {
                    side_by_side(
                        isa,
                        &c,
                        part,
                        &present[run.clone()],
                        &mut qx,
                        &mut qy,
                        tally,
                    )
                };
                assert_eq!((&qx[..], &qy[..]), (&px[run.clone()], &py[run.clone()]));
                start = run.end;
                if start == m {
                    break;
                }
            }
            assert_eq!(bits(&cut), bits(&whole), "{isa:?}: cut into runs");
        }
    }
}
