//! Sines, cosines and arctangents for the closed-form hot paths.
//!
//! [`sin_cos3`] evaluates the three joint angles of a leg together. It is the single
//! place where the kinematic closed forms get their trigonometry, so that a faster
//! evaluation (branch-free, several lanes at once) changes every caller together.
//! [`atan2`] and [`atan2_lanes`] are the inverse for the closed-form inverse kinematics.
//! Both are fdlibm's polynomials arranged without branches, tested against std.

/// `(sin a_i, cos a_i)` for three angles in rad.
///
/// For |a_i| < `FAST_RANGE` the three are evaluated together, branch-free (so the
/// compiler can use SIMD lanes): Cody–Waite reduction by π/2 in three parts and
/// fdlibm's sine and cosine kernels on [−π/4, π/4], within a couple of ulp of std
/// (tests: `tests/ik.rs`, `fast_sin_cos3_matches_std`). Larger or non-finite angles go
/// through `f64::sin_cos`.
///
/// ```
/// let (s, c) = hexabot::trig::sin_cos3([0.0, std::f64::consts::FRAC_PI_2, 1.0]);
/// assert_eq!(s[0], 0.0);
/// assert!((c[1]).abs() < 1e-16);
/// assert!((s[2] - 1f64.sin()).abs() < 1e-16);
/// ```
#[inline(always)]
pub fn sin_cos3(a: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    if a.iter().all(|v| v.abs() < FAST_RANGE) {
        let (s, c) = sin_cos_lanes([a[0], a[1], a[2], 0.0]);
        return ([s[0], s[1], s[2]], [c[0], c[1], c[2]]);
    }
    let (s0, c0) = a[0].sin_cos();
    let (s1, c1) = a[1].sin_cos();
    let (s2, c2) = a[2].sin_cos();
    ([s0, s1, s2], [c0, c1, c2])
}

/// Angles below this magnitude (rad) use the polynomial path of [`sin_cos3`]: n·P1 and
/// n·P2 stay exact (33-bit parts of π/2, |n| < 2^20) well beyond it.
pub const FAST_RANGE: f64 = 1.0e5;

// π/2 in three parts (fdlibm's pio2_1, pio2_2: 33 bits each; pio2_2t the rest).
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// 1.5·2^52: adding and subtracting it rounds to the nearest integer.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
// fdlibm's __kernel_sin and __kernel_cos coefficients on [−π/4, π/4].
#[allow(clippy::excessive_precision)] // fdlibm's digits, kept as published
const S: [f64; 6] = [
    -1.666_666_666_666_663_243_48e-1,
    8.333_333_333_322_489_461_24e-3,
    -1.984_126_982_985_794_931_34e-4,
    2.755_731_370_707_006_767_89e-6,
    -2.505_076_025_340_686_341_95e-8,
    1.589_690_995_211_550_102_21e-10,
];
#[allow(clippy::excessive_precision)]
const C: [f64; 6] = [
    4.166_666_666_666_660_190_37e-2,
    -1.388_888_888_887_410_957_49e-3,
    2.480_158_728_947_672_941_78e-5,
    -2.755_731_435_139_066_330_35e-7,
    2.087_572_321_298_174_827_90e-9,
    -1.135_964_755_778_819_482_65e-11,
];

/// Sines and cosines of `N` angles with |a| < [`FAST_RANGE`], one loop over lanes.
#[inline(always)]
fn sin_cos_lanes<const N: usize>(a: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut s_out = [0.0; N];
    let mut c_out = [0.0; N];
    for i in 0..N {
        let x = a[i];
        let n = (x * INV_PIO2 + ROUND_MAGIC) - ROUND_MAGIC; // nearest multiple of π/2
        let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3; // |r| ≤ π/4
        let quadrant = (n as i64) & 3;
        let z = r * r;
        let sin_r = r + z * r * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
        let poly_c = z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
        let hz = 0.5 * z;
        let w = 1.0 - hz;
        let cos_r = w + (((1.0 - w) - hz) + poly_c);
        let (s, c) = if quadrant & 1 == 1 {
            (cos_r, -sin_r)
        } else {
            (sin_r, cos_r)
        };
        let (s, c) = if quadrant & 2 == 2 { (-s, -c) } else { (s, c) };
        s_out[i] = s;
        c_out[i] = c;
    }
    (s_out, c_out)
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

/// [`atan2`] of `N` independent pairs, written as one loop over lanes so the compiler
/// can evaluate several at once with SIMD (the closed-form IK needs seven per target).
///
/// ```
/// let a = hexabot::trig::atan2_lanes([1.0, -1.0], [1.0, -1.0]);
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
