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
use hexabot::dynamics::{simulate, Actuator, Integrator, JointTarget, Multibody, SimSample, SimSettings, SimSummary};
use hexabot::ik::reference::{ik_reference, IkReferenceError, IkReferenceSettings, PathProblem};
use hexabot::ik::Branch;
use serde::Deserialize;
use serde_json::{json, Value};

/// `integrator` of the `[dynamics]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DynIntegratorWord {
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
    /// Classic RK4.
    Rk4,
}

/// `actuator` of the `[dynamics]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorWord {
    /// No torque.
    Passive,
    /// Inverse dynamics of the reference, open loop.
    IdealTorque,
    /// Hobby position servo.
    PositionServo,
    /// Velocity servo.
    VelocityServo,
    /// PD with gravity compensation.
    PdGravity,
    /// Computed torque.
    ComputedTorque,
}

/// `reference` of the `[dynamics]` table: what joint reference the actuators track.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceWord {
    /// The kinematic (resolved-rate) run's q(t), q̇(t).
    #[default]
    ResolvedRate,
    /// The analytic IK of the commanded foot path.
    Ik,
}

impl ReferenceWord {
    /// As in files and summary.json: `resolved_rate` or `ik`.
    pub fn as_str(self) -> &'static str {
        match self {
            ReferenceWord::ResolvedRate => "resolved_rate",
            ReferenceWord::Ik => "ik",
        }
    }
}

/// The `[dynamics]` table as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsEntry {
    integrator: DynIntegratorWord,
    actuator: ActuatorWord,
    #[serde(default)]
    reference: ReferenceWord,
    stiffness: Option<f64>,
    damping: Option<f64>,
    gain: Option<f64>,
    kp: Option<f64>,
    kd: Option<f64>,
    torque_limit: Option<f64>,
}

/// The validated multibody settings of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsSetup {
    /// Integrator of the equations of motion.
    pub integrator: Integrator,
    /// Actuator on every joint.
    pub actuator: Actuator,
    /// The joint reference tracked.
    pub reference: ReferenceWord,
}

impl DynamicsEntry {
    /// Check the table: the parameters the actuator needs, none it does not use, and a
    /// foot-path `command` for `reference = "ik"`.
    pub fn setup(&self, source: &str, command: &Command) -> Result<DynamicsSetup> {
        if self.reference == ReferenceWord::Ik && matches!(command, Command::Velocity(_)) {
            crate::bad_input!(
                "{source}: dynamics.reference = \"ik\" needs a foot path to invert (command.type = \"line\" or \
                 \"ellipse\"); command.type = \"{}\" gives only velocities (use reference = \"resolved_rate\")",
                command.kind()
            );
        }
        let used: &[&str] = match self.actuator {
            ActuatorWord::Passive | ActuatorWord::IdealTorque => &[],
            ActuatorWord::PositionServo | ActuatorWord::PdGravity => &["stiffness", "damping"],
            ActuatorWord::VelocityServo => &["gain"],
            ActuatorWord::ComputedTorque => &["kp", "kd"],
        };
        let word = match self.actuator {
            ActuatorWord::Passive => "passive",
            ActuatorWord::IdealTorque => "ideal_torque",
            ActuatorWord::PositionServo => "position_servo",
            ActuatorWord::VelocityServo => "velocity_servo",
            ActuatorWord::PdGravity => "pd_gravity",
            ActuatorWord::ComputedTorque => "computed_torque",
        };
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
        if self.torque_limit.is_some() && matches!(self.actuator, ActuatorWord::Passive | ActuatorWord::IdealTorque) {
            crate::bad_input!("{source}: dynamics.torque_limit does not apply to actuator = \"{word}\"");
        }
        let g = |v: Option<f64>| v.unwrap_or(0.0);
        let actuator = match self.actuator {
            ActuatorWord::Passive => Actuator::Passive,
            ActuatorWord::IdealTorque => Actuator::IdealTorque,
            ActuatorWord::PositionServo => Actuator::PositionServo {
                stiffness: g(self.stiffness),
                damping: g(self.damping),
                torque_limit: limit,
            },
            ActuatorWord::VelocityServo => Actuator::VelocityServo {
                gain: g(self.gain),
                torque_limit: limit,
            },
            ActuatorWord::PdGravity => Actuator::PdGravity {
                stiffness: g(self.stiffness),
                damping: g(self.damping),
                torque_limit: limit,
            },
            ActuatorWord::ComputedTorque => Actuator::ComputedTorque {
                kp: g(self.kp),
                kd: g(self.kd),
                torque_limit: limit,
            },
        };
        let integrator = match self.integrator {
            DynIntegratorWord::SemiImplicitEuler => Integrator::SemiImplicitEuler,
            DynIntegratorWord::Rk4 => Integrator::Rk4,
        };
        Ok(DynamicsSetup {
            integrator,
            actuator,
            reference: self.reference,
        })
    }
}

/// A finished multibody run.
pub struct DynamicsRun {
    /// Settings used.
    pub setup: DynamicsSetup,
    /// One sample per kinematic step.
    pub samples: Vec<SimSample<3>>,
    /// Totals.
    pub summary: SimSummary<3>,
    /// What the IK reference reports, for `reference = "ik"`.
    pub ik: Option<IkInfo>,
}

/// The IK reference's own report (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct IkInfo {
    /// Branch of the first sample.
    pub branch: Branch,
    /// (t in s, label) where the knee label swapped (no singularity; `ik_reference` docs).
    pub branch_changes: Vec<(f64, Branch)>,
    /// Smallest |det J| along the reference, m³, and when (s).
    pub min_abs_det: (f64, f64),
    /// |q_ref(0) − q0|, rad.
    pub start_offset: f64,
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

/// Track the joint reference the setup names with the multibody leg: the kinematic run
/// `reference` (every step, spacing `scenario.dt`), or the IK of the scenario's foot path
/// sampled at the same instants.
pub fn run(
    leg: &LoadedLeg,
    setup: &DynamicsSetup,
    scenario: &Scenario,
    reference: &[Sample],
    source: &str,
    lu: LengthUnit,
) -> Result<DynamicsRun> {
    let fail = |e: &dyn std::fmt::Display| -> anyhow::Error {
        Failure::bad_input(format!(
            "{source}: dynamics with leg '{}' ({}): {e}",
            leg.model.name(),
            leg.source
        ))
        .into()
    };
    let mb = Multibody::<3>::new(&leg.model).map_err(|e| fail(&e))?;
    let dt = scenario.dt;
    let (targets, ik) = match setup.reference {
        ReferenceWord::ResolvedRate => (resolved_rate_targets(reference, dt), None),
        ReferenceWord::Ik => {
            let settings = IkReferenceSettings {
                dt,
                samples: reference.len(),
                det_threshold: scenario.control.threshold.det,
            };
            let r = ik_reference(&leg.model, &scenario.command, &scenario.q0, &settings)
                .map_err(|e| ik_failure(&e, source, lu))?;
            let info = IkInfo {
                branch: r.branch,
                branch_changes: r.branch_changes,
                min_abs_det: (r.min_abs_det, r.min_abs_det_t),
                start_offset: r.start_offset,
            };
            (r.targets, Some(info))
        }
    };
    let settings = SimSettings {
        dt,
        integrator: setup.integrator,
        actuator: setup.actuator,
    };
    let (samples, summary) =
        simulate(&leg.model, &mb, &settings, &targets, &scenario.q0, &targets[0].qd).map_err(|e| fail(&e))?;
    Ok(DynamicsRun {
        setup: *setup,
        samples,
        summary,
        ik,
    })
}

/// The kinematic run as a joint reference: q, q̇ per step; q̈ by central differences of
/// q̇ (one-sided at the ends).
fn resolved_rate_targets(reference: &[Sample], dt: f64) -> Vec<JointTarget<3>> {
    let n = reference.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            let span = (b - a) as f64 * dt;
            let qdd = if span > 0.0 {
                (reference[b].qd - reference[a].qd) / span
            } else {
                nalgebra::Vector3::zeros()
            };
            JointTarget {
                q: reference[k].q,
                qd: reference[k].qd,
                qdd,
            }
        })
        .collect()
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
    let s = &r.summary;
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
            ReferenceWord::ResolvedRate => "the kinematic run's q(t), q̇(t) at every step; q̈ by central differences",
            ReferenceWord::Ik => "q = IK(x_d(t)) on the branch continuous with the start, q̇ = J⁻¹ẋ_d, q̈ = J⁻¹(ẍ_d − J̇q̇), at every step",
        },
        "ik_reference": r.ik.as_ref().map(|i| json!({
            "branch": i.branch.as_str(),
            "branch_label_changes": i.branch_changes.iter().map(|(t, b)| json!({"t": t, "branch": b.as_str()})).collect::<Vec<_>>(),
            "min_abs_det_j": {"value": i.min_abs_det.0 * k * k * k, "t": i.min_abs_det.1, "unit": format!("{u}^3")},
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
        "final_foot_error": r.samples.last().map(|x| x.foot_error * k),
    })
}

/// One sentence for the text summary.
pub fn summary_text(r: &DynamicsRun, u: &str, k: f64) -> String {
    let s = &r.summary;
    format!(
        " Multibody ({:?}, {:?}, reference {}): peak torque [{:.3}, {:.3}, {:.3}] N·m, RMS [{:.3}, {:.3}, {:.3}] N·m; foot tracking \
         error max {:.3} {u}, RMS {:.3} {u}; saturated {:.3} s.",
        r.setup.integrator,
        actuator_json(&r.setup.actuator)["name"].as_str().unwrap_or("?"),
        match &r.ik {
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
