//! Sines and cosines of several angles at once, for the closed-form hot paths.
//!
//! [`sin_cos3`] evaluates the three joint angles of a leg together. It is the single
//! place where the kinematic closed forms get their trigonometry, so that a faster
//! evaluation (branch-free, several lanes at once) changes every caller together.

/// `(sin a_i, cos a_i)` for three angles in rad.
///
/// ```
/// let (s, c) = hexabot::trig::sin_cos3([0.0, std::f64::consts::FRAC_PI_2, 1.0]);
/// assert_eq!(s[0], 0.0);
/// assert!((c[1]).abs() < 1e-16);
/// assert!((s[2] - 1f64.sin()).abs() < 1e-16);
/// ```
#[inline]
pub fn sin_cos3(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let (s0, c0) = a[0].sin_cos();
    let (s1, c1) = a[1].sin_cos();
    let (s2, c2) = a[2].sin_cos();
    ([s0, s1, s2], [c0, c1, c2])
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
/// use hexabot::trig::atan2;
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
