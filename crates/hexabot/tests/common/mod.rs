//! Helpers the test files share.

/// Distance in ulps between two finite doubles (0 for +0 vs −0).
pub fn ulps(a: f64, b: f64) -> u64 {
    // map the sign-magnitude bit pattern to a monotonic integer line
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 {
            i64::MIN - bits
        } else {
            bits
        }
    };
    key(a).abs_diff(key(b))
}
