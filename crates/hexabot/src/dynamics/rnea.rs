//! Inverse dynamics by the recursive Newton–Euler algorithm (Featherstone 2008, §5.3).
//!
//! τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − τ_friction(q̇), the torque (N·m) or force (N) each
//! joint must supply for the accelerations q̈, armature included in M. Gravity enters as
//! a fictitious upward acceleration of the base, a_0 = (0, −g).
//!
//! ```text
//! forward, i = 1..N:  v_i = X_i v_{i-1} + S q̇_i
//!                     a_i = X_i a_{i-1} + S q̈_i + v_i ×m S q̇_i
//!                     f_i = I_i a_i + v_i ×* I_i v_i
//! backward, i = N..1: τ_i = Sᵀ f_i + armature_i q̈_i,   f_{i-1} += X_iᵀ f_i
//! ```

use super::multibody::{first3, from3, Dynamics, JointVector, Multibody};
use super::spatial::{Force, Motion, Transform};
use crate::kernels::dispatch::dispatch_serial;
use nalgebra::Vector3;

/// Joint torques (N·m, or N for prismatic joints) that produce accelerations `qdd`
/// (rad/s² or m/s²) at positions `q` and speeds `qd`, under the model's gravity, with
/// armature and friction.
///
/// ```
/// use hexabot::dynamics::{rnea, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// // stretched leg held still: the femur joint carries femur and tibia, the coxa joint nothing
/// let tau = rnea(&mb, &Vector3::zeros(), &Vector3::zeros(), &Vector3::zeros());
/// assert!(tau[0].abs() < 1e-12);
/// assert!(tau[1] > 0.0);
/// ```
#[inline(always)]
pub fn rnea<const N: usize>(
    mb: &Multibody<N>,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    qdd: &JointVector<N>,
) -> JointVector<N> {
    if let Dynamics::ClosedForm(cf) = mb.dynamics() {
        // the whole evaluation in one dispatch (see `crba`)
        return dispatch_serial!(
            from3::<N>(&cf.inverse_kernel(&first3(q), &first3(qd), &first3(qdd))) - mb.friction_torques(qd)
        );
    }
    rnea_recursive(mb, q, qd, qdd) - mb.friction_torques(qd)
}

/// The recursive path of [`rnea()`] without friction, out of line so that the
/// closed-form path inlines into its callers.
#[inline(never)]
fn rnea_recursive<const N: usize>(
    mb: &Multibody<N>,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    qdd: &JointVector<N>,
) -> JointVector<N> {
    let x = mb.joint_transforms(q);
    rnea_with(mb, &x, qd, qdd, &mb.gravity())
}

/// RNEA on precomputed `parent_from_body` transforms with a chosen gravity (m/s², frame
/// 0), without friction: M q̈ + C q̇ + g.
#[inline(always)]
pub(crate) fn rnea_with<const N: usize>(
    mb: &Multibody<N>,
    x: &[Transform; N],
    qd: &JointVector<N>,
    qdd: &JointVector<N>,
    gravity: &Vector3<f64>,
) -> JointVector<N> {
    let bodies = mb.bodies();
    let mut f = [Force::default(); N];
    let mut v_parent = Motion::zero();
    let mut a_parent = Motion {
        angular: Vector3::zeros(),
        linear: -gravity,
    };
    // forward: velocities, accelerations and the net force on each body
    for i in 0..N {
        let b = &bodies[i];
        let (v, a) = if i == 0 {
            // the base is at rest: v_1 = S q̇_1, and v_1 ×m S q̇_1 = 0
            let a0 = Motion {
                angular: Vector3::zeros(),
                linear: x[0].rotation.tr_mul(&a_parent.linear),
            };
            (b.axis.motion(qd[0]), a0 + b.axis.motion(qdd[0]))
        } else {
            let v = x[i].motion_to_child(&v_parent) + b.axis.motion(qd[i]);
            let a = x[i].motion_to_child(&a_parent) + b.axis.motion(qdd[i]) + b.axis.cross_with(&v, qd[i]);
            (v, a)
        };
        let iv = b.inertia.apply(&v);
        f[i] = b.inertia.apply(&a) + v.cross_force(&iv);
        v_parent = v;
        a_parent = a;
    }
    // backward: each joint transmits the force of its whole subtree
    let mut tau = JointVector::<N>::zeros();
    let mut carried = Force::default();
    for i in (0..N).rev() {
        let fi = f[i] + carried;
        tau[i] = bodies[i].axis.project(&fi) + bodies[i].armature * qdd[i];
        if i > 0 {
            carried = x[i].force_to_parent(&fi);
        }
    }
    tau
}
