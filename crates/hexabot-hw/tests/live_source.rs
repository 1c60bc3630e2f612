//! The live source: the live gait engine on a scripted command input, with the watchdog.
//! Properties against the engine's documented limits (a ramp of `accel` m/s² brings a
//! speed v to zero in v/a seconds; at zero velocity the feet are back at their neutral
//! points within two gait cycles, so the pose holds), and a drive on it ending with the
//! walk to standing and the release.

use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::live::{LiveCommand, LiveLimits};
use hexabot::hexapod::walk::WalkParams;
use hexabot::HexapodModel;
use hexabot_hw::calibration::{nominal_servos, Calibration};
use hexabot_hw::drive::{drive, CommandInput, DriveSettings, End, LiveSource, MotionSource, Unpaced};
use proptest::prelude::*;
use std::cell::Cell;
use std::rc::Rc;

mod common;
use common::Recorder;

/// Engine tick, s (100 Hz, as the live view), two a frame: 50 Hz frames.
const TICK: f64 = 0.01;
const TICKS_PER_FRAME: u64 = 2;
const FRAME: f64 = TICK * TICKS_PER_FRAME as f64;

/// Refreshes `command` at every poll before `stall_at` (s), then falls silent.
struct Scripted {
    command: LiveCommand,
    stall_at: f64,
    /// When to raise the stop counter (a Ctrl-C), s.
    stop_at: Option<f64>,
    stops: Rc<Cell<u32>>,
}

impl CommandInput for Scripted {
    fn poll(&mut self, t: f64) -> Option<LiveCommand> {
        if self.stop_at.is_some_and(|s| t >= s) && self.stops.get() == 0 {
            self.stops.set(1);
        }
        (t < self.stall_at).then_some(self.command)
    }
}

fn forward(v: f64) -> LiveCommand {
    LiveCommand {
        velocity: BodyCommand {
            forward: v,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// The ramp to zero ends on a tick: up to one tick past v/a, and the watchdog acts on
/// a frame boundary: up to one frame past its time.
const QUANTISATION: f64 = TICK + FRAME;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// After the input stalls for longer than the watchdog, the velocity is zero within
    /// v/a and then the pose holds (no joint moves) from two gait cycles on.
    #[test]
    fn a_stalled_input_stops_the_robot_and_it_holds(
        v in 0.01f64..=0.1,
        stall_at in 0.3f64..1.5,
        watchdog in 0.1f64..0.8,
    ) {
        let robot = HexapodModel::default_robot();
        let limits = LiveLimits::default();
        let input = Scripted { command: forward(v), stall_at, stop_at: None, stops: Rc::default() };
        let mut source = LiveSource::new(&robot, limits, TICK, TICKS_PER_FRAME, watchdog, input).unwrap();
        let stopped_by = stall_at + watchdog + v / limits.accel + QUANTISATION;
        let cycle = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.0).cycle_time;
        // a foot mid-swing when the velocity reaches zero lands where the velocity of its
        // lift-off predicted (within a cycle), off its neutral point; its next step (within
        // one more cycle) puts it there
        let holds_by = stopped_by + 2.0 * cycle + FRAME;
        let mut held: Option<hexabot::PerLeg<nalgebra::Vector3<f64>>> = None;
        let mut k = 0u64;
        while (k as f64) * FRAME < holds_by + 2.0 {
            let t = k as f64 * FRAME;
            let frame = source.next_frame().expect("a live source never ends by itself");
            let ramped = source.engine().state().ramped.velocity;
            if t < stall_at {
                prop_assert_eq!(source.counts().watchdog_stops, 0);
            }
            if t >= stopped_by {
                prop_assert_eq!(source.engine().command().velocity, BodyCommand::default());
                prop_assert_eq!(ramped, BodyCommand::default(), "t = {} s, stopped by {} s", t, stopped_by);
            }
            if t >= holds_by {
                match held {
                    None => held = Some(frame.q),
                    Some(q) => prop_assert_eq!(frame.q, q, "t = {} s: the pose moved after {} s", t, holds_by),
                }
            }
            k += 1;
        }
        prop_assert_eq!(source.counts().watchdog_stops, 1);
        prop_assert!(source.engine().state().planar.x > 0.0);
    }
}

/// A stop request while walking: the engine walks to standing (frames go on after the
/// request, the robot moving forward no more once stopped), the drive's ramp ends on the
/// standing pose exactly, then the servos are released once.
#[test]
fn a_stop_request_while_walking_walks_to_standing_then_releases() {
    let robot = HexapodModel::default_robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    let stops = Rc::new(Cell::new(0));
    let input = Scripted {
        command: forward(0.08),
        stall_at: f64::INFINITY,
        stop_at: Some(2.0),
        stops: stops.clone(),
    };
    let mut source = LiveSource::new(&robot, LiveLimits::default(), TICK, TICKS_PER_FRAME, 0.5, input).unwrap();
    let standing = robot.standing_state().q;
    let settings = DriveSettings {
        frame_period: FRAME,
        ramp_rate: 0.5,
        start: standing,
    };
    let mut out = Recorder::default();
    let report = drive(&robot, &cal, &mut out, &mut source, &settings, &mut Unpaced, &|| {
        stops.get()
    })
    .unwrap();
    assert_eq!(report.end, End::Stopped);
    assert_eq!(out.released_after, vec![out.frames.len()]);
    assert_eq!(out.frames.last().unwrap().q, standing);
    // the walk went on after the request (braking from 0.08 m/s takes 0.4 s)
    let motion_end = report.phase_frames[0] + report.phase_frames[1];
    assert!(motion_end as f64 * FRAME > 2.0 + 0.08 / LiveLimits::default().accel);
    assert!(source.engine().state().planar.x > 0.1);
    assert_eq!(source.engine().state().ramped.velocity, BodyCommand::default());
}
