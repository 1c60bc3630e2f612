//! Jacobians of the foot and the measures derived from them.
//!
//! The geometric Jacobian of the foot in frame 0 stacks, per joint j with axis z_j
//! through origin o_j (both in frame 0, from [`frame_poses`](crate::kinematics::fk::frame_poses)):
//! revolute `[z_j × (p_foot − o_j); z_j]`, prismatic `[z_j; 0]`. Its top three rows are
//! the position Jacobian ∂p_foot/∂q (m/rad or m/m). For a leg of the report's structure
//! the 3×3 position Jacobian has the closed form of [`LegGeometry::position_jacobian`].
//!
//! [`LegGeometry::position_jacobian`]: crate::LegGeometry::position_jacobian

use crate::kinematics::fk::frame_poses_unchecked;
use crate::model::error::ModelError;
use crate::model::LegModel;
use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Vector3};

/// 6×n geometric Jacobian of the foot in frame 0: rows (v_x, v_y, v_z, ω_x, ω_y, ω_z).
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let j = hexabot::kinematics::jacobian::geometric_jacobian(&leg, &[0.0, 0.3, -1.0]).unwrap();
/// assert_eq!(j.shape(), (6, 3));
/// ```
pub fn geometric_jacobian(model: &LegModel, q: &[f64]) -> Result<Matrix6xX<f64>, ModelError> {
    model.check_joints(q, false)?;
    let poses = frame_poses_unchecked(model, q);
    let p_foot = poses.last().expect("validated models have a frame").translation.vector;
    let mut jac = Matrix6xX::zeros(model.dof());
    for (j, &i) in model.joint_frame_indices().iter().enumerate() {
        let z_j = poses[i].rotation * Vector3::z();
        let o_j = poses[i].translation.vector;
        let (lin, ang) = match model.frames()[i].joint {
            crate::JointKind::Revolute => (z_j.cross(&(p_foot - o_j)), z_j),
            _ => (z_j, Vector3::zeros()),
        };
        jac.fixed_view_mut::<3, 1>(0, j).copy_from(&lin);
        jac.fixed_view_mut::<3, 1>(3, j).copy_from(&ang);
    }
    Ok(jac)
}

/// 3×n position Jacobian of the foot in frame 0, m/rad (revolute) or m/m (prismatic).
pub fn position_jacobian(model: &LegModel, q: &[f64]) -> Result<Matrix3xX<f64>, ModelError> {
    model.check_joints(q, false)?;
    if let Some(g) = model.geometry() {
        let j = g.position_jacobian(&Vector3::new(q[0], q[1], q[2]));
        return Ok(Matrix3xX::from_column_slice(j.as_slice()));
    }
    Ok(geometric_jacobian(model, q)?.fixed_rows::<3>(0).into_owned())
}

/// Measures of a Jacobian's conditioning, from its singular values.
#[derive(Debug, Clone, PartialEq)]
pub struct Manipulability {
    /// Singular values, largest first (units of the Jacobian).
    pub singular_values: Vec<f64>,
    /// Yoshikawa's measure sqrt(det(J Jᵀ)) = product of the singular values
    /// (m³ for a 3×3 position Jacobian of revolute joints).
    pub yoshikawa: f64,
    /// σ_max / σ_min; `None` when σ_min is zero (exactly singular).
    pub condition: Option<f64>,
    /// Numeric rank: singular values above `RANK_RTOL · σ_max`.
    pub rank: usize,
    /// Smallest singular value.
    pub sigma_min: f64,
}

/// Relative tolerance for the numeric rank: σ counts when σ > RANK_RTOL · σ_max.
pub const RANK_RTOL: f64 = 1e-9;

/// Singular values, Yoshikawa manipulability, condition number and numeric rank of any
/// Jacobian (m rows × n columns). The product of singular values is taken over the
/// min(m, n) of them.
///
/// ```
/// use nalgebra::DMatrix;
/// let m = hexabot::kinematics::jacobian::manipulability(&DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5]));
/// assert_eq!(m.rank, 2);
/// assert!((m.yoshikawa - 1.0).abs() < 1e-15);
/// assert!((m.condition.unwrap() - 4.0).abs() < 1e-12);
/// ```
pub fn manipulability(jac: &DMatrix<f64>) -> Manipulability {
    if jac.is_empty() {
        return Manipulability {
            singular_values: vec![],
            yoshikawa: 0.0,
            condition: None,
            rank: 0,
            sigma_min: 0.0,
        };
    }
    let mut sv: Vec<f64> = jac.clone().svd(false, false).singular_values.iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    let sigma_max = sv[0];
    let sigma_min = *sv.last().expect("non-empty");
    let rank = sv.iter().filter(|&&s| s > RANK_RTOL * sigma_max && s > 0.0).count();
    let condition = (sigma_min > 0.0)
        .then(|| sigma_max / sigma_min)
        .filter(|c| c.is_finite());
    Manipulability {
        yoshikawa: sv.iter().product(),
        singular_values: sv,
        condition,
        rank,
        sigma_min,
    }
}
