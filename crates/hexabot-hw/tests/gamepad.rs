//! The gamepad's mapping to the live command, against the mapping written out by hand
//! (the dead zone's linear law, the unit-circle clamp, the button table of
//! `docs/guide/servos.md`), the engine's own limits check (every stick position gives a
//! command the engine accepts), and a drive on scripted pad events: a disconnect stops
//! and holds at once, Select walks to standing and releases.

use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::live::{LiveEngine, LiveLimits};
use hexabot::hexapod::walk::WalkParams;
use hexabot::HexapodModel;
use hexabot_hw::calibration::{nominal_servos, Calibration};
use hexabot_hw::drive::gamepad::{PadRequest, DEAD_ZONE, HEIGHT_STEP, TILT_STEP};
use hexabot_hw::drive::{
    drive, CommandInput, DriveSettings, End, LiveSource, MotionSource, PadAxis, PadButton, PadEvent, PadEvents,
    PadInput, PadMapping, Unpaced,
};
use proptest::prelude::*;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicU32, Ordering};

mod common;
use common::Recorder;

/// The dead zone's law (v − d)/(1 − d) and the scaling by the top speed are a few
/// roundings each: a few ulps of 0.1 m/s.
const LAW_TOL: f64 = 1e-15;

fn connected() -> PadMapping {
    let mut m = PadMapping::new(LiveLimits::default(), DEAD_ZONE).unwrap();
    assert_eq!(m.apply(PadEvent::Connected), PadRequest::None);
    m
}

fn stick(m: &mut PadMapping, x: f64, y: f64) -> BodyCommand {
    m.apply(PadEvent::Axis(PadAxis::LeftX, x));
    m.apply(PadEvent::Axis(PadAxis::LeftY, y));
    m.command().velocity
}

#[test]
fn inside_the_dead_zone_the_sticks_command_nothing() {
    let mut m = connected();
    for (x, y) in [
        (0.0, 0.0),
        (DEAD_ZONE, 0.0),
        (0.0, -DEAD_ZONE),
        (0.1, -0.1),
        (-DEAD_ZONE, DEAD_ZONE),
    ] {
        assert_eq!(stick(&mut m, x, y), BodyCommand::default(), "({x}, {y})");
    }
    m.apply(PadEvent::Axis(PadAxis::RightX, -DEAD_ZONE));
    assert_eq!(m.command().velocity.yaw_rate, 0.0);
}

#[test]
fn outside_the_dead_zone_the_axis_rises_linearly_to_the_limits() {
    let limits = LiveLimits::default();
    let mut m = connected();
    // up = forward, at the end of travel the top speed
    let v = stick(&mut m, 0.0, 1.0);
    assert_eq!((v.forward, v.lateral, v.yaw_rate), (limits.max_speed, 0.0, 0.0));
    // half-way between the dead zone's edge and the end: half the top speed
    let half = (1.0 + DEAD_ZONE) / 2.0;
    let v = stick(&mut m, 0.0, -half);
    assert!((v.forward + 0.5 * limits.max_speed).abs() <= LAW_TOL, "{v:?}");
    // stick left = walk to the left (positive lateral)
    let v = stick(&mut m, -half, 0.0);
    assert!((v.lateral - 0.5 * limits.max_speed).abs() <= LAW_TOL, "{v:?}");
    assert_eq!(v.forward, 0.0);
    // right stick right = turn clockwise (negative yaw rate)
    stick(&mut m, 0.0, 0.0);
    m.apply(PadEvent::Axis(PadAxis::RightX, 1.0));
    assert_eq!(m.command().velocity.yaw_rate, -limits.max_yaw_rate);
    m.apply(PadEvent::Axis(PadAxis::RightX, -half));
    assert!((m.command().velocity.yaw_rate - 0.5 * limits.max_yaw_rate).abs() <= LAW_TOL);
}

#[test]
fn the_diagonal_is_clamped_at_the_top_speed() {
    let limits = LiveLimits::default();
    let mut m = connected();
    // both axes at their ends: (1, 1) clamped to the unit circle, 45° to the left of forward
    let v = stick(&mut m, -1.0, 1.0);
    assert!(v.speed() <= limits.max_speed);
    assert!((v.speed() - limits.max_speed).abs() <= LAW_TOL, "{v:?}");
    assert!((v.forward - v.lateral).abs() <= LAW_TOL);
    // out-of-range and non-finite axis values: clamped, or read as centred
    let v = stick(&mut m, 7.0, f64::NAN);
    assert_eq!((v.forward, v.lateral), (0.0, -limits.max_speed));
    let v = stick(&mut m, f64::INFINITY, f64::NEG_INFINITY);
    assert_eq!(v, BodyCommand::default());
}

#[test]
fn buttons_act_on_their_press_only() {
    let limits = LiveLimits::default();
    let mut m = connected();
    for (button, gait) in [
        (PadButton::East, GaitKind::Ripple),
        (PadButton::West, GaitKind::Wave),
        (PadButton::North, GaitKind::Tetrapod),
        (PadButton::South, GaitKind::Tripod),
    ] {
        m.apply(PadEvent::Pressed(button));
        m.apply(PadEvent::Released(button));
        assert_eq!(m.command().gait, gait, "{button:?}");
    }
    // a press steps once; a second press without a release (a repeat) does nothing
    m.apply(PadEvent::Pressed(PadButton::DPadUp));
    m.apply(PadEvent::Pressed(PadButton::DPadUp));
    assert_eq!(m.command().height, HEIGHT_STEP);
    m.apply(PadEvent::Released(PadButton::DPadUp));
    m.apply(PadEvent::Pressed(PadButton::DPadUp));
    assert_eq!(m.command().height, 2.0 * HEIGHT_STEP);
    m.apply(PadEvent::Pressed(PadButton::DPadLeft));
    assert_eq!(m.command().roll, -TILT_STEP);
    m.apply(PadEvent::Pressed(PadButton::RightBumper));
    assert_eq!(m.command().pitch, TILT_STEP, "RB lowers the nose (positive pitch)");
    // steps stop at the limits
    for _ in 0..100 {
        m.apply(PadEvent::Pressed(PadButton::DPadDown));
        m.apply(PadEvent::Released(PadButton::DPadDown));
        m.apply(PadEvent::Pressed(PadButton::LeftBumper));
        m.apply(PadEvent::Released(PadButton::LeftBumper));
    }
    assert_eq!(
        (m.command().height, m.command().pitch),
        (-limits.max_height, -limits.max_tilt)
    );
    // Select is the stop sequence, on its press only
    assert_eq!(m.apply(PadEvent::Pressed(PadButton::Select)), PadRequest::StopSequence);
    assert_eq!(m.apply(PadEvent::Pressed(PadButton::Select)), PadRequest::None);
    m.apply(PadEvent::Released(PadButton::Select));
    assert_eq!(m.apply(PadEvent::Pressed(PadButton::Select)), PadRequest::StopSequence);
}

#[test]
fn start_stops_and_the_sticks_walk_again_only_after_centring() {
    let mut m = connected();
    assert!(stick(&mut m, 0.0, 1.0).forward > 0.0);
    m.apply(PadEvent::Pressed(PadButton::Start));
    assert_eq!(m.command().velocity, BodyCommand::default());
    // still held, or moved without passing through the centre: no walking
    assert_eq!(stick(&mut m, 0.3, 0.9), BodyCommand::default());
    // both sticks back in their dead zones, then out again: walking
    stick(&mut m, 0.0, 0.05);
    assert!(stick(&mut m, 0.0, 1.0).forward > 0.0);
    // Start with the sticks already centred: the next push walks
    stick(&mut m, 0.0, 0.0);
    m.apply(PadEvent::Released(PadButton::Start));
    m.apply(PadEvent::Pressed(PadButton::Start));
    assert!(stick(&mut m, 0.0, 1.0).forward > 0.0);
}

#[test]
fn a_disconnect_zeroes_the_velocity_and_a_reconnect_starts_centred() {
    let mut m = connected();
    stick(&mut m, 0.0, 1.0);
    m.apply(PadEvent::Pressed(PadButton::DPadUp));
    assert_eq!(m.apply(PadEvent::Disconnected), PadRequest::Hold);
    assert!(!m.connected());
    let c = m.command();
    assert_eq!(c.velocity, BodyCommand::default());
    assert_eq!(c.height, HEIGHT_STEP, "the pose is kept");
    assert_eq!(m.apply(PadEvent::Disconnected), PadRequest::None, "once");
    m.apply(PadEvent::Connected);
    assert_eq!(
        m.command().velocity,
        BodyCommand::default(),
        "the stick counts as centred"
    );
    // the D-pad's held state was cleared: a press after the reconnect acts
    m.apply(PadEvent::Pressed(PadButton::DPadUp));
    assert_eq!(m.command().height, 2.0 * HEIGHT_STEP);
}

#[test]
fn a_dead_zone_outside_its_range_is_refused() {
    for d in [-0.1, 1.0, f64::NAN] {
        assert!(PadMapping::new(LiveLimits::default(), d).is_err(), "{d}");
    }
}

proptest! {
    /// Whatever the sticks say, the command is inside the engine's limits (the engine's
    /// own check accepts it) and the planar speed is at most the top speed.
    #[test]
    fn every_stick_position_gives_a_command_the_engine_accepts(
        x in -1.2f64..1.2, y in -1.2f64..1.2, r in -1.2f64..1.2, dead in 0.0f64..0.9,
        ends in 0u8..4,
    ) {
        let robot = HexapodModel::default_robot();
        let limits = LiveLimits::default();
        let mut engine = LiveEngine::new(&robot, limits).unwrap();
        let mut m = PadMapping::new(limits, dead).unwrap();
        m.apply(PadEvent::Connected);
        // the stick's ends exactly, and anywhere
        let (x, y) = match ends { 0 => (1.0, 1.0), 1 => (-1.0, 1.0), 2 => (x.signum(), y), _ => (x, y) };
        m.apply(PadEvent::Axis(PadAxis::LeftX, x));
        m.apply(PadEvent::Axis(PadAxis::LeftY, y));
        m.apply(PadEvent::Axis(PadAxis::RightX, r));
        let c = m.command();
        prop_assert!(c.velocity.speed() <= limits.max_speed);
        prop_assert!(c.velocity.yaw_rate.abs() <= limits.max_yaw_rate);
        prop_assert!(engine.set_command(c).is_ok(), "{:?}", c);
    }
}

/// Events given in a list, each due at a time (s): the events due by the poll's time.
struct Script {
    events: VecDeque<(f64, PadEvent)>,
    now: std::rc::Rc<std::cell::Cell<f64>>,
}

impl PadEvents for Script {
    fn next_event(&mut self) -> Option<PadEvent> {
        if self.events.front().is_some_and(|&(t, _)| t <= self.now.get()) {
            self.events.pop_front().map(|(_, e)| e)
        } else {
            None
        }
    }
}

/// The pad input with the drive's time passed on to the script.
struct Timed<'a>(PadInput<'a, Script>, std::rc::Rc<std::cell::Cell<f64>>);

impl CommandInput for Timed<'_> {
    fn poll(&mut self, t: f64) -> Option<hexabot::hexapod::live::LiveCommand> {
        self.1.set(t);
        self.0.poll(t)
    }
}

fn scripted<'a>(events: &[(f64, PadEvent)], stops: &'a AtomicU32) -> Timed<'a> {
    let now = std::rc::Rc::new(std::cell::Cell::new(0.0));
    let script = Script {
        events: events.iter().copied().collect(),
        now: now.clone(),
    };
    let mapping = PadMapping::new(LiveLimits::default(), DEAD_ZONE).unwrap();
    Timed(PadInput::new(script, mapping, stops), now)
}

/// 100 Hz engine ticks, two a frame: 50 Hz frames.
const TICK: f64 = 0.01;
const FRAME: f64 = 2.0 * TICK;
/// A watchdog far longer than the test: what stops the robot is the disconnect itself.
const LONG_WATCHDOG: f64 = 60.0;

#[test]
fn a_disconnect_stops_the_walk_at_once_and_the_robot_holds() {
    let robot = HexapodModel::default_robot();
    let limits = LiveLimits::default();
    let stops = AtomicU32::new(0);
    let gone_at = 1.0;
    let input = scripted(
        &[
            (0.0, PadEvent::Connected),
            (0.0, PadEvent::Axis(PadAxis::LeftY, 1.0)),
            (gone_at, PadEvent::Disconnected),
        ],
        &stops,
    );
    let mut source = LiveSource::new(&robot, limits, TICK, 2, LONG_WATCHDOG, input).unwrap();
    // zero velocity within v/a (plus a tick); the feet back at their neutral points within
    // two gait cycles more (tests/live_source.rs), then the pose holds
    let stopped_by = gone_at + limits.max_speed / limits.accel + TICK;
    let cycle = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.0).cycle_time;
    let holds_by = stopped_by + 2.0 * cycle + FRAME;
    let mut speed_at_gone = None;
    let mut held = None;
    let mut k = 0u64;
    while (k as f64) * FRAME < holds_by + 1.0 {
        let t = k as f64 * FRAME;
        let frame = source.next_frame().unwrap();
        let v = source.engine().state().ramped.velocity.forward;
        if t < gone_at {
            assert_eq!(source.engine().command().velocity.forward, limits.max_speed);
        } else {
            // from the disconnect's frame on the command is zero, and the ramped speed
            // falls at the acceleration limit
            assert_eq!(source.engine().command().velocity, BodyCommand::default(), "t = {t}");
            speed_at_gone.get_or_insert(v);
            if t >= stopped_by {
                assert_eq!(v, 0.0, "t = {t}");
            }
        }
        if t >= holds_by {
            assert_eq!(*held.get_or_insert(frame.q), frame.q, "t = {t}: the pose moved");
        }
        k += 1;
    }
    assert!(speed_at_gone.unwrap() > 0.09, "walking at full speed when the pad went");
    assert_eq!(source.counts().watchdog_stops, 0, "the disconnect, not the watchdog");
    assert_eq!(
        stops.load(Ordering::SeqCst),
        0,
        "a disconnect holds; it does not release"
    );
}

#[test]
fn select_walks_to_standing_then_releases_and_a_second_select_releases_at_once() {
    let robot = HexapodModel::default_robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    let standing = robot.standing_state().q;
    let settings = DriveSettings {
        frame_period: FRAME,
        ramp_rate: 0.5,
        start: standing,
    };
    let walk = [
        (0.0, PadEvent::Connected),
        (0.0, PadEvent::Axis(PadAxis::LeftY, 1.0)),
        (2.0, PadEvent::Pressed(PadButton::Select)),
    ];
    // one press: the walk to standing, the ramp, the release
    let stops = AtomicU32::new(0);
    let mut source = LiveSource::new(&robot, LiveLimits::default(), TICK, 2, 0.5, scripted(&walk, &stops)).unwrap();
    let mut out = Recorder::default();
    let report = drive(&robot, &cal, &mut out, &mut source, &settings, &mut Unpaced, &|| {
        stops.load(Ordering::SeqCst)
    })
    .unwrap();
    assert_eq!(report.end, End::Stopped);
    assert_eq!(out.frames.last().unwrap().q, standing);
    assert_eq!(out.released_after, vec![out.frames.len()]);
    assert!(source.engine().state().planar.x > 0.1, "it walked first");
    // a second press (after a release) 0.2 s later, during the walk to standing
    let twice = [
        walk[0],
        walk[1],
        walk[2],
        (2.1, PadEvent::Released(PadButton::Select)),
        (2.2, PadEvent::Pressed(PadButton::Select)),
    ];
    let stops = AtomicU32::new(0);
    let mut source = LiveSource::new(&robot, LiveLimits::default(), TICK, 2, 0.5, scripted(&twice, &stops)).unwrap();
    let mut out = Recorder::default();
    let report = drive(&robot, &cal, &mut out, &mut source, &settings, &mut Unpaced, &|| {
        stops.load(Ordering::SeqCst)
    })
    .unwrap();
    assert_eq!(report.end, End::StoppedAtOnce);
    assert_ne!(out.frames.last().unwrap().q, standing, "released on the way");
    // the source's clock starts after the start ramp
    let pressed = report.start_ramp + 2.2;
    assert!(
        (report.t_last - pressed).abs() <= FRAME + 1e-9,
        "released at the second press"
    );
}
