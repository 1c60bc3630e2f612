//! The dynamics model of a leg: one rigid body per joint, fixed-size for `N` joints.
//!
//! [`Multibody::new`] turns a [`LegModel`](crate::LegModel) into bodies once. In modified DH link i's body
//! frame is frame i, and row i's transform factors as
//! `T_i^{i-1}(q) = T_i^{i-1}(0) · Joint(q)` with `Joint = RotZ(q)` (revolute: RotZ(θ + q)
//! commutes with TransZ(r)) or `TransZ(q)` (prismatic), so every joint moves its body
//! about or along the body frame's own z axis: motion subspace S = (e_z, 0) or (0, e_z).
//! Fixed rows are folded in: rows before a joint multiply into its tree transform, and
//! the inertials of fixed rows after a joint (a foot, a sensor) are added to that joint's
//! body, expressed in its frame. Inertials on fixed rows before the first joint are
//! welded to the base and play no part in the dynamics.
//!
//! [`Multibody::new`] also chooses, once, how the dynamics are evaluated ([`Dynamics`]):
//! by the closed forms of the report's leg structure when they fit the recursive
//! algorithms to rounding, else by the recursive algorithms. Its code is in `build.rs`.
//!
//! Everything is `[T; N]` on the stack: no heap allocation per call. Chains from 1 to
//! [`MAX_DOF`] joints are dispatched on the joint count by
//! [`crate::dynamics::terms`].

use super::closed_form::ClosedForm;
use super::spatial::{RigidInertia, Transform};
use crate::model::inertia::JointFriction;
use nalgebra::{SVector, Vector3};

pub use super::spatial::JointAxis;

/// Largest number of joints the dynamics entry points taking slices dispatch to: as
/// many as a leg model may have ([`crate::model::domain::MAX_JOINTS`]).
pub const MAX_DOF: usize = crate::model::domain::MAX_JOINTS;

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

/// How a model's dynamics are evaluated, chosen once by [`Multibody::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::large_enum_variant)] // built once, borrowed; a Box would cost `Copy` and an indirection per call
pub enum Dynamics {
    /// The closed forms of the report's leg structure ([`ClosedForm`]), fitted at
    /// construction and kept because they reproduce the recursive algorithms to rounding.
    ClosedForm(ClosedForm),
    /// Featherstone's recursive algorithms, for any chain.
    Recursive,
}

/// The rigid-body model of an `N`-joint chain (bodies 1..N, base fixed), gravity in frame 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Multibody<const N: usize> {
    pub(super) bodies: [Body; N],
    pub(super) gravity: Vector3<f64>,
    pub(super) dynamics: Dynamics,
    /// Some joint has viscous or Coulomb friction (otherwise the friction torques are 0).
    pub(super) has_friction: bool,
}

impl<const N: usize> Multibody<N> {
    /// The closed forms of [`ClosedForm`], when the leg has the report's structure and
    /// the fit reproduced the recursive algorithms (then `rnea`, `crba`, `aba`, `gravity_torques`
    /// and `coriolis_torques` use them).
    pub fn closed_form(&self) -> Option<&ClosedForm> {
        match &self.dynamics {
            Dynamics::ClosedForm(cf) => Some(cf),
            Dynamics::Recursive => None,
        }
    }

    /// How this model's dynamics are evaluated (chosen by [`Multibody::new`]).
    #[inline(always)]
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The same model without the closed forms: every call runs the recursive algorithms.
    pub fn recursive_only(&self) -> Self {
        Multibody {
            dynamics: Dynamics::Recursive,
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
