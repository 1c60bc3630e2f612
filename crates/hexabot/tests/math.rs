//! `hexabot::math` (libm in every build) against the standard library's functions (glibc's
//! here, another implementation): the transcendental functions within a stated number of
//! units in the last place, the exact operations (square root, rounding, remainders,
//! integer powers) bit for bit, over random arguments.

use hexabot::math;
use proptest::prelude::*;

mod common;
use common::ulps;

/// Each of libm (musl's, after fdlibm) and glibc is within 1 ulp of the true value
/// (their documented bounds for sin, cos, atan2, hypot, exp, tanh), so the two are
/// within 2 ulp of each other.
const TWO_LIBRARIES_ULP: u64 = 2;

fn close(name: &str, x: f64, ours: f64, theirs: f64) -> Result<(), TestCaseError> {
    prop_assert!(
        ulps(ours, theirs) <= TWO_LIBRARIES_ULP,
        "{name}({x:e}) = {ours:e}, std {theirs:e}: {} ulp",
        ulps(ours, theirs)
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(5_000))]

    #[test]
    fn sines_and_cosines_match_std(x in -1e6..1e6f64) {
        let (s, c) = math::sin_cos(x);
        close("sin", x, s, x.sin())?;
        close("cos", x, c, x.cos())?;
        // sin_cos is sin and cos from one reduction: the same bits as the two calls
        prop_assert_eq!((s.to_bits(), c.to_bits()), (math::sin(x).to_bits(), math::cos(x).to_bits()));
    }

    #[test]
    fn atan2_and_hypot_match_std(y in -1e3..1e3f64, x in -1e3..1e3f64) {
        close("atan2", y, math::atan2(y, x), y.atan2(x))?;
        close("hypot", y, math::hypot(x, y), x.hypot(y))?;
    }

    #[test]
    fn exp_and_tanh_match_std(x in -700.0..700.0f64) {
        close("exp", x, math::exp(x), x.exp())?;
        close("tanh", x, math::tanh(x), x.tanh())?;
    }

    #[test]
    fn exact_operations_match_std_bit_for_bit(x in -1e9..1e9f64, m in 1e-3..1e3f64, n in -6i32..=6) {
        prop_assert_eq!(math::sqrt(x.abs()).to_bits(), x.abs().sqrt().to_bits());
        prop_assert_eq!(math::floor(x).to_bits(), x.floor().to_bits());
        prop_assert_eq!(math::ceil(x).to_bits(), x.ceil().to_bits());
        prop_assert_eq!(math::round(x).to_bits(), x.round().to_bits());
        prop_assert_eq!(math::fract(x).to_bits(), x.fract().to_bits());
        prop_assert_eq!(math::rem_euclid(x, m).to_bits(), x.rem_euclid(m).to_bits());
        prop_assert_eq!(math::rem_euclid(x, -m).to_bits(), x.rem_euclid(-m).to_bits());
        let base = m.sqrt(); // keeps |base|⁶ finite and normal
        prop_assert_eq!(math::powi(base, n).to_bits(), base.powi(n).to_bits());
        prop_assert_eq!(math::powi(-base, n).to_bits(), (-base).powi(n).to_bits());
    }
}

/// The exact cases by hand: halves round away from zero, the Euclidean remainder of a
/// negative number is non-negative, x⁰ = 1.
#[test]
fn rounding_and_remainders_by_hand() {
    assert_eq!(math::round(2.5), 3.0);
    assert_eq!(math::round(-2.5), -3.0);
    assert_eq!(math::rem_euclid(-7.0, 4.0), 1.0);
    assert_eq!(math::rem_euclid(7.0, -4.0), 3.0);
    assert_eq!(math::fract(-1.25), -0.25);
    assert_eq!(math::powi(3.0, 0), 1.0);
    assert_eq!(math::powi(2.0, -2), 0.25);
    assert_eq!(math::sqrt(-1.0).is_nan(), (-1.0f64).sqrt().is_nan());
}

/// floor at the edges of its integer-conversion path, bit for bit against std: signed
/// zeros, just below and above integers, around 2⁵² (beyond which every f64 is an
/// integer), the largest finite values, infinities and NaN.
#[test]
fn floor_at_the_edges_matches_std() {
    let two52 = 4_503_599_627_370_496.0f64;
    let cases = [
        0.0,
        -0.0,
        0.5,
        -0.5,
        1.0,
        -1.0,
        f64::MIN_POSITIVE,
        -f64::MIN_POSITIVE,
        1.0 - f64::EPSILON / 2.0,
        -(1.0 - f64::EPSILON / 2.0),
        two52 - 0.5,
        -(two52 - 0.5),
        two52,
        -two52,
        two52 + 1.0,
        9.3e18,
        -9.3e18,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for x in cases {
        assert_eq!(math::floor(x).to_bits(), x.floor().to_bits(), "floor({x:e})");
    }
    assert!(math::floor(f64::NAN).is_nan());
}
