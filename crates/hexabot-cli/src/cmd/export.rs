//! `hexabot export`: the leg or the whole robot as a URDF or a MuJoCo MJCF file, written
//! by the library's [`hexabot::export`] (which documents how the model becomes each
//! format).

use crate::args::LegArg;
use crate::{leg_file, output, robot_file};
use anyhow::Result;
use clap::{Args, ValueEnum};
use hexabot::export::{leg_mjcf, leg_urdf, robot_mjcf, robot_urdf, ExportError, RobotExport, ServoGains};
use std::path::PathBuf;

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// URDF (ROS): links with geometry, joints, inertials, joint damping and friction.
    Urdf,
    /// MuJoCo MJCF: nested bodies with geometry, joints, inertials, gravity and position
    /// servos (the robot: a floor, contacts and a standing keyframe too).
    Mjcf,
}

/// Export the leg's or the robot's kinematics, inertias and geometry as URDF or MJCF.
#[derive(Debug, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    leg: LegArg,
    /// Export the six-legged robot instead of a leg: a robot file (TOML), or the embedded
    /// default robot (models/hexabot.toml) when FILE is omitted.
    #[arg(long, value_name = "FILE", num_args = 0..=1, conflicts_with = "leg")]
    robot: Option<Option<PathBuf>>,
    /// File format.
    #[arg(long, value_enum)]
    format: Format,
    /// Output file (written atomically); standard output when omitted.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Servo stiffness k_p of the MJCF position actuators, N·m/rad [default: the robot
    /// file's [servo], else 8].
    #[arg(long)]
    stiffness: Option<f64>,
    /// Servo damping k_d (MJCF actuator kv), N·m·s/rad [default: the robot file's
    /// [servo], else 0.15].
    #[arg(long)]
    damping: Option<f64>,
    /// Servo torque limit |τ| ≤ this (MJCF forcerange, URDF effort), N·m [default: the
    /// robot file's [servo], else 1.5].
    #[arg(long)]
    torque_limit: Option<f64>,
    /// With --robot: sliding friction coefficient μ of the contacts with the floor (MJCF).
    #[arg(long, default_value_t = hexabot::export::DEFAULT_FRICTION, requires = "robot")]
    friction: f64,
    /// With --robot: every link touches the floor too, not only the feet and the body (MJCF).
    #[arg(long, requires = "robot")]
    link_contacts: bool,
}

/// Run `hexabot export`.
pub fn run(args: &ExportArgs) -> Result<()> {
    if let Some(out) = &args.out {
        crate::output::check_out_file("--out", out)?;
    }
    let robot = match &args.robot {
        None => None,
        Some(path) => Some(robot_file::load(path.as_deref())?),
    };
    let base = robot.as_ref().and_then(|r| r.servo).unwrap_or_default();
    let gains = ServoGains {
        kp: args.stiffness.unwrap_or(base.kp),
        kv: args.damping.unwrap_or(base.kv),
        torque_limit: args.torque_limit.unwrap_or(base.torque_limit),
    };
    let options = RobotExport {
        servo: gains,
        friction: args.friction,
        link_contacts: args.link_contacts,
    };
    if let Err(ExportError::BadGain { name, value, bound }) = options.validate() {
        let flag = match name {
            "kp" => "--stiffness",
            "kv" => "--damping",
            "friction" => "--friction",
            _ => "--torque-limit",
        };
        crate::bad_input!("{flag} = {value} must be a finite number {bound}");
    }
    let (text, what) = match &robot {
        Some(robot) => {
            let text = match args.format {
                Format::Urdf => robot_urdf(&robot.model, &options),
                Format::Mjcf => robot_mjcf(&robot.model, &options),
            };
            match text {
                Ok(text) => (text, format!("robot '{}'", robot.model.name())),
                Err(e) => crate::bad_input!("robot '{}' ({}): {e}", robot.model.name(), robot.source),
            }
        }
        None => {
            let leg = leg_file::load(args.leg.leg.as_deref())?;
            let text = match args.format {
                Format::Urdf => leg_urdf(&leg.model, &gains),
                Format::Mjcf => leg_mjcf(&leg.model, &gains),
            };
            match text {
                Ok(text) => (text, format!("leg '{}'", leg.model.name())),
                Err(e) => crate::bad_input!("leg '{}' ({}): {e}", leg.model.name(), leg.source),
            }
        }
    };
    match &args.out {
        None => out!("{text}"),
        Some(path) => {
            output::write_atomic(path, text.as_bytes())?;
            crate::stderr::noteln!("wrote {} ({:?} of {what})", path.display(), args.format);
        }
    }
    Ok(())
}
