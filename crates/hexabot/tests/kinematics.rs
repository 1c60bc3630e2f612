//! Properties of the leg model: the closed forms of `docs/conventions.md` against the
//! product of DH matrices, the Jacobian against central finite differences, det J against
//! its factorized form, and T_4^0's rotation orthonormal.

use hexabot::model::seed_spec;
use hexabot::{kinematics::fk, kinematics::jacobian, LegGeometry, LegModel};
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

/// Signed lengths, m: a DH `d` may be negative (the link points along −x).
fn signed_lengths() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (-0.05..0.05f64, -0.1..0.1f64, -0.2..0.2f64, -0.25..0.25f64)
}

/// Distances of ~0.5 m from one closed-form evaluation: a few ulps.
const REACH_TOL_M: f64 = 1e-12;

proptest! {
    #[test]
    fn femur_and_coxa_reach_bound_the_foot_for_signed_lengths((r0, l1, l2, l3) in signed_lengths(), q in angles()) {
        let g = LegGeometry::new(r0, l1, l2, l3);
        let (near, far) = g.femur_reach();
        prop_assert!(near <= far, "femur reach [{near}, {far}]");
        // The femur joint is L1 along the coxa's x from the coxa axis, r0 up (conventions.md).
        let femur_joint = Vector3::new(q[0].cos() * l1, q[0].sin() * l1, r0);
        let foot = g.foot_position(&Vector3::from(q));
        let d = (foot - femur_joint).norm();
        prop_assert!(near - REACH_TOL_M <= d && d <= far + REACH_TOL_M, "{d} outside [{near}, {far}]");
        let rho = foot.x.hypot(foot.y); // the foot's distance from the coxa axis z0
        prop_assert!(rho <= g.max_reach() + REACH_TOL_M, "{rho} beyond {}", g.max_reach());
        // The bounds are attained: the knee stretched (q3 = 0) or folded (q3 = π) puts the
        // foot |L2 + L3| or |L2 − L3| from the femur joint, by hand.
        let at = |q3: f64| (g.foot_position(&Vector3::new(q[0], q[1], q3)) - femur_joint).norm();
        let (a, b) = (at(0.0), at(PI));
        prop_assert!(((l2 + l3).abs() - a).abs() < REACH_TOL_M && ((l2 - l3).abs() - b).abs() < REACH_TOL_M);
        prop_assert!((a.min(b) - near).abs() < REACH_TOL_M && (a.max(b) - far).abs() < REACH_TOL_M);
        // |rho| reaches max_reach where L2 c2 and L3 c23 take the sign of L1 (by hand).
        let sign = |x: f64| if x >= 0.0 { 0.0 } else { PI };
        let s1 = if l1 >= 0.0 { 0.0 } else { PI };
        let q2 = sign(l2) + s1;
        let q3 = sign(l3) + s1 - q2;
        let p = g.foot_position(&Vector3::new(0.0, q2, q3));
        prop_assert!((p.x.abs() - g.max_reach()).abs() < REACH_TOL_M, "{} vs {}", p.x, g.max_reach());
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
    assert_eq!(
        fk::foot_position(&leg, &[0.0, 1.0]).unwrap_err(),
        hexabot::ModelError::JointCount { expected: 3, got: 2 }
    );
    match fk::foot_position(&leg, &[0.0, f64::NAN, 0.0]) {
        Err(hexabot::ModelError::NonFiniteJoint { joint, name, value }) => {
            assert_eq!((joint, name.as_str()), (2, "femur"));
            assert!(value.is_nan());
        }
        other => panic!("expected NonFiniteJoint, got {other:?}"),
    }
}

/// Angular velocity from central differences of the rotation: (R(q+h) − R(q−h))/(2h)·Rᵀ is
/// skew(ω) to O(h²); truncation ~h², rounding ~eps/h ≈ 1e-10.
const FD_ANG_TOL: f64 = 1e-8;

fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)])
}

/// Check the 6×n geometric Jacobian of `model` at `q` against central differences of the
/// foot position (rows 0..3) and of the foot rotation (rows 3..6).
fn check_geometric_jacobian_by_fd(model: &LegModel, q: &[f64], steps: &[f64]) -> Result<(), TestCaseError> {
    let j = jacobian::geometric_jacobian(model, q).unwrap();
    let r0 = fk::foot_transform(model, q).unwrap().rotation.into_inner();
    for k in 0..q.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[k] += steps[k];
        qm[k] -= steps[k];
        let tp = fk::foot_transform(model, &qp).unwrap();
        let tm = fk::foot_transform(model, &qm).unwrap();
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * steps[k]);
        let s = (tp.rotation.into_inner() - tm.rotation.into_inner()) / (2.0 * steps[k]) * r0.transpose();
        let w = vee(&s);
        let col = j.column(k);
        prop_assert!(
            (col.fixed_rows::<3>(0) - v).norm() < FD_TOL,
            "linear column {k}: {} vs {v}",
            col.fixed_rows::<3>(0)
        );
        prop_assert!(
            (col.fixed_rows::<3>(3) - w).norm() < FD_ANG_TOL,
            "angular column {k}: {} vs {w}",
            col.fixed_rows::<3>(3)
        );
    }
    Ok(())
}

/// A chain hand-derived below: revolute hip (r = r0), a prismatic row (d = a, alpha = 90°,
/// r = q2), the foot b further along x2.
fn prismatic_chain(r0: f64, a: f64, b: f64) -> LegModel {
    use hexabot::{DhFrame, JointKind, LegSpec};
    let row = |name: &str, joint, d, alpha, r| DhFrame {
        name: name.into(),
        joint,
        d,
        alpha,
        r,
        theta: 0.0,
        limits: None,
        ..Default::default()
    };
    LegModel::new(LegSpec {
        name: "prismatic".into(),
        frames: vec![
            row("hip", JointKind::Revolute, 0.0, 0.0, r0),
            row("slide", JointKind::Prismatic, a, PI / 2.0, 0.0),
            row("foot", JointKind::Fixed, b, 0.0, 0.0),
        ],
        ..Default::default()
    })
    .unwrap()
}

/// The PUMA-like arm of `models/arm6.toml`, m and rad.
fn arm6() -> LegModel {
    use hexabot::{DhFrame, JointKind, LegSpec};
    let d = PI / 180.0;
    let rows = [
        ("waist", JointKind::Revolute, 0.0, 0.0, 0.0),
        ("shoulder", JointKind::Revolute, 0.0, -90.0 * d, 0.0),
        ("elbow", JointKind::Revolute, 0.4318, 0.0, 0.1491),
        ("wrist1", JointKind::Revolute, 0.0203, -90.0 * d, 0.4331),
        ("wrist2", JointKind::Revolute, 0.0, 90.0 * d, 0.0),
        ("wrist3", JointKind::Revolute, 0.0, -90.0 * d, 0.0),
        ("tool", JointKind::Fixed, 0.0, 0.0, 0.05625),
    ];
    LegModel::new(LegSpec {
        name: "arm6".into(),
        frames: rows
            .iter()
            .map(|&(name, joint, dd, alpha, r)| DhFrame {
                name: name.into(),
                joint,
                d: dd,
                alpha,
                r,
                theta: 0.0,
                limits: None,
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    })
    .unwrap()
}

proptest! {
    #[test]
    fn geometric_jacobian_angular_rows_match_rotation_differences(q in angles()) {
        let leg = LegModel::seed_default();
        check_geometric_jacobian_by_fd(&leg, &q, &[FD_STEP_RAD; 3])?;
    }

    #[test]
    fn prismatic_chain_matches_hand_derived_fk_and_jacobian(
        q1 in -PI..PI, q2 in -0.2..0.2f64, r0 in -0.05..0.05f64, a in 0.0..0.1f64, b in 0.0..0.2f64,
    ) {
        // By hand: frame 1 = RotZ(q1)·TransZ(r0); in frame 1 the slide's origin is (a, −q2, 0)
        // (z2 = RotX(90°)·z = −y1) and x2 = x1, so the foot is (a + b, −q2, 0) in frame 1.
        let m = prismatic_chain(r0, a, b);
        let (s1, c1) = q1.sin_cos();
        let foot = fk::foot_position(&m, &[q1, q2]).unwrap();
        let expected = Vector3::new(c1 * (a + b) + s1 * q2, s1 * (a + b) - c1 * q2, r0);
        prop_assert!((foot - expected).norm() < FK_TOL_M, "{foot} vs {expected}");
        let j = jacobian::position_jacobian(&m, &[q1, q2]).unwrap();
        let d_q1 = Vector3::new(-s1 * (a + b) + c1 * q2, c1 * (a + b) + s1 * q2, 0.0);
        let d_q2 = Vector3::new(s1, -c1, 0.0);
        prop_assert!((j.column(0) - d_q1).norm() < FK_TOL_M);
        prop_assert!((j.column(1) - d_q2).norm() < FK_TOL_M);
        // the geometric Jacobian of a prismatic joint has no angular part
        let g = jacobian::geometric_jacobian(&m, &[q1, q2]).unwrap();
        prop_assert_eq!(g.view().fixed_view::<3, 1>(3, 1).norm(), 0.0);
        check_geometric_jacobian_by_fd(&m, &[q1, q2], &[FD_STEP_RAD, FD_STEP_RAD])?;
    }

    #[test]
    fn six_joint_arm_fk_and_jacobian_match_finite_differences(q in proptest::array::uniform6(-PI..PI)) {
        let arm = arm6();
        prop_assert_eq!(arm.dof(), 6);
        prop_assert!(arm.geometry().is_none());
        let r = fk::foot_transform(&arm, &q).unwrap().rotation.into_inner();
        prop_assert!((r.transpose() * r - Matrix3::identity()).abs().max() < ORTHO_TOL);
        check_geometric_jacobian_by_fd(&arm, &q, &[FD_STEP_RAD; 6])?;
    }
}

#[test]
fn six_joint_arm_zero_pose_is_hand_derived() {
    // All joints zero, by hand from the table, with RotX(α)·z = (0, −sin α, cos α):
    // R2 = RotX(−90°), so z2 = z3 = +y0 and x2 = x3 = x0: frame 3's origin is
    // (0.4318, 0.1491, 0). Frame 4: 0.0203 further along x0, R4 = RotX(−180°), z4 = −z0,
    // r4 = 0.4331 down. Frames 5, 6 turn about x by +90°, −90°: z6 = −z0 again, and the tool
    // is r = 0.05625 further down.
    let arm = arm6();
    let p = fk::foot_position(&arm, &[0.0; 6]).unwrap();
    let expected = Vector3::new(0.4318 + 0.0203, 0.1491, -(0.4331 + 0.05625));
    assert!((p - expected).norm() < FK_TOL_M, "{p} vs {expected}");
}

/// Entries read through the Jacobian's accessors (index, column, the column-major slice,
/// the view, the dynamic copy, the 3×3 square, the geometric Jacobian's top rows): the
/// same stored numbers, so equal to the bit.
fn check_jacobian_accessors(model: &LegModel, q: &[f64]) {
    let n = model.dof();
    let pj = jacobian::position_jacobian(model, q).unwrap();
    let gj = jacobian::geometric_jacobian(model, q).unwrap();
    assert_eq!((pj.nrows(), pj.ncols(), pj.shape()), (3, n, (3, n)));
    assert_eq!((gj.nrows(), gj.ncols(), gj.shape()), (6, n, (6, n)));
    assert_eq!(pj.as_slice().len(), 3 * n);
    let (dense, top, view) = (pj.to_dmatrix(), gj.position(), pj.view());
    assert_eq!(dense.shape(), (3, n));
    let square = pj.square();
    assert_eq!(square.is_some(), n == 3, "a square matrix only for three joints");
    for c in 0..n {
        // the column against central differences of FK
        let mut plus = q.to_vec();
        let mut minus = q.to_vec();
        plus[c] += FD_STEP_RAD;
        minus[c] -= FD_STEP_RAD;
        let fd = (fk::foot_position(model, &plus).unwrap() - fk::foot_position(model, &minus).unwrap())
            / (2.0 * FD_STEP_RAD);
        for r in 0..3 {
            let v = pj[(r, c)];
            assert!(
                (v - fd[r]).abs() < FD_TOL,
                "{}: J[{r},{c}] = {v} vs {}",
                model.name(),
                fd[r]
            );
            assert!(
                (gj[(r, c)] - fd[r]).abs() < FD_TOL,
                "{}: geometric J[{r},{c}]",
                model.name()
            );
            assert_eq!(pj.as_slice()[c * 3 + r], v);
            assert_eq!(pj.column(c)[r], v);
            assert_eq!(view[(r, c)], v);
            assert_eq!(dense[(r, c)], v);
            assert_eq!(top[(r, c)], gj[(r, c)]);
            if let Some(m) = square {
                assert_eq!(m[(r, c)], v);
            }
        }
    }
    // equality compares the entries
    assert_eq!(pj, jacobian::position_jacobian(model, q).unwrap());
    let mut other = q.to_vec();
    other[0] += 0.3;
    assert_ne!(pj, jacobian::position_jacobian(model, &other).unwrap());
}

#[test]
fn jacobian_accessors_agree_with_finite_differences() {
    let seed = LegModel::seed_default();
    let twin = generic_twin(seed.geometry().unwrap());
    for q in [[0.3, -0.4, 1.1], [-1.2, 0.7, -2.0]] {
        check_jacobian_accessors(&seed, &q); // the closed form's three columns
        check_jacobian_accessors(&twin, &q); // the DH product's, three joints
    }
    check_jacobian_accessors(&arm6(), &[0.1, -0.5, 0.9, 0.4, -1.1, 0.7]); // six joints
}

/// Singular values from the SVD against those a matrix is built with (U·Σ·Vᵀ with
/// rotations U, V): one SVD of O(1) numbers, ~1e-15 relative; 1e-12.
const SVD_TOL: f64 = 1e-12;

fn built_with(sigma: [f64; 3]) -> nalgebra::DMatrix<f64> {
    let u = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
    let v = nalgebra::Rotation3::from_euler_angles(-1.4, 0.2, 0.5).into_inner();
    let m = u * Matrix3::from_diagonal(&Vector3::from(sigma)) * v.transpose();
    nalgebra::DMatrix::from_column_slice(3, 3, m.as_slice())
}

#[test]
fn manipulability_of_matrices_with_known_singular_values() {
    use jacobian::{manipulability, RANK_RTOL};
    // regular: σ = 3, 2, 0.5; Yoshikawa's measure is their product, the condition 3 / 0.5
    let m = manipulability(&built_with([3.0, 2.0, 0.5])).unwrap();
    for (got, want) in m.singular_values.iter().zip([3.0, 2.0, 0.5]) {
        assert!((got - want).abs() < SVD_TOL, "{:?}", m.singular_values);
    }
    assert!((m.yoshikawa - 3.0).abs() < SVD_TOL);
    assert!((m.condition.unwrap() - 6.0).abs() < SVD_TOL);
    assert!((m.sigma_min - 0.5).abs() < SVD_TOL);
    assert_eq!(m.rank, 3);
    // a wide matrix: min(m, n) singular values
    let wide = nalgebra::DMatrix::from_row_slice(2, 3, &[0.0, 2.0, 0.0, 0.0, 0.0, -0.5]);
    let m = manipulability(&wide).unwrap();
    assert_eq!(m.singular_values.len(), 2);
    assert!((m.yoshikawa - 1.0).abs() < SVD_TOL && (m.condition.unwrap() - 4.0).abs() < SVD_TOL);
    // the numeric rank counts σ > RANK_RTOL·σ_max on either side of the threshold, never 0
    let below = manipulability(&built_with([1.0, 0.5 * RANK_RTOL, 0.0])).unwrap();
    assert_eq!(below.rank, 1, "{:?}", below.singular_values);
    let above = manipulability(&built_with([1.0, 4.0 * RANK_RTOL, 0.0])).unwrap();
    assert_eq!(above.rank, 2, "{:?}", above.singular_values);
    let zero = manipulability(&nalgebra::DMatrix::zeros(3, 3)).unwrap();
    assert_eq!((zero.rank, zero.condition, zero.yoshikawa), (0, None, 0.0));
    // an exactly zero σ_min or a ratio beyond f64 has no condition number
    let diag = |a: f64, b: f64| nalgebra::DMatrix::from_row_slice(2, 2, &[a, 0.0, 0.0, b]);
    assert_eq!(manipulability(&diag(2.0, 0.0)).unwrap().condition, None);
    assert_eq!(manipulability(&diag(1e300, 1e-300)).unwrap().condition, None);
    // a non-finite entry is a typed error, an empty matrix has nothing to measure
    assert!(matches!(
        manipulability(&diag(f64::NAN, 1.0)),
        Err(hexabot::ModelError::SingularValues { rows: 2, cols: 2, .. })
    ));
    let empty = manipulability(&nalgebra::DMatrix::zeros(0, 3)).unwrap();
    assert_eq!((empty.rank, empty.singular_values.len()), (0, 0));
}

/// The bound's documented rounding margin, relative.
const NORM_BOUND_MARGIN: f64 = 1e-6;

proptest! {
    /// ‖J‖²_F ≤ the bound at every configuration, and the bound is tight: with lengths of
    /// one sign the stretched leg (q = 0, no offsets) has ‖J‖²_F = (L1 + L2 + L3)² +
    /// (L2 + L3)² + L3² by hand (columns ρ·ŷ, (L2 + L3)·ẑ, L3·ẑ), which the bound exceeds
    /// only by its margin.
    #[test]
    fn jacobian_norm_bound_holds_everywhere_and_is_attained_stretched(
        (r0, l1, l2, l3) in signed_lengths(), q in angles(), (p1, p2, p3) in (0.0..0.1f64, 0.02..0.2f64, 0.02..0.25f64),
    ) {
        let g = LegGeometry::new(r0, l1, l2, l3);
        let j2 = g.position_jacobian(&Vector3::from(q)).norm_squared();
        prop_assert!(j2 <= g.jacobian_norm_squared_bound(), "{j2} above {}", g.jacobian_norm_squared_bound());
        let g = LegGeometry::new(r0, p1, p2, p3);
        let stretched = (p1 + p2 + p3).powi(2) + (p2 + p3).powi(2) + p3 * p3;
        let j2 = g.position_jacobian(&Vector3::zeros()).norm_squared();
        prop_assert!((j2 - stretched).abs() <= FK_TOL_M * stretched, "{j2} vs {stretched} by hand");
        let ratio = g.jacobian_norm_squared_bound() / stretched;
        prop_assert!(
            (1.0..=1.0 + 2.0 * NORM_BOUND_MARGIN).contains(&ratio),
            "bound / stretched ‖J‖² = {ratio}"
        );
    }
}

proptest! {
    /// Theta offsets add to the joint variables (a_i = q_i + θ_i, `docs/conventions.md`):
    /// every closed form of a leg with offsets at q is the offset-free leg's at q + θ.
    #[test]
    fn offsets_shift_the_joint_variables_of_every_closed_form(
        (r0, l1, l2, l3) in lengths(), q in angles(), o in [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    ) {
        let with = LegGeometry::with_offsets(r0, l1, l2, l3, o);
        let plain = LegGeometry::new(r0, l1, l2, l3);
        let q = Vector3::from(q);
        let shifted = q + Vector3::from(o);
        prop_assert!((with.foot_position(&q) - plain.foot_position(&shifted)).norm() < FK_TOL_M);
        prop_assert!((with.position_jacobian(&q) - plain.position_jacobian(&shifted)).abs().max() < FK_TOL_M);
        prop_assert!((with.det_jacobian(&q) - plain.det_jacobian(&shifted)).abs() < DET_TOL_M3);
        prop_assert!((with.rho(&q) - plain.rho(&shifted)).abs() < FK_TOL_M);
        let (a, b) = (with.foot_transform(&q), plain.foot_transform(&shifted));
        prop_assert!((a.to_homogeneous() - b.to_homogeneous()).abs().max() < FK_TOL_M);
    }
}
