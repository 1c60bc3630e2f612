//! A joint-space move between two poses at a bounded joint speed: the start (from the
//! robot's assumed or given pose to standing) and the stop (from wherever the robot is
//! to standing).
//!
//! Every joint follows q(t) = q₀ + s(t/T)·(q₁ − q₀) with the quintic time scaling
//! (zero speed and acceleration at both ends, `control::command::TimeScaling`), whose
//! largest ds/dτ is 15/8 at τ = 1/2. With T = 15/8 · max|q₁ − q₀| / ω_max no joint moves
//! faster than ω_max, and no step between two frames is larger than ω_max·Δt.

use hexabot::control::command::TimeScaling;
use hexabot::{LegId, PerLeg};
use nalgebra::Vector3;

/// The time scaling of every ramp.
pub const SCALING: TimeScaling = TimeScaling::Quintic;
/// Largest ds/dτ of [`SCALING`]: 30τ²(1 − τ)² at τ = 1/2.
pub const PEAK_SLOPE: f64 = 15.0 / 8.0;
/// Shortest ramp, s (a move of a few hundredths of a radian still takes this long).
pub const MIN_DURATION: f64 = 0.5;

/// A planned move from `from` to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    from: PerLeg<Vector3<f64>>,
    to: PerLeg<Vector3<f64>>,
    duration: f64,
}

impl Ramp {
    /// The move from `from` to `to` (rad) with no joint faster than `max_rate` (rad/s,
    /// positive and finite; the caller checks), lasting at least [`MIN_DURATION`].
    pub fn new(from: &PerLeg<Vector3<f64>>, to: &PerLeg<Vector3<f64>>, max_rate: f64) -> Ramp {
        let largest = LegId::ALL.iter().map(|&l| (to[l] - from[l]).amax()).fold(0.0, f64::max);
        Ramp {
            from: *from,
            to: *to,
            duration: (PEAK_SLOPE * largest / max_rate).max(MIN_DURATION),
        }
    }

    /// How long it lasts, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The pose `t` seconds after the start (the end pose from `duration` on).
    pub fn at(&self, t: f64) -> PerLeg<Vector3<f64>> {
        if t >= self.duration {
            return self.to; // exactly, not within a rounding
        }
        let (s, _) = SCALING.eval(t / self.duration);
        PerLeg::from_fn(|l| self.from[l] + (self.to[l] - self.from[l]) * s)
    }
}

/// The pose with every joint at the middle of its limits (0 for a joint without limits):
/// the pose assumed for a robot whose servos have not been driven yet, when no start pose
/// is given.
pub fn mid_range_pose(model: &hexabot::HexapodModel) -> PerLeg<Vector3<f64>> {
    PerLeg::from_fn(|leg| {
        let m = &model.leg(leg).model;
        Vector3::from_fn(|j, _| m.joint(j).limits.map(|l| 0.5 * (l.lower + l.upper)).unwrap_or(0.0))
    })
}
