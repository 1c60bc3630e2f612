//! The multibody simulation: integrate the dynamics with an actuator tracking a joint
//! reference sampled every step.
//!
//! State (q, q̇); each step of length dt evaluates the actuator on the current state and
//! the reference, then forward dynamics ([`aba()`](super::aba())):
//!
//! - [`Integrator::SemiImplicitEuler`]: q̇⁺ = q̇ + dt·q̈(q, q̇), q⁺ = q + dt·q̇⁺ (one ABA).
//! - [`Integrator::Rk4`]: classic fourth order on (q, q̇), the actuator re-evaluated at
//!   each stage with the reference interpolated linearly between samples (four ABAs).
//!
//! Both are [`crate::integrate`]'s (its RK4 stage by stage, `rk4_stage` and `rk4_update`,
//! so the forward dynamics run inside this step); this file supplies q̈ (actuator, then
//! forward dynamics).
//!
//! Each sample records torques, saturation, joint and foot tracking errors (the foot's
//! distance from the reference configuration's foot, both by forward kinematics) and the
//! energies; the summary gives peak and RMS torque per joint, the largest and RMS foot
//! error and the time spent saturated.

use super::aba::aba_kernel;
use super::actuator::{Actuator, ActuatorError, JointTarget};
use super::energy::energies;
use super::multibody::{first3, JointVector, Multibody};
use crate::integrate::{rk4_stage, rk4_update, semi_implicit_euler, Phase};
use crate::kinematics::fk;
use crate::math;
use crate::model::LegModel;
use alloc::vec::Vec;
use nalgebra::Vector3;
use thiserror::Error;

/// Time integration scheme: the second-order integrators of [`crate::integrate`].
pub use crate::integrate::SecondOrderIntegrator as Integrator;

/// Step length, integrator and actuator of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Step, s (the reference's sample spacing).
    pub dt: f64,
    /// Integration scheme.
    pub integrator: Integrator,
    /// How the joints are driven.
    pub actuator: Actuator,
}

/// One recorded instant (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSample<const N: usize> {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad or m.
    pub q: JointVector<N>,
    /// Joint speeds, rad/s or m/s.
    pub qd: JointVector<N>,
    /// Reference positions, rad or m.
    pub q_ref: JointVector<N>,
    /// Applied torques, N·m or N.
    pub torque: JointVector<N>,
    /// Which joints are at their torque limit.
    pub saturated: [bool; N],
    /// q_ref − q, rad or m.
    pub joint_error: JointVector<N>,
    /// Foot position in frame 0, m.
    pub foot: Vector3<f64>,
    /// The reference configuration's foot in frame 0, m.
    pub foot_ref: Vector3<f64>,
    /// |foot − foot_ref|, m.
    pub foot_error: f64,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy, J.
    pub potential: f64,
}

/// Totals of a run (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSummary<const N: usize> {
    /// max |τ_j| over the run, N·m.
    pub peak_torque: [f64; N],
    /// sqrt(mean τ_j²), N·m.
    pub rms_torque: [f64; N],
    /// max |q_ref − q| per joint, rad or m.
    pub max_joint_error: [f64; N],
    /// Largest foot tracking error, m.
    pub max_foot_error: f64,
    /// RMS foot tracking error, m.
    pub rms_foot_error: f64,
    /// Time with at least one joint saturated, s (samples × dt).
    pub time_saturated: f64,
    /// Time each joint was saturated, s.
    pub time_saturated_per_joint: [f64; N],
    /// Largest |E(t) − E(0)| of kinetic + potential energy, J.
    pub max_energy_change: f64,
}

/// Why a run could not be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// Bad actuator parameters.
    #[error(transparent)]
    Actuator(#[from] ActuatorError),
    /// dt not positive and finite.
    #[error("time step dt = {dt} s must be a finite number > 0")]
    Step {
        /// The step found, s.
        dt: f64,
    },
    /// Fewer than two reference samples, or a non-finite one.
    #[error("the reference needs at least 2 finite samples (got {samples}; first bad sample {bad:?})")]
    Reference {
        /// Number of samples given.
        samples: usize,
        /// Index of the first non-finite sample.
        bad: Option<usize>,
    },
    /// The initial state is not finite.
    #[error("the initial state is not finite")]
    InitialState,
    /// The state stopped being finite (the step is too long for the gains).
    #[error("the simulation diverged at t = {t} s (non-finite state); try a smaller dt or softer gains")]
    Diverged {
        /// Time of the last finite sample, s.
        t: f64,
    },
}

fn finite<const N: usize>(v: &JointVector<N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn lerp<const N: usize>(a: &JointTarget<N>, b: &JointTarget<N>, s: f64) -> JointTarget<N> {
    JointTarget {
        q: a.q + (b.q - a.q) * s,
        qd: a.qd + (b.qd - a.qd) * s,
        qdd: a.qdd + (b.qdd - a.qdd) * s,
    }
}

/// One step of length `dt` from (q, q̇) with the reference `r0` at the step's start and
/// `r1` at its end. Returns the new state.
///
/// ```
/// use hexabot::dynamics::{servo_sim::step, Actuator, Integrator, JointTarget, Multibody};
/// use nalgebra::Vector3;
/// let mb = Multibody::<3>::new(&hexabot::LegModel::seed_default()).unwrap();
/// let q = Vector3::new(0.5, 0.35, -1.9);
/// let hold = JointTarget { q, qd: Vector3::zeros(), qdd: Vector3::zeros() };
/// let servo = Actuator::PositionServo { stiffness: 8.0, damping: 0.15, torque_limit: 1.5 };
/// let (q1, _qd1) = step(&mb, Integrator::Rk4, &servo, 1e-3, &q, &Vector3::zeros(), &hold, &hold);
/// assert!((q1 - q).norm() < 1e-3); // the servo holds the leg (it sags a little)
/// ```
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn step<const N: usize>(
    mb: &Multibody<N>,
    integrator: Integrator,
    actuator: &Actuator,
    dt: f64,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    r0: &JointTarget<N>,
    r1: &JointTarget<N>,
) -> (JointVector<N>, JointVector<N>) {
    let tau0 = actuator.torque(mb, q, qd, r0).torque;
    step_from(mb, integrator, actuator, dt, q, qd, &tau0, r0, r1)
}

/// [`step`] given the actuator's torque `tau0` at the step's start (N·m), which
/// [`simulate`] has already computed for its sample. For a leg with closed forms the whole
/// step (its forward dynamics evaluations, actuator laws and stage arithmetic) runs in one
/// dispatched call, instead of one per evaluation.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step_from<const N: usize>(
    mb: &Multibody<N>,
    integrator: Integrator,
    actuator: &Actuator,
    dt: f64,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    tau0: &JointVector<N>,
    r0: &JointTarget<N>,
    r1: &JointTarget<N>,
) -> (JointVector<N>, JointVector<N>) {
    if mb.closed_form().is_some() {
        return crate::kernels::dispatch::dispatch_serial!(step_with(
            mb, integrator, actuator, dt, q, qd, tau0, r0, r1
        ));
    }
    step_with(mb, integrator, actuator, dt, q, qd, tau0, r0, r1)
}

/// The step's body, with the forward dynamics kernel inlined.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step_with<const N: usize>(
    mb: &Multibody<N>,
    integrator: Integrator,
    actuator: &Actuator,
    dt: f64,
    q: &JointVector<N>,
    qd: &JointVector<N>,
    tau0: &JointVector<N>,
    r0: &JointTarget<N>,
    r1: &JointTarget<N>,
) -> (JointVector<N>, JointVector<N>) {
    let fd = |q: &JointVector<N>, qd: &JointVector<N>, tau: &JointVector<N>| aba_kernel(mb, q, qd, tau);
    let y = Phase { q: *q, qd: *qd };
    let y1 = match integrator {
        Integrator::SemiImplicitEuler => semi_implicit_euler(&y, dt, &fd(q, qd, tau0)),
        Integrator::Rk4 => {
            // the stages in this function (not through a closure), so that the forward
            // dynamics stay in the instruction set this function is compiled for; the
            // reference halfway at the middle stages, r1 at the last
            let halfway = lerp(r0, r1, 0.5);
            let slope = |s: &Phase<N>, r: &JointTarget<N>| {
                let tau = actuator.torque(mb, &s.q, &s.qd, r).torque;
                Phase {
                    q: s.qd,
                    qd: fd(&s.q, &s.qd, &tau),
                }
            };
            let k1 = Phase {
                q: *qd,
                qd: fd(q, qd, tau0),
            };
            let k2 = slope(&rk4_stage(&y, dt, 1, &k1), &halfway);
            let k3 = slope(&rk4_stage(&y, dt, 2, &k2), &halfway);
            let k4 = slope(&rk4_stage(&y, dt, 3, &k3), r1);
            rk4_update(&y, dt, &k1, &k2, &k3, &k4)
        }
    };
    (y1.q, y1.qd)
}

/// Run from (`q0`, `qd0`) at t = 0 along `reference` (sample k at t = k·dt), one step per
/// reference interval; returns every sample (reference.len() of them) and the summary.
///
/// ```
/// use hexabot::dynamics::{simulate, Actuator, Integrator, JointTarget, Multibody, SimSettings};
/// use nalgebra::Vector3;
/// let leg = hexabot::LegModel::seed_default();
/// let mb = Multibody::<3>::new(&leg).unwrap();
/// let q0 = Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians());
/// let hold = JointTarget { q: q0, qd: Vector3::zeros(), qdd: Vector3::zeros() };
/// let settings = SimSettings {
///     dt: 1e-3,
///     integrator: Integrator::Rk4,
///     actuator: Actuator::PositionServo { stiffness: 8.0, damping: 0.15, torque_limit: 1.5 },
/// };
/// let (samples, summary) = simulate(&leg, &mb, &settings, &vec![hold; 501], &q0, &Vector3::zeros()).unwrap();
/// assert_eq!(samples.len(), 501);
/// assert!(summary.max_foot_error < 0.005); // m: the servo sags under gravity, a few mm at most
/// ```
pub fn simulate<const N: usize>(
    model: &LegModel,
    mb: &Multibody<N>,
    settings: &SimSettings,
    reference: &[JointTarget<N>],
    q0: &JointVector<N>,
    qd0: &JointVector<N>,
) -> Result<(Vec<SimSample<N>>, SimSummary<N>), SimError> {
    settings.actuator.validate()?;
    let dt = settings.dt;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::Step { dt });
    }
    let bad = reference
        .iter()
        .position(|r| !(finite(&r.q) && finite(&r.qd) && finite(&r.qdd)));
    if reference.len() < 2 || bad.is_some() {
        return Err(SimError::Reference {
            samples: reference.len(),
            bad,
        });
    }
    if !(finite(q0) && finite(qd0)) {
        return Err(SimError::InitialState);
    }
    // the closed-form foot of the report's structure when there is one (no slice checks)
    let geometry = if N == 3 { model.geometry() } else { None };
    let foot_of = |q: &JointVector<N>| match geometry {
        Some(g) => Ok(g.foot_position(&first3(q))),
        None => fk::foot_position(model, q.as_slice()),
    };
    let mut samples = Vec::with_capacity(reference.len().min(1 << 16));
    let (mut q, mut qd) = (*q0, *qd0);
    let mut sum_tau2 = [0.0; N];
    let mut sum_foot2 = 0.0;
    let mut summary = SimSummary {
        peak_torque: [0.0; N],
        rms_torque: [0.0; N],
        max_joint_error: [0.0; N],
        max_foot_error: 0.0,
        rms_foot_error: 0.0,
        time_saturated: 0.0,
        time_saturated_per_joint: [0.0; N],
        max_energy_change: 0.0,
    };
    let mut e0 = None;
    for (k, r) in reference.iter().enumerate() {
        let t = k as f64 * dt;
        let out = settings.actuator.torque(mb, &q, &qd, r);
        let (Ok(foot), Ok(foot_ref)) = (foot_of(&q), foot_of(&r.q)) else {
            return Err(SimError::Diverged { t });
        };
        let (kinetic, potential) = energies(mb, &q, &qd);
        let energy = kinetic + potential;
        let e_start = *e0.get_or_insert(energy);
        let sample = SimSample {
            t,
            q,
            qd,
            q_ref: r.q,
            torque: out.torque,
            saturated: out.saturated,
            joint_error: r.q - q,
            foot,
            foot_ref,
            foot_error: (foot - foot_ref).norm(),
            kinetic,
            potential,
        };
        // totals (joint j across several per-joint arrays)
        #[allow(clippy::needless_range_loop)]
        for j in 0..N {
            let tau = out.torque[j].abs();
            summary.peak_torque[j] = summary.peak_torque[j].max(tau);
            sum_tau2[j] += tau * tau;
            summary.max_joint_error[j] = summary.max_joint_error[j].max(sample.joint_error[j].abs());
            if out.saturated[j] {
                summary.time_saturated_per_joint[j] += dt;
            }
        }
        if out.saturated.iter().any(|&s| s) {
            summary.time_saturated += dt;
        }
        summary.max_foot_error = summary.max_foot_error.max(sample.foot_error);
        sum_foot2 += sample.foot_error * sample.foot_error;
        summary.max_energy_change = summary.max_energy_change.max((energy - e_start).abs());
        samples.push(sample);
        // advance to the next sample
        if let Some(r1) = reference.get(k + 1) {
            let (q1, qd1) = step_from(
                mb,
                settings.integrator,
                &settings.actuator,
                dt,
                &q,
                &qd,
                &out.torque,
                r,
                r1,
            );
            if !(finite(&q1) && finite(&qd1)) {
                return Err(SimError::Diverged { t });
            }
            (q, qd) = (q1, qd1);
        }
    }
    let n = samples.len() as f64;
    for (rms, sum) in summary.rms_torque.iter_mut().zip(sum_tau2) {
        *rms = math::sqrt(sum / n);
    }
    summary.rms_foot_error = math::sqrt(sum_foot2 / n);
    Ok((samples, summary))
}
