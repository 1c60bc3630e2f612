//! Driving the servos safely: a start ramp to standing, then the frames of a
//! [`MotionSource`], each checked before it is sent ([`check::check_frame`]); a frame that
//! fails is not sent and the robot holds its last good pose; a stop request walks the
//! robot to standing, then releases the servos.

pub mod check;
pub mod gamepad;
pub mod live;
pub mod ramp;
pub mod run;
pub mod source;

pub use check::{check_frame, Fault};
pub use gamepad::{PadAxis, PadButton, PadEvent, PadEvents, PadInput, PadMapping};
pub use live::{CommandInput, LiveCounts, LiveSource};
pub use ramp::{mid_range_pose, Ramp};
pub use run::{drive, DriveReport, DriveSettings, End, Pacer, RealTime, Unpaced};
pub use source::{MotionSource, ScenarioSource, SourceFrame};
