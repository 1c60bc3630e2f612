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
use serde::Serialize;
use serde_json::json;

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

/// The actuator and its parameters (torque limits: null when unlimited).
#[derive(Debug, Serialize)]
struct ActuatorOut {
    name: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    stiffness: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gain: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kp: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kd: Option<f64>,
    /// Outer None: the actuator has no limit field; inner None: unlimited.
    #[serde(skip_serializing_if = "Option::is_none")]
    torque_limit: Option<Option<f64>>,
}

fn actuator_out(a: &Actuator) -> ActuatorOut {
    let lim = |v: f64| Some(v.is_finite().then_some(v));
    let mut o = ActuatorOut {
        name: "",
        stiffness: None,
        damping: None,
        gain: None,
        kp: None,
        kd: None,
        torque_limit: None,
    };
    match *a {
        Actuator::Passive => o.name = "passive",
        Actuator::IdealTorque => o.name = "ideal_torque",
        Actuator::PositionServo {
            stiffness,
            damping,
            torque_limit,
        } => {
            o.name = "position_servo";
            (o.stiffness, o.damping, o.torque_limit) = (Some(stiffness), Some(damping), lim(torque_limit));
        }
        Actuator::VelocityServo { gain, torque_limit } => {
            o.name = "velocity_servo";
            (o.gain, o.torque_limit) = (Some(gain), lim(torque_limit));
        }
        Actuator::PdGravity {
            stiffness,
            damping,
            torque_limit,
        } => {
            o.name = "pd_gravity";
            (o.stiffness, o.damping, o.torque_limit) = (Some(stiffness), Some(damping), lim(torque_limit));
        }
        Actuator::ComputedTorque { kp, kd, torque_limit } => {
            o.name = "computed_torque";
            (o.kp, o.kd, o.torque_limit) = (Some(kp), Some(kd), lim(torque_limit));
        }
    }
    o
}

/// The units of the `dynamics` object.
#[derive(Debug, Serialize)]
struct DynamicsUnits {
    torque: &'static str,
    joint_error: &'static str,
    foot_error: String,
    time: &'static str,
    gravity: &'static str,
    stiffness: &'static str,
    damping: &'static str,
    gain: &'static str,
    kp: &'static str,
    kd: &'static str,
    energy: &'static str,
}

/// A branch label change of the IK reference.
#[derive(Debug, Serialize)]
struct BranchChange {
    t: f64,
    branch: &'static str,
}

/// The smallest |det J| along the IK reference.
#[derive(Debug, Serialize)]
struct MinAbsDet {
    value: f64,
    t: f64,
    unit: String,
}

/// The IK reference's branch and its changes.
#[derive(Debug, Serialize)]
struct IkReferenceOut {
    branch: &'static str,
    branch_label_changes: Vec<BranchChange>,
    min_abs_det_j: MinAbsDet,
    start_offset: f64,
    start_offset_unit: &'static str,
}

/// The `dynamics` object of summary.json and the multibody sentence of the text.
#[derive(Debug, Serialize)]
pub struct DynamicsSummary {
    integrator: &'static str,
    actuator: ActuatorOut,
    gravity: [f64; 3],
    units: DynamicsUnits,
    reference: &'static str,
    reference_definition: &'static str,
    ik_reference: Option<IkReferenceOut>,
    foot_error_definition: &'static str,
    peak_torque: Vec<f64>,
    rms_torque: Vec<f64>,
    max_joint_error: Vec<f64>,
    max_foot_error: f64,
    rms_foot_error: f64,
    time_saturated: f64,
    time_saturated_per_joint: Vec<f64>,
    saturated: bool,
    final_foot_error: Option<f64>,
    /// The text's names of the integrator, the actuator and the reference.
    #[serde(skip)]
    text_names: (String, String, String),
}

impl DynamicsSummary {
    /// `u` the length unit, `k` m → u.
    pub fn new(r: &DynamicsRun, leg: &LoadedLeg, u: &str, k: f64) -> Self {
        let s = &r.tracking.summary;
        let g = leg.model.gravity();
        DynamicsSummary {
            integrator: match r.setup.integrator {
                Integrator::SemiImplicitEuler => "semi_implicit_euler",
                Integrator::Rk4 => "rk4",
            },
            actuator: actuator_out(&r.setup.actuator),
            gravity: [g.x, g.y, g.z],
            units: DynamicsUnits {
                torque: "N·m",
                joint_error: "rad",
                foot_error: u.to_string(),
                time: "s",
                gravity: "m/s^2",
                stiffness: "N·m/rad",
                damping: "N·m·s/rad",
                gain: "N·m·s/rad",
                kp: "1/s^2",
                kd: "1/s",
                energy: "J",
            },
            reference: r.setup.reference.as_str(),
            reference_definition: match r.setup.reference {
                Reference::ResolvedRate => "the kinematic run's q(t), q̇(t) at every step; q̈ by central differences",
                Reference::Ik => "q = IK(x_d(t)) on the branch continuous with the start, q̇ = J⁻¹ẋ_d, q̈ = J⁻¹(ẍ_d − J̇q̇), at every step",
            },
            ik_reference: r.tracking.ik.as_ref().map(|i| IkReferenceOut {
                branch: i.branch.as_str(),
                branch_label_changes: i
                    .branch_changes
                    .iter()
                    .map(|(t, b)| BranchChange { t: *t, branch: b.as_str() })
                    .collect(),
                min_abs_det_j: MinAbsDet {
                    value: i.min_abs_det * k * k * k,
                    t: i.min_abs_det_t,
                    unit: format!("{u}^3"),
                },
                start_offset: i.start_offset,
                start_offset_unit: "rad",
            }),
            foot_error_definition: "|FK(q) − FK(q_ref)|",
            peak_torque: s.peak_torque.to_vec(),
            rms_torque: s.rms_torque.to_vec(),
            max_joint_error: s.max_joint_error.to_vec(),
            max_foot_error: s.max_foot_error * k,
            rms_foot_error: s.rms_foot_error * k,
            time_saturated: s.time_saturated,
            time_saturated_per_joint: s.time_saturated_per_joint.to_vec(),
            saturated: s.time_saturated > 0.0,
            final_foot_error: r.tracking.samples.last().map(|x| x.foot_error * k),
            text_names: (
                format!("{:?}", r.setup.integrator),
                format!("{:?}", r.setup.actuator.kind().as_str()),
                match &r.tracking.ik {
                    Some(i) => format!("ik, branch {}", i.branch),
                    None => r.setup.reference.as_str().to_string(),
                },
            ),
        }
    }

    /// One sentence for the text summary.
    pub fn text(&self) -> String {
        let u = &self.units.foot_error;
        let (integrator, actuator, reference) = &self.text_names;
        format!(
            " Multibody ({integrator}, {actuator}, reference {reference}): peak torque [{:.3}, {:.3}, {:.3}] N·m, RMS [{:.3}, {:.3}, {:.3}] N·m; foot tracking \
             error max {:.3} {u}, RMS {:.3} {u}; saturated {:.3} s.",
            self.peak_torque[0],
            self.peak_torque[1],
            self.peak_torque[2],
            self.rms_torque[0],
            self.rms_torque[1],
            self.rms_torque[2],
            self.max_foot_error,
            self.rms_foot_error,
            self.time_saturated
        )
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
