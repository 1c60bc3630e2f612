//! What the legs' servos must give to carry the robot: the weight shared among the stance
//! feet, and each leg's joint torques with its share.
//!
//! The ground pushes each stance foot i straight up with f_i (N, no friction forces). The
//! f_i balance the weight W = M·|g| and its moments about the centre of mass c:
//!
//! ```text
//! Σ f_i = W,   Σ f_i (x_i − c_x) = 0,   Σ f_i (y_i − c_y) = 0
//! ```
//!
//! three equations in n unknowns: for three feet one solution, for more the least-norm one
//! f = Aᵀ (A Aᵀ)⁻¹ b (the most even sharing). A centre of mass outside the support
//! polygon gives a negative f_i: the plan is then not statically possible. Each leg's
//! torques are its inverse dynamics (RNEA, its own links, gravity of its leg model) less
//! the foot force mapped to the joints, τ = RNEA(q, q̇, q̈) − Jᵀ F with F the push in the
//! leg's base frame: the body is taken as level (the walk's body is), the legs' own
//! weights are in W and in RNEA both, as they are on a real robot.

use crate::dynamics::inverse_dynamics;
use crate::hexapod::mass::centre_of_mass;
use crate::hexapod::robot::{feet_in_world, HexapodModel, HexapodState, LegId, PerLeg};
use crate::math;
use crate::model::ModelError;
use alloc::vec::Vec;
use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

/// The stance feet's forces and every leg's joint torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceLoads {
    /// The ground's vertical push on each foot, N (0 for a swing foot).
    pub foot_force: PerLeg<f64>,
    /// Each leg's joint torques (q1, q2, q3), N·m.
    pub torque: PerLeg<Vector3<f64>>,
}

/// Why the weight cannot be shared.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StanceError {
    /// Fewer than three stance feet, or all on one line: the moments cannot be balanced.
    #[error("{feet} stance feet (on a line or fewer than 3) cannot balance the weight's moments")]
    NoSupport {
        /// How many stance feet.
        feet: usize,
    },
    /// A joint value out of the model's domain.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// The weight shared among the `stance` feet and every leg's torques at `state` with joint
/// rates `qd` (rad/s) and accelerations `qdd` (rad/s²).
///
/// ```
/// use hexabot::hexapod::statics::stance_loads;
/// use hexabot::PerLeg;
/// let robot = hexabot::HexapodModel::default_robot();
/// let zero = PerLeg::from_fn(|_| nalgebra::Vector3::zeros());
/// let loads = stance_loads(&robot, &robot.standing_state(), &zero, &zero, &PerLeg::from_fn(|_| true)).unwrap();
/// // six feet around a centred centre of mass: a sixth of 1.5 kg · 9.81 m/s² each
/// assert!((loads.foot_force[hexabot::LegId::LeftMiddle] - 1.5 * 9.81 / 6.0).abs() < 1e-9);
/// ```
pub fn stance_loads(
    model: &HexapodModel,
    state: &HexapodState,
    qd: &PerLeg<Vector3<f64>>,
    qdd: &PerLeg<Vector3<f64>>,
    stance: &PerLeg<bool>,
) -> Result<StanceLoads, StanceError> {
    let mass = centre_of_mass(model, state)?;
    let g = model.leg(LegId::LeftFront).model.gravity().norm();
    let weight = mass.mass * g;
    let feet = feet_in_world(model, state);
    let c = mass.com_in_world;
    // A A^T and b of the three balance equations over the stance feet
    let rows = |id: LegId| Vector3::new(1.0, feet[id].x - c.x, feet[id].y - c.y);
    let down: Vec<LegId> = LegId::ALL.into_iter().filter(|&id| stance[id]).collect();
    let aat: Matrix3<f64> = down.iter().map(|&id| rows(id) * rows(id).transpose()).sum();
    // relative to its scale, a singular A A^T has feet on a line
    let scale = aat.abs().max();
    let lambda = match aat.try_inverse() {
        Some(inv) if down.len() >= 3 && aat.determinant().abs() > 1e-12 * math::powi(scale, 3) => {
            inv * Vector3::new(weight, 0.0, 0.0)
        }
        _ => return Err(StanceError::NoSupport { feet: down.len() }),
    };
    let foot_force = PerLeg::from_fn(|id| if stance[id] { rows(id).dot(&lambda) } else { 0.0 });
    let mut torque = PerLeg::from_fn(|_| Vector3::zeros());
    for (id, leg) in model.legs().iter() {
        let q = state.q[id];
        let own = inverse_dynamics(&leg.model, q.as_slice(), qd[id].as_slice(), qdd[id].as_slice())?;
        let world_from_base = state.world_from_body * leg.body_from_leg_base;
        let push_in_base = world_from_base.rotation.inverse() * Vector3::new(0.0, 0.0, foot_force[id]);
        let jt_f = leg.geometry.position_jacobian(&q).transpose() * push_in_base;
        torque[id] = Vector3::new(own[0], own[1], own[2]) - jt_f;
    }
    Ok(StanceLoads { foot_force, torque })
}
