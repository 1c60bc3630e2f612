//! Closed-form inverse kinematics of the report's three-revolute leg: every branch.
//!
//! With a_i = q_i + theta_i and the target (x, y, z) in frame 0 (derivation in
//! `docs/conventions.md`, "Inverse kinematics"):
//!
//! ```text
//! coxa:   a1 = atan2(y, x)  (front, rho = +hypot(x, y))   or  a1 + π  (back, rho = −hypot(x, y))
//! plane:  u = rho − L1,  h = z − r0,  D² = u² + h²        (foot seen from the femur joint)
//! knee:   c3 = (D² − L2² − L3²) / (2 L2 L3),  s3 = ±sqrt(1 − c3²),  a3 = atan2(s3, c3)
//! femur:  k1 = L2 + L3 c3,  k2 = L3 s3,  a2 = atan2(k1 h − k2 u, k1 u + k2 h)
//! ```
//!
//! The knee's cosine and sine come algebraically from the law of cosines, so a target
//! costs one square root for hypot(x, y), one per coxa branch for s3 and seven
//! arctangents ([`trig::atan2`](crate::kernels::trig::atan2), a few ulp from std); the two knee
//! branches share c3 and |s3| and differ in the sign of s3. A coxa branch reaches the
//! target when D ∈ [|L2 − L3|, L2 + L3] (to `REACH_RTOL`); on the shell the two knee
//! branches coincide and are listed once. A target exactly on the coxa axis (x = y = 0)
//! leaves q1 free: the caller's q1 is used and [`SolutionSet::q1_free`] is set.

use super::{
    check_target_finite, fit_revolute, limits3, wrap_angle, Branch, Coxa, IkError, IkSolution, IkSolver, Knee,
};
use super::{LimitSide, LimitViolation};
use crate::kinematics::geometry::LegGeometry;
use crate::math;
use crate::model::{JointLimits, LegModel};
use core::f64::consts::PI;
use nalgebra::Vector3;

/// Relative tolerance of the reach test: a target within `REACH_RTOL · (|L2| + |L3|)` of
/// the shell is put on it (the rounding of D² is ~1e-16 relative; 1e-12 leaves margin
/// and is far below any physical tolerance: 0.23 nm on the default leg).
pub const REACH_RTOL: f64 = 1e-12;

/// One closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchSolution {
    /// Joint values (q1, q2, q3), rad: wrapped into (−π, π], or the representative mod 2π
    /// inside the joint's limits when there is one.
    pub q: Vector3<f64>,
    /// Coxa and knee side.
    pub branch: Branch,
    /// ‖FK(q) − target‖, m. Evaluated in closed form from the sines and cosines the
    /// solution was built from (|D − sqrt(k1² + k2²)|, nonzero only when the target was
    /// put on the reach shell); `tests/ik.rs` checks std FK of `q` against the target.
    pub residual: f64,
    /// Every joint inside its inclusive limits.
    pub within_limits: bool,
    /// The first violated limit, when not within limits.
    pub binding_limit: Option<LimitViolation>,
}

/// All closed-form solutions of one target, in the order of [`Branch::ALL`] (branches
/// that do not reach, and duplicate knee branches on the shell, left out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionSet {
    solutions: [BranchSolution; 4],
    len: usize,
    /// The target is on the coxa axis (x = y = 0): q1 is free and was set to the caller's value.
    pub q1_free: bool,
}

impl SolutionSet {
    /// The solutions, 1 to 4.
    pub fn as_slice(&self) -> &[BranchSolution] {
        &self.solutions[..self.len]
    }

    /// Number of solutions (1 to 4).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a set holds at least one solution.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The solution of a branch, if it reaches the target.
    pub fn get(&self, branch: Branch) -> Option<&BranchSolution> {
        self.as_slice().iter().find(|s| s.branch == branch)
    }

    /// The solution nearest `q` (joint distance on the circle), preferring those within limits.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
    /// let q = Vector3::new(0.5, 0.35, -1.9);
    /// let set = hexabot::ik::solve_all(&g, &[None; 3], &g.foot_position(&q), 0.0).unwrap();
    /// assert!((set.nearest(&q).q - q).norm() < 1e-9);
    /// ```
    pub fn nearest(&self, q: &Vector3<f64>) -> &BranchSolution {
        let dist = |s: &BranchSolution| -> f64 { (0..3).map(|i| math::powi(wrap_angle(s.q[i] - q[i]), 2)).sum() };
        let mut best = &self.solutions[0];
        for s in &self.solutions[1..self.len] {
            let better_limits = s.within_limits && !best.within_limits;
            let same_limits = s.within_limits == best.within_limits;
            if better_limits || (same_limits && dist(s) < dist(best)) {
                best = s;
            }
        }
        best
    }

    fn push(&mut self, s: BranchSolution) {
        self.solutions[self.len] = s;
        self.len += 1;
    }
}

/// Every closed-form solution for the foot at `target_in_base` (m, frame 0).
///
/// `limits` are the three joints' inclusive limits (rad; [`limits3`] reads them from a
/// model); `q1_if_free` (rad) is used for q1 when the target is on the coxa axis.
/// Errors: [`IkError::Unreachable`] when no coxa branch reaches (with the distance from
/// the femur joint and the reach range), [`IkError::NonFiniteTarget`], and
/// [`IkError::NoClosedForm`] when L2 or L3 is zero.
///
/// ```
/// use nalgebra::Vector3;
/// use hexabot::ik::{solve_all, Branch, Coxa, Knee, IkError};
/// let g = hexabot::LegGeometry::new(0.02, 0.05, 0.09, 0.14);
/// let set = solve_all(&g, &[None; 3], &Vector3::new(0.15, 0.05, -0.08), 0.0).unwrap();
/// assert_eq!(set.len(), 2); // the back branches are out of reach
/// for s in set.as_slice() {
///     assert!((g.foot_position(&s.q) - Vector3::new(0.15, 0.05, -0.08)).norm() < 1e-12);
/// }
/// let far = solve_all(&g, &[None; 3], &Vector3::new(0.4, 0.0, 0.0), 0.0);
/// assert!(matches!(far, Err(IkError::Unreachable { max_reach, .. }) if max_reach == 0.23));
/// ```
#[inline]
pub fn solve_all(
    geometry: &LegGeometry,
    limits: &[Option<JointLimits>; 3],
    target_in_base: &Vector3<f64>,
    q1_if_free: f64,
) -> Result<SolutionSet, IkError> {
    // one dispatch per call, so the eight arctangent lanes run side by side in wide registers
    crate::kernels::dispatch::dispatch_serial!(solve_all_body(geometry, limits, target_in_base, q1_if_free))
}

#[inline(always)]
fn solve_all_body(
    geometry: &LegGeometry,
    limits: &[Option<JointLimits>; 3],
    target_in_base: &Vector3<f64>,
    q1_if_free: f64,
) -> Result<SolutionSet, IkError> {
    let g = geometry;
    check_target_finite(target_in_base)?;
    if g.l2 == 0.0 || g.l3 == 0.0 {
        return Err(IkError::NoClosedForm {
            reason: "L2 or L3 is zero, so the knee angle is free",
        });
    }
    let (x, y, z) = (target_in_base.x, target_in_base.y, target_in_base.z);
    let [t1, t2, t3] = g.offsets;
    let h = z - g.r0; // target height above the femur joint's plane
    let rxy = math::sqrt(x * x + y * y); // distance from the coxa axis
    let q1_free = rxy == 0.0;
    let (a_abs, b_abs) = (g.l2.abs(), g.l3.abs());
    let (min_reach, max_reach) = ((a_abs - b_abs).abs(), a_abs + b_abs);
    let slack = REACH_RTOL * max_reach;
    let two_l2l3 = 2.0 * g.l2 * g.l3;
    let inv_two_l2l3 = 1.0 / two_l2l3; // off the critical path: depends on the lengths only
    let l2sq_l3sq = g.l2 * g.l2 + g.l3 * g.l3;
    // sign of the knee's elevation: knee up ⇔ −L2·L3·s3·sign(u) ≥ 0 (conventions.md)
    let l2l3_sign = if two_l2l3 > 0.0 { 1.0 } else { -1.0 };

    // Both coxa branches' planar problems, algebraically: c = 0 front (rho = +rxy),
    // c = 1 back (rho = −rxy). Lanes of the eight arctangents: 0 coxa, 1 and 2 the knee
    // angle |a3| per coxa branch, 3..7 the femur angle per (coxa, knee), 7 unused.
    let mut reaches = [false; 2];
    let mut residual = [0.0; 2];
    let mut up_sign = [0.0; 2];
    let mut s3_abs = [0.0; 2];
    let (mut ys, mut xs) = ([0.0; 8], [1.0; 8]);
    (ys[0], xs[0]) = if q1_free { (0.0, 1.0) } else { (y, x) };
    let mut nearest_miss = (f64::INFINITY, 0.0, Coxa::Front); // (gap, distance, coxa)
    for c in 0..2 {
        let rho = if c == 0 { rxy } else { -rxy };
        let u = rho - g.l1; // along the leg plane's x, from the femur joint
        let d2 = u * u + h * h; // squared distance femur joint → target
        let mut c3 = (d2 - l2sq_l3sq) * inv_two_l2l3; // law of cosines
        reaches[c] = true;
        if !(-1.0..=1.0).contains(&c3) {
            // beyond sqrt(f64::MAX) the squares overflow: hypot-style, from x and y
            // again (rxy is inf then); beyond f64 itself, the largest double
            let d = if d2.is_finite() {
                math::sqrt(d2)
            } else {
                let rho = if c == 0 { math::hypot(x, y) } else { -math::hypot(x, y) };
                math::hypot(rho - g.l1, h).min(f64::MAX)
            };
            let gap = (min_reach - d).max(d - max_reach);
            if gap > slack {
                reaches[c] = false;
                if gap < nearest_miss.0 {
                    nearest_miss = (gap, d, if c == 0 { Coxa::Front } else { Coxa::Back });
                }
            }
            c3 = c3.clamp(-1.0, 1.0); // on the shell to within REACH_RTOL (or unused)
        }
        let s3 = math::sqrt((1.0 - c3) * (1.0 + c3));
        let k1 = g.l2 + g.l3 * c3;
        // FK residual in closed form: the foot lands at distance sqrt(k1² + k2²) from the
        // femur joint, in the target's direction
        let reach = math::sqrt(k1 * k1 + g.l3 * g.l3 * (s3 * s3));
        residual[c] = (math::sqrt(d2) - reach).abs();
        let side = if u >= 0.0 { 1.0 } else { -1.0 };
        up_sign[c] = -l2l3_sign * side; // s3 = up_sign·|s3| on the knee-up branch
        s3_abs[c] = s3;
        (ys[1 + c], xs[1 + c]) = (s3, c3);
        for (m, sign) in [up_sign[c], -up_sign[c]].into_iter().enumerate() {
            let k2 = g.l3 * (sign * s3);
            (ys[3 + 2 * c + m], xs[3 + 2 * c + m]) = (k1 * h - k2 * u, k1 * u + k2 * h);
        }
    }
    if !reaches[0] && !reaches[1] {
        let (_, distance, coxa) = nearest_miss;
        return Err(IkError::Unreachable {
            distance,
            min_reach,
            max_reach,
            coxa,
        });
    }
    let a = crate::kernels::trig::atan2_lanes(ys, xs);
    let mut set = SolutionSet {
        solutions: [BranchSolution {
            q: Vector3::zeros(),
            branch: Branch::ALL[0],
            residual: 0.0,
            within_limits: true,
            binding_limit: None,
        }; 4],
        len: 0,
        q1_free,
    };
    let a1_front = if q1_free { q1_if_free + t1 } else { a[0] };
    let a1_back = if a1_front > 0.0 { a1_front - PI } else { a1_front + PI };
    for c in 0..2 {
        if !reaches[c] {
            continue;
        }
        let (coxa, a1) = if c == 0 {
            (Coxa::Front, a1_front)
        } else {
            (Coxa::Back, a1_back)
        };
        let q1 = wrap_angle(a1 - t1);
        for (m, knee) in [Knee::Up, Knee::Down].into_iter().enumerate() {
            if m == 1 && s3_abs[c] == 0.0 {
                break; // on the shell: knee up and down coincide
            }
            let sign = if m == 0 { up_sign[c] } else { -up_sign[c] };
            let q = Vector3::new(q1, wrap_angle(a[3 + 2 * c + m] - t2), wrap_angle(sign * a[1 + c] - t3));
            let mut s = BranchSolution {
                q,
                branch: Branch::new(coxa, knee),
                residual: residual[c],
                within_limits: true,
                binding_limit: None,
            };
            if limits.iter().any(Option::is_some) {
                apply_limits(&mut s, limits);
            }
            set.push(s);
        }
    }
    Ok(set)
}

/// [`solve_all`] for a model: its geometry and limits, q1 = `q1_if_free` on the coxa axis.
/// [`IkError::NoClosedForm`] when the model does not have the report's structure.
///
/// ```
/// let leg = hexabot::LegModel::seed_default();
/// let target = nalgebra::Vector3::new(0.12, -0.1, -0.09);
/// assert_eq!(hexabot::ik::analytic::solve_all_model(&leg, &target, 0.0).unwrap().len(), 2);
/// ```
pub fn solve_all_model(
    model: &LegModel,
    target_in_base: &Vector3<f64>,
    q1_if_free: f64,
) -> Result<SolutionSet, IkError> {
    let g = model.geometry().ok_or(IkError::NoClosedForm {
        reason: "the DH table does not have the report's structure (docs/conventions.md, the seed leg)",
    })?;
    solve_all(g, &limits3(model), target_in_base, q1_if_free)
}

// out of line: inlined, LLVM speculates its `rem_euclid` (a libm call) on every solve
#[inline(never)]
fn apply_limits(s: &mut BranchSolution, limits: &[Option<JointLimits>; 3]) {
    for (j, lim) in limits.iter().enumerate() {
        if let Some(lim) = lim {
            match fit_revolute(s.q[j], lim) {
                Ok(v) => s.q[j] = v,
                Err((side, bound)) => {
                    if s.binding_limit.is_none() {
                        s.binding_limit = Some(LimitViolation {
                            joint: j,
                            side,
                            value: s.q[j],
                            bound,
                        });
                    }
                    s.within_limits = false;
                }
            }
        }
    }
}

/// The closed form behind [`IkSolver`]: the branch nearest the seed, preferring those
/// within the limits; [`IkError::OutsideLimits`] when none is. On the coxa axis q1 keeps
/// the seed's value.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Analytic;

impl IkSolver for Analytic {
    fn name(&self) -> &'static str {
        "analytic"
    }

    fn solve(&self, model: &LegModel, target_in_base: &Vector3<f64>, seed: &[f64]) -> Result<IkSolution, IkError> {
        model.check_joints(seed, false)?;
        let q1_seed = seed.first().copied().unwrap_or(0.0);
        let set = solve_all_model(model, target_in_base, q1_seed)?;
        let best = set.nearest(&Vector3::new(seed[0], seed[1], seed[2]));
        if let Some(violation) = best.binding_limit {
            return Err(IkError::OutsideLimits {
                branch: best.branch,
                violation,
            });
        }
        Ok(IkSolution {
            q: best.q.as_slice().to_vec(),
            branch: Some(best.branch),
            residual: best.residual,
            within_limits: best.within_limits,
            binding_limit: best.binding_limit,
            iterations: 0,
        })
    }
}

/// Side of a violated limit, for messages.
impl LimitSide {
    /// `lower` or `upper`.
    pub fn as_str(self) -> &'static str {
        match self {
            LimitSide::Lower => "lower",
            LimitSide::Upper => "upper",
        }
    }
}
