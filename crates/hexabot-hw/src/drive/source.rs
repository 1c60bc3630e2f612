//! Where the drive's frames come from: one trait, [`MotionSource`]. A walk scenario is one
//! source ([`ScenarioSource`], the library's `Walker` on a planned body motion); a live
//! command (keyboard, gamepad) driving the live gait engine is another, with the same
//! trait ([`super::live::LiveSource`]).

use hexabot::hexapod::body_trajectory::Scenario;
use hexabot::hexapod::walk::{Violation, WalkParamError, WalkParams, Walker};
use hexabot::{HexapodModel, PerLeg};
use nalgebra::Vector3;

/// One frame from a source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceFrame {
    /// Joint angles, rad.
    pub q: PerLeg<Vector3<f64>>,
    /// The first violation the source's own checks found since the previous frame.
    pub violation: Option<Violation>,
}

/// A source of frames, one every frame period; the first is the standing pose (the start
/// ramp ends there).
pub trait MotionSource {
    /// The next frame, or `None` when the motion is over.
    fn next_frame(&mut self) -> Option<SourceFrame>;

    /// A stop request has arrived: `true` if the source walks the robot to standing
    /// itself (its frames go on until it stands, then `None`), `false` (the default) if
    /// the drive's joint ramp to standing starts at once.
    fn begin_stop(&mut self) -> bool {
        false
    }
}

/// The walk of a scenario, sampled at the frame rate: the walker runs `ticks_per_frame`
/// control ticks per frame, and a frame carries any violation of its ticks.
pub struct ScenarioSource<'a> {
    walker: Walker<'a>,
    ticks_per_frame: u64,
    frames_left: u64,
    first: bool,
}

impl<'a> ScenarioSource<'a> {
    /// Walk `scenario` with `params` (whose tick divides `frame_period`, s): frames at
    /// t = 0, T, 2T, … up to the scenario's end.
    pub fn new(
        model: &'a HexapodModel,
        params: WalkParams,
        scenario: &'a Scenario,
        ticks_per_frame: u64,
    ) -> Result<Self, WalkParamError> {
        let frame_period = params.tick * ticks_per_frame as f64;
        Ok(ScenarioSource {
            walker: Walker::new(model, params, scenario)?,
            ticks_per_frame: ticks_per_frame.max(1),
            frames_left: (scenario.duration() / frame_period + 1e-9).floor() as u64 + 1,
            first: true,
        })
    }
}

impl MotionSource for ScenarioSource<'_> {
    fn next_frame(&mut self) -> Option<SourceFrame> {
        if self.frames_left == 0 {
            return None;
        }
        self.frames_left -= 1;
        // frame 0 is the tick at t = 0; frame k the last of ticks (k−1)n+1 ..= kn
        let n = if self.first { 1 } else { self.ticks_per_frame };
        self.first = false;
        let mut violation = None;
        let mut d = self.walker.tick();
        violation = violation.or(d.violations().next().copied());
        for _ in 1..n {
            d = self.walker.tick();
            violation = violation.or(d.violations().next().copied());
        }
        Some(SourceFrame { q: d.q, violation })
    }
}
