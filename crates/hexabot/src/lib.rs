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
//! use hexabot::{LegModel, kinematics::fk};
//! let leg = LegModel::seed_default();              // r0 = 20 mm, L1 = 50, L2 = 90, L3 = 140 mm
//! let foot_in_base = fk::foot_position(&leg, &[0.0, 0.0, 0.0]).unwrap();
//! assert!((foot_in_base.x - 0.280).abs() < 1e-12);  // L1 + L2 + L3, m
//! assert!((foot_in_base.z - 0.020).abs() < 1e-12);  // r0, m
//! ```

pub mod control;
pub mod dynamics;
pub mod hexapod;
pub mod ik;
pub mod integrate;
pub mod kernels;
pub mod kinematics;
pub mod model;

pub use hexapod::{HexapodModel, HexapodSpec, HexapodState, LegId, PerLeg};
pub use kinematics::LegGeometry;
pub use model::{
    dh_transform, DhFrame, Inertial, InertialProblem, JointFriction, JointKind, JointLimits, LegModel, LegSpec,
    ModelError, STANDARD_GRAVITY,
};
