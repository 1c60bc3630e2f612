//! The multibody part of `hexabot simulate`: a scenario's optional `[dynamics]` table,
//! the servo-tracking run on top of the kinematic reference, and what it adds to
//! summary.json (its samples.csv columns are in `formats/leg_samples.rs`, its figures in
//! `figures.rs`).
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
//!   scenario's |det J| threshold is refused (exit 2) with the time and the point.
//!
//! The leg, with its inertias and the leg file's gravity, starts at (q0, q̇_ref(0)) and
//! is driven by the actuator; see `hexabot::dynamics::servo_sim`.

use crate::failure::Failure;
use crate::leg_file::LoadedLeg;
use crate::units::LengthUnit;
use anyhow::Result;
use hexabot::control::command::Command;
use hexabot::control::experiment::{Sample, Scenario};
use hexabot::control::servo_tracking::{track, Reference, ServoTracking, TrackingError, TrackingSettings};
use hexabot::dynamics::actuator::ActuatorKind;
use hexabot::dynamics::{Actuator, Integrator};
use hexabot::ik::reference::{IkReferenceError, PathProblem};
use serde::Deserialize;
use serde_json::{json, Value};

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
            crate::bad_input!(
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
                crate::bad_input!("{source}: dynamics.{key} does not apply to actuator = \"{word}\"");
            }
        }
        for (key, v) in given {
            match (used.contains(&key), v) {
                (true, None) => crate::bad_input!("{source}: dynamics.{key} is required for actuator = \"{word}\""),
                (true, Some(v)) if !v.is_finite() || v < 0.0 => {
                    crate::bad_input!("{source}: dynamics.{key} = {v} must be a finite number ≥ 0 (SI)")
                }
                _ => {}
            }
        }
        let limit = match self.torque_limit {
            None => f64::INFINITY,
            Some(v) if v > 0.0 && v.is_finite() => v,
            Some(v) => crate::bad_input!("{source}: dynamics.torque_limit = {v} N·m must be a finite number > 0"),
        };
        if self.torque_limit.is_some() && !self.actuator.has_torque_limit() {
            crate::bad_input!("{source}: dynamics.torque_limit does not apply to actuator = \"{word}\"");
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

/// A finished multibody run.
pub struct DynamicsRun {
    /// Settings used.
    pub setup: TrackingSettings,
    /// The samples, the totals and the IK reference's report.
    pub tracking: ServoTracking,
}

/// The refusal of an IK reference, in the scenario's length unit, with `--json` details.
fn ik_failure(e: &IkReferenceError, source: &str, lu: LengthUnit) -> Failure {
    let k = 1.0 / lu.metres();
    let u = lu.as_str();
    match e {
        IkReferenceError::AtTime { t, target, reason } => {
            let kind = match reason {
                PathProblem::Ik(_) => "unreachable",
                PathProblem::NearSingular { .. } | PathProblem::CrossedLocus { .. } => "near_singular",
                PathProblem::OutsideLimits { .. } => "outside_limits",
            };
            Failure::new(
                kind,
                format!(
                    "{source}: dynamics.reference = \"ik\": the commanded foot path cannot be followed by IK at \
                     t = {t} s, foot target ({:.6}, {:.6}, {:.6}) {u}: {reason} (SI units in the reason)",
                    target.x * k,
                    target.y * k,
                    target.z * k
                ),
            )
            .with_details(
                json!({"t": t, "target": [target.x * k, target.y * k, target.z * k], "length_unit": u,
                                 "reason": reason.to_string()}),
            )
        }
        other => Failure::bad_input(format!("{source}: dynamics.reference = \"ik\": {other}")),
    }
}

/// Track the joint reference the setup names with the multibody leg
/// ([`hexabot::control::servo_tracking::track`]): the kinematic run `reference` (every
/// step, spacing `scenario.dt`), or the IK of the scenario's foot path.
pub fn run(
    leg: &LoadedLeg,
    setup: &TrackingSettings,
    scenario: &Scenario,
    reference: &[Sample],
    source: &str,
    lu: LengthUnit,
) -> Result<DynamicsRun> {
    let tracking = track(&leg.model, scenario, reference, setup).map_err(|e| -> anyhow::Error {
        match &e {
            TrackingError::Reference(e) => ik_failure(e, source, lu).into(),
            _ => Failure::bad_input(format!(
                "{source}: dynamics with leg '{}' ({}): {e}",
                leg.model.name(),
                leg.source
            ))
            .into(),
        }
    })?;
    Ok(DynamicsRun {
        setup: *setup,
        tracking,
    })
}

fn actuator_json(a: &Actuator) -> Value {
    let lim = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    match *a {
        Actuator::Passive => json!({"name": "passive"}),
        Actuator::IdealTorque => json!({"name": "ideal_torque"}),
        Actuator::PositionServo {
            stiffness,
            damping,
            torque_limit,
        } => {
            json!({"name": "position_servo", "stiffness": stiffness, "damping": damping, "torque_limit": lim(torque_limit)})
        }
        Actuator::VelocityServo { gain, torque_limit } => {
            json!({"name": "velocity_servo", "gain": gain, "torque_limit": lim(torque_limit)})
        }
        Actuator::PdGravity {
            stiffness,
            damping,
            torque_limit,
        } => {
            json!({"name": "pd_gravity", "stiffness": stiffness, "damping": damping, "torque_limit": lim(torque_limit)})
        }
        Actuator::ComputedTorque { kp, kd, torque_limit } => {
            json!({"name": "computed_torque", "kp": kp, "kd": kd, "torque_limit": lim(torque_limit)})
        }
    }
}

/// The `dynamics` object of summary.json (`u` the length unit, `k` m → u).
pub fn summary_json(r: &DynamicsRun, leg: &LoadedLeg, u: &str, k: f64) -> Value {
    let s = &r.tracking.summary;
    let g = leg.model.gravity();
    json!({
        "integrator": match r.setup.integrator {
            Integrator::SemiImplicitEuler => "semi_implicit_euler",
            Integrator::Rk4 => "rk4",
        },
        "actuator": actuator_json(&r.setup.actuator),
        "gravity": [g.x, g.y, g.z],
        "units": {
            "torque": "N·m", "joint_error": "rad", "foot_error": u, "time": "s", "gravity": "m/s^2",
            "stiffness": "N·m/rad", "damping": "N·m·s/rad", "gain": "N·m·s/rad", "kp": "1/s^2", "kd": "1/s",
            "energy": "J",
        },
        "reference": r.setup.reference.as_str(),
        "reference_definition": match r.setup.reference {
            Reference::ResolvedRate => "the kinematic run's q(t), q̇(t) at every step; q̈ by central differences",
            Reference::Ik => "q = IK(x_d(t)) on the branch continuous with the start, q̇ = J⁻¹ẋ_d, q̈ = J⁻¹(ẍ_d − J̇q̇), at every step",
        },
        "ik_reference": r.tracking.ik.as_ref().map(|i| json!({
            "branch": i.branch.as_str(),
            "branch_label_changes": i.branch_changes.iter().map(|(t, b)| json!({"t": t, "branch": b.as_str()})).collect::<Vec<_>>(),
            "min_abs_det_j": {"value": i.min_abs_det * k * k * k, "t": i.min_abs_det_t, "unit": format!("{u}^3")},
            "start_offset": i.start_offset,
            "start_offset_unit": "rad",
        })),
        "foot_error_definition": "|FK(q) − FK(q_ref)|",
        "peak_torque": s.peak_torque,
        "rms_torque": s.rms_torque,
        "max_joint_error": s.max_joint_error,
        "max_foot_error": s.max_foot_error * k,
        "rms_foot_error": s.rms_foot_error * k,
        "time_saturated": s.time_saturated,
        "time_saturated_per_joint": s.time_saturated_per_joint,
        "saturated": s.time_saturated > 0.0,
        "final_foot_error": r.tracking.samples.last().map(|x| x.foot_error * k),
    })
}

/// One sentence for the text summary.
pub fn summary_text(r: &DynamicsRun, u: &str, k: f64) -> String {
    let s = &r.tracking.summary;
    format!(
        " Multibody ({:?}, {:?}, reference {}): peak torque [{:.3}, {:.3}, {:.3}] N·m, RMS [{:.3}, {:.3}, {:.3}] N·m; foot tracking \
         error max {:.3} {u}, RMS {:.3} {u}; saturated {:.3} s.",
        r.setup.integrator,
        r.setup.actuator.kind().as_str(),
        match &r.tracking.ik {
            Some(i) => format!("ik, branch {}", i.branch),
            None => r.setup.reference.as_str().to_string(),
        },
        s.peak_torque[0],
        s.peak_torque[1],
        s.peak_torque[2],
        s.rms_torque[0],
        s.rms_torque[1],
        s.rms_torque[2],
        s.max_foot_error * k,
        s.rms_foot_error * k,
        s.time_saturated
    )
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
