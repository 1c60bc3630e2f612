//! Coriolis and centrifugal torques C(q, q̇) q̇: RNEA with q̈ = 0 and no gravity.

use super::multibody::{first3, from3, Dynamics, JointVector, Multibody};
use super::rnea::rnea_with;
use crate::kernels::dispatch::dispatch_serial;
use nalgebra::Vector3;

/// The velocity-product torques C(q, q̇) q̇ (N·m or N) at `q`, `qd`, without friction.
///
/// ```
/// use hexabot::dynamics::{coriolis_torques, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// let q = Vector3::new(0.2, 0.5, -1.5);
/// assert_eq!(coriolis_torques(&mb, &q, &Vector3::zeros()), Vector3::zeros());
/// ```
#[inline]
pub fn coriolis_torques<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>, qd: &JointVector<N>) -> JointVector<N> {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        return dispatch_serial!(from3::<N>(&cf.coriolis_kernel(&first3(q), &first3(qd))));
        // one dispatch (see `crba`)
    }
    let x = mb.joint_transforms(q);
    rnea_with(mb, &x, qd, &JointVector::<N>::zeros(), &Vector3::zeros())
}
