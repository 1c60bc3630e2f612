//! Servo calibration: which output drives each of the 18 joints, and the linear map
//! between the joint angle (rad) and the servo's pulse width (µs).
//!
//! For one servo, `pulse_us = zero_us + us_per_rad · q`, rounded to the whole
//! microsecond (the resolution of the SSC-32's `P` and of the frames every output sends);
//! the sign of `us_per_rad` is the servo's direction. The inverse is
//! `q = (pulse_us − zero_us) / us_per_rad`, so a pulse recomputes its angle to within
//! half a microsecond's worth, `0.5 / |us_per_rad|` rad.
//!
//! [`Calibration::new`] checks the servos once against the robot: every joint mapped
//! exactly once, no output channel used twice, finite numbers, a pulse range
//! `[min_us, max_us]` inside `(0, MAX_PULSE_US]`, and both joint limits of every joint
//! inside its servo's pulse range. Afterwards every angle inside the joint limits has a
//! pulse inside the servo's range. No I/O here: the command reads the file.

use hexabot::{HexapodModel, LegId};
use nalgebra::Vector3;
use thiserror::Error;

/// The three joints of a leg, named after the link each moves (`docs/conventions.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Joint {
    /// q1: about the vertical hip axis.
    Coxa,
    /// q2: lifts the femur.
    Femur,
    /// q3: the knee.
    Tibia,
}

impl Joint {
    /// The three joints in the order of q.
    pub const ALL: [Joint; 3] = [Joint::Coxa, Joint::Femur, Joint::Tibia];

    /// Index 0..3 in q.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name in files: `coxa femur tibia`.
    ///
    /// ```
    /// assert_eq!(hexabot_hw::calibration::Joint::Tibia.as_str(), "tibia");
    /// ```
    pub fn as_str(self) -> &'static str {
        ["coxa", "femur", "tibia"][self.index()]
    }

    /// The joint of a name in files.
    pub fn from_name(name: &str) -> Option<Joint> {
        Joint::ALL.into_iter().find(|j| j.as_str() == name)
    }
}

/// Servo boards a calibration may use (two PCA9685 at two addresses; the SSC-32's two
/// banks of 16).
pub const BOARDS: u8 = 2;
/// Channels per board.
pub const CHANNELS_PER_BOARD: u8 = 16;
/// Longest pulse a calibration may give, µs: half the 20 ms frame of 50 Hz servos, above
/// any hobby servo's range (typically 500–2500 µs).
pub const MAX_PULSE_US: f64 = 10_000.0;
/// Largest |µs per rad|: the whole range of [`MAX_PULSE_US`] in a thousandth of a rad.
pub const MAX_US_PER_RAD: f64 = 1e7;

/// One output channel: a board and a channel on it. On an SSC-32 the channel number is
/// `16 · board + channel` (its two banks).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Channel {
    /// Board index, `0..BOARDS`.
    pub board: u8,
    /// Channel on the board, `0..CHANNELS_PER_BOARD`.
    pub channel: u8,
}

impl Channel {
    /// The SSC-32 channel number, `16 · board + channel`.
    pub fn ssc32(self) -> u8 {
        self.board * CHANNELS_PER_BOARD + self.channel
    }
}

/// One servo as written in a calibration (plain data, pulses in µs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoSpec {
    /// The leg.
    pub leg: LegId,
    /// The joint of that leg.
    pub joint: Joint,
    /// Where the servo is plugged in.
    pub output: Channel,
    /// Pulse at q = 0, µs.
    pub zero_us: f64,
    /// Pulse change per radian, µs/rad; its sign is the servo's direction.
    pub us_per_rad: f64,
    /// Shortest pulse the servo accepts, µs.
    pub min_us: f64,
    /// Longest pulse the servo accepts, µs.
    pub max_us: f64,
}

/// A checked servo: the map of [`ServoSpec`] without its identity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// Where the servo is plugged in.
    pub output: Channel,
    /// Pulse at q = 0, µs.
    pub zero_us: f64,
    /// µs/rad, signed.
    pub us_per_rad: f64,
    /// Pulse range, µs.
    pub min_us: f64,
    /// Pulse range, µs.
    pub max_us: f64,
}

impl Servo {
    /// The pulse for angle `q` (rad), µs, not rounded and not range-checked.
    pub fn pulse_exact_us(&self, q: f64) -> f64 {
        self.zero_us + self.us_per_rad * q
    }

    /// The angle of a pulse, rad: the inverse of [`Servo::pulse_exact_us`].
    pub fn angle(&self, pulse_us: f64) -> f64 {
        (pulse_us - self.zero_us) / self.us_per_rad
    }
}

/// Which field of a servo entry a problem is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// `leg` and `joint`.
    Joint,
    /// `board`.
    Board,
    /// `channel`.
    Channel,
    /// `zero_us`.
    ZeroUs,
    /// `us_per_rad`.
    UsPerRad,
    /// `min_us`.
    MinUs,
    /// `max_us`.
    MaxUs,
}

impl Field {
    /// The key in the calibration file.
    pub fn as_str(self) -> &'static str {
        match self {
            Field::Joint => "joint",
            Field::Board => "board",
            Field::Channel => "channel",
            Field::ZeroUs => "zero_us",
            Field::UsPerRad => "us_per_rad",
            Field::MinUs => "min_us",
            Field::MaxUs => "max_us",
        }
    }
}

/// Why a calibration does not fit the robot. `entry` is the servo's index in the list
/// given (0-based), so the command can name the table of the file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CalibrationError {
    /// A joint has no servo.
    #[error("leg {leg} joint {joint} has no servo: every one of the 18 joints needs one", joint = .joint.as_str())]
    Unmapped {
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: Joint,
    },
    /// A joint has two servos.
    #[error("leg {leg} joint {joint} is mapped twice (servo {first} and servo {second}, counting from 1)", joint = .joint.as_str(), first = .first + 1, second = .entry + 1)]
    MappedTwice {
        /// The second entry.
        entry: usize,
        /// The first entry.
        first: usize,
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: Joint,
    },
    /// An output channel drives two joints.
    #[error("board {board} channel {channel} is used twice (servo {first} and servo {second}, counting from 1)", board = .output.board, channel = .output.channel, first = .first + 1, second = .entry + 1)]
    ChannelTwice {
        /// The second entry.
        entry: usize,
        /// The first entry.
        first: usize,
        /// The channel.
        output: Channel,
    },
    /// A board or channel number beyond the outputs.
    #[error("{field} = {value} is outside 0..{end}", field = .field.as_str())]
    NoSuchOutput {
        /// The entry.
        entry: usize,
        /// `Board` or `Channel`.
        field: Field,
        /// The number given.
        value: u8,
        /// One past the largest allowed.
        end: u8,
    },
    /// A pulse number is not finite or outside its domain.
    #[error("{field} = {value} {unit} is not a finite number in {domain}", field = .field.as_str())]
    BadNumber {
        /// The entry.
        entry: usize,
        /// Which number.
        field: Field,
        /// Its value.
        value: f64,
        /// Its unit.
        unit: &'static str,
        /// The allowed domain, in words.
        domain: &'static str,
    },
    /// `min_us ≥ max_us`.
    #[error("min_us = {min_us} µs is not below max_us = {max_us} µs")]
    EmptyRange {
        /// The entry.
        entry: usize,
        /// µs.
        min_us: f64,
        /// µs.
        max_us: f64,
    },
    /// The robot gives no limits for the joint, so no pulse range can hold its motion.
    #[error("leg {leg} joint {joint} has no joint limits in the robot file: a servo's pulse range must contain them", joint = .joint.as_str())]
    NoJointLimits {
        /// The entry.
        entry: usize,
        /// The leg.
        leg: LegId,
        /// The joint.
        joint: Joint,
    },
    /// A joint limit maps to a pulse outside the servo's range.
    #[error("the joint's {side} limit {limit_deg:.3} deg ({limit:.6} rad) maps to {pulse_us:.1} µs, outside [min_us, max_us] = [{min_us}, {max_us}] µs", limit_deg = .limit.to_degrees())]
    LimitOutsideRange {
        /// The entry.
        entry: usize,
        /// `lower` or `upper`.
        side: &'static str,
        /// The joint limit, rad.
        limit: f64,
        /// Its pulse, µs.
        pulse_us: f64,
        /// µs.
        min_us: f64,
        /// µs.
        max_us: f64,
        /// The field the pulse passes (`min_us` or `max_us`).
        field: Field,
    },
}

impl CalibrationError {
    /// The entry (0-based) and field the problem is in, when it is in one entry.
    pub fn location(&self) -> Option<(usize, Field)> {
        match *self {
            CalibrationError::Unmapped { .. } => None,
            CalibrationError::MappedTwice { entry, .. } => Some((entry, Field::Joint)),
            CalibrationError::ChannelTwice { entry, .. } => Some((entry, Field::Channel)),
            CalibrationError::NoSuchOutput { entry, field, .. } => Some((entry, field)),
            CalibrationError::BadNumber { entry, field, .. } => Some((entry, field)),
            CalibrationError::EmptyRange { entry, .. } => Some((entry, Field::MinUs)),
            CalibrationError::NoJointLimits { entry, .. } => Some((entry, Field::Joint)),
            CalibrationError::LimitOutsideRange { entry, field, .. } => Some((entry, field)),
        }
    }
}

/// An angle whose pulse is outside its servo's range (only for angles outside the
/// joint limits, which a checked calibration's range contains).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error("leg {leg} joint {joint}: q = {q:.6} rad maps to {pulse_us:.1} µs, outside the servo's range [{min_us}, {max_us}] µs", joint = .joint.as_str())]
pub struct PulseError {
    /// The leg.
    pub leg: LegId,
    /// The joint.
    pub joint: Joint,
    /// The angle, rad.
    pub q: f64,
    /// Its pulse, µs (not rounded).
    pub pulse_us: f64,
    /// µs.
    pub min_us: f64,
    /// µs.
    pub max_us: f64,
}

/// The 18 pulses of one frame, µs, by leg and joint (the order of q).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pulses(pub [[u16; 3]; 6]);

impl Pulses {
    /// The pulse of one joint, µs.
    pub fn get(&self, leg: LegId, joint: Joint) -> u16 {
        self.0[leg.index()][joint.index()]
    }
}

/// The 18 servos, checked against a robot ([`Calibration::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    servos: [[Servo; 3]; 6],
}

fn number(
    entry: usize,
    field: Field,
    value: f64,
    ok: bool,
    unit: &'static str,
    domain: &'static str,
) -> Result<(), CalibrationError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(CalibrationError::BadNumber {
            entry,
            field,
            value,
            unit,
            domain,
        })
    }
}

impl Calibration {
    /// Check `servos` against `model` (module documentation) and build the map.
    ///
    /// ```
    /// use hexabot_hw::calibration::{Calibration, Channel, Joint, ServoSpec};
    /// let robot = hexabot::HexapodModel::default_robot();
    /// let mut servos = Vec::new();
    /// for (i, leg) in hexabot::LegId::ALL.into_iter().enumerate() {
    ///     for joint in Joint::ALL {
    ///         let output = Channel { board: (i / 3) as u8, channel: (4 * (i % 3) + joint.index()) as u8 };
    ///         // 2000/π µs/rad (180° over 500–2500 µs), centred on the joint's range
    ///         let limits = robot.leg(leg).model.joint(joint.index()).limits.unwrap();
    ///         let mid = 0.5 * (limits.lower + limits.upper);
    ///         let k = 2000.0 / std::f64::consts::PI;
    ///         servos.push(ServoSpec { leg, joint, output, zero_us: 1500.0 - k * mid, us_per_rad: k,
    ///                                 min_us: 500.0, max_us: 2500.0 });
    ///     }
    /// }
    /// let cal = Calibration::new(&robot, &servos).unwrap();
    /// let pulses = cal.pulses(&robot.standing_state().q).unwrap();
    /// assert!(pulses.0.iter().flatten().all(|&p| (500..=2500).contains(&p)));
    /// ```
    pub fn new(model: &HexapodModel, servos: &[ServoSpec]) -> Result<Calibration, CalibrationError> {
        let mut found: [[Option<(usize, Servo)>; 3]; 6] = [[None; 3]; 6];
        let mut used: Vec<(Channel, usize)> = Vec::with_capacity(servos.len());
        for (entry, s) in servos.iter().enumerate() {
            if s.output.board >= BOARDS {
                return Err(CalibrationError::NoSuchOutput {
                    entry,
                    field: Field::Board,
                    value: s.output.board,
                    end: BOARDS,
                });
            }
            if s.output.channel >= CHANNELS_PER_BOARD {
                return Err(CalibrationError::NoSuchOutput {
                    entry,
                    field: Field::Channel,
                    value: s.output.channel,
                    end: CHANNELS_PER_BOARD,
                });
            }
            if let Some(&(_, first)) = used.iter().find(|(c, _)| *c == s.output) {
                return Err(CalibrationError::ChannelTwice {
                    entry,
                    first,
                    output: s.output,
                });
            }
            used.push((s.output, entry));
            let in_range = |v: f64| v > 0.0 && v <= MAX_PULSE_US;
            const RANGE: &str = "(0, 10000] µs";
            number(entry, Field::MinUs, s.min_us, in_range(s.min_us), "µs", RANGE)?;
            number(entry, Field::MaxUs, s.max_us, in_range(s.max_us), "µs", RANGE)?;
            number(entry, Field::ZeroUs, s.zero_us, s.zero_us.abs() <= 1e9, "µs", "±1e9 µs")?;
            let gain = s.us_per_rad.abs();
            number(
                entry,
                Field::UsPerRad,
                s.us_per_rad,
                gain > 0.0 && gain <= MAX_US_PER_RAD,
                "µs/rad",
                "0 < |us_per_rad| ≤ 1e7 µs/rad",
            )?;
            if s.min_us >= s.max_us {
                return Err(CalibrationError::EmptyRange {
                    entry,
                    min_us: s.min_us,
                    max_us: s.max_us,
                });
            }
            let slot = &mut found[s.leg.index()][s.joint.index()];
            if let Some((first, _)) = *slot {
                return Err(CalibrationError::MappedTwice {
                    entry,
                    first,
                    leg: s.leg,
                    joint: s.joint,
                });
            }
            let servo = Servo {
                output: s.output,
                zero_us: s.zero_us,
                us_per_rad: s.us_per_rad,
                min_us: s.min_us,
                max_us: s.max_us,
            };
            // Both joint limits inside the pulse range: the map is linear, so then every
            // angle between them is too.
            let Some(limits) = model.leg(s.leg).model.joint(s.joint.index()).limits else {
                return Err(CalibrationError::NoJointLimits {
                    entry,
                    leg: s.leg,
                    joint: s.joint,
                });
            };
            for (side, limit) in [("lower", limits.lower), ("upper", limits.upper)] {
                let pulse_us = servo.pulse_exact_us(limit);
                let field = if pulse_us < s.min_us {
                    Some(Field::MinUs)
                } else if pulse_us > s.max_us {
                    Some(Field::MaxUs)
                } else {
                    None
                };
                if let Some(field) = field {
                    return Err(CalibrationError::LimitOutsideRange {
                        entry,
                        side,
                        limit,
                        pulse_us,
                        min_us: s.min_us,
                        max_us: s.max_us,
                        field,
                    });
                }
            }
            *slot = Some((entry, servo));
        }
        let mut out = [[None::<Servo>; 3]; 6];
        for leg in LegId::ALL {
            for joint in Joint::ALL {
                match found[leg.index()][joint.index()] {
                    Some((_, s)) => out[leg.index()][joint.index()] = Some(s),
                    None => return Err(CalibrationError::Unmapped { leg, joint }),
                }
            }
        }
        Ok(Calibration {
            servos: out.map(|leg| leg.map(|s| s.expect("every joint checked above"))),
        })
    }

    /// The servo of one joint.
    pub fn servo(&self, leg: LegId, joint: Joint) -> &Servo {
        &self.servos[leg.index()][joint.index()]
    }

    /// The pulse of one joint at angle `q` (rad), rounded to the whole µs; an angle whose
    /// pulse leaves the servo's range (or is not finite) is refused.
    pub fn pulse_us(&self, leg: LegId, joint: Joint, q: f64) -> Result<u16, PulseError> {
        let s = self.servo(leg, joint);
        let exact = s.pulse_exact_us(q);
        let rounded = exact.round();
        if rounded >= s.min_us.ceil() && rounded <= s.max_us.floor() {
            Ok(rounded as u16) // ≤ MAX_PULSE_US, so it fits
        } else {
            Err(PulseError {
                leg,
                joint,
                q,
                pulse_us: if exact.is_finite() { exact } else { f64::MAX },
                min_us: s.min_us,
                max_us: s.max_us,
            })
        }
    }

    /// The 18 pulses of a frame of joint angles (rad, `LegId` order).
    pub fn pulses(&self, q: &hexabot::PerLeg<Vector3<f64>>) -> Result<Pulses, PulseError> {
        let mut out = Pulses::default();
        for leg in LegId::ALL {
            for joint in Joint::ALL {
                out.0[leg.index()][joint.index()] = self.pulse_us(leg, joint, q[leg][joint.index()])?;
            }
        }
        Ok(out)
    }

    /// The angle of a pulse of one joint, rad ([`Servo::angle`]).
    pub fn angle(&self, leg: LegId, joint: Joint, pulse_us: f64) -> f64 {
        self.servo(leg, joint).angle(pulse_us)
    }

    /// Every servo, by leg and joint.
    pub fn servos(&self) -> impl Iterator<Item = (LegId, Joint, &Servo)> {
        LegId::ALL
            .into_iter()
            .flat_map(move |leg| Joint::ALL.into_iter().map(move |j| (leg, j, self.servo(leg, j))))
    }
}

/// µs per rad of a nominal hobby servo: 2000 µs over 180°.
pub const NOMINAL_US_PER_RAD: f64 = 2000.0 / std::f64::consts::PI;
/// The nominal servo's pulse range, µs.
pub const NOMINAL_RANGE_US: (f64, f64) = (500.0, 2500.0);

/// Nominal servos for a robot whose joints all have limits: [`NOMINAL_US_PER_RAD`] over
/// [`NOMINAL_RANGE_US`], 1500 µs at the middle of each joint's range; the left legs on
/// board 0 and the right legs on board 1, leg k of a side on channels 4k, 4k + 1, 4k + 2
/// (coxa, femur, tibia); the right side's servos mounted mirrored (negative µs/rad).
/// The embedded default calibration (`models/hexabot-servos.toml`) is this map for the
/// default robot, rounded to 0.01 µs. A joint without limits gets a range centred on 0.
pub fn nominal_servos(model: &HexapodModel) -> Vec<ServoSpec> {
    let mut out = Vec::with_capacity(18);
    for leg in LegId::ALL {
        let right = leg.index() >= 3;
        for joint in Joint::ALL {
            let mid = model
                .leg(leg)
                .model
                .joint(joint.index())
                .limits
                .map(|l| 0.5 * (l.lower + l.upper))
                .unwrap_or(0.0);
            let us_per_rad = if right { -NOMINAL_US_PER_RAD } else { NOMINAL_US_PER_RAD };
            out.push(ServoSpec {
                leg,
                joint,
                output: Channel {
                    board: u8::from(right),
                    channel: (4 * (leg.index() % 3) + joint.index()) as u8,
                },
                zero_us: 1500.0 - us_per_rad * mid,
                us_per_rad,
                min_us: NOMINAL_RANGE_US.0,
                max_us: NOMINAL_RANGE_US.1,
            });
        }
    }
    out
}
