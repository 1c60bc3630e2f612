//! A live command driving the library's live gait engine ([`LiveEngine`]) as a
//! [`MotionSource`]: the operator's input (keyboard, gamepad, a script in a test) behind one
//! trait, [`CommandInput`], and a **watchdog**: when the input has not refreshed its command
//! for longer than the watchdog time, the velocity is set to zero (the engine ramps it
//! down at its acceleration limits, v/a) and the robot holds, standing on six feet once
//! its feet are back at their neutral points.
//!
//! A stop request ([`MotionSource::begin_stop`]) commands zero velocity and the level
//! standing pose, and the source keeps walking until the robot stands still (or
//! [`STOP_WALK_LIMIT`] has passed); the drive then ramps the joints to standing exactly.

use super::source::{MotionSource, SourceFrame};
use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::live::{LiveCommand, LiveEngine, LiveInputError, LiveLimits, Outcome};
use hexabot::{HexapodModel, PerLeg};
use nalgebra::Vector3;

/// Longest walk to standing after a stop request, s: a stop from the top speed takes
/// v/a (0.5 s with the default limits) and the feet one more cycle (at most a few
/// seconds for the slowest gait); past this the drive's joint ramp takes over.
pub const STOP_WALK_LIMIT: f64 = 10.0;

/// Where the operator's command comes from.
pub trait CommandInput {
    /// A new command if the operator refreshed it since the last poll (a key press or
    /// repeat, a stick moved), else `None`; `t` is the drive's time, s.
    fn poll(&mut self, t: f64) -> Option<LiveCommand>;
}

/// What the live source did so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LiveCounts {
    /// Commands the engine refused (outside the limits; the previous one kept).
    pub refused_commands: u64,
    /// Times the watchdog zeroed the velocity.
    pub watchdog_stops: u64,
    /// Engine ticks slowed (braking) or halted.
    pub slowed_ticks: u64,
    /// Engine ticks halted.
    pub halted_ticks: u64,
}

/// The live gait engine fed by a [`CommandInput`], one frame every `ticks_per_frame`
/// engine ticks of `tick` seconds (module documentation).
pub struct LiveSource<'a, I: CommandInput> {
    engine: LiveEngine<'a>,
    input: I,
    tick: f64,
    ticks_per_frame: u64,
    watchdog: f64,
    /// Drive time of the next frame, s (frame k at k·tick·ticks_per_frame).
    frame: u64,
    /// When the input last refreshed its command, s.
    refreshed: f64,
    /// Time of the stop request, s, once there is one.
    stopping: Option<f64>,
    last_q: Option<PerLeg<Vector3<f64>>>,
    counts: LiveCounts,
}

impl<'a, I: CommandInput> LiveSource<'a, I> {
    /// The engine on `model` with `limits`, ticking `tick` s (within the engine's
    /// [`hexabot::hexapod::live::MIN_STEP`], [`hexabot::hexapod::live::MAX_STEP`]),
    /// `ticks_per_frame` ticks a frame, and a watchdog of `watchdog` s (positive).
    pub fn new(
        model: &'a HexapodModel,
        limits: LiveLimits,
        tick: f64,
        ticks_per_frame: u64,
        watchdog: f64,
        input: I,
    ) -> Result<Self, LiveInputError> {
        let engine = LiveEngine::new(model, limits)?;
        let step = hexabot::hexapod::live::MIN_STEP..=hexabot::hexapod::live::MAX_STEP;
        if !(tick.is_finite() && step.contains(&tick)) {
            return Err(LiveInputError::OutOfRange {
                name: "time step",
                value: tick,
                min: *step.start(),
                max: *step.end(),
                unit: "s",
            });
        }
        if !(watchdog.is_finite() && watchdog > 0.0 && watchdog <= 60.0) {
            return Err(LiveInputError::OutOfRange {
                name: "watchdog",
                value: watchdog,
                min: 0.0,
                max: 60.0,
                unit: "s",
            });
        }
        Ok(LiveSource {
            engine,
            input,
            tick,
            ticks_per_frame: ticks_per_frame.max(1),
            watchdog,
            frame: 0,
            refreshed: 0.0,
            stopping: None,
            last_q: None,
            counts: LiveCounts::default(),
        })
    }

    /// The engine (its command, limits and state).
    pub fn engine(&self) -> &LiveEngine<'a> {
        &self.engine
    }

    /// The input.
    pub fn input(&self) -> &I {
        &self.input
    }

    /// What the source did so far.
    pub fn counts(&self) -> LiveCounts {
        self.counts
    }

    fn frame_period(&self) -> f64 {
        self.tick * self.ticks_per_frame as f64
    }

    /// Standing still: zero velocity reached, six feet down, and the pose the previous
    /// frame's.
    fn still(&self, q: &PerLeg<Vector3<f64>>, contact: &PerLeg<bool>) -> bool {
        self.engine.state().ramped.velocity == BodyCommand::default()
            && contact.0.iter().all(|&c| c)
            && self.last_q.as_ref() == Some(q)
    }
}

impl<I: CommandInput> MotionSource for LiveSource<'_, I> {
    fn next_frame(&mut self) -> Option<SourceFrame> {
        let t = self.frame as f64 * self.frame_period();
        // polled while stopping too (the input may count a second stop request), but
        // its commands are not followed then
        let polled = self.input.poll(t);
        if self.stopping.is_none() {
            if let Some(command) = polled {
                self.refreshed = t;
                if self.engine.set_command(command).is_err() {
                    self.counts.refused_commands += 1;
                }
            }
            if t - self.refreshed > self.watchdog && self.engine.command().velocity != BodyCommand::default() {
                self.engine.stop();
                self.counts.watchdog_stops += 1;
            }
        }
        // frame 0 is the standing pose at t = 0; frame k the last of its ticks
        let mut contact = PerLeg([true; 6]);
        let q = if self.frame == 0 {
            self.engine.state().robot.q
        } else {
            for _ in 0..self.ticks_per_frame {
                let d = self.engine.tick(self.tick).ok()?; // the step was checked in `new`
                match d.outcome {
                    Outcome::Followed => {}
                    Outcome::Slowed(_) => self.counts.slowed_ticks += 1,
                    Outcome::Halted(_) => {
                        self.counts.slowed_ticks += 1;
                        self.counts.halted_ticks += 1;
                    }
                }
                contact = d.contact;
            }
            self.engine.state().robot.q
        };
        if let Some(t0) = self.stopping {
            if self.still(&q, &contact) || t - t0 > STOP_WALK_LIMIT {
                return None;
            }
        }
        self.frame += 1;
        self.last_q = Some(q);
        Some(SourceFrame { q, violation: None })
    }

    fn begin_stop(&mut self) -> bool {
        if self.stopping.is_none() {
            let gait = self.engine.command().gait;
            // the default command is in every limit's range: this cannot be refused
            let _ = self.engine.set_command(LiveCommand {
                gait,
                ..LiveCommand::default()
            });
            self.stopping = Some(self.frame as f64 * self.frame_period());
        }
        true
    }
}
