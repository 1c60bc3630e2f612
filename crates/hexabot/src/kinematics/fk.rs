//! Forward kinematics: every frame's pose in frame 0, and the foot.
//!
//! For any chain, the product of the modified-DH transforms
//! `base_from_frame_i = T_1^0 · T_2^1 ⋯ T_i^{i-1}`. For a leg of the report's structure
//! [`foot_position`] and [`foot_transform`] use the closed forms of [`LegGeometry`]
//! (tests check that both agree).
//!
//! [`LegGeometry`]: crate::LegGeometry

use crate::model::dh::{dh_transform, JointKind};
use crate::model::error::ModelError;
use crate::model::LegModel;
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

/// `base_from_frame_i` for every row i = 1..=n, by the product of the DH matrices.
/// Lengths in m; `q` in rad (revolute) or m (prismatic), one value per joint.
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let poses = hexabot::kinematics::fk::frame_poses(&leg, &[0.0, 0.0, 0.0]).unwrap();
/// assert_eq!(poses.len(), 4);
/// assert!((poses[3].translation.vector.x - 0.28).abs() < 1e-12);
/// ```
pub fn frame_poses(model: &LegModel, q: &[f64]) -> Result<Vec<IsometryMatrix3<f64>>, ModelError> {
    model.check_joints(q, false)?;
    Ok(frame_poses_unchecked(model, q))
}

/// [`frame_poses`] for a `q` already checked by [`LegModel::check_joints`].
pub(crate) fn frame_poses_unchecked(model: &LegModel, q: &[f64]) -> Vec<IsometryMatrix3<f64>> {
    let mut poses = Vec::with_capacity(model.frames().len());
    let mut base_from_frame = IsometryMatrix3::identity();
    let mut j = 0;
    for i in 0..model.frames().len() {
        let q_i = if model.frames()[i].joint.is_joint() {
            j += 1;
            q[j - 1]
        } else {
            0.0
        };
        let (d, alpha, r, theta) = row_params(model, i, q_i);
        base_from_frame *= dh_transform(d, alpha, r, theta);
        poses.push(base_from_frame);
    }
    poses
}

/// Pose of the last frame (the foot) in frame 0: T_n^0.
#[inline]
pub fn foot_transform(model: &LegModel, q: &[f64]) -> Result<IsometryMatrix3<f64>, ModelError> {
    model.check_joints(q, false)?;
    if let Some(g) = model.geometry() {
        return Ok(g.foot_transform(&Vector3::new(q[0], q[1], q[2])));
    }
    Ok(*frame_poses_unchecked(model, q)
        .last()
        .expect("validated models have a frame"))
}

/// Foot position in frame 0, m.
#[inline]
pub fn foot_position(model: &LegModel, q: &[f64]) -> Result<Vector3<f64>, ModelError> {
    model.check_joints(q, false)?;
    if let Some(g) = model.geometry() {
        return Ok(g.foot_position(&Vector3::new(q[0], q[1], q[2])));
    }
    Ok(frame_poses_unchecked(model, q)
        .last()
        .expect("validated models have a frame")
        .translation
        .vector)
}
