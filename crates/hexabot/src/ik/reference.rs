//! A joint reference from the analytic IK of a Cartesian foot path: q_ref(t), q̇_ref(t),
//! q̈_ref(t) for the actuators to track (issue 5, item 3: "the IK of a foot path").
//!
//! For a foot path x_d(t) with its closed-form velocity ẋ_d and acceleration ẍ_d
//! ([`Command::Line`] with its time scaling, or [`Command::Ellipse`]; frame 0, m, m/s,
//! m/s²), sampled at t_k = k·dt:
//!
//! ```text
//! q_ref(t_k)  = IK(x_d(t_k)), the closed-form solution (ik::analytic) nearest q_ref(t_{k−1})
//!               (q0 at k = 0), unwrapped onto it so the reference is continuous
//! q̇_ref(t_k)  = J⁻¹ ẋ_d                   (J = ∂foot/∂q at q_ref, m/rad)
//! q̈_ref(t_k)  = J⁻¹ (ẍ_d − J̇ q̇_ref)       (J̇ q̇ = the foot's acceleration at q̈ = 0, closed form)
//! ```
//!
//! The first sample is the solution nearest the start configuration q0, and its
//! [`Branch`] (coxa front/back, knee up/down) is reported. Every later sample is the
//! solution nearest the previous one, and must lie on the same side of both singular
//! loci (the signs of sin a3 and ρ, which separate the four solution families). The knee
//! *label* up/down is relative to the line from the femur joint to the foot, so it swaps
//! without any singularity when the foot passes under or over the femur joint
//! (ρ − L1 changes sign); those instants are listed in [`IkReference::branch_changes`].
//!
//! The run stops with an [`IkReferenceError::AtTime`] naming the time (s), the target
//! point (m, frame 0) and the reason ([`PathProblem`]) when the path leaves the reach
//! shell, when |det J| falls below the threshold (J⁻¹ would blow up; the nearer singular
//! locus is named), when the nearest solution is outside the joint limits, or when it
//! lies across a singular locus from the previous sample. Nothing is clamped and no NaN
//! is returned.
//!
//! With a_i = q_i + theta_i, ρ = L1 + L2 c2 + L3 c23, h = L2 s2 + L3 s23, w1 = q̇1,
//! w2 = q̇2, w23 = q̇2 + q̇3 (`docs/conventions.md`, "IK reference"):
//!
//! ```text
//! ρ̇ = −L2 s2 w2 − L3 s23 w23,   ρ̈₀ = −L2 c2 w2² − L3 c23 w23²,   z̈₀ = −L2 s2 w2² − L3 s23 w23²
//! J̇q̇ = (−c1 ρ w1² − 2 s1 ρ̇ w1 + c1 ρ̈₀,  −s1 ρ w1² + 2 c1 ρ̇ w1 + s1 ρ̈₀,  z̈₀)
//! ```

use crate::control::command::Command;
use crate::dynamics::JointTarget;
use crate::ik::{limits3, solve_all, wrap_angle, Branch, IkError};
use crate::kinematics::geometry::LegGeometry;
use crate::kinematics::singularity::{loci_distances, Locus, Tolerance};
use crate::math;
use crate::model::{JointLimits, LegModel};
use alloc::vec::Vec;
use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

/// How the reference is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReferenceSettings {
    /// Sample spacing, s (> 0, finite).
    pub dt: f64,
    /// Number of samples, t_k = k·dt for k = 0..samples (≥ 1).
    pub samples: usize,
    /// A sample with |det J| below this (m³, ≥ 0) is an error
    /// ([`PathProblem::NearSingular`]); 0 refuses only an exactly singular J.
    pub det_threshold: f64,
}

/// A sampled joint reference and what it was built from.
#[derive(Debug, Clone, PartialEq)]
pub struct IkReference {
    /// The branch of the first sample (the solution nearest q0).
    pub branch: Branch,
    /// (t in s, new label) wherever the branch label changed along the path: the foot
    /// crossed under or over the femur joint (module docs), not a singularity.
    pub branch_changes: Vec<(f64, Branch)>,
    /// Sample k at t = k·dt: q_ref (rad), q̇_ref (rad/s), q̈_ref (rad/s²).
    pub targets: Vec<JointTarget<3>>,
    /// Smallest |det J| along the reference, m³.
    pub min_abs_det: f64,
    /// When it occurred, s.
    pub min_abs_det_t: f64,
    /// |q_ref(0) − q0| (joint distance on the circle, rad): 0 when the path starts at the
    /// start configuration's foot.
    pub start_offset: f64,
}

/// What went wrong at one instant of the path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PathProblem {
    /// The closed form has no solution (out of reach, non-finite target).
    #[error("{0}")]
    Ik(IkError),
    /// J is singular or nearly so: |det J| < threshold.
    #[error(
        "near a singularity: |det J| = {abs_det:e} m^3 < threshold {threshold:e} m^3 (nearest locus: {})",
        locus.as_str()
    )]
    NearSingular {
        /// |det J| at the solution, m³.
        abs_det: f64,
        /// The threshold, m³.
        threshold: f64,
        /// The singular locus the solution is nearer to (relative to its "near" tolerance).
        locus: Locus,
    },
    /// The solution nearest the previous sample is outside a joint's limits.
    #[error("joint {} = {value} rad is outside its limit {bound} rad", joint + 1)]
    OutsideLimits {
        /// 0-based joint index.
        joint: usize,
        /// The (continuous) value, rad.
        value: f64,
        /// The violated bound, rad.
        bound: f64,
    },
    /// The solution nearest the previous sample lies across a singular locus from it
    /// (sin a3 or ρ changed sign): the path went through a singularity between samples.
    #[error(
        "the nearest IK solution lies across the singular locus {} from the previous sample: the path went through a singularity between two samples (try a smaller dt or a larger det threshold)",
        locus.as_str()
    )]
    CrossedLocus {
        /// The locus crossed.
        locus: Locus,
    },
}

/// Why no reference could be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IkReferenceError {
    /// The command is not a foot path.
    #[error("the IK reference needs a foot path (a line or an ellipse); a {kind} command gives only velocities")]
    NotAFootPath {
        /// [`Command::kind`] of the command given.
        kind: &'static str,
    },
    /// The leg does not have the report's structure.
    #[error(
        "the IK reference needs the closed-form IK: the leg must have the report's structure (docs/conventions.md)"
    )]
    NoClosedForm,
    /// Bad settings or start.
    #[error("IK reference setting {field} = {value} must be {requirement}")]
    Setting {
        /// Field name.
        field: &'static str,
        /// Value found.
        value: f64,
        /// The accepted range in words.
        requirement: &'static str,
    },
    /// The path fails at one instant.
    #[error(
        "at t = {t} s the foot target ({}, {}, {}) m cannot be followed: {reason}",
        target.x,
        target.y,
        target.z
    )]
    AtTime {
        /// Time of the failing sample, s.
        t: f64,
        /// x_d(t), m, frame 0.
        target: Vector3<f64>,
        /// What happened there.
        reason: PathProblem,
    },
}

/// J̇ q̇ of the report's leg at (q, q̇): the foot's acceleration when q̈ = 0, m/s²
/// (module docs).
///
/// ```
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let (q, qd) = (Vector3::new(0.3, 0.4, -1.2), Vector3::new(1.0, -0.5, 0.8));
/// // central differences of J(q + s q̇) q̇ in s
/// let h = 1e-6;
/// let fd = (g.position_jacobian(&(q + qd * h)) - g.position_jacobian(&(q - qd * h))) * qd / (2.0 * h);
/// assert!((hexabot::ik::reference::jacobian_rate_times_rate(&g, &q, &qd) - fd).norm() < 1e-8);
/// ```
pub fn jacobian_rate_times_rate(g: &LegGeometry, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
    let (a1, a2, a3) = (q.x + g.offsets[0], q.y + g.offsets[1], q.z + g.offsets[2]);
    let ([s1, s2, s23], [c1, c2, c23]) = crate::kernels::trig::sin_cos3([a1, a2, a2 + a3]);
    let (w1, w2, w23) = (qd.x, qd.y, qd.y + qd.z);
    let rho = g.l1 + g.l2 * c2 + g.l3 * c23; // foot's distance from the coxa axis
    let rho_dot = -g.l2 * s2 * w2 - g.l3 * s23 * w23;
    let rho_dd = -g.l2 * c2 * w2 * w2 - g.l3 * c23 * w23 * w23; // at q̈ = 0
    let z_dd = -g.l2 * s2 * w2 * w2 - g.l3 * s23 * w23 * w23;
    Vector3::new(
        -c1 * rho * w1 * w1 - 2.0 * s1 * rho_dot * w1 + c1 * rho_dd,
        -s1 * rho * w1 * w1 + 2.0 * c1 * rho_dot * w1 + s1 * rho_dd,
        z_dd,
    )
}

/// What `q_prev` of [`reference_at`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seed {
    /// The start configuration: the nearest solution is taken, on whichever branch.
    Start,
    /// The previous sample: the nearest solution must be on the same side of both
    /// singular loci (same signs of sin a3 and ρ), else [`PathProblem::CrossedLocus`].
    PreviousSample,
}

/// One sample of the reference: the closed-form solution nearest `q_prev` (rad) for the
/// target (`position`, m; `velocity`, m/s; `acceleration`, m/s²; frame 0), with its branch
/// label and |det J| (m³).
///
/// ```
/// use hexabot::ik::reference::{reference_at, Seed};
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let q = Vector3::new(0.5, 0.35, -1.9);
/// let (target, branch, _) = reference_at(&g, &[None; 3], &g.foot_position(&q), &Vector3::new(0.01, 0.0, 0.0),
///     &Vector3::zeros(), &q, Seed::Start, 1e-7).unwrap();
/// assert!((target.q - q).norm() < 1e-9);
/// assert!((g.position_jacobian(&q) * target.qd - Vector3::new(0.01, 0.0, 0.0)).norm() < 1e-12);
/// assert_eq!(branch.as_str(), "front_knee_up");
/// ```
#[allow(clippy::too_many_arguments)]
pub fn reference_at(
    g: &LegGeometry,
    limits: &[Option<JointLimits>; 3],
    position: &Vector3<f64>,
    velocity: &Vector3<f64>,
    acceleration: &Vector3<f64>,
    q_prev: &Vector3<f64>,
    seed: Seed,
    det_threshold: f64,
) -> Result<(JointTarget<3>, Branch, f64), PathProblem> {
    // the closed-form solution nearest the previous sample in joint distance on the
    // circle, whatever its limits (a far in-limits branch would be a jump, not a path)
    let set = solve_all(g, limits, position, q_prev.x).map_err(PathProblem::Ik)?;
    let dist = |q: &Vector3<f64>| (0..3).map(|j| math::powi(wrap_angle(q[j] - q_prev[j]), 2)).sum::<f64>();
    let mut best = &set.as_slice()[0];
    for s in &set.as_slice()[1..] {
        if dist(&s.q) < dist(&best.q) {
            best = s;
        }
    }
    if seed == Seed::PreviousSample {
        // the four solution families are separated by the loci sin a3 = 0 and ρ = 0
        let s3 = |q: &Vector3<f64>| math::sin(q.z + g.offsets[2]);
        if s3(&best.q) * s3(q_prev) < 0.0 {
            return Err(PathProblem::CrossedLocus {
                locus: Locus::KneeStraightOrFolded,
            });
        }
        if g.rho(&best.q) * g.rho(q_prev) < 0.0 {
            return Err(PathProblem::CrossedLocus {
                locus: Locus::FootOnCoxaAxis,
            });
        }
    }
    if let Some(v) = best.binding_limit {
        return Err(PathProblem::OutsideLimits {
            joint: v.joint,
            value: v.value,
            bound: v.bound,
        });
    }
    // continuous: the representative mod 2π nearest the previous sample, unless that
    // leaves a joint's limits (then the in-limits value solve_all chose is kept)
    let mut q = best.q;
    for j in 0..3 {
        let unwrapped = q_prev[j] + wrap_angle(best.q[j] - q_prev[j]);
        if limits[j].is_none_or(|l| l.contains(unwrapped)) {
            q[j] = unwrapped;
        }
    }
    // J⁻¹ only when |det J| is at or above the threshold
    let kin = g.kinematics(&q); // J (m/rad) and det J (m³) from one evaluation of the trig
    let jac: Matrix3<f64> = kin.jacobian;
    let abs_det = kin.det.abs();
    let singular = |abs_det: f64| {
        let tol = Tolerance::default();
        let [knee, coxa] = loci_distances(g, &q, &tol);
        let locus = if knee.distance / tol.knee_angle <= coxa.distance / tol.coxa_distance {
            knee.locus
        } else {
            coxa.locus
        };
        PathProblem::NearSingular {
            abs_det,
            threshold: det_threshold,
            locus,
        }
    };
    if abs_det < det_threshold || abs_det == 0.0 {
        return Err(singular(abs_det));
    }
    // the 3×3 inverse by cofactors (nalgebra's closed form for 3×3), once for both solves
    let Some(inv) = jac.try_inverse() else {
        return Err(singular(abs_det));
    };
    let qd = inv * velocity;
    let qdd = inv * (acceleration - jacobian_rate_times_rate(g, &q, &qd));
    if !(qd.iter().chain(qdd.iter()).all(|v| v.is_finite())) {
        return Err(singular(abs_det));
    }
    Ok((JointTarget { q, qd, qdd }, best.branch, abs_det))
}

/// The joint reference of a foot path, sampled every `settings.dt` from t = 0.
///
/// The path starts from the foot at `q0` (rad; the `start` of [`Command::target`]), and
/// the first sample's branch is the one nearest `q0`. Errors: [`IkReferenceError`].
///
/// ```
/// use hexabot::control::command::{Command, Plane};
/// use hexabot::ik::reference::{ik_reference, IkReferenceSettings};
/// use nalgebra::Vector3;
/// let leg = hexabot::LegModel::seed_default();
/// let q0 = Vector3::new(30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians());
/// let start = hexabot::kinematics::fk::foot_position(&leg, q0.as_slice()).unwrap();
/// let step = Command::Ellipse { centre: start - Vector3::new(0.04, 0.0, 0.0), radii: [0.04, 0.02], plane: Plane::Xz, period: 2.0 };
/// let settings = IkReferenceSettings { dt: 1e-3, samples: 2001, det_threshold: 1e-4 };
/// let r = ik_reference(&leg, &step, &q0, &settings).unwrap();
/// assert_eq!(r.branch.as_str(), "front_knee_up"); // the seed start: hip forward, knee above
/// assert!((r.targets[0].q - q0).norm() < 1e-9); // the ellipse starts at the foot
/// ```
pub fn ik_reference(
    model: &LegModel,
    command: &Command,
    q0: &Vector3<f64>,
    settings: &IkReferenceSettings,
) -> Result<IkReference, IkReferenceError> {
    if let Command::Velocity(_) = command {
        return Err(IkReferenceError::NotAFootPath { kind: command.kind() });
    }
    let g = model.geometry().ok_or(IkReferenceError::NoClosedForm)?;
    let IkReferenceSettings {
        dt,
        samples,
        det_threshold,
    } = *settings;
    let setting = |field, value, requirement| IkReferenceError::Setting {
        field,
        value,
        requirement,
    };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(setting("dt", dt, "a finite number > 0 (s)"));
    }
    if samples == 0 {
        return Err(setting("samples", 0.0, "at least 1"));
    }
    if !(det_threshold.is_finite() && det_threshold >= 0.0) {
        return Err(setting("det_threshold", det_threshold, "a finite number >= 0 (m^3)"));
    }
    for (j, v) in q0.iter().enumerate() {
        if !v.is_finite() {
            return Err(setting(["q0[1]", "q0[2]", "q0[3]"][j], *v, "a finite number (rad)"));
        }
    }
    let limits = limits3(model);
    let start = g.foot_position(q0);
    let mut targets = Vec::with_capacity(samples);
    let mut branch: Option<Branch> = None; // the current label
    let mut first_branch: Option<Branch> = None;
    let mut branch_changes = Vec::new();
    let mut q_prev = *q0;
    let (mut min_abs_det, mut min_abs_det_t) = (f64::INFINITY, 0.0);
    for k in 0..samples {
        let t = k as f64 * dt;
        let x = command.target(&start, t);
        let a = command.acceleration(&start, t);
        let seed = if k == 0 { Seed::Start } else { Seed::PreviousSample };
        let (target, b, abs_det) = reference_at(g, &limits, &x.position, &x.velocity, &a, &q_prev, seed, det_threshold)
            .map_err(|reason| IkReferenceError::AtTime {
                t,
                target: x.position,
                reason,
            })?;
        match branch {
            None => {
                branch = Some(b);
                first_branch = Some(b);
            }
            Some(last) if last != b => {
                branch_changes.push((t, b));
                branch = Some(b);
            }
            Some(_) => {}
        }
        if abs_det < min_abs_det {
            (min_abs_det, min_abs_det_t) = (abs_det, t);
        }
        q_prev = target.q;
        targets.push(target);
    }
    let start_offset = math::sqrt(
        (0..3)
            .map(|j| math::powi(wrap_angle(targets[0].q[j] - q0[j]), 2))
            .sum::<f64>(),
    );
    Ok(IkReference {
        branch: first_branch.unwrap_or(Branch::ALL[0]),
        branch_changes,
        targets,
        min_abs_det,
        min_abs_det_t,
        start_offset,
    })
}
