//! Servo tracking: the multibody leg, driven by its actuators, tracking a joint reference
//! taken from a leg experiment, the dynamic half of the seed's simulation.
//!
//! The joint reference, at every step of the kinematic run (spacing `scenario.dt`):
//!
//! * [`Reference::ResolvedRate`]: the kinematic run itself, q_ref and q̇_ref from the
//!   run, q̈_ref by central differences of q̇_ref (one-sided at the ends),
//!   [`resolved_rate_targets`];
//! * [`Reference::Ik`]: the analytic IK of the commanded foot path x_d(t)
//!   ([`ik_reference`]): q_ref = IK(x_d) on the branch continuous with the start,
//!   q̇_ref = J⁻¹ẋ_d, q̈_ref = J⁻¹(ẍ_d − J̇q̇_ref); it needs a foot path
//!   ([`Command::Line`] or [`Command::Ellipse`]), and a path that leaves the reach or
//!   comes within the scenario's |det J| threshold is refused with the time and the point.
//!
//! The leg, with its inertias and the model's gravity, starts at (q0, q̇_ref(0)) and is
//! driven by the actuator ([`crate::dynamics::servo_sim`]).

use crate::control::command::Command;
use crate::control::experiment::{Sample, Scenario};
use crate::dynamics::servo_sim::SimError;
use crate::dynamics::{simulate, Actuator, Integrator, JointTarget, Multibody, SimSample, SimSettings, SimSummary};
use crate::ik::reference::{ik_reference, IkReferenceError, IkReferenceSettings};
use crate::ik::Branch;
use crate::model::{LegModel, ModelError};
use alloc::vec::Vec;
use nalgebra::Vector3;
use thiserror::Error;

/// What joint reference the actuators track.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Reference {
    /// The kinematic (resolved-rate) run's q(t), q̇(t); q̈ by central differences.
    #[default]
    ResolvedRate,
    /// The analytic IK of the commanded foot path.
    Ik,
}

impl Reference {
    /// As in files and reports: `resolved_rate` or `ik`.
    pub fn as_str(self) -> &'static str {
        match self {
            Reference::ResolvedRate => "resolved_rate",
            Reference::Ik => "ik",
        }
    }

    /// Can this reference be built for `command`? [`Reference::Ik`] needs a foot path.
    ///
    /// ```
    /// use hexabot::control::command::{Command, VelocityProfile};
    /// use hexabot::control::servo_tracking::Reference;
    /// let v = Command::Velocity([VelocityProfile::Zero; 3]);
    /// assert!(Reference::Ik.check(&v).is_err());
    /// assert!(Reference::ResolvedRate.check(&v).is_ok());
    /// ```
    pub fn check(self, command: &Command) -> Result<(), TrackingError> {
        match (self, command) {
            (Reference::Ik, Command::Velocity(_)) => Err(TrackingError::NotAFootPath {
                command: command.kind(),
            }),
            _ => Ok(()),
        }
    }
}

/// How the multibody leg tracks the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingSettings {
    /// Integrator of the equations of motion.
    pub integrator: Integrator,
    /// Actuator on every joint.
    pub actuator: Actuator,
    /// The joint reference tracked.
    pub reference: Reference,
}

/// What the IK reference reports (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct IkReferenceReport {
    /// Branch of the first sample.
    pub branch: Branch,
    /// (t in s, label) where the knee label swapped (no singularity; [`ik_reference`]).
    pub branch_changes: Vec<(f64, Branch)>,
    /// Smallest |det J| along the reference, m³.
    pub min_abs_det: f64,
    /// When it occurs, s.
    pub min_abs_det_t: f64,
    /// |q_ref(0) − q0|, rad.
    pub start_offset: f64,
}

/// A finished servo-tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoTracking {
    /// One sample per kinematic step.
    pub samples: Vec<SimSample<3>>,
    /// Totals.
    pub summary: SimSummary<3>,
    /// What the IK reference reports, for [`Reference::Ik`].
    pub ik: Option<IkReferenceReport>,
}

/// Why a servo-tracking run cannot be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrackingError {
    /// The leg has no multibody model (inertias).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// [`Reference::Ik`] with a command that gives only velocities.
    #[error("the IK reference needs a foot path to invert (command \"line\" or \"ellipse\"); command \"{command}\" gives only velocities")]
    NotAFootPath {
        /// The command's kind.
        command: &'static str,
    },
    /// The IK of the foot path fails.
    #[error(transparent)]
    Reference(#[from] IkReferenceError),
    /// The simulation refuses its inputs or diverges.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// The kinematic run as a joint reference: q, q̇ per step; q̈ by central differences of
/// q̇ (one-sided at the ends), `dt` the run's step, s.
///
/// ```
/// use hexabot::control::experiment::{simulate, Scenario};
/// use hexabot::control::servo_tracking::resolved_rate_targets;
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let s = Scenario::seed(0.07, hexabot::integrate::Integrator::Rk4);
/// let run = simulate(&g, &s).unwrap();
/// let targets = resolved_rate_targets(&run.samples, s.dt);
/// assert_eq!(targets.len(), run.samples.len());
/// ```
pub fn resolved_rate_targets(run: &[Sample], dt: f64) -> Vec<JointTarget<3>> {
    let n = run.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            let span = (b - a) as f64 * dt;
            let qdd = if span > 0.0 {
                (run[b].qd - run[a].qd) / span
            } else {
                Vector3::zeros()
            };
            JointTarget {
                q: run[k].q,
                qd: run[k].qd,
                qdd,
            }
        })
        .collect()
}

/// Track the reference `settings` names with the multibody leg: the kinematic run
/// `kinematic_run` of `scenario` (every step: run it with decimation 1), or the IK of the scenario's foot path
/// sampled at the same instants.
///
/// ```
/// use hexabot::control::experiment::{simulate, Scenario};
/// use hexabot::control::servo_tracking::{track, Reference, TrackingSettings};
/// use hexabot::dynamics::{Actuator, Integrator};
/// let leg = hexabot::LegModel::seed_default();
/// let mut s = Scenario::seed(0.07, hexabot::integrate::Integrator::Rk4);
/// s.duration = 0.2;
/// let run = simulate(leg.geometry().unwrap(), &s).unwrap(); // decimation 1: every step
/// let settings = TrackingSettings {
///     integrator: Integrator::Rk4,
///     actuator: Actuator::ComputedTorque { kp: 400.0, kd: 40.0, torque_limit: f64::INFINITY },
///     reference: Reference::ResolvedRate,
/// };
/// let r = track(&leg, &s, &run.samples, &settings).unwrap();
/// assert_eq!(r.samples.len(), run.samples.len());
/// assert!(r.summary.max_foot_error < 1e-3); // m
/// ```
pub fn track(
    model: &LegModel,
    scenario: &Scenario,
    kinematic_run: &[Sample],
    settings: &TrackingSettings,
) -> Result<ServoTracking, TrackingError> {
    settings.reference.check(&scenario.command)?;
    let mb = Multibody::<3>::new(model)?;
    let dt = scenario.dt;
    let (targets, ik) = match settings.reference {
        Reference::ResolvedRate => (resolved_rate_targets(kinematic_run, dt), None),
        Reference::Ik => {
            let ik_settings = IkReferenceSettings {
                dt,
                samples: kinematic_run.len(),
                det_threshold: scenario.control.threshold.det,
            };
            let r = ik_reference(model, &scenario.command, &scenario.q0, &ik_settings)?;
            let report = IkReferenceReport {
                branch: r.branch,
                branch_changes: r.branch_changes,
                min_abs_det: r.min_abs_det,
                min_abs_det_t: r.min_abs_det_t,
                start_offset: r.start_offset,
            };
            (r.targets, Some(report))
        }
    };
    let sim = SimSettings {
        dt,
        integrator: settings.integrator,
        actuator: settings.actuator,
    };
    let qd0 = targets.first().map_or_else(Vector3::zeros, |t| t.qd);
    let (samples, summary) = simulate(model, &mb, &sim, &targets, &scenario.q0, &qd0)?;
    Ok(ServoTracking { samples, summary, ik })
}
