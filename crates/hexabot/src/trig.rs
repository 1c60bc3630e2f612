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
