//! A simulate scenario's optional `[dynamics]` table: the multibody leg tracking the
//! kinematic reference (`hexabot::control::servo_tracking`).
//!
//! ```toml
//! [dynamics]                      # all numbers SI
//! integrator = "rk4"              # or "semi_implicit_euler"
//! actuator = "position_servo"     # passive | ideal_torque | position_servo | velocity_servo
//!                                 # | pd_gravity | computed_torque
//! stiffness = 8.0                 # N·m/rad     (position_servo, pd_gravity)
//! damping = 0.15                  # N·m·s/rad   (position_servo, pd_gravity)
//! # gain = 0.5                    # N·m·s/rad   (velocity_servo)
//! # kp = 400.0                    # 1/s²        (computed_torque)
//! # kd = 40.0                     # 1/s         (computed_torque)
//! torque_limit = 1.5              # N·m, |τ| ≤ this; omitted = no limit
//! reference = "resolved_rate"     # or "ik" (needs command.type = "line" or "ellipse")
//! ```
//!
//! The joint reference, at every step of the kinematic run:
//!
//! * `resolved_rate` (the default): the kinematic run itself, q_ref and q̇_ref from the
//!   run, q̈_ref by central differences of q̇_ref;
//! * `ik`: the analytic IK of the commanded foot path x_d(t) (`hexabot::ik::reference`):
//!   q_ref = IK(x_d) on the branch continuous with the start, q̇_ref = J⁻¹ẋ_d,
//!   q̈_ref = J⁻¹(ẍ_d − J̇q̇_ref); a path that leaves the reach or comes within the
//!   scenario's |det J| threshold is refused with the time and the point.
//!
//! The leg, with its inertias and the leg file's gravity, starts at (q0, q̇_ref(0)) and
//! is driven by the actuator; see `hexabot::dynamics::servo_sim`.

use crate::Result;
use hexabot::control::command::Command;
use hexabot::control::servo_tracking::{Reference, TrackingSettings};
use hexabot::dynamics::actuator::ActuatorKind;
use hexabot::dynamics::{Actuator, Integrator};
use serde::Deserialize;

/// The `[dynamics]` table as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsEntry {
    integrator: Integrator,
    actuator: ActuatorKind,
    #[serde(default)]
    reference: Reference,
    stiffness: Option<f64>,
    damping: Option<f64>,
    gain: Option<f64>,
    kp: Option<f64>,
    kd: Option<f64>,
    torque_limit: Option<f64>,
}

impl DynamicsEntry {
    /// Check the table: the parameters the actuator needs, none it does not use, and a
    /// foot-path `command` for `reference = "ik"`.
    pub fn setup(&self, source: &str, command: &Command) -> Result<TrackingSettings> {
        if self.reference.check(command).is_err() {
            crate::bad!(
                source,
                "dynamics.reference",
                "ik",
                "{source}: dynamics.reference = \"ik\" needs a foot path to invert (command.type = \"line\" or \
                 \"ellipse\"); command.type = \"{}\" gives only velocities (use reference = \"resolved_rate\")",
                command.kind()
            );
        }
        let used = self.actuator.gains();
        let word = self.actuator.as_str();
        let given = [
            ("stiffness", self.stiffness),
            ("damping", self.damping),
            ("gain", self.gain),
            ("kp", self.kp),
            ("kd", self.kd),
        ];
        // first what does not belong, then what is missing or out of range
        for (key, v) in given {
            if !used.contains(&key) && v.is_some() {
                crate::bad!(
                    source,
                    format!("dynamics.{key}"),
                    v.unwrap_or_default(),
                    "{source}: dynamics.{key} does not apply to actuator = \"{word}\""
                );
            }
        }
        for (key, v) in given {
            match (used.contains(&key), v) {
                (true, None) => crate::bad!(
                    source,
                    format!("dynamics.{key}"),
                    "",
                    "{source}: dynamics.{key} is required for actuator = \"{word}\""
                ),
                (true, Some(v)) if !v.is_finite() || v < 0.0 => {
                    crate::bad!(
                        source,
                        format!("dynamics.{key}"),
                        v,
                        "{source}: dynamics.{key} = {v} must be a finite number ≥ 0 (SI)"
                    )
                }
                _ => {}
            }
        }
        let limit = match self.torque_limit {
            None => f64::INFINITY,
            Some(v) if v > 0.0 && v.is_finite() => v,
            Some(v) => crate::bad!(
                source,
                "dynamics.torque_limit",
                v,
                "{source}: dynamics.torque_limit = {v} N·m must be a finite number > 0"
            ),
        };
        if self.torque_limit.is_some() && !self.actuator.has_torque_limit() {
            crate::bad!(
                source,
                "dynamics.torque_limit",
                self.torque_limit.unwrap_or_default(),
                "{source}: dynamics.torque_limit does not apply to actuator = \"{word}\""
            );
        }
        let g = |v: Option<f64>| v.unwrap_or(0.0);
        let actuator = match self.actuator {
            ActuatorKind::Passive => Actuator::Passive,
            ActuatorKind::IdealTorque => Actuator::IdealTorque,
            ActuatorKind::PositionServo => Actuator::PositionServo {
                stiffness: g(self.stiffness),
                damping: g(self.damping),
                torque_limit: limit,
            },
            ActuatorKind::VelocityServo => Actuator::VelocityServo {
                gain: g(self.gain),
                torque_limit: limit,
            },
            ActuatorKind::PdGravity => Actuator::PdGravity {
                stiffness: g(self.stiffness),
                damping: g(self.damping),
                torque_limit: limit,
            },
            ActuatorKind::ComputedTorque => Actuator::ComputedTorque {
                kp: g(self.kp),
                kd: g(self.kd),
                torque_limit: limit,
            },
        };
        Ok(TrackingSettings {
            integrator: self.integrator,
            actuator,
            reference: self.reference,
        })
    }
}

#[cfg(test)]
mod tests {
    use hexabot::control::command::{Plane, TimeScaling};
    use hexabot::control::servo_tracking::Reference;
    use hexabot::dynamics::actuator::ActuatorKind;
    use hexabot::dynamics::Integrator;
    use hexabot::JointKind;
    use serde::de::DeserializeOwned;

    /// Each word a file may hold reads as the library value, and that value is written
    /// back (JSON) as the same word: the words of the file formats (docs/formats) stay.
    fn round_trip<T: DeserializeOwned + serde::Serialize + PartialEq + std::fmt::Debug>(words: &[(&str, T)]) {
        #[derive(serde::Deserialize)]
        struct Entry<T> {
            word: T,
        }
        for (word, value) in words {
            let read: Entry<T> = toml::from_str(&format!("word = \"{word}\"")).unwrap();
            assert_eq!(&read.word, value, "{word}");
            assert_eq!(serde_json::to_value(value).unwrap(), serde_json::json!(word));
        }
        assert!(toml::from_str::<Entry<T>>("word = \"not_a_word\"").is_err());
    }

    #[test]
    fn file_words_are_the_library_enums_serde_names() {
        round_trip(&[
            ("semi_implicit_euler", Integrator::SemiImplicitEuler),
            ("rk4", Integrator::Rk4),
        ]);
        round_trip(&[("resolved_rate", Reference::ResolvedRate), ("ik", Reference::Ik)]);
        round_trip(&[
            ("passive", ActuatorKind::Passive),
            ("ideal_torque", ActuatorKind::IdealTorque),
            ("position_servo", ActuatorKind::PositionServo),
            ("velocity_servo", ActuatorKind::VelocityServo),
            ("pd_gravity", ActuatorKind::PdGravity),
            ("computed_torque", ActuatorKind::ComputedTorque),
        ]);
        for k in ActuatorKind::ALL {
            assert_eq!(serde_json::to_value(k).unwrap(), serde_json::json!(k.as_str()));
        }
        round_trip(&[
            ("linear", TimeScaling::Linear),
            ("cubic", TimeScaling::Cubic),
            ("quintic", TimeScaling::Quintic),
        ]);
        round_trip(&[("xy", Plane::Xy), ("xz", Plane::Xz), ("yz", Plane::Yz)]);
        round_trip(&[
            ("revolute", JointKind::Revolute),
            ("prismatic", JointKind::Prismatic),
            ("fixed", JointKind::Fixed),
        ]);
        for r in [Reference::ResolvedRate, Reference::Ik] {
            assert_eq!(serde_json::to_value(r).unwrap(), serde_json::json!(r.as_str()));
        }
        for p in [Plane::Xy, Plane::Xz, Plane::Yz] {
            assert_eq!(serde_json::to_value(p).unwrap(), serde_json::json!(p.as_str()));
        }
        for s in [TimeScaling::Linear, TimeScaling::Cubic, TimeScaling::Quintic] {
            assert_eq!(serde_json::to_value(s).unwrap(), serde_json::json!(s.as_str()));
        }
        for k in [JointKind::Revolute, JointKind::Prismatic, JointKind::Fixed] {
            assert_eq!(serde_json::to_value(k).unwrap(), serde_json::json!(k.as_str()));
        }
    }
}
