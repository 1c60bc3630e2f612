//! Levenberg–Marquardt (damped least squares) for the foot position, any chain.
//!
//! Minimises C(q) = ½‖X − f(q)‖² with steps δ = Jᵀ(J Jᵀ + λ I₃)⁻¹ e, e = X − f(q): the
//! damped least-squares step written in task space, so the linear system is 3×3 for any
//! number of joints (equal to (JᵀJ + λI)⁻¹Jᵀe). λ (m²) adapts by Nielsen's rule from the
//! gain ratio ϱ = actual / predicted decrease, predicted = ½δᵀ(λδ + Jᵀe): accepted steps
//! shrink λ by max(1/3, 1 − (2ϱ − 1)³), rejected ones grow it by ν = 2, 4, 8, … The
//! damping keeps steps bounded at and near singular configurations (det J = 0), where
//! Newton's J⁻¹ blows up. At an exact stationary point that is not a solution (Jᵀe = 0
//! with e ≠ 0, e.g. the stretched leg, q3 = 0, with the target straight inward) the
//! configuration is kicked by 0.1 rad per joint. The position problem of the report's
//! leg has true local minima (the leg stretched on the coxa side that cannot reach the
//! target); a start that stalls in one is followed by the seed turned to the other coxa
//! and knee branches (`start`), within the same iteration budget. A start counts as
//! stalled when the gradient cosine ‖Jᵀe‖ / (‖J‖_F‖e‖) falls below 1e-7, when λ exceeds
//! 1e10·‖J‖²_F, or when 8 iterations cut ‖e‖² by less than 10 %. Every step is
//! projected into the joint limits.

use super::numeric::{
    self, dispatch, finish, j_jt, positive, project, Chain, ClosedForm, ClosedFormInline, Dispatch, Outcome,
};
use super::{check_target, IkError, IkSolution, IkSolver, DEFAULT_TOLERANCE_M};
use crate::math;
use crate::model::dh::JointKind;
use crate::model::LegModel;
use core::f64::consts::PI;
use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, Matrix3, OVector, Vector3, U3};

/// Options of the Levenberg–Marquardt solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevenbergMarquardt {
    /// Stop when ‖f(q) − X‖ < tolerance, m.
    pub tolerance: f64,
    /// Iteration cap (each iteration evaluates f and J once).
    pub max_iterations: usize,
    /// Initial damping relative to the Jacobian's scale: λ₀ = μ₀·‖J‖²_F / 3 (dimensionless).
    pub initial_damping: f64,
}

impl Default for LevenbergMarquardt {
    /// tolerance 1e-9 m, 100 iterations, μ₀ = 0.1 (measured on the `ik` bench set: 8 % fewer
    /// iterations than 1e-2, 1e-1 to 1 about equal, all targets solved).
    fn default() -> Self {
        LevenbergMarquardt {
            tolerance: DEFAULT_TOLERANCE_M,
            max_iterations: 100,
            initial_damping: 0.1,
        }
    }
}

impl LevenbergMarquardt {
    fn validate(&self) -> Result<(), IkError> {
        positive("tolerance", self.tolerance)?;
        positive("initial_damping", self.initial_damping)
    }
}

/// Gradient cosine ‖Jᵀe‖ / (‖J‖_F ‖e‖) below which a start counts as stalled at a
/// stationary point that is not a solution (a local minimum: e.g. the leg stretched on
/// the wrong coxa side toward a target only the other side reaches). Away from such
/// points the cosine is ≳ 1e-3 on the default leg; it falls below 1e-7 only within
/// ~1e-7 rad of one, where further steps gain nothing.
const STALL_COSINE: f64 = 1e-7;
/// A start that has not cut the squared residual to `STALL_DECREASE` of its value in
/// `STALL_WINDOW` iterations is crawling (linear convergence toward a local minimum,
/// e.g. the knee folded, q3 = ±π, near the coxa axis). Near a regular solution LM
/// converges quadratically and cuts it by orders of magnitude per iteration.
const STALL_WINDOW: usize = 8;
const STALL_DECREASE: f64 = 0.9;
/// Largest change of one joint in one step, rad (m for prismatic joints): beyond about
/// a radian the linear model of f no longer predicts the step (measured on the default
/// leg: 0.5 rad costs iterations, no cap loses targets to wild rotations).
const MAX_STEP: f64 = 1.0;
/// λ beyond this multiple of ‖J‖²_F means every step is rejected: the start has stalled.
const LAMBDA_MAX_REL: f64 = 1e10;
/// λ is kept at or above this multiple of ‖J‖²_F. Below it λ changes JJᵀ + λI by less
/// than an ulp of its diagonal, so the floor changes no regular step; it keeps λ positive
/// when μ₀‖J‖²_F/3 underflows (μ₀ = 5e-324) or repeated cuts would drive it to zero, where
/// a singular JJᵀ could never be damped (0·ν = 0) and LM would not move.
const LAMBDA_MIN_REL: f64 = 1e-16;

/// The starts tried in turn when one stalls: the seed, the seed with the first
/// revolute joint turned by π (the other coxa branch of the report's leg), the seed
/// with the other revolute joints negated (the other knee branch), and both.
fn start<D: Dim, C: Chain<D>>(chain: &C, seed: &OVector<f64, D>, k: usize) -> OVector<f64, D>
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    let mut q = seed.clone();
    let is_revolute = |j: usize| chain.joint(j).0 == JointKind::Revolute;
    if let Some(first) = (0..q.len()).find(|&j| is_revolute(j)) {
        if k & 1 == 1 {
            q[first] += PI;
        }
        if k & 2 == 2 {
            for j in (first + 1..q.len()).filter(|&j| is_revolute(j)) {
                q[j] = -q[j];
            }
        }
    }
    project(chain, &mut q);
    q
}

/// The iteration, for any chain (always inlined: into [`closed_core`]'s two builds).
#[inline(always)]
pub(crate) fn core<D: Dim, C: Chain<D>>(
    chain: &C,
    target: &Vector3<f64>,
    seed: OVector<f64, D>,
    opts: &LevenbergMarquardt,
) -> Outcome<D>
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    let tol2 = opts.tolerance * opts.tolerance;
    let mut iterations = 0;
    let mut best: Option<(f64, OVector<f64, D>)> = None;
    let mut stalled = seed.clone();
    for k in 0..4 {
        let mut q = start(chain, if k == 0 { &seed } else { &stalled }, k);
        let (f, mut jac) = chain.eval(&q);
        let mut e = target - f;
        let mut cost = e.norm_squared(); // m², = 2 C(q)
        let mut lambda = -1.0; // set from the first Jacobian
        let mut nu = 2.0;
        let mut kicked = false;
        let (mut window_start, mut window_cost) = (iterations, cost);
        while cost >= tol2 && iterations < opts.max_iterations {
            if iterations - window_start >= STALL_WINDOW {
                if cost > STALL_DECREASE * window_cost {
                    break; // crawling along a valley toward a non-solution: next start
                }
                (window_start, window_cost) = (iterations, cost);
            }
            let jjt = j_jt(&jac);
            let scale2 = jjt.trace(); // ‖J‖²_F
            let grad = jac.tr_mul(&e); // Jᵀe = −∇C
            let cos2 = grad.norm_squared() / (scale2 * cost);
            if cos2 <= numeric::STATIONARY_RTOL * numeric::STATIONARY_RTOL && !kicked {
                iterations += 1;
                kicked = true;
                numeric::kick(chain, &mut q); // an exact saddle: leave it
                let (f, j) = chain.eval(&q);
                e = target - f;
                cost = e.norm_squared();
                jac = j;
                continue;
            }
            if cos2 <= STALL_COSINE * STALL_COSINE || lambda > LAMBDA_MAX_REL * scale2 {
                break; // a local minimum that is not a solution: next start
            }
            iterations += 1;
            if lambda < 0.0 {
                lambda = opts.initial_damping * scale2 / 3.0;
            }
            lambda = lambda.max(LAMBDA_MIN_REL * scale2);
            let a = jjt + Matrix3::from_diagonal_element(lambda);
            let Some(a_inv) = a.try_inverse() else {
                lambda *= nu;
                nu *= 2.0;
                continue;
            };
            let mut delta = jac.tr_mul(&(a_inv * e));
            let biggest = delta.amax();
            if biggest > MAX_STEP {
                delta *= MAX_STEP / biggest; // keep the linearisation meaningful
            }
            let mut q_new = &q + &delta;
            project(chain, &mut q_new);
            let (f_new, j_new) = chain.eval(&q_new);
            let e_new = target - f_new;
            let cost_new = e_new.norm_squared();
            let predicted = 0.5 * delta.dot(&(&delta * lambda + &grad));
            let gain = 0.5 * (cost - cost_new) / predicted;
            if cost_new < cost {
                q = q_new;
                e = e_new;
                cost = cost_new;
                jac = j_new;
                let r = 2.0 * gain - 1.0;
                lambda *= (1.0 - r * r * r).max(1.0 / 3.0);
                nu = 2.0;
            } else {
                lambda *= nu;
                nu *= 2.0;
            }
        }
        if cost < tol2 {
            return Outcome {
                residual: math::sqrt(cost),
                converged: true,
                iterations,
                q,
            };
        }
        stalled = q.clone();
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, q));
        }
        if iterations >= opts.max_iterations {
            break;
        }
    }
    let (cost, q) = best.expect("at least one start ran");
    Outcome {
        residual: math::sqrt(cost),
        converged: false,
        iterations,
        q,
    }
}

/// [`core`] on the closed forms with one dispatch per solve (`kernels::dispatch`): FK and
/// J are evaluated inline in wide registers, with the bits of the dispatched
/// [`LegGeometry::foot_and_jacobian`](crate::LegGeometry::foot_and_jacobian).
#[inline(always)]
fn closed_core(c: &ClosedForm, target: &Vector3<f64>, seed: Vector3<f64>, opts: &LevenbergMarquardt) -> Outcome<U3> {
    let chain = ClosedFormInline {
        g: c.g,
        limits: c.limits,
    };
    crate::kernels::dispatch::dispatch_serial!(core(&chain, target, seed, opts))
}

impl IkSolver for LevenbergMarquardt {
    fn name(&self) -> &'static str {
        "lm"
    }

    fn solve(&self, model: &LegModel, target_in_base: &Vector3<f64>, seed: &[f64]) -> Result<IkSolution, IkError> {
        self.validate()?;
        check_target(target_in_base)?;
        model.check_joints(seed, false)?;
        match dispatch(model) {
            Dispatch::Closed(c) => {
                let seed = Vector3::from_column_slice(seed);
                let out = closed_core(&c, target_in_base, seed, self);
                finish(&c, model, out, self.tolerance)
            }
            Dispatch::Generic(c) => {
                let out = core(&c, target_in_base, DVector::from_column_slice(seed), self);
                finish(&c, model, out, self.tolerance)
            }
        }
    }
}
