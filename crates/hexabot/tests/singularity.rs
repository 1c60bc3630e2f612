//! The two singular loci of the report's leg, and the report's imprecise claim.

use hexabot::kinematics::jacobian::position_jacobian;
use hexabot::kinematics::singularity::{classify, Locus, Tolerance};
use hexabot::LegModel;
use nalgebra::Matrix3;
use proptest::prelude::*;
use std::f64::consts::PI;

/// The seed leg's lengths, m (models/seed-leg.toml: d of frames 2, 3 and the foot).
const L1: f64 = 0.05;
const L3: f64 = 0.14;
/// det J is a sum of products of three entries of J (each at most L1 + L2 + L3 = 0.28 m):
/// at most 6 terms of 0.28³ ≈ 0.022 m³, each rounded to ~1e-17 m³ (2⁻⁵² relative);
/// 1e-15 m³ leaves a factor of ~10 above that.
const DET_ROUNDING_M3: f64 = 1e-15;
/// The distances the classifier reports are one subtraction (knee: |q3 − 0|) or the
/// closed form rho (a few products of 0.1 m lengths): rounding ~1e-17, checked to 1e-12.
const DISTANCE_TOL: f64 = 1e-12;
/// The "near" band of `Tolerance::default()` as documented: 5° and 5 mm.
const NEAR_KNEE_DEG: f64 = 5.0;
const NEAR_COXA_M: f64 = 0.005;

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
        // The determinant of the position Jacobian itself (the generic chain's J, not the
        // factorized closed form): q1 rotates the whole leg about z0, J' = Rz(q1) J, and
        // det Rz = 1.
        let leg = LegModel::seed_default();
        let det = |q1: f64| {
            let j = position_jacobian(&leg, &[q1, q2, q3]).unwrap();
            Matrix3::from_column_slice(j.as_slice()).determinant()
        };
        let (da, db) = (det(q1a), det(q1b));
        prop_assert!((da - db).abs() <= DET_ROUNDING_M3, "det J at q1 = {q1a}: {da}, at q1 = {q1b}: {db}");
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

/// The knee at `angle_deg` from straight (q3 = ±angle), and the same far from the coxa axis.
fn knee_at(angle_deg: f64) -> hexabot::kinematics::singularity::Classification {
    classify(
        &LegModel::seed_default(),
        &[0.4, 0.3, angle_deg.to_radians()],
        &Tolerance::default(),
    )
    .unwrap()
}

/// The foot at signed distance `rho_m` from the coxa axis: with q2 = π/2,
/// rho = L1 + L2 cos q2 + L3 cos(q2 + q3) = L1 − L3 sin q3, so sin q3 = (L1 − rho) / L3.
fn foot_at(rho_m: f64) -> hexabot::kinematics::singularity::Classification {
    let q3 = ((L1 - rho_m) / L3).asin();
    classify(&LegModel::seed_default(), &[-0.2, PI / 2.0, q3], &Tolerance::default()).unwrap()
}

fn locus(
    c: &hexabot::kinematics::singularity::Classification,
    which: Locus,
) -> hexabot::kinematics::singularity::LocusDistance {
    *c.loci.iter().find(|l| l.locus == which).unwrap()
}

#[test]
fn knee_near_band_is_five_degrees_and_reports_the_angle() {
    for (deg, near) in [
        (4.9, true),
        (-4.9, true),
        (5.1, false),
        (-5.1, false),
        (180.0 - 4.9, true),
        (180.0 - 5.1, false),
    ] {
        let c = knee_at(deg);
        let k = locus(&c, Locus::KneeStraightOrFolded);
        // distance from the nearest of 0 and π, by hand
        let expected = deg.abs().min(180.0 - deg.abs()).to_radians();
        assert!(
            (k.distance - expected).abs() < DISTANCE_TOL,
            "q3 = {deg}°: {k:?}, by hand {expected} rad"
        );
        assert_eq!(k.near, near, "q3 = {deg}° against the {NEAR_KNEE_DEG}° band: {k:?}");
        assert!(!k.on, "{k:?}");
        // near is a warning, not a singularity: J keeps full rank
        assert!(!c.singular && c.rank == 3, "{c:?}");
        assert_eq!(c.approached().any(|l| l.locus == Locus::KneeStraightOrFolded), near);
    }
}

#[test]
fn coxa_near_band_is_five_millimetres_and_reports_rho() {
    for (rho, near) in [
        (0.0049, true),
        (-0.0049, true),
        (0.0051, false),
        (-0.0051, false),
        (0.0, true),
    ] {
        let c = foot_at(rho);
        let a = locus(&c, Locus::FootOnCoxaAxis);
        assert!((a.distance - rho.abs()).abs() < DISTANCE_TOL, "rho = {rho} m: {a:?}");
        assert_eq!(a.near, near, "rho = {rho} m against the {NEAR_COXA_M} m band: {a:?}");
        assert_eq!(a.on, rho == 0.0, "{a:?}");
        assert_eq!(c.singular, rho == 0.0, "{c:?}");
    }
}

#[test]
fn a_custom_tolerance_moves_the_band() {
    let tight = Tolerance {
        knee_angle: 1f64.to_radians(),
        coxa_distance: 0.001,
    };
    let leg = LegModel::seed_default();
    let c = classify(&leg, &[0.0, 0.3, 2f64.to_radians()], &tight).unwrap();
    assert!(
        !locus(&c, Locus::KneeStraightOrFolded).near,
        "2° is outside a 1° band: {c:?}"
    );
    let c = classify(&leg, &[0.0, 0.3, 0.5f64.to_radians()], &tight).unwrap();
    assert!(
        locus(&c, Locus::KneeStraightOrFolded).near,
        "0.5° is inside a 1° band: {c:?}"
    );
}

#[test]
fn sigma_min_is_the_smallest_singular_value_of_j() {
    // Near the knee locus (q3 = 2°) sigma_min is small but positive; at q3 = 0 it is 0
    // (J loses a column direction): compare with nalgebra's SVD of J itself.
    let leg = LegModel::seed_default();
    for q in [[0.4, 0.3, 2f64.to_radians()], [0.1, 0.2, -1.1], [0.0, 0.5, 0.0]] {
        let j = position_jacobian(&leg, &q).unwrap();
        let svd = Matrix3::from_column_slice(j.as_slice()).svd(false, false);
        let smallest = svd.singular_values.min();
        let c = classify(&leg, &q, &Tolerance::default()).unwrap();
        assert!(
            (c.sigma_min - smallest).abs() < DISTANCE_TOL,
            "q = {q:?}: {} vs SVD {smallest}",
            c.sigma_min
        );
    }
}
