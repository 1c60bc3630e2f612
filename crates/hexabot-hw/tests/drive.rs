//! The drive's safety rules, each on a recording output: the start ramp bounded in joint
//! speed and ending standing, a failing frame not sent (the servos hold the last good
//! pose, no release), a stop request walking to standing then releasing, a second stop
//! releasing at once; and the scenario's frames equal to the walk's own samples.

use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::walk::{self, WalkParams};
use hexabot::{HexapodModel, LegId, PerLeg};
use hexabot_hw::calibration::{nominal_servos, Calibration};
use hexabot_hw::drive::ramp::PEAK_SLOPE;
use hexabot_hw::drive::{
    drive, mid_range_pose, DriveSettings, End, Fault, MotionSource, ScenarioSource, SourceFrame, Unpaced,
};
use hexabot_hw::output::{Frame, ServoOutput};
use nalgebra::Vector3;
use std::cell::Cell;

mod common;
use common::Recorder;

/// Frames given in a list.
struct Listed(std::vec::IntoIter<SourceFrame>);

impl MotionSource for Listed {
    fn next_frame(&mut self) -> Option<SourceFrame> {
        self.0.next()
    }
}

fn listed(q: Vec<PerLeg<Vector3<f64>>>) -> Listed {
    Listed(
        q.into_iter()
            .map(|q| SourceFrame { q, violation: None })
            .collect::<Vec<_>>()
            .into_iter(),
    )
}

const DT: f64 = 0.02; // 50 Hz
const RAMP_RATE: f64 = 0.5; // rad/s
/// A ramp step is bounded by ω·Δt up to the rounding of q₀ + s·Δq (a few ulps of 3 rad).
const STEP_ROUNDING: f64 = 1e-12;

fn setup() -> (HexapodModel, Calibration) {
    let robot = HexapodModel::default_robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    (robot, cal)
}

fn largest_step(a: &PerLeg<Vector3<f64>>, b: &PerLeg<Vector3<f64>>) -> f64 {
    LegId::ALL.iter().map(|&l| (a[l] - b[l]).amax()).fold(0.0, f64::max)
}

#[test]
fn the_start_ramp_reaches_standing_without_a_jump() {
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    // Start with every coxa at +50° and every femur up at 60°: far from standing.
    let mut start = standing;
    for l in LegId::ALL {
        start[l].x = 50f64.to_radians();
        start[l].y = 60f64.to_radians();
    }
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start,
    };
    let mut out = Recorder::default();
    let report = drive(
        &robot,
        &cal,
        &mut out,
        &mut listed(vec![]),
        &settings,
        &mut Unpaced,
        &|| 0,
    )
    .unwrap();
    assert_eq!(report.end, End::Finished);
    // Its duration by the closed form: T = 15/8 · max|Δq| / ω.
    let largest = largest_step(&start, &standing);
    assert!((report.start_ramp - PEAK_SLOPE * largest / RAMP_RATE).abs() < 1e-12);
    let f = &out.frames;
    assert_eq!(f[0].q, start, "the first frame is the start pose: no jump");
    assert_eq!(
        f[report.phase_frames[0] as usize - 1].q,
        standing,
        "the ramp ends standing"
    );
    for w in f.windows(2) {
        let step = largest_step(&w[0].q, &w[1].q);
        assert!(step <= RAMP_RATE * DT + STEP_ROUNDING, "a step of {step} rad in {DT} s");
    }
    // the speed reaches its bound in the middle (the bound is not loose by more than a frame's worth)
    let peak = f.windows(2).map(|w| largest_step(&w[0].q, &w[1].q)).fold(0.0, f64::max);
    assert!(peak > 0.95 * RAMP_RATE * DT, "peak step {peak}");
    assert!(out.released_after.is_empty(), "a finished drive holds the servos");
}

#[test]
fn a_start_ramp_through_a_singularity_margin_stops_before_it() {
    // Every femur at its lower limit (−60°) with the knee at standing: on the way up the
    // foot passes under the hip, inside the 20 mm margin around the coxa axis.
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let mut start = standing;
    for l in LegId::ALL {
        start[l].y = -60f64.to_radians();
    }
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start,
    };
    let mut out = Recorder::default();
    let report = drive(
        &robot,
        &cal,
        &mut out,
        &mut listed(vec![]),
        &settings,
        &mut Unpaced,
        &|| 0,
    )
    .unwrap();
    let End::Refused {
        phase: "start",
        fault: Fault::NearSingular { margin, .. },
        ..
    } = report.end
    else {
        panic!("{:?}", report.end)
    };
    assert_eq!(margin, robot.limits().singularity.coxa_distance);
    // every frame sent keeps the foot outside the margin: its distance from the hip axis
    // is hypot(x, y) of the foot by FK in the leg's base frame
    assert!(!out.frames.is_empty());
    for f in &out.frames {
        for l in LegId::ALL {
            let foot = robot.leg(l).geometry.foot_position(&f.q[l]);
            assert!(foot.x.hypot(foot.y) > margin, "{l} at {} s", f.t);
        }
    }
    assert!(out.released_after.is_empty());
}

#[test]
fn a_frame_beyond_a_joint_limit_is_not_sent_and_the_robot_holds() {
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let mut bad = standing;
    bad[LegId::RightMiddle].z = -165f64.to_radians(); // below the tibia's −160°
    let mut nudged = standing;
    nudged[LegId::LeftFront].x += 0.01;
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start: standing,
    };
    let mut out = Recorder::default();
    let mut source = listed(vec![standing, nudged, bad, standing]);
    let report = drive(&robot, &cal, &mut out, &mut source, &settings, &mut Unpaced, &|| 0).unwrap();
    match report.end {
        End::Refused {
            phase: "motion",
            fault: Fault::JointLimit { leg, q, .. },
            ..
        } => {
            assert_eq!(leg, LegId::RightMiddle);
            assert_eq!(q, -165f64.to_radians());
        }
        e => panic!("{e:?}"),
    }
    assert_eq!(
        out.frames.last().unwrap().q,
        nudged,
        "the last frame sent is the last good one"
    );
    assert_eq!(report.last, nudged);
    assert!(out.released_after.is_empty(), "refused: the servos hold, not released");
}

#[test]
fn a_frame_faster_than_the_joint_rate_limit_is_not_sent() {
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let limit = robot.limits().joint_rate.x; // 8 rad/s: 0.16 rad per 20 ms frame
    let mut jump = standing;
    jump[LegId::LeftMiddle].x += 1.01 * limit * DT;
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start: standing,
    };
    let mut out = Recorder::default();
    let report = drive(
        &robot,
        &cal,
        &mut out,
        &mut listed(vec![standing, jump]),
        &settings,
        &mut Unpaced,
        &|| 0,
    )
    .unwrap();
    match report.end {
        End::Refused {
            fault: Fault::JointRate { leg, rate, .. },
            ..
        } => {
            assert_eq!(leg, LegId::LeftMiddle);
            assert!((rate - 1.01 * limit).abs() < 1e-9);
        }
        e => panic!("{e:?}"),
    }
    assert_eq!(out.frames.last().unwrap().q, standing);
}

#[test]
fn a_frame_the_walk_found_infeasible_is_not_sent() {
    // 0.4 m/s with a 1 s cycle: steps of 0.2 m, beyond the legs' reach (as walk_cli's
    // infeasible walk).
    let (robot, cal) = setup();
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.4,
            ..Default::default()
        },
        2.0,
    )
    .unwrap();
    let mut params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.4);
    params.cycle_time = 1.0;
    let mut source = ScenarioSource::new(&robot, params, &scenario, 20).unwrap();
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start: robot.standing_state().q,
    };
    let mut out = Recorder::default();
    let report = drive(&robot, &cal, &mut out, &mut source, &settings, &mut Unpaced, &|| 0).unwrap();
    let End::Refused { fault, phase, .. } = report.end else {
        panic!("{:?}", report.end)
    };
    assert_eq!(phase, "motion");
    // the walk's own first violation, found by the library's walk::run on the same walk
    let mut first = None;
    walk::run(&robot, params, &scenario, 1, |d| {
        if first.is_none() {
            first = d.violations().next().copied();
        }
    })
    .unwrap();
    assert_eq!(fault, Fault::Planned(first.unwrap()));
    assert!(out.released_after.is_empty());
}

#[test]
fn a_stop_request_walks_to_standing_then_releases() {
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.05,
            ..Default::default()
        },
        10.0,
    )
    .unwrap();
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    let source = ScenarioSource::new(&robot, params, &scenario, 20).unwrap();
    // a stop request after 40 walk frames (0.8 s into the walk)
    struct Counting<'a>(ScenarioSource<'a>, &'a Cell<u32>);
    impl MotionSource for Counting<'_> {
        fn next_frame(&mut self) -> Option<SourceFrame> {
            self.1.set(self.1.get() + 1);
            self.0.next_frame()
        }
    }
    let pulled = Cell::new(0);
    let mut counting = Counting(source, &pulled);
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start: standing,
    };
    let mut out = Recorder::default();
    let stops = || u32::from(pulled.get() > 40);
    let report = drive(&robot, &cal, &mut out, &mut counting, &settings, &mut Unpaced, &stops).unwrap();
    assert_eq!(report.end, End::Stopped);
    assert!(report.phase_frames[1] <= 41, "no walk frame after the stop request");
    assert_eq!(out.frames.last().unwrap().q, standing, "ends standing");
    assert_eq!(
        out.released_after,
        vec![out.frames.len()],
        "released once, after the last frame"
    );
    let stop_from = (report.phase_frames[0] + report.phase_frames[1]) as usize - 1;
    for w in out.frames[stop_from..].windows(2) {
        assert!(largest_step(&w[0].q, &w[1].q) <= RAMP_RATE * DT + STEP_ROUNDING);
    }
}

#[test]
fn a_second_stop_request_releases_at_once() {
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let mut away = standing;
    for l in LegId::ALL {
        away[l].x += 0.3; // far enough for a stop ramp of many frames
    }
    // frames walking slowly to `away`, then a stop; a second stop 5 ramp frames later
    let walk: Vec<_> = (0..=60)
        .map(|k| PerLeg::from_fn(|l| standing[l] + (away[l] - standing[l]) * (k as f64 / 60.0)))
        .collect();
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start: standing,
    };
    let mut out = Recorder::default();
    let sent = Cell::new(0usize);
    struct Spy<'a>(Recorder, &'a Cell<usize>);
    impl ServoOutput for Spy<'_> {
        fn write_frame(&mut self, f: &Frame) -> std::io::Result<()> {
            self.1.set(self.1.get() + 1);
            self.0.write_frame(f)
        }
        fn release(&mut self) -> std::io::Result<()> {
            self.0.release()
        }
    }
    let mut spy = Spy(std::mem::take(&mut out), &sent);
    let ramp_frames = (hexabot_hw::drive::ramp::MIN_DURATION / DT).ceil() as usize + 1;
    let stop_at = ramp_frames + 60;
    let stops = || match sent.get() {
        n if n < stop_at => 0,
        n if n < stop_at + 5 => 1,
        _ => 2,
    };
    let report = drive(
        &robot,
        &cal,
        &mut spy,
        &mut listed(walk),
        &settings,
        &mut Unpaced,
        &stops,
    )
    .unwrap();
    assert_eq!(report.end, End::StoppedAtOnce);
    assert_eq!(spy.0.frames.len(), stop_at + 5);
    assert_eq!(spy.0.released_after, vec![stop_at + 5]);
    assert_ne!(
        spy.0.frames.last().unwrap().q,
        standing,
        "released on the way, not standing yet"
    );
}

#[test]
fn the_scenario_frames_are_the_walks_samples_at_the_frame_rate() {
    let (robot, _) = setup();
    let scenario = Scenario::constant(
        BodyCommand {
            forward: 0.05,
            yaw_rate: 0.2,
            ..Default::default()
        },
        3.0,
    )
    .unwrap();
    let params = WalkParams::for_speed(Gait::of(GaitKind::Ripple), 0.05);
    let mut samples = Vec::new();
    walk::run(&robot, params, &scenario, 0, |d| samples.push(d.q)).unwrap();
    let mut source = ScenarioSource::new(&robot, params, &scenario, 20).unwrap();
    let mut k = 0;
    while let Some(f) = source.next_frame() {
        assert_eq!(f.q, samples[20 * k], "frame {k}");
        assert!(f.violation.is_none());
        k += 1;
    }
    assert_eq!(k, 3 * 50 + 1);
}

#[test]
fn the_mid_range_pose_is_the_middle_of_every_joints_limits() {
    let (robot, _) = setup();
    let q = mid_range_pose(&robot);
    // the default robot's limits: [−60, 60], [−60, 90], [−160, −20] deg
    for l in LegId::ALL {
        let want = Vector3::new(0.0, 15f64.to_radians(), -90f64.to_radians());
        assert!((q[l] - want).amax() < 1e-15);
    }
}

/// How late the first frame that reflects a command change may come: the next frame
/// boundary, one frame period after the change at most.
const CHANGE_LATENCY_BOUND: f64 = DT;

#[test]
fn a_command_change_reaches_the_frames_within_one_frame() {
    // The same walk with and without a turn from t = 2 s: the first frame that differs
    // comes at most one frame after the change. (A scenario is a planned motion: the
    // walker plans each landing half a stance ahead, so a planned change may show before
    // its time; the figure printed says how early.)
    let (robot, _) = setup();
    let forward = BodyCommand {
        forward: 0.05,
        ..Default::default()
    };
    let turning = BodyCommand {
        yaw_rate: 0.3,
        ..forward
    };
    let change = 2.0;
    let straight = Scenario::constant(forward, 4.0).unwrap();
    let turn = Scenario::new(vec![
        hexabot::hexapod::body_trajectory::Segment {
            duration: change,
            command: forward,
        },
        hexabot::hexapod::body_trajectory::Segment {
            duration: 2.0,
            command: turning,
        },
    ])
    .unwrap();
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    let mut a = ScenarioSource::new(&robot, params, &straight, 20).unwrap();
    let mut b = ScenarioSource::new(&robot, params, &turn, 20).unwrap();
    let mut k = 0;
    let first = loop {
        let (fa, fb) = (a.next_frame().unwrap(), b.next_frame().unwrap());
        if fa.q != fb.q {
            break k as f64 * DT;
        }
        k += 1;
    };
    println!(
        "command change at {change} s: first changed frame at {first:.2} s ({:+.0} ms)",
        (first - change) * 1e3
    );
    assert!(
        first <= change + CHANGE_LATENCY_BOUND,
        "first changed frame at {first} s"
    );
}

#[test]
fn a_second_stop_request_during_the_start_ramp_releases_at_once() {
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let mut start = standing;
    for l in LegId::ALL {
        start[l].x = 50f64.to_radians(); // a start ramp of many frames
    }
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start,
    };
    let sent = Cell::new(0usize);
    struct Counting<'a>(Recorder, &'a Cell<usize>);
    impl ServoOutput for Counting<'_> {
        fn write_frame(&mut self, f: &Frame) -> std::io::Result<()> {
            self.1.set(self.1.get() + 1);
            self.0.write_frame(f)
        }
        fn release(&mut self) -> std::io::Result<()> {
            self.0.release()
        }
    }
    let mut out = Counting(Recorder::default(), &sent);
    // one stop after 3 frames (the ramp goes on), a second after 6
    let stops = || match sent.get() {
        n if n < 3 => 0,
        n if n < 6 => 1,
        _ => 2,
    };
    let report = drive(
        &robot,
        &cal,
        &mut out,
        &mut listed(vec![standing]),
        &settings,
        &mut Unpaced,
        &stops,
    )
    .unwrap();
    assert_eq!(report.end, End::StoppedAtOnce);
    assert_eq!(out.0.frames.len(), 6, "the ramp went on after the first stop only");
    assert_eq!(out.0.released_after, vec![6]);
}

#[test]
fn the_dry_run_log_ends_with_a_release_row_of_zero_pulses() {
    use hexabot_hw::output::dry_run::DryRun;
    let (robot, cal) = setup();
    let standing = robot.standing_state().q;
    let settings = DriveSettings {
        frame_period: DT,
        ramp_rate: RAMP_RATE,
        start: mid_range_pose(&robot),
    };
    let mut log = DryRun::new(Vec::new());
    let report = drive(
        &robot,
        &cal,
        &mut log,
        &mut listed(vec![standing; 10]),
        &settings,
        &mut Unpaced,
        &|| 1,
    )
    .unwrap();
    assert_eq!(report.end, End::Stopped);
    let text = String::from_utf8(log.into_inner()).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len() as u64, report.frames + 1, "every frame, then the release");
    let (release, last) = (&rows[rows.len() - 1], &rows[rows.len() - 2]);
    // the release row: the last frame's time and angles, every pulse 0
    assert_eq!(release[..19], last[..19]);
    assert!(release[19..].iter().all(|&p| p == 0.0), "{release:?}");
    assert!(last[19..].iter().all(|&p| p > 0.0));
    // the last frame sent is standing, bit for bit (shortest round-trip decimals)
    for (i, l) in LegId::ALL.iter().enumerate() {
        for j in 0..3 {
            assert_eq!(last[1 + 3 * i + j], standing[*l][j]);
        }
    }
}
