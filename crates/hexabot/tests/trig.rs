//! The branch-free sine/cosine of `hexabot::kernels::trig` against `f64::sin_cos` (glibc's, correctly
//! rounded in practice), counted in units in the last place, over random angles small and
//! large, at the special angles of the leg (multiples of π/2), and beyond the fast path.

use hexabot::kernels::trig::{sin_cos, sin_cos3, sin_cos_lane, FAST_PATH_BOUND, MAX_ULP_ERROR};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

mod common;
use common::ulps;

/// The documented bound is the distance from std itself (std is within 1 ulp of the truth).
const ULP_TOL: u64 = MAX_ULP_ERROR;

fn check(x: f64) -> Result<(), TestCaseError> {
    let (s, c) = sin_cos(x);
    let (s_std, c_std) = x.sin_cos();
    prop_assert!(
        ulps(s, s_std) <= ULP_TOL,
        "sin({x:e}) = {s:e}, std {s_std:e}: {} ulp",
        ulps(s, s_std)
    );
    prop_assert!(
        ulps(c, c_std) <= ULP_TOL,
        "cos({x:e}) = {c:e}, std {c_std:e}: {} ulp",
        ulps(c, c_std)
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn joint_range_angles_match_std(x in -10.0..10.0f64) {
        check(x)?;
    }

    #[test]
    fn large_angles_match_std(x in -FAST_PATH_BOUND..FAST_PATH_BOUND) {
        check(x)?;
    }

    #[test]
    fn tiny_angles_match_std(mantissa in 1.0..2.0f64, exp in -300i32..-1) {
        check(mantissa * 2f64.powi(exp))?;
        check(-mantissa * 2f64.powi(exp))?;
    }

    #[test]
    fn angles_beyond_the_fast_path_use_libm(x in FAST_PATH_BOUND..1e300) {
        prop_assert_eq!(sin_cos(x), hexabot::math::sin_cos(x));
        prop_assert_eq!(sin_cos(-x), hexabot::math::sin_cos(-x));
    }

    #[test]
    fn three_lanes_match_std(a in -1e7..1e7f64, b in -4.0..4.0f64, c in -1e3..1e3f64) {
        let (s, co) = sin_cos3([a, b, c]);
        for (i, x) in [a, b, c].into_iter().enumerate() {
            let (s_std, c_std) = x.sin_cos();
            prop_assert!(ulps(s[i], s_std) <= ULP_TOL && ulps(co[i], c_std) <= ULP_TOL, "lane {i}: x = {x:e}");
            // no fused multiply-add on any path: each lane has the bits of the scalar call
            let (s1, c1) = sin_cos(x);
            prop_assert_eq!((s[i].to_bits(), co[i].to_bits()), (s1.to_bits(), c1.to_bits()), "lane {}: x = {:e}", i, x);
        }
    }
}

#[test]
fn multiples_of_half_pi_match_std() {
    // Near the zeros of sin and cos the reduction's absolute error matters most:
    // the doubles nearest k·π/2 and their neighbours, for small and large k.
    for k in (-2000i64..=2000).chain([1 << 19, (1 << 19) + 1, 600_000, -636_000]) {
        let x = k as f64 * FRAC_PI_2;
        for y in [
            x,
            f64::from_bits(x.to_bits() + 1),
            f64::from_bits(x.to_bits().saturating_sub(1)),
        ] {
            if y.abs() <= FAST_PATH_BOUND {
                check(y).unwrap();
            }
        }
    }
}

#[test]
fn exact_values() {
    assert_eq!(sin_cos_lane(0.0), (0.0, 1.0));
    assert_eq!(sin_cos_lane(-0.0), (0.0, 1.0)); // sin(−0) comes out +0: equal as numbers
    assert_eq!(sin_cos(FRAC_PI_2).0, 1.0);
}

#[test]
fn non_finite_angles_give_nan_like_std() {
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos3([x, 0.0, 1.0]);
        assert!(s[0].is_nan() && c[0].is_nan());
        assert_eq!((s[2], c[2]), sin_cos(1.0), "the other lanes are unaffected");
    }
}
