//! Jacobians of the foot and the measures derived from them.
//!
//! The geometric Jacobian of the foot in frame 0 stacks, per joint j with axis z_j
//! through origin o_j (both in frame 0, from [`frame_poses`](crate::kinematics::fk::frame_poses)):
//! revolute `[z_j × (p_foot − o_j); z_j]`, prismatic `[z_j; 0]`. Its top three rows are
//! the position Jacobian ∂p_foot/∂q (m/rad or m/m). For a leg of the report's structure
//! the 3×3 position Jacobian has the closed form of [`LegGeometry::position_jacobian`].
//! The Jacobians are fixed-capacity values ([`Jacobian`], up to `MAX_JOINTS` columns
//! inline) and their singular values come from a capped SVD of a fixed-size matrix:
//! nothing here allocates except [`manipulability`], which takes any `DMatrix`.
//!
//! [`LegGeometry::position_jacobian`]: crate::LegGeometry::position_jacobian

use crate::kinematics::fk::{first_three, frame_poses_unchecked};
use crate::model::domain::MAX_JOINTS;
use crate::model::error::ModelError;
use crate::model::LegModel;
use alloc::{vec, vec::Vec};
use core::ops::Index;
use nalgebra::{Const, DMatrix, Dyn, Matrix3, MatrixView, SMatrix, SVector, Vector3, U1};

/// An R×n Jacobian of a model with n ≤ [`MAX_JOINTS`] joints, stored inline (no
/// allocation): column j is the derivative with respect to joint j.
///
/// [`MAX_JOINTS`]: crate::model::domain::MAX_JOINTS
#[derive(Debug, Clone, Copy)]
pub struct Jacobian<const R: usize>(Columns<R>);

/// The columns: three of a closed form, or up to [`MAX_JOINTS`] of the DH product. The
/// closed form's matrix is written in place by the call that computes it (copying a
/// matrix just written by narrow stores stalls the wide loads of the copy).
#[derive(Debug, Clone, Copy)]
enum Columns<const R: usize> {
    Three(SMatrix<f64, R, 3>),
    Chain(SMatrix<f64, R, MAX_JOINTS>, usize),
}

/// The 6×n geometric Jacobian: rows (v_x, v_y, v_z, ω_x, ω_y, ω_z).
pub type GeometricJacobian = Jacobian<6>;
/// The 3×n position Jacobian ∂p_foot/∂q.
pub type PositionJacobian = Jacobian<3>;

impl<const R: usize> Jacobian<R> {
    /// Rows (R).
    #[inline]
    pub fn nrows(&self) -> usize {
        R
    }

    /// Columns: the model's joint count.
    #[inline]
    pub fn ncols(&self) -> usize {
        match &self.0 {
            Columns::Three(_) => 3,
            Columns::Chain(_, n) => *n,
        }
    }

    /// (rows, columns).
    #[inline]
    pub fn shape(&self) -> (usize, usize) {
        (R, self.ncols())
    }

    /// The entries in column-major order, R·n of them.
    #[inline]
    pub fn as_slice(&self) -> &[f64] {
        match &self.0 {
            Columns::Three(m) => m.as_slice(),
            Columns::Chain(m, n) => &m.as_slice()[..R * n],
        }
    }

    /// The matrix as an nalgebra view (R×n), for products and decompositions.
    #[inline]
    pub fn view(&self) -> MatrixView<'_, f64, Const<R>, Dyn, U1, Const<R>> {
        match &self.0 {
            Columns::Three(m) => m.columns(0, 3),
            Columns::Chain(m, n) => m.columns(0, *n),
        }
    }

    /// Column `j` (the derivative with respect to joint `j`).
    #[inline]
    pub fn column(&self, j: usize) -> SVector<f64, R> {
        self.view().column(j).into_owned()
    }

    /// A copy as a dynamically sized matrix (allocates).
    #[inline]
    pub fn to_dmatrix(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(R, self.ncols(), self.as_slice())
    }

    /// The columns padded with zero columns to R×[`MAX_JOINTS`].
    #[inline]
    fn padded(&self) -> SMatrix<f64, R, MAX_JOINTS> {
        let mut m = SMatrix::<f64, R, MAX_JOINTS>::zeros();
        m.as_mut_slice()[..R * self.ncols()].copy_from_slice(self.as_slice());
        m
    }
}

impl<const R: usize> PartialEq for Jacobian<R> {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl<const R: usize> Index<(usize, usize)> for Jacobian<R> {
    type Output = f64;
    #[inline]
    fn index(&self, (row, col): (usize, usize)) -> &f64 {
        let n = self.ncols();
        assert!(row < R && col < n, "entry ({row}, {col}) of a {R}×{n} Jacobian");
        &self.as_slice()[col * R + row]
    }
}

impl GeometricJacobian {
    /// The top three rows: the position Jacobian.
    #[inline]
    pub fn position(&self) -> PositionJacobian {
        Jacobian(Columns::Chain(
            self.padded().fixed_rows::<3>(0).into_owned(),
            self.ncols(),
        ))
    }
}

impl PositionJacobian {
    /// The 3×3 matrix of a three-joint chain; `None` for another joint count.
    #[inline]
    pub fn square(&self) -> Option<Matrix3<f64>> {
        match &self.0 {
            Columns::Three(m) => Some(*m),
            Columns::Chain(m, 3) => Some(m.fixed_columns::<3>(0).into_owned()),
            Columns::Chain(..) => None,
        }
    }
}

/// 6×n geometric Jacobian of the foot in frame 0: rows (v_x, v_y, v_z, ω_x, ω_y, ω_z).
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let j = hexabot::kinematics::jacobian::geometric_jacobian(&leg, &[0.0, 0.3, -1.0]).unwrap();
/// assert_eq!(j.shape(), (6, 3));
/// ```
pub fn geometric_jacobian(model: &LegModel, q: &[f64]) -> Result<GeometricJacobian, ModelError> {
    model.check_joints(q, false)?;
    Ok(geometric_jacobian_unchecked(model, q))
}

#[inline]
fn geometric_jacobian_unchecked(model: &LegModel, q: &[f64]) -> GeometricJacobian {
    let poses = frame_poses_unchecked(model, q);
    let p_foot = poses.foot().translation.vector;
    let mut jac = SMatrix::<f64, 6, MAX_JOINTS>::zeros();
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
    Jacobian(Columns::Chain(jac, model.dof()))
}

/// 3×n position Jacobian of the foot in frame 0, m/rad (revolute) or m/m (prismatic).
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let j = hexabot::kinematics::jacobian::position_jacobian(&leg, &[0.0, 0.0, 0.0]).unwrap();
/// assert!((j[(1, 0)] - 0.28).abs() < 1e-12); // turning the hip moves the stretched foot along y
/// ```
#[inline]
pub fn position_jacobian(model: &LegModel, q: &[f64]) -> Result<PositionJacobian, ModelError> {
    model.check_joints(q, false)?;
    if let Some(g) = model.geometry() {
        return Ok(Jacobian(Columns::Three(g.position_jacobian(&first_three(q)))));
    }
    Ok(geometric_jacobian_unchecked(model, q).position())
}

/// Most sweeps a singular-value decomposition may take before it is abandoned with
/// [`ModelError::SingularValues`]; a finite matrix of the numeric domain converges in a
/// few tens.
pub const SVD_MAX_ITERATIONS: usize = 1000;

/// The singular values of a 3×n position Jacobian (n ≤ [`MAX_JOINTS`]), largest first:
/// min(3, n) of them, the rest of the array zero. No allocation: the matrix is padded
/// with zero columns to 3×MAX_JOINTS, which adds only zero singular values.
pub(crate) fn position_singular_values(jac: &PositionJacobian) -> Result<([f64; 3], usize), ModelError> {
    let count = jac.ncols().min(3);
    let failure = |reason| ModelError::SingularValues {
        matrix: "position Jacobian",
        rows: 3,
        cols: jac.ncols(),
        reason,
    };
    if !jac.as_slice().iter().all(|v| v.is_finite()) {
        return Err(failure("a non-finite entry"));
    }
    let mut sv = [0.0; 3];
    if count == 0 {
        return Ok((sv, 0));
    }
    let svd = jac
        .padded()
        .try_svd(false, false, f64::EPSILON, SVD_MAX_ITERATIONS)
        .ok_or_else(|| failure("no convergence within SVD_MAX_ITERATIONS sweeps"))?;
    sv.copy_from_slice(svd.singular_values.as_slice());
    sv.sort_by(|a, b| b.total_cmp(a));
    Ok((sv, count))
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
/// min(m, n) of them. Errors: [`ModelError::SingularValues`] for a matrix with a
/// non-finite entry, or a decomposition that does not converge within
/// [`SVD_MAX_ITERATIONS`] sweeps.
///
/// ```
/// use nalgebra::DMatrix;
/// let m = hexabot::kinematics::jacobian::manipulability(&DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5])).unwrap();
/// assert_eq!(m.rank, 2);
/// assert!((m.yoshikawa - 1.0).abs() < 1e-15);
/// assert!((m.condition.unwrap() - 4.0).abs() < 1e-12);
/// ```
pub fn manipulability(jac: &DMatrix<f64>) -> Result<Manipulability, ModelError> {
    if jac.is_empty() {
        return Ok(Manipulability {
            singular_values: vec![],
            yoshikawa: 0.0,
            condition: None,
            rank: 0,
            sigma_min: 0.0,
        });
    }
    let failure = |reason| ModelError::SingularValues {
        matrix: "Jacobian",
        rows: jac.nrows(),
        cols: jac.ncols(),
        reason,
    };
    if !jac.iter().all(|v| v.is_finite()) {
        return Err(failure("a non-finite entry"));
    }
    let svd = jac
        .clone()
        .try_svd(false, false, f64::EPSILON, SVD_MAX_ITERATIONS)
        .ok_or_else(|| failure("no convergence within SVD_MAX_ITERATIONS sweeps"))?;
    let mut sv: Vec<f64> = svd.singular_values.iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    let sigma_max = sv[0];
    let sigma_min = *sv.last().expect("non-empty");
    Ok(Manipulability {
        yoshikawa: sv.iter().product(),
        condition: condition(sigma_max, sigma_min),
        rank: numeric_rank(&sv),
        singular_values: sv,
        sigma_min,
    })
}

/// σ_max / σ_min, `None` when σ_min is zero or the ratio overflows.
fn condition(sigma_max: f64, sigma_min: f64) -> Option<f64> {
    (sigma_min > 0.0)
        .then(|| sigma_max / sigma_min)
        .filter(|c| c.is_finite())
}

/// Singular values (largest first) above `RANK_RTOL · σ_max` and above zero.
pub(crate) fn numeric_rank(sv: &[f64]) -> usize {
    let sigma_max = sv.first().copied().unwrap_or(0.0);
    sv.iter().filter(|&&s| s > RANK_RTOL * sigma_max && s > 0.0).count()
}
