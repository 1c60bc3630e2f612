//! Forward kinematics: every frame's pose in frame 0, and the foot.
//!
//! For any chain, the product of the modified-DH transforms
//! `base_from_frame_i = T_1^0 · T_2^1 ⋯ T_i^{i-1}`. For a leg of the report's structure
//! [`foot_position`] and [`foot_transform`] use the closed forms of [`LegGeometry`]
//! (tests check that both agree). Nothing here allocates: [`FramePoses`] holds up to
//! [`MAX_FRAMES`] poses inline.
//!
//! [`LegGeometry`]: crate::LegGeometry

use crate::model::dh::{dh_transform, JointKind};
use crate::model::domain::MAX_FRAMES;
use crate::model::error::ModelError;
use crate::model::LegModel;
use core::ops::Deref;
use nalgebra::{IsometryMatrix3, Vector3};

/// The DH parameters of row `i` with the joint variable applied: (d, alpha, r, theta).
fn row_params(model: &LegModel, i: usize, q_i: f64) -> (f64, f64, f64, f64) {
    let f = &model.frames()[i];
    match f.joint {
        JointKind::Revolute => (f.d, f.alpha, f.r, f.theta + q_i),
        JointKind::Prismatic => (f.d, f.alpha, f.r + q_i, f.theta),
        JointKind::Fixed => (f.d, f.alpha, f.r, f.theta),
    }
}

/// `base_from_frame_i` for every row of a model, frame 1 first: a fixed-capacity list
/// ([`MAX_FRAMES`] poses inline, no allocation) that reads as a slice.
///
/// [`MAX_FRAMES`]: crate::model::domain::MAX_FRAMES
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePoses {
    poses: [IsometryMatrix3<f64>; MAX_FRAMES],
    len: usize,
}

impl FramePoses {
    /// The poses as a slice, frame 1 first.
    #[inline]
    pub fn as_slice(&self) -> &[IsometryMatrix3<f64>] {
        &self.poses[..self.len]
    }

    /// The last frame's pose (the foot): T_n^0.
    #[inline]
    pub fn foot(&self) -> &IsometryMatrix3<f64> {
        &self.poses[self.len - 1] // a validated model has at least one row
    }
}

impl Deref for FramePoses {
    type Target = [IsometryMatrix3<f64>];
    #[inline]
    fn deref(&self) -> &Self::Target {
        self.as_slice()
    }
}

impl<'a> IntoIterator for &'a FramePoses {
    type Item = &'a IsometryMatrix3<f64>;
    type IntoIter = core::slice::Iter<'a, IsometryMatrix3<f64>>;
    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}

/// `base_from_frame_i` for every row i = 1..=n, by the product of the DH matrices.
/// Lengths in m; `q` in rad (revolute) or m (prismatic), one value per joint.
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let poses = hexabot::kinematics::fk::frame_poses(&leg, &[0.0, 0.0, 0.0]).unwrap();
/// assert_eq!(poses.len(), 4);
/// assert!((poses[3].translation.vector.x - 0.28).abs() < 1e-12);
/// ```
pub fn frame_poses(model: &LegModel, q: &[f64]) -> Result<FramePoses, ModelError> {
    model.check_joints(q, false)?;
    Ok(frame_poses_unchecked(model, q))
}

/// [`frame_poses`] for a `q` already checked by [`LegModel::check_joints`].
#[inline]
pub(crate) fn frame_poses_unchecked(model: &LegModel, q: &[f64]) -> FramePoses {
    let frames = model.frames();
    let mut out = FramePoses {
        poses: [IsometryMatrix3::identity(); MAX_FRAMES],
        len: frames.len(),
    };
    let mut base_from_frame = IsometryMatrix3::identity();
    let mut j = 0;
    for (i, pose) in out.poses[..frames.len()].iter_mut().enumerate() {
        let q_i = if frames[i].joint.is_joint() {
            j += 1;
            q[j - 1]
        } else {
            0.0
        };
        let (d, alpha, r, theta) = row_params(model, i, q_i);
        base_from_frame *= dh_transform(d, alpha, r, theta);
        *pose = base_from_frame;
    }
    out
}

/// The first three joint values as the closed forms take them. One 24-byte copy of the
/// slice, not three scalar stores: the closed form loads q two lanes at a time, and a
/// wide load from narrow stores would stall on store forwarding.
#[inline(always)]
pub(crate) fn first_three(q: &[f64]) -> Vector3<f64> {
    let q3: [f64; 3] = q[..3].try_into().expect("a leg with a closed form has three joints");
    Vector3::from(q3)
}

/// Pose of the last frame (the foot) in frame 0: T_n^0.
#[inline]
pub fn foot_transform(model: &LegModel, q: &[f64]) -> Result<IsometryMatrix3<f64>, ModelError> {
    model.check_joints(q, false)?;
    if let Some(g) = model.geometry() {
        return Ok(g.foot_transform(&first_three(q)));
    }
    Ok(*frame_poses_unchecked(model, q).foot())
}

/// Foot position in frame 0, m.
#[inline]
pub fn foot_position(model: &LegModel, q: &[f64]) -> Result<Vector3<f64>, ModelError> {
    model.check_joints(q, false)?;
    if let Some(g) = model.geometry() {
        return Ok(g.foot_position(&first_three(q)));
    }
    Ok(frame_poses_unchecked(model, q).foot().translation.vector)
}
