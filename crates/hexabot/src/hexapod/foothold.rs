//! Where a swing lands: the leg's neutral foot, on the ground, under the body's planar
//! pose in the middle of the leg's next stance, so that the foot passes under its neutral
//! point half-way through that stance (Raibert's rule for a planned body motion).
//!
//! The walk ([`crate::hexapod::walk`]) takes the mid-stance pose from its scenario; the
//! live engine ([`crate::hexapod::live`]) from holding the current command until then.

use crate::hexapod::body_trajectory::PlanarPose;
use crate::hexapod::robot::{HexapodModel, LegId};
use crate::kernels::trig::sin_cos;
use nalgebra::Vector3;

/// Landing point (world, m, on the ground z = 0) of `leg` whose next stance has its middle
/// at the planar pose `mid_stance`: the leg's neutral foot under that pose.
///
/// ```
/// use hexabot::hexapod::body_trajectory::PlanarPose;
/// use hexabot::hexapod::foothold::landing_point;
/// use hexabot::{HexapodModel, LegId};
/// let robot = HexapodModel::default_robot();
/// let pose = PlanarPose { x: 0.3, y: -0.1, yaw: std::f64::consts::FRAC_PI_2 };
/// let n = robot.leg(LegId::LeftFront).neutral_foot_in_body;
/// let p = landing_point(&robot, LegId::LeftFront, &pose);
/// const ROUNDING: f64 = 1e-15; // m, a few ulp of 0.3 m
/// // a quarter turn: body x is world y, body y is world −x
/// assert!((p - nalgebra::Vector3::new(0.3 - n.y, -0.1 + n.x, 0.0)).amax() < ROUNDING);
/// ```
#[inline]
pub fn landing_point(model: &HexapodModel, leg: LegId, mid_stance: &PlanarPose) -> Vector3<f64> {
    let n = model.leg(leg).neutral_foot_in_body;
    let (s, c) = sin_cos(mid_stance.yaw);
    Vector3::new(mid_stance.x + c * n.x - s * n.y, mid_stance.y + s * n.x + c * n.y, 0.0)
}

/// Time (s) of the middle of the stance that starts at `t_touchdown` (s), for a gait of
/// duty factor `duty_factor` and cycle time `cycle_time` (s): half a stance later.
///
/// ```
/// const EXACT: f64 = 0.0; // 1.0 + 0.5·0.5·2.0 is exact in binary
/// assert!((hexabot::hexapod::foothold::mid_stance_time(1.0, 0.5, 2.0) - 1.5).abs() <= EXACT);
/// ```
#[inline]
pub fn mid_stance_time(t_touchdown: f64, duty_factor: f64, cycle_time: f64) -> f64 {
    t_touchdown + 0.5 * duty_factor * cycle_time
}
