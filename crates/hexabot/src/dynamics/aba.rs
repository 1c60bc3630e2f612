//! Forward dynamics by the articulated body algorithm (Featherstone 2008, §7.3), O(N).
//!
//! q̈ for applied joint torques τ (plus friction), without forming M:
//!
//! ```text
//! pass 1, i = 1..N:  v_i = X_i v_{i-1} + S q̇_i,  c_i = v_i ×m S q̇_i,
//!                    I^A_i = I_i,  p^A_i = v_i ×* I_i v_i
//! pass 2, i = N..1:  U = I^A_i S,  D = Sᵀ U + armature_i,  u = τ_i − Sᵀ p^A_i
//!                    I^A_{i-1} += Xᵀ (I^A_i − U Uᵀ/D) X
//!                    p^A_{i-1} += Xᵀ (p^A_i + (I^A_i − U Uᵀ/D) c_i + U u/D)
//! pass 3, i = 1..N:  a' = X_i a_{i-1} + c_i,  q̈_i = (u − Uᵀ a')/D,  a_i = a' + S q̈_i
//! ```
//!
//! with a_0 = (0, −g). D ≥ the link's own inertia about the axis plus armature, which
//! [`Multibody::new`] checked positive, so the divisions are safe. The passes run in frame
//! 0 (X = identity above, S_i = (z_i, o_i × z_i) for a revolute joint at o_i), which saves
//! the 6×6 change of frame of every articulated inertia.

use super::multibody::{first3, from3, JointAxis, JointVector, Multibody};
use super::spatial::{ArticulatedInertia, Force, Motion, Transform};
use crate::kernels::dispatch::dispatch_serial;
use nalgebra::Vector3;

/// Joint accelerations (rad/s² or m/s²) under applied torques `tau` (N·m or N) at `q`,
/// `qd`, with gravity, armature and friction.
///
/// ```
/// use hexabot::dynamics::{aba, rnea, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// let (q, qd, qdd) = (Vector3::new(0.1, 0.4, -1.5), Vector3::new(1.0, -0.5, 2.0), Vector3::new(3.0, 1.0, -2.0));
/// let back = aba(&mb, &q, &qd, &rnea(&mb, &q, &qd, &qdd));
/// assert!((back - qdd).norm() < 1e-9);
/// ```
#[inline(always)]
pub fn aba<const N: usize>(
    mb: &Multibody<N>,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    tau: &JointVector<N>,
) -> JointVector<N> {
    if let Some(cf) = mb.closed_form() {
        // the report's leg: M q̈ = τ − C q̇ − g (M is positive definite), the whole
        // evaluation in one dispatch (see `crba`)
        let qdd =
            dispatch_serial!(cf.forward_kernel(&first3(q), &first3(qd), &first3(&(tau + mb.friction_torques(qd)))));
        if let Some(qdd) = qdd {
            return from3::<N>(&qdd);
        }
    }
    aba_recursive(mb, q, qd, &(tau + mb.friction_torques(qd)))
}

/// [`aba()`] without a dispatch of its own, for callers already inside one (the multibody
/// step runs its four evaluations so).
#[inline(always)]
pub(crate) fn aba_kernel<const N: usize>(
    mb: &Multibody<N>,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    tau: &JointVector<N>,
) -> JointVector<N> {
    let tau = tau + mb.friction_torques(qd);
    if let Some(cf) = mb.closed_form() {
        if let Some(qdd) = cf.forward_kernel(&first3(q), &first3(qd), &first3(&tau)) {
            return from3::<N>(&qdd);
        }
    }
    aba_recursive(mb, q, qd, &tau)
}

/// The recursive path of [`aba()`] (torques with friction already added), out of line so
/// that the closed-form path inlines into its callers.
#[inline(never)]
fn aba_recursive<const N: usize>(
    mb: &Multibody<N>,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    tau: &JointVector<N>,
) -> JointVector<N> {
    let x = mb.joint_transforms(q);
    aba_with(mb, &x, qd, tau, &mb.gravity())
}

/// ABA on precomputed transforms with a chosen gravity (m/s², frame 0), no friction.
///
/// Every spatial quantity here is expressed in frame 0 (at its origin), as in Pinocchio's
/// ABA: the articulated inertias of children add to their parent's without a change of
/// frame, and only each body's rigid inertia is moved to frame 0, once.
#[inline(always)]
pub(crate) fn aba_with<const N: usize>(
    mb: &Multibody<N>,
    x: &[Transform; N],
    qd: &JointVector<N>,
    tau: &JointVector<N>,
    gravity: &Vector3<f64>,
) -> JointVector<N> {
    let bodies = mb.bodies();
    let mut s = [Motion::zero(); N];
    let mut c = [Motion::zero(); N];
    let mut ia = [bodies[0].inertia.to_articulated(); N];
    let mut pa = [Force::default(); N];
    // pass 1: poses, joint axes, velocities, velocity-product accelerations, bias forces
    let mut pose = Transform::default();
    let mut v = Motion::zero();
    for i in 0..N {
        let b = &bodies[i];
        pose = pose.compose(&x[i]);
        let z = pose.rotation.column(2).into_owned();
        s[i] = match b.axis {
            JointAxis::Revolute => Motion {
                angular: z,
                linear: pose.translation.cross(&z),
            },
            JointAxis::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: z,
            },
        };
        let sqd = Motion {
            angular: s[i].angular * qd[i],
            linear: s[i].linear * qd[i],
        };
        v = v + sqd;
        c[i] = v.cross_motion(&sqd);
        let inertia = pose.inertia_to_parent(&b.inertia);
        ia[i] = inertia.to_articulated();
        pa[i] = v.cross_force(&inertia.apply(&v));
    }
    // pass 2: articulated inertias and bias forces, leaves to root (no change of frame)
    let mut u_col = [Force::default(); N];
    let mut inv_d = [0.0; N];
    let mut u = [0.0; N];
    for i in (0..N).rev() {
        let ucol = ia[i].apply(&s[i]);
        let id = 1.0 / (s[i].dot(&ucol) + bodies[i].armature);
        let ui = tau[i] - s[i].dot(&pa[i]);
        u_col[i] = ucol;
        inv_d[i] = id;
        u[i] = ui;
        if i > 0 {
            let ia_proj: ArticulatedInertia = ia[i].minus_outer(&ucol, id);
            let p = pa[i] + ia_proj.apply(&c[i]) + ucol * (ui * id);
            ia[i - 1] += ia_proj;
            pa[i - 1] = pa[i - 1] + p;
        }
    }
    // pass 3: accelerations, root to leaves; the base accelerates up against gravity
    let mut qdd = JointVector::<N>::zeros();
    let mut a = Motion {
        angular: Vector3::zeros(),
        linear: -gravity,
    };
    for i in 0..N {
        let a1 = a + c[i];
        let acc = (u[i] - a1.dot(&u_col[i])) * inv_d[i];
        qdd[i] = acc;
        a = Motion {
            angular: a1.angular + s[i].angular * acc,
            linear: a1.linear + s[i].linear * acc,
        };
    }
    qdd
}
