//! What the robot's exports add to the model: its servos and its contact with the floor.

use super::{ExportError, ServoGains};

/// The robot's servos and floor contact, for [`robot_mjcf`](super::robot_mjcf) and
/// [`robot_urdf`](super::robot_urdf).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotExport {
    /// The same position servo at each of the 18 joints.
    pub servo: ServoGains,
    /// Sliding friction coefficient μ of every contact with the floor (MJCF pairs), ≥ 0.
    pub friction: f64,
    /// Also let every link (not only the feet and the body) touch the floor.
    pub link_contacts: bool,
}

/// Rubber on a hard floor: μ ≈ 1 (MuJoCo's default sliding friction, too).
pub const DEFAULT_FRICTION: f64 = 1.0;

/// MuJoCo's default torsional and rolling friction of a contact (m): small, so a sphere
/// can still pivot and roll a little, as a rubber foot tip does.
pub const TORSIONAL_ROLLING_FRICTION: [f64; 3] = [0.005, 0.0001, 0.0001];

impl Default for RobotExport {
    /// [`ServoGains::default`], μ = [`DEFAULT_FRICTION`], feet and body touching the floor.
    fn default() -> Self {
        RobotExport {
            servo: ServoGains::default(),
            friction: DEFAULT_FRICTION,
            link_contacts: false,
        }
    }
}

impl RobotExport {
    /// Checks the servo gains and that μ is finite and ≥ 0.
    pub fn validate(&self) -> Result<(), ExportError> {
        self.servo.validate()?;
        if !self.friction.is_finite() || self.friction < 0.0 {
            return Err(ExportError::BadGain {
                name: "friction",
                value: self.friction,
                bound: "≥ 0",
            });
        }
        Ok(())
    }
}
