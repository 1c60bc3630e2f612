//! Exports of a leg or of the whole robot to the formats other tools read: URDF (ROS,
//! Pinocchio, RViz) and MuJoCo's MJCF, as strings (the library writes no files), with
//! geometry and materials for every link (`geometry.rs` says which shape each link gets).
//!
//! Both describe the same chain as the DH table. Row i's transform at q = 0,
//! `T_i^{i-1}(0) = RotX(alpha)·TransX(d)·RotZ(theta)·TransZ(r)`, becomes the joint origin
//! (URDF: xyz + roll-pitch-yaw, R = Rz(yaw)·Ry(pitch)·Rx(roll)) or the body's pos + quat
//! (MJCF), and the joint turns about (revolute) or slides along (prismatic) the child
//! frame's z axis, since `T_i^{i-1}(q) = T_i^{i-1}(0)·RotZ(q)` (or `·TransZ(q)`). Link i's
//! frame is DH frame i, so inertials keep their centre of mass and tensor unchanged.
//! Lengths in m, angles in rad, masses in kg, inertias in kg·m² (both formats are SI).
//!
//! The robot ([`robot_mjcf`], [`robot_urdf`]) puts the body, with its own share of the
//! robot's mass ([`crate::hexapod::mass`]), at the root and each leg's chain at its mount,
//! every name prefixed by the leg's short id (`lf_coxa`).
//!
//! ```
//! use hexabot::export::{leg_mjcf, leg_urdf, ServoGains};
//! let leg = hexabot::LegModel::seed_default();
//! let gains = ServoGains::default();
//! let urdf = leg_urdf(&leg, &gains)?;
//! // the seed leg has no joint limits: its revolute joints are URDF "continuous"
//! assert!(urdf.contains(r#"<joint name="coxa_joint" type="continuous">"#));
//! let mjcf = leg_mjcf(&leg, &gains)?;
//! assert!(mjcf.contains("<position name=\"coxa_servo\""));
//! # Ok::<(), hexabot::export::ExportError>(())
//! ```

mod geometry;
mod mjcf;
mod robot_mjcf;
mod robot_options;
mod robot_urdf;
mod servo_gains;
mod urdf;
mod xml;

pub use geometry::{FOOT_RADIUS, SEGMENT_RADIUS_RATIO};
pub use mjcf::leg_mjcf;
pub use robot_mjcf::{robot_mjcf, CONTACT_TIME_CONSTANT};
pub use robot_options::{RobotExport, DEFAULT_FRICTION, TORSIONAL_ROLLING_FRICTION};
pub use robot_urdf::robot_urdf;
pub use servo_gains::{ExportError, ServoGains};
pub use urdf::leg_urdf;
pub use xml::{rpy_from_rotation, xml_attr};
