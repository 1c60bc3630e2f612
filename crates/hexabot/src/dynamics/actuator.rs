//! Actuators and joint controllers: the torque each joint gets for a joint reference.
//!
//! A closed set of models differing in their laws and numbers, so an enum ([`Actuator`]).
//! With e = q_ref − q, ė = q̇_ref − q̇ and sat(x) = clamp(x, −τ_max, τ_max) per joint:
//!
//! | variant | torque (N·m or N) |
//! |---|---|
//! | `Passive` | 0 (the joints are free) |
//! | `IdealTorque` | RNEA(q_ref, q̇_ref, q̈_ref): the reference's own torque, open loop, unlimited |
//! | `PositionServo` | sat(k_p e − k_d q̇): a hobby servo, spring to the commanded angle, damping on the shaft speed |
//! | `VelocityServo` | sat(k_v ė) |
//! | `PdGravity` | sat(k_p e + k_d ė + g(q)) |
//! | `ComputedTorque` | sat(RNEA(q, q̇, q̈_ref + k_p e + k_d ė)), k_p in 1/s², k_d in 1/s |
//!
//! A joint is *saturated* when the law's unclamped torque exceeds the limit.

use super::gravity::gravity_torques;
use super::multibody::{JointVector, Multibody};
use super::rnea::rnea;
use thiserror::Error;

/// Where a joint should be: position (rad or m), speed, acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointTarget<const N: usize> {
    /// Reference position, rad or m.
    pub q: JointVector<N>,
    /// Reference speed, rad/s or m/s.
    pub qd: JointVector<N>,
    /// Reference acceleration, rad/s² or m/s².
    pub qdd: JointVector<N>,
}

/// How each joint is driven. Gains are the same on every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Actuator {
    /// No torque: the chain moves under gravity alone.
    Passive,
    /// The inverse dynamics of the reference, applied open loop without a limit.
    IdealTorque,
    /// A hobby position servo: τ = sat(stiffness·e − damping·q̇).
    PositionServo {
        /// k_p, N·m/rad (N/m for prismatic joints).
        stiffness: f64,
        /// k_d, N·m·s/rad (N·s/m).
        damping: f64,
        /// τ_max, N·m (N); `f64::INFINITY` for none.
        torque_limit: f64,
    },
    /// A velocity servo: τ = sat(gain·ė).
    VelocityServo {
        /// k_v, N·m·s/rad (N·s/m).
        gain: f64,
        /// τ_max, N·m (N).
        torque_limit: f64,
    },
    /// PD with gravity compensation: τ = sat(stiffness·e + damping·ė + g(q)).
    PdGravity {
        /// k_p, N·m/rad.
        stiffness: f64,
        /// k_d, N·m·s/rad.
        damping: f64,
        /// τ_max, N·m.
        torque_limit: f64,
    },
    /// Computed torque: τ = sat(RNEA(q, q̇, q̈_ref + kp·e + kd·ė)), exact feedback
    /// linearisation when unsaturated (the error obeys ë + kd ė + kp e = 0).
    ComputedTorque {
        /// kp, 1/s².
        kp: f64,
        /// kd, 1/s.
        kd: f64,
        /// τ_max, N·m.
        torque_limit: f64,
    },
}

/// An actuator parameter out of range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ActuatorError {
    /// A gain negative or not finite, or a limit not positive.
    #[error("actuator {field} = {value} must be {requirement}")]
    Parameter {
        /// Parameter name (`stiffness`, `damping`, `gain`, `kp`, `kd`, `torque_limit`).
        field: &'static str,
        /// The value found (SI).
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
}

/// Torques applied to the joints and which of them hit their limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorOutput<const N: usize> {
    /// Applied torque per joint, N·m or N (after the limit).
    pub torque: JointVector<N>,
    /// Joint j's law asked for more than its limit.
    pub saturated: [bool; N],
}

impl Actuator {
    /// Check gains (finite, ≥ 0) and limits (> 0, may be infinite).
    ///
    /// ```
    /// use hexabot::dynamics::Actuator;
    /// let servo = Actuator::PositionServo { stiffness: 8.0, damping: 0.15, torque_limit: 1.5 };
    /// assert!(servo.validate().is_ok());
    /// let bad = Actuator::PositionServo { stiffness: -8.0, damping: 0.15, torque_limit: 1.5 };
    /// assert!(bad.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), ActuatorError> {
        let gain = |field, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(ActuatorError::Parameter {
                    field,
                    value,
                    requirement: "a finite number ≥ 0",
                })
            }
        };
        let limit = |value: f64| {
            if value > 0.0 && !value.is_nan() {
                Ok(())
            } else {
                Err(ActuatorError::Parameter {
                    field: "torque_limit",
                    value,
                    requirement: "> 0 (N·m)",
                })
            }
        };
        match *self {
            Actuator::Passive | Actuator::IdealTorque => Ok(()),
            Actuator::PositionServo {
                stiffness,
                damping,
                torque_limit,
            }
            | Actuator::PdGravity {
                stiffness,
                damping,
                torque_limit,
            } => {
                gain("stiffness", stiffness)?;
                gain("damping", damping)?;
                limit(torque_limit)
            }
            Actuator::VelocityServo { gain: g, torque_limit } => {
                gain("gain", g)?;
                limit(torque_limit)
            }
            Actuator::ComputedTorque { kp, kd, torque_limit } => {
                gain("kp", kp)?;
                gain("kd", kd)?;
                limit(torque_limit)
            }
        }
    }

    /// The torque limit, N·m (infinite for `Passive` and `IdealTorque`).
    pub fn torque_limit(&self) -> f64 {
        match *self {
            Actuator::Passive | Actuator::IdealTorque => f64::INFINITY,
            Actuator::PositionServo { torque_limit, .. }
            | Actuator::VelocityServo { torque_limit, .. }
            | Actuator::PdGravity { torque_limit, .. }
            | Actuator::ComputedTorque { torque_limit, .. } => torque_limit,
        }
    }

    /// The torques at state (`q`, `qd`) for `target`.
    ///
    /// ```
    /// use hexabot::dynamics::{Actuator, JointTarget, Multibody};
    /// use nalgebra::Vector3;
    /// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
    /// let servo = Actuator::PositionServo { stiffness: 8.0, damping: 0.15, torque_limit: 1.5 };
    /// let target = JointTarget { q: Vector3::new(0.0, 0.0, 1.0), qd: Vector3::zeros(), qdd: Vector3::zeros() };
    /// let out = servo.torque(&mb, &Vector3::zeros(), &Vector3::zeros(), &target);
    /// assert_eq!(out.torque[2], 1.5);   // 8 N·m/rad × 1 rad, clamped
    /// assert!(out.saturated[2] && !out.saturated[0]);
    /// ```
    #[inline(always)]
    pub fn torque<const N: usize>(
        &self,
        mb: &Multibody<N>,
        q: &JointVector<N>,
        qd: &JointVector<N>,
        target: &JointTarget<N>,
    ) -> ActuatorOutput<N> {
        // the servo laws inline at every integrator stage; the model-based ones call out
        let raw = match *self {
            Actuator::Passive => JointVector::<N>::zeros(),
            Actuator::PositionServo { stiffness, damping, .. } => (target.q - q) * stiffness - qd * damping,
            Actuator::VelocityServo { gain, .. } => (target.qd - qd) * gain,
            _ => self.model_based(mb, q, qd, target),
        };
        // `validate` refuses a limit that is not > 0; an actuator built without it still
        // must not panic in `clamp` (NaN or negative bounds): NaN is no limit, −τ is τ.
        let limit = self.torque_limit();
        let limit = if limit.is_nan() { f64::INFINITY } else { limit.abs() };
        let mut saturated = [false; N];
        let torque = JointVector::<N>::from_fn(|i, _| {
            saturated[i] = raw[i].abs() > limit;
            raw[i].clamp(-limit, limit)
        });
        ActuatorOutput { torque, saturated }
    }

    /// The unclamped torque of the laws that use the dynamics model (`IdealTorque`,
    /// `PdGravity`, `ComputedTorque`; zero for the others).
    #[inline(never)]
    fn model_based<const N: usize>(
        &self,
        mb: &Multibody<N>,
        q: &JointVector<N>,
        qd: &JointVector<N>,
        target: &JointTarget<N>,
    ) -> JointVector<N> {
        let e = target.q - q;
        let ed = target.qd - qd;
        match *self {
            Actuator::IdealTorque => rnea(mb, &target.q, &target.qd, &target.qdd),
            Actuator::PdGravity { stiffness, damping, .. } => e * stiffness + ed * damping + gravity_torques(mb, q),
            Actuator::ComputedTorque { kp, kd, .. } => rnea(mb, q, qd, &(target.qdd + e * kp + ed * kd)),
            Actuator::Passive | Actuator::PositionServo { .. } | Actuator::VelocityServo { .. } => {
                JointVector::<N>::zeros()
            }
        }
    }
}

/// What an [`Actuator`] is, without its numbers: the word in files and reports
/// (`position_servo`, …) and the gains its law takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ActuatorKind {
    /// [`Actuator::Passive`].
    Passive,
    /// [`Actuator::IdealTorque`].
    IdealTorque,
    /// [`Actuator::PositionServo`].
    PositionServo,
    /// [`Actuator::VelocityServo`].
    VelocityServo,
    /// [`Actuator::PdGravity`].
    PdGravity,
    /// [`Actuator::ComputedTorque`].
    ComputedTorque,
}

impl ActuatorKind {
    /// Every kind, in declaration order.
    pub const ALL: [ActuatorKind; 6] = [
        ActuatorKind::Passive,
        ActuatorKind::IdealTorque,
        ActuatorKind::PositionServo,
        ActuatorKind::VelocityServo,
        ActuatorKind::PdGravity,
        ActuatorKind::ComputedTorque,
    ];

    /// `passive`, `ideal_torque`, `position_servo`, `velocity_servo`, `pd_gravity`,
    /// `computed_torque`.
    pub fn as_str(self) -> &'static str {
        match self {
            ActuatorKind::Passive => "passive",
            ActuatorKind::IdealTorque => "ideal_torque",
            ActuatorKind::PositionServo => "position_servo",
            ActuatorKind::VelocityServo => "velocity_servo",
            ActuatorKind::PdGravity => "pd_gravity",
            ActuatorKind::ComputedTorque => "computed_torque",
        }
    }

    /// The names of the gains the law takes (the fields of its [`Actuator`] variant,
    /// besides `torque_limit`).
    ///
    /// ```
    /// use hexabot::dynamics::actuator::ActuatorKind;
    /// assert_eq!(ActuatorKind::PositionServo.gains(), ["stiffness", "damping"]);
    /// ```
    pub fn gains(self) -> &'static [&'static str] {
        match self {
            ActuatorKind::Passive | ActuatorKind::IdealTorque => &[],
            ActuatorKind::PositionServo | ActuatorKind::PdGravity => &["stiffness", "damping"],
            ActuatorKind::VelocityServo => &["gain"],
            ActuatorKind::ComputedTorque => &["kp", "kd"],
        }
    }

    /// Does the law saturate at a torque limit? (not `passive` nor `ideal_torque`)
    pub fn has_torque_limit(self) -> bool {
        !matches!(self, ActuatorKind::Passive | ActuatorKind::IdealTorque)
    }
}

impl Actuator {
    /// The actuator's kind.
    ///
    /// ```
    /// use hexabot::dynamics::{actuator::ActuatorKind, Actuator};
    /// let a = Actuator::VelocityServo { gain: 0.5, torque_limit: 1.0 };
    /// assert_eq!(a.kind(), ActuatorKind::VelocityServo);
    /// ```
    pub fn kind(&self) -> ActuatorKind {
        match self {
            Actuator::Passive => ActuatorKind::Passive,
            Actuator::IdealTorque => ActuatorKind::IdealTorque,
            Actuator::PositionServo { .. } => ActuatorKind::PositionServo,
            Actuator::VelocityServo { .. } => ActuatorKind::VelocityServo,
            Actuator::PdGravity { .. } => ActuatorKind::PdGravity,
            Actuator::ComputedTorque { .. } => ActuatorKind::ComputedTorque,
        }
    }
}
