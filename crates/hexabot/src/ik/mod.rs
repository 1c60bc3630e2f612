//! Inverse kinematics of the foot position: the closed form for the report's leg and
//! numeric solvers for any chain, behind one trait.
//!
//! * [`analytic::solve_all`] returns every closed-form solution of a leg with the
//!   report's structure (up to four: coxa [`Coxa::Front`] / [`Coxa::Back`], each with
//!   the knee [`Knee::Up`] / [`Knee::Down`]), tagged with its [`Branch`], its FK residual
//!   and its joint-limit status. A target outside the reach shell is
//!   [`IkError::Unreachable`] with the numbers; a target on the coxa axis is the singular
//!   case where q1 is free ([`analytic::SolutionSet::q1_free`]), solved for a q1 the
//!   caller gives.
//! * [`IkSolver`] is the common interface: [`Analytic`] (the closed-form branch nearest
//!   the seed), [`GradientDescent`] (the seed report's algorithm, figure 12),
//!   [`Newton`] (Newton–Raphson with J⁻¹ or the pseudo-inverse) and
//!   [`LevenbergMarquardt`] (damped least squares with adaptive damping). The numeric
//!   solvers work for any chain a [`LegModel`] describes, use the closed-form FK and
//!   Jacobian when the model has a [`LegGeometry`](crate::LegGeometry), keep every joint
//!   inside its inclusive limits (projection after each step), and report
//!   [`IkError::NotConverged`] with the residual and the iteration count.
//!
//! Units: targets and residuals in m, joint values in rad (revolute) or m (prismatic),
//! all in frame 0 (`docs/conventions.md`, "Inverse kinematics").

pub mod analytic;
pub mod gradient;
pub mod lm;
pub mod newton;
mod numeric;
pub mod reference;

pub use analytic::{solve_all, Analytic, BranchSolution, SolutionSet};
pub use gradient::GradientDescent;
pub use lm::LevenbergMarquardt;
pub use newton::Newton;

use crate::math;
use crate::model::domain::MAX_LENGTH;
use crate::model::error::ModelError;
use crate::model::{JointLimits, LegModel};
use alloc::vec::Vec;
use core::f64::consts::PI;
use nalgebra::Vector3;
use thiserror::Error;

/// Default position tolerance of the numeric solvers: 1e-9 m (1e-6 mm).
pub const DEFAULT_TOLERANCE_M: f64 = 1e-9;

/// Which way the coxa (hip, q1) turns the leg plane relative to the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Coxa {
    /// q1 = atan2(y, x) − theta1: the leg plane points at the target (rho ≥ 0).
    Front,
    /// q1 + π: the leg points away and reaches back over the coxa axis (rho ≤ 0).
    Back,
}

/// Where the knee (the joint between femur and tibia, q3) sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Knee {
    /// The knee is above (+z side of) the line from the femur joint to the foot.
    Up,
    /// The knee is below that line.
    Down,
}

/// A closed-form solution family: coxa side and knee side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Branch {
    /// Coxa side.
    pub coxa: Coxa,
    /// Knee side.
    pub knee: Knee,
}

impl Branch {
    /// The four branches in the order [`analytic::solve_all`] lists them.
    pub const ALL: [Branch; 4] = [
        Branch::new(Coxa::Front, Knee::Up),
        Branch::new(Coxa::Front, Knee::Down),
        Branch::new(Coxa::Back, Knee::Up),
        Branch::new(Coxa::Back, Knee::Down),
    ];

    /// A branch from its two sides.
    pub const fn new(coxa: Coxa, knee: Knee) -> Self {
        Branch { coxa, knee }
    }

    /// Stable identifier, as in JSON and CSV: `front_knee_up`, `front_knee_down`,
    /// `back_knee_up`, `back_knee_down`.
    ///
    /// ```
    /// use hexabot::ik::{Branch, Coxa, Knee};
    /// assert_eq!(Branch::new(Coxa::Back, Knee::Down).as_str(), "back_knee_down");
    /// ```
    pub fn as_str(self) -> &'static str {
        match (self.coxa, self.knee) {
            (Coxa::Front, Knee::Up) => "front_knee_up",
            (Coxa::Front, Knee::Down) => "front_knee_down",
            (Coxa::Back, Knee::Up) => "back_knee_up",
            (Coxa::Back, Knee::Down) => "back_knee_down",
        }
    }

    /// The branch a configuration of a leg with the report's structure lies on
    /// (conventions.md: knee up ⇔ −L2·L3·sin a3·sign(rho − L1) ≥ 0, coxa front ⇔ rho ≥ 0).
    ///
    /// ```
    /// use hexabot::ik::{Branch, Coxa, Knee};
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    /// let standing = nalgebra::Vector3::new(0.5, 0.35, -1.9);
    /// assert_eq!(Branch::of(&g, &standing), Branch::new(Coxa::Front, Knee::Up));
    /// ```
    pub fn of(g: &crate::LegGeometry, q: &Vector3<f64>) -> Branch {
        let rho = g.rho(q);
        let a3 = q.z + g.offsets[2];
        let u = rho - g.l1; // foot's coordinate along the leg plane's x from the femur joint
        let side = if u >= 0.0 { 1.0 } else { -1.0 };
        let up = -(g.l2 * g.l3) * math::sin(a3) * side >= 0.0;
        Branch {
            coxa: if rho >= 0.0 { Coxa::Front } else { Coxa::Back },
            knee: if up { Knee::Up } else { Knee::Down },
        }
    }
}

impl core::fmt::Display for Branch {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Coxa {
    /// `front` or `back`.
    pub fn as_str(self) -> &'static str {
        match self {
            Coxa::Front => "front",
            Coxa::Back => "back",
        }
    }
}

/// Which side of a joint's range a value violates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LimitSide {
    /// Below the lower limit.
    Lower,
    /// Above the upper limit.
    Upper,
}

/// The first joint (in joint order) whose inclusive limits a solution violates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitViolation {
    /// 0-based joint index.
    pub joint: usize,
    /// The side that binds (for a revolute joint, the bound nearer on the circle).
    pub side: LimitSide,
    /// The solution's value, rad (revolute) or m (prismatic).
    pub value: f64,
    /// The bound it violates, same unit.
    pub bound: f64,
}

/// One solution of a solver behind [`IkSolver`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Joint values, rad (revolute) or m (prismatic), one per joint. Revolute joints
    /// without limits are wrapped into (−π, π].
    pub q: Vec<f64>,
    /// The closed-form branch the solution lies on, when the model has the report's structure.
    pub branch: Option<Branch>,
    /// ‖FK(q) − target‖, m.
    pub residual: f64,
    /// All joints inside their inclusive limits.
    pub within_limits: bool,
    /// The first violated limit, when not within limits.
    pub binding_limit: Option<LimitViolation>,
    /// Iterations the solver took (0 for the closed form).
    pub iterations: usize,
}

/// Why inverse kinematics found no solution. Lengths in m.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IkError {
    /// The target lies outside the reach shell of every coxa branch: its distance from
    /// the femur joint is outside `[min_reach, max_reach] = [|L2 − L3|, L2 + L3]`.
    #[error(
        "target out of reach: its distance from the femur joint is {distance} m ({} coxa branch, the nearest to the reach shell), outside [{min_reach}, {max_reach}] m = [|L2 - L3|, L2 + L3]",
        coxa.as_str()
    )]
    Unreachable {
        /// Distance from the femur joint to the target on the branch nearest the shell, m.
        distance: f64,
        /// |L2 − L3|, m.
        min_reach: f64,
        /// L2 + L3, m.
        max_reach: f64,
        /// The coxa branch `distance` belongs to.
        coxa: Coxa,
    },
    /// A numeric solver stopped without reaching its tolerance.
    #[error("not converged: residual {residual} m after {iterations} iterations (tolerance {tolerance} m)")]
    NotConverged {
        /// ‖FK(q) − target‖ at the best configuration found, m.
        residual: f64,
        /// Iterations taken.
        iterations: usize,
        /// The tolerance asked for, m.
        tolerance: f64,
        /// The best configuration found (inside the limits).
        q: Vec<f64>,
    },
    /// No closed-form solution lies within the joint limits.
    #[error(
        "no solution within the joint limits: the nearest branch ({branch}) has joint {} = {} outside its bound {}",
        violation.joint + 1,
        violation.value,
        violation.bound
    )]
    OutsideLimits {
        /// The branch nearest the seed.
        branch: Branch,
        /// Its first violated limit.
        violation: LimitViolation,
    },
    /// A target coordinate is NaN or infinite.
    #[error("target coordinate {axis} = {value} is not a finite number")]
    NonFiniteTarget {
        /// `x`, `y` or `z`.
        axis: char,
        /// The value found.
        value: f64,
    },
    /// A target coordinate is finite but beyond the numeric domain
    /// ([`MAX_LENGTH`]).
    #[error("target coordinate {axis} = {value:e} m is beyond the numeric domain |{axis}| ≤ {bound:e} m")]
    TargetOutOfDomain {
        /// `x`, `y` or `z`.
        axis: char,
        /// The value found, m.
        value: f64,
        /// The bound, m.
        bound: f64,
    },
    /// The closed form needs a leg with the report's structure and nonzero L2, L3.
    #[error("no closed form for this chain: {reason}; use a numeric solver")]
    NoClosedForm {
        /// What is missing.
        reason: &'static str,
    },
    /// A solver option is out of its range.
    #[error("solver option {name} = {value} is invalid: {expected}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range in words.
        expected: &'static str,
    },
    /// The seed does not fit the model (count, finiteness).
    #[error("seed: {0}")]
    Seed(#[from] ModelError),
}

/// A solver of the position inverse kinematics: joint values that put the foot at
/// `target_in_base` (m, frame 0), starting from (or choosing the solution nearest to)
/// `seed` (rad or m, one value per joint).
///
/// ```
/// use hexabot::ik::{IkSolver, LevenbergMarquardt};
/// use hexabot::{kinematics::fk, LegModel};
/// let leg = LegModel::seed_default();
/// let target = fk::foot_position(&leg, &[0.4, 0.1, -1.5]).unwrap();
/// let seed = [30f64.to_radians(), 20f64.to_radians(), -110f64.to_radians()];
/// let sol = LevenbergMarquardt::default().solve(&leg, &target, &seed).unwrap();
/// assert!(sol.residual < 1e-9);
/// ```
pub trait IkSolver {
    /// Short stable name: `analytic`, `gradient`, `newton`, `lm`.
    fn name(&self) -> &'static str;
    /// Solve for one configuration.
    fn solve(&self, model: &LegModel, target_in_base: &Vector3<f64>, seed: &[f64]) -> Result<IkSolution, IkError>;
}

/// The joint limits of the first three joints of a model (for the closed form).
pub fn limits3(model: &LegModel) -> [Option<JointLimits>; 3] {
    let l = |j: usize| (j < model.dof()).then(|| model.joint(j).limits).flatten();
    [l(0), l(1), l(2)]
}

/// Check a target of an iterative solver: finite coordinates within the numeric domain
/// ([`MAX_LENGTH`](crate::model::domain::MAX_LENGTH) m), so that residuals and
/// their squares stay finite.
#[inline(always)]
pub(crate) fn check_target(target: &Vector3<f64>) -> Result<(), IkError> {
    // one branch on the hot path (a comparison with NaN is false); the error with its
    // axis is built out of line
    const B: f64 = MAX_LENGTH;
    if (target.x.abs() <= B) & (target.y.abs() <= B) & (target.z.abs() <= B) {
        return Ok(());
    }
    target_outside_domain(target)
}

/// Check a target of the closed form: finite coordinates (any size: a far target is
/// [`IkError::Unreachable`] with its distance computed without overflow).
#[inline(always)]
pub(crate) fn check_target_finite(target: &Vector3<f64>) -> Result<(), IkError> {
    // one test on the hot path (x·0 is 0 for finite x, NaN for ±inf and NaN)
    if target.x * 0.0 + target.y * 0.0 + target.z * 0.0 == 0.0 {
        return Ok(());
    }
    target_outside_domain(target)
}

#[cold]
#[inline(never)]
fn target_outside_domain(target: &Vector3<f64>) -> Result<(), IkError> {
    for (axis, value) in [('x', target.x), ('y', target.y), ('z', target.z)] {
        if !value.is_finite() {
            return Err(IkError::NonFiniteTarget { axis, value });
        }
        if value.abs() > MAX_LENGTH {
            return Err(IkError::TargetOutOfDomain {
                axis,
                value,
                bound: MAX_LENGTH,
            });
        }
    }
    Ok(())
}

/// Wrap an angle into (−π, π].
#[inline(always)]
pub(crate) fn wrap_angle(a: f64) -> f64 {
    const TAU: f64 = 2.0 * PI;
    if a > -PI && a <= PI {
        return a;
    }
    if a > PI && a <= 3.0 * PI {
        return a - TAU;
    }
    if a > -3.0 * PI && a <= -PI {
        return a + TAU;
    }
    let w = a - TAU * math::round(a / TAU);
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// For a revolute value, the representative mod 2π inside `lim` if there is one;
/// otherwise the value and the violated side (the bound nearer on the circle).
#[inline]
pub(crate) fn fit_revolute(value: f64, lim: &JointLimits) -> Result<f64, (LimitSide, f64)> {
    const TAU: f64 = 2.0 * PI;
    if lim.contains(value) {
        return Ok(value);
    }
    // the smallest representative ≥ lower
    let k = math::ceil((lim.lower - value) / TAU);
    let v = value + k * TAU;
    if lim.contains(v) {
        return Ok(v);
    }
    // circular distances to the two bounds
    let below = math::rem_euclid(lim.lower - value, TAU); // turning up to reach lower
    let above = math::rem_euclid(value - lim.upper, TAU); // turning down to reach upper
    if below <= above {
        Err((LimitSide::Lower, lim.lower))
    } else {
        Err((LimitSide::Upper, lim.upper))
    }
}
