//! `hexabot export`: the leg as a URDF or a MuJoCo MJCF file, written by the library's
//! [`hexabot::export`] (which documents how the DH table becomes each format).

use crate::args::LegArg;
use crate::{leg_file, output};
use anyhow::Result;
use clap::{Args, ValueEnum};
use hexabot::export::{leg_mjcf, leg_urdf, ExportError, ServoGains};
use std::path::PathBuf;

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// URDF (ROS): links, joints, inertials, joint damping and friction.
    Urdf,
    /// MuJoCo MJCF: nested bodies, joints, inertials, gravity and position servos.
    Mjcf,
}

/// Export the leg's kinematics and inertias as URDF or MJCF.
#[derive(Debug, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    leg: LegArg,
    /// File format.
    #[arg(long, value_enum)]
    format: Format,
    /// Output file (written atomically); standard output when omitted.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Servo stiffness k_p for the MJCF position actuators and URDF effort notes, N·m/rad.
    #[arg(long, default_value_t = 8.0)]
    stiffness: f64,
    /// Servo damping k_d (MJCF actuator kv), N·m·s/rad.
    #[arg(long, default_value_t = 0.15)]
    damping: f64,
    /// Servo torque limit |τ| ≤ this (MJCF forcerange, URDF effort), N·m.
    #[arg(long, default_value_t = 1.5)]
    torque_limit: f64,
}

/// Run `hexabot export`.
pub fn run(args: &ExportArgs) -> Result<()> {
    if let Some(out) = &args.out {
        crate::output::check_out_file("--out", out)?;
    }
    let gains = ServoGains {
        kp: args.stiffness,
        kv: args.damping,
        torque_limit: args.torque_limit,
    };
    if let Err(ExportError::BadGain { name, value, bound }) = gains.validate() {
        let flag = match name {
            "kp" => "--stiffness",
            "kv" => "--damping",
            _ => "--torque-limit",
        };
        crate::bad_input!("{flag} = {value} must be a finite number {bound}");
    }
    let leg = leg_file::load(args.leg.leg.as_deref())?;
    let text = match args.format {
        Format::Urdf => leg_urdf(&leg.model, &gains),
        Format::Mjcf => leg_mjcf(&leg.model, &gains),
    };
    let text = match text {
        Ok(text) => text,
        Err(e) => crate::bad_input!("leg '{}' ({}): {e}", leg.model.name(), leg.source),
    };
    match &args.out {
        None => out!("{text}"),
        Some(path) => {
            output::write_atomic(path, text.as_bytes())?;
            eprintln!(
                "wrote {} ({:?} of leg '{}')",
                path.display(),
                args.format,
                leg.model.name()
            );
        }
    }
    Ok(())
}
