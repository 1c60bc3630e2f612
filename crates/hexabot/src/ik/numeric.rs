//! What the numeric solvers share: the chain seen as f(q) and J(q), joint-limit
//! projection, the stationary-point kick, and the packaging of a result.
//!
//! A chain is evaluated either by the closed forms of [`LegGeometry`] (fixed 3-vectors,
//! no allocation) or by the product of DH matrices for any other table (dynamic
//! vectors); the solvers are written once, generic over the dimension `D`.

use super::{fit_revolute, wrap_angle, Branch, IkError, IkSolution, LimitSide, LimitViolation};
use crate::kinematics::geometry::LegGeometry;
use crate::model::dh::JointKind;
use crate::model::{JointLimits, LegModel};
use alloc::vec::Vec;
use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, Dyn, Matrix3, OMatrix, OVector, Vector3, U3};

/// A chain as the numeric solvers see it.
pub(crate) trait Chain<D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    /// Foot position (m) and 3×n position Jacobian (m/rad, m/m) at `q`.
    fn eval(&self, q: &OVector<f64, D>) -> (Vector3<f64>, OMatrix<f64, U3, D>);
    /// Limits and kind of joint `j`.
    fn joint(&self, j: usize) -> (JointKind, Option<JointLimits>);
    /// A length scale of the chain, m (for scale-free option defaults and the kick).
    fn length_scale(&self) -> f64;
}

/// The report's leg through its closed forms.
pub(crate) struct ClosedForm<'a> {
    pub g: &'a LegGeometry,
    pub limits: [Option<JointLimits>; 3],
}

impl Chain<U3> for ClosedForm<'_> {
    #[inline(always)]
    fn eval(&self, q: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        self.g.foot_and_jacobian(q)
    }
    #[inline(always)]
    fn joint(&self, j: usize) -> (JointKind, Option<JointLimits>) {
        (JointKind::Revolute, self.limits[j])
    }
    fn length_scale(&self) -> f64 {
        self.g.l1.abs() + self.g.l2.abs() + self.g.l3.abs()
    }
}

/// The report's leg through its closed forms without a dispatch per evaluation, for a
/// solver already inside one (`kernels::dispatch`): the same bits as [`ClosedForm`].
pub(crate) struct ClosedFormInline<'a> {
    pub g: &'a LegGeometry,
    pub limits: [Option<JointLimits>; 3],
}

impl Chain<U3> for ClosedFormInline<'_> {
    #[inline(always)]
    fn eval(&self, q: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        let k = self.g.kinematics_inline(q);
        (k.foot, k.jacobian)
    }
    #[inline(always)]
    fn joint(&self, j: usize) -> (JointKind, Option<JointLimits>) {
        (JointKind::Revolute, self.limits[j])
    }
    fn length_scale(&self) -> f64 {
        self.g.l1.abs() + self.g.l2.abs() + self.g.l3.abs()
    }
}

/// Any chain through the product of DH matrices.
pub(crate) struct Generic<'a> {
    pub model: &'a LegModel,
}

impl Chain<Dyn> for Generic<'_> {
    fn eval(&self, q: &DVector<f64>) -> (Vector3<f64>, OMatrix<f64, U3, Dyn>) {
        let poses = crate::kinematics::fk::frame_poses_unchecked(self.model, q.as_slice());
        let p_foot = poses.last().expect("validated models have a frame").translation.vector;
        let mut jac = OMatrix::<f64, U3, Dyn>::zeros(self.model.dof());
        for (j, &i) in self.model.joint_frame_indices().iter().enumerate() {
            let z_j = poses[i].rotation * Vector3::z();
            let col = match self.model.frames()[i].joint {
                JointKind::Revolute => z_j.cross(&(p_foot - poses[i].translation.vector)),
                _ => z_j,
            };
            jac.set_column(j, &col);
        }
        (p_foot, jac)
    }
    fn joint(&self, j: usize) -> (JointKind, Option<JointLimits>) {
        let f = self.model.joint(j);
        (f.joint, f.limits)
    }
    fn length_scale(&self) -> f64 {
        let s: f64 = self.model.frames().iter().map(|f| f.d.abs() + f.r.abs()).sum();
        if s > 0.0 {
            s
        } else {
            1.0
        }
    }
}

/// Clamp every joint into its inclusive limits (a revolute value first moved by 2π
/// multiples into the range when one lands there).
#[inline(always)]
pub(crate) fn project<D: Dim, C: Chain<D>>(chain: &C, q: &mut OVector<f64, D>)
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    for j in 0..q.len() {
        if let (kind, Some(lim)) = chain.joint(j) {
            let v = q[j];
            q[j] = match kind {
                JointKind::Revolute => match fit_revolute(v, &lim) {
                    Ok(v) => v,
                    Err((LimitSide::Lower, b)) | Err((LimitSide::Upper, b)) => b,
                },
                _ => v.clamp(lim.lower, lim.upper),
            };
        }
    }
}

/// Revolute joints without limits into (−π, π] (FK unchanged).
pub(crate) fn wrap_free<D: Dim, C: Chain<D>>(chain: &C, q: &mut OVector<f64, D>)
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    for j in 0..q.len() {
        if let (JointKind::Revolute, None) = chain.joint(j) {
            q[j] = wrap_angle(q[j]);
        }
    }
}

/// ‖Jᵀe‖ below this fraction of ‖J‖_F·‖e‖ means a stationary point of ½‖e‖² that is
/// not a solution (e orthogonal to the range of a rank-deficient J, e.g. the leg
/// stretched, q3 = 0, with the target straight inward). Rounding of Jᵀe is ~1e-16
/// relative; 1e-10 leaves margin while any regular configuration gives ~1e-2 or more.
pub(crate) const STATIONARY_RTOL: f64 = 1e-10;

/// The kick that leaves such a point: 0.1 rad on revolute joints (0.1 × the chain's
/// length scale on prismatic ones), alternating in sign so the knee bends.
pub(crate) const KICK_RAD: f64 = 0.1;

/// Apply the kick in place.
pub(crate) fn kick<D: Dim, C: Chain<D>>(chain: &C, q: &mut OVector<f64, D>)
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    for j in 0..q.len() {
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        let step = match chain.joint(j).0 {
            JointKind::Prismatic => KICK_RAD * chain.length_scale(),
            _ => KICK_RAD,
        };
        q[j] += sign * step;
    }
    project(chain, q);
}

/// J·Jᵀ (3×3, m²).
#[inline(always)]
pub(crate) fn j_jt<D: Dim>(j: &OMatrix<f64, U3, D>) -> Matrix3<f64>
where
    DefaultAllocator: Allocator<U3, D>,
{
    let mut m = [[0.0; 3]; 3];
    for c in 0..j.ncols() {
        let col = j.column(c);
        for a in 0..3 {
            for b in a..3 {
                m[a][b] += col[a] * col[b];
            }
        }
    }
    #[rustfmt::skip]
    let out = Matrix3::new(
        m[0][0], m[0][1], m[0][2],
        m[0][1], m[1][1], m[1][2],
        m[0][2], m[1][2], m[2][2],
    );
    out
}

/// Which evaluator a model gets.
pub(crate) enum Dispatch<'a> {
    Closed(ClosedForm<'a>),
    Generic(Generic<'a>),
}

pub(crate) fn dispatch(model: &LegModel) -> Dispatch<'_> {
    match model.geometry() {
        Some(g) => Dispatch::Closed(ClosedForm {
            g,
            limits: super::limits3(model),
        }),
        None => Dispatch::Generic(Generic { model }),
    }
}

/// Validate an option that must be finite and positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), IkError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(IkError::InvalidOption {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

/// The raw outcome of a numeric core.
pub(crate) struct Outcome<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    pub q: OVector<f64, D>,
    pub residual: f64,
    pub iterations: usize,
    pub converged: bool,
}

/// Turn an outcome into the public result: wrap free revolute joints, tag the branch,
/// check the limits, or report non-convergence.
pub(crate) fn finish<D: Dim, C: Chain<D>>(
    chain: &C,
    model: &LegModel,
    mut out: Outcome<D>,
    tolerance: f64,
) -> Result<IkSolution, IkError>
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    wrap_free(chain, &mut out.q);
    let q: Vec<f64> = out.q.iter().copied().collect();
    if !out.converged {
        return Err(IkError::NotConverged {
            residual: out.residual,
            iterations: out.iterations,
            tolerance,
            q,
        });
    }
    let mut binding_limit = None;
    for (j, &v) in q.iter().enumerate() {
        if let (_, Some(lim)) = chain.joint(j) {
            if !lim.contains(v) && binding_limit.is_none() {
                let (side, bound) = if v < lim.lower {
                    (LimitSide::Lower, lim.lower)
                } else {
                    (LimitSide::Upper, lim.upper)
                };
                binding_limit = Some(LimitViolation {
                    joint: j,
                    side,
                    value: v,
                    bound,
                });
            }
        }
    }
    let branch = model.geometry().map(|g| Branch::of(g, &Vector3::new(q[0], q[1], q[2])));
    Ok(IkSolution {
        branch,
        residual: out.residual,
        within_limits: binding_limit.is_none(),
        binding_limit,
        iterations: out.iterations,
        q,
    })
}
