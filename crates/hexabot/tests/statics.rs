//! The weight shared among the stance feet and the legs' torques (`hexapod::statics`),
//! against statics by hand and the foot's Jacobian by central differences of the FK.

use hexabot::dynamics::inverse_dynamics;
use hexabot::hexapod::statics::{stance_loads, StanceError};
use hexabot::kinematics::fk::foot_position;
use hexabot::{HexapodModel, LegId, PerLeg};
use nalgebra::Vector3;

/// Products and sums of ~15 N forces and ~0.2 m lengths: a few ulps of 1 N.
const FORCE_TOL_N: f64 = 1e-9;
/// Central differences with step 1e-6 rad on a ~0.3 m leg: truncation ~1e-13 m/rad,
/// rounding ~1e-10 m/rad, times forces of ~10 N.
const FD_TORQUE_TOL: f64 = 1e-7;
const FD_STEP: f64 = 1e-6;

fn zeros() -> PerLeg<Vector3<f64>> {
    PerLeg::from_fn(|_| Vector3::zeros())
}

#[test]
fn a_tripod_shares_the_weight_by_the_lever_rule() {
    let robot = HexapodModel::default_robot();
    let state = robot.standing_state();
    let tripod = PerLeg::from_fn(|id| matches!(id, LegId::LeftFront | LegId::LeftRear | LegId::RightMiddle));
    let loads = stance_loads(&robot, &state, &zeros(), &zeros(), &tripod).unwrap();
    // by hand: the centre of mass at the body origin; the left feet at y = 50 + 150 sin 45°
    // mm, the right middle foot at y = −(60 + 150) mm; moments about the x axis give the
    // lone foot W·y_left / (y_left + 210 mm), the front and rear halves of the rest
    let weight = 1.5 * 9.81;
    let y_left = 0.050 + 0.150 * std::f64::consts::FRAC_1_SQRT_2;
    let middle = weight * y_left / (y_left + 0.210);
    assert!((loads.foot_force[LegId::RightMiddle] - middle).abs() < FORCE_TOL_N);
    for id in [LegId::LeftFront, LegId::LeftRear] {
        assert!(
            (loads.foot_force[id] - (weight - middle) / 2.0).abs() < FORCE_TOL_N,
            "{id}"
        );
    }
    for id in [LegId::LeftMiddle, LegId::RightFront, LegId::RightRear] {
        assert_eq!(loads.foot_force[id], 0.0);
    }
}

#[test]
fn each_legs_torque_is_its_dynamics_less_the_foot_force_through_the_fd_jacobian() {
    let robot = HexapodModel::default_robot();
    let state = robot.standing_state();
    let all = PerLeg::from_fn(|_| true);
    let loads = stance_loads(&robot, &state, &zeros(), &zeros(), &all).unwrap();
    for (id, leg) in robot.legs().iter() {
        assert!((loads.foot_force[id] - 1.5 * 9.81 / 6.0).abs() < FORCE_TOL_N);
        let q = state.q[id];
        let push = leg.body_from_leg_base.rotation.inverse() * Vector3::new(0.0, 0.0, loads.foot_force[id]);
        let own = inverse_dynamics(&leg.model, q.as_slice(), &[0.0; 3], &[0.0; 3]).unwrap();
        for j in 0..3 {
            let mut plus = q;
            let mut minus = q;
            plus[j] += FD_STEP;
            minus[j] -= FD_STEP;
            let column = (foot_position(&leg.model, plus.as_slice()).unwrap()
                - foot_position(&leg.model, minus.as_slice()).unwrap())
                / (2.0 * FD_STEP);
            let want = own[j] - column.dot(&push);
            assert!(
                (loads.torque[id][j] - want).abs() < FD_TORQUE_TOL,
                "{id} joint {}",
                j + 1
            );
        }
    }
}

#[test]
fn two_feet_cannot_balance_the_moments() {
    let robot = HexapodModel::default_robot();
    let two = PerLeg::from_fn(|id| matches!(id, LegId::LeftFront | LegId::RightRear));
    let err = stance_loads(&robot, &robot.standing_state(), &zeros(), &zeros(), &two).unwrap_err();
    assert_eq!(err, StanceError::NoSupport { feet: 2 });
}
