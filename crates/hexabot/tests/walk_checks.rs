//! The walk tick's documented behaviour, checked from the outside: every
//! near-singular-knee violation's distance against the knee angle of the joints the tick
//! reports, by std trigonometry (the distance d ∈ [0, π/2] from a straight or folded knee
//! has sin d = |sin a3|), and the flag raised exactly when that distance is within the
//! margin; every other violation (reach, joint limits, joint rates, the coxa axis) raised
//! exactly when its condition holds on the reported joints, with its numbers, the foot
//! placed by FK through the body pose written out; every landing point against the neutral foot under the scenario's body pose
//! half a stance after touch-down (Raibert's rule, module docs of `hexapod::walk`). Only
//! the public walk API is used, so these checks hold whatever the tick's internals.

use hexabot::hexapod::body_trajectory::Segment;
use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::walk::{run, ViolationKind, WalkParams, MAX_TICK_VIOLATIONS, REACH_TOL};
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
/// The foot in the world by FK through the body pose written out here against the tick's
/// own placement of it: a few products of O(1) numbers, ~1e-16 m; 1e-12 m. Distances
/// this close to a threshold (m, or rad/s for rates) are left out of "flag iff over".
const PLACEMENT_TOL_M: f64 = 1e-12;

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

/// Every violation the tick reports is one whose condition holds on the reported joints,
/// and every condition that holds is reported (on ticks with no violation dropped), with
/// the numbers of the documented check: the foot farther than `REACH_TOL` from its target
/// (the foot from FK of q, placed by the leg's mount and the level body pose written out:
/// yaw about z, then the body's position at its height), a joint outside its limits, a
/// joint rate above the robot's limit, the foot within the coxa-axis margin (ρ from FK).
#[test]
fn every_violation_is_reported_exactly_when_its_condition_holds() {
    let robot = HexapodModel::default_robot();
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.06,
            ..Default::default()
        },
        6.0,
    )
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.06);
    params.cycle_time = 4.0; // long steps: every kind of violation occurs
    let limits = robot.limits();
    let mut seen = [0usize; 4]; // reach, joint limit, joint rate, coxa axis
    let mut ticks = 0;
    run(&robot, params, &scenario, 0, |d| {
        for v in d.violations() {
            assert_eq!(v.t, d.t);
        }
        if d.violation_count > MAX_TICK_VIOLATIONS {
            return; // some were dropped: the "every condition reported" half cannot hold
        }
        ticks += 1;
        let (s, c) = d.body.yaw.sin_cos();
        for leg in LegId::ALL {
            let rl = robot.leg(leg);
            let q = d.q[leg];
            let foot_in_base = rl.geometry.foot_position(&q);
            let f = rl.body_from_leg_base * nalgebra::Point3::from(foot_in_base);
            let foot = Vector3::new(
                d.body.x + c * f.x - s * f.y,
                d.body.y + s * f.x + c * f.y,
                d.body_height + f.z,
            );
            assert!(
                (foot - d.feet_in_world[leg]).norm() < PLACEMENT_TOL_M,
                "t = {} s, {leg:?}",
                d.t
            );
            let of = |want: fn(&ViolationKind) -> bool| {
                d.violations()
                    .filter(|v| v.leg == leg && want(&v.kind))
                    .map(|v| v.kind)
                    .collect::<Vec<_>>()
            };
            // reach
            let err = (d.targets_in_world[leg] - foot).norm();
            let reach = of(|k| matches!(k, ViolationKind::OutOfReach { .. }));
            if (err - REACH_TOL).abs() > PLACEMENT_TOL_M {
                assert_eq!(
                    reach.len(),
                    usize::from(err > REACH_TOL),
                    "t = {} s, {leg:?}: error {err} m",
                    d.t
                );
            }
            for k in &reach {
                let ViolationKind::OutOfReach { error } = *k else {
                    unreachable!()
                };
                assert!((error - err).abs() < PLACEMENT_TOL_M);
                seen[0] += 1;
            }
            // joint limits and joint rates, joint by joint
            let limit_hits = of(|k| matches!(k, ViolationKind::JointLimit { .. }));
            let rate_hits = of(|k| matches!(k, ViolationKind::JointRate { .. }));
            for j in 0..3 {
                let lim = rl.model.joint(j).limits.unwrap();
                let hit = limit_hits
                    .iter()
                    .find(|k| matches!(k, ViolationKind::JointLimit { joint, .. } if *joint == j));
                assert_eq!(
                    hit.is_some(),
                    !lim.contains(q[j]),
                    "t = {} s, {leg:?} joint {j}: {} rad",
                    d.t,
                    q[j]
                );
                if let Some(ViolationKind::JointLimit {
                    value, lower, upper, ..
                }) = hit
                {
                    assert_eq!((*value, *lower, *upper), (q[j], lim.lower, lim.upper));
                    seen[1] += 1;
                }
                let rate = d.qd[leg][j].abs();
                let hit = rate_hits
                    .iter()
                    .find(|k| matches!(k, ViolationKind::JointRate { joint, .. } if *joint == j));
                assert_eq!(
                    hit.is_some(),
                    rate > limits.joint_rate[j],
                    "t = {} s, {leg:?} joint {j}: {rate} rad/s",
                    d.t
                );
                if let Some(ViolationKind::JointRate { rate: r, limit, .. }) = hit {
                    assert_eq!((*r, *limit), (rate, limits.joint_rate[j]));
                    seen[2] += 1;
                }
            }
            // the coxa axis: ρ, the foot's distance from it, by FK
            let rho = foot_in_base.x.hypot(foot_in_base.y);
            let coxa = of(|k| {
                matches!(
                    k,
                    ViolationKind::NearSingular {
                        locus: Locus::FootOnCoxaAxis,
                        ..
                    }
                )
            });
            let margin = limits.singularity.coxa_distance;
            if (rho - margin).abs() > PLACEMENT_TOL_M {
                assert_eq!(
                    coxa.len(),
                    usize::from(rho <= margin),
                    "t = {} s, {leg:?}: ρ = {rho} m",
                    d.t
                );
            }
            for k in &coxa {
                let ViolationKind::NearSingular {
                    distance, margin: m, ..
                } = *k
                else {
                    unreachable!()
                };
                assert!((distance - rho).abs() < PLACEMENT_TOL_M && m == margin);
                seen[3] += 1;
            }
        }
    })
    .unwrap();
    assert!(ticks >= 5000, "{ticks} complete ticks");
    // reach, limits and rates occur on this walk
    assert!(seen[0] >= 10 && seen[1] >= 100 && seen[2] >= 10, "seen {seen:?}");
}

/// The walk's report against the ticks it was made from and against the plan by hand: a
/// tick at t = 0 and at the end (duration / tick + 1 of them), the body's final pose and
/// its path length v·T along a straight line, the smallest margin and its time, the
/// infeasible samples, the violation total and the first `keep` violations in order.
#[test]
fn the_walk_report_sums_its_ticks() {
    /// Path length and final pose against v·T: a sum of 6000 steps of 6e-5 m, ~1e-15 m of
    /// rounding each; 1e-9 m.
    const PATH_TOL_M: f64 = 1e-9;
    let robot = HexapodModel::default_robot();
    let (speed, duration) = (0.06, 6.0);
    let scenario = Scenario::constant(
        BodyCommand {
            forward: speed,
            ..Default::default()
        },
        duration,
    )
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), speed);
    params.cycle_time = 4.0; // long steps: violations to count
    let keep = 10;
    let mut ticks = Vec::new();
    let report = run(&robot, params, &scenario, keep, |d| ticks.push(*d)).unwrap();
    assert_eq!(ticks.len() as u64, report.ticks);
    assert_eq!(report.ticks, (duration / params.tick).round() as u64 + 1);
    let last = ticks.last().unwrap();
    assert!((last.t - duration).abs() < PATH_TOL_M);
    assert_eq!(report.final_body, last.body);
    assert!((report.final_body.x - speed * duration).abs() < PATH_TOL_M);
    assert!(
        (report.path_length - speed * duration).abs() < PATH_TOL_M,
        "{}",
        report.path_length
    );
    let lowest = ticks.iter().min_by(|a, b| a.margin.total_cmp(&b.margin)).unwrap();
    assert_eq!(report.min_margin, (lowest.margin, lowest.t));
    let infeasible = ticks.iter().filter(|d| d.violation_count > 0).count() as u64;
    assert_eq!(report.infeasible_samples, infeasible);
    assert!(
        infeasible > 0 && infeasible < report.ticks,
        "{infeasible} infeasible samples"
    );
    let total: usize = ticks.iter().map(|d| d.violation_count).sum();
    assert_eq!(report.violation_count, total as u64);
    let first: Vec<_> = ticks.iter().flat_map(|d| d.violations().copied()).take(keep).collect();
    assert_eq!(report.violations, first);
}

/// With the `stop` policy a leg within the threshold holds its joints for the tick
/// (q̇ = 0), and every other leg moves: here a threshold of 5e-4 m³ on |det J|, which
/// the long-step walk's stretched knees cross (a standing leg has ~1.7e-3 m³), checked
/// against det J of the reported joints by the closed form.
#[test]
fn a_leg_within_the_stop_threshold_holds_its_joints() {
    use hexabot::control::resolved_rate::{RateControl, SingularityPolicy, Threshold};
    use hexabot::hexapod::walk::{leg_control, Walker};
    /// |det J| this close to the threshold (relative) may be called either way.
    const DET_BAND_REL: f64 = 1e-9;
    let det_stop = 5e-4; // m³
    let robot = HexapodModel::default_robot();
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.1,
            ..Default::default()
        },
        4.0,
    )
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.1);
    params.cycle_time = 4.0;
    let control = RateControl {
        policy: SingularityPolicy::Stop,
        threshold: Threshold {
            det: det_stop,
            sigma_min: None,
        },
        ..leg_control(params.tick)
    };
    let mut walker = Walker::new(&robot, params, &scenario)
        .unwrap()
        .with_leg_control(control);
    let (mut held, mut moving) = (0, 0);
    for _ in 0..4000 {
        let d = walker.tick();
        for leg in LegId::ALL {
            let det = robot.leg(leg).geometry.det_jacobian(&d.q[leg]).abs();
            if (det - det_stop).abs() <= DET_BAND_REL * det_stop {
                continue;
            }
            if det < det_stop {
                assert_eq!(
                    d.qd[leg],
                    Vector3::zeros(),
                    "t = {} s, {leg:?}: |det J| = {det} m³",
                    d.t
                );
                held += 1;
            } else {
                assert_ne!(
                    d.qd[leg],
                    Vector3::zeros(),
                    "t = {} s, {leg:?}: |det J| = {det} m³",
                    d.t
                );
                moving += 1;
            }
        }
    }
    assert!(held >= 10 && moving >= 1000, "{held} held, {moving} moving");
}
