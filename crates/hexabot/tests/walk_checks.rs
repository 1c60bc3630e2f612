//! The walk tick's documented behaviour, checked from the outside: every
//! near-singular-knee violation's distance against the knee angle of the joints the tick
//! reports, by std trigonometry (the distance d ∈ [0, π/2] from a straight or folded knee
//! has sin d = |sin a3|), and the flag raised exactly when that distance is within the
//! margin; every landing point against the neutral foot under the scenario's body pose
//! half a stance after touch-down (Raibert's rule, module docs of `hexapod::walk`). Only
//! the public walk API is used, so these checks hold whatever the tick's internals.

use hexabot::hexapod::body_trajectory::Segment;
use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::walk::{run, ViolationKind, WalkParams, MAX_TICK_VIOLATIONS};
use hexabot::kinematics::singularity::Locus;
use hexabot::{HexapodModel, LegId};
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;

/// sin of the reported distance against |sin a3|: both come from the same q by a few
/// operations on O(1) numbers (a remainder by π, a difference, one sine), ~1e-15; 1e-12.
const SIN_TOL: f64 = 1e-12;
/// The tick flags the knee from |det J| / (L2·L3·ρ), this test from sin a3: the two
/// differ by rounding, ~1e-15 relative, so a knee this close to the margin (rad) could
/// be called either way and is left out of the "flag iff within the margin" check.
const MARGIN_BAND_RAD: f64 = 1e-9;
/// A swing's landing is planned for its exact touch-down time; the tick that first shows
/// the leg in stance is up to one tick later. Landing points are compared within the
/// body's motion over this many ticks (speed · tick + yaw rate · tick · foot radius).
const LANDING_TICKS: f64 = 2.0;

/// A forward walk with long steps (0.1 m/s, a 4 s cycle: 0.2 m per stance) that
/// stretches the knees at the ends of each stance, on either side of the straight knee.
#[test]
fn a_near_singular_knee_reports_its_angle_from_straight_or_folded() {
    let robot = HexapodModel::default_robot();
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.1,
            ..Default::default()
        },
        6.0,
    )
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.1);
    params.cycle_time = 4.0;
    let margin = robot.limits().singularity.knee_angle;
    let (mut bent_up, mut bent_down, mut flags_checked) = (0, 0, 0);
    run(&robot, params, &scenario, 0, |d| {
        let complete = d.violation_count <= MAX_TICK_VIOLATIONS; // nothing dropped
        for leg in LegId::ALL {
            let a3 = d.q[leg].z + robot.leg(leg).geometry.offsets[2];
            let expected = a3.sin().abs().asin(); // in [0, π/2]
            let reported = d.violations().find_map(|v| match v.kind {
                ViolationKind::NearSingular {
                    locus: Locus::KneeStraightOrFolded,
                    distance,
                    margin: m,
                } if v.leg == leg => Some((distance, m)),
                _ => None,
            });
            if let Some((distance, m)) = reported {
                assert_eq!(m, margin, "t = {} s, {leg:?}", d.t);
                assert!(
                    (0.0..=FRAC_PI_2).contains(&distance),
                    "t = {} s, {leg:?}: distance {distance} rad",
                    d.t
                );
                assert!(
                    (distance.sin() - a3.sin().abs()).abs() < SIN_TOL,
                    "t = {} s, {leg:?}: distance {distance} rad, knee angle {a3} rad",
                    d.t
                );
                if a3.sin() > 0.0 {
                    bent_up += 1;
                } else {
                    bent_down += 1;
                }
            }
            if complete && (expected - margin).abs() > MARGIN_BAND_RAD {
                assert_eq!(
                    reported.is_some(),
                    expected < margin,
                    "t = {} s, {leg:?}: knee {expected} rad from straight or folded, margin {margin} rad",
                    d.t
                );
                flags_checked += 1;
            }
        }
    })
    .unwrap();
    // both signs of sin a3 occur, so the distance is checked on both sides of the locus
    assert!(
        bent_up >= 20 && bent_down >= 20,
        "{bent_up} with sin a3 > 0, {bent_down} below"
    );
    assert!(flags_checked >= 1000, "{flags_checked} samples checked");
}

/// The foot lands where the body's pose half a stance after touch-down puts the neutral
/// foot: at each touch-down the stance target (the foothold) is the neutral foot moved by
/// the scenario's pose at t + β·T/2, on the ground. A turning walk with a 3 s cycle (a
/// 1.5 s swing: a wrong scale of the remaining swing time moves the landing by
/// centimetres), in two segments so the pose at mid-stance is not the current command's
/// straight continuation.
#[test]
fn every_foot_lands_under_its_neutral_point_half_a_stance_after_touch_down() {
    let robot = HexapodModel::default_robot();
    let (speed, yaw_rate) = (0.04, 0.15); // m/s, rad/s
    let scenario = Scenario::new(vec![
        Segment {
            duration: 4.0,
            command: BodyCommand {
                forward: speed,
                ..Default::default()
            },
        },
        Segment {
            duration: 5.0,
            command: BodyCommand {
                forward: speed,
                lateral: 0.0,
                yaw_rate,
            },
        },
    ])
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), speed);
    params.cycle_time = 3.0;
    let half_stance = 0.5 * params.gait.duty_factor * params.cycle_time;
    let radius = LegId::ALL
        .iter()
        .map(|&l| robot.leg(l).neutral_foot_in_body.xy().norm())
        .fold(0.0, f64::max);
    let tol = LANDING_TICKS * params.tick * (speed + yaw_rate * radius);
    let mut was_stance = [true; 6];
    let mut landings = 0;
    run(&robot, params, &scenario, 0, |d| {
        for (i, leg) in LegId::ALL.into_iter().enumerate() {
            if d.contact[leg] && !was_stance[i] && d.t + half_stance <= scenario.duration() {
                let pose = scenario.pose_at(d.t + half_stance);
                let n = robot.leg(leg).neutral_foot_in_body;
                let (s, c) = pose.yaw.sin_cos();
                let expected = Vector3::new(pose.x + c * n.x - s * n.y, pose.y + s * n.x + c * n.y, 0.0);
                let off = (d.targets_in_world[leg] - expected).norm();
                assert!(
                    off < tol,
                    "t = {} s, {leg:?}: landing {} m from the neutral point (within {tol} m)",
                    d.t,
                    off
                );
                landings += 1;
            }
            was_stance[i] = d.contact[leg];
        }
    })
    .unwrap();
    assert!(landings >= 12, "{landings} landings checked");
}
