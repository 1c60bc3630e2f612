//! The two singular loci of the report's leg, and the report's imprecise claim.

use hexabot::kinematics::singularity::{classify, Locus, Tolerance};
use hexabot::LegModel;
use proptest::prelude::*;
use std::f64::consts::PI;

proptest! {
    #[test]
    fn knee_locus_is_singular_for_any_q1_q2(q1 in -PI..PI, q2 in -PI..PI, folded in any::<bool>()) {
        let leg = LegModel::seed_default();
        let q3 = if folded { PI } else { 0.0 };
        let c = classify(&leg, &[q1, q2, q3], &Tolerance::default()).unwrap();
        prop_assert!(c.singular);
        prop_assert!(c.rank < 3);
        prop_assert!(c.approached().any(|l| l.locus == Locus::KneeStraightOrFolded && l.on));
    }

    #[test]
    fn q1_never_changes_det(q1a in -PI..PI, q1b in -PI..PI, q2 in -PI..PI, q3 in -PI..PI) {
        let g = *LegModel::seed_default().geometry().unwrap();
        let da = g.det_jacobian(&nalgebra::Vector3::new(q1a, q2, q3));
        let db = g.det_jacobian(&nalgebra::Vector3::new(q1b, q2, q3));
        prop_assert_eq!(da, db);
    }
}

#[test]
fn foot_on_coxa_axis_is_singular() {
    // Choose q2 = π/2 and q3 so that rho = L1 + L3 cos(π/2 + q3) = 0: sin q3 = L1 / L3.
    let leg = LegModel::seed_default();
    let (l1, l3): (f64, f64) = (0.05, 0.14);
    let q3 = (l1 / l3).asin();
    let c = classify(&leg, &[0.3, PI / 2.0, q3], &Tolerance::default()).unwrap();
    assert!(c.singular, "{c:?}");
    assert!(c.approached().any(|l| l.locus == Locus::FootOnCoxaAxis && l.on));
    assert_eq!(c.rank, 2);
}

#[test]
fn q2_zero_alone_is_not_singular() {
    // The report claims singularity at q2 = 0; with q3 = −90° the leg is regular.
    let leg = LegModel::seed_default();
    let c = classify(&leg, &[0.0, 0.0, -PI / 2.0], &Tolerance::default()).unwrap();
    assert!(!c.singular);
    assert_eq!(c.rank, 3);
}
