//! The dynamics model of a leg: one rigid body per joint, fixed-size for `N` joints.
//!
//! [`Multibody::new`] turns a [`LegModel`] into bodies once. In modified DH link i's body
//! frame is frame i, and row i's transform factors as
//! `T_i^{i-1}(q) = T_i^{i-1}(0) · Joint(q)` with `Joint = RotZ(q)` (revolute: RotZ(θ + q)
//! commutes with TransZ(r)) or `TransZ(q)` (prismatic), so every joint moves its body
//! about or along the body frame's own z axis: motion subspace S = (e_z, 0) or (0, e_z).
//! Fixed rows are folded in: rows before a joint multiply into its tree transform, and
//! the inertials of fixed rows after a joint (a foot, a sensor) are added to that joint's
//! body, expressed in its frame. Inertials on fixed rows before the first joint are
//! welded to the base and play no part in the dynamics.
//!
//! Everything is `[T; N]` on the stack: no heap allocation per call. Chains from 1 to
//! [`MAX_DOF`] joints are dispatched on the joint count by
//! [`crate::dynamics::terms`].

use super::closed_form::ClosedForm;
use super::spatial::{Force, Motion, RigidInertia, Transform};
use crate::model::dh::{dh_transform, JointKind};
use crate::model::error::ModelError;
use crate::model::inertia::JointFriction;
use crate::model::LegModel;
use nalgebra::{SVector, Vector3};

/// Largest number of joints the dynamics entry points taking slices dispatch to.
pub const MAX_DOF: usize = 6;

/// Smallest inertia (kg·m², or kg for a prismatic joint) a joint must move about its
/// axis, its own link's plus armature: below it the mass matrix is numerically singular.
pub const MIN_JOINT_INERTIA: f64 = 1e-12;

/// A joint vector of `N` values: rad or m, rad/s or m/s, N·m or N, by context.
pub type JointVector<const N: usize> = SVector<f64, N>;

/// The first three entries (callers use it only when N = 3).
#[inline(always)]
pub(crate) fn first3<const N: usize>(v: &JointVector<N>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// A 3-vector as a joint vector (callers use it only when N = 3).
#[inline(always)]
pub(crate) fn from3<const N: usize>(v: &Vector3<f64>) -> JointVector<N> {
    JointVector::<N>::from_fn(|i, _| v[i])
}

/// How a body moves relative to its parent: about or along its own frame's z axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointAxis {
    /// Rotation about z (S = (e_z, 0)).
    Revolute,
    /// Translation along z (S = (0, e_z)).
    Prismatic,
}

impl JointAxis {
    /// `S · x`: the joint's motion at rate `x` (rad/s or m/s, or their derivatives).
    #[inline(always)]
    pub fn motion(self, x: f64) -> Motion {
        let mut m = Motion::zero();
        match self {
            JointAxis::Revolute => m.angular.z = x,
            JointAxis::Prismatic => m.linear.z = x,
        }
        m
    }

    /// `m ×m (S x)`: the motion cross product with the joint's own motion, using S's zeros.
    #[inline(always)]
    pub fn cross_with(self, m: &Motion, x: f64) -> Motion {
        let w = &m.angular;
        let v = &m.linear;
        match self {
            // (ω × x e_z, v × x e_z)
            JointAxis::Revolute => Motion {
                angular: Vector3::new(w.y * x, -w.x * x, 0.0),
                linear: Vector3::new(v.y * x, -v.x * x, 0.0),
            },
            // (0, ω × x e_z)
            JointAxis::Prismatic => Motion {
                angular: Vector3::zeros(),
                linear: Vector3::new(w.y * x, -w.x * x, 0.0),
            },
        }
    }

    /// `Sᵀ f`: the part of a spatial force the joint transmits (N·m or N).
    #[inline(always)]
    pub fn project(self, f: &Force) -> f64 {
        match self {
            JointAxis::Revolute => f.angular.z,
            JointAxis::Prismatic => f.linear.z,
        }
    }
}

/// One moving body: its joint, where the joint sits in the parent body, its inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// The joint's axis (z of the body frame).
    pub axis: JointAxis,
    /// `parent_from_body` at q = 0 (the parent is the previous body, or frame 0).
    pub tree: Transform,
    /// The body's inertia about its frame origin, its frame's axes (fixed rows folded in).
    pub inertia: RigidInertia,
    /// Rotor inertia on the joint: kg·m² or kg.
    pub armature: f64,
    /// Joint friction.
    pub friction: JointFriction,
}

/// The rigid-body model of an `N`-joint chain (bodies 1..N, base fixed), gravity in frame 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multibody<const N: usize> {
    bodies: [Body; N],
    gravity: Vector3<f64>,
    closed_form: Option<ClosedForm>,
    /// Some joint has viscous or Coulomb friction (otherwise the friction torques are 0).
    has_friction: bool,
}

fn to_transform(t: &nalgebra::IsometryMatrix3<f64>) -> Transform {
    Transform {
        rotation: *t.rotation.matrix(),
        translation: t.translation.vector,
    }
}

impl<const N: usize> Multibody<N> {
    /// Build the bodies of `model`. Errors: the model has not `N` joints
    /// ([`ModelError::JointCount`]), or a joint moves no inertia about its axis
    /// ([`ModelError::NoInertia`]).
    ///
    /// ```
    /// use hexabot::dynamics::Multibody;
    /// let leg = hexabot::LegModel::seed_default();
    /// let mb = Multibody::<3>::new(&leg).unwrap();
    /// assert!((mb.total_mass() - 0.180).abs() < 1e-15); // 60 + 80 + 40 g
    /// assert!(Multibody::<2>::new(&leg).is_err());
    /// ```
    pub fn new(model: &LegModel) -> Result<Self, ModelError> {
        if model.dof() != N {
            return Err(ModelError::JointCount {
                expected: model.dof(),
                got: N,
            });
        }
        let blank = Body {
            axis: JointAxis::Revolute,
            tree: Transform::default(),
            inertia: RigidInertia::zero(),
            armature: 0.0,
            friction: JointFriction::default(),
        };
        let mut bodies = [blank; N];
        // fixed rows accumulated since the last joint (parent_from_current)
        let mut pending = Transform::default();
        let mut current: Option<usize> = None; // body the rows are attached to
        let mut j = 0;
        for f in model.frames() {
            let t0 = to_transform(&dh_transform(f.d, f.alpha, f.r, f.theta));
            pending = pending.compose(&t0);
            let axis = match f.joint {
                JointKind::Revolute => Some(JointAxis::Revolute),
                JointKind::Prismatic => Some(JointAxis::Prismatic),
                JointKind::Fixed => None,
            };
            if let Some(axis) = axis {
                bodies[j] = Body {
                    axis,
                    tree: pending,
                    inertia: RigidInertia::zero(),
                    armature: f.armature,
                    friction: f.friction,
                };
                pending = Transform::default();
                current = Some(j);
                j += 1;
            }
            if let (Some(b), Some(inertial)) = (current, f.inertial) {
                // this frame in body b's frame is `pending` (identity on the joint's own row)
                let own = RigidInertia::from_com(inertial.mass(), &inertial.com(), &inertial.inertia_com());
                bodies[b].inertia = bodies[b].inertia + pending.inertia_to_parent(&own);
            }
        }
        for (j, b) in bodies.iter().enumerate() {
            let own = match b.axis {
                JointAxis::Revolute => b.inertia.rot[(2, 2)],
                JointAxis::Prismatic => b.inertia.mass,
            } + b.armature;
            if own.is_nan() || own < MIN_JOINT_INERTIA {
                return Err(ModelError::NoInertia {
                    joint: j + 1,
                    name: model.joint(j).name.clone(),
                    inertia: own,
                });
            }
        }
        let has_friction = bodies
            .iter()
            .any(|b| b.friction.viscous != 0.0 || b.friction.coulomb != 0.0);
        let mut mb = Multibody {
            bodies,
            gravity: model.gravity(),
            closed_form: None,
            has_friction,
        };
        if let (3, Some(g)) = (N, model.geometry()) {
            let three = Multibody::<3> {
                bodies: [mb.bodies[0], mb.bodies[1], mb.bodies[2]],
                gravity: mb.gravity,
                closed_form: None,
                has_friction,
            };
            mb.closed_form = ClosedForm::fit(&three, g.offsets);
        }
        Ok(mb)
    }

    /// The closed forms of [`ClosedForm`], when the leg has the report's structure and
    /// the fit reproduced the recursive algorithms (then `rnea`, `crba`, `aba`, `gravity_torques`
    /// and `coriolis_torques` use them).
    pub fn closed_form(&self) -> Option<&ClosedForm> {
        self.closed_form.as_ref()
    }

    /// The same model without the closed forms: every call runs the recursive algorithms.
    pub fn recursive_only(&self) -> Self {
        Multibody {
            closed_form: None,
            ..*self
        }
    }

    /// The bodies, joint order.
    pub fn bodies(&self) -> &[Body; N] {
        &self.bodies
    }

    /// Gravity in frame 0, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sum of the moving bodies' masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// `parent_from_body` of every body at joint values `q` (rad or m).
    #[inline(always)]
    pub fn joint_transforms(&self, q: &JointVector<N>) -> [Transform; N] {
        let mut x = [Transform::default(); N];
        for i in 0..N {
            let b = &self.bodies[i];
            let r0 = &b.tree.rotation;
            x[i] = match b.axis {
                JointAxis::Revolute => {
                    // R0 · RotZ(q): the first two columns turn, the axis column stays
                    let (s, c) = crate::kernels::trig::sin_cos(q[i]); // the project's one trig entry point
                    let (c0, c1) = (r0.column(0), r0.column(1));
                    let mut rotation = *r0;
                    rotation.set_column(0, &(c0 * c + c1 * s));
                    rotation.set_column(1, &(c1 * c - c0 * s));
                    Transform {
                        rotation,
                        translation: b.tree.translation,
                    }
                }
                JointAxis::Prismatic => Transform {
                    rotation: *r0,
                    translation: b.tree.translation + r0.column(2) * q[i],
                },
            };
        }
        x
    }

    /// `base_from_body` of every body at `q`.
    pub fn body_poses(&self, q: &JointVector<N>) -> [Transform; N] {
        let x = self.joint_transforms(q);
        let mut out = x;
        for i in 1..N {
            out[i] = out[i - 1].compose(&x[i]);
        }
        out
    }

    /// Joint friction torques (N·m or N) at joint speeds `qd`: −b q̇ − c tanh(q̇/ε).
    #[inline(always)]
    pub fn friction_torques(&self, qd: &JointVector<N>) -> JointVector<N> {
        if !self.has_friction {
            return JointVector::<N>::zeros();
        }
        JointVector::<N>::from_fn(|i, _| self.bodies[i].friction.torque(qd[i]))
    }
}
