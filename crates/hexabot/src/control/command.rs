//! What the foot is told to do: a velocity profile per axis, or a Cartesian path with
//! time scaling. Every command gives the commanded foot position x_d(t) and velocity
//! ẋ_d(t) in frame 0 (m, m/s) from closed forms, so a controller can use either, and the
//! acceleration ẍ_d(t) (m/s², [`Command::acceleration`]) for the IK reference.
//!
//! * [`Command::Velocity`]: one [`VelocityProfile`] per axis (x, y, z). The seed drives
//!   v_x = A sin(ωt), v_y = v_z = 0; the commanded position is the integral
//!   x_d(t) = x_0 + (A/ω)(cos φ − cos(ωt + φ)) for a sine (x_0 + (A/ω)(1 − cos ωt) at φ = 0).
//! * [`Command::Line`]: a straight line from the start to `to` in `duration`, with a
//!   [`TimeScaling`] s(τ), τ = t/duration: x_d = x_0 + s(τ)(to − x_0); it holds `to` after.
//! * [`Command::Ellipse`]: the elliptic step the seed mentions: centre c, radii (a, b)
//!   along the plane's axes (e1, e2), period T:
//!   x_d = c + a cos(2πt/T) e1 + b sin(2πt/T) e2, counter-clockwise from +e1 toward +e2.

use crate::math;
use core::f64::consts::TAU;
use nalgebra::Vector3;

/// Velocity along one axis as a function of time (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocityProfile {
    /// v = 0.
    Zero,
    /// v = `velocity` (m/s).
    Constant {
        /// m/s.
        velocity: f64,
    },
    /// v = amplitude · sin(omega·t + phase).
    Sine {
        /// m/s.
        amplitude: f64,
        /// Angular frequency, rad/s.
        omega: f64,
        /// Phase at t = 0, rad.
        phase: f64,
    },
}

impl VelocityProfile {
    /// Velocity at time `t` (s), m/s.
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        match *self {
            VelocityProfile::Zero => 0.0,
            VelocityProfile::Constant { velocity } => velocity,
            VelocityProfile::Sine {
                amplitude,
                omega,
                phase,
            } => amplitude * math::sin(omega * t + phase),
        }
    }

    /// (displacement, velocity) at `t` together (one sine and cosine for a sine profile).
    #[inline(always)]
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match *self {
            VelocityProfile::Sine {
                amplitude,
                omega,
                phase,
            } if omega != 0.0 => {
                let (s, c) = crate::kernels::trig::sin_cos(omega * t + phase);
                let c0 = if phase == 0.0 { 1.0 } else { math::cos(phase) };
                (amplitude / omega * (c0 - c), amplitude * s)
            }
            // the closed forms of `displacement` and `velocity`, written out
            VelocityProfile::Zero => (0.0, 0.0),
            VelocityProfile::Constant { velocity } => (velocity * t, velocity),
            VelocityProfile::Sine { .. } => (self.displacement(t), self.velocity(t)),
        }
    }

    /// [`eval`](Self::eval) at four times (s) at once, with the same bits: a sine
    /// profile's four sines in one [`trig::sin_cos_lanes`](crate::kernels::trig::sin_cos_lanes) call.
    #[inline(always)]
    pub(crate) fn eval4(&self, t: [f64; 4]) -> [(f64, f64); 4] {
        match *self {
            VelocityProfile::Sine {
                amplitude,
                omega,
                phase,
            } if omega != 0.0 => {
                let x = [
                    omega * t[0] + phase,
                    omega * t[1] + phase,
                    omega * t[2] + phase,
                    omega * t[3] + phase,
                ];
                let (s, c) = crate::kernels::trig::sin_cos_lanes(x);
                let c0 = if phase == 0.0 { 1.0 } else { math::cos(phase) };
                let a_over_w = amplitude / omega; // `amplitude / omega * x` is (amplitude / omega) · x
                let mut out = [(0.0, 0.0); 4];
                for i in 0..4 {
                    out[i] = (a_over_w * (c0 - c[i]), amplitude * s[i]);
                }
                out
            }
            // loops, not closures: a closure would be compiled without the caller's target
            // features (and here it was not inlined)
            VelocityProfile::Zero => [(0.0, 0.0); 4],
            _ => {
                let mut out = [(0.0, 0.0); 4];
                for i in 0..4 {
                    out[i] = self.eval(t[i]);
                }
                out
            }
        }
    }

    /// Displacement ∫_0^t v dτ, m (closed form).
    ///
    /// ```
    /// use hexabot::control::command::VelocityProfile;
    /// let v = VelocityProfile::Sine { amplitude: 0.07, omega: std::f64::consts::FRAC_PI_2, phase: 0.0 };
    /// // (A/ω)(1 − cos ωt) at t = 2 s: 2A/ω.
    /// assert!((v.displacement(2.0) - 2.0 * 0.07 / std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn displacement(&self, t: f64) -> f64 {
        match *self {
            VelocityProfile::Zero => 0.0,
            VelocityProfile::Constant { velocity } => velocity * t,
            VelocityProfile::Sine {
                amplitude,
                omega,
                phase,
            } => {
                if omega == 0.0 {
                    amplitude * math::sin(phase) * t
                } else {
                    amplitude / omega * (math::cos(phase) - math::cos(omega * t + phase))
                }
            }
        }
    }
}

/// Time scaling s(τ) of a path, τ ∈ [0, 1] → s ∈ [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum TimeScaling {
    /// s = τ: constant speed (velocity jumps at both ends).
    #[default]
    Linear,
    /// s = 3τ² − 2τ³: zero velocity at both ends.
    Cubic,
    /// s = 10τ³ − 15τ⁴ + 6τ⁵: zero velocity and acceleration at both ends.
    Quintic,
}

impl TimeScaling {
    /// Stable identifier: `linear`, `cubic`, `quintic`.
    pub fn as_str(self) -> &'static str {
        match self {
            TimeScaling::Linear => "linear",
            TimeScaling::Cubic => "cubic",
            TimeScaling::Quintic => "quintic",
        }
    }

    /// (s(τ), ds/dτ) for τ clamped to [0, 1]; ds/dτ = 0 outside (0, 1).
    #[inline]
    pub fn eval(self, tau: f64) -> (f64, f64) {
        if tau <= 0.0 {
            return (0.0, 0.0);
        }
        if tau >= 1.0 {
            return (1.0, 0.0);
        }
        let t2 = tau * tau;
        match self {
            TimeScaling::Linear => (tau, 1.0),
            TimeScaling::Cubic => (3.0 * t2 - 2.0 * t2 * tau, 6.0 * tau - 6.0 * t2),
            TimeScaling::Quintic => (
                t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
                30.0 * t2 * (1.0 - 2.0 * tau + t2),
            ),
        }
    }
}

/// A coordinate plane of frame 0, with its two in-plane unit axes (e1, e2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Plane {
    /// e1 = x, e2 = y.
    Xy,
    /// e1 = x, e2 = z (the vertical plane of a forward step).
    Xz,
    /// e1 = y, e2 = z.
    Yz,
}

impl Plane {
    /// Stable identifier: `xy`, `xz`, `yz`.
    pub fn as_str(self) -> &'static str {
        match self {
            Plane::Xy => "xy",
            Plane::Xz => "xz",
            Plane::Yz => "yz",
        }
    }

    /// The in-plane unit axes (e1, e2) and the normal e1 × e2.
    pub fn axes(self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (e1, e2) = match self {
            Plane::Xy => (Vector3::x(), Vector3::y()),
            Plane::Xz => (Vector3::x(), Vector3::z()),
            Plane::Yz => (Vector3::y(), Vector3::z()),
        };
        (e1, e2, e1.cross(&e2))
    }
}

/// The part of a position error that is off a command's axis ([`Command::off_axis_measure`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OffAxis {
    /// The error along the frame-0 axes marked `true` (a velocity command's zero axes).
    Axes([bool; 3]),
    /// The error perpendicular to this unit direction (a line).
    Perpendicular(Vector3<f64>),
    /// The error along this unit normal (an ellipse's plane).
    Along(Vector3<f64>),
    /// All of the error (a line of zero length).
    All,
}

impl OffAxis {
    /// |off-axis part of `error`|², m² for an error in m.
    #[inline(always)]
    pub fn squared(&self, error: &Vector3<f64>) -> f64 {
        match self {
            OffAxis::Axes(mask) => {
                let mut sum = 0.0;
                for i in 0..3 {
                    if mask[i] {
                        sum += error[i] * error[i];
                    }
                }
                sum
            }
            OffAxis::Perpendicular(u) => (error - u * u.dot(error)).norm_squared(),
            OffAxis::Along(n) => math::powi(n.dot(error), 2),
            OffAxis::All => error.norm_squared(),
        }
    }
}

/// The commanded foot motion (frame 0, SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// A velocity profile per axis (x, y, z), from the start position.
    Velocity([VelocityProfile; 3]),
    /// A straight line from the start position to `to` (m) in `duration` (s).
    Line {
        /// End point in frame 0, m.
        to: Vector3<f64>,
        /// Time to get there, s (> 0).
        duration: f64,
        /// Time scaling along the line.
        scaling: TimeScaling,
    },
    /// The elliptic step: c + a cos(2πt/T) e1 + b sin(2πt/T) e2.
    Ellipse {
        /// Centre in frame 0, m.
        centre: Vector3<f64>,
        /// Radii (a along e1, b along e2), m (> 0).
        radii: [f64; 2],
        /// The plane of the ellipse.
        plane: Plane,
        /// Period T, s (> 0).
        period: f64,
    },
}

/// Commanded foot position (m) and velocity (m/s) at one instant, frame 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// x_d, m.
    pub position: Vector3<f64>,
    /// ẋ_d, m/s.
    pub velocity: Vector3<f64>,
}

impl Command {
    /// Commanded position and velocity at time `t` (s) for a foot that started at
    /// `start` (m, frame 0).
    ///
    /// ```
    /// use hexabot::control::command::{Command, TimeScaling};
    /// use nalgebra::Vector3;
    /// let line = Command::Line { to: Vector3::new(0.2, 0.0, 0.0), duration: 2.0, scaling: TimeScaling::Linear };
    /// let target = line.target(&Vector3::zeros(), 1.0);
    /// assert!((target.position.x - 0.1).abs() < 1e-15);
    /// assert!((target.velocity.x - 0.1).abs() < 1e-15); // m/s
    /// ```
    #[inline(always)]
    pub fn target(&self, start: &Vector3<f64>, t: f64) -> Target {
        match self {
            Command::Velocity(p) => {
                let (x, y, z) = (p[0].eval(t), p[1].eval(t), p[2].eval(t));
                Target {
                    position: start + Vector3::new(x.0, y.0, z.0),
                    velocity: Vector3::new(x.1, y.1, z.1),
                }
            }
            Command::Line { to, duration, scaling } => {
                let (s, ds) = scaling.eval(t / duration);
                let delta = to - start;
                Target {
                    position: start + delta * s,
                    velocity: delta * (ds / duration),
                }
            }
            Command::Ellipse {
                centre,
                radii,
                plane,
                period,
            } => {
                let w = TAU / period;
                let (s, c) = crate::kernels::trig::sin_cos(w * t);
                ellipse_target(centre, radii, *plane, w, s, c)
            }
        }
    }

    /// [`target`](Self::target) at four times `t` (s) at once, with the same bits: the
    /// sines of a velocity profile or an ellipse for all four in one
    /// [`trig::sin_cos4`](crate::kernels::trig::sin_cos4) call (the simulation evaluates four Euler
    /// steps' targets together).
    ///
    /// ```
    /// use hexabot::control::command::{Command, VelocityProfile};
    /// use nalgebra::Vector3;
    /// let sine = VelocityProfile::Sine { amplitude: 0.07, omega: 1.5, phase: 0.2 };
    /// let cmd = Command::Velocity([sine, VelocityProfile::Zero, VelocityProfile::Constant { velocity: 0.01 }]);
    /// let start = Vector3::new(0.1, 0.05, -0.08);
    /// let t = [0.0, 0.001, 0.002, 2.5];
    /// let four = cmd.targets4(&start, t);
    /// for i in 0..4 {
    ///     assert_eq!(four[i], cmd.target(&start, t[i]));
    /// }
    /// ```
    #[inline]
    pub fn targets4(&self, start: &Vector3<f64>, t: [f64; 4]) -> [Target; 4] {
        crate::kernels::dispatch::dispatch_serial!(self.targets4_inline(start, t))
    }

    /// [`targets4`](Self::targets4) without a dispatch of its own, for callers already
    /// inside one.
    #[inline(always)]
    pub(crate) fn targets4_inline(&self, start: &Vector3<f64>, t: [f64; 4]) -> [Target; 4] {
        match self {
            Command::Velocity(p) => {
                let (x, y, z) = (p[0].eval4(t), p[1].eval4(t), p[2].eval4(t));
                let mut out = [zero_target(); 4];
                for i in 0..4 {
                    out[i] = Target {
                        position: start + Vector3::new(x[i].0, y[i].0, z[i].0),
                        velocity: Vector3::new(x[i].1, y[i].1, z[i].1),
                    };
                }
                out
            }
            Command::Line { .. } => {
                let mut out = [zero_target(); 4];
                for i in 0..4 {
                    out[i] = self.target(start, t[i]);
                }
                out
            }
            Command::Ellipse {
                centre,
                radii,
                plane,
                period,
            } => {
                let w = TAU / period;
                let (s, c) = crate::kernels::trig::sin_cos_lanes([w * t[0], w * t[1], w * t[2], w * t[3]]);
                let mut out = [zero_target(); 4];
                for i in 0..4 {
                    out[i] = ellipse_target(centre, radii, *plane, w, s[i], c[i]);
                }
                out
            }
        }
    }

    /// The part of a position error `error = x − x_d` (m) that lies off the command's
    /// axis, m: for a velocity command, the error along the axes whose profile is
    /// [`VelocityProfile::Zero`]; for a line, the error perpendicular to it; for an
    /// ellipse, the error normal to its plane.
    pub fn off_axis(&self, start: &Vector3<f64>, error: &Vector3<f64>) -> f64 {
        math::sqrt(self.off_axis_squared(start, error))
    }

    /// The square of [`off_axis`](Self::off_axis), m² (no square root, for hot loops).
    #[inline]
    pub fn off_axis_squared(&self, start: &Vector3<f64>, error: &Vector3<f64>) -> f64 {
        self.off_axis_measure(start).squared(error)
    }

    /// What "off the commanded axis" means for this command started at `start` (m),
    /// worked out once (which axes, the line's unit direction, the ellipse's normal), for
    /// a loop that measures many errors: [`OffAxis::squared`].
    ///
    /// ```
    /// use hexabot::control::command::{Command, TimeScaling};
    /// use nalgebra::Vector3;
    /// let line = Command::Line { to: Vector3::new(0.2, 0.0, 0.0), duration: 2.0, scaling: TimeScaling::Linear };
    /// let off = line.off_axis_measure(&Vector3::zeros());
    /// let e = Vector3::new(0.5, 0.003, -0.004);
    /// assert_eq!(off.squared(&e), line.off_axis_squared(&Vector3::zeros(), &e));
    /// assert!((off.squared(&e) - 25e-6).abs() < 1e-18); // m²: the x part is along the line
    /// ```
    pub fn off_axis_measure(&self, start: &Vector3<f64>) -> OffAxis {
        match self {
            Command::Velocity(p) => OffAxis::Axes(p.map(|p| p == VelocityProfile::Zero)),
            Command::Line { to, .. } => match (to - start).try_normalize(1e-12) {
                Some(u) => OffAxis::Perpendicular(u),
                None => OffAxis::All,
            },
            Command::Ellipse { plane, .. } => OffAxis::Along(plane.axes().2),
        }
    }

    /// Stable identifier of the kind: `velocity`, `line`, `ellipse`.
    pub fn kind(&self) -> &'static str {
        match self {
            Command::Velocity(_) => "velocity",
            Command::Line { .. } => "line",
            Command::Ellipse { .. } => "ellipse",
        }
    }
}

impl TimeScaling {
    /// (s(τ), ds/dτ, d²s/dτ²) for τ clamped to [0, 1]; both derivatives are 0 outside
    /// (0, 1) (the linear scaling's velocity jump at the ends is not an acceleration
    /// here: it has no finite value).
    ///
    /// ```
    /// use hexabot::control::command::TimeScaling;
    /// let (s, ds, dds) = TimeScaling::Cubic.eval2(0.25);
    /// assert_eq!((s, ds, dds), (3.0 * 0.0625 - 2.0 * 0.015625, 6.0 * 0.25 - 6.0 * 0.0625, 6.0 - 12.0 * 0.25));
    /// ```
    #[inline]
    pub fn eval2(self, tau: f64) -> (f64, f64, f64) {
        let (s, ds) = self.eval(tau);
        if tau <= 0.0 || tau >= 1.0 {
            return (s, ds, 0.0);
        }
        let dds = match self {
            TimeScaling::Linear => 0.0,
            TimeScaling::Cubic => 6.0 - 12.0 * tau,
            TimeScaling::Quintic => 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau * tau),
        };
        (s, ds, dds)
    }
}

impl Command {
    /// Commanded foot acceleration ẍ_d at time `t` (s), m/s², frame 0, for a foot that
    /// started at `start` (m): the closed-form derivative of [`Command::target`]'s
    /// velocity (a line's linear time scaling has 0 inside the segment and a velocity jump
    /// at its ends, which has no finite acceleration and is not represented).
    ///
    /// ```
    /// use hexabot::control::command::{Command, Plane};
    /// use nalgebra::Vector3;
    /// let step = Command::Ellipse { centre: Vector3::zeros(), radii: [0.04, 0.02], plane: Plane::Xz, period: 2.0 };
    /// // at t = 0 the foot is at c + a·e1 and accelerates toward the centre: −a ω² e1
    /// let w = std::f64::consts::PI; // 2π / T
    /// assert!((step.acceleration(&Vector3::zeros(), 0.0) - Vector3::new(-0.04 * w * w, 0.0, 0.0)).norm() < 1e-15);
    /// ```
    #[inline]
    pub fn acceleration(&self, start: &Vector3<f64>, t: f64) -> Vector3<f64> {
        match self {
            Command::Velocity(p) => Vector3::new(p[0].rate(t), p[1].rate(t), p[2].rate(t)),
            Command::Line { to, duration, scaling } => {
                let (_, _, dds) = scaling.eval2(t / duration);
                (to - start) * (dds / (duration * duration))
            }
            Command::Ellipse {
                centre: _,
                radii,
                plane,
                period,
            } => {
                let (e1, e2, _) = plane.axes();
                let w = TAU / period;
                let (s, c) = crate::kernels::trig::sin_cos(w * t); // as in `target`
                -(e1 * (radii[0] * c) + e2 * (radii[1] * s)) * (w * w)
            }
        }
    }
}

impl VelocityProfile {
    /// dv/dt at time `t` (s), m/s²: 0, 0, or amplitude·ω·cos(ωt + phase).
    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        match *self {
            VelocityProfile::Zero | VelocityProfile::Constant { .. } => 0.0,
            VelocityProfile::Sine {
                amplitude,
                omega,
                phase,
            } => amplitude * omega * math::cos(omega * t + phase),
        }
    }
}

/// The ellipse's point and velocity at angle 2πt/T with (sin, cos) = (`s`, `c`), `w` = 2π/T
/// (rad/s): one expression for [`Command::target`] and [`Command::targets4`], so the same bits.
#[inline(always)]
fn ellipse_target(centre: &Vector3<f64>, radii: &[f64; 2], plane: Plane, w: f64, s: f64, c: f64) -> Target {
    let (e1, e2, _) = plane.axes();
    Target {
        position: centre + e1 * (radii[0] * c) + e2 * (radii[1] * s),
        velocity: (e2 * (radii[1] * c) - e1 * (radii[0] * s)) * w,
    }
}

/// A placeholder target (zero position and velocity) to fill arrays before writing them.
#[inline(always)]
fn zero_target() -> Target {
    Target {
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
    }
}
