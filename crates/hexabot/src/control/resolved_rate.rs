//! Resolved-rate motion control of the foot: joint rates q̇ from a commanded foot
//! velocity, with a policy for what to do near a singularity.
//!
//! Controllers ([`Controller`]), with v the task velocity they resolve (m/s):
//!
//! * open loop, the seed's: v = ẋ_d, q̇ = J⁻¹ v;
//! * closed loop: v = ẋ_d + K (x_d − x), q̇ = J⁻¹ v, so the foot does not drift;
//! * damped least squares: q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ v with v as in closed loop.
//!
//! J⁻¹v is solved robustly ([`solve`]): Cramer's rule with the determinant already at
//! hand (the 3×3 adjugate), unless |det J| ≤ [`PIVOT_RTOL`]·‖J‖_F³, where J counts as
//! numerically singular and the minimum-norm least-squares solution J⁺v (SVD, singular
//! values below `PIVOT_RTOL·σ_max` dropped) is used instead, and reported. So q̇ is
//! always finite.
//!
//! Near a singularity — |det J| below the threshold, or σ_min below its optional
//! threshold — the [`SingularityPolicy`] acts. With r ∈ [0, 1) the closeness ratio
//! (the smaller of |det J|/det_threshold and σ_min/σ_threshold):
//!
//! * `None`: nothing (the seed's behaviour);
//! * `Stop`: the simulation halts the leg (q̇ = 0) from the first near-singular sample on;
//! * `Damp`: damped least squares with λ² = λ_max² (1 − r²) (Nakamura's variable damping),
//!   zero outside the threshold;
//! * `Scale`: when the resolved motion would decrease |det J| (rate ḋ = d|det J|/dt < 0
//!   along q̇), v and q̇ are scaled by s = min(1, a/|ḋ|), with the allowed rate of
//!   approach a = |det J|·max(2r − 1, 0) / (τ r (1 − r)), τ the `approach_time`. For a
//!   det-based r this is a = 2(|det J| − c/2)/(τ(1 − r)), c the threshold: |det J| settles
//!   exponentially (time constant ≥ τ/4) onto half the threshold and never goes below,
//!   and a → ∞ at the threshold, so s → 1 there (no jump). Motion away from the
//!   singularity goes at full speed. Explicit Euler needs dt ≪ τ/4.
//!
//! Finally an optional joint-rate limit scales q̇ uniformly (keeping its direction) so
//! that max |q̇_i| ≤ limit.

use crate::control::command::Target;
use crate::kinematics::conditioning::{det_gradient, leg_sigma_min};
use crate::kinematics::geometry::Kinematics;
use crate::math;
use crate::LegGeometry;
use nalgebra::{Matrix3, Vector3};

/// Below this |det J| / ‖J‖_F³ (and for singular values below this fraction of σ_max)
/// J counts as numerically singular; the same relative size as
/// [`jacobian::RANK_RTOL`](crate::kinematics::jacobian::RANK_RTOL).
pub const PIVOT_RTOL: f64 = 1e-9;

/// How the commanded foot velocity becomes a task velocity to resolve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Controller {
    /// The seed's: q̇ = J⁻¹ ẋ_d.
    #[default]
    OpenLoop,
    /// q̇ = J⁻¹ (ẋ_d + K (x_d − x)).
    ClosedLoop {
        /// Position gain K, 1/s (≥ 0).
        gain: f64,
    },
    /// q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ (ẋ_d + K (x_d − x)).
    DampedLeastSquares {
        /// Damping λ, m/rad (≥ 0).
        damping: f64,
        /// Position gain K, 1/s (≥ 0).
        gain: f64,
    },
}

impl Controller {
    /// Stable identifier: `open_loop`, `closed_loop`, `damped_least_squares`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Controller::OpenLoop => "open_loop",
            Controller::ClosedLoop { .. } => "closed_loop",
            Controller::DampedLeastSquares { .. } => "damped_least_squares",
        }
    }
}

/// What to do when the leg comes near a singularity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SingularityPolicy {
    /// Nothing: resolve as if regular (the seed's behaviour).
    #[default]
    None,
    /// Halt the leg from the first near-singular sample to the end of the run.
    Stop,
    /// Damped least squares with variable damping up to `max_damping` (m/rad).
    Damp {
        /// λ_max, m/rad (> 0).
        max_damping: f64,
    },
    /// Slow the task velocity down while the motion approaches the singularity.
    Scale {
        /// τ, s (> 0): the time scale on which |det J| settles onto half the threshold.
        approach_time: f64,
    },
}

impl SingularityPolicy {
    /// Stable identifier: `none`, `stop`, `damp`, `scale`.
    pub fn as_str(&self) -> &'static str {
        match self {
            SingularityPolicy::None => "none",
            SingularityPolicy::Stop => "stop",
            SingularityPolicy::Damp { .. } => "damp",
            SingularityPolicy::Scale { .. } => "scale",
        }
    }
}

/// Where "near a singularity" begins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Threshold {
    /// Near when |det J| < this, m³ (≥ 0).
    pub det: f64,
    /// Also near when σ_min(J) < this, m/rad (optional, ≥ 0).
    pub sigma_min: Option<f64>,
}

/// Everything that turns a target into joint rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateControl {
    /// The controller.
    pub controller: Controller,
    /// The singularity policy.
    pub policy: SingularityPolicy,
    /// Where the policy acts.
    pub threshold: Threshold,
    /// Largest allowed |q̇_i|, rad/s (optional, > 0).
    pub max_joint_rate: Option<f64>,
}

/// How J⁻¹v was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Solve {
    /// Regular: Cramer's rule (3×3 adjugate over det J).
    Regular,
    /// Damped least squares (Cholesky of J Jᵀ + λ² I).
    Damped,
    /// J numerically singular: minimum-norm least squares J⁺v.
    PseudoInverse,
}

/// The joint rates of one evaluation and what the controller did to get them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// q̇, rad/s.
    pub qd: Vector3<f64>,
    /// Task velocity resolved (after the policy's scaling), m/s.
    pub task_velocity: Vector3<f64>,
    /// det J, m³.
    pub det: f64,
    /// σ_min(J), m/rad, when the threshold uses it (computed only then).
    pub sigma_min: Option<f64>,
    /// Below the threshold.
    pub near: bool,
    /// The solve used.
    pub solve: Solve,
    /// Task-velocity scale applied by the `scale` policy (1 when none).
    pub scale: f64,
    /// Damping λ used, m/rad (0 when none).
    pub damping: f64,
    /// The joint-rate limit scaled q̇ down.
    pub rate_limited: bool,
}

/// x = J⁻¹ v for a 3×3 `j` whose determinant `det` is known, robustly (module docs).
///
/// ```
/// use hexabot::control::resolved_rate::{solve, Solve};
/// use nalgebra::{Matrix3, Vector3};
/// let j = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0); // rank 2
/// let (x, how) = solve(&j, j.determinant(), &Vector3::new(1.0, 2.0, 3.0));
/// assert_eq!(how, Solve::PseudoInverse);
/// assert_eq!(x, Vector3::new(1.0, 2.0, 0.0)); // minimum norm, finite
/// ```
#[inline(always)]
pub fn solve(j: &Matrix3<f64>, det: f64, v: &Vector3<f64>) -> (Vector3<f64>, Solve) {
    // |det| > PIVOT_RTOL·‖J‖_F³, squared to save the square root.
    let norm2 = j.norm_squared();
    if det * det > PIVOT_RTOL * PIVOT_RTOL * norm2 * norm2 * norm2 && det.is_finite() {
        (cramer(j, det, v), Solve::Regular)
    } else {
        (pseudo_inverse_solve(j, v), Solve::PseudoInverse)
    }
}

/// Cramer's rule, x_i = det(J with column i replaced by v) / det J.
#[inline(always)]
fn cramer(j: &Matrix3<f64>, det: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (c0, c1, c2) = (j.column(0), j.column(1), j.column(2));
    let inv = 1.0 / det;
    Vector3::new(
        v.dot(&c1.cross(&c2)) * inv,
        c0.dot(&v.cross(&c2)) * inv,
        c0.dot(&c1.cross(v)) * inv,
    )
}

/// [`solve`]'s pivot test with the leg's bound on ‖J‖_F² in place of the matrix's own,
/// as the floor `det²` must clear: PIVOT_RTOL²·b³ for b =
/// [`LegGeometry::jacobian_norm_squared_bound`], the product in `solve`'s order. A
/// property of the leg alone, so a loop over many evaluations works it out once
/// ([`joint_rates_with_floor`]).
#[inline(always)]
pub(crate) fn pivot_floor(g: &LegGeometry) -> f64 {
    let b = g.jacobian_norm_squared_bound();
    PIVOT_RTOL * PIVOT_RTOL * b * b * b
}

/// Does [`solve`]'s pivot test pass for every J of the leg whose [`pivot_floor`] is
/// `floor`? The same product with the bound in place of ‖J‖_F²: rounded products grow
/// with their factors, so when this holds, `solve`'s own test holds too.
#[inline(always)]
fn clearly_regular(det: f64, floor: f64) -> bool {
    det * det > floor && det.is_finite()
}

/// Minimum-norm least-squares solution J⁺v (SVD; singular values ≤ PIVOT_RTOL·σ_max dropped).
#[cold]
#[inline(never)]
fn pseudo_inverse_solve(j: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let svd = j.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Vector3::zeros();
    };
    let smax = svd.singular_values.max();
    let mut y = u.transpose() * v;
    for i in 0..3 {
        let s = svd.singular_values[i];
        y[i] = if s > PIVOT_RTOL * smax && s > 0.0 {
            y[i] / s
        } else {
            0.0
        };
    }
    vt.transpose() * y
}

/// Damped least squares Jᵀ (J Jᵀ + λ² I)⁻¹ v (λ in m/rad); falls back to J⁺v when the
/// system is not positive definite (λ = 0 at a singular J).
#[inline]
pub fn damped_solve(j: &Matrix3<f64>, damping: f64, v: &Vector3<f64>) -> (Vector3<f64>, Solve) {
    let a = j * j.transpose() + Matrix3::identity() * (damping * damping);
    match a.cholesky() {
        Some(ch) if damping > 0.0 => (j.transpose() * ch.solve(v), Solve::Damped),
        _ => {
            let det = j.determinant();
            solve(j, det, v)
        }
    }
}

/// Joint rates for the leg at `q` (rad) with its foot at `foot` (m) and Jacobian `j`
/// (m/rad, from [`LegGeometry::foot_and_jacobian`]), toward `target`. The `stop`
/// policy's halting is the simulation's job (it holds state); here `stop` resolves as
/// `none` does.
///
/// ```
/// use hexabot::control::command::Target;
/// use hexabot::control::resolved_rate::*;
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let q = Vector3::new(0.5, 0.35, -1.9);
/// let (foot, j) = g.foot_and_jacobian(&q);
/// let control = RateControl {
///     controller: Controller::OpenLoop,
///     policy: SingularityPolicy::None,
///     threshold: Threshold { det: 1e-4, sigma_min: None },
///     max_joint_rate: None,
/// };
/// let target = Target { position: foot, velocity: Vector3::new(0.07, 0.0, 0.0) };
/// let r = joint_rates(&g, &q, &foot, &j, &target, &control);
/// assert!((j * r.qd - target.velocity).norm() < 1e-12); // J q̇ = ẋ_d
/// ```
#[inline]
pub fn joint_rates(
    g: &LegGeometry,
    q: &Vector3<f64>,
    foot: &Vector3<f64>,
    j: &Matrix3<f64>,
    target: &Target,
    control: &RateControl,
) -> Rates {
    rates_of(g, q, foot, j, j.determinant(), target, control, pivot_floor(g))
}

/// [`joint_rates`] from a [`Kinematics`] evaluated at `q` (rad) by
/// [`LegGeometry::kinematics`]: det J comes from it instead of being recomputed (the
/// same value, so the same rates bit for bit).
///
/// ```
/// use hexabot::control::command::Target;
/// use hexabot::control::resolved_rate::*;
/// use nalgebra::Vector3;
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let q = Vector3::new(0.5, 0.35, -1.9);
/// let k = g.kinematics(&q);
/// let control = RateControl {
///     controller: Controller::OpenLoop,
///     policy: SingularityPolicy::None,
///     threshold: Threshold { det: 1e-4, sigma_min: Some(1e-3) },
///     max_joint_rate: None,
/// };
/// let target = Target { position: k.foot, velocity: Vector3::new(0.07, 0.0, 0.0) };
/// let r = joint_rates_with(&g, &q, &k, &target, &control);
/// assert_eq!(r, joint_rates(&g, &q, &k.foot, &k.jacobian, &target, &control));
/// ```
#[inline(always)]
pub fn joint_rates_with(
    g: &LegGeometry,
    q: &Vector3<f64>,
    kin: &Kinematics,
    target: &Target,
    control: &RateControl,
) -> Rates {
    joint_rates_with_floor(g, q, kin, target, control, pivot_floor(g))
}

/// [`joint_rates_with`] with the leg's [`pivot_floor`] worked out by the caller, once for
/// many evaluations (the same rates, bit for bit).
#[inline(always)]
pub(crate) fn joint_rates_with_floor(
    g: &LegGeometry,
    q: &Vector3<f64>,
    kin: &Kinematics,
    target: &Target,
    control: &RateControl,
    floor: f64,
) -> Rates {
    rates_of(g, q, &kin.foot, &kin.jacobian, kin.det, target, control, floor)
}

/// The result of a solve called out of line, kept apart from the inlined branches: without
/// this the optimiser lets every branch write its q̇ into the call's return slot on the
/// stack, and the regular solve's three scalar stores then feed a 16-byte reload, which
/// cannot be forwarded (a stall on the serial path between RK4's stages). Costs two moves
/// on the out-of-line branches only.
#[inline(always)]
fn out_of_line((qd, how): (Vector3<f64>, Solve)) -> (Vector3<f64>, Solve) {
    use core::hint::black_box;
    (Vector3::new(black_box(qd.x), black_box(qd.y), black_box(qd.z)), how)
}

/// The body of the `joint_rates` functions, for J = `j` with determinant `det` on the
/// leg `g` whose [`pivot_floor`] is `floor`.
#[allow(clippy::too_many_arguments)] // private; inlined into its callers
#[inline(always)]
fn rates_of(
    g: &LegGeometry,
    q: &Vector3<f64>,
    foot: &Vector3<f64>,
    j: &Matrix3<f64>,
    det: f64,
    target: &Target,
    control: &RateControl,
    floor: f64,
) -> Rates {
    let (gain, base_damping) = match control.controller {
        Controller::OpenLoop => (0.0, 0.0),
        Controller::ClosedLoop { gain } => (gain, 0.0),
        Controller::DampedLeastSquares { damping, gain } => (gain, damping),
    };
    let mut v = target.velocity;
    if gain != 0.0 {
        v += (target.position - foot) * gain;
    }
    // σ_min is cheap (no SVD, conditioning.rs) but only computed when the threshold uses it.
    let sigma_min = control.threshold.sigma_min.map(|_| leg_sigma_min(j));
    // Closeness ratio r ∈ [0, 1) below the threshold(s); 1 outside.
    let mut r = if det.abs() < control.threshold.det {
        det.abs() / control.threshold.det
    } else {
        1.0
    };
    if let (Some(s), Some(sigma)) = (control.threshold.sigma_min, sigma_min) {
        if sigma < s {
            r = r.min(sigma / s);
        }
    }
    let near = r < 1.0;
    let mut scale = 1.0;
    let mut damping = base_damping;
    let (mut qd, solve_used) = match control.policy {
        SingularityPolicy::Damp { max_damping } if near => {
            damping = math::sqrt(base_damping * base_damping + max_damping * max_damping * (1.0 - r * r));
            out_of_line(damped_solve(j, damping, &v))
        }
        _ if damping > 0.0 => out_of_line(damped_solve(j, damping, &v)),
        // [`solve`], its pivot test first against the leg's bound on ‖J‖_F² (no norm
        // to compute when that is conclusive, the same decision when it is)
        _ if clearly_regular(det, floor) => (cramer(j, det, &v), Solve::Regular),
        _ => out_of_line(solve(j, det, &v)),
    };
    if let (SingularityPolicy::Scale { approach_time }, true) = (control.policy, near) {
        // ḋ = d|det|/dt along the resolved motion; slow down only when it approaches.
        let ddet = det_gradient(g, q).dot(&qd) * det.signum();
        if ddet < 0.0 {
            let allowed = if r > 0.0 {
                det.abs() * (2.0 * r - 1.0).max(0.0) / (approach_time * r * (1.0 - r))
            // m³/s
            } else {
                0.0
            };
            scale = (allowed / -ddet).min(1.0);
            qd *= scale;
            v *= scale;
        }
    }
    let mut rate_limited = false;
    if let Some(limit) = control.max_joint_rate {
        let m = qd.amax();
        if m > limit {
            qd *= limit / m;
            rate_limited = true;
        }
    }
    Rates {
        qd,
        task_velocity: v,
        det,
        sigma_min,
        near,
        solve: solve_used,
        scale,
        damping,
        rate_limited,
    }
}
