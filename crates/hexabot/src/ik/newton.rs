//! Newton–Raphson on the foot position, any chain.
//!
//! q ← q + J⁻¹ (X − f(q)) while ‖X − f(q)‖ ≥ tolerance. For a square, regular J the
//! inverse; for a non-square chain or a (numerically) singular J the Moore–Penrose
//! pseudo-inverse J⁺ (SVD, singular values below `RANK_RTOL`·‖J‖_F dropped), which gives
//! the least-squares, minimum-norm step. Undamped: quadratic convergence near a regular
//! solution, but large steps near singular configurations, which is what
//! [`LevenbergMarquardt`](super::LevenbergMarquardt) fixes. Each step is projected into
//! the joint limits.

use super::numeric::{dispatch, finish, positive, project, Chain, Dispatch, Outcome};
use super::{check_target, IkError, IkSolution, IkSolver, DEFAULT_TOLERANCE_M};
use crate::kinematics::jacobian::RANK_RTOL;
use crate::math;
use crate::model::LegModel;
use alloc::{vec, vec::Vec};
use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DVector, DefaultAllocator, Dim, Matrix3, OVector, Vector3, U1, U3};

/// |det J| below this fraction of (‖J‖_F/√3)³ counts as singular and uses J⁺: a
/// regular J of the default leg has |det J| / (‖J‖_F/√3)³ ≳ 1e-3 away from the loci.
const SINGULAR_DET_RTOL: f64 = 1e-12;

/// Options of Newton–Raphson.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Newton {
    /// Stop when ‖f(q) − X‖ < tolerance, m.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
}

impl Default for Newton {
    /// tolerance 1e-9 m, 100 iterations.
    fn default() -> Self {
        Newton {
            tolerance: DEFAULT_TOLERANCE_M,
            max_iterations: 100,
        }
    }
}

/// The iteration, for any chain.
pub(crate) fn core<D: Dim, C: Chain<D>>(
    chain: &C,
    target: &Vector3<f64>,
    mut q: OVector<f64, D>,
    opts: &Newton,
) -> Outcome<D>
where
    DefaultAllocator: Allocator<D> + Allocator<U3, D>,
{
    project(chain, &mut q);
    let tol2 = opts.tolerance * opts.tolerance;
    let mut iterations = 0;
    // the best iterate so far: an undamped step can overshoot, and a run that stops
    // without converging reports the closest configuration it visited, not the last
    let mut best_q = q.clone();
    let mut best_cost = f64::INFINITY;
    loop {
        let (f, jac) = chain.eval(&q);
        let e = target - f;
        let cost = e.norm_squared();
        if cost < best_cost {
            best_q.copy_from(&q);
            best_cost = cost;
        }
        if cost < tol2 {
            return Outcome {
                residual: math::sqrt(cost),
                converged: true,
                iterations,
                q,
            };
        }
        // a step that left the finite numbers (a huge pseudo-inverse step on a chain
        // without limits) ends the run at the best iterate
        if iterations == opts.max_iterations || !cost.is_finite() {
            return Outcome {
                residual: math::sqrt(best_cost),
                converged: false,
                iterations,
                q: best_q,
            };
        }
        iterations += 1;
        let n = jac.ncols();
        let scale = jac.norm();
        let square = (n == 3).then(|| Matrix3::from_fn(|r, c| jac[(r, c)]));
        let regular =
            square.filter(|m| m.determinant().abs() > SINGULAR_DET_RTOL * math::powi(scale / math::sqrt(3.0), 3));
        let step: Vec<f64> = match regular.and_then(|m| m.try_inverse()) {
            Some(inv) => (inv * e).iter().copied().collect(),
            None => {
                let j = DMatrix::from_fn(3, n, |r, c| jac[(r, c)]);
                match j.pseudo_inverse(RANK_RTOL * scale) {
                    Ok(pinv) => (pinv * DVector::from_column_slice(e.as_slice()))
                        .iter()
                        .copied()
                        .collect(),
                    Err(_) => vec![0.0; n],
                }
            }
        };
        let (rows, _) = q.shape_generic();
        q += OVector::<f64, D>::from_iterator_generic(rows, U1, step);
        project(chain, &mut q);
    }
}

impl IkSolver for Newton {
    fn name(&self) -> &'static str {
        "newton"
    }

    fn solve(&self, model: &LegModel, target_in_base: &Vector3<f64>, seed: &[f64]) -> Result<IkSolution, IkError> {
        positive("tolerance", self.tolerance)?;
        check_target(target_in_base)?;
        model.check_joints(seed, false)?;
        match dispatch(model) {
            Dispatch::Closed(c) => {
                let out = core(&c, target_in_base, Vector3::from_column_slice(seed), self);
                finish(&c, model, out, self.tolerance)
            }
            Dispatch::Generic(c) => {
                let out = core(&c, target_in_base, DVector::from_column_slice(seed), self);
                finish(&c, model, out, self.tolerance)
            }
        }
    }
}
