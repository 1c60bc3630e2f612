//! hexabot against an independent implementation, the `k` crate (openrr), on the seed
//! leg built from its own URDF-like joints (`benches/k_leg.rs`): foot position and position
//! Jacobian equal at the benchmark configuration and at random ones.

use hexabot::{kinematics::fk, kinematics::jacobian, LegModel};
use proptest::prelude::*;
use std::f64::consts::PI;

#[path = "../benches/k_leg.rs"]
mod k_leg;

/// Two float implementations of the same ~0.3 m chain: rounding of a few products.
const PEER_TOL: f64 = 1e-12;

fn agree(q: [f64; 3]) -> Result<(), TestCaseError> {
    let leg = LegModel::seed_default();
    let chain = k_leg::k_chain(&k_leg::SEED_ROWS);
    let (p_k, j_k) = k_leg::k_foot_and_jacobian(&chain, &q);
    let p = fk::foot_position(&leg, &q).unwrap();
    let j = jacobian::position_jacobian(&leg, &q).unwrap();
    for r in 0..3 {
        prop_assert!((p[r] - p_k[r]).abs() < PEER_TOL, "foot {r}: {} vs k {}", p[r], p_k[r]);
        for c in 0..3 {
            prop_assert!((j[(r, c)] - j_k[3 * c + r]).abs() < PEER_TOL, "J{}{}", r + 1, c + 1);
        }
    }
    Ok(())
}

#[test]
fn k_equals_hexabot_at_the_benchmark_configuration() {
    agree([0.5, 0.35, -1.9]).unwrap(); // `Q` in benches/kinematics.rs
}

proptest! {
    #[test]
    fn k_equals_hexabot_at_random_configurations(q in [-PI..PI, -PI..PI, -PI..PI]) {
        agree(q)?;
    }
}
