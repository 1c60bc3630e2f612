//! Float math in one place: every elementary function the library evaluates (sines,
//! arctangents, square roots, exponentials, rounding) is called through this module,
//! which takes them from the `libm` crate in every build.
//!
//! **Why not `f64::sin`.** The standard library's float functions call the platform's C
//! library, whose results may differ between machines, and even between processors of
//! one machine (glibc picks FMA variants of `sin`, `cos`, `exp` at run time on AVX2
//! processors). `libm` is pure Rust (a port of musl's, itself of fdlibm), with no fused
//! multiply-add: the same input gives the same bits on every machine, with or without the
//! standard library (`docs/conventions.md`, determinism). nalgebra's own trigonometry
//! (`Rotation3::from_euler_angles`, `UnitQuaternion::from_matrix`, norms) goes through
//! `libm` as well: the crate enables nalgebra's `libm-force` feature.
//!
//! `sqrt` is correctly rounded by IEEE 754 in every implementation (here the processor's
//! square-root instruction where there is one); it is here so that the no_std build has
//! it. The hot paths' sines, cosines and arctangents come from [`crate::kernels::trig`],
//! whose fallback for large or non-finite angles is [`sin_cos`].
//!
//! ```
//! use hexabot::math;
//! let (s, c) = math::sin_cos(0.5); // rad
//! assert!((s * s + c * c - 1.0).abs() < 4.0 * f64::EPSILON);
//! assert_eq!(math::sqrt(2.25), 1.5);
//! assert_eq!(math::powi(1.5, 3), 1.5 * 1.5 * 1.5);
//! assert_eq!(math::rem_euclid(-0.25, 1.0), 0.75);
//! ```

/// sin x, x in rad.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos x, x in rad.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x), x in rad, from one argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// The angle of the point (x, y) from the x axis, in (−π, π] rad.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// √x, correctly rounded (NaN for x < 0).
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// √(x² + y²) without overflow or underflow in the squares.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// eˣ.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// tanh x.
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// xⁿ by repeated squaring, the order of multiplications of `f64::powi` (LLVM's
/// `__powidf2`): `powi(x, 2)` is `x * x`, `powi(x, 3)` is `x * (x * x)`; a negative n
/// gives 1 / x⁻ⁿ.
#[inline]
pub fn powi(x: f64, n: i32) -> f64 {
    let mut base = x;
    let mut e = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if e & 1 == 1 {
            r *= base;
        }
        e >>= 1;
        if e == 0 {
            break;
        }
        base *= base;
    }
    if n < 0 {
        1.0 / r
    } else {
        r
    }
}

/// The largest integer ≤ x (exact; −0 stays −0, NaN and ±∞ pass through).
///
/// Not `libm::floor`, whose bit manipulation costs six times the instructions of the
/// processor's rounding (the gait's phase calls it every tick): below 2⁵², truncation
/// through an integer conversion is exact, and every f64 from 2⁵² up is an integer.
#[inline]
pub fn floor(x: f64) -> f64 {
    const INTEGERS_FROM: f64 = 4_503_599_627_370_496.0; // 2⁵²
    if x.is_nan() || x.abs() >= INTEGERS_FROM {
        return x; // NaN, ±∞ or an integer already
    }
    let t = x as i64 as f64; // toward zero, exact: |x| < 2⁵² < 2⁶³
    let f = if t > x { t - 1.0 } else { t };
    f.copysign(x) // −0.0 → −0.0 (and a zero result of a positive x is +0.0)
}

/// The smallest integer ≥ x.
#[inline]
pub fn ceil(x: f64) -> f64 {
    libm::ceil(x)
}

/// The nearest integer, halves away from zero (as `f64::round`).
#[inline]
pub fn round(x: f64) -> f64 {
    libm::round(x)
}

/// The fractional part x − trunc x (as `f64::fract`: negative for negative x).
#[inline]
pub fn fract(x: f64) -> f64 {
    x - libm::trunc(x)
}

/// The least non-negative remainder of x modulo m, in [0, |m|) (as `f64::rem_euclid`;
/// it may round up to |m| itself for a tiny negative x).
#[inline]
pub fn rem_euclid(x: f64, m: f64) -> f64 {
    let r = libm::fmod(x, m);
    if r < 0.0 {
        r + m.abs()
    } else {
        r
    }
}
