//! The numeric domain of the model API (`docs/conventions.md`, "Numeric domain").
//!
//! Inside it every kinematic and dynamic result is finite and the batch and single paths
//! agree to rounding; [`LegModel::new`](crate::LegModel::new) and every call that takes joint values, rates,
//! torques or targets refuse a value beyond it with an error that names the bound.

/// Largest |angle| the library takes, rad: joint values of revolute joints and the DH
/// angles `alpha`, `theta`. The trigonometric fast path's bound, so that every angle
/// of the domain takes the same code on every path.
pub const MAX_ANGLE: f64 = crate::kernels::trig::FAST_PATH_BOUND;
/// Largest |length| the library takes, m: the DH lengths `d`, `r`, joint values of
/// prismatic joints and IK target coordinates. Squares and products of a chain's
/// lengths stay far from overflow.
pub const MAX_LENGTH: f64 = 1.0e6;
/// Largest |value| of a joint rate, acceleration or effort, SI (rad/s, rad/s², N·m;
/// m/s, m/s², N for prismatic joints).
pub const MAX_JOINT_INPUT: f64 = 1.0e6;
/// Largest link or body mass, kg: masses times lengths squared
/// and times gravity stay far from overflow.
pub const MAX_MASS: f64 = 1.0e6;
/// Largest |gravity| component, m/s².
pub const MAX_GRAVITY: f64 = 1.0e6;
/// Most joints a model may have: the capacity of the fixed-size results
/// ([`FramePoses`](crate::kinematics::fk::FramePoses),
/// [`Jacobian`](crate::kinematics::jacobian::Jacobian)), which never allocate.
pub const MAX_JOINTS: usize = 7;
/// Most DH rows a model may have (joints and fixed rows together).
pub const MAX_FRAMES: usize = MAX_JOINTS + 1;
