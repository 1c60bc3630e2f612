//! Kinematics of one leg: forward kinematics, Jacobians, singular configurations and
//! conditioning, the report's closed forms ([`LegGeometry`]) and the batch path over many
//! configurations.
//!
//! Generic functions work on any [`LegModel`](crate::LegModel) chain; for a leg of the
//! report's structure they use the closed forms of [`geometry`] (`docs/conventions.md`).

pub mod batch;
pub mod conditioning;
pub mod det_map;
pub mod fk;
pub mod geometry;
pub mod jacobian;
pub mod singularity;

pub use geometry::{Kinematics, LegGeometry};
