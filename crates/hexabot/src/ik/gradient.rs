//! Gradient descent on the position error: the seed report's algorithm (figure 12).
//!
//! ```text
//! θ ← θ_initial
//! loop:
//!     ∂f/∂θ ← J(θ)
//!     ∂C/∂θ ← Jᵀ (f(θ) − X)
//!     θ ← θ − α ∂C/∂θ
//!     if C(θ) = ½‖f(θ) − X‖² < threshold: return θ
//! ```
//!
//! exactly, with a fixed step α, the cost threshold and an iteration cap as options, and
//! each step projected into the joint limits. It converges linearly, at a rate set by
//! the smallest singular value of J (1 − α σ²_min per iteration), so it needs thousands of
//! iterations where Newton and Levenberg–Marquardt need a handful: the baseline the other
//! solvers are measured against (README, "Inverse kinematics").

use super::numeric::{dispatch, finish, positive, project, Chain, Dispatch, Outcome};
use super::{check_target, IkError, IkSolution, IkSolver, DEFAULT_TOLERANCE_M};
use crate::math;
use crate::model::LegModel;
use nalgebra::allocator::Allocator;
use nalgebra::{DVector, DefaultAllocator, Dim, OVector, Vector3, U3};

/// Options of the seed's gradient descent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradientDescent {
    /// Step size α, rad²/m² (Δθ = −α·Jᵀ(f − X) with J in m/rad and f − X in m). Stable
    /// below 2/σ²_max; the default leg has σ²_max ≤ 0.16 m², so α < 12.
    pub step_size: f64,
    /// Stop when C = ½‖f − X‖² < threshold, m².
    pub threshold: f64,
    /// Iteration cap.
    pub max_iterations: usize,
}

impl Default for GradientDescent {
    /// α = 5 rad²/m², threshold ½(1e-9 m)² (a residual of 1e-9 m, as the other solvers),
    /// 200 000 iterations.
    fn default() -> Self {
        GradientDescent {
            step_size: 5.0,
            threshold: 0.5 * DEFAULT_TOLERANCE_M * DEFAULT_TOLERANCE_M,
            max_iterations: 200_000,
        }
    }
}

impl GradientDescent {
    fn validate(&self) -> Result<(), IkError> {
        positive("step_size", self.step_size)?;
        positive("threshold", self.threshold)
    }
}

/// The iteration, for any chain.
pub(crate) fn core<D: Dim, C: Chain<D>>(
    chain: &C,
    target: &Vector3<f64>,
    mut theta: OVector<f64, D>,
    opts: &GradientDescent,
) -> Outcome<D>
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    project(chain, &mut theta);
    let (mut f, mut jac) = chain.eval(&theta);
    let mut iterations = 0;
    // the best iterate so far (a step size beyond 2/σ²_max diverges): a run that stops
    // without converging reports the closest configuration it visited, not the last
    let mut best_theta = theta.clone();
    let mut best_cost = f64::INFINITY;
    loop {
        let err = f - target; // f(θ) − X
        let cost = 0.5 * err.norm_squared();
        if cost < best_cost {
            best_theta.copy_from(&theta);
            best_cost = cost;
        }
        if cost < opts.threshold {
            return Outcome {
                residual: err.norm(),
                converged: true,
                iterations,
                q: theta,
            };
        }
        if iterations == opts.max_iterations || !cost.is_finite() {
            return Outcome {
                residual: math::sqrt(2.0 * best_cost),
                converged: false,
                iterations,
                q: best_theta,
            };
        }
        let grad = jac.tr_mul(&err); // ∂C/∂θ = Jᵀ(f − X)
        theta -= grad * opts.step_size;
        project(chain, &mut theta);
        (f, jac) = chain.eval(&theta);
        iterations += 1;
    }
}

impl IkSolver for GradientDescent {
    fn name(&self) -> &'static str {
        "gradient"
    }

    fn solve(&self, model: &LegModel, target_in_base: &Vector3<f64>, seed: &[f64]) -> Result<IkSolution, IkError> {
        self.validate()?;
        check_target(target_in_base)?;
        model.check_joints(seed, false)?;
        let tolerance = math::sqrt(2.0 * self.threshold);
        match dispatch(model) {
            Dispatch::Closed(c) => {
                let out = core(&c, target_in_base, Vector3::from_column_slice(seed), self);
                finish(&c, model, out, tolerance)
            }
            Dispatch::Generic(c) => {
                let out = core(&c, target_in_base, DVector::from_column_slice(seed), self);
                finish(&c, model, out, tolerance)
            }
        }
    }
}
