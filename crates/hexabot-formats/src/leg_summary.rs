//! The leg experiment's `summary.json` (`hexabot simulate`, `simulate --json`, and the
//! Python package's `simulate`): one `#[derive(Serialize)]` structure, units stated,
//! angles in rad, lengths in the scenario's length unit; its `verdict` is the text
//! summary (`docs/formats/summary-json.md`).

use crate::experiment::{DynamicsRun, Run};
use crate::leg_file::LoadedLeg;
use crate::scenario_file::LoadedScenario;
use hexabot::control::experiment::{AtTime, Episode, Moment, Summary};
use hexabot::control::resolved_rate::{Controller, SingularityPolicy};
use hexabot::control::servo_tracking::Reference;
use hexabot::dynamics::{Actuator, Integrator};
use nalgebra::Vector3;
use serde::Serialize;
use std::fmt::Write as _;

/// A value and when it occurs.
#[derive(Debug, Clone, Copy, Serialize)]
struct AtOut {
    value: f64,
    t: f64,
}

fn at(a: &AtTime, k: f64) -> AtOut {
    AtOut {
        value: a.value * k,
        t: a.t,
    }
}

/// The leg at one instant: lengths in the length unit, det J in its cube.
#[derive(Debug, Serialize)]
struct MomentOut {
    t: f64,
    q: [f64; 3],
    foot: [f64; 3],
    commanded: [f64; 3],
    det_j: f64,
}

fn vec3(v: &Vector3<f64>, k: f64) -> [f64; 3] {
    [v.x * k, v.y * k, v.z * k]
}

fn moment(m: &Moment, k: f64) -> MomentOut {
    MomentOut {
        t: m.t,
        q: [m.q.x, m.q.y, m.q.z],
        foot: vec3(&m.foot, k),
        commanded: vec3(&m.commanded, k),
        det_j: m.det * k * k * k,
    }
}

/// A near-singular episode.
#[derive(Debug, Serialize)]
struct EpisodeOut {
    start: MomentOut,
    end: MomentOut,
    open_at_end_of_run: bool,
    duration: f64,
    steps: u64,
    min_abs_det_j: AtOut,
    loci: Vec<&'static str>,
    closest_locus: &'static str,
    joint_rate_at_start: f64,
    max_joint_rate: AtOut,
    det_j_sign_changes: usize,
}

fn episode(e: &Episode, k: f64) -> EpisodeOut {
    EpisodeOut {
        start: moment(&e.start, k),
        end: moment(&e.end, k),
        open_at_end_of_run: e.open,
        duration: e.end.t - e.start.t,
        steps: e.steps,
        min_abs_det_j: at(&e.min_abs_det, k * k * k),
        loci: e.loci.iter().map(|l| l.as_str()).collect(),
        closest_locus: e.closest_locus.as_str(),
        joint_rate_at_start: e.joint_rate_at_start,
        max_joint_rate: at(&e.max_joint_rate, 1.0),
        det_j_sign_changes: e.det_sign_changes,
    }
}

/// A named option and its numbers (the controller, the singularity policy).
#[derive(Debug, Serialize)]
struct NamedOut {
    name: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    approach_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gain: Option<f64>,
}

impl NamedOut {
    fn name(name: &'static str) -> Self {
        NamedOut {
            name,
            max_damping: None,
            approach_time: None,
            damping: None,
            gain: None,
        }
    }
}

fn policy_out(p: &SingularityPolicy, k: f64) -> NamedOut {
    let mut o = NamedOut::name(p.as_str());
    match p {
        SingularityPolicy::None | SingularityPolicy::Stop => {}
        SingularityPolicy::Damp { max_damping } => o.max_damping = Some(max_damping * k),
        SingularityPolicy::Scale { approach_time } => o.approach_time = Some(*approach_time),
    }
    o
}

fn controller_out(c: &Controller, k: f64) -> NamedOut {
    let mut o = NamedOut::name(c.as_str());
    match c {
        Controller::OpenLoop => {}
        Controller::ClosedLoop { gain } => o.gain = Some(*gain),
        Controller::DampedLeastSquares { damping, gain } => {
            o.damping = Some(damping * k);
            o.gain = Some(*gain);
        }
    }
    o
}

/// The leg of the run.
#[derive(Debug, Serialize)]
struct LegOut {
    name: String,
    source: String,
}

/// The units summary.json states.
#[derive(Debug, Serialize)]
struct UnitsOut {
    length: &'static str,
    angle: &'static str,
    time: &'static str,
    velocity: String,
    joint_rate: &'static str,
    det_j: String,
    sigma_min: String,
    damping: String,
}

/// The near-singularity thresholds, output units.
#[derive(Debug, Serialize)]
struct ThresholdOut {
    det_j: f64,
    sigma_min: Option<f64>,
}

/// The start configuration, rad.
#[derive(Debug, Serialize)]
struct StartOut {
    q: [f64; 3],
}

/// When det J changed sign.
#[derive(Debug, Serialize)]
struct SignChangesOut {
    count: usize,
    t: Vec<f64>,
}

/// The largest joint rate, its joint (1-based) and time.
#[derive(Debug, Serialize)]
struct MaxJointRateOut {
    value: f64,
    t: f64,
    joint: usize,
}

/// What the singularity policy did.
#[derive(Debug, Serialize)]
struct PolicyReportOut {
    active_steps: u64,
    first_active: Option<MomentOut>,
    min_scale: f64,
    max_damping: f64,
    stopped: Option<MomentOut>,
    pseudo_inverse_evaluations: u64,
    first_pseudo_inverse_t: Option<f64>,
    rate_limited_steps: u64,
}

/// summary.json (and `simulate --json`): units stated, angles in rad, lengths in the
/// scenario's length unit; `verdict` is the text summary.
#[derive(Debug, Serialize)]
pub struct SimSummary {
    scenario: String,
    description: String,
    source: String,
    leg: LegOut,
    mode: &'static str,
    units: UnitsOut,
    length_unit: &'static str,
    integrator: &'static str,
    dt: f64,
    duration: f64,
    steps: u64,
    decimation: usize,
    samples_recorded: usize,
    command: &'static str,
    controller: NamedOut,
    policy: NamedOut,
    threshold: ThresholdOut,
    max_joint_rate_limit: Option<f64>,
    start: StartOut,
    threshold_crossed: bool,
    min_abs_det_j: AtOut,
    min_sigma_min: AtOut,
    episodes: Vec<EpisodeOut>,
    det_j_sign_changes: SignChangesOut,
    max_joint_rate: MaxJointRateOut,
    max_path_deviation: AtOut,
    max_off_axis_deviation: AtOut,
    departure_tolerance: f64,
    departed_from_command: Option<MomentOut>,
    final_position_error: f64,
    #[serde(rename = "final")]
    last: MomentOut,
    policy_report: PolicyReportOut,
    /// The multibody run's summary, with `[dynamics]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    dynamics: Option<DynamicsSummary>,
    verdict: String,
    /// The policy is damping (the text says how much it damped).
    #[serde(skip)]
    damp_policy: bool,
}

impl SimSummary {
    /// The summary of the run of `sc`, with its multibody run when it has one.
    pub fn new(sc: &LoadedScenario, run: &Run) -> Self {
        let mut out = Self::kinematic(sc, &run.summary);
        if let Some(d) = &run.dynamics {
            let k = 1.0 / sc.length_unit.metres();
            out.dynamics = Some(DynamicsSummary::new(d, &sc.leg, sc.length_unit.as_str(), k));
            out.verdict = out.text();
        }
        out
    }

    /// The summary of a kinematic run.
    fn kinematic(sc: &LoadedScenario, s: &Summary) -> Self {
        let u = sc.length_unit.as_str();
        let k = 1.0 / sc.length_unit.metres();
        let k3 = k * k * k;
        let c = &sc.scenario.control;
        let p = &s.policy;
        let mut out = SimSummary {
            scenario: sc.name.clone(),
            description: sc.description.clone(),
            source: sc.source.to_string(),
            leg: LegOut {
                name: sc.leg.model.name().to_string(),
                source: sc.leg.source.to_string(),
            },
            mode: sc.scenario.mode.as_str(),
            units: UnitsOut {
                length: u,
                angle: "rad",
                time: "s",
                velocity: format!("{u}/s"),
                joint_rate: "rad/s",
                det_j: format!("{u}^3"),
                sigma_min: format!("{u}/rad"),
                damping: format!("{u}/rad"),
            },
            length_unit: u,
            integrator: sc.scenario.integrator.as_str(),
            dt: sc.scenario.dt,
            duration: sc.scenario.duration,
            steps: s.steps,
            decimation: sc.scenario.decimation,
            samples_recorded: s.recorded,
            command: sc.scenario.command.kind(),
            controller: controller_out(&c.controller, k),
            policy: policy_out(&c.policy, k),
            threshold: ThresholdOut {
                det_j: c.threshold.det * k3,
                sigma_min: c.threshold.sigma_min.map(|v| v * k),
            },
            max_joint_rate_limit: c.max_joint_rate,
            start: StartOut {
                q: [sc.scenario.q0.x, sc.scenario.q0.y, sc.scenario.q0.z],
            },
            threshold_crossed: !s.episodes.is_empty(),
            min_abs_det_j: at(&s.min_abs_det, k3),
            min_sigma_min: at(&s.min_sigma_min, k),
            episodes: s.episodes.iter().map(|e| episode(e, k)).collect(),
            det_j_sign_changes: SignChangesOut {
                count: s.det_sign_changes.len(),
                t: s.det_sign_changes.clone(),
            },
            max_joint_rate: MaxJointRateOut {
                value: s.max_joint_rate.value,
                t: s.max_joint_rate.t,
                joint: s.max_joint_rate_joint,
            },
            max_path_deviation: at(&s.max_path_deviation, k),
            max_off_axis_deviation: at(&s.max_off_axis, k),
            departure_tolerance: sc.scenario.departure_tolerance * k,
            departed_from_command: s.departed.as_ref().map(|m| moment(m, k)),
            final_position_error: s.final_position_error * k,
            last: moment(&s.last, k),
            policy_report: PolicyReportOut {
                active_steps: p.active_steps,
                first_active: p.first_active.as_ref().map(|m| moment(m, k)),
                min_scale: p.min_scale,
                max_damping: p.max_damping * k,
                stopped: p.stopped.as_ref().map(|m| moment(m, k)),
                pseudo_inverse_evaluations: p.pseudo_inverse_steps,
                first_pseudo_inverse_t: p.first_pseudo_inverse,
                rate_limited_steps: p.rate_limited_steps,
            },
            dynamics: None,
            verdict: String::new(),
            damp_policy: matches!(c.policy, SingularityPolicy::Damp { .. }),
        };
        out.verdict = out.text();
        out
    }

    /// The text summary (`verdict`).
    pub fn verdict(&self) -> &str {
        &self.verdict
    }

    /// A few honest lines: what happened near singularities, what the policy did, the errors.
    pub fn text(&self) -> String {
        let u = self.length_unit;
        let th = self.threshold.det_j;
        let mut out = format!(
            "{} ({}, {}, {}, policy {}): {} steps of {} s.",
            self.scenario, self.integrator, self.command, self.controller.name, self.policy.name, self.steps, self.dt
        );
        let _ = write!(
            out,
            " min |det J| = {:.4e} {u}^3 at t = {:.3} s (threshold {th:e} {u}^3).",
            self.min_abs_det_j.value, self.min_abs_det_j.t
        );
        match self.episodes.first() {
            None => out.push_str(" No near-singular configuration."),
            Some(e) => {
                let f = e.start.foot;
                let peak = self
                    .episodes
                    .iter()
                    .map(|e| e.max_joint_rate)
                    .fold(e.max_joint_rate, |a, b| if b.value > a.value { b } else { a });
                let _ = write!(
                    out,
                    " {} near-singular episode(s), {:.3} s in all; the threshold was first crossed at t = {:.3} s with the \
                     foot at ({:.1}, {:.1}, {:.1}) {u}, closest locus {}; the largest joint rate was {:.3} rad/s then and \
                     {:.4e} rad/s at most inside the episodes (t = {:.3} s).",
                    self.episodes.len(),
                    self.episodes.iter().map(|e| e.duration).sum::<f64>(),
                    e.start.t,
                    f[0],
                    f[1],
                    f[2],
                    e.closest_locus,
                    e.joint_rate_at_start,
                    peak.value,
                    peak.t
                );
            }
        }
        if let Some(first) = self.det_j_sign_changes.t.first() {
            let _ = write!(
                out,
                " det J changed sign {} time(s) (the leg went through a singular locus), first at t = {:.3} s.",
                self.det_j_sign_changes.count, first
            );
        }
        let p = &self.policy_report;
        if p.pseudo_inverse_evaluations > 0 {
            let _ = write!(
                out,
                " J was numerically singular in {} evaluation(s) (first at t = {:.3} s): the minimum-norm solution J+v was used.",
                p.pseudo_inverse_evaluations,
                p.first_pseudo_inverse_t.unwrap_or(0.0)
            );
        }
        if let Some(m) = &p.stopped {
            let _ = write!(out, " The stop policy halted the leg at t = {:.3} s.", m.t);
        }
        if p.min_scale < 1.0 {
            let _ = write!(out, " The command was slowed down to {:.3e} of its speed.", p.min_scale);
        }
        if self.damp_policy && p.active_steps > 0 {
            let _ = write!(
                out,
                " Damping was used in {} step(s), up to {:.3} {u}/rad.",
                p.active_steps, p.max_damping
            );
        }
        if let Some(d) = &self.departed_from_command {
            let _ = write!(
                out,
                " The foot departed from the command (|x - x_d| > {} {u}) at t = {:.3} s.",
                self.departure_tolerance, d.t
            );
        }
        let _ = write!(
            out,
            " Largest joint rate {:.4e} rad/s (q{}, t = {:.3} s); largest deviation from the commanded path {:.4e} {u} \
             (t = {:.3} s), off the commanded axis {:.4e} {u}; final position error {:.4e} {u}.",
            self.max_joint_rate.value,
            self.max_joint_rate.joint,
            self.max_joint_rate.t,
            self.max_path_deviation.value,
            self.max_path_deviation.t,
            self.max_off_axis_deviation.value,
            self.final_position_error
        );
        if let Some(d) = &self.dynamics {
            out.push_str(&d.text());
        }
        out
    }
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
    fn new(r: &DynamicsRun, leg: &LoadedLeg, u: &str, k: f64) -> Self {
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
