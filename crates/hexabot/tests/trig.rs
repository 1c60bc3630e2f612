//! The shared-reduction sine and cosine against the standard library's.

use hexabot::trig::{sin_cos, sin_cos3, FAST_RANGE};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// Both the polynomial path and the standard library are within about one unit in the
/// last place of the true value (|value| ≤ 1, ulp ≤ 1.1e-16), so they agree to 3e-16.
const ABS_TOL: f64 = 3e-16;

proptest! {
    #[test]
    fn sin_cos_matches_std_on_joint_ranges(x in -4.0 * PI..4.0 * PI) {
        let (s, c) = sin_cos(x);
        prop_assert!((s - x.sin()).abs() <= ABS_TOL, "sin {x}: {s} vs {}", x.sin());
        prop_assert!((c - x.cos()).abs() <= ABS_TOL, "cos {x}: {c} vs {}", x.cos());
    }

    #[test]
    fn sin_cos_matches_std_on_the_whole_fast_range(x in -FAST_RANGE..FAST_RANGE) {
        // Reduction error grows with |n|·ulp(π/2 tail) ≈ 1e-25: still within the tolerance.
        let (s, c) = sin_cos(x);
        prop_assert!((s - x.sin()).abs() <= ABS_TOL && (c - x.cos()).abs() <= ABS_TOL, "{x}");
    }

    #[test]
    fn small_angles_keep_relative_accuracy(x in -1e-3..1e-3f64) {
        let (s, _) = sin_cos(x);
        prop_assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.abs());
    }
}

#[test]
fn special_values() {
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    let (s, c) = sin_cos(FRAC_PI_2);
    assert!((s - 1.0).abs() <= ABS_TOL && c.abs() < 1e-16);
    let (s, c) = sin_cos(1e9); // beyond the fast range: the standard library
    assert_eq!((s, c), (1e9f64.sin(), 1e9f64.cos()));
    assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    let (s3, c3) = sin_cos3([0.5, -1.9, 3.0]);
    for (i, a) in [0.5f64, -1.9, 3.0].iter().enumerate() {
        assert!((s3[i] - a.sin()).abs() <= ABS_TOL && (c3[i] - a.cos()).abs() <= ABS_TOL);
    }
}
