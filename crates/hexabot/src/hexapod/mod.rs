//! The whole six-legged robot: legs mounted on a body, body pose with the feet planted,
//! gaits, swing paths, the body's planned motion, the support polygon, ground settling,
//! the walk and the live gait engine.

pub mod body_pose;
pub mod body_trajectory;
pub mod build;
pub mod foothold;
pub mod gait;
pub mod live;
pub mod mass;
pub mod robot;
pub mod settle;
pub mod stability;
pub mod statics;
pub mod support_polygon;
pub mod swing;
pub mod walk;

pub use robot::{HexapodModel, HexapodSpec, HexapodState, LegId, PerLeg};
