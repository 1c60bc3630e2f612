//! The walking robot against independent sources: stance feet fixed in the world (FK of
//! the joint angles, not the targets), the body's path against the hand-integrated
//! command, duty factor and phase measured from the contact flags against the gait data,
//! the resolved-rate joint rates of a stance leg against the seed's q̇ = J⁻¹ẋ with ẋ the
//! body's motion seen from the leg (derived by hand), and infeasible commands caught.

use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario, Segment};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::swing::SwingPath;
use hexabot::hexapod::walk::{run, TickData, ViolationKind, WalkParamError, WalkParams, DEFAULT_SPEED};
use hexabot::{HexapodModel, LegId};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

/// Slip of a stance foot in the world, m: the planted-foot requirement, 1e-6 mm. A foot
/// stepping to a foothold is put on it by Newton's iteration to 1e-12 m per coordinate
/// (`walk::FOOTHOLD_TOL`); the transforms to and from the leg's base frame add rounding,
/// ~1e-16 m.
const NO_SLIP_TOL: f64 = 1e-9;
/// Body pose against the closed-form integral, m or rad: both are a few products of
/// O(1) numbers.
const POSE_TOL: f64 = 1e-9;
/// Joint rate by one resolved-rate tick vs the instantaneous J⁻¹ẋ, relative: the target
/// is sampled at the tick's end, so they differ by O(Δt·ẍ/ẋ) ≈ 1e-3·(ω ≈ 2 rad/s).
const RATE_RTOL: f64 = 1e-2;

fn walk(
    kind: GaitKind,
    swing: SwingPath,
    scenario: &Scenario,
) -> (Vec<TickData>, hexabot::hexapod::walk::WalkReport, WalkParams) {
    let robot = HexapodModel::default_robot();
    let mut params = WalkParams::for_speed(Gait::of(kind), scenario.max_speed());
    params.swing = swing;
    let mut samples = Vec::new();
    let report = run(&robot, params, scenario, 100, |d| samples.push(*d)).unwrap();
    (samples, report, params)
}

fn forward(v: f64, duration: f64) -> Scenario {
    Scenario::constant(
        BodyCommand {
            forward: v,
            ..Default::default()
        },
        duration,
    )
    .unwrap()
}

/// Every continuous stance interval of every leg: the foot (FK of q through the body pose)
/// stays where it touched down.
fn max_slip(samples: &[TickData]) -> f64 {
    let mut worst: f64 = 0.0;
    for leg in LegId::ALL {
        let mut anchor: Option<Vector3<f64>> = None;
        for d in samples {
            if d.contact[leg] {
                let f = d.feet_in_world[leg];
                match anchor {
                    None => anchor = Some(f),
                    Some(a) => worst = worst.max((f - a).norm()),
                }
            } else {
                anchor = None;
            }
        }
    }
    worst
}

#[test]
fn stance_feet_do_not_slip_for_every_gait_and_swing_path() {
    let scenario = Scenario::new(vec![
        Segment {
            duration: 3.0,
            command: BodyCommand {
                forward: 0.05,
                lateral: 0.0,
                yaw_rate: 0.0,
            },
        },
        Segment {
            duration: 3.0,
            command: BodyCommand {
                forward: 0.03,
                lateral: 0.02,
                yaw_rate: 0.15,
            },
        },
    ])
    .unwrap();
    for kind in GaitKind::ALL {
        for swing in SwingPath::ALL {
            let (samples, report, _) = walk(kind, swing, &scenario);
            assert_eq!(
                report.violation_count,
                0,
                "{kind:?} {swing:?}: {:?}",
                report.violations.first()
            );
            let slip = max_slip(&samples);
            assert!(slip < NO_SLIP_TOL, "{kind:?} {swing:?}: slip {slip} m");
        }
    }
}

#[test]
fn stance_feet_stay_on_the_ground_and_swing_feet_rise_to_the_step_height() {
    let (samples, _, params) = walk(GaitKind::Tripod, SwingPath::Ellipse, &forward(0.05, 4.0));
    let mut apex: f64 = 0.0;
    for d in &samples {
        for leg in LegId::ALL {
            let z = d.feet_in_world[leg].z;
            if d.contact[leg] {
                assert!(z.abs() < NO_SLIP_TOL, "stance foot {leg} at z = {z} m, t = {}", d.t);
            } else {
                apex = apex.max(z);
            }
        }
    }
    // The apex between ticks: the swing height peaks with ż = 0, so the highest tick is
    // below it by at most ½|z̈|Δt², with |z̈| ≲ h (π / t_swing)² ≈ 0.03 m · (π / 1 s)² ≈ 0.3 m/s²
    // (tripod at 0.05 m/s: T = 2 s, swing 1 s) and Δt = 1 ms: 1.5e-7 m; 1e-6 m bounds it.
    const APEX_SAMPLING_TOL_M: f64 = 1e-6;
    assert!((apex - params.step_height).abs() < APEX_SAMPLING_TOL_M, "apex {apex} m");
}

#[test]
fn body_travels_the_commanded_distance_and_heading() {
    // Straight: distance v·T along world x.
    let (_, report, _) = walk(GaitKind::Tripod, SwingPath::Ellipse, &forward(0.04, 5.0));
    assert!((report.final_body.x - 0.2).abs() < POSE_TOL);
    assert!(report.final_body.y.abs() < POSE_TOL && report.final_body.yaw.abs() < POSE_TOL);
    assert!((report.path_length - 0.2).abs() < POSE_TOL);
    // An arc: forward v with yaw rate ω for T is a circle of radius v/ω from the origin,
    // heading ωT, at (R sin ωT, R (1 − cos ωT)) (by hand).
    let (v, w, t) = (0.04, 0.2, 5.0);
    let arc = Scenario::constant(
        BodyCommand {
            forward: v,
            lateral: 0.0,
            yaw_rate: w,
        },
        t,
    )
    .unwrap();
    let (samples, report, params) = walk(GaitKind::Ripple, SwingPath::Cycloid, &arc);
    let r = v / w;
    assert!((report.final_body.yaw - w * t).abs() < POSE_TOL);
    assert!((report.final_body.x - r * (w * t).sin()).abs() < POSE_TOL);
    assert!((report.final_body.y - r * (1.0 - (w * t).cos())).abs() < POSE_TOL);
    // The chord sum of the arc at 1 ms chords: a chord of an arc of length s = v·Δt on a
    // circle of radius R falls short by s³/(24 R²) ≈ 1.3e-12 m each, 5000 of them ≈ 7e-9 m.
    const CHORD_SUM_TOL_M: f64 = 1e-8;
    assert!((report.path_length - v * t).abs() < CHORD_SUM_TOL_M);
    assert_eq!(samples.len(), 5001);
    // The feet carried the body: at the end every foot is within half of its own step of
    // its neutral place (the standing foot carried by the final body pose), horizontally.
    // A foot at distance r from the body's centre moves in the world at most at v + ω r
    // relative to its neutral place while planted, for β·T; so its step is (v + ω r)·β·T
    // and it is never farther than half of that from neutral (the swing lands it ahead by
    // half a step). The mean of the feet then moves with the body to the largest of those.
    let robot = HexapodModel::default_robot();
    let standing = hexabot::hexapod::robot::feet_in_world(&robot, &robot.standing_state());
    let (first, last) = (&samples[0], samples.last().unwrap());
    let stance_time = params.gait.duty_factor * params.cycle_time;
    let (c, sn) = (last.body.yaw.cos(), last.body.yaw.sin());
    let mut worst_half_step: f64 = 0.0;
    for leg in LegId::ALL {
        let f = standing[leg];
        let neutral = Vector3::new(last.body.x + c * f.x - sn * f.y, last.body.y + sn * f.x + c * f.y, 0.0);
        let half_step = 0.5 * (v + w * f.x.hypot(f.y)) * stance_time;
        worst_half_step = worst_half_step.max(half_step);
        let off = last.feet_in_world[leg] - neutral;
        assert!(
            off.x.hypot(off.y) <= half_step + NO_SLIP_TOL,
            "{leg}: {} m from its neutral place, half a step {half_step} m",
            off.x.hypot(off.y)
        );
    }
    let mean = |d: &TickData| LegId::ALL.iter().map(|&l| d.feet_in_world[l]).sum::<Vector3<f64>>() / 6.0;
    let moved = mean(last) - mean(first);
    let body_moved = Vector3::new(last.body.x - first.body.x, last.body.y - first.body.y, 0.0);
    let gap = moved - body_moved;
    assert!(
        gap.x.hypot(gap.y) <= worst_half_step + NO_SLIP_TOL,
        "feet moved {moved:?}, body {body_moved:?}, bound {worst_half_step} m"
    );
}

#[test]
fn measured_duty_factor_and_phase_match_the_gait() {
    for kind in GaitKind::ALL {
        let scenario = forward(DEFAULT_SPEED, 8.0);
        let (samples, _, params) = walk(kind, SwingPath::Ellipse, &scenario);
        let gait = Gait::of(kind);
        let dt = params.tick;
        let period = params.cycle_time;
        // Skip the first cycle: legs caught mid-swing at t = 0 wait on the ground for
        // their first stance (the start-up transient).
        let first = (period / dt).round() as usize;
        let whole = ((samples.len() - 1) as f64 * dt / period).floor() - 1.0;
        let n_whole = (whole * period / dt).round() as usize;
        for leg in LegId::ALL {
            let stance = samples[first..first + n_whole]
                .iter()
                .filter(|d| d.contact[leg])
                .count();
            let duty = stance as f64 / n_whole as f64;
            // One tick of rounding at each of the `whole` stance starts and ends.
            assert!(
                (duty - gait.duty_factor).abs() <= 2.0 * whole * dt / (whole * period) + 1e-12,
                "{kind:?} {leg}: duty {duty} vs {}",
                gait.duty_factor
            );
            // Touch-downs (swing → stance) happen at t/T ≡ −offset (mod 1).
            let expected = (1.0 - gait.phase_offsets[leg]).rem_euclid(1.0);
            let mut seen = 0;
            for w in samples[first..].windows(2) {
                if !w[0].contact[leg] && w[1].contact[leg] {
                    let phase = (w[1].t / period).rem_euclid(1.0);
                    let diff = (phase - expected + 0.5).rem_euclid(1.0) - 0.5;
                    assert!(
                        diff.abs() <= dt / period + 1e-9,
                        "{kind:?} {leg}: touch-down at phase {phase}, expected {expected}"
                    );
                    seen += 1;
                }
            }
            assert!(
                seen as f64 >= whole - 1.0,
                "{kind:?} {leg}: {seen} touch-downs in {whole} cycles"
            );
        }
    }
}

#[test]
fn stability_margin_stays_positive_for_every_gait_at_the_default_speed() {
    for kind in GaitKind::ALL {
        let (samples, report, _) = walk(kind, SwingPath::Ellipse, &forward(DEFAULT_SPEED, 10.0));
        assert!(
            report.min_margin.0 > 0.0,
            "{kind:?}: min margin {:?}",
            report.min_margin
        );
        assert!(samples.iter().all(|d| d.margin > 0.0 && d.margin.is_finite()));
        // At least three feet down at every sample.
        assert!(samples.iter().all(|d| d.contact.0.iter().filter(|c| **c).count() >= 3));
    }
}

#[test]
fn stance_joint_rates_are_the_seeds_inverse_jacobian_of_the_body_motion() {
    // A stance foot fixed at p in the world, seen from the body: r = Rᵀ(p − o), so
    // ṙ = −ω × r − v (body frame); from the leg base: ẋ = R_lb ṙ. Then q̇ = J⁻¹ẋ.
    let robot = HexapodModel::default_robot();
    let cmd = BodyCommand {
        forward: 0.04,
        lateral: -0.01,
        yaw_rate: 0.2,
    };
    let scenario = Scenario::constant(cmd, 3.0).unwrap();
    let (samples, _, _) = walk(GaitKind::Tetrapod, SwingPath::Bezier, &scenario);
    let mut checked = 0;
    for w in samples.windows(2) {
        let d = &w[0];
        for leg in LegId::ALL {
            if !(d.contact[leg] && w[1].contact[leg]) {
                continue;
            }
            let rl = robot.leg(leg);
            let world_from_body = d.body.world_from_body(d.body_height);
            let r = (world_from_body.inverse() * Point3::from(d.feet_in_world[leg])).coords;
            let omega = Vector3::new(0.0, 0.0, cmd.yaw_rate);
            let v = Vector3::new(cmd.forward, cmd.lateral, 0.0);
            let r_dot = -omega.cross(&r) - v;
            let x_dot = rl.leg_base_from_body.rotation * r_dot;
            let jac = rl.geometry.position_jacobian(&d.q[leg]);
            let qd = jac.try_inverse().unwrap() * x_dot;
            let err = (qd - d.qd[leg]).norm();
            assert!(
                err <= RATE_RTOL * qd.norm() + 1e-6,
                "{leg} t = {}: {qd:?} vs {:?}",
                d.t,
                d.qd[leg]
            );
            checked += 1;
        }
    }
    assert!(checked > 10_000);
}

#[test]
fn an_infeasible_command_is_caught_with_time_and_leg() {
    let robot = HexapodModel::default_robot();
    // 0.6 m/s with the tripod's longest step: the stance feet leave the workspace.
    let scenario = forward(0.6, 3.0);
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.6);
    params.cycle_time = 1.0; // a 0.3 m step
    let report = run(&robot, params, &scenario, 1000, |_| {}).unwrap();
    assert!(report.violation_count > 0);
    assert!(report.infeasible_samples > 0);
    let first = report.violations[0];
    assert!(first.t > 0.0 && first.t < 3.0);
    assert!(report.violations.iter().any(|v| matches!(
        v.kind,
        ViolationKind::JointLimit { .. } | ViolationKind::OutOfReach { .. } | ViolationKind::NearSingular { .. }
    )));
    // A fast turn in place spins the joints faster than their rate limit.
    let spin = Scenario::constant(
        BodyCommand {
            yaw_rate: 3.0,
            ..Default::default()
        },
        1.0,
    )
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.0);
    params.cycle_time = 0.5;
    let report = run(&robot, params, &spin, 1000, |_| {}).unwrap();
    assert!(report.violations.iter().any(|v| matches!(
        v.kind,
        ViolationKind::JointRate { .. } | ViolationKind::JointLimit { .. }
    )));
}

#[test]
fn walk_parameters_are_checked() {
    let robot = HexapodModel::default_robot();
    let scenario = forward(0.05, 1.0);
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Wave), 0.05);
    params.tick = 0.05; // 0.167 s swing in 3 ticks
    let swing = params.gait.swing_fraction() * params.cycle_time;
    assert!(matches!(
        run(&robot, params, &scenario, 1, |_| {}),
        Err(WalkParamError::TickTooCoarse { tick, swing: s }) if tick == 0.05 && s == swing
    ));
    params.tick = 1e-3;
    params.step_height = f64::NAN;
    assert!(matches!(
        run(&robot, params, &scenario, 1, |_| {}),
        Err(WalkParamError::NotPositive { name: "step height", value, unit: "m" }) if value.is_nan()
    ));
}

/// The walker's body pose against the rotation about z written out by hand, with std's
/// sine and cosine of the yaw: the library's own trigonometry is within a few ulp.
const BODY_POSE_TOL: f64 = 1e-14;

#[test]
fn the_walkers_body_pose_is_the_yawed_level_pose_of_the_next_tick() {
    let robot = HexapodModel::default_robot();
    let cmd = BodyCommand {
        forward: 0.03,
        lateral: 0.01,
        yaw_rate: 0.4,
    };
    let scenario = Scenario::constant(cmd, 2.0).unwrap();
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), scenario.max_speed());
    let mut walker = hexabot::hexapod::walk::Walker::new(&robot, params, &scenario).unwrap();
    let mut turned = 0;
    for _ in 0..1500 {
        let d = walker.tick();
        let next = scenario.pose_at(d.t + params.tick);
        let (s, c) = next.yaw.sin_cos();
        let expect = nalgebra::Matrix4::new(
            c,
            -s,
            0.0,
            next.x, //
            s,
            c,
            0.0,
            next.y, //
            0.0,
            0.0,
            1.0,
            d.body_height, //
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let got = walker.state().world_from_body.to_homogeneous();
        assert!((got - expect).amax() < BODY_POSE_TOL, "t = {}: {got} vs {expect}", d.t);
        turned += usize::from(next.yaw.abs() > 0.1);
    }
    assert!(turned > 1000, "the body must have turned ({turned} ticks past 0.1 rad)");
}

#[test]
fn step_length_is_duty_factor_times_cycle_time_times_speed() {
    for kind in GaitKind::ALL {
        let p = WalkParams::for_speed(Gait::of(kind), 0.05);
        let expect = p.gait.duty_factor * p.cycle_time * 0.08;
        assert!((p.step_length(0.08) - expect).abs() <= 1e-15, "{kind:?}");
        assert!(p.step_length(0.0) == 0.0);
    }
}

#[test]
fn walk_numbers_that_are_not_positive_are_refused_by_name() {
    let base = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    for (name, bad) in [
        (
            "step height",
            WalkParams {
                step_height: -0.01,
                ..base
            },
        ),
        (
            "cycle time",
            WalkParams {
                cycle_time: -1.0,
                ..base
            },
        ),
        ("tick", WalkParams { tick: -1e-3, ..base }),
        ("tick", WalkParams { tick: 0.0, ..base }),
    ] {
        match bad.validate() {
            Err(WalkParamError::NotPositive { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected NotPositive, got {other:?}"),
        }
    }
    assert!(base.validate().is_ok());
}

/// A planted foot's motion in the world over its whole stance, m: the requirement
/// (1e-6 mm). The walk puts a foot stepping to a foothold on it to `FOOTHOLD_TOL`
/// (1e-12 m); the foot computed here again by std's trigonometry and the reported body
/// pose differs from the walk's by rounding, ~1e-16 m.
const PLANTED_TOL: f64 = 1e-9;
/// A swing foot against the swing path at the phase rule's progress, m: the resolved-rate
/// step leaves an error second order in the swing foot's motion per tick, ≈ |Δx|²/L. The
/// fastest swing here is the wave's cycloid (a 0.2 s swing of ~60 mm and 30 mm up: peaks
/// of ~0.5 m/s along and ~0.5 m/s up, 0.7 mm per tick), (0.7 mm)²/0.1 m ≈ 5 µm; 20 µm is
/// four times that, and forty times below the half-millimetre a swing a tick late was off.
const SWING_TRACK_TOL: f64 = 2e-5;
/// The reported swing target against the path written out here, m: the same formula,
/// evaluated with other roundings (sums of O(0.3 m) terms).
const SWING_TARGET_TOL: f64 = 1e-12;

/// The foot of `leg` in the world, by the closed-form FK written out from
/// `docs/theory/kinematics.md` (std's sine and cosine), through the reported body pose.
fn foot_by_hand(robot: &HexapodModel, leg: LegId, d: &TickData) -> Vector3<f64> {
    let rl = robot.leg(leg);
    let g = &rl.geometry;
    let q = d.q[leg];
    let (a1, a2, a3) = (q.x + g.offsets[0], q.y + g.offsets[1], q.z + g.offsets[2]);
    let rho = g.l1 + g.l2 * a2.cos() + g.l3 * (a2 + a3).cos();
    let foot_in_base = Vector3::new(
        a1.cos() * rho,
        a1.sin() * rho,
        g.r0 + g.l2 * a2.sin() + g.l3 * (a2 + a3).sin(),
    );
    (d.world_from_body * rl.body_from_leg_base * Point3::from(foot_in_base)).coords
}

/// The documented phase rule (`docs/theory/gaits.md`), written out: leg phase
/// p = frac(t/T + offset); within 1e-9 of 1 it is 0 (touching down); stance while
/// p < β + 1e-9, else swing with progress s = (p − β)/(1 − β). `None` for stance.
fn swing_progress_by_rule(beta: f64, offset: f64, t: f64, period: f64) -> Option<f64> {
    let mut p = (t / period + offset).rem_euclid(1.0);
    if p > 1.0 - 1e-9 {
        p = 0.0;
    }
    (p >= beta + 1e-9).then(|| (p - beta) / (1.0 - beta))
}

/// The swing profile (u along the step, w up) of `docs/theory/gaits.md`, written out.
fn profile_by_hand(path: SwingPath, s: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    match path {
        SwingPath::Ellipse => ((1.0 - (PI * s).cos()) / 2.0, (PI * s).sin()),
        SwingPath::Bezier => (3.0 * s * s - 2.0 * s * s * s, 4.0 * s * (1.0 - s)),
        SwingPath::Cycloid => (
            s - (2.0 * PI * s).sin() / (2.0 * PI),
            (1.0 - (2.0 * PI * s).cos()) / 2.0,
        ),
    }
}

fn gait_kind() -> impl Strategy<Value = GaitKind> {
    prop::sample::select(GaitKind::ALL.to_vec())
}

fn swing_path() -> impl Strategy<Value = SwingPath> {
    prop::sample::select(SwingPath::ALL.to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Planted means planted: every foot flagged in contact stays where it was at the
    /// first tick of its stance, to 1e-9 m, by FK of the reported joint angles through the
    /// reported body pose (not the walker's own footholds), for any gait, swing shape,
    /// speed and yaw rate the walk accepts (no violation).
    #[test]
    fn planted_feet_do_not_move_in_the_world(
        kind in gait_kind(),
        swing in swing_path(),
        forward in 0.0..0.12f64,
        lateral in -0.03..0.03f64,
        yaw_rate in -0.3..0.3f64,
    ) {
        let robot = HexapodModel::default_robot();
        let cmd = BodyCommand { forward, lateral, yaw_rate };
        let mut params = WalkParams::for_scenario(Gait::of(kind), &Scenario::constant(cmd, 1.0).unwrap());
        params.swing = swing;
        // A cycle and a half: every leg has at least one whole stance.
        let scenario = Scenario::constant(cmd, 1.5 * params.cycle_time).unwrap();
        let mut samples = Vec::new();
        let report = run(&robot, params, &scenario, 1, |d| samples.push(*d)).unwrap();
        prop_assume!(report.violation_count == 0);
        let mut stances = 0;
        for leg in LegId::ALL {
            let mut anchor: Option<Vector3<f64>> = None;
            for d in &samples {
                if !d.contact[leg] {
                    anchor = None;
                    continue;
                }
                let f = foot_by_hand(&robot, leg, d);
                match anchor {
                    None => {
                        anchor = Some(f);
                        stances += 1;
                        prop_assert!(f.z.abs() <= PLANTED_TOL, "{leg} lands at z = {} m, t = {}", f.z, d.t);
                    }
                    Some(a) => prop_assert!(
                        (f - a).norm() <= PLANTED_TOL,
                        "{kind:?} {swing:?} {leg}: moved {} m in stance at t = {}", (f - a).norm(), d.t
                    ),
                }
            }
        }
        prop_assert!(stances >= 12);
    }
}

#[test]
fn flags_and_swing_paths_follow_the_phase_rule_to_the_tick() {
    let robot = HexapodModel::default_robot();
    for kind in GaitKind::ALL {
        for swing in SwingPath::ALL {
            let cmd = BodyCommand {
                forward: 0.05,
                lateral: 0.01,
                yaw_rate: 0.1,
            };
            let scenario = Scenario::constant(cmd, 5.0).unwrap();
            let mut params = WalkParams::for_scenario(Gait::of(kind), &scenario);
            params.swing = swing;
            // A cycle time that puts no phase boundary on a tick.
            params.cycle_time += 0.000_37;
            let mut samples = Vec::new();
            let report = run(&robot, params, &scenario, 1, |d| samples.push(*d)).unwrap();
            assert_eq!(report.violation_count, 0, "{kind:?} {swing:?}");
            let gait = Gait::of(kind);
            let (beta, period) = (gait.duty_factor, params.cycle_time);
            let mut swing_ticks = 0;
            for leg in LegId::ALL {
                let offset = gait.phase_offsets[leg];
                // Start-up: a leg caught mid-swing at t = 0 stands until its first stance.
                let mut waiting = swing_progress_by_rule(beta, offset, 0.0, period).is_some_and(|s| s > 1e-6);
                for (k, d) in samples.iter().enumerate() {
                    let s = swing_progress_by_rule(beta, offset, d.t, period);
                    waiting &= s.is_some();
                    let expect_contact = s.is_none() || waiting;
                    assert_eq!(d.contact[leg], expect_contact, "{kind:?} {leg} t = {}", d.t);
                    let Some(s) = s.filter(|_| !waiting) else { continue };
                    // The swing from the last stance foot to the next one (both by FK).
                    let Some(before) = samples[..k].iter().rev().find(|e| e.contact[leg]) else {
                        continue;
                    };
                    let Some(after) = samples[k..].iter().find(|e| e.contact[leg]) else {
                        continue;
                    };
                    let (p0, p1) = (foot_by_hand(&robot, leg, before), foot_by_hand(&robot, leg, after));
                    let (u, w) = profile_by_hand(swing, s);
                    let expect = p0 + (p1 - p0) * u + Vector3::z() * (params.step_height * w);
                    let target_off = (d.targets_in_world[leg] - expect).norm();
                    assert!(
                        target_off <= SWING_TARGET_TOL + 2.0 * PLANTED_TOL,
                        "{kind:?} {swing:?} {leg} t = {}: target {target_off} m off the path",
                        d.t
                    );
                    let foot_off = (foot_by_hand(&robot, leg, d) - expect).norm();
                    assert!(
                        foot_off <= SWING_TRACK_TOL,
                        "{kind:?} {swing:?} {leg} t = {}: foot {foot_off} m off the path",
                        d.t
                    );
                    swing_ticks += 1;
                }
            }
            assert!(
                swing_ticks > 1000,
                "{kind:?} {swing:?}: {swing_ticks} swing ticks checked"
            );
        }
    }
}

#[test]
fn ripple_is_the_textbook_gait() {
    // Ferrell 1995 (and mithi/hexapod): duty factor 2/3; on each side the legs lift off
    // rear, middle, front, a third of a cycle apart; the right side half a cycle after the
    // left. Measured from the contact flags of a walk.
    let (samples, _, params) = walk(GaitKind::Ripple, SwingPath::Ellipse, &forward(DEFAULT_SPEED, 12.0));
    let period = params.cycle_time;
    let dt = params.tick;
    let lift_offs = |leg: LegId| -> Vec<f64> {
        samples
            .windows(2)
            .filter(|w| w[0].contact[leg] && !w[1].contact[leg])
            .map(|w| w[1].t)
            .filter(|&t| t > period) // after the start-up transient
            .collect()
    };
    // One tick of rounding at each end of a stance, over the whole cycles measured.
    let first = (period / dt).round() as usize;
    let n = (4.0 * period / dt).round() as usize;
    for leg in LegId::ALL {
        let stance = samples[first..first + n].iter().filter(|d| d.contact[leg]).count();
        let duty = stance as f64 / n as f64;
        assert!(
            (duty - 2.0 / 3.0).abs() <= 8.0 * dt / (4.0 * period),
            "{leg}: duty {duty}"
        );
    }
    let t_lr = lift_offs(LegId::LeftRear)[0];
    let phase_after = |leg: LegId| {
        let t = lift_offs(leg).into_iter().find(|&t| t >= t_lr - 1e-9).unwrap();
        ((t - t_lr) / period).rem_euclid(1.0)
    };
    for (leg, expect) in [
        (LegId::LeftMiddle, 1.0 / 3.0),
        (LegId::LeftFront, 2.0 / 3.0),
        (LegId::RightRear, 1.0 / 2.0),
        (LegId::RightMiddle, 5.0 / 6.0),
        (LegId::RightFront, 1.0 / 6.0),
    ] {
        let got = phase_after(leg);
        assert!(
            (got - expect).abs() <= dt / period + 1e-9,
            "{leg}: lifts off {got} of a cycle after lr, expected {expect}"
        );
    }
}

/// The body's pose against the composition written out by hand, m or rad: products of a
/// few O(1) numbers with std's trigonometry against the library's.
const BODY_OFFSET_TOL: f64 = 1e-12;

/// The heading frame T(x, y, h)·Rz(ψ) composed with the offset T(t)·Rz(yaw)·Ry(pitch)·Rx(roll),
/// every rotation written out.
fn body_by_hand(d: &TickData, standing_height: f64) -> nalgebra::Matrix4<f64> {
    let rz = |a: f64| nalgebra::Matrix3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0);
    let ry = |a: f64| nalgebra::Matrix3::new(a.cos(), 0.0, a.sin(), 0.0, 1.0, 0.0, -a.sin(), 0.0, a.cos());
    let rx = |a: f64| nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos());
    let o = &d.body_offset;
    let heading = rz(d.body.yaw);
    let r = heading * rz(o.yaw) * ry(o.pitch) * rx(o.roll);
    let p = Vector3::new(d.body.x, d.body.y, standing_height) + heading * o.translation;
    let mut m = nalgebra::Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
    m
}

#[test]
fn a_body_offset_and_attitude_can_be_walked_with_the_feet_planted() {
    use hexabot::hexapod::body_pose::BodyPose;
    use hexabot::hexapod::body_trajectory::BodyTarget;
    // The example: walk forward while lowering the body 20 mm and pitching it 5°
    // nose-down (over the first 2 s), then turning with the body shifted 10 mm left,
    // rolled 3° and yawed 4° from the heading.
    let robot = HexapodModel::default_robot();
    let low = BodyPose {
        translation: Vector3::new(0.0, 0.0, -0.020),
        pitch: 5f64.to_radians(),
        ..Default::default()
    };
    let shifted = BodyPose {
        translation: Vector3::new(0.005, 0.010, -0.020),
        roll: 3f64.to_radians(),
        pitch: 5f64.to_radians(),
        yaw: 4f64.to_radians(),
    };
    let fwd = BodyCommand {
        forward: 0.05,
        ..Default::default()
    };
    let turn = BodyCommand {
        forward: 0.04,
        lateral: 0.0,
        yaw_rate: 0.15,
    };
    let scenario = Scenario::new(vec![
        Segment {
            duration: 4.0,
            command: fwd,
        },
        Segment {
            duration: 4.0,
            command: turn,
        },
    ])
    .unwrap()
    .with_body(vec![
        BodyTarget { pose: low, ramp: 2.0 },
        BodyTarget {
            pose: shifted,
            ramp: 1.5,
        },
    ])
    .unwrap();
    for kind in GaitKind::ALL {
        let params = WalkParams::for_scenario(Gait::of(kind), &scenario);
        let mut samples = Vec::new();
        let report = run(&robot, params, &scenario, 5, |d| samples.push(*d)).unwrap();
        assert_eq!(report.violation_count, 0, "{kind:?}: {:?}", report.violations);
        let h = robot.body_height();
        for d in &samples {
            let got = d.world_from_body.to_homogeneous();
            assert!(
                (got - body_by_hand(d, h)).amax() < BODY_OFFSET_TOL,
                "{kind:?} t = {}",
                d.t
            );
            assert!((d.body_height - (h + d.body_offset.translation.z)).abs() < BODY_OFFSET_TOL);
        }
        // Each segment's target held once its ramp is over; standing at the start.
        let at = |t: f64| samples.iter().find(|d| (d.t - t).abs() < 1e-9).unwrap().body_offset;
        assert_eq!(at(0.0), BodyPose::default());
        assert_eq!(at(3.0), low);
        assert_eq!(at(7.0), shifted);
        // Planted feet hold through the moving body.
        for leg in LegId::ALL {
            let mut anchor: Option<Vector3<f64>> = None;
            for d in &samples {
                if !d.contact[leg] {
                    anchor = None;
                    continue;
                }
                let f = foot_by_hand(&robot, leg, d);
                let a = *anchor.get_or_insert(f);
                assert!(
                    (f - a).norm() <= PLANTED_TOL,
                    "{kind:?} {leg} t = {}: moved {} m",
                    d.t,
                    (f - a).norm()
                );
            }
        }
    }
}

/// The ramp's smoothness near its ends: the quintic smoothstep rises as 10u³, so over δ
/// from a segment's start the offset moves by at most 10 (δ/ramp)³·|Δ| (and the same
/// before the ramp's end); a ramp with a jump in velocity would move by ~δ/ramp·|Δ|.
#[test]
fn the_body_offset_ramps_with_zero_velocity_and_acceleration_at_its_ends() {
    use hexabot::hexapod::body_pose::BodyPose;
    use hexabot::hexapod::body_trajectory::BodyTarget;
    let target = BodyPose {
        translation: Vector3::new(0.0, 0.0, -0.02),
        pitch: 0.1,
        ..Default::default()
    };
    let still = BodyCommand::default();
    let scenario = Scenario::new(vec![
        Segment {
            duration: 2.0,
            command: still,
        },
        Segment {
            duration: 2.0,
            command: still,
        },
    ])
    .unwrap()
    .with_body(vec![
        BodyTarget {
            pose: target,
            ramp: 1.0,
        },
        BodyTarget {
            pose: BodyPose::default(),
            ramp: 2.0,
        },
    ])
    .unwrap();
    let z = |t: f64| scenario.body_pose_at(t).translation.z;
    for (t0, ramp, sign) in [(0.0, 1.0, 1.0), (1.0, 1.0, -1.0), (2.0, 2.0, 1.0), (4.0, 2.0, -1.0)] {
        for delta in [1e-3, 1e-2] {
            let moved = (z(t0 + sign * delta) - z(t0)).abs();
            let bound = 10.0 * (delta / ramp).powi(3) * 0.02 * (1.0 + 1e-9);
            assert!(moved <= bound, "t0 = {t0}, δ = {delta}: moved {moved} m > {bound} m");
        }
    }
    // Half-way through a ramp, half-way between the two targets (σ(½) = ½).
    assert!((z(0.5) + 0.01).abs() < 1e-15 && (z(3.0) + 0.01).abs() < 1e-15);
    // A ramp longer than its segment, a tilt beyond 60°, a non-finite offset: refused.
    let one = Scenario::constant(still, 1.0).unwrap();
    for bad in [
        BodyTarget {
            pose: target,
            ramp: 1.5,
        },
        BodyTarget {
            pose: BodyPose { roll: 1.1, ..target },
            ramp: 1.0,
        },
        BodyTarget {
            pose: BodyPose {
                translation: Vector3::new(f64::NAN, 0.0, 0.0),
                ..target
            },
            ramp: 1.0,
        },
    ] {
        assert!(one.clone().with_body(vec![bad]).is_err(), "{bad:?}");
    }
}

#[test]
fn an_infeasible_body_offset_is_caught_with_time_and_leg() {
    use hexabot::hexapod::body_pose::BodyPose;
    use hexabot::hexapod::body_trajectory::BodyTarget;
    let robot = HexapodModel::default_robot();
    // Raising the body 120 mm: the femur joints end 240 mm over the feet, beyond the
    // legs' reach L2 + L3 = 230 mm.
    let up = BodyPose {
        translation: Vector3::new(0.0, 0.0, 0.120),
        ..Default::default()
    };
    let scenario = forward(0.05, 4.0)
        .with_body(vec![BodyTarget { pose: up, ramp: 4.0 }])
        .unwrap();
    let params = WalkParams::for_scenario(Gait::of(GaitKind::Tripod), &scenario);
    let report = run(&robot, params, &scenario, 10, |_| {}).unwrap();
    assert!(report.violation_count > 0);
    let first = report.violations[0];
    assert!(first.t > 0.5 && first.t < 4.0, "{first:?}");
}
