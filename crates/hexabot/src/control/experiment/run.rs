//! The loop of a leg experiment: at each t_k = k·dt, k = 0..=N (N = round(duration/dt)),
//! the one composition of the public pieces: the leg's kinematics
//! ([`LegGeometry::kinematics_anchored`]: foot, J, det J from one evaluation of the
//! trigonometry, the same bits as [`LegGeometry::kinematics`]), the command's target
//! ([`Command::target`](crate::control::command::Command::target), four at a time by
//! [`Command::targets4`](crate::control::command::Command::targets4), the same bits), the
//! joint rates ([`joint_rates_with`]: controller, J⁻¹v with its singularity handling,
//! policy, rate limit); then the sample is recorded and summarised, and q advances by the
//! scenario's integrator ([`step_from`]: Euler reuses q̇_k, RK4 evaluates the same
//! composition at its three later stages, their kinematics by
//! [`LegGeometry::kinematics_near`]: the sines and cosines by angle addition from the
//! step's first evaluation, within
//! [`NEAR_TRIG_ABS_TOL`](crate::kinematics::geometry::NEAR_TRIG_ABS_TOL) of the full
//! trigonometry). The `stop` policy halts the leg (q̇ = 0) from the first near-singular
//! sample on.
//!
//! The whole loop is one function compiled for the code path in use
//! ([`dispatch`](crate::kernels::dispatch), chosen once per run), every piece inlined into
//! it; it does not allocate (samples go to a vector reserved up front, or to a caller's
//! closure with [`simulate_with`]).

use super::sample::Sample;
use super::scenario::{Scenario, ScenarioError};
use super::summary::{Accumulator, Moment, Summary};
use crate::control::command::{Command, Target};
use crate::control::resolved_rate::{joint_rates_with, Rates, SingularityPolicy, Solve};
use crate::integrate::{step_from, Integrator, RK4_NODES};
use crate::kernels::dispatch::dispatch;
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

/// The joint rates at `q` (rad) with kinematics `kin` toward `target` (the command's at
/// the evaluation's time): the one law of a step, each piece evaluated once.
#[inline(always)]
fn evaluate(g: &LegGeometry, sc: &Scenario, q: &Vector3<f64>, kin: Kinematics, target: &Target) -> Eval {
    let rates = joint_rates_with(g, q, &kin, target, &sc.control);
    Eval {
        kin,
        target: *target,
        rates,
    }
}

/// The command's targets at the times a run asks for, evaluated four at a time
/// ([`Command::targets4`](crate::control::command::Command::targets4): the same bits as
/// one [`Command::target`](crate::control::command::Command::target) each): RK4's stage
/// times of a step together, or Euler's next four steps.
struct StageTargets<'a> {
    command: &'a Command,
    start: &'a Vector3<f64>,
    /// The times of `targets`, s (NaN before the first: equal to nothing).
    times: [f64; 4],
    targets: [Target; 4],
}

impl<'a> StageTargets<'a> {
    #[inline(always)]
    fn new(command: &'a Command, start: &'a Vector3<f64>) -> Self {
        let zero = Target {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
        };
        StageTargets {
            command,
            start,
            times: [f64::NAN; 4],
            targets: [zero; 4],
        }
    }

    /// Evaluate the targets at `times` (s).
    #[inline(always)]
    fn fill(&mut self, times: [f64; 4]) {
        self.times = times;
        self.targets = self.command.targets4_inline(self.start, times);
    }

    /// The slot holding the target at `t` (s), if any.
    #[inline(always)]
    fn slot(&self, t: f64) -> Option<usize> {
        self.times.iter().position(|&s| s.to_bits() == t.to_bits())
    }

    /// The target at `t` (s): from the slots, else evaluated on its own.
    #[inline(always)]
    fn at(&self, t: f64) -> Target {
        match self.slot(t) {
            Some(i) => self.targets[i],
            None => self.command.target(self.start, t),
        }
    }

    /// Before the evaluations of step `k` at t = k·dt (s): RK4's stage times t, t + dt/2
    /// and t + dt, as [`step_from`] forms them; for Euler the times of steps k..k+3 when
    /// t is not among the slots.
    #[inline(always)]
    fn prepare(&mut self, integrator: Integrator, k: u64, t: f64, dt: f64) {
        match integrator {
            Integrator::Rk4 => {
                let (half, end) = (t + RK4_NODES[1] * dt, t + RK4_NODES[3] * dt);
                self.fill([t, half, end, end]);
            }
            Integrator::Euler => {
                if self.slot(t).is_none() {
                    self.fill([t, (k + 1) as f64 * dt, (k + 2) as f64 * dt, (k + 3) as f64 * dt]);
                }
            }
        }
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
///
/// The whole loop runs in one function compiled for the code path in use
/// ([`dispatch`](crate::kernels::dispatch)), one per integrator: the kinematics, the
/// command, the joint rates, the integrator and the summary are inlined into it, the path
/// chosen once per run.
pub fn simulate_with(
    g: &LegGeometry,
    sc: &Scenario,
    mut record: impl FnMut(&Sample),
    mut progress: impl FnMut(u64, u64),
) -> Result<Summary, ScenarioError> {
    sc.validate()?;
    match sc.integrator {
        Integrator::Euler => dispatch!(run(g, sc, Integrator::Euler, &mut record, &mut progress)),
        Integrator::Rk4 => dispatch!(run(g, sc, Integrator::Rk4, &mut record, &mut progress)),
    }
}

/// The loop of [`simulate_with`] on a validated scenario whose integrator is `integrator`
/// (a constant at each call: one loop per integrator).
#[inline(always)]
fn run(
    g: &LegGeometry,
    sc: &Scenario,
    integrator: Integrator,
    record: &mut impl FnMut(&Sample),
    progress: &mut impl FnMut(u64, u64),
) -> Result<Summary, ScenarioError> {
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
        targets.prepare(integrator, k, t, sc.dt);
        let (kin, anchor) = g.kinematics_anchored_inline(&q);
        let mut ev = evaluate(g, sc, &q, kin, &targets.at(t));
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
        q = step_from(
            integrator,
            t,
            &q,
            sc.dt,
            &ev.rates.qd,
            #[inline(always)]
            |t_stage, q| {
                let mut e = evaluate(g, sc, q, g.kinematics_near_inline(q, &anchor), &targets.at(t_stage));
                *stage_pinv += u64::from(e.rates.solve == Solve::PseudoInverse);
                if stopped {
                    halt(&mut e.rates);
                }
                e.rates.qd
            },
        );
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
/// step of [`simulate`] (the same composition of [`LegGeometry::kinematics_anchored`],
/// [`LegGeometry::kinematics_near`] at RK4's later stages,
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
    dispatch!(step_inline(g, sc, start, t, q))
}

/// [`step`] inside the caller's dispatch.
#[inline(always)]
fn step_inline(
    g: &LegGeometry,
    sc: &Scenario,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
) -> (Vector3<f64>, Rates) {
    if sc.integrator == Integrator::Euler {
        // one evaluation: no stage targets, no anchor
        let kin = g.kinematics_inline(q);
        let rates = evaluate(g, sc, q, kin, &sc.command.target(start, t)).rates;
        return (
            step_from(Integrator::Euler, t, q, sc.dt, &rates.qd, |_, _| rates.qd),
            rates,
        );
    }
    let mut targets = StageTargets::new(&sc.command, start);
    targets.prepare(Integrator::Rk4, 0, t, sc.dt);
    let (kin, anchor) = g.kinematics_anchored_inline(q);
    let rates = evaluate(g, sc, q, kin, &targets.at(t)).rates;
    let next = step_from(
        Integrator::Rk4,
        t,
        q,
        sc.dt,
        &rates.qd,
        #[inline(always)]
        |t_stage, q| {
            let kin = g.kinematics_near_inline(q, &anchor);
            evaluate(g, sc, q, kin, &targets.at(t_stage)).rates.qd
        },
    );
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
