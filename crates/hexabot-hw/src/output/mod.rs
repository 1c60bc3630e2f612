//! Where frames go: one trait, [`ServoOutput`], and its three implementations — a pair
//! of PCA9685 boards over I2C ([`pca9685`]), an SSC-32 over a serial port ([`ssc32`]),
//! and a CSV log with no device ([`dry_run`]).

pub mod dry_run;
pub mod pca9685;
pub mod ssc32;

use crate::calibration::Pulses;
use hexabot::PerLeg;
use nalgebra::Vector3;

/// One frame sent to the servos: its time, the joint angles it stands for and their
/// pulses (through the calibration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Time since the drive began, s.
    pub t: f64,
    /// Joint angles, rad, `LegId` order.
    pub q: PerLeg<Vector3<f64>>,
    /// Their pulses, µs.
    pub pulses: Pulses,
}

/// A servo output: a board, a bus, or a log.
pub trait ServoOutput {
    /// Send one frame (all 18 pulses together).
    fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()>;
    /// Stop driving the servos: no more pulses, the servos go limp.
    fn release(&mut self) -> std::io::Result<()>;
}

impl<T: ServoOutput + ?Sized> ServoOutput for Box<T> {
    fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()> {
        (**self).write_frame(frame)
    }
    fn release(&mut self) -> std::io::Result<()> {
        (**self).release()
    }
}
