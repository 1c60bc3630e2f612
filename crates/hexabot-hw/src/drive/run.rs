//! The drive loop, in three phases, each frame checked before it is sent:
//!
//! 1. **Start**: a [`Ramp`] from the start pose (the robot's assumed or given pose) to
//!    standing at the ramp's joint speed.
//! 2. **Motion**: the source's frames, at the frame rate.
//! 3. **End**: after the source's last frame, or on a stop request (Ctrl-C), a ramp from
//!    the last frame sent to standing; on a stop request the servos are then released.
//!    A source that walks to standing itself ([`MotionSource::begin_stop`], the live
//!    source) keeps sending its frames after the request until it stands, then the ramp
//!    (a short one) follows.
//!
//! A frame that fails its check is not sent: the drive ends at once, the servos holding
//! the last good pose (no release), and [`End::Refused`] says why. A second stop request
//! releases the servos at once, in any phase: during the start ramp, the source's walk to
//! standing, or the stop ramp.

use super::check::{check_frame, Fault};
use super::ramp::Ramp;
use super::source::MotionSource;
use crate::calibration::Calibration;
use crate::output::{Frame, ServoOutput};
use hexabot::{HexapodModel, PerLeg};
use nalgebra::Vector3;

/// Settings of a drive (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveSettings {
    /// Time between two frames, s.
    pub frame_period: f64,
    /// Largest joint speed of the start and stop ramps, rad/s (at most the robot's
    /// joint-rate limits, which every frame is checked against).
    pub ramp_rate: f64,
    /// The pose the robot is assumed (or known) to be in before the first frame, rad.
    pub start: PerLeg<Vector3<f64>>,
}

/// Waits for each frame's time.
pub trait Pacer {
    /// Return at `t` seconds after the drive began (at once if that has passed).
    fn wait_until(&mut self, t: f64);
}

/// No waiting: frames as fast as they are computed (a dry run to a file).
pub struct Unpaced;

impl Pacer for Unpaced {
    fn wait_until(&mut self, _t: f64) {}
}

/// Frames at their times on the monotonic clock.
pub struct RealTime(pub std::time::Instant);

impl Pacer for RealTime {
    fn wait_until(&mut self, t: f64) {
        let due = self.0 + std::time::Duration::from_secs_f64(t.max(0.0));
        let now = std::time::Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
    }
}

/// How a drive ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// The source finished; the robot stands (servos held).
    Finished,
    /// A stop request: the robot walked to standing, then the servos were released.
    Stopped,
    /// A second stop request (during the start ramp, the walk to standing or the stop
    /// ramp): released at once.
    StoppedAtOnce,
    /// A frame failed its check at time `t` (s) in `phase`; the servos hold the last good pose.
    Refused {
        /// When the refused frame was due, s.
        t: f64,
        /// `start`, `motion` or `end`.
        phase: &'static str,
        /// Why.
        fault: Fault,
    },
}

/// What a drive did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveReport {
    /// Frames sent.
    pub frames: u64,
    /// Frames of the start ramp, the motion and the end ramp.
    pub phase_frames: [u64; 3],
    /// Duration of the start ramp, s.
    pub start_ramp: f64,
    /// The last pose sent, rad.
    pub last: PerLeg<Vector3<f64>>,
    /// Time of the last frame sent, s.
    pub t_last: f64,
    /// How it ended.
    pub end: End,
}

struct Sender<'a, O: ServoOutput, P: Pacer> {
    model: &'a HexapodModel,
    calibration: &'a Calibration,
    output: &'a mut O,
    pacer: &'a mut P,
    dt: f64,
    last: Option<PerLeg<Vector3<f64>>>,
    k: u64,
    t_last: f64,
}

impl<O: ServoOutput, P: Pacer> Sender<'_, O, P> {
    /// Check and send the next frame; `Ok(Err(fault))` when it is refused.
    fn send(&mut self, q: &PerLeg<Vector3<f64>>) -> std::io::Result<Result<(), (f64, Fault)>> {
        let t = self.k as f64 * self.dt;
        let pulses = match check_frame(self.model, self.calibration, self.last.as_ref(), q, self.dt) {
            Ok(p) => p,
            Err(fault) => return Ok(Err((t, fault))),
        };
        self.pacer.wait_until(t);
        self.output.write_frame(&Frame { t, q: *q, pulses })?;
        self.last = Some(*q);
        self.t_last = t;
        self.k += 1;
        Ok(Ok(()))
    }
}

/// Drive `output` from `source` (module documentation). `stops` returns how many stop
/// requests have arrived so far (a signal handler's counter). An error writing to the
/// output ends the drive with that error.
///
/// ```
/// use hexabot::hexapod::{body_trajectory::{BodyCommand, Scenario}, gait::{Gait, GaitKind}, walk::WalkParams};
/// use hexabot_hw::calibration::{nominal_servos, Calibration};
/// use hexabot_hw::drive::{drive, mid_range_pose, DriveSettings, End, ScenarioSource, Unpaced};
/// use hexabot_hw::output::dry_run::DryRun;
/// let robot = hexabot::HexapodModel::default_robot();
/// let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
/// let scenario = Scenario::constant(BodyCommand { forward: 0.05, ..Default::default() }, 2.0).unwrap();
/// let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05); // 1 kHz ticks
/// let mut source = ScenarioSource::new(&robot, params, &scenario, 20).unwrap(); // 50 Hz frames
/// let settings = DriveSettings { frame_period: 0.02, ramp_rate: 0.5, start: mid_range_pose(&robot) };
/// let mut log = DryRun::new(Vec::new());
/// let report = drive(&robot, &cal, &mut log, &mut source, &settings, &mut Unpaced, &|| 0).unwrap();
/// assert_eq!(report.end, End::Finished);
/// assert_eq!(report.phase_frames[1], 100); // 2 s of walking at 50 Hz after t = 0
/// ```
#[allow(clippy::too_many_arguments)]
pub fn drive(
    model: &HexapodModel,
    calibration: &Calibration,
    output: &mut impl ServoOutput,
    source: &mut impl MotionSource,
    settings: &DriveSettings,
    pacer: &mut impl Pacer,
    stops: &dyn Fn() -> u32,
) -> std::io::Result<DriveReport> {
    let standing = model.standing_state().q;
    let mut s = Sender {
        model,
        calibration,
        output,
        pacer,
        dt: settings.frame_period,
        last: None,
        k: 0,
        t_last: 0.0,
    };
    let mut phase_frames = [0u64; 3];
    let report = |s: &Sender<'_, _, _>, phase_frames, start_ramp, end| DriveReport {
        frames: s.k,
        phase_frames,
        start_ramp,
        last: s.last.unwrap_or(settings.start),
        t_last: s.t_last,
        end,
    };
    // 1. Start: the ramp to standing, to its end even if a stop arrives (it goes there);
    // a second stop request releases at once.
    let start = Ramp::new(&settings.start, &standing, settings.ramp_rate);
    let n = (start.duration() / s.dt).ceil() as u64;
    for i in 0..=n {
        if stops() > 1 {
            s.output.release()?;
            return Ok(report(&s, phase_frames, start.duration(), End::StoppedAtOnce));
        }
        if let Err((t, fault)) = s.send(&start.at(i as f64 * s.dt))? {
            return Ok(report(
                &s,
                phase_frames,
                start.duration(),
                End::Refused {
                    t,
                    phase: "start",
                    fault,
                },
            ));
        }
        phase_frames[0] += 1;
    }
    // 2. Motion: the source's frames (its first is standing again: not sent twice).
    let mut first = true;
    let mut walking_down = false;
    loop {
        match stops() {
            0 => {}
            1 if walking_down => {}
            1 => {
                walking_down = source.begin_stop();
                if !walking_down {
                    break;
                }
            }
            _ => break,
        }
        let Some(frame) = source.next_frame() else { break };
        if std::mem::take(&mut first) && frame.q == standing && frame.violation.is_none() {
            continue;
        }
        let checked = match frame.violation {
            Some(v) => Err((s.k as f64 * s.dt, Fault::Planned(v))),
            None => s.send(&frame.q)?,
        };
        if let Err((t, fault)) = checked {
            return Ok(report(
                &s,
                phase_frames,
                start.duration(),
                End::Refused {
                    t,
                    phase: "motion",
                    fault,
                },
            ));
        }
        phase_frames[1] += 1;
    }
    // 3. End: back to standing; release after a stop request.
    let stopped = stops() > 0;
    let from = s.last.unwrap_or(settings.start);
    let end = Ramp::new(&from, &standing, settings.ramp_rate);
    let n = (end.duration() / s.dt).ceil() as u64;
    for i in 1..=n {
        if stopped && stops() > 1 {
            s.output.release()?;
            return Ok(report(&s, phase_frames, start.duration(), End::StoppedAtOnce));
        }
        if let Err((t, fault)) = s.send(&end.at(i as f64 * s.dt))? {
            return Ok(report(
                &s,
                phase_frames,
                start.duration(),
                End::Refused { t, phase: "end", fault },
            ));
        }
        phase_frames[2] += 1;
    }
    if stopped {
        s.output.release()?;
        return Ok(report(&s, phase_frames, start.duration(), End::Stopped));
    }
    Ok(report(&s, phase_frames, start.duration(), End::Finished))
}
