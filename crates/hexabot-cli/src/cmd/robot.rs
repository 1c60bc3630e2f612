//! `hexabot robot show` and `hexabot robot pose`: the robot's legs, mounts and standing
//! pose; the 18 joint angles for a body pose with the feet planted.

use crate::failure::Failure;
use crate::robot_file::LoadedRobot;
use crate::units::{AngleUnit, LengthUnit};
use crate::{joints, robot_file};
use anyhow::Result;
use clap::{Args, Subcommand};
use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose, BodyPoseError, LegPoseError};
use hexabot::hexapod::robot::feet_in_world;
use hexabot::ik::IkError;
use hexabot::kinematics::singularity::Locus;
use hexabot::LegId;
use nalgebra::Vector3;
use serde_json::json;
use std::path::PathBuf;

/// The whole robot.
#[derive(Debug, Subcommand)]
pub enum RobotCmd {
    /// Print the body, the six legs' mount poses and models, the standing pose and limits.
    Show(ShowArgs),
    /// Joint angles of all six legs for a body pose (translation, roll/pitch/yaw) with the feet planted.
    Pose(PoseArgs),
}

/// Options of `hexabot robot show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// Robot file (TOML); the embedded default robot (models/hexabot.toml) when omitted.
    pub robot: Option<PathBuf>,
    /// Print JSON (lengths in the robot file's unit, angles in rad).
    #[arg(long)]
    pub json: bool,
}

/// Options of `hexabot robot pose`.
#[derive(Debug, Args)]
pub struct PoseArgs {
    /// Robot file (TOML); the embedded default robot when omitted.
    pub robot: Option<PathBuf>,
    /// Body translation from the standing pose, X,Y,Z in the robot file's length unit.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, default_value = "0,0,0")]
    pub translate: String,
    /// Body roll, pitch, yaw about its own axes (R = Rz·Ry·Rx), rad (deg with --deg).
    #[arg(
        long,
        value_name = "ROLL,PITCH,YAW",
        allow_hyphen_values = true,
        default_value = "0,0,0"
    )]
    pub rpy: String,
    /// --rpy is in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Print JSON (angles in rad).
    #[arg(long)]
    pub json: bool,
}

impl RobotCmd {
    /// Did the user ask for JSON?
    pub fn json(&self) -> bool {
        match self {
            RobotCmd::Show(a) => a.json,
            RobotCmd::Pose(a) => a.json,
        }
    }
}

/// Run `hexabot robot ...`.
pub fn run(cmd: &RobotCmd) -> Result<()> {
    match cmd {
        RobotCmd::Show(a) => show(a),
        RobotCmd::Pose(a) => pose(a),
    }
}

fn show(args: &ShowArgs) -> Result<()> {
    let robot = robot_file::load(args.robot.as_deref())?;
    let m = &robot.model;
    let lu = robot.length_unit;
    let l = lu.as_str();
    let s = |v: f64| lu.si_to_unit(v);
    let standing = m.standing_state();
    let feet = feet_in_world(m, &standing);
    if args.json {
        let legs: Vec<_> = LegId::ALL
            .iter()
            .map(|&id| {
                let leg = m.leg(id);
                let t = leg.body_from_leg_base.translation.vector;
                let (roll, pitch, yaw) = leg.body_from_leg_base.rotation.euler_angles();
                let n = leg.neutral_foot_in_body;
                let q = standing.q[id];
                json!({
                    "id": id.short(), "name": leg.name, "model_source": robot.leg_sources[id.index()],
                    "mount": [s(t.x), s(t.y), s(t.z)], "mount_rpy": [roll, pitch, yaw],
                    "neutral_foot_in_body": [s(n.x), s(n.y), s(n.z)],
                    "standing_q": [q.x, q.y, q.z],
                    "standing_foot_in_world": [s(feet[id].x), s(feet[id].y), s(feet[id].z)],
                    "lengths": {"r0": s(leg.geometry.r0), "l1": s(leg.geometry.l1), "l2": s(leg.geometry.l2), "l3": s(leg.geometry.l3)},
                    "limits": (0..3).map(|j| leg.model.joint(j).limits.map(|lim| [lim.lower, lim.upper])).collect::<Vec<_>>(),
                })
            })
            .collect();
        let b = m.body();
        let out = json!({
            "name": m.name(), "source": robot.source, "length_unit": l, "angle_unit": "rad", "mass_unit": "kg",
            "file_angle_unit": robot.angle_unit.as_str(),
            "body": {
                "mass": b.mass, "com": [s(b.com_in_body.x), s(b.com_in_body.y), s(b.com_in_body.z)],
                "outline": b.outline_in_body.iter().map(|p| [s(p.x), s(p.y)]).collect::<Vec<_>>(),
            },
            "standing": {"body_height": s(m.body_height())},
            "limits": {
                "joint_rate": m.limits().joint_rate.as_slice(), "joint_rate_unit": "rad/s",
                "singularity_knee_angle": m.limits().singularity.knee_angle,
                "singularity_coxa_distance": s(m.limits().singularity.coxa_distance),
            },
            "legs": legs,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let b = m.body();
    println!("robot '{}' ({})", m.name(), robot.source);
    println!("body frame: x forward, y left, z up; origin at the middle of the body at hip height");
    println!(
        "body: mass {} kg, centre of mass ({:.1}, {:.1}, {:.1}) {l}, outline of {} vertices",
        b.mass,
        s(b.com_in_body.x),
        s(b.com_in_body.y),
        s(b.com_in_body.z),
        b.outline_in_body.len()
    );
    println!("standing: body {:.1} {l} above the ground", s(m.body_height()));
    let lim = m.limits();
    println!(
        "limits: joint rates ({:.2}, {:.2}, {:.2}) rad/s; singularity margins {:.1} deg (knee), {:.1} {l} (hip axis)",
        lim.joint_rate.x,
        lim.joint_rate.y,
        lim.joint_rate.z,
        lim.singularity.knee_angle.to_degrees(),
        s(lim.singularity.coxa_distance)
    );
    println!(
        "  {:<3} {:<14} {:>26} {:>9} {:>20} {:>24}  model",
        "leg",
        "name",
        format!("mount xyz [{l}]"),
        "yaw [deg]",
        format!("neutral foot [{l}]"),
        "standing q [deg]"
    );
    for id in LegId::ALL {
        let leg = m.leg(id);
        let t = leg.body_from_leg_base.translation.vector;
        let yaw = leg.body_from_leg_base.rotation.euler_angles().2;
        let n = leg.neutral_foot_in_body;
        let q = standing.q[id].map(f64::to_degrees);
        println!(
            "  {:<3} {:<14} {:>26} {:>9.1} {:>20} {:>24}  {}",
            id.short(),
            leg.name,
            format!("({:.1}, {:.1}, {:.1})", s(t.x), s(t.y), s(t.z)),
            yaw.to_degrees(),
            format!("({:.1}, {:.1})", s(n.x), s(n.y)),
            format!("({:.1}, {:.1}, {:.1})", q.x, q.y, q.z),
            robot.leg_sources[id.index()]
        );
    }
    Ok(())
}

/// Each leg that cannot take a body pose: `{leg, kind, message}` (kind `unreachable`,
/// `outside_limits`, `near_singular` or `ik`), as in `--json` errors and the 3D view;
/// the messages in the robot file's units.
pub fn pose_error_legs(robot: &LoadedRobot, e: &BodyPoseError) -> serde_json::Value {
    let legs: Vec<_> = e
        .legs
        .iter()
        .filter_map(|(id, err)| {
            err.as_ref().map(|err| {
                let kind = match err {
                    LegPoseError::Ik(IkError::Unreachable { .. }) => "unreachable",
                    LegPoseError::Ik(IkError::OutsideLimits { .. }) => "outside_limits",
                    LegPoseError::NearSingular { .. } => "near_singular",
                    LegPoseError::Ik(_) => "ik",
                };
                json!({"leg": id.short(), "kind": kind, "message": leg_pose_message(robot, err)})
            })
        })
        .collect();
    json!(legs)
}

/// `N of 6 legs cannot take the body pose: lf: reason; …`, in the robot file's units.
pub fn pose_error_message(robot: &LoadedRobot, e: &BodyPoseError) -> String {
    let reasons: Vec<String> = e
        .legs
        .iter()
        .filter_map(|(id, err)| {
            err.as_ref()
                .map(|err| format!("{id}: {}", leg_pose_message(robot, err)))
        })
        .collect();
    format!(
        "{} of 6 legs cannot take the body pose: {}",
        e.count(),
        reasons.join("; ")
    )
}

/// Why one leg cannot take the pose, from the error's numbers, lengths and angles in the
/// robot file's units with a precision fit for them (0.01 mm, 0.01 deg).
fn leg_pose_message(robot: &LoadedRobot, err: &LegPoseError) -> String {
    let (lu, au) = (robot.length_unit, robot.angle_unit);
    let length = |v: f64| match lu {
        LengthUnit::Mm => format!("{:.2} mm", lu.si_to_unit(v)),
        LengthUnit::M => format!("{:.5} m", lu.si_to_unit(v)),
    };
    let angle = |v: f64| match au {
        AngleUnit::Deg => format!("{:.2} deg", au.si_to_unit(v)),
        AngleUnit::Rad => format!("{:.4} rad", au.si_to_unit(v)),
    };
    match err {
        LegPoseError::Ik(IkError::Unreachable {
            distance,
            min_reach,
            max_reach,
            coxa,
        }) => format!(
            "out of reach: the foot would be {} from the femur joint ({} coxa branch, the nearest), outside the reach [{}, {}]",
            length(*distance),
            coxa.as_str(),
            length(*min_reach),
            length(*max_reach)
        ),
        LegPoseError::Ik(IkError::OutsideLimits { branch, violation }) => format!(
            "no solution within the joint limits: the nearest branch ({branch}) has q{} = {} beyond its {} limit {}",
            violation.joint + 1,
            angle(violation.value),
            violation.side.as_str(),
            angle(violation.bound)
        ),
        LegPoseError::NearSingular {
            locus,
            distance,
            margin,
        } => {
            let (d, m) = match locus {
                Locus::KneeStraightOrFolded => (angle(*distance), angle(*margin)),
                Locus::FootOnCoxaAxis => (length(*distance), length(*margin)),
            };
            format!(
                "within the singularity margin: {d} from the locus '{}' (margin {m})",
                locus.as_str()
            )
        }
        LegPoseError::Ik(other) => other.to_string(),
    }
}

/// Three numbers of `flag`, which takes `expected` (for messages).
fn parse3(text: &str, flag: &str, expected: &str) -> Result<[f64; 3]> {
    let v = joints::parse_numbers(text, flag, expected)?;
    match v[..] {
        [a, b, c] => Ok([a, b, c]),
        _ => crate::bad_input!("{flag}: expected 3 comma-separated values, got {}", v.len()),
    }
}

fn pose(args: &PoseArgs) -> Result<()> {
    let robot = robot_file::load(args.robot.as_deref())?;
    let m = &robot.model;
    let lu = robot.length_unit;
    let t = parse3(
        &args.translate,
        "--translate",
        &format!(
            "the body's translation X,Y,Z in {} from standing, such as 0,0,10",
            lu.as_str()
        ),
    )?
    .map(|v| lu.unit_to_si(v));
    let (angle, example) = if args.deg { ("deg", "0,5,0") } else { ("rad", "0,0.1,0") };
    let rpy_typed = parse3(
        &args.rpy,
        "--rpy",
        &format!("the body's roll,pitch,yaw in {angle}, such as {example}"),
    )?;
    let rpy = rpy_typed.map(|v| if args.deg { v.to_radians() } else { v });
    let body_pose = BodyPose {
        translation: Vector3::from(t),
        roll: rpy[0],
        pitch: rpy[1],
        yaw: rpy[2],
    };
    // The pose as the user typed it: translation in the file's unit, angles in --rpy's.
    let typed = format!(
        "--translate {} {} --rpy {} {angle}",
        args.translate,
        lu.as_str(),
        rpy_typed.map(|v| v.to_string()).join(",")
    );
    let state = solve_body_pose(m, &body_pose).map_err(|e| {
        Failure::new(
            "unreachable",
            format!(
                "{}: body pose {typed}: {}",
                robot.source,
                pose_error_message(&robot, &e)
            ),
        )
        .with_details(json!({ "legs": pose_error_legs(&robot, &e) }))
    })?;
    if args.json {
        let legs: serde_json::Map<_, _> = LegId::ALL
            .iter()
            .map(|&id| (id.short().to_string(), json!(state.q[id].as_slice())))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(
                &json!({"q": legs, "angle_unit": "rad", "translate": args.translate, "length_unit": lu.as_str(), "rpy": rpy})
            )?
        );
        return Ok(());
    }
    println!(
        "body pose: translation {} {}, roll/pitch/yaw {} {angle}; feet planted",
        args.translate,
        lu.as_str(),
        rpy_typed.map(|v| v.to_string()).join(", ")
    );
    println!("  {:<4} {:>10} {:>10} {:>10}   [deg]", "leg", "q1", "q2", "q3");
    for id in LegId::ALL {
        let q = state.q[id].map(f64::to_degrees);
        println!("  {:<4} {:>10.3} {:>10.3} {:>10.3}", id.short(), q.x, q.y, q.z);
    }
    Ok(())
}
