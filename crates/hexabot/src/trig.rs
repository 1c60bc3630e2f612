//! Sines and cosines of several angles at once, for the closed-form hot paths.
//!
//! [`sin_cos3`] evaluates the three joint angles of a leg together. It is the single
//! place where the kinematic closed forms get their trigonometry, so that a faster
//! evaluation (branch-free, several lanes at once) changes every caller together.
//!
//! [`sin_cos`] computes both functions of one angle with one shared argument reduction
//! (the standard library computes `sin` and `cos` separately): x = n·π/2 + r with
//! |r| ≤ π/4, by Cody–Waite reduction with π/2 split into three 33-bit parts (exact
//! products for |n| < 2^20), then fdlibm's minimax polynomials on [−π/4, π/4]
//! (`k_sin.c`, `k_cos.c`: S1..S6, C1..C6) and the quadrant n mod 4. Within
//! [`FAST_RANGE`] it agrees with the standard library to about one unit in the last
//! place (tests: `tests/trig.rs`); outside it, and for NaN or infinities, it calls the
//! standard library.

/// |x| up to which [`sin_cos`] uses its own reduction, rad (n = round(2x/π) < 2^19).
pub const FAST_RANGE: f64 = 8.0e5;

// π/2 = PIO2_1 + PIO2_2 + PIO2_3 + 8.5e-32, each part with 33 significant bits (fdlibm);
// the constants are given by their bits, as in fdlibm's sources.
const PIO2_1: f64 = f64::from_bits(0x3FF921FB_54400000); // 1.57079632673412561417e+00
const PIO2_2: f64 = f64::from_bits(0x3DD0B461_1A600000); // 6.07710050630396597660e-11
const PIO2_3: f64 = f64::from_bits(0x3BA3198A_2E000000); // 2.02226624871116645580e-21

// sin r = r + r³ (S1 + r² (S2 + … + r² S6)), |r| ≤ π/4 (fdlibm k_sin.c).
const S1: f64 = f64::from_bits(0xBFC55555_55555549); // -1.66666666666666324348e-01
const S2: f64 = f64::from_bits(0x3F811111_1110F8A6); // 8.33333333332248946124e-03
const S3: f64 = f64::from_bits(0xBF2A01A0_19C161D5); // -1.98412698298579493134e-04
const S4: f64 = f64::from_bits(0x3EC71DE3_57B1FE7D); // 2.75573137070700676789e-06
const S5: f64 = f64::from_bits(0xBE5AE5E6_8A2B9CEB); // -2.50507602534068634195e-08
const S6: f64 = f64::from_bits(0x3DE5D93A_5ACFD57C); // 1.58969099521155010221e-10
                                                     // cos r = 1 − r²/2 + r⁴ (C1 + r² (C2 + … + r² C6)), |r| ≤ π/4 (fdlibm k_cos.c).
const C1: f64 = f64::from_bits(0x3FA55555_5555554C); // 4.16666666666666019037e-02
const C2: f64 = f64::from_bits(0xBF56C16C_16C15177); // -1.38888888888741095749e-03
const C3: f64 = f64::from_bits(0x3EFA01A0_19CB1590); // 2.48015872894767294178e-05
const C4: f64 = f64::from_bits(0xBE927E4F_809C52AD); // -2.75573143513906633035e-07
const C5: f64 = f64::from_bits(0x3E21EE9E_BDB4B1C4); // 2.08757232129817482790e-09
const C6: f64 = f64::from_bits(0xBDA8FAE9_BE8838D4); // -1.13596475577881948265e-11

/// `(sin x, cos x)` for x in rad, with one argument reduction (module docs).
///
/// ```
/// let (s, c) = hexabot::trig::sin_cos(1.0);
/// assert!((s - 1f64.sin()).abs() < 2e-16 && (c - 1f64.cos()).abs() < 2e-16);
/// ```
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos_lanes([x]);
    (s[0], c[0])
}

/// [`sin_cos`] on N lanes at once, branch-free inside [`FAST_RANGE`] so the compiler can
/// vectorize the lanes (several joint angles share one pass).
#[inline(always)]
fn sin_cos_lanes<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    if x.iter().any(|v| v.abs() > FAST_RANGE || v.is_nan()) {
        return (x.map(f64::sin), x.map(f64::cos));
    }
    // Round to the nearest integer without a libm call: adding 1.5·2^52 leaves no
    // fractional bits (exact for |2x/π| < 2^51, here < 2^19), ties to even.
    const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5·2^52
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for i in 0..N {
        let biased = x[i] * std::f64::consts::FRAC_2_PI + ROUNDER;
        let n = biased - ROUNDER;
        // The low bits of the biased value's mantissa are n mod 2^k (two's complement).
        let quadrant = biased.to_bits();
        // n·PIO2_k is exact (|n| < 2^20, 33-bit parts), and x − n·PIO2_1 cancels exactly.
        let r = ((x[i] - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
        let z = r * r;
        let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
        let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
        // Quadrant n mod 4: swap sin and cos on odd n; negate sin for n ≡ 2, 3 and cos
        // for n ≡ 1, 2 (sign bits set from the quadrant's bits, no branches).
        let odd = quadrant & 1 == 1;
        let (a, b) = if odd { (c, s) } else { (s, c) };
        let sin_sign = (quadrant & 2) << 62;
        let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
        sin[i] = f64::from_bits(a.to_bits() ^ sin_sign);
        cos[i] = f64::from_bits(b.to_bits() ^ cos_sign);
    }
    (sin, cos)
}

/// `(sin a_i, cos a_i)` for three angles in rad.
///
/// ```
/// let (s, c) = hexabot::trig::sin_cos3([0.0, std::f64::consts::FRAC_PI_2, 1.0]);
/// assert_eq!(s[0], 0.0);
/// assert!((c[1]).abs() < 1e-16);
/// assert!((s[2] - 1f64.sin()).abs() < 2e-16);
/// ```
#[inline]
pub fn sin_cos3(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    sin_cos_lanes(a)
}
