//! Building a [`Multibody`] from a [`LegModel`]: the bodies (fixed rows folded in), and
//! the one choice of how its dynamics are evaluated ([`Dynamics`]): the closed forms when
//! the leg has the report's structure and their fit reproduces the recursive mass matrix
//! and potential energy to rounding, else the recursive algorithms.

use super::closed_form::ClosedForm;
use super::crba::crba_with;
use super::energy::potential_energy;
use super::multibody::{Body, Dynamics, JointAxis, Multibody, MIN_JOINT_INERTIA};
use super::spatial::{RigidInertia, Transform};
use crate::model::dh::{dh_transform, JointKind};
use crate::model::error::ModelError;
use crate::model::inertia::JointFriction;
use crate::model::LegModel;
use nalgebra::Vector3;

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
            dynamics: Dynamics::Recursive,
            has_friction,
        };
        if let (3, Some(g)) = (N, model.geometry()) {
            // the closed forms, fitted to and checked against the recursive M and V
            let three = Multibody::<3> {
                bodies: [mb.bodies[0], mb.bodies[1], mb.bodies[2]],
                gravity: mb.gravity,
                dynamics: Dynamics::Recursive,
                has_friction,
            };
            let mass_and_potential = |q: &Vector3<f64>| {
                (
                    crba_with(&three, &three.joint_transforms(q)),
                    potential_energy(&three, q),
                )
            };
            if let Some(cf) = ClosedForm::fit(g.offsets, mass_and_potential) {
                mb.dynamics = Dynamics::ClosedForm(cf);
            }
        }
        Ok(mb)
    }
}
