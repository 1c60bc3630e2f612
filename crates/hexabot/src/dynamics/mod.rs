//! Rigid-body dynamics of a leg: inverse dynamics ([`rnea()`]), the mass matrix ([`crba()`]),
//! forward dynamics ([`aba()`]), gravity and Coriolis torques, energies; actuators and the
//! multibody simulation that tracks a kinematic reference.
//!
//! Spatial algebra and its notation are in [`spatial`] and `docs/conventions.md`
//! ("Dynamics"). The algorithms work on a [`Multibody<N>`], built once from a
//! [`LegModel`]; everything per call is fixed-size and on the stack. For a chain whose
//! joint count is known only at run time (a leg file), [`AnyMultibody`] is built once and
//! dispatches on the count (1..=[`MAX_DOF`]); [`terms`], [`inverse_dynamics`] and
//! [`forward_dynamics`] build one for a single call.
//!
//! Equation of motion (SI: N·m, kg·m², rad/s²):
//! `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ + τ_friction(q̇)`.

pub mod aba;
pub mod actuator;
mod build;
pub mod closed_form;
pub mod coriolis;
pub mod crba;
pub mod energy;
pub mod gravity;
pub mod multibody;
pub mod rnea;
pub mod servo_sim;
pub mod spatial;

pub use aba::aba;
pub use actuator::{Actuator, ActuatorOutput, JointTarget};
pub use coriolis::coriolis_torques;
pub use crba::crba;
pub use energy::{energies, kinetic_energy, potential_energy};
pub use gravity::gravity_torques;
pub use multibody::{Dynamics, JointAxis, JointVector, Multibody, MAX_DOF};
pub use rnea::rnea;
pub use servo_sim::{simulate, Integrator, SimSample, SimSettings, SimSummary};

use crate::model::error::ModelError;
use crate::model::LegModel;
use nalgebra::{DMatrix, DVector, SVector};

/// The dynamic terms at one state, for a chain of any supported size (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Terms {
    /// M(q): kg·m² (revolute pairs), kg·m, kg.
    pub mass_matrix: DMatrix<f64>,
    /// g(q): N·m or N.
    pub gravity: DVector<f64>,
    /// C(q, q̇) q̇: N·m or N.
    pub coriolis: DVector<f64>,
    /// τ_friction(q̇): N·m or N (acting on the joints, against q̇).
    pub friction: DVector<f64>,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Potential energy, J.
    pub potential_energy: f64,
}

/// A [`Multibody`] of a joint count known only at run time (1..=[`MAX_DOF`]): built
/// once (its closed form, if any, fitted then), then the slice forms of the algorithms,
/// each checking its inputs as [`LegModel::check_joints`] and
/// [`LegModel::check_joint_inputs`] do and refusing a result that is not finite.
///
/// ```
/// use hexabot::dynamics::AnyMultibody;
/// let leg = hexabot::LegModel::seed_default();
/// let mb = AnyMultibody::new(&leg).unwrap();
/// let tau = mb.inverse_dynamics(&leg, &[0.0; 3], &[0.0; 3], &[0.0; 3]).unwrap();
/// let qdd = mb.forward_dynamics(&leg, &[0.0; 3], &[0.0; 3], tau.as_slice()).unwrap();
/// assert!(qdd.norm() < 1e-9); // holding torques: no acceleration
/// ```
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // built once and held (≤ 2 kB): no box, no pointer chase per call
pub enum AnyMultibody {
    /// One joint.
    One(Multibody<1>),
    /// Two joints.
    Two(Multibody<2>),
    /// Three joints (the report's leg).
    Three(Multibody<3>),
    /// Four joints.
    Four(Multibody<4>),
    /// Five joints.
    Five(Multibody<5>),
    /// Six joints.
    Six(Multibody<6>),
    /// Seven joints (as many as a [`LegModel`] may have).
    Seven(Multibody<7>),
}

/// `$body` with `$mb` bound to the `Multibody<N>` inside `$any`.
macro_rules! each_dof {
    ($any:expr, $mb:ident => $body:expr) => {
        match $any {
            AnyMultibody::One($mb) => $body,
            AnyMultibody::Two($mb) => $body,
            AnyMultibody::Three($mb) => $body,
            AnyMultibody::Four($mb) => $body,
            AnyMultibody::Five($mb) => $body,
            AnyMultibody::Six($mb) => $body,
            AnyMultibody::Seven($mb) => $body,
        }
    };
}

impl AnyMultibody {
    /// The multibody of `model`. Errors: a joint moving no inertia, more than
    /// [`MAX_DOF`] joints, and the errors of [`Multibody::new`].
    pub fn new(model: &LegModel) -> Result<Self, ModelError> {
        Ok(match model.dof() {
            1 => AnyMultibody::One(Multibody::new(model)?),
            2 => AnyMultibody::Two(Multibody::new(model)?),
            3 => AnyMultibody::Three(Multibody::new(model)?),
            4 => AnyMultibody::Four(Multibody::new(model)?),
            5 => AnyMultibody::Five(Multibody::new(model)?),
            6 => AnyMultibody::Six(Multibody::new(model)?),
            7 => AnyMultibody::Seven(Multibody::new(model)?),
            dof => return Err(ModelError::TooManyJoints { dof, max: MAX_DOF }),
        })
    }

    /// [`terms`] at (`q`, `qd`) on this multibody, built from `model`.
    pub fn terms(&self, model: &LegModel, q: &[f64], qd: &[f64]) -> Result<Terms, ModelError> {
        each_dof!(self, mb => terms_n(mb, model, q, qd))
    }

    /// [`inverse_dynamics`] on this multibody, built from `model`.
    pub fn inverse_dynamics(
        &self,
        model: &LegModel,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<DVector<f64>, ModelError> {
        each_dof!(self, mb => inverse_n(mb, model, q, qd, qdd))
    }

    /// [`forward_dynamics`] on this multibody, built from `model`.
    pub fn forward_dynamics(
        &self,
        model: &LegModel,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<DVector<f64>, ModelError> {
        each_dof!(self, mb => forward_n(mb, model, q, qd, tau))
    }
}

fn finite(quantity: &'static str, values: &[f64]) -> Result<(), ModelError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFiniteResult { quantity })
    }
}

/// Joint values checked by [`LegModel::check_joints`] (count, finite, numeric domain).
fn checked<const N: usize>(model: &LegModel, q: &[f64]) -> Result<SVector<f64, N>, ModelError> {
    model.check_joints(q, false)?;
    Ok(SVector::<f64, N>::from_column_slice(q))
}

/// Rates, accelerations or efforts checked by [`LegModel::check_joint_inputs`].
fn checked_input<const N: usize>(
    model: &LegModel,
    quantity: &'static str,
    v: &[f64],
) -> Result<SVector<f64, N>, ModelError> {
    model.check_joint_inputs(quantity, v)?;
    Ok(SVector::<f64, N>::from_column_slice(v))
}

fn terms_n<const N: usize>(mb: &Multibody<N>, model: &LegModel, q: &[f64], qd: &[f64]) -> Result<Terms, ModelError> {
    let (q, qd) = (checked::<N>(model, q)?, checked_input::<N>(model, "qd", qd)?);
    let m = crba(mb, &q);
    let t = Terms {
        mass_matrix: DMatrix::from_fn(N, N, |i, j| m[(i, j)]),
        gravity: DVector::from_column_slice(gravity_torques(mb, &q).as_slice()),
        coriolis: DVector::from_column_slice(coriolis_torques(mb, &q, &qd).as_slice()),
        friction: DVector::from_column_slice(mb.friction_torques(&qd).as_slice()),
        kinetic_energy: kinetic_energy(mb, &q, &qd),
        potential_energy: potential_energy(mb, &q),
    };
    finite("mass_matrix", t.mass_matrix.as_slice())?;
    finite("gravity", t.gravity.as_slice())?;
    finite("coriolis", t.coriolis.as_slice())?;
    finite("friction", t.friction.as_slice())?;
    finite("kinetic_energy", &[t.kinetic_energy, t.potential_energy])?;
    Ok(t)
}

fn inverse_n<const N: usize>(
    mb: &Multibody<N>,
    model: &LegModel,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<DVector<f64>, ModelError> {
    let tau = rnea(
        mb,
        &checked::<N>(model, q)?,
        &checked_input::<N>(model, "qd", qd)?,
        &checked_input::<N>(model, "qdd", qdd)?,
    );
    finite("tau", tau.as_slice())?;
    Ok(DVector::from_column_slice(tau.as_slice()))
}

fn forward_n<const N: usize>(
    mb: &Multibody<N>,
    model: &LegModel,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<DVector<f64>, ModelError> {
    let qdd = aba(
        mb,
        &checked::<N>(model, q)?,
        &checked_input::<N>(model, "qd", qd)?,
        &checked_input::<N>(model, "tau", tau)?,
    );
    finite("qdd", qdd.as_slice())?;
    Ok(DVector::from_column_slice(qdd.as_slice()))
}

/// Mass matrix, gravity, Coriolis and friction torques and energies at (`q`, `qd`) for a
/// leg with any joint count up to [`MAX_DOF`]. Errors: wrong counts, values that are not
/// finite or beyond the numeric domain ([`crate::model::domain`]),
/// a joint moving no inertia, too many joints, results that overflow f64.
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let t = hexabot::dynamics::terms(&leg, &[0.0, 0.3, -1.2], &[0.0; 3]).unwrap();
/// assert_eq!(t.mass_matrix.shape(), (3, 3));
/// ```
pub fn terms(model: &LegModel, q: &[f64], qd: &[f64]) -> Result<Terms, ModelError> {
    AnyMultibody::new(model)?.terms(model, q, qd)
}

/// Inverse dynamics ([`rnea()`]) for slices: τ (N·m or N) for `qdd` at `q`, `qd`.
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let tau = hexabot::dynamics::inverse_dynamics(&leg, &[0.0; 3], &[0.0; 3], &[0.0; 3]).unwrap();
/// assert!(tau[1] > 0.0); // the femur joint (q2) holds the stretched leg up
/// ```
pub fn inverse_dynamics(model: &LegModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<DVector<f64>, ModelError> {
    AnyMultibody::new(model)?.inverse_dynamics(model, q, qd, qdd)
}

/// Forward dynamics ([`aba()`]) for slices: q̈ (rad/s² or m/s²) under `tau` at `q`, `qd`.
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let qdd = hexabot::dynamics::forward_dynamics(&leg, &[0.0; 3], &[0.0; 3], &[0.0; 3]).unwrap();
/// assert!(qdd[1] < 0.0); // unpowered, the stretched leg falls
/// ```
pub fn forward_dynamics(model: &LegModel, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<DVector<f64>, ModelError> {
    AnyMultibody::new(model)?.forward_dynamics(model, q, qd, tau)
}
