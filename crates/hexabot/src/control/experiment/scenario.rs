//! What a leg experiment runs: the [`Scenario`] (start, time grid, integrator, command,
//! controller and policy, what is recorded) and its validation, once, with the field and
//! the value of anything wrong ([`ScenarioError`]).

use crate::control::command::{Command, VelocityProfile};
use crate::control::resolved_rate::{Controller, RateControl, SingularityPolicy, Threshold};
use crate::integrate::Integrator;
use crate::kinematics::singularity::Tolerance;
use crate::math;
use crate::model::domain::{MAX_ANGLE, MAX_JOINT_INPUT, MAX_LENGTH};
use nalgebra::Vector3;
use thiserror::Error;

/// Largest number of steps a scenario may ask for (10⁸: 100 000 s at 1 ms).
pub const MAX_STEPS: u64 = 100_000_000;

/// Shortest time step, command duration, period or approach time a scenario may give, s
/// (rates formed from them stay far from overflow).
pub const MIN_TIME: f64 = 1e-9;

/// Which physics the simulation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    /// Kinematic resolved-rate control: the joints follow q̇ exactly.
    #[default]
    Kinematic,
}

impl Mode {
    /// Stable identifier: `kinematic`.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Kinematic => "kinematic",
        }
    }
}

/// A simulation to run, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scenario {
    /// Physics.
    pub mode: Mode,
    /// Start configuration, rad.
    pub q0: Vector3<f64>,
    /// Duration, s (≥ 0).
    pub duration: f64,
    /// Time step, s (> 0).
    pub dt: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// What the foot is told to do.
    pub command: Command,
    /// Controller, singularity policy, threshold, joint-rate limit.
    pub control: RateControl,
    /// Record every `decimation`-th step (≥ 1); the summary uses every step.
    pub decimation: usize,
    /// The foot has departed from the command once |x − x_d| exceeds this, m (> 0).
    pub departure_tolerance: f64,
    /// What counts as near each named locus, for the episodes' `loci`.
    pub loci_tolerance: Tolerance,
}

/// Why a scenario cannot run: the field and the value, SI units.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioError {
    /// A number is NaN or infinite.
    #[error("{field} = {value} is not a finite number")]
    NonFinite {
        /// Field name.
        field: &'static str,
        /// Value found.
        value: f64,
    },
    /// A number is outside its allowed range.
    #[error("{field} = {value} {unit} must be {requirement}")]
    OutOfRange {
        /// Field name.
        field: &'static str,
        /// Value found.
        value: f64,
        /// Its SI unit.
        unit: &'static str,
        /// What it must be, e.g. `> 0`.
        requirement: &'static str,
    },
    /// The run left the finite numbers (a scenario inside the domain never does; the
    /// check is made every step).
    #[error("the simulation diverged at t = {t} s: {quantity} is no longer a finite number")]
    Diverged {
        /// Time of the first non-finite sample, s.
        t: f64,
        /// Which quantity.
        quantity: &'static str,
    },
    /// Too many steps.
    #[error("duration / dt = {steps} steps is more than {max}")]
    TooManySteps {
        /// Steps asked for.
        steps: f64,
        /// The limit, [`MAX_STEPS`].
        max: u64,
    },
}

impl Scenario {
    /// The seed report's experiment (section 5) on the default leg, in SI: from
    /// q0 = (30°, 20°, −110°), v_x = `amplitude` (m/s) · sin(ωt) with ω = π/2 rad/s,
    /// v_y = v_z = 0, for 4 s at dt = 1 ms, open-loop resolved rate, policy `none`,
    /// threshold |det J| < 1e-4 m³ (1e5 mm³), departure tolerance 1 mm. The embedded
    /// scenarios `seed-a70` and `seed-a150` are this with 0.07 and 0.15 m/s and Euler.
    ///
    /// ```
    /// use hexabot::integrate::Integrator;
    /// use hexabot::control::experiment::{simulate, Scenario};
    /// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
    /// let run = simulate(&g, &Scenario::seed(0.07, Integrator::Rk4)).unwrap();
    /// assert_eq!(run.samples.len(), 4001);
    /// assert!(run.summary.episodes.is_empty()); // A = 70 mm/s never comes near a singularity
    /// ```
    pub fn seed(amplitude: f64, integrator: Integrator) -> Scenario {
        let sine = VelocityProfile::Sine {
            amplitude,
            omega: core::f64::consts::FRAC_PI_2,
            phase: 0.0,
        };
        Scenario {
            mode: Mode::Kinematic,
            q0: Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()),
            duration: 4.0,
            dt: 1e-3,
            integrator,
            command: Command::Velocity([sine, VelocityProfile::Zero, VelocityProfile::Zero]),
            control: RateControl {
                controller: Controller::OpenLoop,
                policy: SingularityPolicy::None,
                threshold: Threshold {
                    det: 1e-4,
                    sigma_min: None,
                },
                max_joint_rate: None,
            },
            decimation: 1,
            departure_tolerance: 1e-3,
            loci_tolerance: Default::default(),
        }
    }

    /// Number of steps N = round(duration / dt).
    pub fn steps(&self) -> u64 {
        math::round(self.duration / self.dt) as u64
    }

    /// Check every number once; [`simulate`](super::simulate) calls it.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        use crate::control::command::{Command as C, VelocityProfile as V};
        use crate::control::resolved_rate::Controller as K;
        let finite = |field: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ScenarioError::NonFinite { field, value })
            }
        };
        let range = |field, value: f64, unit, requirement, ok: bool| {
            finite(field, value)?;
            if ok {
                Ok(())
            } else {
                Err(ScenarioError::OutOfRange {
                    field,
                    value,
                    unit,
                    requirement,
                })
            }
        };
        for (field, v) in [
            ("start.q[1]", self.q0.x),
            ("start.q[2]", self.q0.y),
            ("start.q[3]", self.q0.z),
        ] {
            finite(field, v)?;
        }
        range("dt", self.dt, "s", "> 0", self.dt > 0.0)?;
        // The domain of the parameters whose products the run forms (a rate times a time,
        // a gain times an error, a damping squared): far beyond any leg, far from overflow.
        let (max_len, max_rate) = (MAX_LENGTH, MAX_JOINT_INPUT);
        let bounded =
            |field, value: f64, unit, max: f64| range(field, value, unit, "within the domain ±1e6", value.abs() <= max);
        let at_least = |field, value: f64, unit, min: f64| range(field, value, unit, ">= 1e-9", value >= min);
        at_least("dt", self.dt, "s", MIN_TIME)?;
        range("duration", self.duration, "s", ">= 0", self.duration >= 0.0)?;
        let steps = self.duration / self.dt;
        if steps > MAX_STEPS as f64 {
            return Err(ScenarioError::TooManySteps { steps, max: MAX_STEPS });
        }
        range(
            "decimation",
            self.decimation as f64,
            "steps",
            ">= 1",
            self.decimation >= 1,
        )?;
        range(
            "departure_tolerance",
            self.departure_tolerance,
            "m",
            "> 0",
            self.departure_tolerance > 0.0,
        )?;
        match self.command {
            C::Velocity(axes) => {
                for (name, p) in ["command.x", "command.y", "command.z"].into_iter().zip(axes) {
                    match p {
                        V::Zero => {}
                        V::Constant { velocity } => bounded(name, velocity, "m/s", max_len)?,
                        V::Sine {
                            amplitude,
                            omega,
                            phase,
                        } => {
                            bounded(name, amplitude, "m/s", max_len)?;
                            bounded(name, omega, "rad/s", max_rate)?;
                            bounded(name, phase, "rad", MAX_ANGLE)?;
                        }
                    }
                }
            }
            C::Line { to, duration, .. } => {
                for v in to.iter() {
                    bounded("command.to", *v, "m", max_len)?;
                }
                range("command.duration", duration, "s", "> 0", duration > 0.0)?;
                at_least("command.duration", duration, "s", MIN_TIME)?;
            }
            C::Ellipse {
                centre, radii, period, ..
            } => {
                for v in centre.iter() {
                    bounded("command.centre", *v, "m", max_len)?;
                }
                for r in radii {
                    range("command.radii", r, "m", "> 0", r > 0.0)?;
                    bounded("command.radii", r, "m", max_len)?;
                }
                range("command.period", period, "s", "> 0", period > 0.0)?;
                at_least("command.period", period, "s", MIN_TIME)?;
            }
        }
        match self.control.controller {
            K::OpenLoop => {}
            K::ClosedLoop { gain } => {
                range("controller.gain", gain, "1/s", ">= 0", gain >= 0.0)?;
                bounded("controller.gain", gain, "1/s", max_rate)?;
            }
            K::DampedLeastSquares { damping, gain } => {
                range("controller.gain", gain, "1/s", ">= 0", gain >= 0.0)?;
                bounded("controller.gain", gain, "1/s", max_rate)?;
                range("controller.damping", damping, "m/rad", ">= 0", damping >= 0.0)?;
                bounded("controller.damping", damping, "m/rad", max_len)?;
            }
        }
        if let Some(limit) = self.control.max_joint_rate {
            range("controller.max_joint_rate", limit, "rad/s", "> 0", limit > 0.0)?;
            bounded("controller.max_joint_rate", limit, "rad/s", max_rate)?;
        }
        let th = self.control.threshold;
        range("singularity.det_threshold", th.det, "m^3", ">= 0", th.det >= 0.0)?;
        if let Some(s) = th.sigma_min {
            range("singularity.sigma_min_threshold", s, "m/rad", ">= 0", s >= 0.0)?;
        }
        match self.control.policy {
            SingularityPolicy::Damp { max_damping } => range(
                "singularity.max_damping",
                max_damping,
                "m/rad",
                "> 0",
                max_damping > 0.0,
            )
            .and_then(|()| bounded("singularity.max_damping", max_damping, "m/rad", max_len))?,
            SingularityPolicy::Scale { approach_time } => range(
                "singularity.approach_time",
                approach_time,
                "s",
                "> 0",
                approach_time > 0.0,
            )
            .and_then(|()| at_least("singularity.approach_time", approach_time, "s", MIN_TIME))?,
            SingularityPolicy::None | SingularityPolicy::Stop => {}
        }
        let tol = self.loci_tolerance;
        range(
            "knee_angle tolerance",
            tol.knee_angle,
            "rad",
            ">= 0",
            tol.knee_angle >= 0.0,
        )?;
        range(
            "coxa_distance tolerance",
            tol.coxa_distance,
            "m",
            ">= 0",
            tol.coxa_distance >= 0.0,
        )?;
        Ok(())
    }
}
