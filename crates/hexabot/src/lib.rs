//! # hexabot
//!
//! Modeling, control and simulation of hexapod robot legs, after the report
//! "Modeling & Control of a Hexabot leg" (see `docs/conventions.md` for the frames,
//! units, the Khalil / modified Denavit–Hartenberg convention and the report's errata).
//!
//! The library is pure computation: no files, no printing, no flags. Everything inside
//! is SI: metres, radians, seconds, kilograms, newton-metres.
//!
//! The pattern follows Pinocchio and MuJoCo: a validated, immutable **model**
//! ([`LegModel`]) is borrowed by free functions that take the joint **state** and
//! return derived **data**.
//!
//! ```
//! use hexabot::{LegModel, fk};
//! let leg = LegModel::seed_default();              // r0 = 20 mm, L1 = 50, L2 = 90, L3 = 140 mm
//! let foot_in_base = fk::foot_position(&leg, &[0.0, 0.0, 0.0]).unwrap();
//! assert!((foot_in_base.x - 0.280).abs() < 1e-12);  // L1 + L2 + L3, m
//! assert!((foot_in_base.z - 0.020).abs() < 1e-12);  // r0, m
//! ```

pub mod batch;
pub mod dh;
pub mod dynamics;
pub mod error;
pub mod fk;
pub mod geometry;
pub mod ik;
pub mod inertia;
pub mod jacobian;
pub mod model;
pub mod singularity;
pub mod trig;
// The whole robot (issue 6).
pub mod body_pose;
pub mod body_trajectory;
pub mod gait;
pub mod robot;
pub mod support_polygon;
pub mod swing;
pub mod walk;
// Resolved-rate control and simulation (issue 4).
pub mod command;
pub mod conditioning;
pub mod integrate;
pub mod resolved_rate;
pub mod simulation;
// The IK of a foot path as a joint reference for the actuators (issue 5).
pub mod ik_reference;

pub use dh::{dh_transform, JointKind};
pub use error::{InertialProblem, ModelError};
pub use geometry::LegGeometry;
pub use inertia::{Inertial, JointFriction};
pub use model::{DhFrame, JointLimits, LegModel, LegSpec, STANDARD_GRAVITY};
pub use robot::{HexapodModel, HexapodSpec, HexapodState, LegId, PerLeg};
