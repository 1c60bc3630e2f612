//! The body's planned motion: velocity commands, piecewise constant over time.
//!
//! A [`BodyCommand`] is a twist in the body frame: forward velocity (along body x), lateral
//! velocity (along body y, to the left) and yaw rate (about the vertical). A [`Scenario`]
//! is a list of segments, each a command held for a duration. The body's planar pose
//! (x, y, yaw in the world) is the exact integral of the commands: over a segment of
//! constant twist (vx, vy, ω) starting at yaw ψ0, after a time τ,
//!
//! ```text
//! yaw = ψ0 + ωτ
//! [x, y] = [x0, y0] + R(ψ0) · [ vx·S − vy·C,  vx·C + vy·S ],
//! S = sin(ωτ)/ω,  C = (1 − cos ωτ)/ω          (S → τ, C → ωτ²/2 as ω → 0)
//! ```
//!
//! — an arc of a circle, or a straight line when ω = 0. After the last segment the last
//! command continues (the gait planner looks half a cycle ahead).
//!
//! **Body pose while walking.** The planar pose is the *heading frame*: level, at the
//! standing height. Each segment may also give the body's offset from it, a [`BodyTarget`]
//! ([`Scenario::with_body`]): a [`BodyPose`] (translation in the heading frame — forward,
//! lateral, height — and roll, pitch, yaw relative to the heading) reached `ramp` s into
//! the segment from the previous segment's (standing before the first), every component
//! along the quintic smoothstep σ(u) = 10u³ − 15u⁴ + 6u⁵, u = τ/ramp (zero velocity and
//! acceleration at both ends), then held to the segment's end.

use crate::hexapod::body_pose::BodyPose;
use crate::kernels::trig::sin_cos;
use crate::math;
use alloc::{format, string::String, vec, vec::Vec};
use nalgebra::{IsometryMatrix3, Rotation3, Translation3};
use thiserror::Error;

/// A velocity command in the body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyCommand {
    /// Velocity along body x (forward), m/s.
    pub forward: f64,
    /// Velocity along body y (to the left), m/s.
    pub lateral: f64,
    /// Rate of turn about the vertical (counter-clockwise seen from above), rad/s.
    pub yaw_rate: f64,
}

impl BodyCommand {
    /// Linear speed √(forward² + lateral²), m/s.
    pub fn speed(&self) -> f64 {
        math::hypot(self.forward, self.lateral)
    }
}

/// A command held for a duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// How long, s (> 0).
    pub duration: f64,
    /// The command.
    pub command: BodyCommand,
}

/// The body's pose in the ground plane: position (m) and heading (rad) in the world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarPose {
    /// World x, m.
    pub x: f64,
    /// World y, m.
    pub y: f64,
    /// Heading: angle of body x from world x about world z, rad (not wrapped).
    pub yaw: f64,
}

/// The rotation about world z by the heading whose sine and cosine are `s`, `c`.
#[inline(always)]
pub(crate) fn heading_rotation(s: f64, c: f64) -> nalgebra::Matrix3<f64> {
    #[rustfmt::skip]
    let r = nalgebra::Matrix3::new(
        c, -s, 0.0,
        s, c, 0.0,
        0.0, 0.0, 1.0,
    );
    r
}

impl PlanarPose {
    /// The body pose in the world with the body frame `height` m above the ground, level.
    #[inline]
    pub fn world_from_body(&self, height: f64) -> IsometryMatrix3<f64> {
        let (s, c) = sin_cos(self.yaw);
        IsometryMatrix3::from_parts(
            Translation3::new(self.x, self.y, height),
            Rotation3::from_matrix_unchecked(heading_rotation(s, c)),
        )
    }

    /// Pose after holding `c` for `tau` s (closed form in the module documentation).
    ///
    /// ```
    /// use hexabot::hexapod::body_trajectory::{BodyCommand, PlanarPose};
    /// let c = BodyCommand { forward: 0.1, lateral: 0.0, yaw_rate: std::f64::consts::PI };
    /// let p = PlanarPose::default().advanced(&c, 1.0); // half a turn of radius 0.1/π m
    /// assert!((p.x).abs() < 1e-15 && (p.y - 0.2 / std::f64::consts::PI).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn advanced(&self, c: &BodyCommand, tau: f64) -> PlanarPose {
        self.advanced_from_heading(c, tau, sin_cos(self.yaw))
    }

    /// [`advanced`](Self::advanced) with `(sin, cos)` of this pose's yaw given.
    #[inline]
    fn advanced_from_heading(&self, c: &BodyCommand, tau: f64, (sy, cy): (f64, f64)) -> PlanarPose {
        let a = c.yaw_rate * tau;
        // S = sin(a)/ω and C = (1 − cos a)/ω, as τ·sinc(a) and τ·(1 − cos a)/a.
        let (s, cc) = if a.abs() < 1e-4 {
            let a2 = a * a;
            (tau * (1.0 - a2 / 6.0 + a2 * a2 / 120.0), tau * a * (0.5 - a2 / 24.0))
        } else {
            let (sn, cs) = sin_cos(a);
            (tau * sn / a, tau * (1.0 - cs) / a)
        };
        let dx = c.forward * s - c.lateral * cc;
        let dy = c.forward * cc + c.lateral * s;
        PlanarPose {
            x: self.x + cy * dx - sy * dy,
            y: self.y + sy * dx + cy * dy,
            yaw: self.yaw + a,
        }
    }
}

/// The body pose a segment ramps to ([`Scenario::with_body`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyTarget {
    /// The body's offset from the heading frame: translation in the heading frame (x
    /// forward, y left, z up), m, and roll, pitch, yaw relative to the heading, rad
    /// (R = Rz(yaw)·Ry(pitch)·Rx(roll); positive pitch puts the nose down).
    pub pose: BodyPose,
    /// Time from the segment's start to reach it, s, in (0, the segment's duration].
    pub ramp: f64,
}

/// Largest body offset from the heading frame along any axis, m (no hexapod's body moves
/// half a metre over its feet).
pub const MAX_BODY_OFFSET: f64 = 0.5;
/// Largest body roll or pitch, rad (60°).
pub const MAX_BODY_TILT: f64 = core::f64::consts::FRAC_PI_3;
/// Largest body yaw relative to the heading, rad (90°).
pub const MAX_BODY_YAW: f64 = core::f64::consts::FRAC_PI_2;

/// The quintic smoothstep σ(u) = 10u³ − 15u⁴ + 6u⁵ on [0, 1] (clamped outside):
/// σ(0) = 0, σ(1) = 1, σ' and σ'' zero at both ends.
#[inline]
fn smoothstep5(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
}

/// Largest body speed a scenario may command, m/s (about thirty times the fastest
/// hexapods built).
pub const MAX_BODY_SPEED: f64 = 10.0;
/// Largest yaw rate a scenario may command, rad/s (two turns a second).
pub const MAX_YAW_RATE: f64 = 4.0 * core::f64::consts::PI;
/// Longest scenario (one segment or all of them), s: a day.
pub const MAX_DURATION: f64 = 86_400.0;

/// Why a list of segments is not a scenario.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// A command or a duration is outside the walk's domain ([`MAX_BODY_SPEED`],
    /// [`MAX_YAW_RATE`], [`MAX_DURATION`]).
    #[error(
        "segment {segment}: {field} = {value:e} is outside the walk's domain: its magnitude must be at most {bound}"
    )]
    OutOfDomain {
        /// 1-based segment index (0 for the scenario's total duration).
        segment: usize,
        /// `forward [m/s]`, `lateral [m/s]`, `yaw_rate [rad/s]` or `duration [s]`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The bound on its magnitude, in the field's unit.
        bound: f64,
    },
    /// No segments.
    #[error("a scenario needs at least one segment")]
    Empty,
    /// Not one body target per segment.
    #[error("{given} body targets for {segments} segments: give one per segment")]
    BodyCount {
        /// Body targets given.
        given: usize,
        /// Segments.
        segments: usize,
    },
    /// A body target's number is not finite or beyond its bound ([`MAX_BODY_OFFSET`],
    /// [`MAX_BODY_TILT`], [`MAX_BODY_YAW`]; the ramp in (0, duration]).
    #[error("segment {segment}: body {field} = {value:e} is outside its range: {range}")]
    Body {
        /// 1-based segment index.
        segment: usize,
        /// `forward [m]`, `lateral [m]`, `height [m]`, `roll [rad]`, `pitch [rad]`,
        /// `yaw [rad]` or `ramp [s]`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The range, with its unit.
        range: String,
    },
    /// A duration is not positive and finite.
    #[error("segment {segment}: duration {value} s must be positive and finite")]
    Duration {
        /// 1-based segment index.
        segment: usize,
        /// The value given, s.
        value: f64,
    },
    /// A command value is not finite.
    #[error("segment {segment}: {field} = {value} is not a finite number")]
    NonFinite {
        /// 1-based segment index.
        segment: usize,
        /// `forward [m/s]`, `lateral [m/s]` or `yaw_rate [rad/s]`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Commands over time, with the body's pose at the start of every segment precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    segments: Vec<Segment>,
    /// Start time (s) and pose of every segment.
    starts: Vec<(f64, PlanarPose)>,
    /// (sin, cos) of every segment's starting yaw.
    start_headings: Vec<(f64, f64)>,
    duration: f64,
    /// The body target of every segment; empty: the body stays level at standing height.
    body: Vec<BodyTarget>,
}

impl Scenario {
    /// A scenario from segments, starting at the world origin heading along world x.
    ///
    /// ```
    /// use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario, Segment};
    /// let fwd = BodyCommand { forward: 0.05, ..Default::default() };
    /// let s = Scenario::new(vec![Segment { duration: 2.0, command: fwd }]).unwrap();
    /// assert!((s.pose_at(2.0).x - 0.1).abs() < 1e-15);
    /// ```
    pub fn new(segments: Vec<Segment>) -> Result<Self, ScenarioError> {
        // The domain: far beyond any legged robot, small enough that poses and step
        // lengths stay finite and exact to well below a micrometre.
        let out_of = |segment, field, value: f64, bound: f64| {
            (value.abs() > bound).then_some(ScenarioError::OutOfDomain {
                segment,
                field,
                value,
                bound,
            })
        };
        if segments.is_empty() {
            return Err(ScenarioError::Empty);
        }
        let mut starts = Vec::with_capacity(segments.len());
        let (mut t, mut pose) = (0.0, PlanarPose::default());
        for (i, seg) in segments.iter().enumerate() {
            let segment = i + 1;
            if !(seg.duration.is_finite() && seg.duration > 0.0) {
                return Err(ScenarioError::Duration {
                    segment,
                    value: seg.duration,
                });
            }
            let c = seg.command;
            for (field, value) in [
                ("forward [m/s]", c.forward),
                ("lateral [m/s]", c.lateral),
                ("yaw_rate [rad/s]", c.yaw_rate),
            ] {
                if !value.is_finite() {
                    return Err(ScenarioError::NonFinite { segment, field, value });
                }
            }
            let speed = math::hypot(c.forward, c.lateral);
            if let Some(e) = out_of(segment, "speed [m/s]", speed, MAX_BODY_SPEED)
                .or_else(|| out_of(segment, "yaw_rate [rad/s]", c.yaw_rate, MAX_YAW_RATE))
                .or_else(|| out_of(segment, "duration [s]", seg.duration, MAX_DURATION))
            {
                return Err(e);
            }
            starts.push((t, pose));
            pose = pose.advanced(&c, seg.duration);
            t += seg.duration;
        }
        if let Some(e) = out_of(0, "total duration [s]", t, MAX_DURATION) {
            return Err(e);
        }
        let start_headings = starts.iter().map(|(_, p)| sin_cos(p.yaw)).collect();
        Ok(Scenario {
            segments,
            starts,
            start_headings,
            duration: t,
            body: Vec::new(),
        })
    }

    /// The same scenario with a body target per segment (module documentation), checked:
    /// one per segment, finite, within [`MAX_BODY_OFFSET`], [`MAX_BODY_TILT`],
    /// [`MAX_BODY_YAW`], and a ramp in (0, the segment's duration].
    ///
    /// ```
    /// use hexabot::hexapod::body_pose::BodyPose;
    /// use hexabot::hexapod::body_trajectory::{BodyCommand, BodyTarget, Scenario};
    /// let fwd = BodyCommand { forward: 0.05, ..Default::default() };
    /// // Lower the body 20 mm and pitch it 5° nose-down over the first 2 s.
    /// let low = BodyPose { translation: nalgebra::Vector3::new(0.0, 0.0, -0.02), pitch: 5f64.to_radians(), ..Default::default() };
    /// let s = Scenario::constant(fwd, 6.0).unwrap().with_body(vec![BodyTarget { pose: low, ramp: 2.0 }]).unwrap();
    /// assert_eq!(s.body_pose_at(0.0), BodyPose::default());
    /// assert!((s.body_pose_at(1.0).translation.z + 0.01).abs() < 1e-15); // half-way at half the ramp
    /// assert_eq!(s.body_pose_at(4.0), low);
    /// ```
    pub fn with_body(mut self, body: Vec<BodyTarget>) -> Result<Self, ScenarioError> {
        if body.len() != self.segments.len() {
            return Err(ScenarioError::BodyCount {
                given: body.len(),
                segments: self.segments.len(),
            });
        }
        for (i, (b, seg)) in body.iter().zip(&self.segments).enumerate() {
            let p = &b.pose;
            let bound = |field, value: f64, max: f64, unit: &str| {
                (!(value.is_finite() && value.abs() <= max)).then(|| ScenarioError::Body {
                    segment: i + 1,
                    field,
                    value,
                    range: format!("[-{max}, {max}] {unit}"),
                })
            };
            let checks = [
                bound("forward [m]", p.translation.x, MAX_BODY_OFFSET, "m"),
                bound("lateral [m]", p.translation.y, MAX_BODY_OFFSET, "m"),
                bound("height [m]", p.translation.z, MAX_BODY_OFFSET, "m"),
                bound("roll [rad]", p.roll, MAX_BODY_TILT, "rad"),
                bound("pitch [rad]", p.pitch, MAX_BODY_TILT, "rad"),
                bound("yaw [rad]", p.yaw, MAX_BODY_YAW, "rad"),
                (!(b.ramp > 0.0 && b.ramp <= seg.duration)).then(|| ScenarioError::Body {
                    segment: i + 1,
                    field: "ramp [s]",
                    value: b.ramp,
                    range: format!("(0, {}] s (the segment's duration)", seg.duration),
                }),
            ];
            if let Some(e) = checks.into_iter().flatten().next() {
                return Err(e);
            }
        }
        self.body = body;
        Ok(self)
    }

    /// The body targets, one per segment (empty when the body stays level at standing).
    pub fn body_targets(&self) -> &[BodyTarget] {
        &self.body
    }

    /// The body's offset from the heading frame at time `t` (s): the previous segment's
    /// target (standing before the first) ramped to this segment's along the quintic
    /// smoothstep (module documentation); standing throughout without body targets.
    #[inline]
    pub fn body_pose_at(&self, t: f64) -> BodyPose {
        if self.body.is_empty() {
            return BodyPose::default();
        }
        let i = self.segment_index(t);
        let from = if i == 0 {
            BodyPose::default()
        } else {
            self.body[i - 1].pose
        };
        let to = self.body[i];
        let u = smoothstep5((t - self.starts[i].0) / to.ramp);
        let mix = |a: f64, b: f64| a + (b - a) * u;
        BodyPose {
            translation: from.translation + (to.pose.translation - from.translation) * u,
            roll: mix(from.roll, to.pose.roll),
            pitch: mix(from.pitch, to.pose.pitch),
            yaw: mix(from.yaw, to.pose.yaw),
        }
    }

    /// One command held for `duration` s.
    pub fn constant(command: BodyCommand, duration: f64) -> Result<Self, ScenarioError> {
        Self::new(vec![Segment { duration, command }])
    }

    /// Total duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    #[inline]
    fn segment_index(&self, t: f64) -> usize {
        // partition_point: the number of segments starting at or before t.
        self.starts.partition_point(|s| s.0 <= t).saturating_sub(1)
    }

    /// The command in force at time `t` (s); the last one after the end, the first before 0.
    #[inline]
    pub fn command_at(&self, t: f64) -> BodyCommand {
        self.segments[self.segment_index(t)].command
    }

    /// The body's planar pose at time `t` (s).
    #[inline]
    pub fn pose_at(&self, t: f64) -> PlanarPose {
        let i = self.segment_index(t);
        let (t0, p0) = self.starts[i];
        p0.advanced_from_heading(&self.segments[i].command, t - t0, self.start_headings[i])
    }

    /// The largest linear speed over the segments, m/s.
    pub fn max_speed(&self) -> f64 {
        self.segments.iter().map(|s| s.command.speed()).fold(0.0, f64::max)
    }

    /// The largest |yaw rate| over the segments, rad/s.
    pub fn max_yaw_rate(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| s.command.yaw_rate.abs())
            .fold(0.0, f64::max)
    }
}
