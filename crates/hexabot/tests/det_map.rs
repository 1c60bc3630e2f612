//! The |det J| map over a joint grid, and the model's joint ranges and standing
//! configuration it starts from.

use hexabot::kinematics::det_map::{det_map, grid_axis, DetMapError, JointGridMap};
use hexabot::model::{seed_lengths::*, seed_spec, FULL_TURN};
use hexabot::{DhFrame, JointKind, JointLimits, LegModel};
use std::f64::consts::PI;

/// det J by the closed form against −L2·L3·sin q3·ρ written out here, m³ (entries ~0.3 m).
const DET_TOL_M3: f64 = 1e-15;
/// The generic (DH product, numeric determinant) map against the closed form, m³.
const GENERIC_TOL_M3: f64 = 1e-14;

/// The seed's lengths with an extra zero-length fixed frame: the model does not see the
/// report's structure and takes the generic path.
fn generic_twin() -> LegModel {
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames.push(DhFrame {
        name: "tip".into(),
        ..Default::default()
    });
    let m = LegModel::new(spec).unwrap();
    assert!(m.geometry().is_none());
    m
}

fn det_by_hand(q2: f64, q3: f64) -> f64 {
    let rho = L1 + L2 * q2.cos() + L3 * (q2 + q3).cos(); // the foot's distance from the coxa axis
    -L2 * L3 * q3.sin() * rho
}

#[test]
fn grid_axis_spans_the_range_evenly_with_both_ends() {
    let r = JointLimits {
        lower: -0.5,
        upper: 1.5,
    };
    let a: Vec<f64> = grid_axis(r, 5).collect();
    assert_eq!(a, [-0.5, 0.0, 0.5, 1.0, 1.5]);
    assert_eq!(grid_axis(r, 1).collect::<Vec<_>>(), [0.5]);
}

#[test]
fn closed_form_map_is_minus_l2_l3_sin_q3_rho_over_q2_by_q3() {
    let leg = LegModel::new(seed_spec(R0, L1, L2, L3)).unwrap();
    let n = 7;
    let map: Vec<_> = det_map(&leg, n).unwrap().collect();
    assert_eq!(map.len(), n * n);
    let axis: Vec<f64> = (0..n).map(|i| -PI + 2.0 * PI * i as f64 / (n - 1) as f64).collect();
    for (k, p) in map.iter().enumerate() {
        let (q2, q3) = (axis[k / n], axis[k % n]); // q3 fastest
        assert_eq!((p.q[1], p.q[2]), (q2, q3));
        assert_eq!(p.q[0], 0.0, "q1 at the middle of (−π, π)");
        assert!((p.abs_det - det_by_hand(q2, q3).abs()).abs() < DET_TOL_M3);
    }
}

#[test]
fn generic_map_agrees_with_the_closed_form_and_does_not_depend_on_q1() {
    let twin = generic_twin();
    let n = 5;
    let map = JointGridMap::new(&twin, n).unwrap();
    assert_eq!(map.len(), (n * n * n) as u64);
    assert_eq!(map.revolute_joints(), 3);
    let points: Vec<_> = map.map(Result::unwrap).collect();
    assert_eq!(points.len(), n * n * n);
    for p in &points {
        assert!((p.measure - det_by_hand(p.q[1], p.q[2]).abs()).abs() < GENERIC_TOL_M3);
    }
    // last joint fastest: the first n points share q1 and q2
    assert!(points[..n]
        .iter()
        .all(|p| p.q[0] == points[0].q[0] && p.q[1] == points[0].q[1]));
}

#[test]
fn prismatic_joint_without_limits_has_no_range_and_no_map() {
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[2].joint = JointKind::Prismatic;
    let leg = LegModel::new(spec).unwrap();
    assert_eq!(leg.joint_range(2), None);
    assert_eq!(leg.joint_range(0), Some(FULL_TURN));
    assert!(matches!(
        JointGridMap::new(&leg, 3),
        Err(DetMapError::Unbounded { joint: 3, .. })
    ));
}

#[test]
fn joint_range_is_the_limits_when_given() {
    let mut spec = seed_spec(R0, L1, L2, L3);
    let limits = JointLimits {
        lower: -1.0,
        upper: 0.25,
    };
    spec.frames[1].limits = Some(limits);
    let leg = LegModel::new(spec).unwrap();
    assert_eq!(leg.joint_range(1), Some(limits));
    assert_eq!(leg.joint_range(2), Some(JointLimits { lower: -PI, upper: PI }));
}

#[test]
fn standing_configuration_is_the_seeds_q0_clamped_into_the_limits() {
    let deg = f64::to_radians;
    let q0 = LegModel::seed_default().standing_configuration();
    assert_eq!(q0, [deg(30.0), deg(20.0), deg(-110.0)]);
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[2].limits = Some(JointLimits {
        lower: -1.0,
        upper: 1.0,
    }); // tibia, −110° is outside
    let q0 = LegModel::new(spec).unwrap().standing_configuration();
    assert_eq!(q0, [deg(30.0), deg(20.0), -1.0]);
    // a chain that is not three revolute joints starts at zero
    let mut spec = seed_spec(R0, L1, L2, L3);
    spec.frames[2].joint = JointKind::Prismatic;
    assert_eq!(LegModel::new(spec).unwrap().standing_configuration(), [0.0; 3]);
}
