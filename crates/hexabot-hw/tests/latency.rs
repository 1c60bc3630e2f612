//! The latency of a live command change, measured on the dry run's log (the CSV the drive
//! writes, parsed back): from the change to the first frame that differs from standing,
//! and to the first whose pulses differ by more than a pulse's rounding.
//!
//! Independent sources: the frame clock (a source polls its input at each frame's time,
//! so the first frame at or after the change is the first to follow it), and a closed
//! form for the pulses: from standing, a forward command ramps the body's speed at the
//! acceleration limit a, so after τ seconds the body has moved at least ½·a·(τ − dt)²
//! (dt one tick); a middle leg's planted foot then sits that far along the body's x axis,
//! perpendicular to the leg, and its coxa has turned by atan(d/ρ) (ρ the foot's distance
//! from the coxa axis). Its pulse has moved by more than 1 µs once that angle times
//! |µs per rad| reaches 2.5 (two roundings of half a µs each cannot hide it).

use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::live::{LiveCommand, LiveLimits};
use hexabot::{HexapodModel, LegId};
use hexabot_hw::calibration::{nominal_servos, Calibration, NOMINAL_US_PER_RAD};
use hexabot_hw::drive::{
    drive, mid_range_pose, CommandInput, DriveSettings, End, LiveSource, MotionSource, SourceFrame, Unpaced,
};
use hexabot_hw::output::dry_run::DryRun;
use proptest::prelude::*;

/// The command's defaults: 1 kHz ticks, 20 a frame, 50 Hz frames.
const TICK: f64 = 0.001;
const TICKS_PER_FRAME: u64 = 20;
const FRAME: f64 = TICK * TICKS_PER_FRAME as f64;
/// A pulse is rounded to 1 µs, so two frames of one pose may differ by one step.
const SAME_POSE_US: f64 = 1.0;
/// Frame times are k·T in the log, read back from shortest round-trip decimals.
const TIME_TOL: f64 = 1e-9;

/// Standing until `change_at` (the source's clock, s), then full speed forward.
struct StepCommand {
    change_at: f64,
    speed: f64,
}

impl CommandInput for StepCommand {
    fn poll(&mut self, t: f64) -> Option<LiveCommand> {
        let mut c = LiveCommand::default();
        if t >= self.change_at {
            c.velocity = BodyCommand {
                forward: self.speed,
                ..Default::default()
            };
        }
        Some(c)
    }
}

/// A source's first `n` frames, then the end (the drive's joint ramp to standing).
struct Take<S>(S, u64);

impl<S: MotionSource> MotionSource for Take<S> {
    fn next_frame(&mut self) -> Option<SourceFrame> {
        self.1 = self.1.checked_sub(1)?;
        self.0.next_frame()
    }
}

/// The dry run's rows (t, 18 angles, 18 pulses) of a drive that stands still, then walks
/// on a command given at `change_at` (s, the source's clock) for `walk_for` s, then ramps
/// back; and the time the source's clock starts in the log (the start ramp's end).
fn log_of(change_at: f64, walk_for: f64) -> (Vec<Vec<f64>>, f64) {
    let robot = HexapodModel::default_robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    let limits = LiveLimits::default();
    let input = StepCommand {
        change_at,
        speed: limits.max_speed,
    };
    let live = LiveSource::new(&robot, limits, TICK, TICKS_PER_FRAME, 0.5, input).unwrap();
    let mut source = Take(live, ((change_at + walk_for) / FRAME) as u64 + 1);
    let settings = DriveSettings {
        frame_period: FRAME,
        ramp_rate: 30f64.to_radians(),
        start: mid_range_pose(&robot),
    };
    let mut log = DryRun::new(Vec::new());
    let report = drive(&robot, &cal, &mut log, &mut source, &settings, &mut Unpaced, &|| 0).unwrap();
    assert_eq!(report.end, End::Finished);
    let text = String::from_utf8(log.into_inner()).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    // the source's frame k is sent at the start ramp's end + k·T
    let clock_start = report.phase_frames[0].saturating_sub(1) as f64 * FRAME;
    (rows, clock_start)
}

/// The first row after `from` (s) that differs from `standing` by the test.
fn first_after(rows: &[Vec<f64>], from: f64, differs: impl Fn(&[f64]) -> bool) -> Option<f64> {
    rows.iter()
        .find(|r| r[0] >= from - TIME_TOL && differs(r))
        .map(|r| r[0])
}

/// The closed form's bound (module documentation) on the time from the first moving frame
/// to a pulse moved by more than 1 µs, s.
fn pulse_bound(robot: &HexapodModel, limits: &LiveLimits) -> f64 {
    let q = robot.standing_state().q;
    let rho = [LegId::LeftMiddle, LegId::RightMiddle]
        .iter()
        .map(|&l| robot.leg(l).geometry.foot_position(&q[l]).xy().norm())
        .fold(0.0, f64::max);
    let travel = (2.5 / NOMINAL_US_PER_RAD).tan() * rho; // body travel that turns a coxa 2.5 µs
    TICK + (2.0 * travel / limits.accel).sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// The first changed frame is the first frame due at or after the change (a wait of
    /// less than one frame), and the pulses follow within the closed form's bound.
    #[test]
    fn a_command_change_reaches_the_next_frame_and_the_pulses_within_the_ramps_bound(
        change_at in 0.3f64..1.3,
    ) {
        let robot = HexapodModel::default_robot();
        let limits = LiveLimits::default();
        let (rows, clock_start) = log_of(change_at, 0.3);
        let change = clock_start + change_at; // in the log's time
        let standing = rows.iter().rev().find(|r| r[0] <= change - FRAME).unwrap().clone();
        // 1. the frame clock: the first frame at or after the change moves
        let first = first_after(&rows, change - FRAME, |r| r[1..19] != standing[1..19]).unwrap();
        let due = clock_start + (change_at / FRAME - TIME_TOL).ceil() * FRAME;
        prop_assert!((first - due).abs() <= TIME_TOL, "first changed frame at {} s, due at {} s", first, due);
        prop_assert!(first - change < FRAME + TIME_TOL);
        // 2. the pulses: some pulse off standing's by more than a rounding step
        let visible = first_after(&rows, change, |r| {
            (19..37).any(|k| (r[k] - standing[k]).abs() > SAME_POSE_US)
        })
        .unwrap();
        let tau = pulse_bound(&robot, &limits);
        prop_assert!(tau < limits.max_speed / limits.accel, "still ramping");
        prop_assert!(
            visible - change <= tau + FRAME + TIME_TOL,
            "pulses changed {} s after the command; the bound is {} s", visible - change, tau + FRAME
        );
    }
}

/// The figure of the guide: the same measurement at one change time, printed.
#[test]
fn latency_figure_on_the_dry_run() {
    let change_at = 1.0 + 0.5 * FRAME; // half-way between two frames
    let (rows, clock_start) = log_of(change_at, 0.3);
    let change = clock_start + change_at;
    let standing = rows.iter().rev().find(|r| r[0] <= change - FRAME).unwrap().clone();
    let first = first_after(&rows, change - FRAME, |r| r[1..19] != standing[1..19]).unwrap();
    let visible = first_after(&rows, change, |r| {
        (19..37).any(|k| (r[k] - standing[k]).abs() > SAME_POSE_US)
    })
    .unwrap();
    let bound = pulse_bound(&HexapodModel::default_robot(), &LiveLimits::default()) + FRAME;
    eprintln!(
        "dry-run latency, command given half-way between frames: first changed frame after {:.1} ms, first pulse change > 1 us after {:.1} ms, bound {:.1} ms (50 Hz frames, 1 kHz ticks, 0.2 m/s² ramp)",
        (first - change) * 1e3,
        (visible - change) * 1e3,
        bound * 1e3
    );
    assert!((first - change - 0.5 * FRAME).abs() <= TIME_TOL);
}
