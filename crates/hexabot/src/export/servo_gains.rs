//! The position servos an export declares, and what an export can refuse.

use crate::model::ModelError;

/// A position servo per joint: τ = clip(kp·(q_ref − q) − kv·q̇, ±torque_limit).
///
/// MJCF writes each as a `<position>` actuator (`kp`, `kv`, `forcerange`); URDF keeps only
/// the torque limit (the joint's `effort`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Stiffness k_p, N·m/rad (N/m for a prismatic joint); ≥ 0.
    pub kp: f64,
    /// Damping k_v, N·m·s/rad (N·s/m); ≥ 0.
    pub kv: f64,
    /// Torque limit, N·m (N); > 0.
    pub torque_limit: f64,
}

impl Default for ServoGains {
    /// The seed leg's servo: k_p = 8 N·m/rad, k_v = 0.15 N·m·s/rad, |τ| ≤ 1.5 N·m.
    fn default() -> Self {
        ServoGains {
            kp: 8.0,
            kv: 0.15,
            torque_limit: 1.5,
        }
    }
}

/// Why an export was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// A servo gain is not a finite number in its range.
    #[error("servo {name} = {value} must be a finite number {bound}")]
    BadGain {
        /// `"kp"`, `"kv"`, `"torque_limit"` or `"friction"`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// `"≥ 0"` or `"> 0"`.
        bound: &'static str,
    },
    /// The legs' gravities, turned into the body frame, are not one gravity.
    #[error("leg {leg}'s gravity in the body frame [{}, {}, {}] m/s² differs from leg lf's [{}, {}, {}] m/s²: the robot has one gravity", gravity[0], gravity[1], gravity[2], first[0], first[1], first[2])]
    GravityDisagrees {
        /// The leg's short id.
        leg: &'static str,
        /// Its gravity in the body frame, m/s².
        gravity: [f64; 3],
        /// The first leg's, m/s².
        first: [f64; 3],
    },
    /// MuJoCo rejects a moving body without mass and inertia: the leg's dynamics problem.
    #[error("{0}; MuJoCo needs every moving body to have mass and inertia")]
    Dynamics(ModelError),
}

impl ServoGains {
    /// Checks each gain: k_p, k_v finite and ≥ 0, the torque limit finite and > 0.
    pub fn validate(&self) -> Result<(), ExportError> {
        for (name, value, strict) in [
            ("kp", self.kp, false),
            ("kv", self.kv, false),
            ("torque_limit", self.torque_limit, true),
        ] {
            if !value.is_finite() || value < 0.0 || (strict && value == 0.0) {
                let bound = if strict { "> 0" } else { "≥ 0" };
                return Err(ExportError::BadGain { name, value, bound });
            }
        }
        Ok(())
    }
}
