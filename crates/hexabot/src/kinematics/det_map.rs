//! The |det J| map of a leg over a grid of its joint ranges.
//!
//! Each joint's axis has `n` evenly spaced values over [`LegModel::joint_range`], both
//! ends included (the middle of the range for `n = 1`).
//!
//! - For a leg of the report's structure, det J = −L2·L3·sin a3·ρ does not depend on q1
//!   (`docs/conventions.md`, "Singularities"): [`det_map`] walks q2 × q3 (q3 fastest) with
//!   q1 at the middle of its range and yields |det J| (m³) by the closed form.
//! - For any other chain, [`JointGridMap`] walks every joint (the last one fastest) and
//!   yields, with the position Jacobian (SI), |det J| when the chain has three joints and
//!   Yoshikawa's manipulability √det(J Jᵀ) otherwise.

use crate::kinematics::jacobian::{manipulability, position_jacobian};
use crate::model::{JointKind, JointLimits, LegModel, ModelError};
use alloc::{string::String, vec, vec::Vec};
use nalgebra::{DMatrix, Vector3};
use thiserror::Error;

/// Why a map cannot be drawn.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DetMapError {
    /// A prismatic joint without limits has no range to grid.
    #[error("joint {joint} ('{name}') is prismatic and has no limits: a map needs its range")]
    Unbounded {
        /// 1-based joint index.
        joint: usize,
        /// The joint's name.
        name: String,
    },
    /// The leg has no joint variable.
    #[error("the leg has no joints, so there is no joint space to map")]
    NoJoints,
    /// Fewer than one point per joint.
    #[error("{0} points per joint: a map needs at least one")]
    NoPoints(usize),
}

/// `n` evenly spaced values over `range`, both ends included (the middle for `n = 1`).
///
/// ```
/// use hexabot::{kinematics::det_map::grid_axis, JointLimits};
/// let a: Vec<f64> = grid_axis(JointLimits { lower: -1.0, upper: 1.0 }, 3).collect();
/// assert_eq!(a, [-1.0, 0.0, 1.0]);
/// ```
pub fn grid_axis(range: JointLimits, n: usize) -> impl Iterator<Item = f64> + Clone {
    let (lo, hi) = (range.lower, range.upper);
    (0..n).map(move |i| {
        if n == 1 {
            0.5 * (lo + hi)
        } else {
            lo + (hi - lo) * (i as f64) / ((n - 1) as f64)
        }
    })
}

fn range_of(model: &LegModel, j: usize) -> Result<JointLimits, DetMapError> {
    model.joint_range(j).ok_or_else(|| DetMapError::Unbounded {
        joint: j + 1,
        name: model.joint(j).name.clone(),
    })
}

/// One point of the closed-form map: the configuration (rad) and |det J| (m³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetMapPoint {
    /// (q1, q2, q3), rad; q1 is the middle of its range.
    pub q: Vector3<f64>,
    /// |det J|, m³.
    pub abs_det: f64,
}

/// The closed-form |det J| map over q2 × q3 (`n` points per joint, q3 fastest), for a leg
/// of the report's structure; `None` for any other chain (use [`JointGridMap`]).
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let map: Vec<_> = hexabot::kinematics::det_map::det_map(&leg, 5).unwrap().collect();
/// assert_eq!(map.len(), 25);
/// assert!(map.iter().all(|p| p.abs_det >= 0.0));
/// ```
pub fn det_map(model: &LegModel, n: usize) -> Option<impl Iterator<Item = DetMapPoint> + '_> {
    let g = model.geometry()?;
    // the geometry exists only for three revolute joints, whose ranges always exist
    let range = |j| model.joint_range(j).unwrap_or(crate::model::FULL_TURN);
    let r1 = range(0);
    let q1 = 0.5 * (r1.lower + r1.upper); // det J does not depend on q1: any value does
    let q3s = grid_axis(range(2), n);
    Some(grid_axis(range(1), n).flat_map(move |q2| {
        q3s.clone().map(move |q3| {
            let q = Vector3::new(q1, q2, q3);
            DetMapPoint {
                q,
                abs_det: g.det_jacobian(&q).abs(),
            }
        })
    }))
}

/// One point of the general map (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Joint values, rad or m.
    pub q: Vec<f64>,
    /// The 3 × dof position Jacobian at `q` (m/rad or 1 per column).
    pub jacobian: DMatrix<f64>,
    /// |det J| for three joints, else Yoshikawa's √det(J Jᵀ) (SI, mixed for mixed joints).
    pub measure: f64,
}

/// The map over every joint of any chain: `n` points per joint, last joint fastest.
#[derive(Debug, Clone)]
pub struct JointGridMap<'a> {
    model: &'a LegModel,
    axes: Vec<Vec<f64>>,
    /// Odometer over the axes; `None` once exhausted.
    index: Option<Vec<usize>>,
}

impl<'a> JointGridMap<'a> {
    /// The grid over every joint's range ([`LegModel::joint_range`]), `n ≥ 1` points each.
    ///
    /// ```
    /// let leg = hexabot::LegModel::seed_default();
    /// let map = hexabot::kinematics::det_map::JointGridMap::new(&leg, 3).unwrap();
    /// assert_eq!(map.len(), 27);
    /// ```
    pub fn new(model: &'a LegModel, n: usize) -> Result<Self, DetMapError> {
        if model.dof() == 0 {
            return Err(DetMapError::NoJoints);
        }
        if n == 0 {
            return Err(DetMapError::NoPoints(n));
        }
        let axes = (0..model.dof())
            .map(|j| range_of(model, j).map(|r| grid_axis(r, n).collect()))
            .collect::<Result<_, _>>()?;
        Ok(JointGridMap {
            model,
            axes,
            index: Some(vec![0; model.dof()]),
        })
    }

    /// Number of grid points (n^dof, saturating).
    pub fn len(&self) -> u64 {
        self.axes.iter().fold(1u64, |acc, a| acc.saturating_mul(a.len() as u64))
    }

    /// Is the grid empty? (never, once built)
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of revolute joints: the length exponent of the measure's unit.
    pub fn revolute_joints(&self) -> usize {
        (0..self.model.dof())
            .filter(|&j| self.model.joint(j).joint != JointKind::Prismatic)
            .count()
    }
}

impl Iterator for JointGridMap<'_> {
    type Item = Result<GridPoint, ModelError>;

    fn next(&mut self) -> Option<Self::Item> {
        let idx = self.index.as_mut()?;
        let q: Vec<f64> = idx.iter().zip(&self.axes).map(|(&i, a)| a[i]).collect();
        // odometer over the joints, last joint fastest
        let mut done = true;
        for j in (0..idx.len()).rev() {
            idx[j] += 1;
            if idx[j] < self.axes[j].len() {
                done = false;
                break;
            }
            idx[j] = 0;
        }
        if done {
            self.index = None;
        }
        let dof = q.len();
        Some(position_jacobian(self.model, &q).and_then(|jac| {
            let jacobian = DMatrix::from_column_slice(3, dof, jac.as_slice());
            let measure = if dof == 3 {
                jacobian.determinant().abs()
            } else {
                manipulability(&jacobian)?.yoshikawa
            };
            Ok(GridPoint { q, jacobian, measure })
        }))
    }
}
