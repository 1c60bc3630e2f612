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
//! for a non-finite x, the lane falls back to [`math::sin_cos`] (libm; one well-predicted
//! branch per call, never taken for joint angles). Accuracy, tested against `f64::sin_cos` over
//! random angles in `tests/trig.rs`: at most [`MAX_ULP_ERROR`] ulp from std, provided the angle is not
//! within 1e-14 rad of a multiple of π/2 at |k| ≈ 2²⁰ (the reduction's absolute error is
//! below 1e-30 rad·|k|/10⁶, so near a zero of sin or cos the error is absolute, not
//! relative; at the knee's own singular values 0 and π it is exact to the ulp).
//!
//! The lanes are plain Rust over arrays ([`sin_cos_lanes`]) on the baseline path; on the
//! wide paths (`dispatch.rs`) groups of four run in one 256-bit register, written with
//! AVX2 intrinsics in the scalar lane's order (the compiler's own vectorization splits
//! them unevenly), the same code on the AVX-512 path: the bodies that take four lanes at
//! a time are serial, and run at most AVX2 (`dispatch_serial!`); the batch, which fills
//! eight lanes, vectorizes [`sin_cos_lane`] itself. Every multiply and add is rounded on
//! its own (no fused multiply-add), so every lane of every width, on every path, gives the
//! bits of [`sin_cos`] of that angle.

// the constants keep the digits as published by fdlibm and cephes; rustc rounds them
#![allow(clippy::excessive_precision)]

use super::dispatch::dispatch_serial;
#[cfg(target_arch = "x86_64")]
use super::dispatch::{path, Path};
use crate::math;
use core::f64::consts::FRAC_2_PI;

/// Largest |x| (rad) served by the polynomial path; larger angles use [`math::sin_cos`].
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

/// `(sin x, cos x)` for one angle in rad: the fast path, or [`math::sin_cos`] (libm)
/// beyond [`FAST_PATH_BOUND`] and for non-finite x.
///
/// ```
/// let (s, c) = hexabot::kernels::trig::sin_cos(1.0e7); // beyond the fast path: libm
/// assert_eq!((s, c), hexabot::math::sin_cos(1.0e7));
/// ```
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FAST_PATH_BOUND {
        sin_cos_lane(x)
    } else {
        sin_cos_beyond(x)
    }
}

/// [`math::sin_cos`] out of line and cold: the fallback beyond the fast path, which joint
/// angles never take. Inlined, libm's reduction crowds the hot callers' registers (the
/// closed forms' single calls ran 1.5× as long).
#[cold]
#[inline(never)]
fn sin_cos_beyond(x: f64) -> (f64, f64) {
    math::sin_cos(x)
}

/// `(sin x_i, cos x_i)` for `N` angles in rad side by side, with exactly the bits of `N`
/// [`sin_cos`] calls: the fast path in every lane, then, when any angle is beyond
/// [`FAST_PATH_BOUND`] or not finite, [`sin_cos`] lane by lane (one branch per group).
/// Vectorized for the instruction set of the code it is inlined into.
///
/// ```
/// let x = [0.3, -2.0, 1.0e7, 5.5, 1.0, f64::NAN, -0.0, 3.0];
/// let (s, c) = hexabot::kernels::trig::sin_cos_lanes(x);
/// for i in 0..8 {
///     let (ss, cc) = hexabot::kernels::trig::sin_cos(x[i]);
///     assert_eq!((s[i].to_bits(), c[i].to_bits()), (ss.to_bits(), cc.to_bits()));
/// }
/// ```
#[inline(always)]
pub fn sin_cos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    #[cfg(target_arch = "x86_64")]
    if N.is_multiple_of(4) && path() != Path::Baseline {
        for k in (0..N).step_by(4) {
            // SAFETY: a wide path is in use only on a processor with AVX2 (`dispatch.rs`).
            let (s4, c4) = unsafe { sin_cos4_avx2([x[k], x[k + 1], x[k + 2], x[k + 3]]) };
            s[k..k + 4].copy_from_slice(&s4);
            c[k..k + 4].copy_from_slice(&c4);
        }
        return (s, c);
    }
    for i in 0..N {
        (s[i], c[i]) = sin_cos_lane(x[i]);
    }
    // NaN fails the comparison too, so non-finite angles also take libm's path; `&`, not
    // `&&`: no branch per lane
    if !x.iter().fold(true, |ok, v| ok & (v.abs() <= FAST_PATH_BOUND)) {
        for i in 0..N {
            (s[i], c[i]) = sin_cos(x[i]);
        }
    }
    (s, c)
}

/// `(sin a_i, cos a_i)` for three angles in rad, evaluated together ([`sin_cos_lanes`]
/// with a fourth, dummy lane so that one 256-bit register holds them, through the
/// crate's dispatch): the bits of three [`sin_cos`] calls, within [`MAX_ULP_ERROR`] ulp of
/// `f64::sin_cos`.
///
/// ```
/// let (s, c) = hexabot::kernels::trig::sin_cos3([0.0, std::f64::consts::FRAC_PI_2, 1.0]);
/// assert_eq!(s[0], 0.0);
/// assert!((c[1]).abs() < 1e-16);
/// assert!((s[2] - 1f64.sin()).abs() < 1e-16);
/// ```
#[inline]
pub fn sin_cos3(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let (s, c) = dispatch_serial!(sin_cos_lanes([a[0], a[1], a[2], 0.0]));
    ([s[0], s[1], s[2]], [c[0], c[1], c[2]])
}

/// `(sin x_i, cos x_i)` for four angles in rad with exactly the bits of four [`sin_cos`]
/// calls ([`sin_cos_lanes`], through the crate's dispatch).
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
    dispatch_serial!(sin_cos_lanes(x))
}

/// Largest |δ| (rad) served by [`sin_cos4_near`]: 1/16. On |δ| ≤ 1/16 (δ² ≤ 2⁻⁸)
/// the Taylor series of sin δ and cos δ − 1, cut after the δ⁹ and δ⁸ terms, leave out at
/// most |δ|¹¹/11! ≤ 2.3·10⁻²⁰·|δ| and δ¹⁰/10! ≤ 2.5·10⁻¹⁹ — far below an ulp of the
/// results, so no range reduction and no minimax fit are needed; the error is the
/// rounding of a few multiply-adds (tested: `near_matches_std_sin_cos_of_the_sum`).
pub(crate) const NEAR_BOUND: f64 = 0.0625;

/// sin δ = δ + δ·z·(NS₀ + NS₁z + NS₂z² + NS₃z³), z = δ² (Taylor: −1/3!, 1/5!, −1/7!, 1/9!).
const NEAR_S: [f64; 4] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0];
/// cos δ − 1 = z·(NC₀ + NC₁z + NC₂z² + NC₃z³) (Taylor: −1/2!, 1/4!, −1/6!, 1/8!).
const NEAR_C: [f64; 4] = [-0.5, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0];

/// (sin(a + δ), cos(a + δ)) of one lane from (sin a, cos a) and a small δ (|δ| ≤
/// [`NEAR_BOUND`], not checked here) by the angle-addition formulas
/// sin(a + δ) = sin a + (cos a·sin δ + sin a·(cos δ − 1)) and
/// cos(a + δ) = cos a + (cos a·(cos δ − 1) − sin a·sin δ), with sin δ and cos δ − 1 from
/// short polynomials in δ² (Estrin: a chain of two multiply-adds), no range reduction.
#[inline(always)]
pub(crate) fn sin_cos_near_lane(sa: f64, ca: f64, d: f64) -> (f64, f64) {
    let z = d * d;
    let z2 = z * z;
    let ps = madd(madd(NEAR_S[3], z, NEAR_S[2]), z2, madd(NEAR_S[1], z, NEAR_S[0]));
    let pc = madd(madd(NEAR_C[3], z, NEAR_C[2]), z2, madd(NEAR_C[1], z, NEAR_C[0]));
    let sd = madd(d * z, ps, d);
    let cm = z * pc; // cos δ − 1
    let s = madd(sa, cm, madd(ca, sd, sa));
    let c = madd(-sa, sd, madd(ca, cm, ca));
    (s, c)
}

/// (sin(a_i + δ_i), cos(a_i + δ_i)) of four lanes from (sin a_i, cos a_i) and small δ_i
/// ([`sin_cos_near_lane`]): `None` when any |δ_i| > [`NEAR_BOUND`] or is NaN (the
/// caller then evaluates the angles in full, [`sin_cos_lanes`]). For RK4's stages, whose
/// angles are the step's start plus k·τ (`LegGeometry::kinematics_near`).
#[inline(always)]
pub(crate) fn sin_cos4_near(s: [f64; 4], c: [f64; 4], d: [f64; 4]) -> Option<([f64; 4], [f64; 4])> {
    #[cfg(target_arch = "x86_64")]
    if path() != Path::Baseline {
        // SAFETY: a wide path is in use only on a processor with AVX2 (`dispatch.rs`).
        return unsafe { sin_cos4_near_avx2(s, c, d) };
    }
    // NaN fails the comparison too
    if !d.iter().fold(true, |ok, v| ok & (v.abs() <= NEAR_BOUND)) {
        return None;
    }
    let mut so = [0.0; 4];
    let mut co = [0.0; 4];
    for i in 0..4 {
        (so[i], co[i]) = sin_cos_near_lane(s[i], c[i], d[i]);
    }
    Some((so, co))
}

/// Four lanes of [`sin_cos_lane`] in one 256-bit register, written with intrinsics: a
/// multiply then an add, each rounded (no fused multiply-add), in the order of the scalar
/// lane, so exactly its bits; any lane beyond [`FAST_PATH_BOUND`] or NaN: [`sin_cos`] for
/// all four. The compiler's own vectorization of [`sin_cos_lanes`] splits the lanes
/// unevenly; this keeps them in one register.
///
/// # Safety
/// The processor must support AVX2. Inlined into code compiled with it (a wide
/// [`dispatch!`] body) the intrinsics are inlined too; elsewhere each is a call.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sin_cos4_avx2(x: [f64; 4]) -> ([f64; 4], [f64; 4]) {
    use core::arch::x86_64::*;
    // a·b + c and c − a·b, each product and sum rounded ((−a)·b + c = c − a·b exactly:
    // negation is exact); macros, not closures: a closure would be a function without the
    // target features
    macro_rules! madd {
        ($a:expr, $b:expr, $c:expr) => {
            _mm256_add_pd(_mm256_mul_pd($a, $b), $c)
        };
    }
    macro_rules! nmadd {
        ($a:expr, $b:expr, $c:expr) => {
            _mm256_sub_pd($c, _mm256_mul_pd($a, $b))
        };
    }
    // built from registers: the angles usually arrive as four scalar stores, which one
    // vector load cannot forward (a stall that cost the closed forms' single calls half
    // their time)
    let v = _mm256_set_pd(x[3], x[2], x[1], x[0]);
    let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
    // any lane beyond the fast path, or NaN (unordered compares true): libm for all four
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

/// [`sin_cos4_near`]'s lanes in one 256-bit register (intrinsics, no fused multiply-add,
/// the scalar lane's order: its bits), with the bound check.
///
/// # Safety
/// As [`sin_cos4_avx2`].
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sin_cos4_near_avx2(s: [f64; 4], c: [f64; 4], d: [f64; 4]) -> Option<([f64; 4], [f64; 4])> {
    use core::arch::x86_64::*;
    macro_rules! madd {
        ($a:expr, $b:expr, $c:expr) => {
            _mm256_add_pd(_mm256_mul_pd($a, $b), $c)
        };
    }
    let dv = _mm256_loadu_pd(d.as_ptr());
    let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), dv);
    // any lane beyond the bound, or NaN (unordered compares true)
    if _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLE_UQ>(abs, _mm256_set1_pd(NEAR_BOUND))) != 0 {
        return None;
    }
    let sa = _mm256_loadu_pd(s.as_ptr());
    let ca = _mm256_loadu_pd(c.as_ptr());
    let z = _mm256_mul_pd(dv, dv);
    let z2 = _mm256_mul_pd(z, z);
    let ps = madd!(
        madd!(_mm256_set1_pd(NEAR_S[3]), z, _mm256_set1_pd(NEAR_S[2])),
        z2,
        madd!(_mm256_set1_pd(NEAR_S[1]), z, _mm256_set1_pd(NEAR_S[0]))
    );
    let pc = madd!(
        madd!(_mm256_set1_pd(NEAR_C[3]), z, _mm256_set1_pd(NEAR_C[2])),
        z2,
        madd!(_mm256_set1_pd(NEAR_C[1]), z, _mm256_set1_pd(NEAR_C[0]))
    );
    let sd = madd!(_mm256_mul_pd(dv, z), ps, dv);
    let cm = _mm256_mul_pd(z, pc);
    let sv = madd!(sa, cm, madd!(ca, sd, sa));
    // (−sa)·sd + x = x − sa·sd exactly
    let cv = _mm256_sub_pd(madd!(ca, cm, ca), _mm256_mul_pd(sa, sd));
    let mut so = [0.0; 4];
    let mut co = [0.0; 4];
    _mm256_storeu_pd(so.as_mut_ptr(), sv);
    _mm256_storeu_pd(co.as_mut_ptr(), cv);
    Some((so, co))
}

/// a·b + c, rounded twice as written: never fused, so the same bits on every code path
/// (`dispatch.rs`). A name for the pattern the closed forms are written in.
#[inline(always)]
pub(crate) fn madd(a: f64, b: f64, c: f64) -> f64 {
    a * b + c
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
const PI_4_HI: f64 = core::f64::consts::FRAC_PI_4;
const PI_4_LO: f64 = 3.061_616_997_868_383e-17;
const PI_2_HI: f64 = core::f64::consts::FRAC_PI_2;
const PI_2_LO: f64 = 6.123_233_995_736_766e-17;
const PI_HI: f64 = core::f64::consts::PI;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Eight and four lanes against eight and four scalar calls: the same operations on
    /// each lane must give the same bits, in and beyond the fast path.
    #[test]
    fn lanes_equal_scalar_calls() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for n in 0..50_000 {
            let mut x = [0.0; 8];
            for (l, v) in x.iter_mut().enumerate() {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                *v = u * [4.0, 100.0, 2.0 * FAST_PATH_BOUND, 1e-3][(n + l) % 4];
            }
            let bits = |v: f64| v.to_bits();
            let (s8, c8) = sin_cos_lanes(x);
            let (s4, c4) = sin_cos4([x[0], x[1], x[2], x[3]]);
            for i in 0..8 {
                let (s, c) = sin_cos(x[i]);
                assert_eq!((bits(s8[i]), bits(c8[i])), (bits(s), bits(c)), "x = {:e}", x[i]);
                if i < 4 {
                    assert_eq!((bits(s4[i]), bits(c4[i])), (bits(s), bits(c)), "x = {:e}", x[i]);
                }
            }
        }
    }
}

#[cfg(test)]
mod near_tests {
    use super::*;
    use alloc::{vec, vec::Vec};
    use proptest::prelude::*;

    /// Largest absolute distance of the angle-addition path from the reference sine and
    /// cosine of a + δ. Absolute, not in ulp: near a zero of sin(a + δ) the formula sums
    /// sin a and cos a·sin δ of opposite signs, so its rounding (≈ ε·|sin a| each) is
    /// absolute. The budget: two multiply-adds rounded (≤ ε/2 each of a value ≤ 1), the
    /// std base values' own rounding (≤ ε/2, carried through), the reference's (≤ ε/2).
    const NEAR_ABS_TOL: f64 = 2.0 * f64::EPSILON;

    /// sin and cos of the exact sum a + δ: std at the rounded sum s = fl(a + δ), corrected
    /// to first order by the sum's rounding error e = (a + δ) − s (Knuth's two-sum, exact;
    /// |e| ≤ ulp(s)/2 ≈ 10⁻¹⁵, so the neglected e²/2 is ≈ 10⁻³⁰).
    fn reference(a: f64, d: f64) -> (f64, f64) {
        let s = a + d;
        let bb = s - a;
        let e = (a - (s - bb)) + (d - bb);
        let (ss, cs) = s.sin_cos();
        (ss + cs * e, cs - ss * e)
    }

    /// The four-lane path from std's sines and cosines of the base angles.
    fn both(a: [f64; 4], d: [f64; 4]) -> Vec<Option<([f64; 4], [f64; 4])>> {
        let mut s = [0.0; 4];
        let mut c = [0.0; 4];
        for i in 0..4 {
            (s[i], c[i]) = a[i].sin_cos();
        }
        vec![sin_cos4_near(s, c, d)]
    }

    fn check(a: [f64; 4], d: [f64; 4]) {
        for got in both(a, d) {
            let (s, c) = got.expect("within the bound");
            for i in 0..4 {
                let (rs, rc) = reference(a[i], d[i]);
                assert!(
                    (s[i] - rs).abs() <= NEAR_ABS_TOL,
                    "sin: a = {:e}, d = {:e}: {:e} vs {:e}",
                    a[i],
                    d[i],
                    s[i],
                    rs
                );
                assert!(
                    (c[i] - rc).abs() <= NEAR_ABS_TOL,
                    "cos: a = {:e}, d = {:e}: {:e} vs {:e}",
                    a[i],
                    d[i],
                    c[i],
                    rc
                );
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn near_matches_std_sin_cos_of_the_sum(
            a in prop::array::uniform4(-10.0f64..10.0),
            u in prop::array::uniform4(-1.0f64..=1.0),
        ) {
            check(a, u.map(|u| u * NEAR_BOUND));
        }
    }

    /// The bound's edges, zero, tiny δ, and base angles at zeros of sin and cos.
    #[test]
    fn near_at_the_bound_edges() {
        let b = NEAR_BOUND;
        let below = f64::from_bits(b.to_bits() - 1);
        let pi = core::f64::consts::PI;
        for a in [0.0, 1.0, -2.5, pi, core::f64::consts::FRAC_PI_2, -pi, 7.0] {
            for d in [b, -b, below, -below, 0.0, -0.0, 1e-300, -3e-9, b / 2.0] {
                check([a, -a, a + 0.5, 2.0 * a], [d, -d, d, d / 3.0]);
            }
        }
    }

    /// Beyond the bound, or NaN, in any lane: `None` (the caller's full path).
    #[test]
    fn near_declines_beyond_the_bound() {
        let above = f64::from_bits(NEAR_BOUND.to_bits() + 1);
        for bad in [above, -above, 3000.0, f64::NAN, f64::INFINITY] {
            for lane in 0..4 {
                let mut d = [0.01; 4];
                d[lane] = bad;
                for got in both([0.3, -1.0, 2.0, 1.0], d) {
                    assert!(got.is_none(), "d = {d:?}");
                }
            }
        }
    }
}
