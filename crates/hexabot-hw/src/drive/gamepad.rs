//! A gamepad as the live command: its events (sticks, buttons, connection) in plain types
//! ([`PadEvent`], no gamepad library's), mapped by a small state machine ([`PadMapping`])
//! to a [`LiveCommand`], and [`PadInput`], the [`CommandInput`] of the drive around it.
//! The command's adapter (the `gilrs` crate) only turns the library's events into
//! [`PadEvent`]s.
//!
//! The mapping is the live view's (the browser's standard gamepad layout), plus a button
//! for the stop sequence:
//!
//! - **left stick**: body velocity, up = forward, left = to the left; **right stick x**:
//!   yaw rate, right = turn clockwise. Each axis has a dead zone ([`DEAD_ZONE`] by
//!   default): inside it the axis reads 0, outside it rises linearly from 0 at its edge to
//!   1 at the stick's end; the planar pair is then clamped to the unit circle and scaled to
//!   the limits' top speed and yaw rate, so the command never leaves the engine's limits;
//! - **South / East / West / North** (A B X Y on an Xbox layout): tripod, ripple, wave,
//!   tetrapod;
//! - **D-pad ↑ / ↓**: body up / down by [`HEIGHT_STEP`]; **D-pad ← / →**: roll left /
//!   right by [`TILT_STEP`]; **left / right bumper**: pitch nose up / down by [`TILT_STEP`];
//! - **Start**: stop (velocity to zero; height, tilt and gait stay). The sticks are then
//!   ignored until both are back inside their dead zones, so a stick still held does not
//!   walk on;
//! - **Select** (Back, View): the stop sequence (a stop request: walk to standing, release
//!   the servos); a second press during the walk to standing releases at once.
//!
//! Buttons act on their press (a press while already held, a repeat, does nothing).
//! While connected the pad refreshes the command at every poll (a stick held still sends
//! no events, but it is still held). A **disconnect** is the watchdog's stop-and-hold at
//! once: the velocity goes to zero (pose and gait kept) and the input falls silent, so the
//! watchdog holds it there; after a reconnect the sticks count as centred until they move.

use super::live::CommandInput;
use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::gait::GaitKind;
use hexabot::hexapod::live::{LiveCommand, LiveLimits};
use std::sync::atomic::{AtomicU32, Ordering};

/// Default dead zone of each stick axis, as a fraction of its travel (the live view's):
/// common pads rest within a few percent of centre, worn ones within about ten.
pub const DEAD_ZONE: f64 = 0.15;
/// Body height step of a D-pad press, m (the keyboard's R/F).
pub const HEIGHT_STEP: f64 = 0.002;
/// Roll or pitch step of a press, rad (the keyboard's arrows, 1°).
pub const TILT_STEP: f64 = std::f64::consts::PI / 180.0;

/// A stick axis, in [−1, 1] with right and up positive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadAxis {
    /// Left stick, right positive.
    LeftX,
    /// Left stick, up positive.
    LeftY,
    /// Right stick, right positive.
    RightX,
}

/// A button, by its place on the pad (the standard layout's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadButton {
    /// The bottom face button (A, Cross).
    South,
    /// The right face button (B, Circle).
    East,
    /// The left face button (X, Square).
    West,
    /// The top face button (Y, Triangle).
    North,
    /// Left shoulder button (LB, L1).
    LeftBumper,
    /// Right shoulder button (RB, R1).
    RightBumper,
    /// D-pad up.
    DPadUp,
    /// D-pad down.
    DPadDown,
    /// D-pad left.
    DPadLeft,
    /// D-pad right.
    DPadRight,
    /// Start (Menu, Options).
    Start,
    /// Select (Back, View, Share).
    Select,
}

impl PadButton {
    /// Every button, in declaration order.
    pub const ALL: [PadButton; 12] = [
        PadButton::South,
        PadButton::East,
        PadButton::West,
        PadButton::North,
        PadButton::LeftBumper,
        PadButton::RightBumper,
        PadButton::DPadUp,
        PadButton::DPadDown,
        PadButton::DPadLeft,
        PadButton::DPadRight,
        PadButton::Start,
        PadButton::Select,
    ];

    fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// One event of the pad in use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PadEvent {
    /// The pad is (again) connected.
    Connected,
    /// The pad is gone.
    Disconnected,
    /// A stick axis moved to this value (clamped to [−1, 1]; a non-finite value reads 0).
    Axis(PadAxis, f64),
    /// A button went down.
    Pressed(PadButton),
    /// A button came up.
    Released(PadButton),
}

/// What an event asks of the drive besides the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadRequest {
    /// Nothing more.
    None,
    /// The stop sequence (Select).
    StopSequence,
    /// The pad disconnected: stop and hold now.
    Hold,
}

/// The mapping's state (module documentation): sticks, held buttons, the pose and gait
/// stepped by the buttons, the connection, the stop latch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadMapping {
    limits: LiveLimits,
    dead_zone: f64,
    left: [f64; 2],
    right_x: f64,
    held: u16,
    pose: LiveCommand,
    connected: bool,
    /// Start was pressed: the sticks are ignored until both are centred.
    latched: bool,
}

/// A dead zone outside [0, 1).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("gamepad dead zone {0} is outside [0, 1) (a fraction of the stick's travel)")]
pub struct DeadZoneError(pub f64);

impl PadMapping {
    /// Disconnected, sticks centred, standing level in the tripod gait; the stick
    /// commands scaled to `limits`' top speed and yaw rate; `dead_zone` in [0, 1).
    pub fn new(limits: LiveLimits, dead_zone: f64) -> Result<Self, DeadZoneError> {
        if !(0.0..1.0).contains(&dead_zone) {
            return Err(DeadZoneError(dead_zone));
        }
        Ok(PadMapping {
            limits,
            dead_zone,
            left: [0.0; 2],
            right_x: 0.0,
            held: 0,
            pose: LiveCommand::default(),
            connected: false,
            latched: false,
        })
    }

    /// Is the pad connected?
    pub fn connected(&self) -> bool {
        self.connected
    }

    /// Take one event.
    pub fn apply(&mut self, event: PadEvent) -> PadRequest {
        match event {
            PadEvent::Connected => {
                self.connected = true;
                self.centre();
            }
            PadEvent::Disconnected => {
                let was = self.connected;
                self.connected = false;
                self.centre();
                if was {
                    return PadRequest::Hold;
                }
            }
            PadEvent::Axis(axis, value) => {
                let value = if value.is_finite() { value.clamp(-1.0, 1.0) } else { 0.0 };
                match axis {
                    PadAxis::LeftX => self.left[0] = value,
                    PadAxis::LeftY => self.left[1] = value,
                    PadAxis::RightX => self.right_x = value,
                }
                if self.latched && self.sticks_centred() {
                    self.latched = false;
                }
            }
            PadEvent::Released(button) => self.held &= !button.bit(),
            PadEvent::Pressed(button) => {
                if self.held & button.bit() != 0 {
                    return PadRequest::None; // held already: a repeat
                }
                self.held |= button.bit();
                return self.press(button);
            }
        }
        PadRequest::None
    }

    /// The command now: the sticks' velocity (zero while latched or disconnected) with
    /// the stepped pose and gait.
    pub fn command(&self) -> LiveCommand {
        let mut c = self.pose;
        c.velocity = if self.latched || !self.connected {
            BodyCommand::default()
        } else {
            self.velocity()
        };
        c
    }

    /// The sticks through the dead zones, clamped and scaled (module documentation).
    fn velocity(&self) -> BodyCommand {
        let forward = self.shaped(self.left[1]);
        let left = -self.shaped(self.left[0]);
        let n = hexabot::math::hypot(forward, left);
        let (forward, left) = if n > 1.0 {
            (forward / n, left / n)
        } else {
            (forward, left)
        };
        let v = within_speed(
            forward * self.limits.max_speed,
            left * self.limits.max_speed,
            self.limits.max_speed,
        );
        BodyCommand {
            forward: v.0,
            lateral: v.1,
            yaw_rate: -self.shaped(self.right_x) * self.limits.max_yaw_rate,
        }
    }

    /// An axis through the dead zone: 0 inside, then linear to ±1 at the end of travel.
    fn shaped(&self, value: f64) -> f64 {
        let d = self.dead_zone;
        if value.abs() <= d {
            0.0
        } else {
            (value.signum() * (value.abs() - d) / (1.0 - d)).clamp(-1.0, 1.0)
        }
    }

    fn sticks_centred(&self) -> bool {
        [self.left[0], self.left[1], self.right_x]
            .iter()
            .all(|&v| v.abs() <= self.dead_zone)
    }

    fn centre(&mut self) {
        self.left = [0.0; 2];
        self.right_x = 0.0;
        self.held = 0;
        self.latched = false;
    }

    fn press(&mut self, button: PadButton) -> PadRequest {
        let l = self.limits;
        let p = &mut self.pose;
        match button {
            PadButton::South => p.gait = GaitKind::Tripod,
            PadButton::East => p.gait = GaitKind::Ripple,
            PadButton::West => p.gait = GaitKind::Wave,
            PadButton::North => p.gait = GaitKind::Tetrapod,
            PadButton::DPadUp => p.height = (p.height + HEIGHT_STEP).min(l.max_height),
            PadButton::DPadDown => p.height = (p.height - HEIGHT_STEP).max(-l.max_height),
            PadButton::DPadLeft => p.roll = (p.roll - TILT_STEP).max(-l.max_tilt),
            PadButton::DPadRight => p.roll = (p.roll + TILT_STEP).min(l.max_tilt),
            // positive pitch lowers the nose
            PadButton::LeftBumper => p.pitch = (p.pitch - TILT_STEP).max(-l.max_tilt),
            PadButton::RightBumper => p.pitch = (p.pitch + TILT_STEP).min(l.max_tilt),
            // a stick off centre is ignored until centred; centred ones walk at once
            PadButton::Start => self.latched = !self.sticks_centred(),
            PadButton::Select => return PadRequest::StopSequence,
        }
        PadRequest::None
    }
}

/// `(forward, lateral)` whose `hypot` is at most `max`: the engine checks the speed after
/// rounding, so a pair on the circle may come out an ulp above it; this scales it back.
fn within_speed(forward: f64, lateral: f64, max: f64) -> (f64, f64) {
    let (mut f, mut l) = (forward, lateral);
    for _ in 0..4 {
        if hexabot::math::hypot(f, l) <= max {
            return (f, l);
        }
        let k = max / hexabot::math::hypot(f, l) * (1.0 - f64::EPSILON);
        f *= k;
        l *= k;
    }
    (0.0, 0.0) // not reached for finite inputs within the circle's rounding
}

/// Where the pad's events come from (the command's adapter around a gamepad library, or
/// a script in a test): the events of the pad in use since the last call, one at a time.
pub trait PadEvents {
    /// The next event, or `None` when there is none now (never blocks).
    fn next_event(&mut self) -> Option<PadEvent>;
}

/// A gamepad as the drive's [`CommandInput`] (module documentation); Select adds to
/// `stops`, the drive's stop-request counter.
pub struct PadInput<'a, E: PadEvents> {
    events: E,
    mapping: PadMapping,
    stops: &'a AtomicU32,
}

impl<'a, E: PadEvents> PadInput<'a, E> {
    /// The mapping fed by `events`; stop requests counted in `stops`.
    pub fn new(events: E, mapping: PadMapping, stops: &'a AtomicU32) -> Self {
        PadInput { events, mapping, stops }
    }

    /// The mapping's state.
    pub fn mapping(&self) -> &PadMapping {
        &self.mapping
    }
}

impl<E: PadEvents> CommandInput for PadInput<'_, E> {
    fn poll(&mut self, _t: f64) -> Option<LiveCommand> {
        let mut hold = false;
        while let Some(event) = self.events.next_event() {
            match self.mapping.apply(event) {
                PadRequest::None => {}
                PadRequest::StopSequence => {
                    self.stops.fetch_add(1, Ordering::SeqCst);
                }
                PadRequest::Hold => hold = true,
            }
        }
        // connected: the pad's state refreshes the command; just disconnected: zero
        // velocity, pose kept (stop and hold now); then silent (the watchdog holds)
        (self.mapping.connected() || hold).then(|| self.mapping.command())
    }
}
