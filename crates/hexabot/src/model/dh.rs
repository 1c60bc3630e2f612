//! The Khalil / modified Denavit–Hartenberg transform.
//!
//! Row i of a DH table gives the pose of frame i in frame i−1 as
//! `T_i^{i-1} = RotX(alpha_i) · TransX(d_i) · RotZ(theta_i) · TransZ(r_i)`
//! (the report's eq. in section 3; `docs/conventions.md`, "DH convention").
//! A revolute joint adds its variable to `theta`, a prismatic joint to `r`.

use crate::math;
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3};

/// What a DH row's joint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum JointKind {
    /// theta = q + theta_offset (q in rad).
    Revolute,
    /// r = q + r_offset (q in m).
    Prismatic,
    /// No joint variable: a rigid attachment, such as the foot.
    #[default]
    Fixed,
}

impl JointKind {
    /// The word used in leg files: `revolute`, `prismatic` or `fixed`.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
        }
    }

    /// Does the row carry a joint variable?
    pub fn is_joint(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

/// `frame_{i-1}_from_frame_i` for one modified-DH row: lengths in m, angles in rad.
///
/// ```
/// use hexabot::dh_transform;
/// let t = dh_transform(0.05, std::f64::consts::FRAC_PI_2, 0.0, 0.0).to_homogeneous();
/// // the report's T_2^1 at q2 = 0: x along x, y along z, z along −y, origin (L1, 0, 0)
/// assert!((t[(0, 3)] - 0.05).abs() < 1e-15);
/// assert!((t[(1, 2)] + 1.0).abs() < 1e-15);
/// ```
pub fn dh_transform(d: f64, alpha: f64, r: f64, theta: f64) -> IsometryMatrix3<f64> {
    let (sa, ca) = math::sin_cos(alpha);
    let (st, ct) = math::sin_cos(theta);
    // RotX(alpha)·TransX(d)·RotZ(theta)·TransZ(r), multiplied out (report, section 3)
    #[rustfmt::skip]
    let rot = Matrix3::new(
        ct,      -st,      0.0,
        ca * st, ca * ct,  -sa,
        sa * st, sa * ct,  ca,
    );
    IsometryMatrix3::from_parts(
        Translation3::new(d, -r * sa, r * ca),
        Rotation3::from_matrix_unchecked(rot),
    )
}
