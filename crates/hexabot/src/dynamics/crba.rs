//! The joint-space mass matrix by the composite rigid body algorithm (Featherstone
//! 2008, §6.2).
//!
//! Backward, each body's composite inertia I^c_i = I_i + Σ X_jᵀ I^c_j X_j collects its
//! subtree (the sum of rigid bodies is a rigid body, so it stays (m, h, I_o)). Then
//! M_ii = Sᵀ I^c_i S + armature_i and, walking towards the base with F = I^c_i S carried
//! as a force, M_ji = M_ij = S_jᵀ F.

use super::multibody::{first3, Dynamics, JointVector, Multibody};
use super::spatial::Transform;
use crate::kernels::dispatch::dispatch_serial;
use nalgebra::SMatrix;

/// The mass matrix M(q) (kg·m² for revolute pairs, kg·m or kg with prismatic joints),
/// symmetric positive definite, armature on the diagonal.
///
/// ```
/// use hexabot::dynamics::{crba, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// let m = crba(&mb, &Vector3::new(0.5, 0.3, -1.9));
/// assert_eq!(m, m.transpose());
/// assert!(m.cholesky().is_some());
/// ```
#[inline]
pub fn crba<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>) -> SMatrix<f64, N, N> {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        // the whole evaluation in one dispatch: a copy of q handed across it would be
        // stored and loaded in different widths, which the processor cannot forward
        return dispatch_serial!({
            let m = cf.mass_matrix_kernel(&first3(q));
            SMatrix::<f64, N, N>::from_fn(|i, j| m[(i, j)])
        });
    }
    crba_recursive(mb, q)
}

/// The recursive path of [`crba()`], out of line so that the closed-form path inlines
/// into its callers.
#[inline(never)]
fn crba_recursive<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>) -> SMatrix<f64, N, N> {
    let x = mb.joint_transforms(q);
    crba_with(mb, &x)
}

/// CRBA on precomputed `parent_from_body` transforms.
#[inline(always)]
pub(crate) fn crba_with<const N: usize>(mb: &Multibody<N>, x: &[Transform; N]) -> SMatrix<f64, N, N> {
    let bodies = mb.bodies();
    let mut composite = [bodies[0].inertia; N];
    for i in 0..N {
        composite[i] = bodies[i].inertia;
    }
    // composite inertias, leaves to root
    for i in (1..N).rev() {
        let up = x[i].inertia_to_parent(&composite[i]);
        composite[i - 1] = composite[i - 1] + up;
    }
    let mut m = SMatrix::<f64, N, N>::zeros();
    for i in 0..N {
        let mut f = composite[i].apply_axis(bodies[i].axis);
        m[(i, i)] = bodies[i].axis.project(&f) + bodies[i].armature;
        let mut j = i;
        while j > 0 {
            f = x[j].force_to_parent(&f);
            j -= 1;
            let mji = bodies[j].axis.project(&f);
            m[(j, i)] = mji;
            m[(i, j)] = mji;
        }
    }
    m
}
