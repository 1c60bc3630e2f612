//! Sines and cosines of several angles at once, branch-free, for the closed-form hot paths,
//! and a branch-light four-quadrant arctangent ([`atan2`], [`atan2_lanes`]) for the closed-form IK.
//!
//! [`sin_cos3`] evaluates the three joint angles of a leg together; it is the single place
//! where the kinematic closed forms get their trigonometry. Each angle goes through the
//! same straight-line code ([`sin_cos_lane`]), so the compiler can run the lanes side by
//! side in SIMD registers and no lane waits on a data-dependent branch:
//!
//! 1. **Cody–Waite reduction by π/2.** k = round(x·2/π) (by the 1.5·2⁵² "magic number"
//!    trick, no libm call), r = ((x − k·P1) − k·P2) − k·P3 with π/2 = P1 + P2 + P3 split
//!    so that P1 and P2 have 33 significant bits: k·P1 and k·P2 are exact for
//!    |k| < 2²⁰, and x − k·P1 is exact (Sterbenz). r lies in [−π/4, π/4].
//! 2. **Minimax polynomials** (the cephes `sin.c` coefficients for [−π/4, π/4]):
//!    sin r = r + r³·S(r²), cos r = 1 − r²/2 + r⁴·C(r²), by Estrin's scheme (a dependency
//!    chain of 3 multiply-adds instead of Horner's 6: single calls are latency-bound).
//! 3. **Quadrant** k mod 4 swaps sine and cosine and flips signs by bit masks, no branches.
//!
//! The fast path holds for |x| ≤ [`FAST_PATH_BOUND`] (10⁶ rad, so |k| < 2²⁰); beyond it, or
//! for a non-finite x, the lane falls back to `f64::sin_cos` (one well-predicted branch
//! per call, never taken for joint angles). Accuracy, tested against `f64::sin_cos` over
//! random angles in `tests/trig.rs`: at most [`MAX_ULP_ERROR`] ulp from std, provided the angle is not
//! within 1e-14 rad of a multiple of π/2 at |k| ≈ 2²⁰ (the reduction's absolute error is
//! below 1e-30 rad·|k|/10⁶, so near a zero of sin or cos the error is absolute, not
//! relative; at the knee's own singular values 0 and π it is exact to the ulp).
//!
//! On x86-64 processors with AVX2 and FMA (detected at run time, cached by std),
//! [`sin_cos3`] and the closed forms of `geometry.rs` run the lanes in one 256-bit
//! register with fused multiply-adds (hand-written intrinsics), and the batch path
//! (`batch.rs`) in 512-bit registers when AVX-512F is there too. Those paths perform the
//! same operations in the same order and give the same bits as each other (unit tests
//! below); they differ from the baseline lanes without FMA by rounding only, within the
//! same accuracy bound.

// the constants keep the digits as published by fdlibm and cephes; rustc rounds them
#![allow(clippy::excessive_precision)]

use std::f64::consts::FRAC_2_PI;

/// Largest |x| (rad) served by the polynomial path; larger angles use `f64::sin_cos`.
pub const FAST_PATH_BOUND: f64 = 1.0e6;

/// Accuracy bound of the fast path: the largest distance from `f64::sin_cos`, in units in
/// the last place (ulp), over random angles with |x| ≤ 10⁶ rad (`tests/trig.rs`; a scan of
/// 4·10⁶ random angles found 2 ulp for sin and cos, small and large angles alike).
pub const MAX_ULP_ERROR: u64 = 2;

/// π/2 = P1 + P2 + P3 (fdlibm's `pio2_1`, `pio2_2`, `pio2_2t`): P1, P2 with 33 bits.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_631_54e-21;

/// Adding and subtracting 1.5·2⁵² rounds a double of magnitude < 2⁵¹ to the nearest
/// integer (ties to even); the integer sits in the low mantissa bits of the sum.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// cephes `sincof`: sin r = r + r³·S(r²) on [−π/4, π/4].
const S: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];

/// cephes `coscof`: cos r = 1 − r²/2 + r⁴·C(r²) on [−π/4, π/4].
const C: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// `(sin x, cos x)` by the branch-free fast path; valid for |x| ≤ [`FAST_PATH_BOUND`]
/// (outside it the result is meaningless: callers check the bound, as [`sin_cos`] does).
///
/// ```
/// let (s, c) = hexabot::kernels::trig::sin_cos_lane(1.0);
/// assert!((s - 1f64.sin()).abs() <= f64::EPSILON);
/// assert!((c - 1f64.cos()).abs() <= f64::EPSILON);
/// ```
#[inline(always)]
pub fn sin_cos_lane(x: f64) -> (f64, f64) {
    sin_cos_lane_with::<false>(x)
}

/// The fast path with fused multiply-adds (`FMA = true`) for code compiled with the `fma`
/// target feature (the batch path); without the feature `mul_add` would be a libm call.
/// The results differ from [`sin_cos_lane`] by rounding only (same accuracy bound).
#[inline(always)]
pub(crate) fn sin_cos_lane_with<const FMA: bool>(x: f64) -> (f64, f64) {
    let madd = madd::<FMA>;
    // 1. k = round(x·2/π); its low bits are the quadrant
    let t = madd(x, FRAC_2_PI, ROUND_MAGIC);
    let quadrant = t.to_bits();
    let k = t - ROUND_MAGIC;
    let r = madd(-k, PIO2_3, madd(-k, PIO2_2, madd(-k, PIO2_1, x))); // in [−π/4, π/4]
                                                                     // 2. polynomials on the reduced angle (Estrin's scheme: a short dependency chain)
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let ps = madd(
        madd(S[0], z, S[1]),
        z4,
        madd(madd(S[2], z, S[3]), z2, madd(S[4], z, S[5])),
    );
    let pc = madd(
        madd(C[0], z, C[1]),
        z4,
        madd(madd(C[2], z, C[3]), z2, madd(C[4], z, C[5])),
    );
    let sin_r = madd(r * z, ps, r);
    let cos_r = madd(z2, pc, madd(-0.5, z, 1.0));
    // 3. quadrant: odd k swaps sin and cos; sin flips sign for k mod 4 ∈ {2, 3}, cos for {1, 2}
    let swap = (quadrant & 1).wrapping_neg(); // all ones when k is odd
    let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
    let s = (cb & swap) | (sb & !swap);
    let c = (sb & swap) | (cb & !swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (f64::from_bits(s ^ sin_sign), f64::from_bits(c ^ cos_sign))
}

/// `(sin x, cos x)` for one angle in rad: the fast path, or `f64::sin_cos` beyond
/// [`FAST_PATH_BOUND`] and for non-finite x.
///
/// ```
/// let (s, c) = hexabot::kernels::trig::sin_cos(1.0e7); // beyond the fast path: std
/// assert_eq!((s, c), 1.0e7f64.sin_cos());
/// ```
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FAST_PATH_BOUND {
        sin_cos_lane(x)
    } else {
        x.sin_cos()
    }
}

/// `(sin a_i, cos a_i)` for three angles in rad, evaluated together (see the module).
///
/// On x86-64 processors with AVX2 and FMA (detected once, then a cached flag) the three
/// lanes run in one 4-wide register with fused multiply-adds; elsewhere in SSE2 registers
/// without. Either way within [`MAX_ULP_ERROR`] ulp of `f64::sin_cos`.
///
/// ```
/// let (s, c) = hexabot::kernels::trig::sin_cos3([0.0, std::f64::consts::FRAC_PI_2, 1.0]);
/// assert_eq!(s[0], 0.0);
/// assert!((c[1]).abs() < 1e-16);
/// assert!((s[2] - 1f64.sin()).abs() < 1e-16);
/// ```
#[inline]
pub fn sin_cos3(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    // NaN fails the comparison too, so non-finite angles also take std's path
    let in_range = a[0].abs() <= FAST_PATH_BOUND && a[1].abs() <= FAST_PATH_BOUND && a[2].abs() <= FAST_PATH_BOUND;
    if !in_range {
        let mut s = [0.0; 3];
        let mut c = [0.0; 3];
        for i in 0..3 {
            (s[i], c[i]) = sin_cos(a[i]);
        }
        return (s, c);
    }
    #[cfg(target_arch = "x86_64")]
    if has_avx2_fma() {
        // SAFETY: the processor supports AVX2 and FMA (checked by `has_avx2_fma`).
        return unsafe { sin_cos3_avx2_fma(a) };
    }
    sin_cos3_lanes::<false>(a)
}

#[inline(always)]
fn sin_cos3_lanes<const FMA: bool>(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    // four lanes (the last a dummy) so that a 4-wide register holds them all
    let (s, c) = sin_cos4_with::<FMA>([a[0], a[1], a[2], 0.0]);
    ([s[0], s[1], s[2]], [c[0], c[1], c[2]])
}

/// Four lanes of the fast path side by side, with the fallback to [`sin_cos`] when any
/// angle is beyond [`FAST_PATH_BOUND`] or not finite. `FMA = true` only in code compiled
/// with the `avx2` and `fma` target features: there the lanes are one 256-bit register.
#[inline(always)]
pub(crate) fn sin_cos4_with<const FMA: bool>(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        // SAFETY: FMA = true is instantiated only inside `#[target_feature(enable =
        // "avx2,fma")]` functions, which are called after `has_avx2_fma()`.
        return unsafe { sin_cos4_avx2_fma(x) };
    }
    let mut s = [0.0; 4];
    let mut c = [0.0; 4];
    for i in 0..4 {
        (s[i], c[i]) = sin_cos_lane_with::<FMA>(x[i]);
    }
    // NaN fails the comparison too, so non-finite angles also take std's path
    if !x.iter().all(|v| v.abs() <= FAST_PATH_BOUND) {
        for i in 0..4 {
            (s[i], c[i]) = sin_cos(x[i]);
        }
    }
    (s, c)
}

/// `(sin x_i, cos x_i)` for four angles in rad with exactly the bits of four [`sin_cos`]
/// calls (the baseline lanes, no fused multiply-add), evaluated together: in one 256-bit
/// register on x86-64 processors with AVX2 (detected once, then a cached flag). For
/// callers that must agree bit for bit with a scalar evaluation, e.g. a command evaluated
/// at four time steps at once (`command.rs`).
///
/// ```
/// let x = [0.3, -2.0, 1.0e7, 5.5];
/// let (s, c) = hexabot::kernels::trig::sin_cos4(x);
/// for i in 0..4 {
///     assert_eq!((s[i], c[i]), hexabot::kernels::trig::sin_cos(x[i])); // the same bits
/// }
/// ```
#[inline]
pub fn sin_cos4(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2_fma() {
        // SAFETY: the processor supports AVX2 and FMA (checked by `has_avx2_fma`).
        return unsafe { sin_cos4_avx2_plain(x) };
    }
    sin_cos4_plain_with::<false>(x)
}

/// [`sin_cos4`] in code already compiled with AVX2 and FMA (`AVX = true`; inlined there,
/// no dispatch) or in baseline code (`AVX = false`: four scalar [`sin_cos`] calls).
#[inline(always)]
pub(crate) fn sin_cos4_plain_with<const AVX: bool>(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    #[cfg(target_arch = "x86_64")]
    if AVX {
        // SAFETY: AVX = true is instantiated only inside `#[target_feature(enable =
        // "avx2,fma")]` functions, which are called after `has_avx2_fma()`.
        return unsafe { sin_cos4_avx2::<false>(x) };
    }
    let mut s = [0.0; 4];
    let mut c = [0.0; 4];
    for i in 0..4 {
        (s[i], c[i]) = sin_cos(x[i]);
    }
    (s, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sin_cos4_avx2_plain(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    sin_cos4_avx2::<false>(x)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn sin_cos3_avx2_fma(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    sin_cos3_lanes::<true>(a)
}

/// [`sin_cos_lane_with::<true>`] on four lanes in one 256-bit register: the same
/// operations in the same order, so the same bits, without relying on the vectorizer.
///
/// # Safety
/// Call only from functions compiled with `#[target_feature(enable = "avx2,fma")]` (it is
/// inlined there, with its intrinsics), after checking [`has_avx2_fma`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sin_cos4_avx2_fma(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    sin_cos4_avx2::<true>(x)
}

/// [`sin_cos_lane_with::<FMA>`] on four lanes in one 256-bit register. `FMA = true`:
/// fused multiply-adds; `FMA = false`: a multiply then an add, rounded separately, which
/// is exactly what the baseline scalar lane ([`sin_cos_lane`]) does, so its bits.
///
/// # Safety
/// Call only from functions compiled with `#[target_feature(enable = "avx2,fma")]` (it is
/// inlined there, with its intrinsics), after checking [`has_avx2_fma`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sin_cos4_avx2<const FMA: bool>(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    use std::arch::x86_64::*;
    // a·b + c and c − a·b, fused or not (a macro: a closure would be a function without
    // the target features)
    macro_rules! madd {
        ($a:expr, $b:expr, $c:expr) => {
            if FMA {
                _mm256_fmadd_pd($a, $b, $c)
            } else {
                _mm256_add_pd(_mm256_mul_pd($a, $b), $c)
            }
        };
    }
    macro_rules! nmadd {
        ($a:expr, $b:expr, $c:expr) => {
            if FMA {
                _mm256_fnmadd_pd($a, $b, $c)
            } else {
                // (−a)·b + c = c − a·b exactly: negation is exact
                _mm256_sub_pd($c, _mm256_mul_pd($a, $b))
            }
        };
    }
    let v = _mm256_loadu_pd(x.as_ptr());
    let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
    // any lane beyond the fast path, or NaN (unordered compares true): std for all four
    if _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLE_UQ>(abs, _mm256_set1_pd(FAST_PATH_BOUND))) != 0 {
        let mut s = [0.0; 4];
        let mut c = [0.0; 4];
        for i in 0..4 {
            (s[i], c[i]) = sin_cos(x[i]);
        }
        return (s, c);
    }
    // 1. k = round(x·2/π), quadrant in the low bits; Cody–Waite r = x − k·(P1 + P2 + P3)
    let t = madd!(v, _mm256_set1_pd(FRAC_2_PI), _mm256_set1_pd(ROUND_MAGIC));
    let quadrant = _mm256_castpd_si256(t);
    let k = _mm256_sub_pd(t, _mm256_set1_pd(ROUND_MAGIC));
    let r = nmadd!(k, _mm256_set1_pd(PIO2_1), v);
    let r = nmadd!(k, _mm256_set1_pd(PIO2_2), r);
    let r = nmadd!(k, _mm256_set1_pd(PIO2_3), r);
    // 2. Estrin
    let z = _mm256_mul_pd(r, r);
    let z2 = _mm256_mul_pd(z, z);
    let z4 = _mm256_mul_pd(z2, z2);
    let ps = {
        let hi = madd!(_mm256_set1_pd(S[0]), z, _mm256_set1_pd(S[1]));
        let mid = madd!(_mm256_set1_pd(S[2]), z, _mm256_set1_pd(S[3]));
        let lo = madd!(_mm256_set1_pd(S[4]), z, _mm256_set1_pd(S[5]));
        madd!(hi, z4, madd!(mid, z2, lo))
    };
    let pc = {
        let hi = madd!(_mm256_set1_pd(C[0]), z, _mm256_set1_pd(C[1]));
        let mid = madd!(_mm256_set1_pd(C[2]), z, _mm256_set1_pd(C[3]));
        let lo = madd!(_mm256_set1_pd(C[4]), z, _mm256_set1_pd(C[5]));
        madd!(hi, z4, madd!(mid, z2, lo))
    };
    let sin_r = madd!(_mm256_mul_pd(r, z), ps, r);
    let cos_r = madd!(z2, pc, nmadd!(_mm256_set1_pd(0.5), z, _mm256_set1_pd(1.0)));
    // 3. quadrant: swap for odd k, then the signs
    let one = _mm256_set1_epi64x(1);
    let two = _mm256_set1_epi64x(2);
    let swap = _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(quadrant, one), one));
    let sv = _mm256_blendv_pd(sin_r, cos_r, swap);
    let cv = _mm256_blendv_pd(cos_r, sin_r, swap);
    let sin_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(quadrant, two));
    let cos_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(quadrant, one), two));
    let sv = _mm256_xor_pd(sv, _mm256_castsi256_pd(sin_sign));
    let cv = _mm256_xor_pd(cv, _mm256_castsi256_pd(cos_sign));
    let mut s = [0.0; 4];
    let mut c = [0.0; 4];
    _mm256_storeu_pd(s.as_mut_ptr(), sv);
    _mm256_storeu_pd(c.as_mut_ptr(), cv);
    (s, c)
}

/// [`sin_cos_lane_with::<true>`] on eight lanes in one 512-bit register (AVX-512F): the
/// same operations in the same order as the 256-bit path, so the same bits; registers in,
/// registers out.
///
/// # Safety
/// Call only from functions compiled with `#[target_feature(enable = "avx512f,avx2,fma")]`
/// (it is inlined there, with its intrinsics), after checking [`has_avx512f`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) unsafe fn sin_cos8_avx512_reg(
    v: std::arch::x86_64::__m512d,
) -> (std::arch::x86_64::__m512d, std::arch::x86_64::__m512d) {
    use std::arch::x86_64::*;
    // any lane beyond the fast path, or NaN (unordered compares true): std for all eight
    if _mm512_cmp_pd_mask::<_CMP_NLE_UQ>(_mm512_abs_pd(v), _mm512_set1_pd(FAST_PATH_BOUND)) != 0 {
        let mut x = [0.0; 8];
        _mm512_storeu_pd(x.as_mut_ptr(), v);
        let mut s = [0.0; 8];
        let mut c = [0.0; 8];
        for i in 0..8 {
            (s[i], c[i]) = sin_cos(x[i]);
        }
        return (_mm512_loadu_pd(s.as_ptr()), _mm512_loadu_pd(c.as_ptr()));
    }
    // 1. k = round(x·2/π), quadrant in the low bits; Cody–Waite r = x − k·(P1 + P2 + P3)
    let t = _mm512_fmadd_pd(v, _mm512_set1_pd(FRAC_2_PI), _mm512_set1_pd(ROUND_MAGIC));
    let quadrant = _mm512_castpd_si512(t);
    let k = _mm512_sub_pd(t, _mm512_set1_pd(ROUND_MAGIC));
    let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(PIO2_1), v);
    let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(PIO2_2), r);
    let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(PIO2_3), r);
    // 2. Estrin (written out twice: a closure would be a function without the features)
    let z = _mm512_mul_pd(r, r);
    let z2 = _mm512_mul_pd(z, z);
    let z4 = _mm512_mul_pd(z2, z2);
    let ps = {
        let hi = _mm512_fmadd_pd(_mm512_set1_pd(S[0]), z, _mm512_set1_pd(S[1]));
        let mid = _mm512_fmadd_pd(_mm512_set1_pd(S[2]), z, _mm512_set1_pd(S[3]));
        let lo = _mm512_fmadd_pd(_mm512_set1_pd(S[4]), z, _mm512_set1_pd(S[5]));
        _mm512_fmadd_pd(hi, z4, _mm512_fmadd_pd(mid, z2, lo))
    };
    let pc = {
        let hi = _mm512_fmadd_pd(_mm512_set1_pd(C[0]), z, _mm512_set1_pd(C[1]));
        let mid = _mm512_fmadd_pd(_mm512_set1_pd(C[2]), z, _mm512_set1_pd(C[3]));
        let lo = _mm512_fmadd_pd(_mm512_set1_pd(C[4]), z, _mm512_set1_pd(C[5]));
        _mm512_fmadd_pd(hi, z4, _mm512_fmadd_pd(mid, z2, lo))
    };
    let sin_r = _mm512_fmadd_pd(_mm512_mul_pd(r, z), ps, r);
    let cos_r = _mm512_fmadd_pd(z2, pc, _mm512_fnmadd_pd(_mm512_set1_pd(0.5), z, _mm512_set1_pd(1.0)));
    // 3. quadrant: swap for odd k, then the signs
    let one = _mm512_set1_epi64(1);
    let two = _mm512_set1_epi64(2);
    let odd = _mm512_cmpeq_epi64_mask(_mm512_and_si512(quadrant, one), one);
    let sv = _mm512_mask_blend_pd(odd, sin_r, cos_r);
    let cv = _mm512_mask_blend_pd(odd, cos_r, sin_r);
    let sin_sign = _mm512_slli_epi64::<62>(_mm512_and_si512(quadrant, two));
    let cos_sign = _mm512_slli_epi64::<62>(_mm512_and_si512(_mm512_add_epi64(quadrant, one), two));
    let sv = _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(sv), sin_sign));
    let cv = _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(cv), cos_sign));
    (sv, cv)
}

/// Does this x86-64 processor have AVX-512F (and AVX2, FMA)? (std caches the answer.)
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn has_avx512f() -> bool {
    has_avx2_fma() && std::arch::is_x86_feature_detected!("avx512f")
}

/// Does this x86-64 processor have AVX2 and FMA? (std caches the answer.)
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

// fdlibm's minimax coefficients for atan(t) = t − t·(s1 + s2) on |t| < 7/16
// (s_atan.c, Sun Microsystems 1993; public constants, < 1 ulp there).
#[allow(clippy::excessive_precision)] // fdlibm's digits, kept as published
const AT: [f64; 11] = [
    3.333_333_333_333_293_2e-1,
    -1.999_999_999_987_648_3e-1,
    1.428_571_427_250_346_6e-1,
    -1.111_111_040_546_235_6e-1,
    9.090_887_133_436_507e-2,
    -7.691_876_205_044_83e-2,
    6.661_073_137_387_531e-2,
    -5.833_570_133_790_573_5e-2,
    4.976_877_994_615_932_4e-2,
    -3.653_157_274_421_691_6e-2,
    1.628_582_011_536_578_2e-2,
];
/// tan(π/8): above it the argument is reduced about 1, so |t| ≤ tan(π/8) < 7/16.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;
/// π/4, π/2 and π split into a double and its rounding remainder.
const PI_4_HI: f64 = std::f64::consts::FRAC_PI_4;
const PI_4_LO: f64 = 3.061_616_997_868_383e-17;
const PI_2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
const PI_HI: f64 = std::f64::consts::PI;
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// Four-quadrant arctangent of `y / x` in rad, in `[−π, π]`, for finite inputs: a
/// branch-light evaluation for the closed-form inverse kinematics, within a few ulp of
/// `f64::atan2` (tests: `tests/ik.rs`, `fast_atan2_matches_std`).
///
/// One division: the ratio min(|x|, |y|) / max(|x|, |y|) ∈ [0, 1] is reduced about 1
/// (atan r = π/4 + atan((r − 1)/(r + 1))) when r > tan(π/8), then fdlibm's polynomial
/// gives atan on |t| ≤ tan(π/8); octant and quadrant are restored with π/2 and π in two
/// parts. `atan2(±0, ±0)` is ±0 (std gives ±π for x = −0); infinite or NaN inputs are
/// outside the contract.
///
/// ```
/// use hexabot::kernels::trig::atan2;
/// for (y, x) in [(1.0, 2.0), (-3.0, -0.5), (0.0, -1.0), (2.0, 0.0)] {
///     let (fast, std) = (atan2(y, x), f64::atan2(y, x));
///     assert!((fast - std).abs() <= 4.0 * f64::EPSILON * std.abs().max(1e-300));
/// }
/// ```
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    let ay = y.abs();
    let swap = ay > ax;
    let (mn, mx) = if swap { (ax, ay) } else { (ay, ax) };
    let reduce = mn > TAN_PI_8 * mx;
    let num = if reduce { mn - mx } else { mn };
    let den = if reduce { mn + mx } else { mx };
    // den = 0 only for x = y = 0: atan2(0, 0) = 0
    let t = if den > 0.0 { num / den } else { 0.0 };
    let z = t * t;
    let w = z * z;
    // odd and even halves of the polynomial evaluated side by side (fdlibm)
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let tail = t * (s1 + s2);
    let mut r = if reduce {
        PI_4_HI - ((tail - PI_4_LO) - t) // π/4 + atan(t), t ≤ 0
    } else {
        t - tail
    };
    if swap {
        r = (PI_2_HI - r) + PI_2_LO; // atan(1/r) = π/2 − atan r
    }
    if x < 0.0 {
        r = (PI_HI - r) + PI_LO; // second and third quadrants
    }
    r.copysign(y)
}

/// [`atan2`] of `N` independent pairs, written as one loop over lanes so the compiler
/// can evaluate several at once with SIMD (the closed-form IK needs seven per target).
///
/// ```
/// let a = hexabot::kernels::trig::atan2_lanes([1.0, -1.0], [1.0, -1.0]);
/// assert!((a[0] - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
/// assert!((a[1] + 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-15);
/// ```
#[inline(always)]
pub fn atan2_lanes<const N: usize>(y: [f64; N], x: [f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = atan2(y[i], x[i]);
    }
    out
}

/// a·b + c, fused (one rounding) when `FMA`, i.e. only in code compiled with the `fma`
/// target feature (elsewhere `mul_add` would be a libm call); `FMA = false`: a·b + c
/// rounded twice, as written.
#[inline(always)]
pub(crate) fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-written 256-bit path against the per-lane code with fused multiply-adds:
    /// the same operations in the same order must give the same bits.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_equal_scalar_fma_lanes() {
        #[target_feature(enable = "avx2,fma")]
        unsafe fn both(x: [f64; 4]) -> [([f64; 4], [f64; 4]); 2] {
            let mut s = [0.0; 4];
            let mut c = [0.0; 4];
            for i in 0..4 {
                (s[i], c[i]) = sin_cos_lane_with::<true>(x[i]);
            }
            [(s, c), sin_cos4_avx2_fma(x)]
        }
        if !has_avx2_fma() {
            return; // nothing to compare on this processor
        }
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for n in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let scale = [4.0, 100.0, 2.0 * FAST_PATH_BOUND][n % 3];
            let x = [u * scale, -u * scale * 0.7, u * 1e-3, u * scale * 0.3];
            // SAFETY: AVX2 and FMA are present (checked above).
            let [lanes, simd] = unsafe { both(x) };
            assert_eq!(lanes, simd, "x = {x:?}");
        }
    }

    /// The 256-bit path without fused multiply-adds against the scalar baseline lane:
    /// the same operations rounded separately must give the same bits.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn plain_avx2_lanes_equal_scalar_lanes() {
        if !has_avx2_fma() {
            return; // nothing to compare on this processor
        }
        let mut state = 0x6a09_e667_f3bc_c908u64;
        for n in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let scale = [4.0, 100.0, 2.0 * FAST_PATH_BOUND][n % 3];
            let x = [u * scale, -u * scale * 0.7, u * 1e-3, u * scale * 0.3];
            let (s, c) = sin_cos4(x);
            for i in 0..4 {
                assert_eq!(
                    (s[i].to_bits(), c[i].to_bits()),
                    {
                        let (a, b) = sin_cos(x[i]);
                        (a.to_bits(), b.to_bits())
                    },
                    "x = {:e}",
                    x[i]
                );
            }
        }
    }

    /// The 512-bit path against the 256-bit one (itself equal to the scalar FMA lanes).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_lanes_equal_avx2_lanes() {
        #[target_feature(enable = "avx512f,avx2,fma")]
        unsafe fn both(x: [f64; 8]) -> [([f64; 8], [f64; 8]); 2] {
            let (s0, c0) = sin_cos4_avx2_fma([x[0], x[1], x[2], x[3]]);
            let (s1, c1) = sin_cos4_avx2_fma([x[4], x[5], x[6], x[7]]);
            let cat = |a: [f64; 4], b: [f64; 4]| [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]];
            let (sv, cv) = sin_cos8_avx512_reg(std::arch::x86_64::_mm512_loadu_pd(x.as_ptr()));
            let (mut s, mut c) = ([0.0; 8], [0.0; 8]);
            std::arch::x86_64::_mm512_storeu_pd(s.as_mut_ptr(), sv);
            std::arch::x86_64::_mm512_storeu_pd(c.as_mut_ptr(), cv);
            [(cat(s0, s1), cat(c0, c1)), (s, c)]
        }
        if !has_avx512f() {
            return; // nothing to compare on this processor
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for n in 0..50_000 {
            let mut x = [0.0; 8];
            for (l, v) in x.iter_mut().enumerate() {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                *v = u * [4.0, 100.0, 2.0 * FAST_PATH_BOUND, 1e-3][(n + l) % 4];
            }
            // SAFETY: AVX-512F, AVX2 and FMA are present (checked above).
            let [lanes, simd] = unsafe { both(x) };
            assert_eq!(lanes, simd, "x = {x:?}");
        }
    }
}
