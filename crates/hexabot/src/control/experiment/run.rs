//! The loop of a leg experiment: at each t_k = k·dt, k = 0..=N (N = round(duration/dt)),
//! the one composition of the public pieces: the leg's kinematics
//! ([`LegGeometry::kinematics_anchored`]: foot, J, det J from one evaluation of the
//! trigonometry, the same bits as [`LegGeometry::kinematics`]), the command's target
//! ([`Command::target`](crate::control::command::Command::target), four at a time by
//! [`Command::targets4`](crate::control::command::Command::targets4), the same bits), the
//! joint rates ([`joint_rates_with`](crate::control::resolved_rate::joint_rates_with): controller, J⁻¹v with its singularity handling,
//! policy, rate limit); then the sample is recorded and summarised, and q advances by the
//! scenario's integrator ([`step_from`]: Euler reuses q̇_k, RK4 evaluates the same
//! composition at its three later stages, their kinematics by
//! [`LegGeometry::kinematics_near_by`]: the sines and cosines by angle addition from the
//! step's first evaluation with the stage's increment c_i·dt·k_{i−1}, within
//! [`NEAR_TRIG_ABS_TOL`](crate::kinematics::geometry::NEAR_TRIG_ABS_TOL) of the full
//! trigonometry). The `stop` policy halts the leg (q̇ = 0) from the first near-singular
//! sample on.
//!
//! The whole loop is one function compiled for the code path in use
//! ([`dispatch`](crate::kernels::dispatch), chosen once per run; a serial loop, so at most
//! the 256-bit path, which ran it faster than the 512-bit one), every piece inlined into
//! it, one per integrator and per kind of rate control (the seed's plain open loop, whose
//! choices the compiler then folds, or any other); it does not allocate (samples go to a
//! vector reserved up front, or to a caller's closure with [`simulate_with`]).

use super::sample::Sample;
use super::scenario::{Scenario, ScenarioError};
use super::summary::{Accumulator, Moment, Summary};
use crate::control::command::{Command, Target};
use crate::control::resolved_rate::{
    joint_rates_with_floor, pivot_floor, Controller, RateControl, Rates, SingularityPolicy, Solve, Threshold,
};
use crate::integrate::{rk4_increment, rk4_update, step_from, Integrator, RK4_NODES};
use crate::kernels::dispatch::dispatch_serial;
use crate::kinematics::conditioning::leg_sigma_min;
use crate::kinematics::geometry::Kinematics;
use crate::LegGeometry;
use alloc::vec::Vec;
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

/// The joint rates under `control` at `q` (rad) with kinematics `kin` toward `target` (the command's at
/// the evaluation's time), the leg's pivot floor `floor` worked out once
/// ([`joint_rates_with`](crate::control::resolved_rate::joint_rates_with)): the one law of a step, each piece evaluated once.
#[inline(always)]
fn evaluate(
    g: &LegGeometry,
    control: &RateControl,
    q: &Vector3<f64>,
    kin: Kinematics,
    target: &Target,
    floor: f64,
) -> Eval {
    let rates = joint_rates_with_floor(g, q, &kin, target, control, floor);
    Eval {
        kin,
        target: *target,
        rates,
    }
}

/// The command's targets at the times a run asks for, evaluated four at a time
/// ([`Command::targets4`](crate::control::command::Command::targets4): the same bits as
/// one [`Command::target`](crate::control::command::Command::target) each), held by
/// index so that no evaluation looks its time up: RK4's stage times of a step together
/// (slot i at t + c_i·dt, [`RK4_NODES`]), or Euler's next four steps (slot k mod 4).
struct StageTargets<'a> {
    command: &'a Command,
    start: &'a Vector3<f64>,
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
            targets: [zero; 4],
        }
    }

    /// Before the evaluations of step `k` at t = k·dt (s): RK4's stage times
    /// t + c_i·dt as [`step_from`] forms them (c_0 = 0: t itself); for Euler,
    /// when k is a multiple of four, the times of steps k..k+3.
    #[inline(always)]
    fn prepare(&mut self, integrator: Integrator, k: u64, t: f64, dt: f64) {
        let times = match integrator {
            Integrator::Rk4 => [t, t + RK4_NODES[1] * dt, t + RK4_NODES[2] * dt, t + RK4_NODES[3] * dt],
            Integrator::Euler if k & 3 == 0 => [t, (k + 1) as f64 * dt, (k + 2) as f64 * dt, (k + 3) as f64 * dt],
            Integrator::Euler => return,
        };
        self.targets = self.command.targets4_inline(self.start, times);
    }

    /// The target of slot `i` (RK4's stage i, or Euler's step k with i = k mod 4).
    #[inline(always)]
    fn at(&self, i: usize) -> &Target {
        &self.targets[i & 3]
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
    let plain = is_plain(&sc.control);
    match (sc.integrator, plain) {
        (Integrator::Euler, true) => dispatch_serial!(run(g, sc, Integrator::Euler, true, &mut record, &mut progress)),
        (Integrator::Euler, false) => {
            dispatch_serial!(run(g, sc, Integrator::Euler, false, &mut record, &mut progress))
        }
        (Integrator::Rk4, true) => dispatch_serial!(run(g, sc, Integrator::Rk4, true, &mut record, &mut progress)),
        (Integrator::Rk4, false) => dispatch_serial!(run(g, sc, Integrator::Rk4, false, &mut record, &mut progress)),
    }
}

/// The seed's kind of rate control: open loop, no singularity policy, "near" by |det J|
/// alone, no joint-rate limit.
fn is_plain(control: &RateControl) -> bool {
    matches!(
        control,
        RateControl {
            controller: Controller::OpenLoop,
            policy: SingularityPolicy::None,
            threshold: Threshold { sigma_min: None, .. },
            max_joint_rate: None,
        }
    )
}

/// `control` as the loop uses it: when `plain` ([`is_plain`], a constant at each call)
/// rebuilt with its choices written out, so that the compiler folds the branches the
/// joint rates take on them (the same value, so the same rates).
#[inline(always)]
fn loop_control(control: &RateControl, plain: bool) -> RateControl {
    if plain {
        RateControl {
            controller: Controller::OpenLoop,
            policy: SingularityPolicy::None,
            threshold: Threshold {
                det: control.threshold.det,
                sigma_min: None,
            },
            max_joint_rate: None,
        }
    } else {
        *control
    }
}

/// The loop of [`simulate_with`] on a validated scenario whose integrator is `integrator`
/// and whose rate control is [plain](is_plain) if `plain` (constants at each call: one
/// loop per integrator and kind of control).
#[inline(always)]
fn run(
    g: &LegGeometry,
    sc: &Scenario,
    integrator: Integrator,
    plain: bool,
    record: &mut impl FnMut(&Sample),
    progress: &mut impl FnMut(u64, u64),
) -> Result<Summary, ScenarioError> {
    let control = loop_control(&sc.control, plain);
    let geometry = *g; // a local copy: its lengths stay put across the loop's stores
    let g = &geometry;
    let n = sc.steps();
    let start = g.foot_position(&sc.q0);
    let mut acc = Accumulator::new(n, sc, &start);
    let mut q = sc.q0;
    let mut stopped = false;
    let mut until_record = 0usize; // steps until the next recorded sample (no division per step)
    let mut k = 0u64;
    let mut targets = StageTargets::new(&sc.command, &start);
    let floor = pivot_floor(g); // the leg's, once for the run
    loop {
        let t = k as f64 * sc.dt;
        targets.prepare(integrator, k, t, sc.dt);
        let (kin, anchor) = g.kinematics_anchored_inline(&q);
        let slot = match integrator {
            Integrator::Euler => k as usize,
            Integrator::Rk4 => 0,
        };
        let mut ev = evaluate(g, &control, &q, kin, targets.at(slot), floor);
        if control.policy == SingularityPolicy::Stop && ev.rates.near && !stopped {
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
        q = advance(
            integrator,
            &q,
            sc.dt,
            &ev.rates.qd,
            #[inline(always)]
            |i, q, delta| {
                let kin = g.kinematics_near_by_inline(q, delta, &anchor);
                let mut e = evaluate(g, &control, q, kin, targets.at(i), floor);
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

/// q(t + dt) from q by `integrator` with step `dt` (s), given k1 = q̇(t, q): Euler's
/// q + dt·k1 ([`step_from`]), or RK4 from [`rk4_increment`] and [`rk4_update`] (the
/// arithmetic of [`step_from`]: q_i = q + δ_i, δ_i = c_i·dt·k_{i−1}) with its later stages
/// evaluated by `stage(i, q_i, δ_i)`, i = 1, 2, 3 the node of [`RK4_NODES`] (time
/// t + c_i·dt), so that the stage knows its target's slot without comparing times and
/// takes its trigonometry by angle addition with δ_i.
#[inline(always)]
fn advance(
    integrator: Integrator,
    q: &Vector3<f64>,
    dt: f64,
    k1: &Vector3<f64>,
    mut stage: impl FnMut(usize, &Vector3<f64>, &Vector3<f64>) -> Vector3<f64>,
) -> Vector3<f64> {
    match integrator {
        Integrator::Euler => step_from(Integrator::Euler, 0.0, q, dt, k1, |_, _| *k1),
        Integrator::Rk4 => {
            let d2 = rk4_increment(dt, 1, k1);
            let k2 = stage(1, &(q + d2), &d2);
            let d3 = rk4_increment(dt, 2, &k2);
            let k3 = stage(2, &(q + d3), &d3);
            let d4 = rk4_increment(dt, 3, &k3);
            let k4 = stage(3, &(q + d4), &d4);
            rk4_update(q, dt, k1, &k2, &k3, &k4)
        }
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
/// [`LegGeometry::kinematics_near_by`] at RK4's later stages,
/// [`Command::target`](crate::control::command::Command::target), [`joint_rates_with`](crate::control::resolved_rate::joint_rates_with)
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
    if is_plain(&sc.control) {
        dispatch_serial!(step_inline(g, sc, true, start, t, q))
    } else {
        dispatch_serial!(step_inline(g, sc, false, start, t, q))
    }
}

/// [`step`] inside the caller's dispatch, its rate control [plain](is_plain) if `plain`
/// (a constant at each call, as in [`simulate_with`]'s loop).
#[inline(always)]
fn step_inline(
    g: &LegGeometry,
    sc: &Scenario,
    plain: bool,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
) -> (Vector3<f64>, Rates) {
    let control = loop_control(&sc.control, plain);
    if sc.integrator == Integrator::Euler {
        // one evaluation: no stage targets, no anchor
        let kin = g.kinematics_inline(q);
        let target = sc.command.target(start, t);
        let rates = evaluate(g, &control, q, kin, &target, pivot_floor(g)).rates;
        return (
            advance(Integrator::Euler, q, sc.dt, &rates.qd, |_, _, _| rates.qd),
            rates,
        );
    }
    let floor = pivot_floor(g);
    let mut targets = StageTargets::new(&sc.command, start);
    targets.prepare(Integrator::Rk4, 0, t, sc.dt);
    let (kin, anchor) = g.kinematics_anchored_inline(q);
    let rates = evaluate(g, &control, q, kin, targets.at(0), floor).rates;
    let next = advance(
        Integrator::Rk4,
        q,
        sc.dt,
        &rates.qd,
        #[inline(always)]
        |i, q, delta| {
            let kin = g.kinematics_near_by_inline(q, delta, &anchor);
            evaluate(g, &control, q, kin, targets.at(i), floor).rates.qd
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
