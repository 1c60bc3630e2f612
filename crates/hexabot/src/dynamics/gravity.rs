//! Gravity torques g(q) = ∂V/∂q: RNEA with q̇ = 0 and q̈ = 0.

use super::multibody::{first3, from3, Dynamics, JointVector, Multibody};
use super::rnea::rnea_with;
use crate::kernels::dispatch::dispatch_serial;

/// Joint torques (N·m or N) that hold the chain still at `q` against the model's gravity.
///
/// ```
/// use hexabot::dynamics::{gravity_torques, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// let g = gravity_torques(&mb, &Vector3::zeros());
/// // tibia joint: tibia 40 g with its centre 70 mm out, g = 9.81 m/s²
/// assert!((g[2] - 0.040 * 9.81 * 0.070).abs() < 1e-12);
/// ```
#[inline]
pub fn gravity_torques<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>) -> JointVector<N> {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        return dispatch_serial!(from3::<N>(&cf.gravity_kernel(&first3(q)))); // one dispatch (see `crba`)
    }
    gravity_recursive(mb, q)
}

/// The recursive path of [`gravity_torques`], out of line so that the closed-form path
/// inlines into its callers.
#[inline(never)]
fn gravity_recursive<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>) -> JointVector<N> {
    let x = mb.joint_transforms(q);
    let zero = JointVector::<N>::zeros();
    rnea_with(mb, &x, &zero, &zero, &mb.gravity())
}
