//! The SSC-32 / SSC-32U servo controller over a serial port: one group move per frame,
//! `#<ch>P<µs>` for every servo followed by `T<ms>` and a carriage return, so the board
//! moves all 18 servos together and arrives at the end of the frame period.
//!
//! The board's 32 channels are the calibration's two boards of 16
//! ([`Channel::ssc32`](crate::calibration::Channel::ssc32)). Release sends `P0` to every
//! channel (pulses off).

use super::{Frame, ServoOutput};
use crate::calibration::{Calibration, Joint};
use hexabot::LegId;
use std::fmt::Write as _;
use std::io::Write;

/// Baud rates the SSC-32 and SSC-32U accept.
pub const BAUD_RATES: [u32; 4] = [9600, 38400, 115_200, 9600 * 24];

/// An SSC-32 on a writer (a serial port, or anything that takes the bytes).
pub struct Ssc32<W: Write> {
    port: W,
    /// SSC-32 channel of every joint, `LegId` order.
    channels: [[u8; 3]; 6],
    /// The group move's time, ms.
    move_ms: u32,
    line: String,
}

impl<W: Write> Ssc32<W> {
    /// Drive the servos of `calibration` through `port`, each group move lasting
    /// `move_ms` (the frame period, so the board interpolates over the frame).
    pub fn new(port: W, calibration: &Calibration, move_ms: u32) -> Self {
        let channels = LegId::ALL.map(|leg| Joint::ALL.map(|j| calibration.servo(leg, j).output.ssc32()));
        Ssc32 {
            port,
            channels,
            move_ms,
            line: String::with_capacity(256),
        }
    }

    /// The command line of one frame: `#<ch>P<µs>` for every joint (`LegId` order, q1..q3)
    /// then `T<ms>\r`.
    ///
    /// ```
    /// use hexabot_hw::calibration::{nominal_servos, Calibration, Pulses};
    /// let robot = hexabot::HexapodModel::default_robot();
    /// let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    /// let ssc = hexabot_hw::output::ssc32::Ssc32::new(Vec::new(), &cal, 20);
    /// let line = ssc.group_move(&Pulses([[1500; 3]; 6]));
    /// assert!(line.starts_with("#0P1500#1P1500#2P1500#4P1500"));
    /// assert!(line.ends_with("T20\r"));
    /// ```
    pub fn group_move(&self, pulses: &crate::calibration::Pulses) -> String {
        let mut line = String::with_capacity(256);
        self.encode(pulses, &mut line);
        line
    }

    fn encode(&self, pulses: &crate::calibration::Pulses, line: &mut String) {
        line.clear();
        for leg in LegId::ALL {
            for j in Joint::ALL {
                let _ = write!(
                    line,
                    "#{}P{}",
                    self.channels[leg.index()][j.index()],
                    pulses.get(leg, j)
                );
            }
        }
        let _ = write!(line, "T{}\r", self.move_ms);
    }

    /// The writer (the tests read what was sent).
    pub fn into_inner(self) -> W {
        self.port
    }
}

impl<W: Write> ServoOutput for Ssc32<W> {
    fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()> {
        let mut line = std::mem::take(&mut self.line);
        self.encode(&frame.pulses, &mut line);
        let result = self.port.write_all(line.as_bytes()).and_then(|_| self.port.flush());
        self.line = line;
        result
    }

    fn release(&mut self) -> std::io::Result<()> {
        let mut line = String::new();
        for ch in self.channels.iter().flatten() {
            let _ = write!(line, "#{ch}P0");
        }
        line.push('\r');
        self.port.write_all(line.as_bytes())?;
        self.port.flush()
    }
}

/// Open a serial port for an SSC-32 at `baud` (8 data bits, no parity, 1 stop bit).
pub fn open_serial(path: &str, baud: u32) -> std::io::Result<Box<dyn serialport::SerialPort>> {
    serialport::new(path, baud)
        .timeout(std::time::Duration::from_millis(500))
        .open()
        .map_err(std::io::Error::other)
}
