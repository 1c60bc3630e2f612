//! Kinetic and potential energy of the chain, from the bodies' own velocities and
//! positions (not from the mass matrix, so the two can check each other). For a leg of
//! the report's structure they come from [`ClosedForm`](super::closed_form::ClosedForm)
//! (½ q̇ᵀ M q̇ and the fitted V), which is itself checked against these sums.
//!
//! T = Σ ½ v_iᵀ I_i v_i + Σ ½ armature_i q̇_i², V = −Σ m_i g · c_i (c_i the centre of mass
//! of body i in frame 0), zero at the centres of mass on frame 0's origin.

use super::multibody::{first3, Dynamics, JointVector, Multibody};
use super::spatial::Motion;
use crate::kernels::dispatch::dispatch_serial;

/// Kinetic energy, J, of the bodies and the rotors (armature).
///
/// ```
/// use hexabot::dynamics::{kinetic_energy, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// assert_eq!(kinetic_energy(&mb, &Vector3::zeros(), &Vector3::zeros()), 0.0);
/// ```
pub fn kinetic_energy<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>, qd: &JointVector<N>) -> f64 {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        return dispatch_serial!(cf.energies_kernel(&first3(q), &first3(qd)).0); // one dispatch (see `crba`)
    }
    let x = mb.joint_transforms(q);
    let mut v = Motion::zero();
    let mut t = 0.0;
    for (i, b) in mb.bodies().iter().enumerate() {
        v = x[i].motion_to_child(&v) + b.axis.motion(qd[i]);
        t += 0.5 * v.dot(&b.inertia.apply(&v)) + 0.5 * b.armature * qd[i] * qd[i];
    }
    t
}

/// Potential energy in the model's gravity, J: −Σ m_i g·c_i.
///
/// ```
/// use hexabot::dynamics::{potential_energy, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// // stretched leg: every centre of mass 20 mm (r0) above frame 0, 180 g in all
/// assert!((potential_energy(&mb, &Vector3::zeros()) - 0.180 * 9.81 * 0.020).abs() < 1e-12);
/// ```
pub fn potential_energy<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>) -> f64 {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        return dispatch_serial!(cf.energies_kernel(&first3(q), &JointVector::<3>::zeros()).1);
    }
    let poses = mb.body_poses(q);
    let g = mb.gravity();
    mb.bodies()
        .iter()
        .zip(poses.iter())
        .map(|(b, pose)| {
            // m c in frame 0 = R h + m p
            let h_in_base = pose.rotation * b.inertia.h + pose.translation * b.inertia.mass;
            -g.dot(&h_in_base)
        })
        .sum()
}

/// Kinetic and potential energy together, J (one evaluation of the trigonometry for a
/// leg of the report's structure).
///
/// ```
/// use hexabot::dynamics::{energies, kinetic_energy, potential_energy, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// let (q, qd) = (Vector3::new(0.1, 0.2, -1.0), Vector3::new(1.0, 0.0, -1.0));
/// let (t, v) = energies(&mb, &q, &qd);
/// assert_eq!((t, v), (kinetic_energy(&mb, &q, &qd), potential_energy(&mb, &q)));
/// ```
pub fn energies<const N: usize>(mb: &Multibody<N>, q: &JointVector<N>, qd: &JointVector<N>) -> (f64, f64) {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        return dispatch_serial!(cf.energies_kernel(&first3(q), &first3(qd)));
    }
    (kinetic_energy(mb, q, qd), potential_energy(mb, q))
}
