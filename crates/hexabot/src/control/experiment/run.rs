//! The loop of a leg experiment: at each t_k = k·dt, k = 0..=N (N = round(duration/dt)),
//! the one composition of the public pieces: the leg's kinematics
//! ([`LegGeometry::kinematics`]: foot, J, det J from one evaluation of the trigonometry),
//! the command's target ([`Command::target`](crate::control::command::Command::target)),
//! the joint rates ([`joint_rates_with`]: controller, J⁻¹v with its singularity handling,
//! policy, rate limit); then the sample is recorded and summarised, and q advances by the
//! scenario's integrator ([`step_from`]: Euler reuses q̇_k, RK4 evaluates the same
//! composition at its three later stages). The `stop` policy halts the leg (q̇ = 0) from
//! the first near-singular sample on.
//!
//! The loop does not allocate (samples go to a vector reserved up front, or to a caller's
//! closure with [`simulate_with`]).

use super::sample::Sample;
use super::scenario::{Scenario, ScenarioError};
use super::summary::{Accumulator, Moment, Summary};
use crate::control::command::{Command, Target};
use crate::control::resolved_rate::{joint_rates_with, Rates, SingularityPolicy, Solve};
use crate::integrate::step_from;
use crate::kinematics::conditioning::leg_sigma_min;
use crate::kinematics::geometry::Kinematics;
use crate::LegGeometry;
use nalgebra::Vector3;

/// Samples and summary of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Recorded samples, every `decimation`-th step (and the last).
    pub samples: Vec<Sample>,
    /// Summary over every step.
    pub summary: Summary,
}

/// Everything evaluated at one (t, q).
#[derive(Debug, Clone, Copy)]
struct Eval {
    kin: Kinematics,
    target: Target,
    rates: Rates,
}

/// The kinematics at `q` (rad) and the joint rates toward `target` (the command's at the
/// evaluation's time): the one law of a step, each piece evaluated once.
#[inline(always)]
fn evaluate(g: &LegGeometry, sc: &Scenario, q: &Vector3<f64>, target: &Target) -> Eval {
    let kin = g.kinematics(q);
    let rates = joint_rates_with(g, q, &kin, target, &sc.control);
    Eval {
        kin,
        target: *target,
        rates,
    }
}

/// The command's target at the times a run asks for, each time evaluated once: RK4's
/// second and third stages share t + dt/2, and its fourth stage's t + dt is, but for
/// rounding, the next step's k·dt.
struct StageTargets<'a> {
    command: &'a Command,
    start: &'a Vector3<f64>,
    /// The last time asked for, s (NaN before the first: equal to nothing).
    t: f64,
    target: Target,
}

impl<'a> StageTargets<'a> {
    #[inline(always)]
    fn new(command: &'a Command, start: &'a Vector3<f64>) -> Self {
        StageTargets {
            command,
            start,
            t: f64::NAN,
            target: Target {
                position: Vector3::zeros(),
                velocity: Vector3::zeros(),
            },
        }
    }

    /// The target at `t` (s).
    #[inline(always)]
    fn at(&mut self, t: f64) -> &Target {
        if t != self.t {
            self.t = t;
            self.target = self.command.target(self.start, t);
        }
        &self.target
    }
}

/// Run a scenario on a leg of the report's structure and collect the samples.
///
/// ```
/// use hexabot::control::command::{Command, VelocityProfile};
/// use hexabot::integrate::Integrator;
/// use hexabot::control::resolved_rate::*;
/// use hexabot::control::experiment::{simulate, Mode, Scenario};
/// use nalgebra::Vector3;
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let sine = VelocityProfile::Sine { amplitude: 0.07, omega: std::f64::consts::FRAC_PI_2, phase: 0.0 };
/// let sc = Scenario {
///     mode: Mode::Kinematic,
///     q0: Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()),
///     duration: 4.0,
///     dt: 1e-3,
///     integrator: Integrator::Rk4,
///     command: Command::Velocity([sine, VelocityProfile::Zero, VelocityProfile::Zero]),
///     control: RateControl {
///         controller: Controller::OpenLoop,
///         policy: SingularityPolicy::None,
///         threshold: Threshold { det: 1e-4, sigma_min: None }, // 1e5 mm³
///         max_joint_rate: None,
///     },
///     decimation: 1,
///     departure_tolerance: 1e-3,
///     loci_tolerance: Default::default(),
/// };
/// let run = simulate(&g, &sc).unwrap();
/// assert_eq!(run.samples.len(), 4001);
/// assert!(run.summary.episodes.is_empty()); // amplitude 70: no singularity (seed, fig. 10)
/// ```
pub fn simulate(g: &LegGeometry, sc: &Scenario) -> Result<Run, ScenarioError> {
    sc.validate()?;
    let n = sc.steps();
    // reserve for a modest run only: a long one grows the vector as it goes, so a
    // scenario at the step cap never asks for its whole memory up front
    let mut samples = Vec::with_capacity(((n as usize) / sc.decimation.max(1) + 2).min(1 << 16));
    let summary = simulate_with(g, sc, |s| samples.push(*s), |_, _| {})?;
    Ok(Run { samples, summary })
}

/// [`simulate`] with the recorded samples handed to `record` instead of collected, and
/// `progress(step, steps)` called every 1024 steps (for a progress bar).
pub fn simulate_with(
    g: &LegGeometry,
    sc: &Scenario,
    mut record: impl FnMut(&Sample),
    mut progress: impl FnMut(u64, u64),
) -> Result<Summary, ScenarioError> {
    sc.validate()?;
    let n = sc.steps();
    let start = g.foot_position(&sc.q0);
    let mut acc = Accumulator::new(n, sc, &start);
    let mut q = sc.q0;
    let mut stopped = false;
    let mut until_record = 0usize; // steps until the next recorded sample (no division per step)
    let mut k = 0u64;
    let mut targets = StageTargets::new(&sc.command, &start);
    loop {
        let t = k as f64 * sc.dt;
        let mut ev = evaluate(g, sc, &q, targets.at(t));
        if sc.control.policy == SingularityPolicy::Stop && ev.rates.near && !stopped {
            stopped = true;
            acc.policy.stopped = Some(moment(t, &q, &ev));
        }
        if stopped {
            halt(&mut ev.rates);
        }
        let sample = sample_of(t, &q, &ev, stopped);
        if let Some(quantity) = sample.non_finite() {
            return Err(ScenarioError::Diverged { t, quantity });
        }
        acc.add(g, &sample);
        if until_record == 0 || k == n {
            record(&sample);
            acc.recorded += 1;
            until_record = sc.decimation;
        }
        until_record -= 1;
        if k == n {
            progress(n, n);
            return Ok(acc.finish(&sample));
        }
        if k & 1023 == 0 {
            progress(k, n);
        }
        // RK4's later stages: the same composition, their pseudo-inverse solves counted
        let stage_pinv = &mut acc.stage_pinv;
        q = step_from(sc.integrator, t, &q, sc.dt, &ev.rates.qd, |t_stage, q| {
            let mut e = evaluate(g, sc, q, targets.at(t_stage));
            *stage_pinv += u64::from(e.rates.solve == Solve::PseudoInverse);
            if stopped {
                halt(&mut e.rates);
            }
            e.rates.qd
        });
        k += 1;
    }
}

/// The `stop` policy's halt: no joint motion, no task velocity.
#[inline(always)]
fn halt(rates: &mut Rates) {
    rates.qd = Vector3::zeros();
    rates.task_velocity = Vector3::zeros();
}

/// One step of a scenario's resolved-rate ODE from `q` (rad) at `t` (s), for a foot that
/// started at `start` (m, frame 0; the command is relative to it): the joint rates at
/// (t, q) and q(t + dt) by the scenario's integrator, with exactly the arithmetic of a
/// step of [`simulate`] (the same composition of [`LegGeometry::kinematics`],
/// [`Command::target`](crate::control::command::Command::target), [`joint_rates_with`]
/// and [`step_from`]). The `stop` policy's halting is the simulation's (it holds state);
/// here `stop` resolves as `none` does. `sc` is not validated here
/// ([`Scenario::validate`]); finite inputs give finite output.
///
/// ```
/// use hexabot::control::command::{Command, VelocityProfile};
/// use hexabot::integrate::Integrator;
/// use hexabot::control::resolved_rate::*;
/// use hexabot::control::experiment::{step, Mode, Scenario};
/// use nalgebra::Vector3;
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let (amplitude, omega) = (0.07, std::f64::consts::FRAC_PI_2);
/// let sine = VelocityProfile::Sine { amplitude, omega, phase: 0.0 };
/// let sc = Scenario {
///     mode: Mode::Kinematic,
///     q0: Vector3::new(0.5, 0.35, -1.9),
///     duration: 0.002,
///     dt: 1e-3,
///     integrator: Integrator::Euler,
///     command: Command::Velocity([sine, VelocityProfile::Zero, VelocityProfile::Zero]),
///     control: RateControl {
///         controller: Controller::OpenLoop,
///         policy: SingularityPolicy::None,
///         threshold: Threshold { det: 1e-4, sigma_min: None },
///         max_joint_rate: None,
///     },
///     decimation: 1,
///     departure_tolerance: 1e-3,
///     loci_tolerance: Default::default(),
/// };
/// let start = g.foot_position(&sc.q0);
/// let (q1, rates) = step(&g, &sc, &start, 0.0, &sc.q0);
/// // By hand: v = (A sin ωt, 0, 0) at t = 0 is zero, so q does not move; at t = dt,
/// // J q̇ = v by Cramer's rule and one Euler step.
/// assert_eq!(q1, sc.q0);
/// assert_eq!(rates.qd, Vector3::zeros());
/// let t = sc.dt;
/// let (q2, rates) = step(&g, &sc, &start, t, &q1);
/// let j = g.position_jacobian(&q1);
/// let v = Vector3::new(amplitude * (omega * t).sin(), 0.0, 0.0);
/// let cramer = |i: usize| {
///     let mut ji = j;
///     ji.set_column(i, &v);
///     ji.determinant() / j.determinant()
/// };
/// let qd = Vector3::new(cramer(0), cramer(1), cramer(2));
/// const QD_RTOL: f64 = 1e-12; // Cramer's rule by determinants vs by cross products, κ(J) ≈ 10
/// assert!((rates.qd - qd).norm() <= QD_RTOL * qd.norm());
/// assert!((q2 - (q1 + qd * sc.dt)).norm() <= QD_RTOL * qd.norm() * sc.dt + 1e-15);
/// ```
#[inline]
pub fn step(g: &LegGeometry, sc: &Scenario, start: &Vector3<f64>, t: f64, q: &Vector3<f64>) -> (Vector3<f64>, Rates) {
    let rates = evaluate(g, sc, q, &sc.command.target(start, t)).rates;
    let mut stage_targets = StageTargets::new(&sc.command, start);
    let next = step_from(sc.integrator, t, q, sc.dt, &rates.qd, |t_stage, q| {
        evaluate(g, sc, q, stage_targets.at(t_stage)).rates.qd
    });
    (next, rates)
}

fn moment(t: f64, q: &Vector3<f64>, ev: &Eval) -> Moment {
    Moment {
        t,
        q: *q,
        foot: ev.kin.foot,
        commanded: ev.target.position,
        det: ev.rates.det,
    }
}

#[inline(always)]
fn sample_of(t: f64, q: &Vector3<f64>, ev: &Eval, stopped: bool) -> Sample {
    let r = &ev.rates;
    let j = &ev.kin.jacobian;
    Sample {
        t,
        q: *q,
        qd: r.qd,
        foot: ev.kin.foot,
        foot_velocity: j * r.qd,
        target: ev.target,
        det: r.det,
        sigma_min: r.sigma_min.unwrap_or_else(|| leg_sigma_min(j)),
        manipulability: r.det.abs(),
        near: r.near,
        solve: r.solve,
        policy_active: stopped || r.scale < 1.0 || (r.solve == Solve::Damped && r.near),
        scale: r.scale,
        damping: r.damping,
        stopped,
        rate_limited: r.rate_limited,
    }
}
