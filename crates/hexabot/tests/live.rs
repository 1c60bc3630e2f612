//! The live gait engine against independent checks: every tick's changes bounded by the
//! documented limits (property test), a stop from speed v in v/a, the feet of every
//! returned pose by the generic DH chain's FK (not the closed form the IK inverts): stance
//! feet where they touched down and on the ground, joints within their limits and rates,
//! the margin recomputed by brute force; gait changes only with six feet down; the same
//! commands giving the same bits; commands the robot cannot follow slowed or halted with
//! their reason.

use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::gait::GaitKind;
use hexabot::hexapod::live::{LiveCommand, LiveEngine, LiveInputError, LiveLimits, LiveTick, Outcome};
use hexabot::kinematics::fk::foot_position;
use hexabot::{HexapodModel, LegId};
use nalgebra::Point3;
use proptest::prelude::*;

/// Rounding of one ramp step, relative to the step: a difference of two sums of O(1)
/// numbers, a few ulps.
const RAMP_RTOL: f64 = 1e-9;
/// A stance foot's drift in the world over its stance, m: the closed-form IK's solution
/// put through an independent chain of 4×4 DH products, rounding of O(10) operations on
/// 0.1 m numbers (~1e-16 m each), far below the 1e-9 m asked of planted feet.
const PLANTED_TOL: f64 = 1e-9;
/// Joint limit rounding, rad.
const LIMIT_TOL: f64 = 1e-12;

fn robot() -> HexapodModel {
    HexapodModel::default_robot()
}

fn go(forward: f64, lateral: f64, yaw_rate: f64) -> LiveCommand {
    LiveCommand {
        velocity: BodyCommand {
            forward,
            lateral,
            yaw_rate,
        },
        ..Default::default()
    }
}

/// Independent checks of one returned tick: feet by the generic chain's FK through the
/// body pose; a stance foot on the ground and where it was on the previous tick if it was
/// down there too; joints within limits; rates within limits; margin ≥ the minimum.
fn check_tick(robot: &HexapodModel, limits: &LiveLimits, prev: Option<&LiveTick>, d: &LiveTick, dt: f64) {
    let s = &d.state;
    for leg in LegId::ALL {
        let rl = robot.leg(leg);
        let q = s.robot.q[leg];
        let foot_in_base = foot_position(&rl.model, q.as_slice()).unwrap();
        let foot = (s.robot.world_from_body * rl.body_from_leg_base * Point3::from(foot_in_base)).coords;
        if d.contact[leg] {
            assert!(foot.z.abs() < PLANTED_TOL, "{leg} down at z = {} m", foot.z);
            if let Some(p) = prev.filter(|p| p.contact[leg]) {
                let pq = p.state.robot.q[leg];
                let pf = (p.state.robot.world_from_body
                    * rl.body_from_leg_base
                    * Point3::from(foot_position(&rl.model, pq.as_slice()).unwrap()))
                .coords;
                assert!(
                    (foot - pf).norm() < PLANTED_TOL,
                    "{leg} slid {} m at t = {}",
                    (foot - pf).norm(),
                    s.t
                );
            }
        } else {
            assert!(foot.z > -PLANTED_TOL, "{leg} swings below the ground");
        }
        for j in 0..3 {
            if let Some(lim) = rl.model.joint(j).limits {
                assert!(q[j] >= lim.lower - LIMIT_TOL && q[j] <= lim.upper + LIMIT_TOL);
            }
            if let Some(p) = prev {
                let rate = (q[j] - p.state.robot.q[leg][j]).abs() / dt;
                assert!(
                    rate <= robot.limits().joint_rate[j] * (1.0 + RAMP_RTOL),
                    "{leg} joint {j} at {rate} rad/s"
                );
            }
        }
    }
    // Margin by brute force: the smallest signed distance from the centre of mass to the
    // lines through pairs of feet that leave every other foot down on one side.
    let com = (s.robot.world_from_body * Point3::from(robot.body().com_in_body))
        .coords
        .xy();
    let down: Vec<_> = LegId::ALL
        .iter()
        .filter(|&&l| d.contact[l])
        .map(|&l| d.feet_in_world[l].xy())
        .collect();
    assert!(down.len() >= 3, "{} feet down", down.len());
    let mut margin = f64::INFINITY;
    for (i, a) in down.iter().enumerate() {
        for b in down.iter().skip(i + 1) {
            let e = b - a;
            let n = nalgebra::Vector2::new(-e.y, e.x) / e.norm();
            let side: Vec<f64> = down.iter().map(|p| n.dot(&(p - a))).collect();
            let (lo, hi) = side.iter().fold((0f64, 0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            const COLLINEAR: f64 = 1e-12; // m
            if lo > -COLLINEAR {
                margin = margin.min(n.dot(&(com - a)));
            } else if hi < COLLINEAR {
                margin = margin.min(-n.dot(&(com - a)));
            }
        }
    }
    const MARGIN_TOL: f64 = 1e-12; // m: two dot products of 0.1 m numbers
    assert!(
        (margin - d.margin).abs() < MARGIN_TOL,
        "margin {margin} vs {}",
        d.margin
    );
    assert!(margin >= limits.min_margin - MARGIN_TOL);
}

/// Run `steps` of (command, ticks, dt), checking every tick; returns every tick.
fn drive(limits: LiveLimits, steps: &[(LiveCommand, usize, f64)]) -> Vec<LiveTick> {
    let robot = robot();
    let mut engine = LiveEngine::new(&robot, limits).unwrap();
    let mut out: Vec<LiveTick> = Vec::new();
    for &(c, n, dt) in steps {
        engine.set_command(c).unwrap();
        for _ in 0..n {
            let before = *engine.state();
            let d = engine.tick(dt).unwrap();
            check_ramp(&limits, &before.ramped, &d, dt);
            check_tick(&robot, &limits, out.last(), &d, dt);
            out.push(d);
        }
    }
    out
}

/// The ramped command moved by at most the limits over the tick (a halt sets the
/// velocity to zero and is the one exception).
fn check_ramp(l: &LiveLimits, before: &LiveCommand, d: &LiveTick, dt: f64) {
    let after = &d.state.ramped;
    let slack = 1.0 + RAMP_RTOL;
    if !matches!(d.outcome, Outcome::Halted(_)) {
        let dv =
            (after.velocity.forward - before.velocity.forward).hypot(after.velocity.lateral - before.velocity.lateral);
        assert!(dv <= l.accel * dt * slack, "planar velocity stepped {dv} m/s in {dt} s");
        let dw = (after.velocity.yaw_rate - before.velocity.yaw_rate).abs();
        assert!(dw <= l.yaw_accel * dt * slack, "yaw rate stepped {dw} rad/s");
    } else {
        assert_eq!(after.velocity, BodyCommand::default());
    }
    assert!((after.height - before.height).abs() <= l.height_rate * dt * slack);
    assert!((after.roll - before.roll).abs() <= l.tilt_rate * dt * slack);
    assert!((after.pitch - before.pitch).abs() <= l.tilt_rate * dt * slack);
}

fn command_strategy() -> impl Strategy<Value = (LiveCommand, usize, f64)> {
    let l = LiveLimits::default();
    let gait = prop_oneof![
        Just(GaitKind::Tripod),
        Just(GaitKind::Ripple),
        Just(GaitKind::Wave),
        Just(GaitKind::Tetrapod)
    ];
    (
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        gait,
        1usize..60,
        0.005..0.02f64,
    )
        .prop_map(move |(f, s, w, h, r, p, gait, n, dt)| {
            let speed = l.max_speed * (f.hypot(s) / std::f64::consts::SQRT_2);
            let dir = s.atan2(f);
            (
                LiveCommand {
                    velocity: BodyCommand {
                        forward: speed * dir.cos(),
                        lateral: speed * dir.sin(),
                        yaw_rate: w * l.max_yaw_rate,
                    },
                    height: h * l.max_height,
                    roll: r * l.max_tilt,
                    pitch: p * l.max_tilt,
                    gait,
                },
                n,
                dt,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    /// Any command sequence at any steps: each tick within the ramp limits, every pose
    /// passing the independent checks.
    #[test]
    fn ramps_stay_within_the_limits_and_every_pose_checks(steps in proptest::collection::vec(command_strategy(), 1..8)) {
        drive(LiveLimits::default(), &steps);
    }
}

#[test]
fn a_stop_reaches_zero_in_v_over_a() {
    const DT: f64 = 0.01; // s
    let l = LiveLimits::default();
    let v = 0.08; // m/s
    let robot = robot();
    let mut e = LiveEngine::new(&robot, l).unwrap();
    e.set_command(go(v, 0.0, 0.0)).unwrap();
    for _ in 0..100 {
        assert_eq!(e.tick(DT).unwrap().outcome, Outcome::Followed);
    }
    assert_eq!(e.state().ramped.velocity.forward, v);
    e.stop();
    let mut t = 0.0;
    while e.state().ramped.velocity.forward > 0.0 {
        assert_eq!(e.tick(DT).unwrap().outcome, Outcome::Followed);
        t += DT;
        assert!(t < 1.0, "no stop");
    }
    // v/a = 0.4 s: the last tick takes the remainder, so the stop lasts ⌈(v/a)/Δt⌉ ticks.
    let expected = (v / l.accel / DT).ceil() * DT;
    assert!(
        (t - expected).abs() < DT * 1e-6,
        "stopped in {t} s, v/a = {} s",
        v / l.accel
    );
}

#[test]
fn a_long_walk_with_turns_keeps_its_feet_planted() {
    const DT: f64 = 0.01; // s
    let steps = [
        (go(0.1, 0.0, 0.0), 400, DT),
        (go(0.05, 0.05, 0.3), 400, DT),
        (go(-0.06, 0.0, -0.5), 300, DT),
        (
            LiveCommand {
                height: -0.02,
                pitch: 0.1,
                ..go(0.07, 0.0, 0.0)
            },
            300,
            DT,
        ),
        (LiveCommand::default(), 900, DT),
    ];
    let ticks = drive(LiveLimits::default(), &steps);
    assert!(ticks.iter().all(|d| d.outcome == Outcome::Followed));
    let end = ticks.last().unwrap();
    // Stopped and standing on six feet after the last command.
    assert!(end.contact.0.iter().all(|&c| c));
    assert_eq!(end.state.ramped.velocity, BodyCommand::default());
}

#[test]
fn gaits_change_only_with_six_feet_down() {
    const DT: f64 = 0.01; // s
    let mut steps = vec![(go(0.08, 0.0, 0.0), 150, DT)];
    for gait in [GaitKind::Wave, GaitKind::Ripple, GaitKind::Tetrapod, GaitKind::Tripod] {
        steps.push((
            LiveCommand {
                gait,
                ..go(0.06, 0.0, 0.1)
            },
            300,
            DT,
        ));
    }
    let ticks = drive(LiveLimits::default(), &steps);
    let mut changes = 0;
    for w in ticks.windows(2) {
        if w[1].state.gait != w[0].state.gait {
            changes += 1;
            assert!(w[0].contact.0.iter().all(|&c| c), "changed with a foot in the air");
        }
    }
    assert_eq!(changes, 4);
}

#[test]
fn the_same_commands_give_the_same_bits() {
    const DT: f64 = 0.013; // s
    let steps = [
        (go(0.09, -0.03, 0.2), 200, DT),
        (
            LiveCommand {
                roll: 0.1,
                gait: GaitKind::Wave,
                ..go(0.0, 0.05, 0.0)
            },
            200,
            DT,
        ),
    ];
    let bits = |ticks: Vec<LiveTick>| -> Vec<u64> {
        ticks
            .iter()
            .flat_map(|d| {
                let s = d.state;
                let m = s.robot.world_from_body.to_homogeneous();
                s.robot
                    .q
                    .0
                    .iter()
                    .flat_map(|q| q.iter().copied().collect::<Vec<_>>())
                    .chain(m.iter().copied())
                    .map(f64::to_bits)
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(
        bits(drive(LiveLimits::default(), &steps)),
        bits(drive(LiveLimits::default(), &steps))
    );
}

#[test]
fn a_command_beyond_the_robot_is_slowed_with_its_reason() {
    // Limits that let the operator ask for far more than the legs can do.
    let limits = LiveLimits {
        max_speed: 2.0,
        accel: 4.0,
        ..LiveLimits::default()
    };
    let ticks = drive(limits, &[(go(2.0, 0.0, 0.0), 300, 0.01)]);
    let refused: Vec<_> = ticks.iter().filter_map(|d| d.outcome.refusal()).collect();
    assert!(!refused.is_empty(), "2 m/s was followed");
    // It still moves forward, slower than asked.
    let end = &ticks.last().unwrap().state;
    assert!(end.planar.x > 0.0 && end.planar.x < 2.0 * 3.0);
}

#[test]
fn commands_out_of_range_are_refused_with_their_numbers() {
    let robot = robot();
    let mut e = LiveEngine::new(&robot, LiveLimits::default()).unwrap();
    let err = e.set_command(go(0.5, 0.0, 0.0)).unwrap_err();
    assert_eq!(
        err,
        LiveInputError::OutOfRange {
            name: "forward speed",
            value: 0.5,
            min: -0.1,
            max: 0.1,
            unit: "m/s"
        }
    );
    assert!(e
        .set_command(LiveCommand {
            height: f64::NAN,
            ..Default::default()
        })
        .is_err());
    assert!(e.tick(0.0).is_err() && e.tick(f64::INFINITY).is_err());
    assert_eq!(*e.command(), LiveCommand::default()); // the refused commands left no trace
    let d = e.tick(0.01).unwrap();
    assert!(d.margin > 0.0 && d.outcome == Outcome::Followed);
}
