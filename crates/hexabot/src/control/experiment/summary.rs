//! What a leg experiment found, accumulated over every step (not only the recorded ones):
//! the smallest |det J| and σ_min and when, every near-singular [`Episode`] (start, end,
//! the loci approached, how the joint rates grew), each sign change of det J (the leg went
//! through a singular locus), the largest joint rate, the largest deviation from the
//! commanded path and off the commanded axis, when the foot first departed from the
//! command, the final position error, and what the policy did ([`PolicyReport`]).
//! Nothing in the [`Summary`] is NaN.

use super::sample::Sample;
use super::scenario::Scenario;
use crate::control::command::OffAxis;
use crate::control::resolved_rate::Solve;
use crate::kinematics::singularity::{loci_distances, Locus, Tolerance};
use crate::math;
use crate::LegGeometry;
use alloc::vec::Vec;
use core::f64::consts::FRAC_PI_2;
use nalgebra::Vector3;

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
    /// Largest deviation off the commanded axis ([`Command::off_axis`](crate::control::command::Command::off_axis)), m, and when.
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

/// The closest locus by normalised distance: knee angle / (π/2), |rho| / max reach.
fn closest_locus(g: &LegGeometry, q: &Vector3<f64>, tol: &Tolerance) -> Locus {
    let [knee, coxa] = loci_distances(g, q, tol);
    if knee.distance / FRAC_PI_2 <= coxa.distance / g.max_reach() {
        Locus::KneeStraightOrFolded
    } else {
        Locus::FootOnCoxaAxis
    }
}

/// Running summary.
pub(super) struct Accumulator {
    steps: u64,
    /// Samples recorded so far.
    pub(super) recorded: usize,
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
    /// What the policy did (the run sets `stopped`).
    pub(super) policy: PolicyReport,
    /// Pseudo-inverse solves in RK4's later stages (the run counts them).
    pub(super) stage_pinv: u64,
    /// The command's off-axis measure, worked out once.
    off_axis: OffAxis,
    /// departure_tolerance², m².
    departure2: f64,
    /// What counts as near a locus.
    loci_tolerance: Tolerance,
}

pub(super) fn moment_of(s: &Sample) -> Moment {
    Moment {
        t: s.t,
        q: s.q,
        foot: s.foot,
        commanded: s.target.position,
        det: s.det,
    }
}

impl Accumulator {
    pub(super) fn new(n: u64, sc: &Scenario, start: &Vector3<f64>) -> Self {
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
    pub(super) fn add(&mut self, g: &LegGeometry, s: &Sample) {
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

    pub(super) fn finish(mut self, last: &Sample) -> Summary {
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
                value: math::sqrt(self.max_dev.value),
                t: self.max_dev.t,
            },
            max_off_axis: AtTime {
                value: math::sqrt(self.max_off.value),
                t: self.max_off.t,
            },
            departed: self.departed,
            final_position_error: (last.foot - last.target.position).norm(),
            last: moment_of(last),
            policy: self.policy,
        }
    }
}
