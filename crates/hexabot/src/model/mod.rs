//! The model of one leg: the user-facing spec, the validated chain of modified-DH rows,
//! link inertias and joint friction, and the errors found when a spec is checked.
//!
//! A [`LegSpec`] is plain data in SI units; [`LegModel::new`] validates it once and the
//! model is immutable afterwards (`docs/conventions.md`, "Model, state, data").

pub mod dh;
pub mod domain;
pub mod error;
pub mod inertia;
pub mod leg;

pub use dh::{dh_transform, JointKind};
pub use error::{InertialProblem, ModelError};
pub use inertia::{Inertial, JointFriction, SolidBox, COULOMB_SMOOTHING};
pub use leg::{
    link_box, seed_inertia, seed_lengths, seed_spec, DhFrame, JointLimits, LegModel, LegSpec, FULL_TURN,
    SEED_STANDING_DEG, STANDARD_GRAVITY,
};
