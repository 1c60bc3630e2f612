//! `hexabot servo pulses`: the 18 servo pulses of a pose through a calibration, so a
//! builder can check the calibration one servo at a time (a multimeter, a servo tester)
//! before the robot moves.

use crate::failure::Failure;
use crate::report::body_pose::{pose_error_message, PoseErrorLeg};
use crate::{joints, robot_file, servo_file};
use anyhow::Result;
use clap::{Args, Subcommand};
use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose};
use hexabot::{HexapodState, LegId};
use hexabot_hw::calibration::Joint;
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::json;
use std::path::PathBuf;

/// Servos: calibration checks.
#[derive(Debug, Subcommand)]
pub enum ServoCmd {
    /// The 18 pulses (µs) of a pose: --q, --pose or --standing, through the calibration.
    Pulses(PulsesArgs),
}

impl ServoCmd {
    /// Did the user ask for JSON?
    pub fn json(&self) -> bool {
        match self {
            ServoCmd::Pulses(a) => a.json,
        }
    }
}

/// Options of `hexabot servo pulses`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("pose_source").required(true).args(["q", "pose", "standing"])))]
pub struct PulsesArgs {
    /// Robot file (TOML); the embedded default robot when omitted.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Servo calibration file (TOML); the embedded default (models/hexabot-servos.toml) when omitted.
    #[arg(long, value_name = "FILE")]
    pub servos: Option<PathBuf>,
    /// 18 joint angles, legs lf lm lr rf rm rr, q1,q2,q3 each; rad (deg with --deg).
    #[arg(long, value_name = "Q1,...,Q18", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// A body pose with the feet planted: X,Y,Z (robot file's length unit, from standing),
    /// ROLL,PITCH,YAW (rad, deg with --deg).
    #[arg(long, value_name = "X,Y,Z,ROLL,PITCH,YAW", allow_hyphen_values = true)]
    pub pose: Option<String>,
    /// The robot's standing pose.
    #[arg(long)]
    pub standing: bool,
    /// Angles of --q and --pose are in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Print JSON (angles in rad, pulses in µs).
    #[arg(long)]
    pub json: bool,
}

/// Run `hexabot servo ...`.
pub fn run(cmd: &ServoCmd) -> Result<()> {
    match cmd {
        ServoCmd::Pulses(a) => pulses(a),
    }
}

/// One servo of the report.
#[derive(Debug, Serialize)]
struct ServoRow {
    leg: &'static str,
    joint: &'static str,
    board: u8,
    channel: u8,
    ssc32_channel: u8,
    /// rad.
    q: f64,
    /// µs.
    pulse: u16,
}

/// The report of `servo pulses`, printed as JSON or as a table.
#[derive(Debug, Serialize)]
struct PulsesReport {
    robot_source: String,
    servos_source: String,
    pose: String,
    angle_unit: &'static str,
    pulse_unit: &'static str,
    servos: Vec<ServoRow>,
}

fn pulses(args: &PulsesArgs) -> Result<()> {
    let robot = robot_file::load(args.robot.as_deref())?;
    let servos = servo_file::load(args.servos.as_deref(), &robot)?;
    let model = &robot.model;
    let angle = if args.deg { "deg" } else { "rad" };
    let to_rad = |v: f64| if args.deg { v.to_radians() } else { v };
    let (q, pose) = if let Some(text) = &args.q {
        let v = joints::parse_numbers(
            text,
            "--q",
            &format!("18 joint angles in {angle}, legs lf lm lr rf rm rr, q1,q2,q3 each"),
        )?;
        let Ok(v18) = <[f64; 18]>::try_from(v.iter().map(|&x| to_rad(x)).collect::<Vec<_>>()) else {
            crate::bad_input!("--q: expected 18 joint angles (6 legs × q1,q2,q3), got {}", v.len());
        };
        let state = HexapodState::from_joints(model, model.standing_state().world_from_body, &v18)
            .map_err(|e| Failure::bad_input(format!("--q: {e} ({})", robot.source)))?;
        (state.q, format!("--q {text} {angle}"))
    } else if let Some(text) = &args.pose {
        let lu = robot.length_unit;
        let v = joints::parse_numbers(
            text,
            "--pose",
            &format!("X,Y,Z in {} and ROLL,PITCH,YAW in {angle}", lu.as_str()),
        )?;
        let [x, y, z, roll, pitch, yaw] = v[..] else {
            crate::bad_input!("--pose: expected 6 values X,Y,Z,ROLL,PITCH,YAW, got {}", v.len());
        };
        let body_pose = BodyPose {
            translation: Vector3::new(lu.unit_to_si(x), lu.unit_to_si(y), lu.unit_to_si(z)),
            roll: to_rad(roll),
            pitch: to_rad(pitch),
            yaw: to_rad(yaw),
        };
        let state = solve_body_pose(model, &body_pose).map_err(|e| {
            Failure::new(
                "unreachable",
                format!(
                    "{}: body pose --pose {text}: {}",
                    robot.source,
                    pose_error_message(&robot, &e)
                ),
            )
            .with_details(json!({ "legs": PoseErrorLeg::all(&robot, &e) }))
        })?;
        (state.q, format!("--pose {text} ({} and {angle})", lu.as_str()))
    } else {
        (model.standing_state().q, "standing".to_string())
    };
    let cal = &servos.calibration;
    let pulses = cal
        .pulses(&q)
        .map_err(|e| Failure::bad_input(format!("{}: {e}", servos.source)))?;
    let rows = LegId::ALL
        .iter()
        .flat_map(|&leg| {
            Joint::ALL.map(|j| {
                let out = cal.servo(leg, j).output;
                ServoRow {
                    leg: leg.short(),
                    joint: j.as_str(),
                    board: out.board,
                    channel: out.channel,
                    ssc32_channel: out.ssc32(),
                    q: q[leg][j.index()],
                    pulse: pulses.get(leg, j),
                }
            })
        })
        .collect();
    let report = PulsesReport {
        robot_source: robot.source.clone(),
        servos_source: servos.source.clone(),
        pose,
        angle_unit: "rad",
        pulse_unit: "us",
        servos: rows,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    outln!(
        "servo pulses for {} (robot: {}; servos: {})",
        report.pose,
        report.robot_source,
        report.servos_source
    );
    outln!(
        "  {:<4} {:<6} {:>5} {:>7} {:>6} {:>10} {:>10}",
        "leg",
        "joint",
        "board",
        "channel",
        "ssc32",
        "q [deg]",
        "pulse [us]"
    );
    for r in &report.servos {
        outln!(
            "  {:<4} {:<6} {:>5} {:>7} {:>6} {:>10.3} {:>10}",
            r.leg,
            r.joint,
            r.board,
            r.channel,
            r.ssc32_channel,
            r.q.to_degrees(),
            r.pulse
        );
    }
    Ok(())
}
