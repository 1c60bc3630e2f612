//! What the drive tests share: a servo output that records what it is sent.

use hexabot_hw::output::{Frame, ServoOutput};

/// Every frame sent, and the releases.
#[derive(Default)]
pub struct Recorder {
    pub frames: Vec<Frame>,
    /// The number of frames sent before each release.
    pub released_after: Vec<usize>,
}

impl ServoOutput for Recorder {
    fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()> {
        self.frames.push(*frame);
        Ok(())
    }
    fn release(&mut self) -> std::io::Result<()> {
        self.released_after.push(self.frames.len());
        Ok(())
    }
}
