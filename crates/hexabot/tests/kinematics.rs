//! Properties of the leg model: the closed forms of `docs/conventions.md` against the
//! product of DH matrices, the Jacobian against central finite differences, det J against
//! its factorized form, and T_4^0's rotation orthonormal.

use hexabot::model::seed_spec;
use hexabot::{fk, jacobian, LegGeometry, LegModel};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Closed form vs DH product: both are a handful of rounded products of ~0.3 m values.
const FK_TOL_M: f64 = 1e-12;
/// Central differences with h = 1e-6 rad: truncation ~h²·L ≈ 3e-13 m, rounding ~eps·L/h ≈ 6e-11.
const FD_STEP_RAD: f64 = 1e-6;
const FD_TOL: f64 = 1e-8;
/// det J against −L2·L3·sin q3·rho, m³ (J entries ~0.3 m, det ~1e-3 m³).
const DET_TOL_M3: f64 = 1e-15;
/// Orthonormality of a rotation block.
const ORTHO_TOL: f64 = 1e-14;

fn generic_twin(g: &LegGeometry) -> LegModel {
    // A leg with the seed's lengths but an extra zero-length fixed frame, so the model
    // does not recognise the structure and must use the generic DH product.
    let mut spec = seed_spec(g.r0, g.l1, g.l2, g.l3);
    spec.frames.push(hexabot::DhFrame {
        name: "tip".into(),
        ..Default::default()
    });
    let m = LegModel::new(spec).unwrap();
    assert!(m.geometry().is_none());
    m
}

fn lengths() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (-0.05..0.05f64, 0.0..0.1f64, 0.02..0.2f64, 0.02..0.25f64)
}

fn angles() -> impl Strategy<Value = [f64; 3]> {
    [-PI..PI, -PI..PI, -PI..PI]
}

proptest! {
    #[test]
    fn closed_form_fk_matches_dh_product((r0, l1, l2, l3) in lengths(), q in angles()) {
        let g = LegGeometry::new(r0, l1, l2, l3);
        let generic = generic_twin(&g);
        let poses = fk::frame_poses(&generic, &q).unwrap();
        let t_dh = poses.last().unwrap().to_homogeneous();
        let t_cf = g.foot_transform(&Vector3::from(q)).to_homogeneous();
        prop_assert!((t_dh - t_cf).abs().max() < FK_TOL_M, "DH product {t_dh} vs closed form {t_cf}");
        let p = g.foot_position(&Vector3::from(q));
        prop_assert!((p - t_dh.fixed_view::<3, 1>(0, 3)).norm() < FK_TOL_M);
    }

    #[test]
    fn foot_rotation_is_orthonormal(q in angles()) {
        let leg = LegModel::seed_default();
        let r = fk::foot_transform(&leg, &q).unwrap().rotation.into_inner();
        prop_assert!((r.transpose() * r - Matrix3::identity()).abs().max() < ORTHO_TOL);
        prop_assert!((r.determinant() - 1.0).abs() < ORTHO_TOL);
    }

    #[test]
    fn position_jacobian_matches_central_differences((r0, l1, l2, l3) in lengths(), q in angles()) {
        let g = LegGeometry::new(r0, l1, l2, l3);
        let generic = generic_twin(&g);
        let j_cf = g.position_jacobian(&Vector3::from(q));
        let j_geo = jacobian::position_jacobian(&generic, &q).unwrap();
        for k in 0..3 {
            let mut qp = q;
            let mut qm = q;
            qp[k] += FD_STEP_RAD;
            qm[k] -= FD_STEP_RAD;
            let fd = (g.foot_position(&Vector3::from(qp)) - g.foot_position(&Vector3::from(qm))) / (2.0 * FD_STEP_RAD);
            prop_assert!((j_cf.column(k) - fd).norm() < FD_TOL, "closed-form column {k}");
            prop_assert!((j_geo.column(k) - fd).norm() < FD_TOL, "geometric column {k}");
        }
    }

    #[test]
    fn det_matches_factorized_form((r0, l1, l2, l3) in lengths(), q in angles()) {
        let g = LegGeometry::new(r0, l1, l2, l3);
        let det = g.position_jacobian(&Vector3::from(q)).determinant();
        let rho = l1 + l2 * q[1].cos() + l3 * (q[1] + q[2]).cos();
        let factorized = -l2 * l3 * q[2].sin() * rho;
        prop_assert!((det - factorized).abs() < DET_TOL_M3);
        prop_assert!((g.det_jacobian(&Vector3::from(q)) - factorized).abs() < DET_TOL_M3);
    }
}

#[test]
fn seed_table_zero_pose_is_stretched_leg() {
    // Hand-derived: all joints zero puts the foot at (L1 + L2 + L3, 0, r0).
    let leg = LegModel::seed_default();
    let p = fk::foot_position(&leg, &[0.0, 0.0, 0.0]).unwrap();
    assert!((p - Vector3::new(0.28, 0.0, 0.02)).norm() < FK_TOL_M);
}

#[test]
fn seed_erratum_t22_is_minus_s1_s23() {
    // The report prints T[2,2] = −sin q1 cos(q2+q3); the product gives −sin q1 sin(q2+q3).
    let leg = LegModel::seed_default();
    let q = [0.7, 0.4, -1.1];
    let t = fk::foot_transform(&leg, &q).unwrap().to_homogeneous();
    let expected = -(q[0].sin()) * (q[1] + q[2]).sin();
    assert!((t[(1, 1)] - expected).abs() < FK_TOL_M);
    assert!((t[(1, 1)] + q[0].sin() * (q[1] + q[2]).cos()).abs() > 0.1);
}

#[test]
fn wrong_joint_count_is_an_error_not_a_panic() {
    let leg = LegModel::seed_default();
    assert!(fk::foot_position(&leg, &[0.0, 1.0]).is_err());
    assert!(fk::foot_position(&leg, &[0.0, f64::NAN, 0.0]).is_err());
}
