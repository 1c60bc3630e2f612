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
//! [`Multibody::new`] checked positive, so the divisions are safe.

use super::multibody::{JointVector, Multibody};
use super::spatial::{ArticulatedInertia, Force, Motion, Transform};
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
#[inline]
pub fn aba<const N: usize>(
    mb: &Multibody<N>,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    tau: &JointVector<N>,
) -> JointVector<N> {
    let x = mb.joint_transforms(q);
    let tau = tau + mb.friction_torques(qd);
    aba_with(mb, &x, qd, &tau, &mb.gravity())
}

/// ABA on precomputed transforms with a chosen gravity (m/s², frame 0), no friction.
#[inline(always)]
pub(crate) fn aba_with<const N: usize>(
    mb: &Multibody<N>,
    x: &[Transform; N],
    qd: &JointVector<N>,
    tau: &JointVector<N>,
    gravity: &Vector3<f64>,
) -> JointVector<N> {
    let bodies = mb.bodies();
    let mut c = [Motion::zero(); N];
    let mut ia = [bodies[0].inertia.to_articulated(); N];
    let mut pa = [Force::default(); N];
    // pass 1: velocities, velocity-product accelerations and bias forces
    let mut v_parent = Motion::zero();
    for i in 0..N {
        let b = &bodies[i];
        let v = if i == 0 {
            b.axis.motion(qd[0]) // the base is at rest; c_1 = 0
        } else {
            x[i].motion_to_child(&v_parent) + b.axis.motion(qd[i])
        };
        c[i] = b.axis.cross_with(&v, qd[i]);
        ia[i] = b.inertia.to_articulated();
        pa[i] = v.cross_force(&b.inertia.apply(&v));
        v_parent = v;
    }
    // pass 2: articulated inertias and bias forces, leaves to root
    let mut u_col = [Force::default(); N];
    let mut inv_d = [0.0; N];
    let mut u = [0.0; N];
    for i in (0..N).rev() {
        let b = &bodies[i];
        let ucol = ia[i].apply_axis(b.axis);
        let d = b.axis.project(&ucol) + b.armature;
        let id = 1.0 / d;
        let ui = tau[i] - b.axis.project(&pa[i]);
        u_col[i] = ucol;
        inv_d[i] = id;
        u[i] = ui;
        if i > 0 {
            let ia_proj: ArticulatedInertia = ia[i].minus_outer(&ucol, id);
            let p = pa[i] + ia_proj.apply(&c[i]) + ucol * (ui * id);
            let up = x[i].articulated_to_parent(&ia_proj);
            ia[i - 1] += up;
            pa[i - 1] = pa[i - 1] + x[i].force_to_parent(&p);
        }
    }
    // pass 3: accelerations, root to leaves
    let mut qdd = JointVector::<N>::zeros();
    let mut a_parent = Motion {
        angular: Vector3::zeros(),
        linear: -gravity,
    };
    for i in 0..N {
        let a = if i == 0 {
            Motion {
                angular: Vector3::zeros(),
                linear: x[0].rotation.tr_mul(&a_parent.linear),
            } + c[0]
        } else {
            x[i].motion_to_child(&a_parent) + c[i]
        };
        let acc = (u[i] - a.dot(&u_col[i])) * inv_d[i];
        qdd[i] = acc;
        a_parent = a + bodies[i].axis.motion(acc);
    }
    qdd
}
