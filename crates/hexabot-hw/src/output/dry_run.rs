//! The dry run: every frame as one CSV row, no device. Columns (`docs/formats/drive-log.md`):
//! `t [s]`, the 18 joint angles `<leg>_q<j> [rad]` and the 18 pulses `<leg>_q<j>_pulse [us]`,
//! legs in `LegId` order (`lf lm lr rf rm rr`), joints q1 q2 q3 (coxa, femur, tibia).
//! Numbers are Rust's shortest round-trip decimal, so the angles read back bit for bit.
//! A release is one last row: the time and angles of the last frame sent (the pose the
//! servos were let go in) and every pulse 0 (no pulse, as the SSC-32's `P0`).

use super::{Frame, ServoOutput};
use crate::calibration::Joint;
use hexabot::LegId;
use std::fmt::Write as _;
use std::io::Write;

/// The header row's cells.
///
/// ```
/// let h = hexabot_hw::output::dry_run::header();
/// assert_eq!(h.len(), 37);
/// assert_eq!((h[0].as_str(), h[1].as_str(), h[19].as_str()), ("t [s]", "lf_q1 [rad]", "lf_q1_pulse [us]"));
/// ```
pub fn header() -> Vec<String> {
    let mut h = vec!["t [s]".to_string()];
    for suffix in ["[rad]", "_pulse [us]"] {
        for leg in LegId::ALL {
            for j in 1..=3 {
                let sep = if suffix.starts_with('_') { "" } else { " " };
                h.push(format!("{}_q{j}{sep}{suffix}", leg.short()));
            }
        }
    }
    h
}

/// A CSV log on a writer.
pub struct DryRun<W: Write> {
    out: W,
    header_written: bool,
    row: String,
    /// The last frame written (a release row repeats its time and angles).
    last: Option<Frame>,
}

impl<W: Write> DryRun<W> {
    /// Log to `out` (the header goes before the first frame).
    pub fn new(out: W) -> Self {
        DryRun {
            out,
            header_written: false,
            row: String::with_capacity(1024),
            last: None,
        }
    }

    /// The writer.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> ServoOutput for DryRun<W> {
    fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()> {
        self.write_row(frame, false)?;
        self.last = Some(*frame);
        Ok(())
    }

    /// The release row (module documentation); nothing if no frame was sent.
    fn release(&mut self) -> std::io::Result<()> {
        if let Some(last) = self.last {
            self.write_row(&last, true)?;
        }
        self.out.flush()
    }
}

impl<W: Write> DryRun<W> {
    /// One row: the frame's time and angles, and its pulses (every one 0 if `released`).
    fn write_row(&mut self, frame: &Frame, released: bool) -> std::io::Result<()> {
        if !self.header_written {
            writeln!(self.out, "{}", header().join(","))?;
            self.header_written = true;
        }
        let row = &mut self.row;
        row.clear();
        let _ = write!(row, "{}", frame.t);
        for leg in LegId::ALL {
            for j in 0..3 {
                let _ = write!(row, ",{}", frame.q[leg][j]);
            }
        }
        for leg in LegId::ALL {
            for j in Joint::ALL {
                let pulse = if released { 0 } else { frame.pulses.get(leg, j) };
                let _ = write!(row, ",{pulse}");
            }
        }
        row.push('\n');
        self.out.write_all(row.as_bytes())
    }
}
