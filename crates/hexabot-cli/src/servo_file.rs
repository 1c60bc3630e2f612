//! Servo calibration files (TOML, `docs/formats/servo-calibration.md`): the 18 servos
//! (leg, joint, board, channel, `zero_us`, `us_per_rad`, `min_us`, `max_us`) and the
//! boards' settings (`[pca9685]`, `[ssc32]`), checked against the robot by
//! `hexabot_hw::calibration::Calibration::new`. Every key of a servo is required;
//! unknown keys are errors; messages name the file, the servo (its number, leg and
//! joint) and the field.

use crate::failure::Failure;
use crate::robot_file::LoadedRobot;
use anyhow::Result;
use hexabot::LegId;
use hexabot_hw::calibration::{Calibration, CalibrationError, Channel, Joint, ServoSpec};
use hexabot_hw::output::pca9685::Pca9685Settings;
use serde::Deserialize;
use std::path::Path;

/// The embedded default calibration: `models/hexabot-servos.toml`, compiled in.
pub const DEFAULT_SERVOS_TOML: &str = include_str!("../../../models/hexabot-servos.toml");
/// How the embedded default calibration is named in messages and outputs.
pub const DEFAULT_SERVOS_SOURCE: &str = "embedded default (models/hexabot-servos.toml)";
/// The SSC-32's baud rate when the file gives none.
pub const DEFAULT_BAUD: u32 = 115_200;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ServoFile {
    robot: Option<String>,
    pca9685: Option<Pca9685Entry>,
    ssc32: Option<Ssc32Entry>,
    #[serde(rename = "servo", default)]
    servos: Vec<ServoEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Pca9685Entry {
    addresses: Option<[i64; 2]>,
    oscillator_hz: Option<f64>,
    frequency_hz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Ssc32Entry {
    baud: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ServoEntry {
    leg: String,
    joint: String,
    board: i64,
    channel: i64,
    zero_us: f64,
    us_per_rad: f64,
    min_us: f64,
    max_us: f64,
}

/// A calibration read from a file (or the embedded default), checked against a robot.
#[derive(Debug, Clone)]
pub struct LoadedServos {
    /// The checked map.
    pub calibration: Calibration,
    /// The PCA9685 boards' settings (defaults where the file gives none).
    pub pca9685: Pca9685Settings,
    /// The SSC-32's baud rate.
    pub baud: u32,
    /// Where it came from.
    pub source: String,
}

/// Load the calibration at `path` (the embedded default when `None`) for `robot`.
pub fn load(path: Option<&Path>, robot: &LoadedRobot) -> Result<LoadedServos> {
    match path {
        None => parse(DEFAULT_SERVOS_TOML, DEFAULT_SERVOS_SOURCE, robot),
        Some(p) => {
            let text = crate::input::read_text(p, "servo calibration file", crate::input::MAX_TOML_BYTES)?;
            parse(&text, &p.display().to_string(), robot)
        }
    }
}

/// Parse calibration text; `source` names it in messages.
pub fn parse(text: &str, source: &str, robot: &LoadedRobot) -> Result<LoadedServos> {
    let file: ServoFile = toml::from_str(text)
        .map_err(|e| Failure::bad_input(format!("{source}: {}", crate::input::quote_message(&e.to_string()))))?;
    if let Some(name) = &file.robot {
        crate::input::check_name(source, "robot", &format!("{source}: robot"), name)?;
        if name != robot.model.name() {
            crate::bad_input!(
                "{source}: robot = \"{name}\", but the robot ({}) is named \"{}\": this calibration was made for another robot",
                robot.source,
                robot.model.name()
            );
        }
    }
    let mut specs = Vec::with_capacity(file.servos.len());
    for (i, s) in file.servos.iter().enumerate() {
        let at = format!("{source}: servo {}", i + 1);
        let Some(leg) = LegId::from_short(&s.leg) else {
            crate::bad_input!("{at}: leg = \"{}\" is not one of lf lm lr rf rm rr", s.leg);
        };
        let Some(joint) = Joint::from_name(&s.joint) else {
            crate::bad_input!(
                "{at} (leg {leg}): joint = \"{}\" is not one of coxa femur tibia",
                s.joint
            );
        };
        let small = |field: &str, v: i64| -> Result<u8> {
            match u8::try_from(v) {
                Ok(b) => Ok(b),
                Err(_) => crate::bad_input!(
                    "{at} (leg {leg} {}): {field} = {v} is not a board or channel number",
                    joint.as_str()
                ),
            }
        };
        specs.push(ServoSpec {
            leg,
            joint,
            output: Channel {
                board: small("board", s.board)?,
                channel: small("channel", s.channel)?,
            },
            zero_us: s.zero_us,
            us_per_rad: s.us_per_rad,
            min_us: s.min_us,
            max_us: s.max_us,
        });
    }
    let calibration = Calibration::new(&robot.model, &specs).map_err(|e| {
        let at = match e.location() {
            Some((entry, field)) => {
                let s = &specs[entry];
                format!(
                    "{source}: servo {} (leg {} {}), {}",
                    entry + 1,
                    s.leg,
                    s.joint.as_str(),
                    field.as_str()
                )
            }
            None => source.to_string(),
        };
        let hint = match e {
            CalibrationError::LimitOutsideRange { .. } => {
                " (the robot's joint limits must map inside the servo's pulse range: widen the range, or narrow the limits in the robot file)"
            }
            _ => "",
        };
        Failure::bad_input(format!("{at}: {e}{hint} (robot: {})", robot.source))
    })?;
    let mut pca9685 = Pca9685Settings::default();
    if let Some(p) = &file.pca9685 {
        if let Some([a0, a1]) = p.addresses {
            for (i, a) in [a0, a1].into_iter().enumerate() {
                if !(0..=0x7F).contains(&a) {
                    crate::bad_input!(
                        "{source}: pca9685.addresses[{i}] = {a:#x} is not a 7-bit I2C address (0x00–0x7f)"
                    );
                }
            }
            if a0 == a1 {
                crate::bad_input!(
                    "{source}: pca9685.addresses = [{a0:#x}, {a1:#x}]: the two boards need two addresses"
                );
            }
            pca9685.addresses = [a0 as u8, a1 as u8];
        }
        if let Some(f) = p.oscillator_hz {
            pca9685.oscillator_hz = f;
        }
        if let Some(f) = p.frequency_hz {
            pca9685.frequency_hz = f;
        }
        hexabot_hw::output::pca9685::prescale(pca9685.oscillator_hz, pca9685.frequency_hz)
            .map_err(|e| Failure::bad_input(format!("{source}: pca9685.oscillator_hz, frequency_hz: {e}")))?;
    }
    let baud = match file.ssc32.and_then(|s| s.baud) {
        None => DEFAULT_BAUD,
        Some(b) => match u32::try_from(b) {
            Ok(b) if hexabot_hw::output::ssc32::BAUD_RATES.contains(&b) => b,
            _ => crate::bad_input!(
                "{source}: ssc32.baud = {b} is not a baud rate the SSC-32 takes ({})",
                hexabot_hw::output::ssc32::BAUD_RATES.map(|b| b.to_string()).join(", ")
            ),
        },
    };
    Ok(LoadedServos {
        calibration,
        pca9685,
        baud,
        source: source.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexabot_hw::calibration::nominal_servos;

    /// The file's numbers are the nominal map rounded to 0.01 µs (µs/rad) and 0.005 µs.
    const FILE_ROUNDING_US: f64 = 0.005;

    #[test]
    fn embedded_calibration_is_the_nominal_map_of_the_default_robot() {
        let robot = crate::robot_file::load(None).unwrap();
        let file = load(None, &robot).unwrap().calibration;
        for s in nominal_servos(&robot.model) {
            let f = file.servo(s.leg, s.joint);
            assert_eq!(f.output, s.output, "{} {}", s.leg, s.joint.as_str());
            assert!((f.zero_us - s.zero_us).abs() <= FILE_ROUNDING_US);
            assert!((f.us_per_rad - s.us_per_rad).abs() <= FILE_ROUNDING_US);
            assert_eq!((f.min_us, f.max_us), (s.min_us, s.max_us));
        }
    }
}
