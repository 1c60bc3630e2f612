//! A robot's state from 18 joint values, its frames in the world, its static margin for a
//! contact set (the same function as the walk's tick) and the walk's default cycle time,
//! against independent sources: the closed-form feet, distances to the support edges
//! written out here, rigid-motion invariance, and the cycle-time rule derived by hand.

use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::robot::{feet_in_world, leg_frames_in_world, RobotError};
use hexabot::hexapod::stability::static_margin;
use hexabot::hexapod::walk::{run, WalkParams, CYCLE_TIME_RANGE};
use hexabot::{HexapodModel, HexapodState, LegId, PerLeg};
use nalgebra::{IsometryMatrix3, Point3, Rotation3, Translation3, Vector2};

/// Frames by the DH product against the closed-form foot, m (products of ~0.3 m values).
const FRAME_TOL_M: f64 = 1e-12;
/// A margin computed two ways (a rigid motion, a hand formula), m.
const MARGIN_TOL_M: f64 = 1e-12;
/// Cycle times by the rule against the hand computation, s.
const CYCLE_TOL_S: f64 = 1e-12;

fn joints_of(state: &HexapodState) -> [f64; 18] {
    let v: Vec<f64> = state.q.0.iter().flat_map(|q| q.iter().copied()).collect();
    v.try_into().unwrap()
}

#[test]
fn from_joints_round_trips_the_standing_state() {
    let robot = HexapodModel::default_robot();
    let standing = robot.standing_state();
    let s = HexapodState::from_joints(&robot, standing.world_from_body, &joints_of(&standing)).unwrap();
    assert_eq!(s, standing);
}

#[test]
fn from_joints_refuses_a_value_outside_its_limits_with_the_numbers() {
    let robot = HexapodModel::default_robot();
    let standing = robot.standing_state();
    let l = robot.leg(LegId::RightMiddle).model.joint(1).limits.unwrap();
    let mut q = joints_of(&standing);
    q[3 * LegId::RightMiddle.index() + 1] = l.upper + 0.01;
    let e = HexapodState::from_joints(&robot, standing.world_from_body, &q).unwrap_err();
    assert_eq!(
        e,
        RobotError::JointOutsideLimits {
            leg: LegId::RightMiddle,
            joint: 2,
            value: l.upper + 0.01,
            lower: l.lower,
            upper: l.upper
        }
    );
    assert!(e.to_string().contains("outside its limits"));
    q[0] = f64::NAN;
    assert!(matches!(
        HexapodState::from_joints(&robot, standing.world_from_body, &q),
        Err(RobotError::NonFinite { .. })
    ));
}

#[test]
fn leg_frames_start_at_the_mount_and_end_at_the_closed_form_foot() {
    let robot = HexapodModel::default_robot();
    let mut state = robot.standing_state();
    state.world_from_body = IsometryMatrix3::from_parts(
        Translation3::new(0.1, -0.05, 0.12),
        Rotation3::from_euler_angles(0.05, -0.1, 0.7),
    );
    let frames = leg_frames_in_world(&robot, &state).unwrap();
    let feet = feet_in_world(&robot, &state);
    for (id, f) in frames.iter() {
        let leg = robot.leg(id);
        assert_eq!(f.len(), 1 + leg.model.frames().len());
        let mount = state.world_from_body * leg.body_from_leg_base;
        assert!((f[0].translation.vector - mount.translation.vector).norm() < FRAME_TOL_M);
        assert!((f.last().unwrap().translation.vector - feet[id]).norm() < FRAME_TOL_M);
    }
}

/// Signed distance of `c` to the triangle a-b-c by its three edges, written out.
fn triangle_margin(a: Vector2<f64>, b: Vector2<f64>, c: Vector2<f64>, p: Vector2<f64>) -> f64 {
    let area2 = (b - a).perp(&(c - a));
    let (a, b, c) = if area2 > 0.0 { (a, b, c) } else { (a, c, b) }; // counter-clockwise
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|(u, v)| (v - u).perp(&(p - u)) / (v - u).norm()) // > 0 left of the edge
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn tripod_margin_is_the_distance_to_the_nearest_edge_of_its_triangle() {
    let robot = HexapodModel::default_robot();
    let state = robot.standing_state();
    let tripod = [LegId::LeftFront, LegId::RightMiddle, LegId::LeftRear];
    let contact = PerLeg::from_fn(|id| tripod.contains(&id));
    let s = static_margin(&robot, &state, &contact);
    let feet = feet_in_world(&robot, &state);
    let xy = |id: LegId| feet[id].xy();
    let com = (state.world_from_body * Point3::from(robot.body().com_in_body))
        .coords
        .xy();
    let expected = triangle_margin(xy(tripod[0]), xy(tripod[1]), xy(tripod[2]), com);
    assert!(expected > 0.0);
    assert!((s.margin.unwrap() - expected).abs() < MARGIN_TOL_M);
    assert_eq!(s.support.vertices().len(), 3);
    assert_eq!(static_margin(&robot, &state, &PerLeg([false; 6])).margin, None);
}

#[test]
fn margin_does_not_change_when_the_whole_robot_moves_on_the_ground() {
    let robot = HexapodModel::default_robot();
    let standing = robot.standing_state();
    let all = PerLeg([true; 6]);
    let m0 = static_margin(&robot, &standing, &all).margin.unwrap();
    let mut moved = standing;
    moved.world_from_body = IsometryMatrix3::from_parts(
        Translation3::new(1.5, -0.7, 0.0),
        Rotation3::from_euler_angles(0.0, 0.0, 2.0),
    ) * standing.world_from_body;
    let m1 = static_margin(&robot, &moved, &all).margin.unwrap();
    assert!(m0 > 0.0);
    assert!((m1 - m0).abs() < MARGIN_TOL_M);
}

#[test]
fn the_walk_tick_margin_is_the_static_margin_of_its_state_and_contacts() {
    let robot = HexapodModel::default_robot();
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.05,
            lateral: 0.01,
            yaw_rate: 0.1,
        },
        3.0,
    )
    .unwrap();
    let params = WalkParams::for_scenario(Gait::of(GaitKind::Ripple), &scenario);
    let mut checked = 0;
    run(&robot, params, &scenario, 1, |d| {
        let state = HexapodState {
            world_from_body: d.body.world_from_body(d.body_height),
            q: d.q,
        };
        let s = static_margin(&robot, &state, &d.contact);
        assert!((s.margin.unwrap() - d.margin).abs() < MARGIN_TOL_M, "t = {}", d.t);
        checked += 1;
    })
    .unwrap();
    assert!(checked > 1000);
}

#[test]
fn default_cycle_time_makes_a_step_of_5_cm_at_the_fastest_foot_speed() {
    let tripod = Gait::of(GaitKind::Tripod); // β = 1/2
    let cmd = |forward: f64, yaw_rate: f64| {
        let c = BodyCommand {
            forward,
            lateral: 0.0,
            yaw_rate,
        };
        Scenario::constant(c, 5.0).unwrap()
    };
    // T = 0.05 m / (β v): v = 0.04 m/s → 2.5 s
    let t = WalkParams::for_scenario(tripod, &cmd(0.04, 0.0)).cycle_time;
    assert!((t - 2.5).abs() < CYCLE_TOL_S);
    // turning only, 0.4 rad/s: a foot 0.25 m out moves at 0.1 m/s → 1 s
    let t = WalkParams::for_scenario(tripod, &cmd(0.0, 0.4)).cycle_time;
    assert!((t - 1.0).abs() < CYCLE_TOL_S);
    // both: the faster of 0.04 m/s and 0.4 · 0.25 = 0.1 m/s
    let t = WalkParams::for_scenario(tripod, &cmd(0.04, 0.4)).cycle_time;
    assert!((t - 1.0).abs() < CYCLE_TOL_S);
    // standing still: the longest cycle
    let t = WalkParams::for_scenario(tripod, &cmd(0.0, 0.0)).cycle_time;
    assert_eq!(t, CYCLE_TIME_RANGE.1);
}
