//! hexabot on the real robot: servo calibration, servo boards, and a safe drive loop.
//!
//! The `hexabot` library stays free of I/O; this crate holds what touches hardware and
//! what is specific to it:
//!
//! - [`calibration`]: the joint angle ↔ pulse map of the 18 servos, checked against the
//!   robot once (pure; the command reads the file);
//! - [`output`]: the [`output::ServoOutput`] trait and its PCA9685 (I2C), SSC-32
//!   (serial) and dry-run (CSV) implementations;
//! - [`drive`]: the start ramp, the check of every frame, the stop sequence, and the
//!   [`drive::MotionSource`] trait the frames come from (a walk scenario, or the live gait
//!   engine on a command input with its watchdog, [`drive::LiveSource`]; a gamepad's
//!   events mapped to that command, [`drive::gamepad`]).
//!
//! ```
//! use hexabot_hw::calibration::{nominal_servos, Calibration, Joint};
//! use hexabot::LegId;
//! let robot = hexabot::HexapodModel::default_robot();
//! let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
//! let q = robot.standing_state().q;
//! let pulses = cal.pulses(&q).unwrap();
//! // a pulse gives back its angle to within half a microsecond's worth
//! let p = pulses.get(LegId::LeftFront, Joint::Femur);
//! let back = cal.angle(LegId::LeftFront, Joint::Femur, f64::from(p));
//! assert!((back - q[LegId::LeftFront].y).abs() <= 0.5 / hexabot_hw::calibration::NOMINAL_US_PER_RAD);
//! ```

pub mod calibration;
pub mod drive;
pub mod output;
