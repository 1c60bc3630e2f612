//! The resolved-rate simulation of one leg: a scenario in, samples and a summary out.
//!
//! [`simulate`] validates a [`Scenario`], then steps t_k = k·dt, k = 0..=N (N =
//! round(duration/dt)). At each t_k it evaluates the kinematics once (foot, J, det J,
//! σ_min), resolves q̇_k as [`joint_rates_with`](crate::control::resolved_rate::joint_rates_with)
//! does (by J's block structure, [`simulate_with`]), records the sample, and advances q with the
//! scenario's [`Integrator`] (Euler reuses q̇_k; RK4 evaluates three more stages). The
//! `stop` policy halts the leg (q̇ = 0) from the first near-singular sample on.
//!
//! The [`Summary`] is accumulated over every step (not only the recorded ones): the
//! smallest |det J| and σ_min and when, every near-singular [`Episode`] (start, end, the
//! loci approached, how the joint rates grew), each sign change of det J (the leg went
//! through a singular locus), the largest joint rate, the largest deviation from the
//! commanded path and off the commanded axis, when the foot first departed from the
//! command, the final position error, and what the policy did. Nothing in it is NaN.
//!
//! The inner loop does not allocate (samples go to a vector reserved up front, or to a
//! caller's closure with [`simulate_with`]).
//!
//! [`Mode`] names the physics: the kinematic (resolved-rate) mode is the one here; a
//! dynamic mode (servo-driven multibody) can be added as another variant.

use crate::control::command::{Command, OffAxis, Target, VelocityProfile};
use crate::control::resolved_rate::{
    joint_rates_of_terms, Controller, RateControl, Rates, SingularityPolicy, Solve, Threshold,
};
use crate::integrate::{rk4_update, step_from, Integrator};
use crate::kernels::trig::madd;
use crate::kinematics::conditioning::leg_sigma_min;
use crate::kinematics::geometry::LegTerms;
use crate::kinematics::singularity::{loci_distances, Locus, Tolerance};
use crate::LegGeometry;
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;
use thiserror::Error;

/// Largest number of steps a scenario may ask for (10⁸: 100 000 s at 1 ms).
pub const MAX_STEPS: u64 = 100_000_000;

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
    /// Too many steps.
    #[error("duration / dt = {steps} steps is more than {max}")]
    TooManySteps {
        /// Steps asked for.
        steps: f64,
        /// The limit, [`MAX_STEPS`].
        max: u64,
    },
}

/// One recorded instant, SI units (frame 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// t, s.
    pub t: f64,
    /// Joint angles, rad.
    pub q: Vector3<f64>,
    /// Joint rates applied at t, rad/s.
    pub qd: Vector3<f64>,
    /// Foot position, m.
    pub foot: Vector3<f64>,
    /// Foot velocity J q̇, m/s.
    pub foot_velocity: Vector3<f64>,
    /// Commanded position and velocity.
    pub target: Target,
    /// det J, m³.
    pub det: f64,
    /// σ_min(J), m/rad.
    pub sigma_min: f64,
    /// Yoshikawa manipulability sqrt(det(J Jᵀ)) = |det J| for a square J, m³.
    pub manipulability: f64,
    /// Below the singularity threshold.
    pub near: bool,
    /// How J⁻¹v was solved.
    pub solve: Solve,
    /// The policy changed q̇ (scaled, damped or stopped).
    pub policy_active: bool,
    /// Task-velocity scale of the `scale` policy (1 when not scaling).
    pub scale: f64,
    /// Damping λ used, m/rad.
    pub damping: f64,
    /// The leg is halted by the `stop` policy.
    pub stopped: bool,
    /// The joint-rate limit scaled q̇ down.
    pub rate_limited: bool,
}

/// A value and when it happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtTime {
    /// The value (unit given where used).
    pub value: f64,
    /// t, s.
    pub t: f64,
}

/// Where the foot was, and was told to be, at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moment {
    /// t, s.
    pub t: f64,
    /// Joint angles, rad.
    pub q: Vector3<f64>,
    /// Foot position, m.
    pub foot: Vector3<f64>,
    /// Commanded position, m.
    pub commanded: Vector3<f64>,
    /// det J, m³.
    pub det: f64,
}

/// A stretch of time spent below the singularity threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// When it began (first near sample).
    pub start: Moment,
    /// When it ended (first sample back above the threshold), or the last sample if the
    /// run ended inside it.
    pub end: Moment,
    /// The run ended inside the episode.
    pub open: bool,
    /// Smallest |det J| in the episode, m³, and when.
    pub min_abs_det: AtTime,
    /// The loci approached: near (per the scenario's tolerance) at some step, or the
    /// closest at the smallest |det J|.
    pub loci: Vec<Locus>,
    /// The closest locus at the smallest |det J| (normalised distances: knee angle /
    /// (π/2), |rho| / max reach).
    pub closest_locus: Locus,
    /// max_i |q̇_i| when the episode began, rad/s.
    pub joint_rate_at_start: f64,
    /// Largest max_i |q̇_i| in the episode, rad/s, and when.
    pub max_joint_rate: AtTime,
    /// Sign changes of det J inside the episode (the leg went through a locus).
    pub det_sign_changes: usize,
    /// Steps in the episode.
    pub steps: u64,
}

/// What the singularity policy (and the solver) did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PolicyReport {
    /// Steps where the policy changed q̇.
    pub active_steps: u64,
    /// First time it did, with where the foot was.
    pub first_active: Option<Moment>,
    /// Smallest task-velocity scale (`scale`), 1 if never scaled.
    pub min_scale: f64,
    /// Largest damping λ used, m/rad.
    pub max_damping: f64,
    /// When the `stop` policy halted the leg.
    pub stopped: Option<Moment>,
    /// Steps where J was numerically singular and J⁺ was used.
    pub pseudo_inverse_steps: u64,
    /// First such time, s.
    pub first_pseudo_inverse: Option<f64>,
    /// Steps where the joint-rate limit acted.
    pub rate_limited_steps: u64,
}

/// The run's summary, SI units. Every number is finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Steps taken (N + 1 samples evaluated).
    pub steps: u64,
    /// Samples recorded.
    pub recorded: usize,
    /// Smallest |det J|, m³, and when.
    pub min_abs_det: AtTime,
    /// Smallest σ_min, m/rad, and when.
    pub min_sigma_min: AtTime,
    /// Near-singular episodes in time order.
    pub episodes: Vec<Episode>,
    /// Times at which det J changed sign (between two steps; the later time), s.
    pub det_sign_changes: Vec<f64>,
    /// Largest |q̇_i| over the run, rad/s, when, and which joint (1-based).
    pub max_joint_rate: AtTime,
    /// Joint of `max_joint_rate`, 1-based.
    pub max_joint_rate_joint: usize,
    /// Largest |x − x_d|, m, and when.
    pub max_path_deviation: AtTime,
    /// Largest deviation off the commanded axis ([`Command::off_axis`]), m, and when.
    pub max_off_axis: AtTime,
    /// First time |x − x_d| exceeded the departure tolerance.
    pub departed: Option<Moment>,
    /// |x − x_d| at the end, m.
    pub final_position_error: f64,
    /// The state at the end.
    pub last: Moment,
    /// What the policy did.
    pub policy: PolicyReport,
}

/// Samples and summary of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Recorded samples, every `decimation`-th step (and the last).
    pub samples: Vec<Sample>,
    /// Summary over every step.
    pub summary: Summary,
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
            omega: std::f64::consts::FRAC_PI_2,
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
        (self.duration / self.dt).round() as u64
    }

    /// Check every number once; [`simulate`] calls it.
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
                        V::Constant { velocity } => finite(name, velocity)?,
                        V::Sine {
                            amplitude,
                            omega,
                            phase,
                        } => {
                            finite(name, amplitude)?;
                            finite(name, omega)?;
                            finite(name, phase)?;
                        }
                    }
                }
            }
            C::Line { to, duration, .. } => {
                for v in to.iter() {
                    finite("command.to", *v)?;
                }
                range("command.duration", duration, "s", "> 0", duration > 0.0)?;
            }
            C::Ellipse {
                centre, radii, period, ..
            } => {
                for v in centre.iter() {
                    finite("command.centre", *v)?;
                }
                for r in radii {
                    range("command.radii", r, "m", "> 0", r > 0.0)?;
                }
                range("command.period", period, "s", "> 0", period > 0.0)?;
            }
        }
        match self.control.controller {
            K::OpenLoop => {}
            K::ClosedLoop { gain } => range("controller.gain", gain, "1/s", ">= 0", gain >= 0.0)?,
            K::DampedLeastSquares { damping, gain } => {
                range("controller.gain", gain, "1/s", ">= 0", gain >= 0.0)?;
                range("controller.damping", damping, "m/rad", ">= 0", damping >= 0.0)?;
            }
        }
        if let Some(limit) = self.control.max_joint_rate {
            range("controller.max_joint_rate", limit, "rad/s", "> 0", limit > 0.0)?;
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
            )?,
            SingularityPolicy::Scale { approach_time } => range(
                "singularity.approach_time",
                approach_time,
                "s",
                "> 0",
                approach_time > 0.0,
            )?,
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

/// The four trigonometric lanes' (sines, cosines) of `LegGeometry::terms_with`.
type Lanes = ([f64; 4], [f64; 4]);

/// Everything evaluated at one (t, q).
#[derive(Debug, Clone, Copy)]
struct Eval {
    foot: Vector3<f64>,
    target: Target,
    /// J's terms; J itself is built only for recording.
    terms: LegTerms,
    rates: Rates,
    /// The four trigonometric lanes' (sines, cosines) at q (`LegGeometry::terms_with`;
    /// RK4's later stages start from them). Unset (zeros) for a stage evaluated `near`.
    sin_cos: Lanes,
}

/// Kinematics, the command's target and joint rates at (t, q), with one trigonometric
/// evaluation: the joint angles' and the command's sine ([`Command::trig_angle`]) in one
/// 4-lane call, unless the target is `given` (RK4's stage targets, evaluated together by
/// [`Command::targets4`]). With `near` = (the lanes at q₀, δ) and q = q₀ + δ (an RK4
/// stage), the trigonometry comes from q₀'s by angle addition
/// ([`LegGeometry::terms_near_with`]).
#[allow(clippy::too_many_arguments)] // the loop's state, passed by reference, inlined
#[inline(always)]
fn evaluate(
    g: &LegGeometry,
    sc: &Scenario,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
    stopped: bool,
    given: Option<Target>,
    near: Option<(&Lanes, &Vector3<f64>)>,
) -> Eval {
    let mut lanes = ([0.0; 4], [0.0; 4]);
    let (terms, target) = match (given, near) {
        (Some(target), Some((base, delta))) => (g.terms_near_with(q, base, delta), target),
        (Some(target), None) => {
            let (terms, sin_cos) = g.terms_with::<false>(q, 0.0);
            lanes = sin_cos;
            (terms, target)
        }
        (None, _) => {
            let angle = sc.command.trig_angle(t);
            let (terms, sin_cos) = g.terms_with::<true>(q, angle.unwrap_or(0.0));
            lanes = sin_cos;
            (
                terms,
                sc.command
                    .target_with_trig(start, t, angle.map(|_| (sin_cos.0[2], sin_cos.1[2]))),
            )
        }
    };
    let mut rates = joint_rates_of_terms(g, q, &terms, &target, &sc.control);
    if stopped {
        rates.qd = Vector3::zeros();
        rates.task_velocity = Vector3::zeros();
    }
    Eval {
        foot: terms.foot,
        target,
        terms,
        rates,
        sin_cos: lanes,
    }
}

/// The closest locus by normalised distance: knee angle / (π/2), |rho| / max reach.
fn closest_locus(g: &LegGeometry, q: &Vector3<f64>, tol: &Tolerance) -> Locus {
    let [knee, coxa] = loci_distances(g, q, tol);
    if knee.distance / FRAC_PI_2 <= coxa.distance / g.max_reach() {
        Locus::KneeStraightOrFolded
    } else {
        Locus::FootOnCoxaAxis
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
    let mut samples = Vec::with_capacity((n as usize) / sc.decimation.max(1) + 2);
    let summary = simulate_with(g, sc, |s| samples.push(*s), |_, _| {})?;
    Ok(Run { samples, summary })
}

/// [`simulate`] with the recorded samples handed to `record` instead of collected, and
/// `progress(step, steps)` called every 1024 steps (for a progress bar).
///
/// The loop runs in one dispatched call (`kernels::dispatch`): inside, the kinematics, the command, the
/// controller and the summary are inlined into one function. J q̇ = v is solved there by
/// the leg's block structure (q̇1 from the hip column, a 2×2 solve in the leg plane, det J
/// factored), with the pivot test and J⁺ fallback of
/// [`solve`](crate::control::resolved_rate::solve); with Euler the command's sine shares the joint
/// angles' trigonometric call. The results equal those of the public functions
/// ([`LegGeometry::kinematics`], [`Command::target`],
/// [`joint_rates_with`](crate::control::resolved_rate::joint_rates_with)) to rounding, not bit for bit.
pub fn simulate_with(
    g: &LegGeometry,
    sc: &Scenario,
    mut record: impl FnMut(&Sample),
    mut progress: impl FnMut(u64, u64),
) -> Result<Summary, ScenarioError> {
    sc.validate()?;
    Ok(crate::kernels::dispatch::dispatch!(match sc.integrator {
        Integrator::Euler => run::<false>(g, sc, &mut record, &mut progress),
        Integrator::Rk4 => run::<true>(g, sc, &mut record, &mut progress),
    }))
}

/// The loop of [`simulate_with`] on a validated scenario, `RK4` = the scenario's
/// integrator is RK4 (one loop per integrator: smaller, so fewer values spill to the
/// stack).
#[inline(always)]
fn run<const RK4: bool>(
    g: &LegGeometry,
    sc: &Scenario,
    record: &mut impl FnMut(&Sample),
    progress: &mut impl FnMut(u64, u64),
) -> Summary {
    let n = sc.steps();
    let start = g.foot_position(&sc.q0);
    let mut acc = Accumulator::new(n, sc, &start);
    let mut q = sc.q0;
    let mut stopped = false;
    let mut k = 0u64;
    let mut until_record = 0usize; // steps until the next recorded sample (no division per step)
    let h = 0.5 * sc.dt;
    loop {
        let t = k as f64 * sc.dt;
        let targets = if RK4 {
            Some(sc.command.targets4_inline(&start, [t, t + h, t + sc.dt, t + sc.dt]))
        } else {
            None
        };
        let mut ev = evaluate(g, sc, &start, t, &q, stopped, targets.map(|t| t[0]), None);
        if sc.control.policy == SingularityPolicy::Stop && ev.rates.near && !stopped {
            // halt from here on: what `evaluate` does when `stopped`
            stopped = true;
            ev.rates.qd = Vector3::zeros();
            ev.rates.task_velocity = Vector3::zeros();
            acc.policy.stopped = Some(moment(t, &q, &ev));
        }
        let sample = sample_of(t, &q, &ev, stopped);
        acc.add(g, &sample);
        if until_record == 0 || k == n {
            record(&sample);
            acc.recorded += 1;
            until_record = sc.decimation;
        }
        until_record -= 1;
        if k == n {
            progress(n, n);
            return acc.finish(&sample);
        }
        if k & 1023 == 0 {
            progress(k, n);
        }
        q = advance::<RK4>(
            g,
            sc,
            &start,
            t,
            &q,
            &ev.rates.qd,
            &ev.sin_cos,
            targets.as_ref(),
            stopped,
            &mut acc.stage_pinv,
        );
        k += 1;
    }
}

/// q(t + dt) from q at t with slope `k1` = q̇(t, q), by RK4 if `RK4`, else Euler. RK4
/// takes its stage targets from `targets` (index 1: t + dt/2, index 2: t + dt, as
/// [`Command::targets4`] evaluates them; `None`: each stage evaluates its own at its time)
/// and counts its stages' pseudo-inverse solves in `stage_pinv`. The arithmetic of [`step_from`], with RK4's
/// stages written out (a closure would be compiled without the caller's target features,
/// so a macro).
#[allow(clippy::too_many_arguments)] // the loop's state, passed by reference, inlined
#[inline(always)]
fn advance<const RK4: bool>(
    g: &LegGeometry,
    sc: &Scenario,
    start: &Vector3<f64>,
    t: f64,
    q: &Vector3<f64>,
    k1: &Vector3<f64>,
    base: &Lanes,
    targets: Option<&[Target; 4]>,
    stopped: bool,
    stage_pinv: &mut u64,
) -> Vector3<f64> {
    if !RK4 {
        return step_from(Integrator::Euler, t, q, sc.dt, k1, |_, _| *k1);
    }
    let h = 0.5 * sc.dt;
    // stages at q + k·τ; their trigonometry from q's (`base`) by angle addition with δ = k·τ
    // when the stage's targets are given (the loop's case), else in full
    macro_rules! stage {
        ($i:expr, $k:expr, $tau:expr) => {{
            let delta = $k * $tau;
            let qs = along(q, $k, $tau);
            let near = targets.map(|_| (base, &delta));
            let e = evaluate(g, sc, start, t, &qs, stopped, targets.map(|t| t[$i]), near);
            *stage_pinv += u64::from(e.rates.solve == Solve::PseudoInverse);
            e.rates.qd
        }};
    }
    let k2 = stage!(1, k1, h);
    let k3 = stage!(1, &k2, h);
    let k4 = stage!(2, &k3, sc.dt);
    rk4_update(q, sc.dt, k1, &k2, &k3, &k4)
}

/// An RK4 stage's argument q + k·τ (rad; k in rad/s, τ in s).
#[inline(always)]
fn along(q: &Vector3<f64>, k: &Vector3<f64>, tau: f64) -> Vector3<f64> {
    Vector3::new(madd(k.x, tau, q.x), madd(k.y, tau, q.y), madd(k.z, tau, q.z))
}

/// One step of a scenario's resolved-rate ODE from `q` (rad) at `t` (s), for a foot that
/// started at `start` (m, frame 0; the command is relative to it): the joint rates at
/// (t, q) and q(t + dt) by the scenario's integrator, with exactly the arithmetic of a
/// step of [`simulate`] (kinematics, command, controller and policy inlined into one
/// dispatched call). The `stop` policy's
/// halting is the simulation's (it holds state); here `stop` resolves as `none` does.
/// `sc` is not validated here ([`Scenario::validate`]); finite inputs give finite output.
///
/// ```
/// use hexabot::control::command::{Command, VelocityProfile};
/// use hexabot::integrate::Integrator;
/// use hexabot::control::resolved_rate::*;
/// use hexabot::control::experiment::{simulate, step, Mode, Scenario};
/// use nalgebra::Vector3;
/// let g = *hexabot::LegModel::seed_default().geometry().unwrap();
/// let sine = VelocityProfile::Sine { amplitude: 0.07, omega: std::f64::consts::FRAC_PI_2, phase: 0.0 };
/// let sc = Scenario {
///     mode: Mode::Kinematic,
///     q0: Vector3::new(0.5, 0.35, -1.9),
///     duration: 0.002,
///     dt: 1e-3,
///     integrator: Integrator::Rk4,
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
/// let (q2, _) = step(&g, &sc, &start, 1e-3, &q1);
/// let run = simulate(&g, &sc).unwrap();
/// assert_eq!(run.samples[0].qd, rates.qd);
/// assert_eq!(run.samples[1].q, q1); // the same bits as the simulation
/// assert_eq!(run.samples[2].q, q2);
/// ```
#[inline]
pub fn step(g: &LegGeometry, sc: &Scenario, start: &Vector3<f64>, t: f64, q: &Vector3<f64>) -> (Vector3<f64>, Rates) {
    crate::kernels::dispatch::dispatch!(step_with(g, sc, start, t, q))
}

/// [`step`] without the dispatch.
#[inline(always)]
fn step_with(g: &LegGeometry, sc: &Scenario, start: &Vector3<f64>, t: f64, q: &Vector3<f64>) -> (Vector3<f64>, Rates) {
    match sc.integrator {
        Integrator::Euler => {
            let ev = evaluate(g, sc, start, t, q, false, None, None);
            (
                advance::<false>(g, sc, start, t, q, &ev.rates.qd, &ev.sin_cos, None, false, &mut 0),
                ev.rates,
            )
        }
        Integrator::Rk4 => {
            let h = 0.5 * sc.dt;
            let targets = sc.command.targets4_inline(start, [t, t + h, t + sc.dt, t + sc.dt]);
            let ev = evaluate(g, sc, start, t, q, false, Some(targets[0]), None);
            let next = advance::<true>(
                g,
                sc,
                start,
                t,
                q,
                &ev.rates.qd,
                &ev.sin_cos,
                Some(&targets),
                false,
                &mut 0,
            );
            (next, ev.rates)
        }
    }
}

fn moment(t: f64, q: &Vector3<f64>, ev: &Eval) -> Moment {
    Moment {
        t,
        q: *q,
        foot: ev.foot,
        commanded: ev.target.position,
        det: ev.rates.det,
    }
}

#[inline(always)]
fn sample_of(t: f64, q: &Vector3<f64>, ev: &Eval, stopped: bool) -> Sample {
    let r = &ev.rates;
    let jq = ev.terms.jacobian();
    Sample {
        t,
        q: *q,
        qd: r.qd,
        foot: ev.foot,
        foot_velocity: jq * r.qd,
        target: ev.target,
        det: r.det,
        sigma_min: r.sigma_min.unwrap_or_else(|| leg_sigma_min(&jq)),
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

/// Running summary.
struct Accumulator {
    steps: u64,
    recorded: usize,
    min_abs_det: AtTime,
    min_sigma: AtTime,
    episodes: Vec<Episode>,
    current: Option<Episode>,
    sign_changes: Vec<f64>,
    /// det J of the previous step, m³ (0 before the first: no sign change then).
    prev_det: f64,
    max_rate: AtTime,
    max_rate_joint: usize,
    max_dev: AtTime,
    max_off: AtTime,
    departed: Option<Moment>,
    policy: PolicyReport,
    stage_pinv: u64,
    /// The command's off-axis measure, worked out once.
    off_axis: OffAxis,
    /// departure_tolerance², m².
    departure2: f64,
    /// What counts as near a locus.
    loci_tolerance: Tolerance,
}

fn moment_of(s: &Sample) -> Moment {
    Moment {
        t: s.t,
        q: s.q,
        foot: s.foot,
        commanded: s.target.position,
        det: s.det,
    }
}

impl Accumulator {
    fn new(n: u64, sc: &Scenario, start: &Vector3<f64>) -> Self {
        let inf = AtTime {
            value: f64::INFINITY,
            t: 0.0,
        };
        let zero = AtTime { value: 0.0, t: 0.0 };
        Accumulator {
            steps: n,
            recorded: 0,
            min_abs_det: inf,
            min_sigma: inf,
            episodes: Vec::new(),
            current: None,
            sign_changes: Vec::new(),
            prev_det: 0.0,
            max_rate: zero,
            max_rate_joint: 1,
            max_dev: zero,
            max_off: zero,
            departed: None,
            policy: PolicyReport {
                min_scale: 1.0,
                ..Default::default()
            },
            stage_pinv: 0,
            off_axis: sc.command.off_axis_measure(start),
            departure2: sc.departure_tolerance * sc.departure_tolerance,
            loci_tolerance: sc.loci_tolerance,
        }
    }

    #[inline(always)]
    fn add(&mut self, g: &LegGeometry, s: &Sample) {
        let t = s.t;
        let ad = s.det.abs();
        if ad < self.min_abs_det.value {
            self.min_abs_det = AtTime { value: ad, t };
        }
        if s.sigma_min < self.min_sigma.value {
            self.min_sigma = AtTime { value: s.sigma_min, t };
        }
        let p = self.prev_det;
        let sign_change = (p > 0.0 && s.det < 0.0) || (p < 0.0 && s.det > 0.0);
        if sign_change {
            self.sign_changes.push(t);
        }
        self.prev_det = s.det;
        // the first largest |q̇_i| (as nalgebra's `iamax`)
        let mut j_max = 0;
        let mut rate = s.qd[0].abs();
        for i in 1..3 {
            if s.qd[i].abs() > rate {
                rate = s.qd[i].abs();
                j_max = i;
            }
        }
        if rate > self.max_rate.value {
            self.max_rate = AtTime { value: rate, t };
            self.max_rate_joint = j_max + 1;
        }
        // Squared deviations here, square roots once in `finish`.
        let err = s.foot - s.target.position;
        let dev2 = err.norm_squared();
        if dev2 > self.max_dev.value {
            self.max_dev = AtTime { value: dev2, t };
        }
        let off2 = self.off_axis.squared(&err);
        if off2 > self.max_off.value {
            self.max_off = AtTime { value: off2, t };
        }
        if dev2 > self.departure2 && self.departed.is_none() {
            self.departed = Some(moment_of(s));
        }
        // Policy and solver.
        let p = &mut self.policy;
        if s.policy_active {
            p.active_steps += 1;
            if p.first_active.is_none() {
                p.first_active = Some(moment_of(s));
            }
        }
        p.min_scale = p.min_scale.min(s.scale);
        p.max_damping = p.max_damping.max(s.damping);
        if s.solve == Solve::PseudoInverse {
            p.pseudo_inverse_steps += 1;
            p.first_pseudo_inverse.get_or_insert(t);
        }
        if s.rate_limited {
            p.rate_limited_steps += 1;
        }
        // Episodes.
        if s.near {
            let ep = self.current.get_or_insert_with(|| Episode {
                start: moment_of(s),
                end: moment_of(s),
                open: true,
                min_abs_det: AtTime { value: ad, t },
                loci: Vec::new(),
                closest_locus: closest_locus(g, &s.q, &self.loci_tolerance),
                joint_rate_at_start: rate,
                max_joint_rate: AtTime { value: rate, t },
                det_sign_changes: 0,
                steps: 0,
            });
            ep.steps += 1;
            ep.end = moment_of(s);
            if sign_change && ep.steps > 1 {
                ep.det_sign_changes += 1;
            }
            if ad < ep.min_abs_det.value || ep.steps == 1 {
                ep.min_abs_det = AtTime { value: ad, t };
                ep.closest_locus = closest_locus(g, &s.q, &self.loci_tolerance);
            }
            if rate > ep.max_joint_rate.value {
                ep.max_joint_rate = AtTime { value: rate, t };
            }
            for l in loci_distances(g, &s.q, &self.loci_tolerance) {
                if (l.near || l.on) && !ep.loci.contains(&l.locus) {
                    ep.loci.push(l.locus);
                }
            }
        } else if let Some(mut ep) = self.current.take() {
            ep.end = moment_of(s);
            ep.open = false;
            self.close(ep);
        }
    }

    fn close(&mut self, mut ep: Episode) {
        if !ep.loci.contains(&ep.closest_locus) {
            ep.loci.push(ep.closest_locus);
        }
        self.episodes.push(ep);
    }

    fn finish(mut self, last: &Sample) -> Summary {
        if let Some(ep) = self.current.take() {
            self.close(ep);
        }
        self.policy.pseudo_inverse_steps += self.stage_pinv;
        let finite_or_zero = |a: AtTime| {
            if a.value.is_finite() {
                a
            } else {
                AtTime { value: 0.0, t: 0.0 }
            }
        };
        Summary {
            steps: self.steps,
            recorded: self.recorded,
            min_abs_det: finite_or_zero(self.min_abs_det),
            min_sigma_min: finite_or_zero(self.min_sigma),
            episodes: self.episodes,
            det_sign_changes: self.sign_changes,
            max_joint_rate: self.max_rate,
            max_joint_rate_joint: self.max_rate_joint,
            max_path_deviation: AtTime {
                value: self.max_dev.value.sqrt(),
                t: self.max_dev.t,
            },
            max_off_axis: AtTime {
                value: self.max_off.value.sqrt(),
                t: self.max_off.t,
            },
            departed: self.departed,
            final_position_error: (last.foot - last.target.position).norm(),
            last: moment_of(last),
            policy: self.policy,
        }
    }
}
